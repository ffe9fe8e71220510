//! The minimum-time motion over path shapes: the joint-space path between fixed end
//! configurations is a clamped B-spline ([`crate::bspline`]) whose interior control points are
//! free, optimised together with the free-form time law ([`crate::optimize::free`]) for the
//! shortest T_f under every limit of the problem and the joint position limits of the model.
//!
//! # Method
//!
//! Two nested levels.
//!
//! - **Inner: the time law of one path.** For a candidate path the path dynamics are fitted
//!   ([`Feedforward::with_path`]) and the shortest free-form law along it is solved by
//!   sequential linear programming ([`optimize_free`]), warm-started from the best law found so
//!   far, on a coarse grid of `search_intervals` intervals. Its T_f — exact, every limit held in
//!   continuous time and at the samples — is the merit of the path. A path whose static terms
//!   break a limit, or on which the solve fails, counts as infeasible.
//! - **Outer: the shape.** The variables are the interior control points. Each outer step
//!   linearises every near-active limit at the check points of the current best law in the
//!   control points (forward differences, one path-dynamics fit per coordinate, in parallel)
//!   and in the law's speed, and solves the linear programme "run the same law as much faster
//!   as possible, control points within a box trust region and the joint limits"
//!   (`linearise.rs`, Clarabel). The moved path's law is then re-solved by the inner level; the
//!   step is kept only when T_f falls, and the trust radius grows after a step that achieves
//!   half its predicted gain and shrinks after a rejected one. The search stops when the radius
//!   falls below 2 % of its first value or the budget of inner solves is spent. Every iterate
//!   is an exactly verified motion, so the best one seen is always a valid answer.
//!
//!   Derivative-free alternatives were tried first: a separable CMA-ES on the same 35
//!   coordinates (population 10, first spread 0.05 rad) found no shorter motion on case 1 in 40
//!   inner solves — the optimum of the time law rides several limits at once, so a random
//!   direction almost always breaks one of them; the linearised step found 13.6 % in 12.
//! - **Joint limits.** Every candidate's control points are projected into the model's joint
//!   box [lower, upper]: by the convex-hull property the whole path then stays within the
//!   limits for every λ, with no check needed along λ (a sufficient condition).
//! - **Collision keep-outs** (`keepout.rs`, when the scenario's `[geometry]` checks pairs).
//!   No checked pair may come closer than its clearance anywhere along the result, checked
//!   continuously in λ. Each outer step adds to its programme the signed distance of every
//!   checked pair, linearised in the control points at 48 uniform check points in λ, at the
//!   λ where each pair was closest and where earlier candidates failed: a margin that could
//!   fall within 5 cm of its aim (clearance + the check's tolerance + 1 mm) inside the trust
//!   region must stay above the aim (or, already below it, may not shrink). Every candidate
//!   then passes the certified continuous check ([`crate::geometry::Geometry::path_clearance`])
//!   before its time law is solved; one that fails is refused, its λ added to the check
//!   points, the radius shrunk. A start path that collides (or comes too close) is first
//!   pushed out by phase 1: the shortest step that raises the smallest linearised margin to
//!   its aim (a small quadratic programme), repeated until the continuous check certifies the
//!   path; that path, however long its motion, is then the start of the search, and the
//!   result is the best certified path (the fixed path, colliding, is no answer). End
//!   configurations within a checked pair's clearance are refused first: only the interior of
//!   the path moves.
//! - **Final solve.** The best path is solved again at the scenario's M, warm-started from its
//!   coarse law, and kept only if it is shorter than the fixed path's own free-form optimum at
//!   that M (the caller's `fixed_duration`); otherwise the start path is the answer. The
//!   result is therefore never longer than the fixed path's optimum.
//!
//! # Measured (the three cases of section 6.1, 7 control points, search M = 60, final M = 300)
//!
//! | case | fixed path (free-form law) | free path | gain | inner solves | linearisations |
//! |---|---|---|---|---|---|
//! | 1: free base, τ_m | 9.3475 s | 7.2761 s | 22.2 % | 30 | 29 (1 044 fits) |
//! | 2: + \|q̇\| ≤ 0.1 rad/s | 11.9587 s | 9.7095 s | 18.8 % | 19 | 18 (648 fits) |
//! | 3: controlled base | 11.2420 s | 8.8321 s | 21.4 % | 29 | 28 (1 008 fits) |
//!
//! 13–29 s of CPU per case for the whole command (2 cores at load ≈ 10). At the optimum almost
//! every motor limit binds (≥ 99.8 %), and case 3's base force f_z too: the path spreads the
//! work over joints that the line left idle.
//!
//! The start path is the fixed path itself when it is a line (reproduced exactly by control
//! points at the Greville abscissae), else control points sampled on it at the Greville
//! abscissae (close, not exact; the final comparison keeps the guarantee).

use crate::bspline::BSplinePath;
use crate::feedforward::Feedforward;
use crate::optimize::constraints::Constraints;
use crate::optimize::free::{optimize_free, FreeEvaluations, FreeSettings, FreeSolution};
use crate::optimize::Problem;
use crate::scenario::BaseMode;
use crate::Error;
use flextraj_dynamics::Model;
use flextraj_profile::{Limits, Profile};
use std::sync::Arc;

mod keepout;
mod linearise;
pub mod spec;

/// Which path an optimisation uses: the scenario's own, or a path of free shape between its
/// end configurations (`--path`, and `path` of a sweep's `[optimize]`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PathShape {
    /// The scenario's path.
    #[default]
    Fixed,
    /// A B-spline of free shape ([`optimize_path`]).
    Free,
}

impl PathShape {
    /// The name used on the command line, in sweep files and in Python.
    pub fn as_str(self) -> &'static str {
        match self {
            PathShape::Fixed => "fixed",
            PathShape::Free => "free",
        }
    }
}

impl std::str::FromStr for PathShape {
    type Err = Error;

    fn from_str(text: &str) -> Result<PathShape, Error> {
        match text {
            "fixed" => Ok(PathShape::Fixed),
            "free" => Ok(PathShape::Free),
            _ => Err(Error::Invalid {
                item: "path".into(),
                value: format!("'{text}'"),
                expected: "fixed or free".into(),
            }),
        }
    }
}

/// Settings of [`optimize_path`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathSettings {
    /// Number of control points of the B-spline (the two end points fixed, the rest free).
    pub control_points: usize,
    /// Degree of the B-spline (≥ 5: C⁴).
    pub degree: usize,
    /// Snap intervals M of the inner solves during the search.
    pub search_intervals: usize,
    /// Most inner solves during the search (the start path's included).
    pub max_evaluations: usize,
    /// First trust radius of the control points, rad.
    pub step: f64,
}

impl Default for PathSettings {
    fn default() -> Self {
        Self {
            control_points: 7,
            degree: 5,
            search_intervals: 60,
            max_evaluations: 40,
            step: 0.05,
        }
    }
}

impl PathSettings {
    /// Checks every setting; the error names the first one out of range.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |item: &str, value: String, expected: String| {
            Err(Error::Invalid {
                item: item.into(),
                value,
                expected,
            })
        };
        if !(crate::bspline::MIN_DEGREE..=crate::bspline::MAX_DEGREE).contains(&self.degree) {
            return bad(
                "path degree",
                self.degree.to_string(),
                format!(
                    "{} to {} (C⁴ needs degree ≥ 5)",
                    crate::bspline::MIN_DEGREE,
                    crate::bspline::MAX_DEGREE
                ),
            );
        }
        if self.control_points < self.degree + 1 {
            return bad(
                "path control points",
                self.control_points.to_string(),
                format!(
                    "at least {} for degree {} (the two ends fixed, the rest free)",
                    self.degree + 1,
                    self.degree
                ),
            );
        }
        if self.control_points > 64 {
            return bad(
                "path control points",
                self.control_points.to_string(),
                "at most 64".into(),
            );
        }
        if self.search_intervals == 0 {
            return bad("search intervals", "0".into(), "at least 1".into());
        }
        if self.max_evaluations == 0 {
            return bad(
                "path evaluations",
                "0".into(),
                "at least 1 (the start path)".into(),
            );
        }
        if !(self.step.is_finite() && self.step > 0.0) {
            return bad(
                "path step",
                self.step.to_string(),
                "a finite spread > 0 rad".into(),
            );
        }
        Ok(())
    }
}

/// What the path optimiser needs of the problem.
pub struct PathProblem<'a> {
    /// The robot.
    pub model: &'a Model,
    /// The base mode the dynamics are fitted for.
    pub mode: BaseMode,
    /// The limits.
    pub constraints: &'a Constraints,
    /// Joint position limits, rad (URDF `<limit>`), one per joint.
    pub lower: &'a [f64],
    /// Upper joint position limits, rad.
    pub upper: &'a [f64],
    /// Control rate, Hz.
    pub rate: f64,
    /// The scenario's η (only carried into the inner problems).
    pub eta: Limits,
    /// A goal pose instead of a fixed end configuration: the end may move along the arm's
    /// self-motion (the null space of the frame's Jacobian), projected back onto the pose by
    /// [`crate::ik::solve`] after every step.
    pub goal: Option<(crate::ik::IkFrame, flextraj_dynamics::Transform)>,
    /// The collision model: when its check is on, no checked pair may come closer than its
    /// clearance anywhere along the result (module doc, "Collision keep-outs").
    pub geometry: Option<&'a crate::geometry::Geometry>,
}

/// One generation of the search, in `summary.json`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Generation {
    /// Inner solves so far.
    pub evaluations: usize,
    /// Best T_f so far on the search grid, s.
    #[serde(rename = "best_T_f")]
    pub best_t_f: f64,
    /// Step size of the search, rad.
    pub step: f64,
}

/// The result of [`optimize_path`].
#[derive(Clone, Debug)]
pub struct PathSolution {
    /// The optimised path (the start path when no shorter motion was found).
    pub path: BSplinePath,
    /// The start path.
    pub initial_path: BSplinePath,
    /// The feedforward of `path`.
    pub feedforward: Feedforward,
    /// The free-form law along `path` at the final M, with its plan.
    pub free: FreeSolution,
    /// Whether `path` differs from the start path (a shorter motion was found).
    pub improved: bool,
    /// T_f of the start path on the search grid, s.
    pub start_search_duration: f64,
    /// T_f of the best path on the search grid, s.
    pub best_search_duration: f64,
    /// Inner solves during the search.
    pub evaluations: usize,
    /// Of which infeasible or failed.
    pub infeasible: usize,
    /// Work of the inner solves (summed).
    pub inner: FreeEvaluations,
    /// Linear programmes of the inner solves (summed).
    pub inner_iterations: usize,
    /// The search, generation by generation.
    pub history: Vec<Generation>,
    /// Largest control-point offset from the start path, rad.
    pub largest_offset: f64,
    /// Linearisations of the limits in the control points.
    pub linearisations: usize,
    /// Path-dynamics fits for them (one per free coordinate and linearisation).
    pub fits: usize,
    /// The certified clearance of `path` (`None` without checked pairs).
    pub clearance: Option<crate::geometry::Clearance>,
    /// The certified clearance of the start path (`None` without checked pairs).
    pub start_clearance: Option<crate::geometry::Clearance>,
    /// Phase-1 steps (linear programmes) spent pushing a colliding start path out of
    /// collision (0 when it was clear).
    pub phase1_steps: usize,
    /// Steps refused by the continuous collision check.
    pub collision_rejections: usize,
}

/// Refuses end configurations of `start` that leave a checked pair of `geometry` closer than
/// its clearance (nothing to refuse when the check is off): no path between them can be
/// clear. The error names the keep-out (or the pair), the end, the distance and the clearance.
pub fn check_keep_out_ends(
    geometry: &crate::geometry::Geometry,
    start: &BSplinePath,
) -> Result<(), Error> {
    match keepout::checked_pairs(geometry) {
        Some(pairs) => keepout::check_ends(geometry, &pairs, start),
        None => Ok(()),
    }
}

/// One inner solve: the free-form law along the path of control points `points`.
fn solve(
    problem: &PathProblem,
    shape: &BSplinePath,
    points: &[f64],
    warm: &Profile,
    intervals: usize,
) -> Option<(BSplinePath, Feedforward, FreeSolution)> {
    let path = shape.with_points_flat(points).ok()?;
    let ff = Feedforward::with_path(problem.model, Arc::new(path.clone()), problem.mode).ok()?;
    let p = Problem {
        feedforward: &ff,
        constraints: problem.constraints,
        initial: problem.eta,
    };
    let settings = FreeSettings {
        intervals,
        rate: problem.rate,
        ..FreeSettings::default()
    };
    let s = optimize_free(&p, &settings, warm).ok()?;
    Some((path, ff, s))
}

/// The shortest motion over path shapes from `start` (module doc): `warm` is the free-form
/// optimum along the start path, `fixed_duration` its T_f at the final `intervals`.
///
/// Errors: invalid settings, a start path whose control points leave the joint limits, a start
/// path on which the inner solve fails, end configurations within a checked pair's clearance
/// ([`check_keep_out_ends`]), a colliding start path that phase 1 cannot clear.
pub fn optimize_path(
    problem: &PathProblem,
    settings: &PathSettings,
    start: &BSplinePath,
    warm: &Profile,
    fixed: (&Feedforward, &FreeSolution),
    intervals: usize,
) -> Result<PathSolution, Error> {
    settings.validate()?;
    let dof = crate::path::Path::dof(start);
    let n = start.len();
    let (lower, upper) = (problem.lower, problem.upper);
    if let (false, excess) = start.hull_within(lower, upper) {
        return Err(Error::Invalid {
            item: "start path".into(),
            value: format!("control points {excess:.3e} rad beyond the joint limits"),
            expected: "end configurations within the model's joint limits".into(),
        });
    }
    let last = if problem.goal.is_some() { n } else { n - 1 };
    let free: Vec<usize> = (dof..last * dof).collect();
    let x0: Vec<f64> = start.points_flat().to_vec();
    let m_s = settings.search_intervals;
    let mut evaluations = 0usize;
    let mut infeasible = 0usize;
    let mut inner = FreeEvaluations::default();
    let mut inner_iterations = 0usize;
    let add = |s: &FreeSolution, inner: &mut FreeEvaluations, it: &mut usize| {
        inner.check_points += s.evaluations.check_points;
        inner.linearisations += s.evaluations.linearisations;
        inner.exact += s.evaluations.exact;
        inner.sampled += s.evaluations.sampled;
        *it += s.iterations;
    };
    // Collision keep-outs: the checked pairs, the start path's certified clearance.
    let keep = problem
        .geometry
        .and_then(|g| keepout::checked_pairs(g).map(|pairs| (g, pairs)));
    let bspline = |pts: &[f64]| {
        start.with_points_flat(pts).map_err(|e| Error::Invalid {
            item: "path of free shape".into(),
            value: e.to_string(),
            expected: "a valid B-spline".into(),
        })
    };
    let certify = |pts: &[f64]| -> Result<Option<keepout::Certified>, Error> {
        match &keep {
            None => Ok(None),
            Some((g, _)) => keepout::certify(g, &bspline(pts)?).map(Some),
        }
    };
    if let Some((g, pairs)) = &keep {
        keepout::check_ends(g, pairs, start)?;
    }
    let start_certified = certify(&x0)?;
    let start_clear = start_certified.as_ref().is_none_or(|c| c.margin >= 0.0);
    let mut x = x0.clone();
    let mut certified = start_certified.clone();
    let mut extra: Vec<f64> = Vec::new();
    let mut phase1_steps = 0usize;
    let mut collision_rejections = 0usize;
    // Phase 1 (a colliding start path): maximise the smallest keep-out margin until the
    // continuous check certifies the path (module doc).
    if let (false, Some((g, pairs)), Some(mut cur)) = (start_clear, &keep, certified.clone()) {
        let interior: Vec<usize> = (dof..(n - 1) * dof).collect();
        let mut radius = settings.step;
        let most = 4 * settings.max_evaluations.max(10);
        while cur.margin < 0.0 && phase1_steps < most && radius > settings.step * 1e-3 {
            phase1_steps += 1;
            let ls = keepout::lambdas(&cur, &extra);
            let rows = keepout::linearise(g, pairs, start, &x, &interior, &ls, radius)?;
            let Some(x_new) = keepout::phase1_step(problem, &rows, &x, &interior, radius) else {
                radius *= 0.3;
                continue;
            };
            let c = keepout::certify(g, &bspline(&x_new)?)?;
            if c.margin > cur.margin {
                x = x_new;
                cur = c;
                radius = (radius * 1.5).min(settings.step * 8.0);
            } else {
                if extra.len() < 64 {
                    extra.push(c.lambda);
                }
                radius *= 0.5;
            }
        }
        if cur.margin < 0.0 {
            let p = cur
                .clearance
                .pairs
                .iter()
                .filter(|p| p.check)
                .min_by(|a, b| (a.distance - a.clearance).total_cmp(&(b.distance - b.clearance)));
            let what = p.map_or_else(String::new, |p| {
                format!(
                    "pair '{}'–'{}' at distance {:.6} m (clearance {} m) near λ = {:.4}",
                    p.a, p.b, p.distance, p.clearance, p.lambda
                )
            });
            return Err(Error::Invalid {
                item: "free path".into(),
                value: format!(
                    "still in collision after {phase1_steps} steps out of the start path's \
                     collision: {what}"
                ),
                expected: "a collision-free path between the end configurations near the \
                           start path (a keep-out the motion can pass around, ends clear of \
                           every keep-out)"
                    .into(),
            });
        }
        certified = Some(cur);
    }
    let first = solve(problem, start, &x, warm, m_s).ok_or_else(|| Error::Invalid {
        item: if start_clear {
            "start path".into()
        } else {
            "first collision-free path".into()
        },
        value: "no feasible free-form time law".into(),
        expected: "a path along which the limits can be met".into(),
    })?;
    evaluations += 1;
    add(&first.2, &mut inner, &mut inner_iterations);
    let start_search_duration = first.2.duration;
    let mut best = (start_search_duration, first.2.profile.clone());

    // Sequential linear programming on the control points (module doc).
    let mut radius = settings.step;
    let mut history = vec![Generation {
        evaluations,
        best_t_f: best.0,
        step: radius,
    }];
    let mut linearisations = 0usize;
    let mut fits = 0usize;
    while evaluations < settings.max_evaluations && radius > settings.step * 0.02 {
        linearisations += 1;
        let rows = match (&keep, &certified) {
            (Some((g, pairs)), Some(c)) => {
                let ls = keepout::lambdas(c, &extra);
                keepout::linearise(g, pairs, start, &x, &free, &ls, radius)?
            }
            _ => Vec::new(),
        };
        let stepped = linearise::step(
            problem,
            start,
            &x,
            &free,
            &best.1,
            radius,
            1.0 - 1e-5,
            &rows,
            &mut fits,
        );
        let Some((mut x_new, delta)) = stepped else {
            radius *= 0.3;
            continue;
        };
        if let Some((frame, target)) = &problem.goal {
            // Back onto the goal pose from the moved end configuration.
            let end = &x_new[(n - 1) * dof..];
            match crate::ik::solve(
                problem.model,
                frame,
                target,
                end,
                &crate::ik::IkSettings::default(),
            ) {
                Ok(s) => x_new[(n - 1) * dof..].copy_from_slice(&s.q),
                Err(_) => {
                    radius *= 0.3;
                    continue;
                }
            }
        }
        if delta <= 1e-7 {
            radius *= 0.3;
            continue;
        }
        // The continuous collision check before the inner solve.
        let c_new = certify(&x_new)?;
        if let Some(c) = &c_new {
            if c.margin < 0.0 {
                collision_rejections += 1;
                if extra.len() < 64 {
                    extra.push(c.lambda);
                }
                radius *= 0.4;
                continue;
            }
        }
        let solved = solve(problem, start, &x_new, &best.1, m_s);
        evaluations += 1;
        match solved {
            Some((_, _, s)) if s.duration < best.0 => {
                add(&s, &mut inner, &mut inner_iterations);
                let gain = best.0 / s.duration - 1.0;
                let quality = gain / delta;
                x = x_new;
                certified = c_new;
                best = (s.duration, s.profile);
                if quality > 0.5 {
                    radius = (radius * 1.5).min(settings.step * 8.0);
                } else if quality < 0.1 {
                    radius *= 0.5;
                }
            }
            Some((_, _, s)) => {
                add(&s, &mut inner, &mut inner_iterations);
                radius *= 0.4;
            }
            None => {
                infeasible += 1;
                radius *= 0.4;
            }
        }
        history.push(Generation {
            evaluations,
            best_t_f: best.0,
            step: radius,
        });
    }
    let best_y = x;
    let best_search_duration = best.0;
    let (fixed_ff, fixed_free) = fixed;
    let mut outcome = None;
    if !start_clear {
        // The start path collides: the certified path found is the answer, however long.
        let (path, ff, s) =
            solve(problem, start, &best_y, &best.1, intervals).ok_or_else(|| Error::Invalid {
                item: "free path".into(),
                value: format!(
                    "no feasible free-form time law on {intervals} intervals along the \
                     collision-free path"
                ),
                expected: "a path along which the limits can be met".into(),
            })?;
        add(&s, &mut inner, &mut inner_iterations);
        outcome = Some((path, ff, s));
    } else if best_search_duration < start_search_duration {
        let pts = best_y;
        if let Some((path, ff, s)) = solve(problem, start, &pts, &best.1, intervals) {
            add(&s, &mut inner, &mut inner_iterations);
            if s.duration < fixed_free.duration {
                outcome = Some((path, ff, s));
            }
        }
    }
    let improved = outcome.is_some();
    if !improved {
        certified = start_certified.clone();
    }
    let (path, feedforward, free) =
        outcome.unwrap_or_else(|| (start.clone(), fixed_ff.clone(), fixed_free.clone()));
    let largest_offset = path
        .points_flat()
        .iter()
        .zip(start.points_flat())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    Ok(PathSolution {
        path,
        initial_path: start.clone(),
        feedforward,
        free,
        improved,
        start_search_duration,
        best_search_duration,
        evaluations,
        infeasible,
        inner,
        inner_iterations,
        history,
        largest_offset,
        linearisations,
        fits,
        clearance: certified.map(|c| c.clearance),
        start_clearance: start_certified.map(|c| c.clearance),
        phase1_steps,
        collision_rejections,
    })
}
