//! Forward simulation of the elastic system of Carabis & Wen (2022), section 3: rigid links on
//! elastic joints, driven by motors, on a fixed, controlled or free-floating base.
//!
//! # Model
//!
//! Per joint i (link angle q, motor angle q_m on the motor side of the gear N):
//!
//! ```text
//! τ = K (q_m/N − q) + b_l (q̇_m/N − q̇)                                   (eq. 5)
//! I_m q̈_m + b_m q̇_m + (K/N)(q_m/N − q) + (b_l/N)(q̇_m/N − q̇) = τ_m        (eq. 6)
//! ```
//!
//! and the links, base and payload obey eq. 3 with that τ: the fixed-base forward dynamics
//! (fixed base, or a controlled base held still by the ideal wrench f_b = hold_wrench(q, q̇, q̈),
//! which is recorded), or the free-floating forward dynamics with f_b = 0, the base twist
//! V_B = [ω_B; v_B] (B components) a state and the base pose g = (R_IB, p_IB) integrated on
//! SE(3) from it ([`se3`]). The inertial frame I is B at t = 0.
//!
//! Two drives ([`Command`]):
//!
//! - **position**: q_m(t) prescribed (the paper's perfect motor control), from control samples
//!   held by a zero-order hold (the default: q̇_m = 0 inside an interval), or interpolated
//!   linearly or by a C¹ cubic ([`Hold`]);
//! - **torque**: τ_m(t) prescribed (held per control interval), the motor following eq. 6.
//!
//! # Integrator, and why
//!
//! A fixed step h = T_c / m (T_c the control period), so that every discontinuity of a held
//! command lies on a step boundary and the method keeps its order across it, and every
//! control instant is a step boundary (the record needs no interpolation).
//!
//! - Links (and base twist): classical RK4. The stiffest link dynamics are the locked-motor
//!   modes (K x = ω² M x, [`modes`]); by default m is the smallest with ω_max h ≤ 0.02 rad at
//!   the initial configuration ([`Substeps::Auto`]).
//! - Motors (torque drive): eq. 6 is linear in (q_m, q̇_m) with a pole near −b_m/I_m ≈
//!   −5·10⁴ s⁻¹ in the case study, which would force an explicit step below 5·10⁻⁵ s. The
//!   exponential-time-differencing RK4 of [`etd`] integrates that linear part exactly and
//!   reduces to RK4 on the link rows, so one step size serves both.
//! - Base pose: the commutator-free Lie-group RK4 (CF4) of [`se3`] on the same stages: the
//!   rotation stays orthonormal.
//!
//! An adaptive method was not chosen: the command's jumps at every sample (400 Hz) would make
//! it restart at each, the record is wanted at exactly those instants, and the fixed step's
//! error is measured below.
//!
//! # Accuracy (measured)
//!
//! See the tests in `tests/sim.rs` (`convergence_in_step_size`, closed forms, energy and
//! momentum) and the figures in this crate's README section on the simulator.
//!
//! # Use
//!
//! [`Simulator::run`] takes a [`Command`], an initial [`State`] and [`Settings`] and returns a
//! [`Run`]: the [`Record`] at the control instants, a [`Status`], the peak motor torques and the
//! [`Health`] checks (energy balance, momentum drift). [`evaluate`] compares a run with the
//! desired trajectory ([`Metrics`]); [`Plan`] reads a plan folder and builds the commands;
//! [`locked_motor_frequencies`] gives the "brakes-on" modes.

mod error;
pub mod etd;
mod kinematics;
mod metrics;
pub mod modes;
mod plan;
pub mod se3;
pub mod signal;
mod simulator;
mod system;

pub use error::SimError;
pub use kinematics::{end_point_in_base, end_point_inertial};
pub use metrics::{
    evaluate, BaseMotion, EndPointMetrics, Evaluation, JointMetrics, Metrics, Overall,
};
pub use modes::{frequencies_along, joint_space_inertia, locked_motor_frequencies};
pub use plan::{Plan, SUMMARY_FILE, TRAJECTORY_FILE};
pub use se3::BasePose;
pub use signal::{Hold, Sampled, Signal, SignalPoint};
pub use simulator::{
    Command, Health, Progress, Record, Run, Settings, Simulator, State, Status, Substeps,
    DEFAULT_MAX_PHASE,
};
