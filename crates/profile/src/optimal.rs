//! Stage 2 — the minimum-time rest-to-rest profile under the same limits η = [v, a, j, s].
//!
//! # Why it differs from the recursive profile
//!
//! The recursive profile makes λ̇ rise as a rest-to-rest profile of its own, so the jerk
//! returns to zero where the velocity peaks. When the velocity limit is not reached that is
//! wasted time: at the velocity peak λ̈ must cross zero, but λ⃛ need not vanish.
//!
//! # Structure (velocity limit inactive)
//!
//! Among the time-optimal solutions there is one symmetric about H = T/2
//! (λ(T − t) = D − λ(t)): the constraints are symmetric boxes and the dynamics linear, so the
//! average of an optimum and its mirror image is again optimal. Then λ̈ is odd about H,
//! λ̇(H) is the velocity peak and D = 2∫₀ᴴ (H − t) λ̈(t) dt: the acceleration over the first half
//! is one positive lobe, rising as early and falling as late as the bounds allow. It rises to
//! its peak a_p with the jerk going up to j₊ and back to 0, may hold a_p = a, then falls to
//! λ̈(H) = 0 with the jerk going down to −j₋ and staying there through H:
//!
//! ```text
//! first half:  +s (t₁) | jerk j₊ (t₂) | −s (t₁) | accel a (t_A) | −s (t₅) | jerk −j₋ (t₆)
//! j₊ = min(j, √(a_p s)),   t₁ = j₊/s,   t₂ = a_p/j₊ − j₊/s,
//! j₋ = min(j, √(2 a_p s)), t₅ = j₋/s,   t₆ = a_p/j₋ − j₋/(2s),
//! ```
//!
//! and the second half is its mirror (snap negated, order reversed): 11 phases. With only the
//! snap bound active this is the classical bang-bang law whose switching times sit at the
//! Chebyshev points T/2·(1 − cos(kπ/4)). The family is swept by one parameter: a_p from 0 to a,
//! then t_A from 0. D and λ̇(H) increase along it; the breakpoints are a_p = j²/(2s) (j₋ reaches
//! j), a_p = j²/s (j₊ reaches j) and a_p = a. On the first piece everything scales with
//! √a_p (D ∝ a_p², λ̇(H) ∝ a_p^{3/2}); on the last, D is quadratic and λ̇(H) linear in t_A; in
//! between a_p is found by bracketed root-finding (regula falsi, Illinois variant) to machine
//! precision.
//!
//! # Where it exists
//!
//! The profile above respects the velocity limit iff its peak λ̇(H) ≤ v, i.e. iff
//! |D| ≤ D* ([`optimal_max_distance`]). For |D| > D* the velocity limit is active. As a state
//! constraint it has order three with respect to the snap (λ̇ must be differentiated three times
//! before the snap appears), and time-optimal control of the fourth-order chain of integrators
//! then chatters: the velocity boundary is entered through infinitely many snap switches
//! accumulating at the junction (Wang, Hu et al., "Chattering phenomena in time-optimal control
//! for high-order chain-of-integrator systems with full state constraints", 2024; compare
//! Robbins 1980 on third-order state constraints). No finite phase list is minimal there, and
//! [`crate::Profile::optimal`] returns [`crate::ProfileError::OptimalNotFinite`]. The recursive
//! profile is never shorter than this one (checked against a discretised linear programme in
//! the tests).
//!
//! How much shorter it is: 7.457 % in the pure-snap regime (T_rec/T_opt = 1.074570, both
//! closed form), a fraction of a percent when the jerk phases are short compared with the
//! acceleration phases (0.52 % for η0 of the paper at D = 0.05). For η0 at D = 1 the velocity
//! limit is active (D* = 0.1132), so no finite optimum exists there; the discretised LP puts the
//! chattering optimum within its resolution (0.02 %) of the recursive T_f = 27.896 s, but for
//! other limits it finds it several percent shorter (2.3 % for η = [42.4, 561, 9.81, 0.0525],
//! D = 1138): beyond D* the recursive profile is not minimal either.

use crate::segment::{Phase, SIXTH, TWENTY_FOURTH};
use crate::{Limits, ProfileError};

/// Relative overshoot of the velocity peak over v tolerated as rounding at |D| = D*.
const VELOCITY_TOLERANCE: f64 = 1e-13;

/// One point of the minimum-time family: the first half of the profile.
#[derive(Debug, Clone, Copy)]
pub(crate) struct HalfProfile {
    /// The six phases of the first half, (snap, duration).
    pub phases: [(f64, f64); 6],
    /// Peak acceleration a_p (units/s²).
    pub accel_peak: f64,
    /// Jerk magnitude at the velocity peak j₋ (units/s³).
    pub jerk_peak: f64,
    /// λ(H): half the distance.
    pub half_distance: f64,
    /// λ̇(H): the velocity peak (units/s).
    pub velocity_peak: f64,
    /// H = T/2, s.
    pub half_duration: f64,
}

/// The first half for peak acceleration `accel_peak` ≤ a held for `hold` s.
fn half_profile(limits: &Limits, accel_peak: f64, hold: f64) -> HalfProfile {
    let (s, j) = (limits.s, limits.j);
    let jerk_up = j.min((accel_peak * s).sqrt());
    let t1 = jerk_up / s;
    let t2 = (accel_peak / jerk_up - t1).max(0.0);
    let jerk_down = j.min((2.0 * accel_peak * s).sqrt());
    let t5 = jerk_down / s;
    let t6 = (accel_peak / jerk_down - jerk_down / (2.0 * s)).max(0.0);
    let phases = [
        (s, t1),
        (0.0, t2),
        (-s, t1),
        (0.0, hold),
        (-s, t5),
        (0.0, t6),
    ];
    let mut state = [0.0; 4];
    let mut half_duration = 0.0;
    for &(snap, tau) in &phases {
        let [p, v, a, jk] = state;
        state = [
            p + tau * (v + tau * (0.5 * a + tau * (SIXTH * jk + tau * TWENTY_FOURTH * snap))),
            v + tau * (a + tau * (0.5 * jk + tau * SIXTH * snap)),
            a + tau * (jk + tau * 0.5 * snap),
            jk + tau * snap,
        ];
        half_duration += tau;
    }
    HalfProfile {
        phases,
        accel_peak,
        jerk_peak: jerk_down,
        half_distance: state[0],
        velocity_peak: state[1],
        half_duration,
    }
}

/// Which quantity of the family is prescribed.
#[derive(Debug, Clone, Copy)]
enum Target {
    /// The distance D = 2λ(H).
    Distance(f64),
    /// The velocity peak λ̇(H).
    Velocity(f64),
}

impl Target {
    /// The prescribed quantity minus its value on `half`.
    fn residual(self, half: &HalfProfile) -> f64 {
        match self {
            Target::Distance(d) => 2.0 * half.half_distance - d,
            Target::Velocity(v) => half.velocity_peak - v,
        }
    }
}

/// The member of the family with the prescribed distance or velocity peak.
fn solve_family(limits: &Limits, target: Target) -> HalfProfile {
    let (a, j, s) = (limits.a, limits.j, limits.s);
    let b1 = a.min(j * j / (2.0 * s));
    let b2 = a.min(j * j / s);
    let first = half_profile(limits, b1, 0.0);
    if target.residual(&first) >= 0.0 {
        // First piece: every duration is proportional to √a_p.
        let (value, at_b1, power) = match target {
            Target::Distance(d) => (d, 2.0 * first.half_distance, 2.0),
            Target::Velocity(v) => (v, first.velocity_peak, 1.5),
        };
        return half_profile(limits, b1 * (value / at_b1).powf(1.0 / power), 0.0);
    }
    let second = half_profile(limits, b2, 0.0);
    if target.residual(&second) >= 0.0 {
        return solve_accel_peak(limits, target, b1, b2);
    }
    let full = half_profile(limits, a, 0.0);
    if target.residual(&full) >= 0.0 {
        return solve_accel_peak(limits, target, b2, a);
    }
    // Last piece: the acceleration holds a for t_A. With rise time R (velocity gain aR/2) and
    // fall time F, D(t_A) = D₀ + 2t_A(aR/2 + aF) + a t_A² and λ̇(H) = λ̇₀(H) + a t_A.
    let [(_, t1), (_, t2), _, _, (_, t5), (_, t6)] = full.phases;
    let slope = a * (t1 + 0.5 * t2) + a * (t5 + t6);
    let hold = match target {
        Target::Distance(d) => {
            let excess = d - 2.0 * full.half_distance;
            excess / (slope + (slope * slope + a * excess).sqrt())
        }
        Target::Velocity(v) => (v - full.velocity_peak) / a,
    };
    half_profile(limits, a, hold)
}

/// Bracketed regula falsi (Illinois) for a_p in [lo, hi], where the residual changes sign.
fn solve_accel_peak(limits: &Limits, target: Target, lo: f64, hi: f64) -> HalfProfile {
    let residual = |ap: f64| target.residual(&half_profile(limits, ap, 0.0));
    let (mut x0, mut f0) = (lo, residual(lo));
    let (mut x1, mut f1) = (hi, residual(hi));
    let mut side = 0i8;
    for _ in 0..200 {
        if f0 == 0.0 || f1 == 0.0 || x1 - x0 <= 2.0 * f64::EPSILON * x1 {
            break;
        }
        let mut x = (x0 * f1 - x1 * f0) / (f1 - f0);
        if !(x > x0 && x < x1) {
            x = 0.5 * (x0 + x1);
        }
        let f = residual(x);
        if f < 0.0 {
            (x0, f0) = (x, f);
            if side == -1 {
                f1 *= 0.5;
            }
            side = -1;
        } else {
            (x1, f1) = (x, f);
            if side == 1 {
                f0 *= 0.5;
            }
            side = 1;
        }
    }
    let best = if f0.abs() <= f1.abs() { x0 } else { x1 };
    half_profile(limits, best, 0.0)
}

/// The largest |D| for which the minimum-time profile under `limits` is finite, D*.
///
/// It is the distance (units) at which the velocity peak of the profile described in the module
/// docs equals v; beyond it the velocity limit is active and the optimum chatters. Errors name
/// an invalid limit.
pub fn optimal_max_distance(limits: Limits) -> Result<f64, ProfileError> {
    limits.validate()?;
    Ok(max_distance(&limits))
}

/// D* for valid limits.
fn max_distance(limits: &Limits) -> f64 {
    2.0 * solve_family(limits, Target::Velocity(limits.v)).half_distance
}

/// The first half of the minimum-time profile for distance `x > 0`, or D* when the velocity
/// limit would be exceeded.
pub(crate) fn optimal_half(limits: &Limits, x: f64) -> Result<HalfProfile, f64> {
    let half = solve_family(limits, Target::Distance(x));
    if half.velocity_peak > limits.v * (1.0 + VELOCITY_TOLERANCE) {
        Err(max_distance(limits))
    } else {
        Ok(half)
    }
}

/// The 11 phases of the whole minimum-time profile.
pub(crate) fn optimal_phases(half: &HalfProfile, limits: &Limits) -> [Phase; 11] {
    let [(_, t1), (_, t2), _, (_, t_a), (_, t5), (_, t6)] = half.phases;
    let s = limits.s;
    let jerk_up = (s * t1).min(limits.j);
    let bang = |value: f64, duration: f64| Phase {
        value,
        duration,
        hold: None,
    };
    let hold = |duration: f64, k: usize, x: f64| Phase {
        value: 0.0,
        duration,
        hold: Some((k, x)),
    };
    [
        bang(s, t1),
        hold(t2, 3, jerk_up),
        bang(-s, t1),
        hold(t_a, 2, half.accel_peak),
        bang(-s, t5),
        hold(2.0 * t6, 3, -half.jerk_peak),
        bang(s, t5),
        hold(t_a, 2, -half.accel_peak),
        bang(s, t1),
        hold(t2, 3, jerk_up),
        bang(-s, t1),
    ]
}
