//! # flextraj-dynamics
//!
//! Spatial algebra, robot models built from URDF, and rigid-body dynamics of an arm on a fixed
//! or floating base, for the trajectory planner flextraj.
//!
//! - [`spatial`]: motion and force six-vectors (angular first), Plücker transforms, rigid-body
//!   inertia.
//! - [`model`]: the arm's kinematic tree from a URDF or the project's TOML model file, elastic
//!   drives, base, payload, the validated [`Model`].
//! - [`algorithms`]: inverse and forward dynamics, mass matrices, Jacobians, momentum, for a
//!   fixed, controlled or free-floating base, writing into a reusable [`Workspace`].
//!
//! Conventions: SI units, angles in rad; six-vectors angular first (`[ω; v]`, `[n; f]`); every
//! quantity's frame is named where it is documented.
#![warn(missing_docs)]

pub mod algorithms;
mod error;
pub mod model;
pub mod spatial;
mod workspace;

pub use error::Error;
pub use model::{Base, Body, Chain, Drive, Joint, Model, ModelSpec, Payload};
pub use spatial::{Force, Inertia, Motion, Transform};
pub use workspace::Workspace;
