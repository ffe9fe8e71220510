//! Stage 4 — the search over shapes: Nelder–Mead in the three shape coordinates, from several
//! starts.
//!
//! The objective F(x) = T_f(η*(x)) (η*(x): the shape x scaled to its largest feasible scale) is
//! continuous but only piecewise smooth: it has kinks where the binding channel or instant
//! changes, and its minimum often lies on the boundary of the domain (a hold of zero length).
//! A derivative-free simplex method is at home there; it needs no gradient of a maximum over
//! time. The simplex is kept inside the domain (trial points are projected onto it), and every
//! run is restarted once from its result with a fresh simplex, the usual cure for a simplex
//! that collapsed early.
//!
//! [`halton`] supplies the deterministic, well-spread points from which the starts are chosen.
//!
//! # Why hand-written
//!
//! argmin (0.11) has a Nelder–Mead. Both were run on the optimiser's own objective (the fast
//! estimate of T_f at the largest feasible scale) for the three shipped cases, from η₀ and four
//! Halton starts, each a run and a restart with a quarter step, argmin from the same initial
//! simplices and stopped by its only rule, the spread of the vertex values (standard
//! deviation below 1e-6 T_f):
//!
//! - Results: the same T_f to within the objective's own resolution (its scale search stops
//!   at 1e-5 in the ratio): case 1 11.32719–11.32723 s here, 11.32719–11.32721 s with argmin;
//!   case 2 13.0263–13.0296 s and 13.0264–13.0276 s; case 3 14.94308 s and 14.94307–14.94310 s.
//! - Evaluations per start: 149–346 here, 64–231 with argmin. The difference is the stopping
//!   rule, not the method: without its vertex test this search takes 56–105 on case 1. With
//!   the spread at 1e-7 T_f argmin never stops (917–1602 evaluations, the budget), as the
//!   objective is resolved only to about 1e-6. Time per start 0.02–0.14 s for both: the
//!   evaluations are the cost.
//! - Fit: argmin has no domain (its simplex leaves the box, so the projection must move into
//!   the cost, which is then flat outside); its cost function takes `&self`, so the objective's
//!   warm-started scale search and scratch would sit in a `RefCell`; its points are `Vec<f64>`
//!   (allocating in the loop) or nalgebra ≤ 0.34 (the workspace uses 0.35); 4 more crates.
//! - A switch changes the optimiser's results in their last digits, and with them the output
//!   of `flextraj optimize`, for no shorter T_f.
//!
//! So the method stays here, in about 130 lines.

/// Settings of one Nelder–Mead run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimplexSettings {
    /// Initial edge lengths of the simplex along each coordinate.
    pub step: [f64; 3],
    /// Stop when the simplex's values agree to this relative spread and its vertices to
    /// `x_tolerance`.
    pub f_tolerance: f64,
    /// Stop when every vertex is within this fraction of `step` (per coordinate) of the best.
    pub x_tolerance: f64,
    /// Most objective evaluations in one run.
    pub max_evaluations: usize,
}

/// The result of [`nelder_mead`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimplexResult {
    /// Best point.
    pub x: [f64; 3],
    /// Its value.
    pub f: f64,
    /// Iterations (reflections, expansions, contractions, shrinks).
    pub iterations: usize,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Whether the tolerances were met (else the budget ran out).
    pub converged: bool,
}

/// Minimises `f` over a convex domain from `x0` by the Nelder–Mead method with the standard
/// coefficients (reflection 1, expansion 2, contraction ½, shrink ½). `project` maps a point to
/// the nearest point of the domain; every trial point is projected. `f` may return +∞ for a
/// point it cannot evaluate.
pub fn nelder_mead(
    x0: [f64; 3],
    project: impl Fn([f64; 3]) -> [f64; 3],
    settings: &SimplexSettings,
    mut f: impl FnMut(&[f64; 3]) -> f64,
) -> SimplexResult {
    let clamp = &project;
    let mut evaluations = 0;
    let mut eval = |x: &[f64; 3], evaluations: &mut usize| {
        *evaluations += 1;
        let v = f(x);
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    };
    let x0 = clamp(x0);
    let mut simplex = [x0; 4];
    for (i, vertex) in simplex.iter_mut().enumerate().skip(1) {
        let k = i - 1;
        // Step along axis k, to the side where the domain has room.
        let mut up = *vertex;
        up[k] += settings.step[k];
        let up = clamp(up);
        *vertex = if (up[k] - x0[k]).abs() >= 0.5 * settings.step[k] {
            up
        } else {
            let mut down = x0;
            down[k] -= settings.step[k];
            clamp(down)
        };
    }
    let mut values = [0.0; 4];
    for (v, x) in values.iter_mut().zip(&simplex) {
        *v = eval(x, &mut evaluations);
    }
    let mut iterations = 0;
    let mut converged = false;
    while evaluations < settings.max_evaluations {
        // Order the vertices by value.
        let mut idx = [0, 1, 2, 3];
        idx.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
        simplex = idx.map(|i| simplex[i]);
        values = idx.map(|i| values[i]);
        let (best, worst) = (values[0], values[3]);
        let spread = (worst - best).abs() <= settings.f_tolerance * best.abs().max(1e-300);
        let small = simplex[1..].iter().all(|x| {
            x.iter()
                .zip(&simplex[0])
                .zip(&settings.step)
                .all(|((a, b), h)| (a - b).abs() <= settings.x_tolerance * h)
        });
        if spread && small {
            converged = true;
            break;
        }
        iterations += 1;
        let centroid: [f64; 3] =
            std::array::from_fn(|k| (simplex[0][k] + simplex[1][k] + simplex[2][k]) / 3.0);
        let along = |t: f64| {
            clamp(std::array::from_fn(|k| {
                centroid[k] + t * (simplex[3][k] - centroid[k])
            }))
        };
        let xr = along(-1.0);
        let fr = eval(&xr, &mut evaluations);
        if fr < values[0] {
            let xe = along(-2.0);
            let fe = eval(&xe, &mut evaluations);
            (simplex[3], values[3]) = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < values[2] {
            (simplex[3], values[3]) = (xr, fr);
        } else {
            // Contract outside (towards the reflected point) or inside.
            let (xc, fc) = if fr < values[3] {
                let xc = along(-0.5);
                (xc, eval(&xc, &mut evaluations))
            } else {
                let xc = along(0.5);
                (xc, eval(&xc, &mut evaluations))
            };
            if fc < values[3].min(fr) {
                (simplex[3], values[3]) = (xc, fc);
            } else {
                for i in 1..4 {
                    simplex[i] = std::array::from_fn(|k| {
                        simplex[0][k] + 0.5 * (simplex[i][k] - simplex[0][k])
                    });
                    values[i] = eval(&simplex[i], &mut evaluations);
                }
            }
        }
    }
    let best = (0..4)
        .min_by(|&a, &b| values[a].total_cmp(&values[b]))
        .unwrap_or(0);
    SimplexResult {
        x: simplex[best],
        f: values[best],
        iterations,
        evaluations,
        converged,
    }
}

/// Point `index` (from 1) of the three-dimensional Halton sequence (bases 2, 3, 5), in [0, 1)³.
pub fn halton(index: u64) -> [f64; 3] {
    [2, 3, 5].map(|base| radical_inverse(index, base))
}

/// The van der Corput radical inverse of `index` in `base`.
fn radical_inverse(mut index: u64, base: u64) -> f64 {
    let inv = 1.0 / base as f64;
    let (mut result, mut scale) = (0.0, inv);
    while index > 0 {
        result += (index % base) as f64 * scale;
        index /= base;
        scale *= inv;
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nelder_mead_finds_a_quadratic_minimum() {
        let settings = SimplexSettings {
            step: [0.5; 3],
            f_tolerance: 1e-12,
            x_tolerance: 1e-7,
            max_evaluations: 2000,
        };
        let f = |x: &[f64; 3]| {
            1.0 + (x[0] - 1.0).powi(2)
                + 3.0 * (x[1] + 0.5).powi(2)
                + 0.2 * (x[2] - 2.0).powi(2)
                + 0.5 * (x[0] - 1.0) * (x[1] + 0.5)
        };
        let r = nelder_mead([0.0; 3], |x| x.map(|v| v.clamp(-5.0, 5.0)), &settings, f);
        assert!(r.converged);
        for (x, e) in r.x.iter().zip([1.0, -0.5, 2.0]) {
            assert!((x - e).abs() < 1e-4, "{:?}", r.x);
        }
    }

    #[test]
    fn nelder_mead_respects_the_box() {
        let settings = SimplexSettings {
            step: [0.5; 3],
            f_tolerance: 1e-12,
            x_tolerance: 1e-8,
            max_evaluations: 2000,
        };
        // Unconstrained minimum at (3, 3, 3), outside the box [−1, 1]³.
        let f = |x: &[f64; 3]| x.iter().map(|v| (v - 3.0).powi(2)).sum::<f64>();
        let r = nelder_mead([0.0; 3], |x| x.map(|v| v.clamp(-1.0, 1.0)), &settings, f);
        for x in r.x {
            assert!((x - 1.0).abs() < 1e-6, "{:?}", r.x);
        }
    }

    #[test]
    fn halton_points_are_the_radical_inverses() {
        assert_eq!(halton(1), [0.5, 1.0 / 3.0, 0.2]);
        let p = halton(6); // 6 = 110₂ = 20₃ = 11₅
        assert!((p[0] - 0.375).abs() < 1e-15);
        assert!((p[1] - 2.0 / 9.0).abs() < 1e-15);
        assert!((p[2] - 6.0 / 25.0).abs() < 1e-15);
    }
}
