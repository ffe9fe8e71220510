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
//! # Energy balance
//!
//! With δ = q_m/N − q and E = T(q, q̇, V_B) + Σ ½ K δ² (+ Σ ½ I_m q̇_m² in the torque drive,
//! + the gravity potential on a fixed or controlled base), eqs. 3, 5 and 6 give
//!
//! ```text
//! position drive:  dE/dt = Σ τ q̇_m / N − Σ b_l δ̇²
//! torque drive:    dE/dt = Σ τ_m q̇_m − Σ b_m q̇_m² − Σ b_l δ̇²
//! ```
//!
//! (a controlled base is held still, so its wrench does no work). The simulator integrates the
//! right-hand side as an extra state w with the same stages, adds the spring energy
//! Σ ½ K (δ₊² − δ₋²) a held command injects at each jump, and reports max |E − E(0) − w|
//! ([`Health`]). On a free base the check (and the momentum check) assumes zero gravity, as in
//! orbit: the model's gravity, given in the arm's root frame, would accelerate the whole system.
//!
//! An adaptive method was not chosen: the command's jumps at every sample (400 Hz) would make
//! it restart at each, the record is wanted at exactly those instants, and the fixed step's
//! error is measured below.
//!
//! # Accuracy (measured)
//!
//! On the case study (400 Hz command, fastest locked-motor mode 13.3 Hz):
//!
//! - Order: naive command (zero-order hold), fixed base, 28 s + 10 s; the largest link-angle
//!   difference between m and 2m steps per period is 3.0e-7, 1.9e-8, 1.2e-9, 7.3e-11 rad for
//!   m = 1, 2, 4, 8 — a factor 16 per halving, fourth order across the command's jumps.
//! - Default step (m = 11, h = 0.23 ms): the free-base feedforward plan, 28 s + 30 s, differs
//!   from m = 18 by 1.7e-11 rad; the system momentum drifts by 4.1e-10 of its scale (9.2e-10 at
//!   m = 9, 5.8e-11 at m = 18) and the energy balance closes to 9e-12 of the stored energy.
//! - Torque drive: converged to 3e-10 rad for m = 3 … 22; there the rounding of the motor
//!   propagator over 2.5·10⁵ steps, slowly forgotten through the motor's slow pole
//!   (−0.26 s⁻¹), sets the floor.
//!
//! `tests/sim_*.rs` check these properties on every run: closed-form single joints
//! (`sim_closed_forms`), fourth order (`sim_accuracy`), momentum and energy
//! (`sim_conservation`), torque drive against position drive, controlled base against the
//! momentum rate, a heavy free base against a fixed one (`sim_drives`).
//!
//! Cost: 3.8 s per 57.9 s simulated on a free base (real-time factor ≈ 15; fixed base ≈ 23),
//! four-fifths of it in the articulated-body algorithm (`benches/sim.rs`).
//!
//! # Use
//!
//! [`Simulator::run`] takes a [`Command`], an initial [`State`] and [`Settings`] and returns a
//! [`Run`]: the [`Record`] at the control instants, a [`Status`], the peak motor torques and the
//! [`Health`] checks (energy balance, momentum drift). [`evaluate`] compares a run with the
//! desired trajectory ([`Metrics`]); [`crate::plan::Plan`] builds the commands (`from_plan`);
//! [`locked_motor_frequencies`] gives the "brakes-on" modes.

mod error;
pub mod etd;
mod from_plan;
pub mod kinematics;
pub mod metrics;
pub mod modes;
pub mod se3;
pub mod signal;
mod simulator;
mod system;

pub use crate::io::{SUMMARY_FILE, TRAJECTORY_FILE};
pub use error::SimError;
pub use kinematics::{end_point_in_base, end_point_inertial};
pub use metrics::{
    evaluate, BaseMotion, EndPointMetrics, Evaluation, JointMetrics, Metrics, Overall,
};
pub use modes::{frequencies_along, joint_space_inertia, locked_motor_frequencies};
pub use se3::BasePose;
pub use signal::{Hold, Sampled, Signal, SignalPoint};
pub use simulator::{
    Command, Health, Progress, Record, Run, Settings, Simulator, State, Status, Substeps,
    DEFAULT_MAX_PHASE, MAX_INTERVALS,
};
