//! `compare`: the two comparisons of the paper's section 6.1 on one scenario at its η — fixed
//! base, naive vs feedforward command (Fig. 5); free base, the base-unaware (fixed-base)
//! feedforward vs the free-floating one (Fig. 6).

use super::plan::{plan_with_since, PlanOptions, PlanOutcome};
use super::simulate::{simulate, CommandKind, Drive, RunStatus, SimOutcome, SimulateOptions};
use crate::feedforward::Feedforward;
use crate::scenario::{BaseMode, Scenario};
use crate::sim::{Hold, Progress};
use crate::Error;
use serde::Serialize;
use std::path::PathBuf;

/// Settings of a comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareOptions {
    /// Time simulated after the end of the motion, s.
    pub settle: f64,
    /// The folder the comparison will be written to (each simulation's summary names its plan
    /// folder inside it); empty for a comparison kept in memory.
    pub out: PathBuf,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            settle: 30.0,
            out: PathBuf::new(),
        }
    }
}

/// One row of the table: a command simulated on a base.
#[derive(Clone, Debug)]
pub struct ComparisonRow {
    /// `fixed base` or `free base`.
    pub base: &'static str,
    /// The command, as the paper names it.
    pub command: &'static str,
    /// The row's folder name.
    pub folder: &'static str,
    /// The plan folder it simulates (`plan-fixed` or `plan-free`).
    pub plan_folder: &'static str,
    /// The simulation.
    pub outcome: SimOutcome,
}

impl ComparisonRow {
    /// Max link error during the motion, rad.
    pub fn max_error_during(&self) -> f64 {
        self.outcome.evaluation.metrics.overall.max_motion
    }

    /// Max link error after the motion, rad (`None` without a settling window, or when the
    /// run diverged before it).
    pub fn max_error_after(&self) -> Option<f64> {
        self.outcome.evaluation.metrics.overall.max_after
    }

    /// Residual vibration after the motion, rad (`None` as for [`Self::max_error_after`]).
    pub fn residual_vibration(&self) -> Option<f64> {
        self.outcome.evaluation.metrics.overall.residual_vibration
    }
}

/// The table of a comparison: `compare.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompareSummary {
    /// Scenario name.
    pub scenario: String,
    /// Its η.
    pub eta: [f64; 4],
    /// Control rate, Hz.
    pub rate: f64,
    /// The rows.
    pub rows: Vec<RowSummary>,
}

/// One row of `compare.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RowSummary {
    /// `fixed base` or `free base`.
    pub base: String,
    /// The command.
    pub command: String,
    /// The row's folder.
    pub folder: String,
    /// Max link error during the motion, rad.
    pub max_error_during: f64,
    /// Max link error after it, rad (null without a settling window, or when the run
    /// diverged before it: `status` says).
    pub max_error_after: Option<f64>,
    /// Residual vibration, rad (null as `max_error_after`).
    pub residual_vibration: Option<f64>,
    /// How the row's simulation ended (its summary.json's `status`).
    pub status: RunStatus,
}

/// The result of [`compare()`].
#[derive(Clone, Debug)]
pub struct Comparison {
    /// The plan for a fixed base (`plan-fixed`).
    pub plan_fixed: PlanOutcome,
    /// The plan for a free base (`plan-free`).
    pub plan_free: PlanOutcome,
    /// The four rows: fixed naive, fixed feedforward, free with the fixed-base feedforward,
    /// free with the free-floating feedforward.
    pub rows: Vec<ComparisonRow>,
    /// The record written as `compare.json`.
    pub summary: CompareSummary,
}

/// The rows of the paper's section 6.1: (base, command, folder, plan folder, command, base).
const ROWS: [(&str, &str, &str, &str, CommandKind, BaseMode); 4] = [
    (
        "fixed base",
        "naive q_m = N q_d",
        "fixed-naive",
        "plan-fixed",
        CommandKind::Naive,
        BaseMode::Fixed,
    ),
    (
        "fixed base",
        "feedforward (eq. 7)",
        "fixed-feedforward",
        "plan-fixed",
        CommandKind::Feedforward,
        BaseMode::Fixed,
    ),
    (
        "free base",
        "fixed-base feedforward",
        "free-fixed-base",
        "plan-fixed",
        CommandKind::FixedBase,
        BaseMode::Free,
    ),
    (
        "free base",
        "free-floating feedforward (eq. 11)",
        "free-feedforward",
        "plan-free",
        CommandKind::Feedforward,
        BaseMode::Free,
    ),
];

/// Plans `scenario` for a fixed and a free base and simulates the four rows of the paper's
/// section 6.1 with the position drive and a zero-order hold; `on_progress` hears about each
/// simulation.
pub fn compare(
    scenario: &Scenario,
    options: &CompareOptions,
    on_progress: &mut dyn FnMut(Progress),
) -> Result<Comparison, Error> {
    let plan_for = |base: BaseMode| -> Result<PlanOutcome, Error> {
        let started = std::time::Instant::now();
        let ff = Feedforward::new(&scenario.model, &scenario.path, base)?;
        let opts = PlanOptions {
            base: Some(base),
            ..PlanOptions::default()
        };
        plan_with_since(&ff, scenario, &opts, started)
    };
    let plan_fixed = plan_for(BaseMode::Fixed)?;
    let plan_free = plan_for(BaseMode::Free)?;
    let mut rows = Vec::with_capacity(ROWS.len());
    for (base_name, command_name, folder, plan_folder, command, base) in ROWS {
        let plan = if plan_folder == "plan-fixed" {
            &plan_fixed
        } else {
            &plan_free
        };
        let sim_options = SimulateOptions {
            command,
            drive: Drive::Position,
            hold: Hold::Zoh,
            settle: options.settle,
            base: Some(base),
            plan_source: options.out.join(plan_folder),
            plan_scenario: scenario.name.clone(),
            ..Default::default()
        };
        let outcome = simulate(scenario, &plan.plan, &sim_options, on_progress)?;
        rows.push(ComparisonRow {
            base: base_name,
            command: command_name,
            folder,
            plan_folder,
            outcome,
        });
    }
    let summary = CompareSummary {
        scenario: scenario.name.clone(),
        eta: scenario.eta.to_array(),
        rate: scenario.rate,
        rows: rows
            .iter()
            .map(|r| RowSummary {
                base: r.base.into(),
                command: r.command.into(),
                folder: r.folder.into(),
                max_error_during: r.max_error_during(),
                max_error_after: r.max_error_after(),
                residual_vibration: r.residual_vibration(),
                status: r.outcome.summary.status.clone(),
            })
            .collect(),
    };
    Ok(Comparison {
        plan_fixed,
        plan_free,
        rows,
        summary,
    })
}
