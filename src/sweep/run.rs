//! One point of a sweep: build the edited scenario, then optimise or plan it exactly as
//! `flextraj optimize` and `flextraj plan` do (same settings, same peaks), keeping only the
//! numbers of a table row.

use super::{OptimizeSpec, Row, RunKind, Status};
use crate::feedforward::Feedforward;
use crate::optimize::constraints::Constraints;
use crate::optimize::{optimize, OptimizeError, Problem, Settings};
use crate::plan::{peaks, sample, sampled_peaks, PeakScratch};
use crate::profile::Profile;
use crate::scenario::{Origin, Scenario, ScenarioFile};

/// What one point gave.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Status.
    pub status: Status,
    /// T_f, s.
    pub duration: Option<f64>,
    /// η of the plan.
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
    match run {
        RunKind::Optimize => optimize_point(&scenario, opt),
        RunKind::Plan => plan_point(&scenario),
    }
}

fn eta_array(e: crate::profile::Limits) -> [f64; 4] {
    [e.v, e.a, e.j, e.s]
}

fn binding(constraints: &Constraints, channel: usize) -> String {
    let c = &constraints.channels()[channel];
    format!("{}:{}", c.quantity.key(), c.name)
}

/// The optimisation of `flextraj optimize` with the scenario's base mode, kind and rate.
fn optimize_point(scenario: &Scenario, opt: OptimizeSpec) -> Outcome {
    let base = scenario.base_mode;
    let result = (|| {
        let constraints = Constraints::new(&scenario.limits, &scenario.joint_names, base)?;
        let ff = Feedforward::new(&scenario.model, &scenario.path, base)
            .map_err(|e| Box::new(e) as Box<dyn std::error::Error + Send + Sync>)?;
        let settings = Settings {
            kind: scenario.profile_kind,
            rate: scenario.rate,
            seed: opt.seed,
            starts: opt.starts,
            ..Settings::default()
        };
        let problem = Problem {
            feedforward: &ff,
            constraints: &constraints,
            initial: scenario.eta,
        };
        let s = optimize(&problem, &settings, &mut |_| {})?;
        Ok::<_, Box<dyn std::error::Error + Send + Sync>>(Outcome {
            status: match s.status {
                crate::optimize::Status::Converged => Status::Converged,
                crate::optimize::Status::BudgetExhausted => Status::BudgetExhausted,
            },
            duration: Some(s.duration),
            eta: Some(eta_array(s.eta)),
            worst_ratio: Some(s.worst.ratio),
            binding: binding(&constraints, s.worst.channel),
            reason: String::new(),
        })
    })();
    result.unwrap_or_else(|e| {
        let status = match e.downcast_ref::<OptimizeError>() {
            Some(OptimizeError::Infeasible { .. }) => Status::Infeasible,
            Some(OptimizeError::Limit { .. } | OptimizeError::NothingToOptimise { .. }) => {
                Status::Invalid
            }
            _ => Status::Failed,
        };
        Outcome::failed(status, e.as_ref())
    })
}

/// The plan of `flextraj plan` at the scenario's η, kind and rate: continuous-time peaks
/// (b_l = 0) or the peaks at the samples (b_l > 0).
fn plan_point(scenario: &Scenario) -> Outcome {
    let base = scenario.base_mode;
    let result = (|| {
        if !(scenario.rate.is_finite() && scenario.rate > 0.0) {
            return Err(format!("--rate {}: expected a finite rate > 0 Hz", scenario.rate).into());
        }
        let profile = Profile::new(scenario.profile_kind, scenario.eta, 1.0)
            .map_err(|e| format!("time law: {}", chain(&e)))?;
        let ff = Feedforward::new(&scenario.model, &scenario.path, base)?;
        let pk = if ff.algebraic() {
            peaks(&ff, &profile, &mut PeakScratch::new(&ff))
        } else {
            sampled_peaks(&sample(&ff, &profile, scenario.rate)?)
        };
        let (worst_ratio, binding_name) =
            match Constraints::new(&scenario.limits, &scenario.joint_names, base) {
                Ok(c) => {
                    let w = c.worst_of_peaks(&pk);
                    (Some(w.ratio), binding(&c, w.channel))
                }
                Err(OptimizeError::NothingToOptimise { .. }) => (None, String::new()),
                Err(e) => return Err(e.into()),
            };
        Ok::<_, Box<dyn std::error::Error + Send + Sync>>(Outcome {
            status: if worst_ratio.is_some_and(|r| r > 1.0) {
                Status::LimitsExceeded
            } else {
                Status::WithinLimits
            },
            duration: Some(profile.duration()),
            eta: Some(eta_array(scenario.eta)),
            worst_ratio,
            binding: binding_name,
            reason: String::new(),
        })
    })();
    result.unwrap_or_else(|e| Outcome::failed(Status::Failed, e.as_ref()))
}
