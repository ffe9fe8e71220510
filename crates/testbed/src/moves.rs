//! The testbed's moves: bounded-snap rest-to-rest joint rotations of a prescribed duration.
//!
//! The paper runs a 10 s and a 20 s bounded-snap move (section 6.2) without giving their limits.
//! A move of duration T is built from a limit shape η₀ = [v₀, a₀, j₀, s₀] (for the path
//! parameter λ ∈ [0, 1], by default the case study's η₀ = [0.04, 0.05, 0.02, 0.3]) with the exact
//! time-scaling law of the profile: η scaled by (c, c², c³, c⁴) divides T_f by c, so
//!
//! ```text
//! c = T_f(η₀) / T,   η = (c v₀, c² a₀, c³ j₀, c⁴ s₀),   q_d(t) = q₀ + D λ(t).
//! ```
//!
//! Every move of one shape is then the same curve stretched in time, and the comparison between
//! the 10 s and 20 s moves isolates the effect of speed.

use flextraj_profile::{Limits, Profile};

use crate::error::{positive, Result};
use crate::inversion::Reference;

/// A rest-to-rest joint move q_d(t) = q₀ + D λ(t) (rad) with a bounded-snap λ(t).
#[derive(Debug, Clone)]
pub struct BoundedSnapMove {
    profile: Profile,
    limits: Limits,
    start: f64,
    distance: f64,
}

impl BoundedSnapMove {
    /// The move from `start` q₀ (rad) through `distance` D (rad, nonzero) lasting `duration`
    /// T (s), with limits of the given shape η₀ (for λ ∈ [0, 1]) scaled to that duration.
    pub fn with_duration(shape: Limits, duration: f64, start: f64, distance: f64) -> Result<Self> {
        positive("move duration T (s)", duration)?;
        positive("move distance |D| (rad)", distance.abs())?;
        let c = flextraj_profile::duration(shape, 1.0)? / duration;
        let limits = Limits::new(
            c * shape.v,
            c.powi(2) * shape.a,
            c.powi(3) * shape.j,
            c.powi(4) * shape.s,
        )?;
        Ok(Self {
            profile: Profile::recursive(limits, 1.0)?,
            limits,
            start,
            distance,
        })
    }

    /// Duration T_f (s).
    pub fn duration(&self) -> f64 {
        self.profile.duration()
    }

    /// Start angle q₀ (rad).
    pub fn start(&self) -> f64 {
        self.start
    }

    /// Distance D (rad).
    pub fn distance(&self) -> f64 {
        self.distance
    }

    /// The scaled limits η of the path parameter λ (1/s, 1/s², 1/s³, 1/s⁴).
    pub fn limits(&self) -> Limits {
        self.limits
    }
}

impl Reference for BoundedSnapMove {
    /// [q_d, q̇_d, q̈_d, q⃛_d, q_d⁽⁴⁾] = [q₀ + Dλ, Dλ̇, Dλ̈, Dλ⃛, Dλ⁗] at `t` (s); at rest outside
    /// [0, T_f].
    fn eval(&self, t: f64) -> [f64; 5] {
        let l = self.profile.eval(t);
        let d = self.distance;
        [
            self.start + d * l[0],
            d * l[1],
            d * l[2],
            d * l[3],
            d * l[4],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duration_is_met_exactly_and_the_move_ends_at_rest() {
        let shape = Limits::new(0.04, 0.05, 0.02, 0.3).unwrap();
        for t in [10.0, 20.0, 3.7] {
            let m = BoundedSnapMove::with_duration(shape, t, 0.2, -1.1).unwrap();
            assert!(
                (m.duration() - t).abs() < 1e-9 * t,
                "{} vs {t}",
                m.duration()
            );
            let end = m.eval(t);
            assert!((end[0] - (0.2 - 1.1)).abs() < 1e-12);
            assert_eq!(m.eval(0.0)[0], 0.2);
            let c = 27.9 / t; // T_f(η₀) ≈ 27.9 s (the paper's value)
            assert!((m.limits().v / shape.v / c - 1.0).abs() < 2e-3);
        }
    }
}
