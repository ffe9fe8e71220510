//! Stage 2 — shape coordinates: the three numbers left of η once the speed is scaled out.
//!
//! # Phase fractions (recursive profiles)
//!
//! A recursive bounded-snap profile ([`flextraj_profile::recursive`]) is fixed by four phase
//! durations: every snap phase lasts t_s = j_p/s, every jerk hold T_j, every acceleration hold
//! T_a and the cruise T_v (a hold is 0 when its limit is not reached). Its 15 phases are
//! 8 snap phases, 4 jerk holds, 2 acceleration holds and 1 cruise, so
//!
//! ```text
//! T_f = 8 t_s + 4 T_j + 2 T_a + T_v
//! ```
//!
//! and, for D = 1, the peaks follow from the areas of the nested trapezoids:
//!
//! ```text
//! j_p = s t_s,   a_p = j_p (t_s + T_j),   v_p = a_p (2 t_s + T_j + T_a),
//! D = v_p (4 t_s + 2 T_j + T_a + T_v)  ⇒  s = D / [t_s (t_s + T_j)(2 t_s + T_j + T_a)(4 t_s + 2 T_j + T_a + T_v)].
//! ```
//!
//! The limits η = (v_p, a_p, j_p, s) give back exactly this profile, each limit just reached.
//! So the fractions of T_f spent in each kind of phase, f = (8 t_s, 4 T_j, 2 T_a, T_v) / T_f,
//! a point of the 3-simplex, describe every recursive profile once: unlike η itself, whose
//! limits above the peaks they produce change nothing (a plateau of the objective in every
//! direction of an unreached limit), no direction of the fractions is flat. [`Space::Phases`]
//! uses
//!
//! ```text
//! x₁ = ln f_s ∈ (−∞, 0],   (x₂, x₃) = (f_a, f_v) / (1 − f_s) in the triangle x₂, x₃ ≥ 0, x₂ + x₃ ≤ 1
//! ```
//!
//! (f_j = (1 − f_s)(1 − x₂ − x₃)): the snap fraction is logarithmic because the optimum puts
//! very short snap phases against long holds (f_s ≈ 10⁻⁴ in the case study), and the holds are
//! linear so that a hold of zero (a limit not reached) is an ordinary point on the boundary.
//! The base η of a shape has T_f = 1 s, so the scale c of the largest feasible η is 1/T_f.
//!
//! # Limit ratios (any profile kind)
//!
//! The minimum-time profile ([`flextraj_profile::optimal`]) has another phase structure, so
//! for it [`Space::Limits`] uses the logarithms of the ratios of the characteristic times
//! t_v = D/v, t_a = v/a, t_j = a/j, t_s = j/s:
//!
//! ```text
//! y = [ln(t_s / t_j), ln(t_j / t_a), ln(t_a / t_v)]      (base η: t_v = 1 s, v = 1 s⁻¹)
//! ```
//!
//! each invariant under the scaling, inside a box. These have the plateaus described above.

use flextraj_profile::{Limits, Profile};

/// Which coordinates describe a shape (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Space {
    /// Phase fractions of a recursive profile.
    Phases,
    /// Logarithms of the ratios of the characteristic times.
    Limits,
}

/// Smallest x₁ = ln f_s of [`Space::Phases`] (f_s ≈ 1.1·10⁻⁷).
pub const MIN_LN_SNAP_FRACTION: f64 = -16.0;

/// Box of [`Space::Limits`]: lower corner.
pub const LIMITS_LOWER: [f64; 3] = [-14.0, -6.0, -6.0];
/// Box of [`Space::Limits`]: upper corner.
pub const LIMITS_UPPER: [f64; 3] = [3.0, 6.0, 8.0];

/// A shape: a point of a [`Space`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shape {
    /// The coordinates.
    pub space: Space,
    /// The point (module doc).
    pub x: [f64; 3],
}

/// The four phase durations of a recursive profile, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phases {
    /// Each snap phase, t_s.
    pub snap: f64,
    /// Each jerk hold, T_j.
    pub jerk: f64,
    /// Each acceleration hold, T_a.
    pub accel: f64,
    /// The cruise, T_v.
    pub cruise: f64,
}

impl Phases {
    /// The durations of a recursive bounded-snap profile (15 segments), or `None` for another
    /// profile (optimal kind, lower order).
    pub fn of(profile: &Profile) -> Option<Phases> {
        let s = profile.segments();
        (profile.kind() == flextraj_profile::Kind::Recursive
            && profile.order() == 4
            && s.len() == 15)
            .then(|| Phases {
                snap: s[0].duration,
                jerk: s[1].duration,
                accel: s[3].duration,
                cruise: s[7].duration,
            })
    }

    /// T_f = 8 t_s + 4 T_j + 2 T_a + T_v, s.
    pub fn duration(&self) -> f64 {
        8.0 * self.snap + 4.0 * self.jerk + 2.0 * self.accel + self.cruise
    }

    /// The limits (peaks) of the profile with these durations over distance 1 (module doc).
    pub fn limits(&self) -> Limits {
        let Phases {
            snap: ts,
            jerk: tj,
            accel: ta,
            cruise: tv,
        } = *self;
        let s = 1.0 / (ts * (ts + tj) * (2.0 * ts + tj + ta) * (4.0 * ts + 2.0 * tj + ta + tv));
        let j = s * ts;
        let a = j * (ts + tj);
        let v = a * (2.0 * ts + tj + ta);
        Limits { v, a, j, s }
    }
}

impl Space {
    /// The space used for a profile kind.
    pub fn for_kind(kind: flextraj_profile::Kind) -> Space {
        match kind {
            flextraj_profile::Kind::Recursive => Space::Phases,
            flextraj_profile::Kind::Optimal | flextraj_profile::Kind::Free => Space::Limits,
        }
    }

    /// The nearest point of the space's domain (the triangle and the bound on x₁, or the box).
    pub fn project(self, x: [f64; 3]) -> [f64; 3] {
        match self {
            Space::Phases => {
                let x1 = x[0].clamp(MIN_LN_SNAP_FRACTION, 0.0);
                let (mut a, mut v) = (x[1].max(0.0), x[2].max(0.0));
                let excess = a + v - 1.0;
                if excess > 0.0 {
                    // Orthogonal projection onto the edge a + v = 1, then onto its ends.
                    a -= 0.5 * excess;
                    v -= 0.5 * excess;
                    if a < 0.0 {
                        (a, v) = (0.0, 1.0);
                    } else if v < 0.0 {
                        (a, v) = (1.0, 0.0);
                    }
                }
                [x1, a, v]
            }
            Space::Limits => std::array::from_fn(|k| x[k].clamp(LIMITS_LOWER[k], LIMITS_UPPER[k])),
        }
    }

    /// A point of the domain from a point `u` of the unit cube (for screening): uniform in
    /// x₁ over [`MIN_LN_SNAP_FRACTION`] + 2, 0] and in the triangle, or in the box.
    pub fn from_unit(self, u: [f64; 3]) -> [f64; 3] {
        match self {
            Space::Phases => {
                let x1 = (MIN_LN_SNAP_FRACTION + 2.0) * (1.0 - u[0]);
                let (a, v) = if u[1] + u[2] > 1.0 {
                    (1.0 - u[1], 1.0 - u[2])
                } else {
                    (u[1], u[2])
                };
                [x1, a, v]
            }
            Space::Limits => std::array::from_fn(|k| {
                LIMITS_LOWER[k] + u[k] * (LIMITS_UPPER[k] - LIMITS_LOWER[k])
            }),
        }
    }
}

impl Shape {
    /// The shape of the profile of η (`profile` = the profile of η under the kind of `space`).
    pub fn of(space: Space, eta: Limits, profile: &Profile) -> Shape {
        let x = match (space, Phases::of(profile)) {
            (Space::Phases, Some(p)) => {
                let t = p.duration();
                let f_s = 8.0 * p.snap / t;
                let rest = 1.0 - f_s;
                let (a, v) = if rest > 0.0 {
                    (2.0 * p.accel / t / rest, p.cruise / t / rest)
                } else {
                    (0.0, 0.0)
                };
                [f_s.ln(), a, v]
            }
            _ => {
                let t_v = 1.0 / eta.v;
                let t_a = eta.v / eta.a;
                let t_j = eta.a / eta.j;
                let t_s = eta.j / eta.s;
                [(t_s / t_j).ln(), (t_j / t_a).ln(), (t_a / t_v).ln()]
            }
        };
        Shape {
            space,
            x: space.project(x),
        }
    }

    /// The phase durations of a [`Space::Phases`] shape, scaled to T_f = 1 s.
    pub fn phases(&self) -> Option<Phases> {
        (self.space == Space::Phases).then(|| {
            let [x1, a, v] = self.x;
            let f_s = x1.exp();
            let rest = 1.0 - f_s;
            Phases {
                snap: f_s / 8.0,
                jerk: rest * (1.0 - a - v).max(0.0) / 4.0,
                accel: rest * a / 2.0,
                cruise: rest * v,
            }
        })
    }

    /// The base η of the shape (module doc): T_f = 1 s for [`Space::Phases`], v = 1 s⁻¹ for
    /// [`Space::Limits`].
    pub fn eta(&self) -> Limits {
        match self.phases() {
            Some(p) => p.limits(),
            None => {
                let [y1, y2, y3] = self.x;
                let t_a = y3.exp();
                let t_j = t_a * y2.exp();
                let t_s = t_j * y1.exp();
                let v = 1.0;
                let a = v / t_a;
                let j = a / t_j;
                Limits {
                    v,
                    a,
                    j,
                    s: j / t_s,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::scaling::scaled;
    use flextraj_profile::Kind;

    fn eta0() -> Limits {
        Limits {
            v: 0.04,
            a: 0.05,
            j: 0.02,
            s: 0.3,
        }
    }

    #[test]
    fn phases_give_back_the_profile() {
        // Every regime: each hold zero or not.
        for (ts, tj, ta, tv) in [
            (0.1, 2.0, 1.5, 3.0),
            (0.1, 0.0, 1.5, 3.0),
            (0.1, 2.0, 0.0, 3.0),
            (0.1, 2.0, 1.5, 0.0),
            (0.3, 0.0, 0.0, 0.0),
            (1e-4, 2.5, 0.0, 1.2),
        ] {
            let p = Phases {
                snap: ts,
                jerk: tj,
                accel: ta,
                cruise: tv,
            };
            let profile = Profile::recursive(p.limits(), 1.0).unwrap();
            let back = Phases::of(&profile).unwrap();
            let tol = 1e-9 * p.duration();
            for (x, y) in [
                (p.snap, back.snap),
                (p.jerk, back.jerk),
                (p.accel, back.accel),
                (p.cruise, back.cruise),
            ] {
                assert!((x - y).abs() <= tol, "{p:?} vs {back:?}");
            }
            assert!((profile.duration() - p.duration()).abs() <= tol);
        }
    }

    #[test]
    fn shape_round_trip_and_scale_invariance() {
        for space in [Space::Phases, Space::Limits] {
            let kind = match space {
                Space::Phases => Kind::Recursive,
                Space::Limits => Kind::Optimal,
            };
            // v high enough for the minimum-time profile to exist.
            let eta = Limits { v: 1.0, ..eta0() };
            let profile = Profile::new(kind, eta, 1.0).unwrap();
            let shape = Shape::of(space, eta, &profile);
            let base = Profile::new(kind, shape.eta(), 1.0).unwrap();
            let c = base.duration() / profile.duration();
            let again = Profile::new(kind, scaled(shape.eta(), c), 1.0).unwrap();
            assert!((again.duration() - profile.duration()).abs() < 1e-9 * profile.duration());
            let faster = scaled(eta, 2.9);
            let shape2 = Shape::of(space, faster, &Profile::new(kind, faster, 1.0).unwrap());
            for (p, q) in shape.x.iter().zip(shape2.x) {
                assert!(
                    (p - q).abs() < 1e-9,
                    "{space:?}: {:?} vs {:?}",
                    shape.x,
                    shape2.x
                );
            }
        }
    }

    #[test]
    fn phase_shape_base_lasts_one_second() {
        let shape = Shape {
            space: Space::Phases,
            x: [-3.0, 0.2, 0.5],
        };
        let p = Profile::recursive(shape.eta(), 1.0).unwrap();
        assert!((p.duration() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn projection_stays_in_the_triangle() {
        for x in [
            [1.0, 2.0, 0.5],
            [-20.0, -1.0, 3.0],
            [-1.0, 0.7, 0.7],
            [0.0, 0.2, 0.3],
        ] {
            let [x1, a, v] = Space::Phases.project(x);
            assert!((MIN_LN_SNAP_FRACTION..=0.0).contains(&x1));
            assert!(a >= 0.0 && v >= 0.0 && a + v <= 1.0 + 1e-15, "{x:?}");
        }
        assert_eq!(Space::Phases.project([-1.0, 0.2, 0.3]), [-1.0, 0.2, 0.3]);
    }
}
