//! The results of flextraj as typed library calls: what each command of the `flextraj` binary
//! computes, returned as records that serialise to the files the command writes.
//!
//! | call | outcome | the command's files |
//! |---|---|---|
//! | [`plan()`] | [`PlanOutcome`]: profile, samples, peaks, binding constraints, status | `trajectory.csv`, `summary.json` |
//! | [`optimize()`] | [`OptimizeOutcome`]: the shortest η and its plan | `trajectory.csv`, `summary.json` |
//! | [`optimize_free_law()`] | [`FreeOutcome`]: the shortest free-form time law and its plan | `trajectory.csv`, `summary.json` |
//! | [`optimize_free_path()`] | [`PathOutcome`]: the shortest motion over path shapes, its path as scenario data | `trajectory.csv`, `summary.json`, `scenario.toml` with `[path.bspline]` |
//! | [`simulate()`] | [`SimOutcome`]: the run, its metrics and health checks | `simulation.csv`, `summary.json` |
//! | [`export()`] | [`Recording`]: a folder's motion as joint states, frames and the robot description | an MCAP file ([`crate::io::mcap`]) |
//! | [`compare()`] | [`Comparison`]: the paper's section 6.1 table | a plan and a simulate folder per row, `compare.json` |
//! | [`identify()`] | [`IdentifyOutcome`]: G(s) = q/q_m fitted to a multisine record | a Bode CSV ([`crate::io::testbed::bode_csv`]) and figure |
//! | [`multisine()`] | [`MultisineOutcome`]: an identification command, and its virtual measurement | `t,q_m` and `t,q_m,q` CSVs |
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
mod export;
pub(crate) use export::plan_base_poses;
mod free;
mod ik;
mod optimize;
mod pathopt;
mod plan;
mod simulate;
mod testbed;

pub use clearance::clearance;
pub use compare::{compare, CompareOptions, CompareSummary, Comparison, ComparisonRow, RowSummary};
pub use export::{export, frame_names, pose, Frame, FrameNames, Pose, Recording, SimulatedStates};
pub use free::{optimize_free_law, FreeOutcome, FreeSummary, TimeLawFamily, WarmStartSummary};
pub use ik::{ik, IkOptions, IkOutcome};
pub use optimize::{optimize, OptimizeOptions, OptimizeOutcome, OptimizeSummary, SampledSummary};
pub use pathopt::{
    optimize_free_path, optimize_free_path_to_pose, start_path, GoalSummary, JointLimitSummary,
    PathClearanceSummary, PathOutcome, PathSearchSummary, PathSummary, CLEARANCE_BINDING,
};
pub use plan::{
    binding, eta_from_values, peak_tables, plan, plan_law, plan_time_law, plan_with, PeakEntry,
    PeakTables, PlanOptions, PlanOutcome, PlanStatus, PlanSummary,
};
pub use simulate::{
    simulate, CommandKind, ControlSummary, CoupledSummary, Drive, FeedbackSummary, RunStatus,
    SimOutcome, SimProgress, SimSummary, SimulateOptions,
};
pub use testbed::{
    identify, multisine, IdentifyOptions, IdentifyOutcome, MultisineOutcome, VirtualMeasurement,
};
