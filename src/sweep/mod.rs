//! Design sweeps: many plans or optimisations of one scenario, each with some of its fields
//! changed — how the optimal motion time grows with the payload mass, the base mass, the mount
//! point, the stiffness, the gear ratio, the path's end point, the rate or a limit.
//!
//! # SWEEP.toml
//!
//! ```toml
//! scenario = "case1_free.toml"   # relative to this file; "builtin" for the built-in case study
//! run = "optimize"               # per point: "optimize" (the shortest time law) or "plan" (η₀)
//! sample = "grid"                # "grid": every combination of the fields' values
//!                                # "random": `points` points, each field uniform in [from, to]
//! # points = 200                 # random only
//! # seed = 1                     # random only: the same seed gives the same points
//!
//! [[field]]
//! path = "payload.body.cylinder.mass"   # a dotted path into the scenario file
//! from = 200.0
//! to = 4000.0
//! steps = 20                     # grid: `steps` values from `from` to `to`, both included
//! # values = [500.0, 1000.0]     # grid: or the values themselves
//! # scale = "log"                # geometric spacing (grid) or log-uniform draws (random)
//!
//! [optimize]                     # optional: the settings of `flextraj optimize`
//! starts = 1
//! seed = 0
//! # time_law = "free"            # "bounded-snap" (eq. 19, the default) or "free"
//! # intervals = 300              # free: snap intervals M of the free-form law
//! # min_snap_periods = 0.0       # bounded snap: shortest snap phase, control periods
//! ```
//!
//! With `time_law = "free"` every point is optimised as `flextraj optimize --time-law free`
//! ([`crate::study::optimize_free_law`]): T_f is the free-form law's, and the table gets a
//! column `T_f_bounded_snap`, the bounded-snap optimum the free-form optimiser started from
//! (computed anyway as its warm start); η, in that sweep, is that optimum's.
//!
//! A field path names a number of the scenario file: `base.body.cylinder.mass`,
//! `base.mount.xyz[0]`, `drives.stiffness[4]`, `drives.gear_ratio` (a single number for every
//! joint), `path.waypoints[-1][2]` (negative indices count from the end: the last waypoint is
//! the path's end point), `control.rate`, `limits.motor_torque[5]`, `limits.margin`. The paths
//! are checked when the sweep is loaded; the values are checked per point, by the scenario's own
//! validation.
//!
//! # Points, rows and resuming
//!
//! Points are numbered in a fixed order (grid: row-major over the fields as listed, the last one
//! fastest; random: draw order, the draws of point i depending only on the seed and i), so a
//! point's id names its inputs. Each point gives one [`Row`]: its inputs, T_f, η, the worst
//! constraint ratio and the binding constraint, a status and the wall time. A point is one
//! call of [`crate::study`] (`optimize`, `optimize_free_law` or `plan`, with the scenario's
//! base mode, profile kind and rate), so its row holds that call's numbers. A point that cannot
//! be planned (a value out of range, limits that no motion satisfies) is a row with its status
//! and the reason, never an error of the sweep.
//!
//! Points run in parallel on a rayon pool ([`RunOptions::threads`]). With a table file
//! ([`Sweep::run`]), each row is appended as soon as its point finishes, in one write; a sweep
//! that is interrupted resumes from the rows already in the file: they are read back (a last
//! line cut short by the interruption is dropped), checked against the points of this sweep
//! (same header, same inputs for each id, or an error naming the first mismatch) and only the
//! missing points are run. When every point is done the file is rewritten in point order.
//! Progress ([`SweepProgress`]) counts the points computed in this run only: a resumed sweep
//! reports how many rows it read back, and then counts from 0 to the number of missing points.
//! Numbers are written in Rust's shortest round-trip form, so a row read back is bit-identical
//! to the row written.
//!
//! # Why points in parallel, and one point per task
//!
//! One point of a payload sweep rebuilds the scenario, fits the path dynamics (the payload
//! changes the inertia) and optimises; each step is sequential, and the points are independent,
//! so the parallelism is across points. The work per point is large against rayon's scheduling
//! cost (µs), so each point is its own task and work stealing balances points of unequal cost
//! (an infeasible point returns in about 1 ms). Rows are written under one mutex, a few hundred
//! bytes per point: nothing against the tens of milliseconds a point takes. The measured
//! scaling is in the README ("Measured figures"); `benches/sweep.rs` times an 8-point sweep
//! at 1 and 2 threads.

mod checked;
mod executor;
mod field;
mod points;
mod row;
mod run;
mod spec;

pub use checked::Sweep;
pub use executor::{RunOptions, SweepProgress, Table};
pub use field::{get_field, set_field, FieldPath};
pub use points::MAX_POINTS;
pub use row::{Row, Status};
pub use run::{evaluate, Outcome};
pub use spec::{FieldSpec, OptimizeSpec, RunKind, SampleKind, Spacing, SweepFile};

/// The figure of a sweep (drawn by [`crate::report`]).
pub use crate::report::sweep_figure as figure;

use crate::scenario::ScenarioError;
use std::path::PathBuf;

/// Errors of a sweep as a whole (a point's own failure is a [`Row`], not an error).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file could not be read.
    #[error("cannot read sweep file '{path}'")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The sweep file does not parse.
    #[error("sweep '{origin}' is not valid: {message}")]
    Parse {
        /// The file.
        origin: String,
        /// What the parser said.
        message: String,
    },
    /// A setting of the sweep is out of range.
    #[error("sweep {item}: {message}")]
    Invalid {
        /// The item (`field[0].steps`, `points`, …).
        item: String,
        /// The value and what was expected.
        message: String,
    },
    /// A field path does not name a number of the scenario.
    #[error("scenario field '{path}': {message}")]
    Field {
        /// The dotted path.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// The base scenario could not be loaded.
    #[error("sweep base scenario")]
    Scenario(#[from] ScenarioError),
    /// The table file could not be read or written.
    #[error("sweep table '{path}'")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The table file holds rows of a different sweep.
    #[error("sweep table '{path}': {message}; it was written by a different sweep — remove it or choose another output folder")]
    Mismatch {
        /// The file.
        path: PathBuf,
        /// The first difference.
        message: String,
    },
    /// The complete table could not be rewritten in point order.
    #[error(transparent)]
    Write(#[from] crate::io::IoError),
    /// The thread pool could not be built.
    #[error("thread pool: {0}")]
    Pool(String),
}

fn invalid(item: impl Into<String>, message: impl Into<String>) -> SweepError {
    SweepError::Invalid {
        item: item.into(),
        message: message.into(),
    }
}
