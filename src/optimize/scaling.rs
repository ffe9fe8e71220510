//! Stage 2 — the time-scaling law and the largest feasible scale along one shape of η.
//!
//! # The scaling law
//!
//! For a rest-to-rest profile λ(t) under η = [v, a, j, s], the profile under
//! η_c = [c v, c² a, c³ j, c⁴ s] is λ_c(t) = λ(c t): the same motion run c times faster, so
//! T_f(η_c) = T_f(η) / c (exact for both profile kinds). At the same point of the path the
//! time-law state becomes [λ, c λ̇, c² λ̈, c³ λ⃛, c⁴ λ⁗], and every constrained quantity is a
//! polynomial in c with λ-dependent coefficients: q̇ ∝ c, a base wrench is G_b + c² (…), and,
//! with b_l = 0, the motor torque
//!
//! ```text
//! τ_m = I_m q̈_m + b_m q̇_m + τ/N,   q_m = (N/K)(τ + K q)
//!     = c⁴ (I_m N/K) τ̈₁ + c³ (b_m N/K) τ̇₁ + c² (I_m N q̈₁ + τ₁/N + …) + c (b_m N q̇₁ + …) + G/N
//! ```
//!
//! (subscript 1: the values at c = 1; the c⁰ term is the static gravity torque, zero in orbit).
//! The worst ratio r(c) is therefore increasing in c wherever one power dominates, and
//! log r is close to linear in log c with a slope between 1 and 4; it need not be monotone
//! everywhere (terms of opposite signs), which [`largest_scale`] detects and handles by
//! bracketing instead of assuming.
//!
//!
//! Shape coordinates, the three numbers left once the scale is divided out, are in
//! [`super::shape`].

use flextraj_profile::Limits;

/// η scaled by (c, c², c³, c⁴): the same motion c times faster.
pub fn scaled(eta: Limits, c: f64) -> Limits {
    let c2 = c * c;
    Limits {
        v: eta.v * c,
        a: eta.a * c2,
        j: eta.j * c2 * c,
        s: eta.s * c2 * c2,
    }
}

/// How the search for the largest feasible scale ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ScaleOutcome {
    /// r(c) ∈ [target (1 − tol), target]: c is the largest feasible scale (to tolerance).
    Found,
    /// The bracket shrank below the resolution before r reached the tolerance band; c is the
    /// feasible end of the bracket.
    Bracketed,
    /// No feasible scale was found down to the smallest scale tried.
    Infeasible,
    /// The evaluation budget ran out; c is the best feasible scale seen (or 0).
    Budget,
}

/// The result of [`largest_scale`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaleResult {
    /// The scale c (0 when none is feasible).
    pub c: f64,
    /// r(c) there.
    pub ratio: f64,
    /// Ratio evaluations used.
    pub evaluations: usize,
    /// Whether two evaluations contradicted a monotone r(c) (a larger c with a smaller r).
    pub non_monotone: bool,
    /// d ln r / d ln c between the last two evaluations (NaN with fewer than two): the slope to
    /// pass to the next search along a nearby shape.
    pub slope: f64,
    /// How it ended.
    pub outcome: ScaleOutcome,
}

/// Settings of [`largest_scale`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaleSettings {
    /// The ratio to reach, ≤ 1 (a target slightly below 1 leaves room for rounding).
    pub target: f64,
    /// Relative tolerance on r below the target (dimensionless).
    pub tolerance: f64,
    /// Most ratio evaluations.
    pub max_evaluations: usize,
    /// Smallest scale tried before declaring the shape infeasible, relative to the first guess.
    pub min_scale: f64,
}

impl Default for ScaleSettings {
    fn default() -> Self {
        Self {
            target: 1.0,
            tolerance: 1e-5,
            max_evaluations: 40,
            min_scale: 1e-12,
        }
    }
}

/// The largest c with r(c) ≤ target, from a first guess `c0` > 0, where `ratio(c)` evaluates
/// r (it may return ∞ or NaN for a scale it cannot evaluate: treated as infeasible).
///
/// Works on u = ln c and g(u) = ln r: a first step assumes the slope `slope` (d ln r / d ln c,
/// between 1 and 4 by the module doc; pass the last one measured), then secant steps inside a
/// bracket [u_lo (feasible), u_hi (infeasible)] that is grown geometrically until it holds a
/// sign change, with bisection whenever a secant step leaves it or fails to shrink it enough.
/// Returns the feasible end of the final bracket, so r(c) ≤ target always holds for the
/// returned c (when `outcome` is not `Infeasible`).
pub fn largest_scale(
    c0: f64,
    slope: f64,
    settings: &ScaleSettings,
    mut ratio: impl FnMut(f64) -> f64,
) -> ScaleResult {
    let ln_target = settings.target.ln();
    let ln_floor = (settings.target * (1.0 - settings.tolerance)).ln();
    let mut evaluations = 0;
    let mut non_monotone = false;
    // Feasible end (u, g) and infeasible end.
    let mut lo: Option<(f64, f64)> = None;
    let mut hi: Option<(f64, f64)> = None;
    // The last two evaluations, for the slope.
    let mut last = [(f64::NAN, f64::NAN); 2];
    let mut eval = |u: f64, evaluations: &mut usize| -> f64 {
        *evaluations += 1;
        let r = ratio(u.exp());
        if r.is_nan() {
            f64::INFINITY
        } else {
            r.ln()
        }
    };
    let slope = if slope.is_finite() && slope > 0.5 {
        slope.min(6.0)
    } else {
        2.5
    };
    let u_min = (c0 * settings.min_scale).ln();
    let mut u = c0.ln();
    let result =
        |lo: Option<(f64, f64)>, evaluations, non_monotone, outcome, last: [(f64, f64); 2]| {
            let (c, ratio) = lo.map_or((0.0, f64::INFINITY), |(u, g): (f64, f64)| {
                (u.exp(), g.exp())
            });
            let [(u0, g0), (u1, g1)] = last;
            ScaleResult {
                c,
                ratio,
                evaluations,
                non_monotone,
                slope: (g1 - g0) / (u1 - u0),
                outcome: if lo.is_none() {
                    ScaleOutcome::Infeasible
                } else {
                    outcome
                },
            }
        };
    loop {
        if evaluations >= settings.max_evaluations {
            return result(lo, evaluations, non_monotone, ScaleOutcome::Budget, last);
        }
        let g = eval(u, &mut evaluations);
        last = [last[1], (u, g)];
        if g <= ln_target {
            if let Some((uh, _)) = hi {
                if u > uh {
                    non_monotone = true;
                }
            }
            if lo.is_none_or(|(ul, _)| u > ul) {
                lo = Some((u, g));
            }
            if g >= ln_floor {
                return result(lo, evaluations, non_monotone, ScaleOutcome::Found, last);
            }
        } else {
            if let Some((ul, _)) = lo {
                if u < ul {
                    non_monotone = true;
                }
            }
            if hi.is_none_or(|(uh, _)| u < uh) {
                hi = Some((u, g));
            }
        }
        // The next point.
        let aim = 0.5 * (ln_target + ln_floor);
        u = match (lo, hi) {
            (Some((ul, gl)), Some((uh, gh))) => {
                if uh - ul <= 1e-13 * (1.0 + ul.abs()) {
                    return result(lo, evaluations, non_monotone, ScaleOutcome::Bracketed, last);
                }
                let secant = if gh.is_finite() && gh > gl {
                    ul + (aim - gl) * (uh - ul) / (gh - gl)
                } else {
                    f64::NAN
                };
                let width = uh - ul;
                // Accept the secant point only well inside the bracket.
                if secant.is_finite() && secant > ul + 0.02 * width && secant < uh - 0.02 * width {
                    secant
                } else if secant.is_finite() && secant > ul && secant < uh {
                    secant.clamp(ul + 0.02 * width, uh - 0.02 * width)
                } else {
                    0.5 * (ul + uh)
                }
            }
            (Some((ul, gl)), None) => {
                // Too slow: step up by the model slope, at most a factor e² at a time.
                ul + ((aim - gl) / slope).clamp(1e-6, 2.0)
            }
            (None, Some((uh, gh))) => {
                if uh <= u_min {
                    return result(
                        lo,
                        evaluations,
                        non_monotone,
                        ScaleOutcome::Infeasible,
                        last,
                    );
                }
                let step = if gh.is_finite() {
                    ((gh - aim) / slope).clamp(1e-6, 4.0)
                } else {
                    2.0
                };
                (uh - step).max(u_min)
            }
            (None, None) => unreachable!("one end of the bracket is set after each evaluation"),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaling_divides_the_duration() {
        // v high enough for the minimum-time profile to exist.
        let eta = Limits {
            v: 1.0,
            a: 0.05,
            j: 0.02,
            s: 0.3,
        };
        for kind in [
            flextraj_profile::Kind::Recursive,
            flextraj_profile::Kind::Optimal,
        ] {
            let t1 = flextraj_profile::Profile::new(kind, eta, 1.0)
                .unwrap()
                .duration();
            let t3 = flextraj_profile::Profile::new(kind, scaled(eta, 3.0), 1.0)
                .unwrap()
                .duration();
            assert!((t1 / t3 - 3.0).abs() < 1e-12, "{kind}: {t1} / {t3}");
        }
    }

    #[test]
    fn largest_scale_power_law() {
        // r(c) = 0.3 c³: the root of r = 1 is c = (1/0.3)^(1/3).
        let settings = ScaleSettings {
            tolerance: 1e-9,
            ..Default::default()
        };
        let r = largest_scale(1.0, 2.0, &settings, |c| 0.3 * c * c * c);
        assert_eq!(r.outcome, ScaleOutcome::Found);
        assert!((r.c - (1.0f64 / 0.3).powf(1.0 / 3.0)).abs() < 1e-8);
        assert!(r.ratio <= 1.0);
        assert!(!r.non_monotone);
        assert!(r.evaluations < 10, "{} evaluations", r.evaluations);
    }

    #[test]
    fn largest_scale_floor_and_infeasible() {
        // A static floor of 0.9 plus a quartic: still feasible, root where c⁴ = 0.1 / 5.
        let settings = ScaleSettings {
            tolerance: 1e-9,
            ..Default::default()
        };
        let r = largest_scale(10.0, 2.5, &settings, |c| 0.9 + 5.0 * c.powi(4));
        assert_eq!(r.outcome, ScaleOutcome::Found);
        assert!((r.c - (0.1f64 / 5.0).powf(0.25)).abs() < 1e-7, "{}", r.c);
        // A floor above 1: infeasible at every scale.
        let r = largest_scale(1.0, 2.5, &settings, |c| 1.2 + c * c);
        assert_eq!(r.outcome, ScaleOutcome::Infeasible);
        assert_eq!(r.c, 0.0);
    }

    #[test]
    fn largest_scale_bump_is_bracketed() {
        // Non-monotone: r rises above 1 near c = 1, dips below it, then rises again. Whatever
        // root is found, r there is within the tolerance band below 1.
        let settings = ScaleSettings {
            tolerance: 1e-6,
            ..Default::default()
        };
        let f = |c: f64| 0.5 * c * c + 0.8 * (-(c - 1.0).powi(2) * 50.0).exp();
        let r = largest_scale(0.5, 2.0, &settings, f);
        assert!(matches!(
            r.outcome,
            ScaleOutcome::Found | ScaleOutcome::Bracketed
        ));
        assert!(f(r.c) <= 1.0 && f(r.c) >= 1.0 - 1e-5, "r = {}", f(r.c));
    }
}
