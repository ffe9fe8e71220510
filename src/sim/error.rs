//! Errors of the simulator: invalid input, each message naming the item, the value and what was
//! expected. Numerical outcomes (a state that stops being finite) are not errors but a
//! [`Status`](super::Status) on the result.

use std::path::PathBuf;

/// Everything that can be wrong with the input of a simulation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A vector or table has the wrong length.
    #[error("{what} has {len} entries, expected {expected}")]
    Length {
        /// What was measured ("command channels", "initial q", …).
        what: String,
        /// Its length.
        len: usize,
        /// The length expected (the number of joints, usually).
        expected: usize,
    },
    /// A setting or a number out of its range.
    #[error("{item} = {value}, expected {expected}")]
    Invalid {
        /// The setting ("settle time", "control period", "initial q_3", …), with its unit.
        item: String,
        /// The value found.
        value: f64,
        /// What was expected ("≥ 0 s", "finite", …).
        expected: String,
    },
    /// The torque drive needs a motor inertia on every joint.
    #[error(
        "joint '{joint}': motor inertia I_m = {value} kg·m², expected > 0 for the torque drive \
         (eq. 6 is then second order in q_m)"
    )]
    MotorInertia {
        /// The joint's name.
        joint: String,
        /// I_m.
        value: f64,
    },
    /// A plan file is missing, unreadable or malformed.
    #[error("{}{}: {message}", file.display(), location(*line, *column))]
    PlanFile {
        /// The file.
        file: PathBuf,
        /// 1-based line, when the problem is on one line.
        line: Option<u64>,
        /// 1-based column (field number), when the problem is in one field.
        column: Option<usize>,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A plan does not fit the scenario or the simulation asked for.
    #[error("plan '{}': {message}", dir.display())]
    PlanMismatch {
        /// The plan folder.
        dir: PathBuf,
        /// What does not fit.
        message: String,
    },
    /// An output file could not be written.
    #[error("cannot write '{}'", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A mass matrix that should be symmetric positive definite is not, numerically.
    #[error("{what} is not numerically positive definite")]
    NotPositiveDefinite {
        /// The matrix and where it was formed.
        what: String,
    },
    /// The rigid-body dynamics rejected its input.
    #[error("dynamics: {0}")]
    Dynamics(#[from] flextraj_dynamics::Error),
    /// The run would take more integration steps than the documented limit.
    #[error(transparent)]
    Limit(#[from] crate::limits::LimitError),
}

fn location(line: Option<u64>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(", line {l}, column {c}"),
        (Some(l), None) => format!(", line {l}"),
        _ => String::new(),
    }
}
