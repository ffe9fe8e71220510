//! `optimize`: the shortest η of a scenario under its limits (paper eq. 19), with its plan.

use super::plan::{binding, check_rate, peak_tables, PeakEntry, PeakTables};
use crate::feedforward::Feedforward;
use crate::optimize::constraints::Constraints;
use crate::optimize::shape::Space;
use crate::optimize::{Progress, Settings, Solution, Status};
use crate::scenario::{BaseMode, PlanLimits, Scenario};
use crate::Error;
use flextraj_profile::{Kind, Reached};
use serde::Serialize;

/// What an optimisation may change from the scenario's settings; `None` keeps the scenario's
/// (or the optimiser's default).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OptimizeOptions {
    /// Base mode.
    pub base: Option<BaseMode>,
    /// Motor control rate, Hz, for the plan and the sampled check.
    pub rate: Option<f64>,
    /// Safety margin, percent of every limit held in reserve (replaces the scenario's).
    pub margin: Option<f64>,
    /// Profile family.
    pub kind: Option<Kind>,
    /// Nelder–Mead runs besides the one from the scenario's η.
    pub starts: Option<usize>,
    /// Offset into the sequence of screened shapes.
    pub seed: u64,
    /// Shortest snap phase of the result, in control periods (0: no bound).
    pub min_snap_periods: f64,
}

/// The scenario with another safety margin (the limits rebuilt from its file).
pub(crate) fn with_margin(scenario: &Scenario, margin: f64) -> Result<Scenario, Error> {
    if !(margin.is_finite() && (0.0..100.0).contains(&margin)) {
        return Err(Error::Invalid {
            item: "margin".into(),
            value: margin.to_string(),
            expected: "a percentage in [0, 100)".into(),
        });
    }
    let mut file = scenario.file.clone();
    file.limits.margin = margin;
    Ok(Scenario::build(file, scenario.origin.clone())?)
}

/// The initial guess as it stands, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InitialSummary {
    /// η₀.
    pub eta: [f64; 4],
    /// The profile family it was judged with.
    pub profile_kind: Kind,
    /// T_f(η₀), s.
    #[serde(rename = "T_f")]
    pub t_f: f64,
    /// Its exact worst ratio.
    pub worst_ratio: f64,
    /// Whether η₀ keeps every limit.
    pub within_limits: bool,
}

/// The discrete motor-model check at the samples, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SampledSummary {
    /// What was checked.
    pub description: String,
    /// Worst ratio.
    pub worst_ratio: f64,
    /// At which joint.
    pub joint: Option<String>,
    /// Start of the held interval, s.
    pub time: f64,
    /// The torque, N·m.
    pub torque: f64,
    /// Its limit, N·m.
    pub limit: f64,
}

impl SampledSummary {
    /// The check of `sampled` against the motor-torque limits of `constraints`.
    pub(crate) fn new(
        scenario: &Scenario,
        constraints: &Constraints,
        sampled: &crate::optimize::verify::SampledWorst,
    ) -> SampledSummary {
        let n = constraints.dof();
        SampledSummary {
            description: SAMPLED_DESCRIPTION.into(),
            worst_ratio: sampled.ratio,
            joint: scenario.joint_names.get(sampled.joint).cloned(),
            time: sampled.time,
            torque: sampled.torque,
            limit: constraints.channels()[sampled.joint.min(n - 1)].limit,
        }
    }
}

/// Constraint evaluations, in `summary.json`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EvaluationCounts {
    /// Fast estimates.
    pub estimated: usize,
    /// Exact continuous-time peak searches.
    pub exact: usize,
    /// Sampled discrete-motor checks.
    pub sampled: usize,
}

/// One Nelder–Mead run, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// Start shape.
    pub start_shape: [f64; 3],
    /// Best shape found.
    pub shape: [f64; 3],
    /// Its T_f (fast estimate), s.
    #[serde(rename = "T_f_estimate")]
    pub t_f_estimate: f64,
    /// Iterations.
    pub iterations: usize,
    /// Whether it met its tolerances.
    pub converged: bool,
}

/// `summary.json` of an optimisation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OptimizeSummary {
    /// Scenario name.
    pub scenario: String,
    /// Base mode.
    pub base_mode: BaseMode,
    /// Joint names.
    pub joints: Vec<String>,
    /// Profile family.
    pub profile_kind: Kind,
    /// Control rate, Hz.
    pub rate: f64,
    /// The shortest duration, s.
    #[serde(rename = "T_f")]
    pub t_f: f64,
    /// Its η.
    pub eta: [f64; 4],
    /// The shape coordinates searched.
    pub shape_space: Space,
    /// The optimal shape.
    pub shape: [f64; 3],
    /// Which of v, a, j the profile reaches.
    pub reached: Reached,
    /// The initial guess.
    pub initial: InitialSummary,
    /// (T_f(η₀) − T_f) / T_f(η₀), percent.
    pub gain_percent: f64,
    /// Exact worst ratio of the result.
    pub worst_ratio: f64,
    /// The binding constraints.
    pub binding: Vec<PeakEntry>,
    /// Every peak with its limit.
    pub peaks: PeakTables,
    /// The discrete motor-model check.
    pub sampled_motor_model: SampledSummary,
    /// How it ended.
    pub status: Status,
    /// Nelder–Mead iterations.
    pub iterations: usize,
    /// Constraint evaluations.
    pub constraint_evaluations: EvaluationCounts,
    /// Scale searches with a non-monotone ratio.
    pub non_monotone_scale_searches: usize,
    /// Every run.
    pub runs: Vec<RunSummary>,
    /// The limits (margin applied).
    pub limits: PlanLimits,
    /// Every measured pair's smallest distance along the optimum's motion (as in `plan`);
    /// `None` when the scenario has no pair to measure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance: Option<crate::geometry::Clearance>,
    /// Wall time, s.
    pub wall_time_s: f64,
}

/// The result of [`optimize()`].
pub struct OptimizeOutcome {
    /// The scenario as optimised (with the margin of the options).
    pub scenario: Scenario,
    /// The constraints of the problem.
    pub constraints: Constraints,
    /// The feedforward of the scenario's path for the optimised base mode (fitted once).
    pub feedforward: Feedforward,
    /// The optimiser's solution, with its plan.
    pub solution: Solution,
    /// The record written as `summary.json`.
    pub summary: OptimizeSummary,
    /// Notes for the user (limits that do not apply, …).
    pub warnings: Vec<String>,
}

const SAMPLED_DESCRIPTION: &str =
    "discrete-time motor model (paper eqs. 12-18) at the control samples, as in trajectory.csv of plan";

/// Finds the shortest η of `scenario` under its limits; `on_progress` hears about the search.
///
/// A free base that moves at t = 0 (`base.initial_twist`) is refused with an error that says
/// why: the search's constraints are fitted once per path for a base at rest, while a moving
/// base's torques depend on its pose along each candidate time law ([`crate::moving_base`]).
pub fn optimize(
    scenario: &Scenario,
    options: &OptimizeOptions,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<OptimizeOutcome, Error> {
    optimize_checked(scenario, options, true, on_progress)
}

/// [`optimize`], with the clearance of its path measured and, when `check`, a colliding path
/// refused; without, a colliding path gives its optimum too (the start of the path optimiser's
/// phase 1, which moves the path out of collision).
pub(crate) fn optimize_checked(
    scenario: &Scenario,
    options: &OptimizeOptions,
    check: bool,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<OptimizeOutcome, Error> {
    let started = std::time::Instant::now();
    let scenario = match options.margin {
        Some(m) => with_margin(scenario, m)?,
        None => scenario.clone(),
    };
    let base = options.base.unwrap_or(scenario.base_mode);
    if base == BaseMode::Free && scenario.base_moves() {
        // The search evaluates its constraints on path dynamics fitted once per path, which
        // holds for a base that starts at rest only: a moving base's torques depend on its
        // pose, propagated along each candidate time law (crate::moving_base).
        return Err(Error::Invalid {
            item: "base.initial_twist".into(),
            value: format!("{:?}", scenario.initial_twist()),
            expected: "zero for optimize: the optimiser's constraints are fitted once per path \
                       for a base that starts at rest, while a moving base's torques depend on \
                       its pose along each time law; plan the moving base with `flextraj plan` \
                       at a chosen η, or optimise with the base at rest"
                .into(),
        });
    }
    let kind = options.kind.unwrap_or(scenario.profile_kind);
    let rate = options.rate.unwrap_or(scenario.rate);
    check_rate(rate)?;
    let constraints = Constraints::new(&scenario.limits, &scenario.joint_names, base)
        .map_err(|e| Error::from(e).context(format!("scenario '{}'", scenario.name)))?;
    let mut warnings = Vec::new();
    if base != BaseMode::Controlled
        && (scenario.limits.base_torque.is_some() || scenario.limits.base_force.is_some())
    {
        warnings.push(format!(
            "base wrench limits apply to a controlled base only; ignored for a {base} base"
        ));
    }
    let ff = Feedforward::new(&scenario.model, &scenario.path, base)?;
    let mut settings = Settings {
        kind,
        rate,
        seed: options.seed,
        min_snap_periods: options.min_snap_periods,
        ..Settings::default()
    };
    if let Some(s) = options.starts {
        settings.starts = s;
    }
    let problem = crate::optimize::Problem {
        feedforward: &ff,
        constraints: &constraints,
        initial: scenario.eta,
    };
    let solution = crate::optimize::optimize(&problem, &settings, on_progress)?;
    // The path decides the clearance, the optimum's time law when it is reached: a colliding
    // path is refused as by `plan`.
    let clearance = super::clearance::measure(&scenario, &solution.profile)?;
    if check {
        if let Some(c) = &clearance {
            c.check()?;
        }
    }
    let mut summary = summary(&scenario, base, &constraints, &settings, &solution, started);
    summary.clearance = clearance;
    Ok(OptimizeOutcome {
        scenario,
        constraints,
        feedforward: ff,
        solution,
        summary,
        warnings,
    })
}

fn summary(
    scenario: &Scenario,
    base: BaseMode,
    constraints: &Constraints,
    settings: &Settings,
    s: &Solution,
    started: std::time::Instant,
) -> OptimizeSummary {
    let peaks = peak_tables(&scenario.joint_names, &s.peaks, &scenario.limits);
    OptimizeSummary {
        scenario: scenario.name.clone(),
        base_mode: base,
        joints: scenario.joint_names.clone(),
        profile_kind: settings.kind,
        rate: settings.rate,
        t_f: s.duration,
        eta: s.eta.to_array(),
        shape_space: s.shape.space,
        shape: s.shape.x,
        reached: s.profile.reached(),
        initial: InitialSummary {
            eta: s.initial.eta.to_array(),
            profile_kind: s.initial.kind,
            t_f: s.initial.duration,
            worst_ratio: s.initial.worst.ratio,
            within_limits: s.initial.worst.ratio <= 1.0,
        },
        gain_percent: s.gain_percent,
        worst_ratio: s.worst.ratio,
        binding: binding(&peaks),
        peaks,
        sampled_motor_model: SampledSummary::new(scenario, constraints, &s.sampled),
        status: s.status,
        iterations: s.iterations,
        constraint_evaluations: EvaluationCounts {
            estimated: s.evaluations.estimated,
            exact: s.evaluations.exact,
            sampled: s.evaluations.sampled,
        },
        non_monotone_scale_searches: s.non_monotone,
        runs: s
            .runs
            .iter()
            .map(|r| RunSummary {
                start_shape: r.start.x,
                shape: r.shape.x,
                t_f_estimate: r.duration,
                iterations: r.iterations,
                converged: r.converged,
            })
            .collect(),
        limits: scenario.limits.clone(),
        clearance: None,
        wall_time_s: started.elapsed().as_secs_f64(),
    }
}
