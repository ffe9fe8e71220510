//! `optimize --time-law free`: the shortest free-form time law of a scenario
//! ([`crate::optimize::free`]), warm-started from its bounded-snap optimum ([`optimize()`]).

use super::optimize::{OptimizeOptions, OptimizeSummary, SampledSummary};
use super::plan::{binding, peak_tables, PeakEntry, PeakTables};
use crate::optimize::constraints::Constraints;
use crate::optimize::free::{optimize_free, FreeEvaluations, FreeSettings, FreeSolution};
use crate::optimize::{Problem, Progress, Solution};
use crate::scenario::{BaseMode, PlanLimits, Scenario};
use crate::Error;
use flextraj_profile::Kind;
use serde::Serialize;

/// Which family of time laws an optimisation searches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimeLawFamily {
    /// The bounded-snap profile of η = [v, a, j, s] (paper eq. 19): [`optimize()`].
    #[default]
    BoundedSnap,
    /// A free-form law, piecewise-constant snap on M equal intervals, warm-started from the
    /// bounded-snap optimum: [`optimize_free_law`].
    Free,
}

impl TimeLawFamily {
    /// Every family, in the order of the command line's help.
    pub const ALL: [TimeLawFamily; 2] = [TimeLawFamily::BoundedSnap, TimeLawFamily::Free];

    /// The name used on the command line, in sweep files and in Python.
    pub fn as_str(self) -> &'static str {
        match self {
            TimeLawFamily::BoundedSnap => "bounded-snap",
            TimeLawFamily::Free => "free",
        }
    }
}

impl std::fmt::Display for TimeLawFamily {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for TimeLawFamily {
    type Err = Error;

    fn from_str(text: &str) -> Result<TimeLawFamily, Error> {
        crate::named::parse(text)
    }
}

/// The warm start, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WarmStartSummary {
    /// How it was made.
    pub description: String,
    /// T_f of the bounded-snap optimum, s.
    #[serde(rename = "T_f_bounded_snap")]
    pub t_f_bounded_snap: f64,
    /// T_f of its projection on the grid at its largest feasible speed, s.
    #[serde(rename = "T_f_projected")]
    pub t_f_projected: f64,
}

/// `summary.json` of a free-form optimisation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FreeSummary {
    /// Scenario name.
    pub scenario: String,
    /// Base mode.
    pub base_mode: BaseMode,
    /// Joint names.
    pub joints: Vec<String>,
    /// `free`.
    pub time_law: &'static str,
    /// The profile kind of the result, `free`.
    pub profile_kind: Kind,
    /// Control rate, Hz.
    pub rate: f64,
    /// The shortest duration, s.
    #[serde(rename = "T_f")]
    pub t_f: f64,
    /// Number of snap intervals M.
    pub intervals: usize,
    /// Duration of each, s.
    pub interval_s: f64,
    /// The warm start.
    pub warm_start: WarmStartSummary,
    /// T_f on the check points before the exact re-scaling, s.
    #[serde(rename = "T_f_check_points")]
    pub t_f_check_points: f64,
    /// (T_f bounded-snap − T_f) / T_f bounded-snap, percent.
    pub gain_over_bounded_snap_percent: f64,
    /// Exact worst ratio of the result.
    pub worst_ratio: f64,
    /// The binding constraints.
    pub binding: Vec<PeakEntry>,
    /// Every peak with its limit.
    pub peaks: PeakTables,
    /// The discrete motor-model check.
    pub sampled_motor_model: SampledSummary,
    /// `converged` or `budget_exhausted`.
    pub status: &'static str,
    /// Linear programmes solved.
    pub iterations: usize,
    /// Accepted steps.
    pub accepted_steps: usize,
    /// Constraint evaluations.
    pub constraint_evaluations: FreeEvaluations,
    /// Wall time in the linear programmes, s.
    pub lp_time_s: f64,
    /// Wall time of the free-form stage, s.
    pub free_time_s: f64,
    /// The bounded-snap optimum it started from.
    pub bounded_snap: OptimizeSummary,
    /// The limits (margin applied).
    pub limits: PlanLimits,
    /// Every measured pair's smallest distance along the free-form optimum's motion (as in
    /// `plan`); `None` when the scenario has no pair to measure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance: Option<crate::geometry::Clearance>,
    /// Wall time, both stages, s.
    pub wall_time_s: f64,
}

/// The result of [`optimize_free_law`].
pub struct FreeOutcome {
    /// The scenario as optimised (with the margin of the options).
    pub scenario: Scenario,
    /// The constraints of the problem.
    pub constraints: Constraints,
    /// The bounded-snap optimum (the warm start).
    pub bounded_snap: Solution,
    /// The free-form solution, with its plan.
    pub solution: FreeSolution,
    /// The record written as `summary.json`.
    pub summary: FreeSummary,
    /// Notes for the user.
    pub warnings: Vec<String>,
}

/// The bounded-snap optimum of `scenario` ([`optimize()`]), then the shortest free-form law on
/// `intervals` snap intervals from it.
pub fn optimize_free_law(
    scenario: &Scenario,
    options: &OptimizeOptions,
    intervals: usize,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<FreeOutcome, Error> {
    free_law_checked(scenario, options, intervals, true, on_progress)
}

/// [`optimize_free_law`], refusing a colliding path only when `check` (see
/// [`super::optimize::optimize_checked`]).
pub(crate) fn free_law_checked(
    scenario: &Scenario,
    options: &OptimizeOptions,
    intervals: usize,
    check: bool,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<FreeOutcome, Error> {
    let started = std::time::Instant::now();
    // M is checked before the bounded-snap search, not after it (whether an interval is
    // shorter than a control period depends on the warm start's duration: checked later).
    FreeSettings {
        intervals,
        ..FreeSettings::default()
    }
    .validate()?;
    let bounded = super::optimize::optimize_checked(scenario, options, check, on_progress)?;
    let free_started = std::time::Instant::now();
    let scenario = bounded.scenario;
    let base = bounded.summary.base_mode;
    let rate = bounded.summary.rate;
    let ff = bounded.feedforward;
    let problem = Problem {
        feedforward: &ff,
        constraints: &bounded.constraints,
        initial: scenario.eta,
    };
    let settings = FreeSettings {
        intervals,
        rate,
        ..FreeSettings::default()
    };
    let s = optimize_free(&problem, &settings, &bounded.solution.profile)?;
    let free_time_s = free_started.elapsed().as_secs_f64();
    let constraints = bounded.constraints;
    let peaks = peak_tables(&scenario.joint_names, &s.peaks, &scenario.limits);
    let t_bs = bounded.solution.duration;
    let summary = FreeSummary {
        scenario: scenario.name.clone(),
        base_mode: base,
        joints: scenario.joint_names.clone(),
        time_law: "free",
        profile_kind: Kind::Free,
        rate,
        t_f: s.duration,
        intervals: s.intervals,
        interval_s: s.duration / s.intervals as f64,
        warm_start: WarmStartSummary {
            description: "the bounded-snap optimum projected on the grid (node jerks differenced \
                          into interval snaps), at its largest feasible speed on the check points"
                .into(),
            t_f_bounded_snap: s.warm_duration,
            t_f_projected: s.projected_duration,
        },
        t_f_check_points: s.checked_duration,
        gain_over_bounded_snap_percent: 100.0 * (t_bs - s.duration) / t_bs,
        worst_ratio: s.worst.ratio,
        binding: binding(&peaks),
        peaks,
        sampled_motor_model: SampledSummary::new(&scenario, &constraints, &s.sampled),
        status: if s.converged {
            "converged"
        } else {
            "budget_exhausted"
        },
        iterations: s.iterations,
        accepted_steps: s.accepted,
        constraint_evaluations: s.evaluations,
        lp_time_s: s.lp_seconds,
        free_time_s,
        clearance: bounded
            .summary
            .clearance
            .clone()
            .map(|c| c.with_times(&s.profile)),
        bounded_snap: bounded.summary,
        limits: scenario.limits.clone(),
        wall_time_s: started.elapsed().as_secs_f64(),
    };
    Ok(FreeOutcome {
        scenario,
        constraints,
        bounded_snap: bounded.solution,
        solution: s,
        summary,
        warnings: bounded.warnings,
    })
}
