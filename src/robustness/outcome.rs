//! The outcome of a robustness analysis: per-command distributions, sensitivity, envelopes.

use super::{Execution, Parameter, Uncertainty};
use crate::scenario::BaseMode;
use crate::sim::LoopCheck;

/// The figures of one run of one command.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct TrialMetrics {
    /// max |q − q_d| during the motion, rad.
    pub tracking: f64,
    /// Largest half swing of a joint after T_f, rad.
    pub residual: f64,
    /// Peak |τ_m| over the joints, N·m.
    pub peak_torque: f64,
    /// Peak |τ_m,i| / τ_max,i over the joints: the motor torque against its limit.
    pub peak_torque_ratio: f64,
    /// Base attitude at the end relative to the unperturbed run's, rad (free base; else 0).
    pub base_drift: f64,
}

/// Percentiles of one figure over the trials.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Percentiles {
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest.
    pub max: f64,
    /// Mean.
    pub mean: f64,
}

impl Percentiles {
    /// Of `values` (linear interpolation between order statistics).
    pub fn of(values: &[f64]) -> Percentiles {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let at = |p: f64| {
            if v.is_empty() {
                return f64::NAN;
            }
            let x = p * (v.len() - 1) as f64;
            let (i, f) = (x.floor() as usize, x - x.floor());
            v[i] + (v[(i + 1).min(v.len() - 1)] - v[i]) * f
        };
        Percentiles {
            p5: at(0.05),
            p50: at(0.5),
            p95: at(0.95),
            max: v.last().copied().unwrap_or(f64::NAN),
            mean: v.iter().sum::<f64>() / v.len().max(1) as f64,
        }
    }
}

/// The distributions of one command's figures.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CommandOutcome {
    /// The command.
    pub name: String,
    /// Its figures on the unperturbed plant.
    pub nominal: TrialMetrics,
    /// Tracking error during the motion, rad.
    pub tracking: Percentiles,
    /// Residual vibration, rad.
    pub residual: Percentiles,
    /// Peak motor torque, N·m.
    pub peak_torque: Percentiles,
    /// Peak motor torque against the motor's limit (the worst joint).
    pub peak_torque_ratio: Percentiles,
    /// Base attitude drift, rad.
    pub base_drift: Percentiles,
    /// Trials whose run diverged (their figures are left out).
    pub diverged: usize,
    /// Trials whose loop saturated the motor torque at some instant (loop and coupled
    /// feedback; their figures are kept).
    pub saturated: usize,
}

/// The centralised feedback's sampled loop ([`Execution::CoupledFeedback`]), designed on the
/// planning model, linearised on the plant of every trial.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LoopChecks {
    /// The link tolerance ε the design was found at, rad.
    pub tolerance: f64,
    /// The integral time T_i of the design, s.
    pub integral_time: Option<f64>,
    /// The check on the planning model.
    pub nominal: LoopCheck,
    /// The worst over the trials' plants.
    pub worst: LoopCheck,
    /// Trials whose linearised loop is unstable at the gain.
    pub unstable: usize,
    /// Trials whose linearised loop is stable at the gain but not with the margin.
    pub without_margin: usize,
}

/// One row of the one-at-a-time sensitivity table: a parameter at bias ± spread (every joint
/// or axis alike), all others exact.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SensitivityRow {
    /// The parameter.
    pub parameter: Parameter,
    /// The error applied, δ = bias ± spread.
    pub delta: [f64; 2],
    /// Per command (same order as the outcome's): the figures at −spread and +spread.
    pub metrics: Vec<[TrialMetrics; 2]>,
}

/// The outcome of [`robustness`](super::robustness).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RobustnessOutcome {
    /// Number of trials.
    pub trials: usize,
    /// Seed.
    pub seed: u64,
    /// Base mode.
    pub base: BaseMode,
    /// How the commands were executed.
    pub execution: Execution,
    /// The uncertainty.
    pub uncertainty: Uncertainty,
    /// Per command.
    pub commands: Vec<CommandOutcome>,
    /// One-at-a-time sensitivity, sorted by the feedforward (first) command's largest tracking
    /// error, worst first.
    pub sensitivity: Vec<SensitivityRow>,
    /// Per trial and command, the figures (trials × commands).
    #[serde(skip)]
    pub per_trial: Vec<Vec<TrialMetrics>>,
    /// Error envelope: times (s) and per command the median and 95th percentile over the trials
    /// of max_i |q_i − q_d,i| at those times.
    #[serde(skip)]
    pub envelope: Envelope,
    /// The centralised feedback's loop on the trials' plants ([`Execution::CoupledFeedback`]).
    pub loop_check: Option<LoopChecks>,
    /// Wall time, s.
    pub wall_time_s: f64,
}

/// Error envelopes over time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Envelope {
    /// Times, s.
    pub t: Vec<f64>,
    /// Per command: (median, 95th percentile) per time, rad.
    pub bands: Vec<(Vec<f64>, Vec<f64>)>,
}
