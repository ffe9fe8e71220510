//! The crate's one error type: every library call of flextraj returns `Result<_, Error>`.
//!
//! Each stage keeps its own error enum, which names the item, the value and what was expected
//! ([`ScenarioError`], [`PathError`], [`FeedforwardError`], [`MotorError`], [`OptimizeError`],
//! [`SimError`], [`SweepError`], [`RobustnessError`], [`IoError`], and those of the dynamics, profile, testbed and plot crates);
//! `Error` wraps them without changing their messages, so that a caller can match on the stage
//! or print the message as it is.

use crate::feedforward::FeedforwardError;
use crate::io::IoError;
use crate::motor::MotorError;
use crate::optimize::OptimizeError;
use crate::path::PathError;
use crate::robustness::RobustnessError;
use crate::scenario::ScenarioError;
use crate::sim::SimError;
use crate::sweep::SweepError;

/// Any error of flextraj's library calls.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The scenario file or its contents.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A joint-space path.
    #[error(transparent)]
    Path(#[from] PathError),
    /// The collision model, or a motion that collides.
    #[error(transparent)]
    Geometry(#[from] crate::geometry::GeometryError),
    /// The time law.
    #[error(transparent)]
    Profile(#[from] flextraj_profile::ProfileError),
    /// The feedforward (inverse dynamics along the path).
    #[error(transparent)]
    Feedforward(#[from] FeedforwardError),
    /// The motor inversion.
    #[error(transparent)]
    Motor(#[from] MotorError),
    /// Sampling a plan (sizes, non-finite values).
    #[error(transparent)]
    Plan(#[from] crate::plan::PlanError),
    /// A size computed from the input exceeds its documented limit.
    #[error(transparent)]
    Limit(#[from] crate::limits::LimitError),
    /// The rigid-body quantities at one state.
    #[error(transparent)]
    Inspect(#[from] crate::inspect::InspectError),
    /// The optimiser's input, or an infeasible problem.
    #[error(transparent)]
    Optimize(#[from] OptimizeError),
    /// The simulator's input.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A design sweep as a whole (its file, fields, table).
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// A robustness analysis (its uncertainty file, settings, perturbed models).
    #[error(transparent)]
    Robustness(#[from] RobustnessError),
    /// Reading or writing files.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The rigid-body dynamics.
    #[error(transparent)]
    Dynamics(#[from] flextraj_dynamics::Error),
    /// The single-joint testbed.
    #[error(transparent)]
    Testbed(#[from] flextraj_testbed::TestbedError),
    /// A figure or report.
    #[error(transparent)]
    Plot(#[from] flextraj_plot::Error),
    /// A setting out of its range.
    #[error("{item} {value}: expected {expected}")]
    Invalid {
        /// The setting, as the library and the scenario name it (`rate`, `limits.margin`, …).
        item: String,
        /// The value given.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A combination of settings that does not make sense.
    #[error("{0}")]
    Usage(String),
    /// An error with what was being done when it happened (the message holds both; the
    /// inner error is not repeated as a source).
    #[error("{context}: {inner}")]
    Context {
        /// What was being done.
        context: String,
        /// The error.
        inner: Box<Error>,
    },
}

impl Error {
    /// This error with `context` in front of its message.
    pub fn context(self, context: impl Into<String>) -> Error {
        Error::Context {
            context: context.into(),
            inner: Box::new(self),
        }
    }

    /// The optimiser's error inside this one (through any context), if it is one: how a
    /// caller tells an infeasible problem ([`OptimizeError::Infeasible`]) from bad input.
    pub fn optimize_error(&self) -> Option<&OptimizeError> {
        match self {
            Error::Optimize(e) => Some(e),
            Error::Context { inner, .. } => inner.optimize_error(),
            _ => None,
        }
    }
}
