//! The results of flextraj as typed library calls: what each command of the `flextraj` binary
//! computes, returned as records that serialise to the files the command writes.
//!
//! | call | outcome | the command's files |
//! |---|---|---|
//! | [`plan()`] | [`PlanOutcome`]: profile, samples, peaks, binding constraints, status | `trajectory.csv`, `summary.json` |
//! | [`optimize()`] | [`OptimizeOutcome`]: the shortest η and its plan | `trajectory.csv`, `summary.json` |
//! | [`optimize_free_law()`] | [`FreeOutcome`]: the shortest free-form time law and its plan | `trajectory.csv`, `summary.json` |
//! | [`simulate()`] | [`SimOutcome`]: the run, its metrics and health checks | `simulation.csv`, `summary.json` |
//! | [`compare()`] | [`Comparison`]: the paper's section 6.1 table | a plan and a simulate folder per row, `compare.json` |
//!
//! Every decision about a result lives here — which peaks are exact, which constraints bind,
//! whether a plan is within its limits, which command and initial state a simulation uses —
//! so that a script, a sweep or another program gets the same answers as the command line,
//! which only parses arguments, calls these functions, writes ([`crate::io`]) and prints.
//!
//! ```no_run
//! use flextraj::scenario::Scenario;
//! use flextraj::study::{compare, CompareOptions};
//!
//! let scenario = Scenario::load(None)?; // the built-in case study
//! let table = compare(&scenario, &CompareOptions::default(), &mut |_| {})?;
//! for row in &table.rows {
//!     println!("{} / {}: {:.2e} rad", row.base, row.command, row.max_error_during());
//! }
//! # Ok::<(), flextraj::Error>(())
//! ```

mod clearance;
mod compare;
mod free;
mod optimize;
mod plan;
mod simulate;

pub use clearance::clearance;
pub use compare::{compare, CompareOptions, CompareSummary, Comparison, ComparisonRow, RowSummary};
pub use free::{optimize_free_law, FreeOutcome, FreeSummary, TimeLawFamily, WarmStartSummary};
pub use optimize::{optimize, OptimizeOptions, OptimizeOutcome, OptimizeSummary, SampledSummary};
pub use plan::{
    binding, eta_from_values, peak_tables, plan, plan_law, plan_time_law, plan_with, PeakEntry,
    PeakTables, PlanOptions, PlanOutcome, PlanRecord, PlanStatus, PlanSummary,
};
pub use simulate::{
    simulate, CommandKind, Drive, SimOutcome, SimProgress, SimSummary, SimulateOptions,
};
