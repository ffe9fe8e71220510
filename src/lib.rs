//! # flextraj
//!
//! Trajectory planning for flexible-joint robot arms on floating bases, after Carabis & Wen,
//! "Trajectory Generation for Flexible-Joint Space Manipulators" (Front. Robot. AI, 2022).
//!
//! The pipeline: a robot model and a joint-space path q(λ) → a bounded-snap time law λ(t) from
//! limits η → the desired link trajectory q_d(t) → inverse elastic dynamics → the feedforward motor
//! trajectory q_m(t), its motor torque τ_m(t) and base wrench f_b(t) → the shortest η that keeps
//! every limit → a forward simulation that proves the plan.
#![warn(missing_docs)]

pub use flextraj_dynamics as dynamics;
pub use flextraj_plot as plot;
pub use flextraj_profile as profile;
pub use flextraj_testbed as testbed;

pub mod chebyshev;
pub mod feedforward;
pub mod motor;
pub mod optimize;
pub mod output;
pub mod path;
pub mod pathdyn;
pub mod plan;
pub mod scenario;
pub mod sim;
pub mod sweep;
pub mod trajectory;
