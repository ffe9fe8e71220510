//! The robot model: the arm's kinematic tree ([`Chain`], from a URDF or the project's TOML
//! model file), its elastic drives ([`Drive`]), the base ([`Base`]), a rigidly held payload
//! ([`Payload`]), the links' collision shapes ([`collision`]), inertia helpers for uniform solids ([`shapes`]), and the validated
//! [`Model`] that the dynamics algorithms read.
//!
//! Frames: A is the root link's frame (inertial for a fixed base; gravity is given in it);
//! each body's frame is its link's frame (see [`chain`] for the joint transform); B is the
//! base frame, origin at the base COM, holding A at pose [`Base::root_pose`].

mod base;
pub mod chain;
pub mod collision;
mod drive;
mod payload;
mod robot;
pub mod shapes;
mod urdf;

pub use base::{Base, BaseMode, ParseBaseModeError};
pub use chain::{Body, Chain, Joint, MergedLink};
pub use collision::{LinkShape, Shape};
pub use drive::Drive;
pub use payload::Payload;
pub use robot::{Model, ModelSpec};
pub use urdf::UrdfWarning;
