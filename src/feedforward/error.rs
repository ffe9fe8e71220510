//! The error of the feedforward, apart so that the base-motion stage ([`crate::moving_base`])
//! can return it without importing the feedforward it serves.

/// Errors of the feedforward.
#[derive(Debug, thiserror::Error)]
pub enum FeedforwardError {
    /// The dynamics rejected the model or a state.
    #[error("dynamics: {0}")]
    Dynamics(#[from] flextraj_dynamics::Error),
    /// A setting is out of range.
    #[error("{name} = {value}: expected {expected}")]
    Setting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The path and the model disagree.
    #[error("the path has {path} joints but the model has {model}")]
    Dof {
        /// Joints of the path.
        path: usize,
        /// Joints of the model.
        model: usize,
    },
}
