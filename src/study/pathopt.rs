//! `optimize --path free`: the shortest motion over path shapes ([`crate::pathopt`]) between the
//! scenario's end configurations, with the free-form time law, warm-started from the fixed
//! path's free-form optimum ([`super::optimize_free_law`]).

use super::free::{FreeOutcome, FreeSummary};
use super::optimize::{OptimizeOptions, SampledSummary};
use super::plan::{binding, peak_tables, PeakEntry, PeakTables};
use crate::bspline::BSplinePath;
use crate::geometry::Clearance;
use crate::optimize::free::FreeEvaluations;
use crate::optimize::Progress;
use crate::path::{Jet, Path};
use crate::pathopt::{optimize_path, Generation, PathProblem, PathSettings, PathSolution};
use crate::scenario::{BaseMode, PlanLimits, Scenario, ScenarioPath};
use crate::Error;
use serde::Serialize;

/// The joint position limits along the optimised path, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointLimitSummary {
    /// Lower limits, rad (URDF `<limit>`).
    pub lower: Vec<f64>,
    /// Upper limits, rad.
    pub upper: Vec<f64>,
    /// Smallest distance of any control point to its joint's limits, rad (the convex-hull
    /// bound: the path keeps at least this distance for every λ).
    pub control_point_margin: f64,
}

/// The outer search, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PathSearchSummary {
    /// The method.
    pub method: &'static str,
    /// Snap intervals of the inner solves during the search.
    pub search_intervals: usize,
    /// Inner solves (whole free-form optimisations) during the search.
    pub evaluations: usize,
    /// Of which infeasible.
    pub infeasible: usize,
    /// Accepted path steps.
    pub generations: usize,
    /// Linear programmes over all inner solves.
    pub inner_linear_programmes: usize,
    /// Constraint evaluations over all inner solves.
    pub inner_constraint_evaluations: FreeEvaluations,
    /// T_f of the start path on the search grid, s.
    #[serde(rename = "T_f_start_search")]
    pub t_f_start_search: f64,
    /// T_f of the best path on the search grid, s.
    #[serde(rename = "T_f_best_search")]
    pub t_f_best_search: f64,
    /// Best T_f generation by generation.
    pub history: Vec<Generation>,
    /// Linearisations of the limits in the control points.
    pub linearisations: usize,
    /// Path-dynamics fits for them.
    pub path_dynamics_fits: usize,
    /// Phase-1 steps that pushed a colliding start path out of collision (0: it was clear).
    pub phase1_steps: usize,
    /// Steps refused by the continuous collision check.
    pub collision_rejections: usize,
}

/// How close to its clearance the closest checked pair of the result must come for the
/// keep-outs to count as binding, m.
pub const CLEARANCE_BINDING: f64 = 0.01;

/// The clearance of the start path and of the result, in `summary.json`: every measured pair's
/// smallest distance along each path, continuous in λ (certified to `tolerance`), with λ and
/// the time along each path's own law.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PathClearanceSummary {
    /// Whether the checked pairs constrained the search (`[geometry] check` on, pairs checked).
    pub checked: bool,
    /// The start path's clearance, timed by the fixed path's free-form optimum.
    pub start: Clearance,
    /// The result's clearance, timed by its law.
    pub result: Clearance,
    /// Smallest distance − clearance over the checked pairs along the start path, m
    /// (negative: it collides or comes too close; `None` without checked pairs).
    pub start_margin: Option<f64>,
    /// The same along the result, m.
    pub result_margin: Option<f64>,
    /// Whether a keep-out binds at the optimum: the result's smallest margin below
    /// [`CLEARANCE_BINDING`].
    pub binds: bool,
}

fn checked_margin(c: &Clearance) -> Option<f64> {
    c.pairs
        .iter()
        .filter(|p| p.check)
        .map(|p| p.distance - p.clearance)
        .reduce(f64::min)
}

/// `summary.json` of `optimize --path free`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PathSummary {
    /// Scenario name.
    pub scenario: String,
    /// Base mode.
    pub base_mode: BaseMode,
    /// Joint names.
    pub joints: Vec<String>,
    /// `free`.
    pub path: &'static str,
    /// `free`.
    pub time_law: &'static str,
    /// Control rate, Hz.
    pub rate: f64,
    /// The shortest duration, s.
    #[serde(rename = "T_f")]
    pub t_f: f64,
    /// The free-form optimum along the scenario's fixed path, s.
    #[serde(rename = "T_f_fixed_path")]
    pub t_f_fixed_path: f64,
    /// (T_f fixed path − T_f) / T_f fixed path, percent.
    pub gain_over_fixed_path_percent: f64,
    /// Whether a shorter path was found (else the fixed path is the answer).
    pub improved: bool,
    /// Snap intervals M of the result.
    pub intervals: usize,
    /// B-spline degree.
    pub degree: usize,
    /// B-spline control points (two fixed ends included).
    pub control_points: usize,
    /// Largest control-point move from the start path, rad.
    pub largest_control_point_offset: f64,
    /// Exact worst ratio of the result.
    pub worst_ratio: f64,
    /// The binding constraints (with the time at which each binds).
    pub binding: Vec<PeakEntry>,
    /// Every peak with its limit.
    pub peaks: PeakTables,
    /// The discrete motor-model check.
    pub sampled_motor_model: SampledSummary,
    /// Joint position limits.
    pub joint_limits: JointLimitSummary,
    /// The clearance of the start path and of the result (`None` when no pair is measured).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clearance: Option<PathClearanceSummary>,
    /// The outer search.
    pub search: PathSearchSummary,
    /// The fixed path's free-form optimum (the warm start).
    pub fixed_path: FreeSummary,
    /// The goal pose, when the end was given as one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal: Option<GoalSummary>,
    /// The limits (margin applied).
    pub limits: PlanLimits,
    /// Wall time, every stage, s.
    pub wall_time_s: f64,
}

/// The result of [`optimize_free_path`].
pub struct PathOutcome {
    /// The scenario of the result: the input with the optimised path as `[path.bspline]`
    /// (unchanged when no shorter path was found); planning it along the result's time law
    /// gives the result's plan.
    pub scenario: Scenario,
    /// The fixed path's free-form optimum.
    pub fixed: FreeOutcome,
    /// The path optimum.
    pub solution: PathSolution,
    /// The record written as `summary.json`.
    pub summary: PathSummary,
    /// Notes for the user.
    pub warnings: Vec<String>,
}

/// The start B-spline of a scenario's path: the line exactly, any other path through control
/// points sampled on it (module doc of [`crate::pathopt`]).
pub fn start_path(path: &ScenarioPath, settings: &PathSettings) -> Result<BSplinePath, Error> {
    settings.validate()?;
    let (n, p) = (settings.control_points, settings.degree);
    let err = |e: crate::bspline::BSplineError| Error::Invalid {
        item: "path of free shape".into(),
        value: e.to_string(),
        expected: "a valid B-spline".into(),
    };
    match path {
        ScenarioPath::Line(line) => BSplinePath::line(line.start(), &line.end(), n, p).map_err(err),
        ScenarioPath::BSpline(b) => Ok(b.clone()),
        ScenarioPath::Spline(s) => {
            let mut jet = Jet::new(s.dof());
            BSplinePath::through(
                n,
                p,
                |l, out| {
                    s.eval(l, &mut jet);
                    out.copy_from_slice(jet.order(0));
                },
                s.dof(),
            )
            .map_err(err)
        }
    }
}

/// The fixed path's free-form optimum ([`super::optimize_free_law`] at `intervals`), then the shortest
/// motion over path shapes from it ([`crate::pathopt`]).
pub fn optimize_free_path(
    scenario: &Scenario,
    options: &OptimizeOptions,
    intervals: usize,
    settings: &PathSettings,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<PathOutcome, Error> {
    run(scenario, options, intervals, settings, None, on_progress)
}

/// The goal pose of [`optimize_free_path_to_pose`], in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GoalSummary {
    /// `payload` or the link's name.
    pub frame: String,
    /// Position in B, m.
    pub xyz: [f64; 3],
    /// Orientation in B, roll-pitch-yaw, rad.
    pub rpy: [f64; 3],
    /// The end configuration `ik` finds from the start, rad.
    pub ik_end: Vec<f64>,
    /// The end configuration of the result, rad.
    pub end: Vec<f64>,
    /// Position error of the result's end, m.
    pub position_error: f64,
    /// Rotation error of the result's end, rad.
    pub rotation_error: f64,
    /// The free-path optimum with the end fixed at `ik_end`, s.
    #[serde(rename = "T_f_end_fixed_by_ik")]
    pub t_f_end_fixed: f64,
    /// The free-path optimum with the end moving along the self-motion, s.
    #[serde(rename = "T_f_end_on_self_motion")]
    pub t_f_self_motion: f64,
}

/// The shortest motion over path shapes to a goal pose instead of the scenario's last
/// waypoint: [`crate::study::ik`] gives an end configuration from the start, the free path is
/// optimised with that end fixed, and again with the end free to move along the arm's
/// self-motion (kept on the pose); the shorter of the two is the result, so it is never longer
/// than the one with the end fixed by `ik`.
pub fn optimize_free_path_to_pose(
    scenario: &Scenario,
    options: &OptimizeOptions,
    intervals: usize,
    settings: &PathSettings,
    goal: &super::IkOptions,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<PathOutcome, Error> {
    settings.validate()?;
    let ik = super::ik(scenario, goal)?;
    let mut file = scenario.file.clone();
    file.path.bspline = None;
    file.path.waypoints = vec![file.path.waypoints[0].clone(), ik.q.clone()];
    let sc = Scenario::build(file, scenario.origin.clone())?;
    let frame = match &goal.link {
        Some(l) => crate::ik::IkFrame::Link(l.clone()),
        None => crate::ik::IkFrame::Payload,
    };
    let target = flextraj_dynamics::Transform::from_xyz_rpy(
        nalgebra::Vector3::from(goal.xyz),
        nalgebra::Vector3::from(goal.rpy),
    );
    let fixed_end = run(&sc, options, intervals, settings, None, on_progress)?;
    let redundant = run(
        &sc,
        options,
        intervals,
        settings,
        Some((frame.clone(), target)),
        on_progress,
    )?;
    let (t_fixed, t_free) = (fixed_end.summary.t_f, redundant.summary.t_f);
    let mut best = if t_free < t_fixed {
        redundant
    } else {
        fixed_end
    };
    let pts = best.solution.path.points();
    let end = pts[pts.len() - 1].clone();
    let x = crate::ik::frame_pose(&best.scenario.model, &frame, &end)?;
    let position_error = (x.translation() - target.translation()).norm();
    let rotation_error =
        nalgebra::Rotation3::from_matrix(&(target.rotation() * x.rotation().transpose())).angle();
    best.summary.goal = Some(GoalSummary {
        frame: ik.frame.clone(),
        xyz: goal.xyz,
        rpy: goal.rpy,
        ik_end: ik.q,
        end,
        position_error,
        rotation_error,
        t_f_end_fixed: t_fixed,
        t_f_self_motion: t_free,
    });
    Ok(best)
}

fn run(
    scenario: &Scenario,
    options: &OptimizeOptions,
    intervals: usize,
    settings: &PathSettings,
    goal: Option<(crate::ik::IkFrame, flextraj_dynamics::Transform)>,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<PathOutcome, Error> {
    let started = std::time::Instant::now();
    settings.validate()?;
    let lower: Vec<f64> = scenario
        .model
        .chain()
        .joints()
        .iter()
        .map(|j| j.lower)
        .collect();
    let upper: Vec<f64> = scenario
        .model
        .chain()
        .joints()
        .iter()
        .map(|j| j.upper)
        .collect();
    let start = start_path(&scenario.path, settings)?;
    if let (false, excess) = start.hull_within(&lower, &upper) {
        return Err(Error::Invalid {
            item: "path.waypoints".into(),
            value: format!("a start path {excess:.3e} rad beyond the joint limits"),
            expected: "end configurations within the model's joint limits".into(),
        });
    }
    // Ends within a keep-out's clearance: refused before any optimisation.
    crate::pathopt::check_keep_out_ends(&scenario.geometry, &start)?;
    // The start path may collide: phase 1 of the path optimiser moves it out.
    let fixed = super::free::free_law_checked(scenario, options, intervals, false, on_progress)?;
    let base = fixed.summary.base_mode;
    let rate = fixed.summary.rate;
    let ff_fixed =
        crate::feedforward::Feedforward::new(&fixed.scenario.model, &fixed.scenario.path, base)?;
    let problem = PathProblem {
        model: &fixed.scenario.model,
        mode: base,
        constraints: &fixed.constraints,
        lower: &lower,
        upper: &upper,
        rate,
        eta: fixed.scenario.eta,
        goal,
        geometry: Some(&fixed.scenario.geometry),
    };
    let s = optimize_path(
        &problem,
        settings,
        &start,
        &fixed.solution.profile,
        (&ff_fixed, &fixed.solution),
        intervals,
    )?;
    let new_scenario = if s.improved {
        let mut file = fixed.scenario.file.clone();
        let pts = s.path.points();
        file.path.waypoints = vec![pts[0].clone(), pts[pts.len() - 1].clone()];
        file.path.bspline = Some(crate::pathopt::spec::record(&s.path));
        Scenario::build(file, fixed.scenario.origin.clone())?
    } else {
        fixed.scenario.clone()
    };
    let peaks = peak_tables(
        &new_scenario.joint_names,
        &s.free.peaks,
        &new_scenario.limits,
    );
    let margin = s
        .path
        .points()
        .iter()
        .flat_map(|p| {
            p.iter()
                .enumerate()
                .map(|(j, q)| (q - lower[j]).min(upper[j] - q))
                .collect::<Vec<_>>()
        })
        .fold(f64::INFINITY, f64::min);
    let t_fixed = fixed.solution.duration;
    let geometry = &fixed.scenario.geometry;
    let clearance = if geometry.pairs().is_empty() {
        None
    } else {
        let start_c = match &s.start_clearance {
            Some(c) => c.clone(),
            None => geometry.path_clearance(&start)?,
        }
        .with_times(&fixed.solution.profile);
        let result_c = match &s.clearance {
            Some(c) => c.clone(),
            None => geometry.path_clearance(&s.path)?,
        }
        .with_times(&s.free.profile);
        let result_margin = checked_margin(&result_c);
        Some(PathClearanceSummary {
            checked: s.clearance.is_some(),
            start_margin: checked_margin(&start_c),
            result_margin,
            binds: result_margin.is_some_and(|m| m < CLEARANCE_BINDING),
            start: start_c,
            result: result_c,
        })
    };
    let summary = PathSummary {
        scenario: new_scenario.name.clone(),
        base_mode: base,
        joints: new_scenario.joint_names.clone(),
        path: "free",
        time_law: "free",
        rate,
        t_f: s.free.duration,
        t_f_fixed_path: t_fixed,
        gain_over_fixed_path_percent: 100.0 * (t_fixed - s.free.duration) / t_fixed,
        improved: s.improved,
        intervals: s.free.intervals,
        degree: s.path.degree(),
        control_points: s.path.len(),
        largest_control_point_offset: s.largest_offset,
        worst_ratio: s.free.worst.ratio,
        binding: binding(&peaks),
        peaks,
        sampled_motor_model: SampledSummary::new(
            &new_scenario,
            &fixed.constraints,
            &s.free.sampled,
        ),
        joint_limits: JointLimitSummary {
            lower: lower.clone(),
            upper: upper.clone(),
            control_point_margin: margin,
        },
        search: PathSearchSummary {
            method: "sequential LP on the interior control points (the limits linearised in \
                     the control points and the speed, the time law's shape held), each step's \
                     free-form law re-solved by sequential LP on the search grid; control \
                     points kept within the joint limits (convex hull)",
            search_intervals: settings.search_intervals,
            evaluations: s.evaluations,
            infeasible: s.infeasible,
            generations: s.history.len() - 1,
            inner_linear_programmes: s.inner_iterations,
            inner_constraint_evaluations: s.inner,
            t_f_start_search: s.start_search_duration,
            t_f_best_search: s.best_search_duration,
            history: s.history.clone(),
            linearisations: s.linearisations,
            path_dynamics_fits: s.fits,
            phase1_steps: s.phase1_steps,
            collision_rejections: s.collision_rejections,
        },
        clearance,
        fixed_path: fixed.summary.clone(),
        goal: None,
        limits: new_scenario.limits.clone(),
        wall_time_s: started.elapsed().as_secs_f64(),
    };
    let warnings = fixed.warnings.clone();
    Ok(PathOutcome {
        scenario: new_scenario,
        fixed,
        solution: s,
        summary,
        warnings,
    })
}
