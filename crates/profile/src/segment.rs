//! Segments: the polynomial pieces of a profile between two snap switches.
//!
//! On a segment starting at t₀ with state x = [λ, λ̇, λ̈, λ⃛](t₀⁺) and constant snap σ, the
//! motion is the Taylor polynomial, for 0 ≤ τ ≤ duration,
//!
//! ```text
//! λ(t₀+τ) = λ + λ̇ τ + λ̈ τ²/2 + λ⃛ τ³/6 + σ τ⁴/24
//! ```
//!
//! and its derivatives. For the lower-order profiles (trapezoid, S-curve) the highest bounded
//! derivative is the constant of the segment and is stored in `start` (it jumps at t₀, so
//! `start` holds right-hand limits); σ is then 0.

use serde::{Deserialize, Serialize};

/// 1/3!, 1/4!: multiplications instead of divisions on the hot path.
pub(crate) const SIXTH: f64 = 1.0 / 6.0;
pub(crate) const TWENTY_FOURTH: f64 = 1.0 / 24.0;

/// One phase of a profile: constant snap over `[t0, t0 + duration]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Segment {
    /// Start time, s.
    pub t0: f64,
    /// Duration, s (≥ 0; a phase whose limit is not reached has duration 0).
    pub duration: f64,
    /// Snap λ⁗ on the segment, units/s⁴: +s, 0 or −s (0 for the lower orders).
    pub snap: f64,
    /// [λ, λ̇, λ̈, λ⃛] at `t0` (right-hand limits), units, units/s, units/s², units/s³.
    pub start: [f64; 4],
}

impl Segment {
    /// [λ, λ̇, λ̈, λ⃛, λ⁗] at `t0 + tau` (τ in s, meant within `[0, duration]`).
    pub fn state_at(&self, tau: f64) -> [f64; 5] {
        let [p, v, a, j] = self.start;
        let s = self.snap;
        [
            p + tau * (v + tau * (0.5 * a + tau * (SIXTH * j + tau * TWENTY_FOURTH * s))),
            v + tau * (a + tau * (0.5 * j + tau * SIXTH * s)),
            a + tau * (j + tau * 0.5 * s),
            j + tau * s,
            s,
        ]
    }

    /// [λ, λ̇, λ̈, λ⃛, λ⁗] at the end of the segment (left-hand limits at `t0 + duration`).
    pub fn end(&self) -> [f64; 5] {
        self.state_at(self.duration)
    }
}

/// One phase before it is laid out in time.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Phase {
    /// Value of the highest bounded derivative on the phase (the snap for order 4).
    pub value: f64,
    /// Duration, s.
    pub duration: f64,
    /// For a hold: (k, x) when derivative k (1 ≤ k < order) holds the exact value x, every
    /// derivative above it being exactly 0. Imposing it removes the rounding of the preceding
    /// phases, which a long hold would otherwise amplify (an acceleration of 1e-16 over a cruise
    /// of 10⁵ s).
    pub hold: Option<(usize, f64)>,
}

/// Lays phases end to end from rest at λ = 0, writing `out[..phases.len()]`.
///
/// `order` (1 ≤ order ≤ 4) is the number of bounded derivatives; the lower ones are continuous
/// across phases, derivative `order` takes each phase's value.
pub(crate) fn lay_out(order: usize, phases: &[Phase], out: &mut [Segment]) {
    let mut t0 = 0.0;
    let mut state = [0.0; 4];
    for (segment, phase) in out.iter_mut().zip(phases) {
        if let Some((k, x)) = phase.hold {
            state[k] = x;
            state[k + 1..].fill(0.0);
        }
        let snap = if order == 4 {
            phase.value
        } else {
            state[order] = phase.value;
            0.0
        };
        *segment = Segment {
            t0,
            duration: phase.duration,
            snap,
            start: state,
        };
        let end = segment.end();
        state = [end[0], end[1], end[2], end[3]];
        if order < 4 {
            state[order] = 0.0;
        }
        t0 += phase.duration;
    }
}
