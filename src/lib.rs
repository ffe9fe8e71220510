//! # flextraj
//!
//! Trajectory planning for flexible-joint robot arms on floating bases, after Carabis & Wen,
//! "Trajectory Generation for Flexible-Joint Space Manipulators" (Front. Robot. AI, 2022).
//!
//! The pipeline: a robot model and a joint-space path q(λ) → a bounded-snap time law λ(t) from
//! limits η → the desired link trajectory q_d(t) → inverse elastic dynamics → the feedforward motor
//! trajectory q_m(t), its motor torque τ_m(t) and base wrench f_b(t) → the shortest η that keeps
//! every limit → a forward simulation that proves the plan.
//!
//! Every result of the `flextraj` command line is a typed library call in [`study`], written and
//! read by [`io`]. The paper's section 6.1 comparison, from Rust:
//!
//! ```
//! use flextraj::{scenario::Scenario, study};
//! let scenario = Scenario::load(None)?; // the built-in case study
//! let options = study::CompareOptions { settle: 1.0, ..Default::default() };
//! let table = study::compare(&scenario, &options, &mut |_| {})?;
//! assert!(table.rows[1].max_error_during() < 1e-8); // feedforward on a fixed base tracks
//! # Ok::<(), flextraj::Error>(())
//! ```
#![warn(missing_docs)]

pub use flextraj_dynamics as dynamics;
pub use flextraj_plot as plot;
pub use flextraj_profile as profile;
pub use flextraj_testbed as testbed;

pub use error::Error;

pub mod bspline;
pub mod chebyshev;
mod error;
pub mod feedforward;
pub mod geometry;
pub mod ik;
pub mod inspect;
pub mod io;
pub mod limits;
pub mod motor;
pub mod moving_base;
pub mod named;
pub mod optimize;
pub mod path;
pub mod pathdyn;
pub mod pathopt;
pub mod plan;
pub mod report;
pub mod robustness;
pub mod scenario;
pub mod sim;
pub mod study;
pub mod sweep;
pub mod trajectory;
