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
//! quantity's frame is named where it is documented. Frames: A, the arm's root link (inertial
//! for a fixed base, gravity given in it); one frame per body, its link's frame; B, the base,
//! origin at its centre of mass.
//!
//! Invalid input is an [`Error`] naming the item, the value and what was expected; nothing
//! panics on user data, prints, or touches files (a URDF is given as text).
//!
//! # Example: a pendulum on a free-floating base
//!
//! ```
//! use flextraj_dynamics::algorithms::{free_forward_dynamics, rnea};
//! use flextraj_dynamics::model::shapes::solid_cylinder;
//! use flextraj_dynamics::{
//!     Base, Body, Chain, Drive, Inertia, Joint, Model, ModelSpec, Motion, Transform, Workspace,
//! };
//! use nalgebra::{Matrix3, Vector3};
//!
//! // One link turning about z, its 2 kg at 0.5 m along x.
//! let link = Body {
//!     name: "link".into(),
//!     inertia: Inertia::from_com(2.0, Vector3::new(0.5, 0.0, 0.0), Matrix3::identity() * 0.01),
//!     merged: vec![],
//! };
//! let hinge = Joint {
//!     name: "hinge".into(),
//!     parent: None,
//!     origin: Transform::identity(),
//!     axis: Vector3::z(),
//!     lower: -3.0,
//!     upper: 3.0,
//!     velocity_limit: 2.0,
//! };
//! let chain = Chain::new("mount", vec![link], vec![hinge])?;
//! let base = Base {
//!     inertia: Inertia::from_com(50.0, Vector3::zeros(), solid_cylinder(50.0, 0.3, 1.0)?),
//!     root_pose: Transform::from_translation(Vector3::new(0.0, 0.0, 0.5)),
//! };
//! let drive = Drive {
//!     stiffness: 100.0,
//!     link_damping: 0.0,
//!     gear_ratio: 10.0,
//!     motor_inertia: 1e-4,
//!     motor_damping: 0.1,
//! };
//! let model = Model::new(ModelSpec {
//!     chain,
//!     drives: vec![drive],
//!     motor_torque_limit: vec![5.0],
//!     base,
//!     payload: None,
//!     gravity: Vector3::zeros(),
//! })?;
//!
//! let mut ws = Workspace::new(&model); // sized once; no algorithm allocates afterwards
//! // Fixed base: τ = (I_zz + m l²) q̈ = (0.01 + 2 · 0.25) · 1.
//! let tau = rnea(&model, &mut ws, &[0.3], &[0.0], &[1.0])?;
//! assert!((tau[0] - 0.51).abs() < 1e-12);
//! // Free base: the same torque gives a larger joint acceleration, since the base turns back.
//! let (base_acc, qdd) = free_forward_dynamics(&model, &mut ws, &[0.3], &[0.0], &[0.51], &Motion::zero())?;
//! assert!(qdd[0] > 1.0 && base_acc.angular.z < 0.0);
//! # Ok::<(), flextraj_dynamics::Error>(())
//! ```
//!
//! # Tests
//!
//! The integration tests check closed forms, identities between independent algorithms on the
//! case study and on seeded random trees, conservation laws, the URDF against the project's
//! model file, bad input, accuracy and the absence of allocation. The number of random trees is
//! read from `FLEXTRAJ_STRESS_CASES` (default 40): for a long run,
//! `FLEXTRAJ_STRESS_CASES=10000 cargo test -p flextraj-dynamics --release`.
#![warn(missing_docs)]

pub mod algorithms;
mod error;
pub mod model;
pub mod spatial;
mod workspace;

pub use error::Error;
pub use model::{Base, BaseMode, Body, Chain, Drive, Joint, Model, ModelSpec, Payload};
pub use spatial::{Force, Inertia, Motion, Transform};
pub use workspace::Workspace;
