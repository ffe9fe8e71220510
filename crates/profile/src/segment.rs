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
            p + tau * (v + tau * (a / 2.0 + tau * (j / 6.0 + tau * s / 24.0))),
            v + tau * (a + tau * (j / 2.0 + tau * s / 6.0)),
            a + tau * (j + tau * s / 2.0),
            j + tau * s,
            s,
        ]
    }

    /// [λ, λ̇, λ̈, λ⃛, λ⁗] at the end of the segment (left-hand limits at `t0 + duration`).
    pub fn end(&self) -> [f64; 5] {
        self.state_at(self.duration)
    }
}

/// Lays phases end to end from rest at λ = 0, writing `out[..phases.len()]`.
///
/// Each phase is (value, duration) of the highest bounded derivative, derivative number `order`
/// (1 ≤ order ≤ 4); lower derivatives are continuous across phases.
pub(crate) fn lay_out(order: usize, phases: &[(f64, f64)], out: &mut [Segment]) {
    let mut t0 = 0.0;
    let mut state = [0.0; 4];
    for (segment, &(value, duration)) in out.iter_mut().zip(phases) {
        let snap = if order == 4 {
            value
        } else {
            state[order] = value;
            0.0
        };
        *segment = Segment {
            t0,
            duration,
            snap,
            start: state,
        };
        let end = segment.end();
        state = [end[0], end[1], end[2], end[3]];
        if order < 4 {
            state[order] = 0.0;
        }
        t0 += duration;
    }
}
