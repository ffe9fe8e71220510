//! One point of a sweep: build the edited scenario, then call [`crate::study`] as
//! `flextraj optimize` (either time law) or `flextraj plan` does, keeping only the numbers of a
//! table row.

use super::{OptimizeSpec, Row, RunKind, Status};
use crate::optimize::constraints::Constraints;
use crate::optimize::OptimizeError;
use crate::pathopt::PathShape;
use crate::scenario::{Origin, Scenario, ScenarioFile};
use crate::study::{self, OptimizeOptions, PlanOptions, PlanStatus, TimeLawFamily};
use crate::Error;

/// What one point gave.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Status.
    pub status: Status,
    /// T_f, s (the free-form law's in a free-form sweep).
    pub duration: Option<f64>,
    /// T_f of the bounded-snap optimum a free-form law started from, s.
    pub bounded_snap_duration: Option<f64>,
    /// η of the plan (of the bounded-snap optimum in a free-form sweep).
    pub eta: Option<[f64; 4]>,
    /// Worst constraint ratio.
    pub worst_ratio: Option<f64>,
    /// `quantity:name` of the binding constraint.
    pub binding: String,
    /// Why there is no plan.
    pub reason: String,
}

impl Outcome {
    /// A point without a plan, with the error chain as its reason (as the CLI prints it).
    pub fn failed(status: Status, error: &(dyn std::error::Error + 'static)) -> Outcome {
        Outcome {
            status,
            duration: None,
            bounded_snap_duration: None,
            eta: None,
            worst_ratio: None,
            binding: String::new(),
            reason: chain(error),
        }
    }

    /// The table row of this outcome.
    pub fn into_row(self, point: usize, inputs: Vec<f64>, wall_time: f64) -> Row {
        Row {
            point,
            inputs,
            status: self.status,
            duration: self.duration,
            bounded_snap_duration: self.bounded_snap_duration,
            eta: self.eta,
            worst_ratio: self.worst_ratio,
            binding: self.binding,
            wall_time,
            reason: self.reason,
        }
    }
}

/// An error and its causes, joined by ": " (the form of the CLI's messages).
pub(crate) fn chain(error: &(dyn std::error::Error + 'static)) -> String {
    let mut text = error.to_string();
    let mut cause = error.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}

/// Builds `file` and runs `run` on it. Never fails: an error is an outcome with its reason.
pub fn evaluate(file: ScenarioFile, origin: Origin, run: RunKind, opt: OptimizeSpec) -> Outcome {
    let scenario = match Scenario::build(file, origin) {
        Ok(s) => s,
        Err(e) => return Outcome::failed(Status::Invalid, &e),
    };
    let outcome = match (run, opt.time_law) {
        (RunKind::Optimize, TimeLawFamily::BoundedSnap) => optimize_point(&scenario, opt),
        (RunKind::Optimize, TimeLawFamily::Free) if opt.path == PathShape::Free => {
            free_path_point(&scenario, opt)
        }
        (RunKind::Optimize, TimeLawFamily::Free) => free_point(&scenario, opt),
        (RunKind::Plan, _) => plan_point(&scenario),
    };
    outcome.unwrap_or_else(|e| Outcome::failed(status_of(&e), &e))
}

/// The status of a point whose call failed.
fn status_of(e: &Error) -> Status {
    match e.optimize_error() {
        Some(OptimizeError::Infeasible { .. }) => Status::Infeasible,
        Some(OptimizeError::Limit { .. } | OptimizeError::NothingToOptimise { .. }) => {
            Status::Invalid
        }
        _ => Status::Failed,
    }
}

/// The settings of `flextraj optimize` with the scenario's base mode, kind and rate.
fn options(opt: OptimizeSpec) -> OptimizeOptions {
    OptimizeOptions {
        starts: Some(opt.starts),
        seed: opt.seed,
        min_snap_periods: opt.min_snap_periods,
        ..OptimizeOptions::default()
    }
}

fn binding(constraints: &Constraints, channel: usize) -> String {
    let c = &constraints.channels()[channel];
    format!("{}:{}", c.quantity.key(), c.name)
}

fn status(s: crate::optimize::Status) -> Status {
    match s {
        crate::optimize::Status::Converged => Status::Converged,
        crate::optimize::Status::BudgetExhausted => Status::BudgetExhausted,
    }
}

/// [`study::optimize`]: the shortest η.
fn optimize_point(scenario: &Scenario, opt: OptimizeSpec) -> Result<Outcome, Error> {
    let o = study::optimize(scenario, &options(opt), &mut |_| {})?;
    let s = &o.solution;
    Ok(Outcome {
        status: status(s.status),
        duration: Some(s.duration),
        bounded_snap_duration: None,
        eta: Some(s.eta.to_array()),
        worst_ratio: Some(s.worst.ratio),
        binding: binding(&o.constraints, s.worst.channel),
        reason: String::new(),
    })
}

/// [`study::optimize_free_law`]: the shortest free-form law on `opt.intervals` intervals.
fn free_point(scenario: &Scenario, opt: OptimizeSpec) -> Result<Outcome, Error> {
    let o = study::optimize_free_law(scenario, &options(opt), opt.intervals, &mut |_| {})?;
    let (s, b) = (&o.solution, &o.bounded_snap);
    Ok(Outcome {
        status: if s.converged {
            Status::Converged
        } else {
            Status::BudgetExhausted
        },
        duration: Some(s.duration),
        bounded_snap_duration: Some(b.duration),
        eta: Some(b.eta.to_array()),
        worst_ratio: Some(s.worst.ratio),
        binding: binding(&o.constraints, s.worst.channel),
        reason: String::new(),
    })
}

/// [`study::optimize_free_path`]: the shortest motion over path shapes, its law on
/// `opt.intervals` intervals.
fn free_path_point(scenario: &Scenario, opt: OptimizeSpec) -> Result<Outcome, Error> {
    let settings = crate::pathopt::PathSettings {
        max_evaluations: opt.path_evaluations,
        ..crate::pathopt::PathSettings::default()
    };
    let o = study::optimize_free_path(
        scenario,
        &options(opt),
        opt.intervals,
        &settings,
        &mut |_| {},
    )?;
    let s = &o.solution.free;
    Ok(Outcome {
        status: if s.converged {
            Status::Converged
        } else {
            Status::BudgetExhausted
        },
        duration: Some(s.duration),
        bounded_snap_duration: Some(o.fixed.bounded_snap.duration),
        eta: Some(o.fixed.bounded_snap.eta.to_array()),
        worst_ratio: Some(s.worst.ratio),
        binding: binding(&o.fixed.constraints, s.worst.channel),
        reason: String::new(),
    })
}

/// [`study::plan`] at the scenario's η: the worst ratio and the binding constraint are the
/// first binding entry of its summary with the largest ratio (`constraint:name`, as
/// `summary.json` names it); none when the scenario sets no limit.
fn plan_point(scenario: &Scenario) -> Result<Outcome, Error> {
    let o = study::plan(scenario, &PlanOptions::default())?;
    let worst = o
        .summary
        .binding
        .iter()
        .filter_map(|e| e.ratio.map(|r| (r, e)))
        .fold(
            None::<(f64, &study::PeakEntry)>,
            |best, (r, e)| match best {
                Some((b, _)) if b >= r => best,
                _ => Some((r, e)),
            },
        );
    Ok(Outcome {
        status: match o.summary.status {
            PlanStatus::WithinLimits => Status::WithinLimits,
            PlanStatus::LimitsExceeded => Status::LimitsExceeded,
        },
        duration: Some(o.summary.t_f),
        bounded_snap_duration: None,
        eta: Some(scenario.eta.to_array()),
        worst_ratio: worst.map(|(r, _)| r),
        binding: worst.map_or_else(String::new, |(_, e)| {
            format!("{}:{}", e.constraint.as_deref().unwrap_or_default(), e.name)
        }),
        reason: String::new(),
    })
}
