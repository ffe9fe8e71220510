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
//! Four drives ([`Command`]):
//!
//! - **position**: q_m(t) prescribed (the paper's perfect motor control), from control samples
//!   held by a zero-order hold (the default: q̇_m = 0 inside an interval), or interpolated
//!   linearly or by a C¹ cubic ([`Hold`]);
//! - **torque**: τ_m(t) prescribed (held per control interval), the motor following eq. 6;
//! - **loop**: a digital position loop per joint on q_m at the control rate, with the plan's
//!   τ_m as feedforward, torque saturation, encoder quantisation and noise and a computation
//!   delay ([`control`]); its torque acts as in the torque drive. With zero gains it is the
//!   torque drive exactly; with a 10 % short feedforward its links come within 4.4e-4, 1.1e-4
//!   and 2.8e-5 rad of the position drive at 2, 8 and 32 Hz (no delay; `tests/sim_loop.rs`);
//!   the default loop (10 Hz, one sample of delay) tracks the case study's free-base
//!   feedforward plan to 2.4e-8 rad during the motion with 4.3e-8 rad of residual vibration
//!   (open-loop torque drive: 1.2e-6 and 2e-7 rad). Whether an interval is quiet (one step) is
//!   judged on its feedforward.
//! - **feedback** ([`Command::Feedback`]): the motor loop with a link channel added, a link
//!   encoder or a joint-torque sensor with its own resolution and noise ([`FeedbackLoop`]);
//!   gains from the model by LQR on the sampled single joint, and the stability check of any
//!   sampled loop on the linearised coupled plant, in [`design`];
//! - **coupled feedback** ([`Command::Coupled`]): one centralised law on the motor and link
//!   encoders of all joints with integral action on the link error, its gains by LQR on the
//!   coupled sampled plant, scheduled in λ and checked along the path ([`coupled`],
//!   [`CoupledLoop`]).
//!
//! # Integrator, and why
//!
//! Steps of fixed length within a control interval, h = T_c / m (T_c the control period), so
//! that every discontinuity of a held command lies on a step boundary and the method keeps its
//! order across it, and every control instant is a step boundary (the record needs no
//! interpolation). m may differ between intervals: the default [`Substeps::Accuracy`] takes the
//! fewest steps with ω_max h within a phase bound measured for the integrator in use while the
//! command changes, and ω_max h ≤ 0.25 rad over intervals where it is constant (no jump, no
//! rate: the settling after T_f), ω_max the fastest locked-motor mode at the initial
//! configuration ([`modes`]).
//!
//! - Links (and base twist), position drive: by default ([`Integrator::Rk6`]) Butcher's
//!   seven-stage sixth-order Runge–Kutta method while the command changes (ω_max h ≤ 0.25 rad:
//!   m = 1 on the case study, 400 Hz and 13.3 Hz) and classical RK4 where it is constant (m = 1).
//!   Classical RK4 everywhere ([`Integrator::Rk4`]; ω_max h ≤ 0.07 rad while moving, m = 3), or
//!   ETDRK4 with the locked-motor springs as its exactly integrated linear part
//!   ([`Integrator::Modal`], modes frozen at a reference configuration refreshed every 0.01 rad
//!   of link motion).
//! - Motors (torque drive, motor loop): eq. 6 is linear in (q_m, q̇_m) with a pole near
//!   −b_m/I_m ≈ −5·10⁴ s⁻¹ in the case study, which would force an explicit step below
//!   5·10⁻⁵ s. The exponential-time-differencing RK4 of [`etd`] integrates that linear part
//!   exactly and reduces to RK4 on the link rows, so one step size serves both; these drives
//!   therefore use RK4 on the links whatever the integrator (`Rk6` included).
//! - Base pose: the commutator-free Lie-group RK4 (CF4) of [`se3`] on the twists of the step
//!   (RK4: its four stages; sixth-order steps: the step's start, its two middle stages and its
//!   end): the rotation stays orthonormal. The pose does not feed back into the dynamics; it is
//!   fourth order, 1.6e-9 rad and 1.3e-9 m from the converged pose over the case study's
//!   0.33 rad turn at the default step (RK4 at its accuracy step: 3.1e-9 rad).
//!
//! Why sixth order: the error is made by the fast locked-motor modes, which the zero-order-held
//! command excites at every sample. Per radian of their phase RK4 errs as (ω h)⁴/120, the
//! sixth-order method as 6.6·10⁻⁴ (ω h)⁶, so one sixth-order step per period (7 evaluations)
//! is 40 times more accurate on the case study than three RK4 steps (12). Higher orders would
//! not pay: the step cannot be longer than the period, and the settling's RK4 already sets the
//! floor.
//!
//! The step is chosen for an accuracy of 1e-8 rad in the link angles against the converged
//! solution on the case study. Measured there (naive command, zero-order hold, 28 s motion +
//! 30 s settling, largest link-angle difference from RK4 at m = 24 over all control instants;
//! time per run on the shared, loaded build machine, fixed / free base):
//!
//! | integrator, steps per period (moving / quiet) | error, fixed base (rad) | error, free base (rad) | time, free base |
//! |---|---|---|---|
//! | RK4, 11 / 11 (ω_max h ≤ 0.02, the first default) | 2.2e-11 | 2.2e-11 | 2.98 s |
//! | RK4, 1 / 1 | 3.3e-7 | 3.3e-7 | 0.37 s |
//! | RK4, 2 / 1 | 2.1e-8 | 2.1e-8 | 0.59 s |
//! | RK4, 3 / 1 (`Rk4` at its accuracy step) | 4.2e-9 | 4.2e-9 | 0.55 s |
//! | modal, 3 / 1 | 5.9e-9 | 1.6e-9 | 0.65 s |
//! | **sixth order, 1 / RK4 1 (the default)** | **1.2e-10** | **9.9e-11** | **0.41 s** |
//! | sixth order, 2 / 2 | 4.2e-12 | 5.7e-12 | 0.96 s |
//!
//! RK4's error is fourth order (a factor 16 per halving), the sixth-order steps' sixth order
//! (`sim_accuracy`); with them the 30 s of settling at one RK4 step per period set the floor
//! (9e-11 rad of the default's 1e-10). Most of the error comes from the jumps of the zero-order
//! hold: with a linear hold RK4 at m = 1 is within 1.1e-10 rad. The modal integrator is exact
//! on linear joints (a link on its axis: 5e-14 rad at m = 1 against 8.7e-7 for RK4) and 2700
//! times more accurate on free vibration (0.01 rad on seven joints for 10 s: 8.2e-9 against
//! 2.2e-5 rad at m = 1), but on the moving case study its error is only half RK4's (the
//! inertia's dependence on q, outside its linear part, dominates there) while its modal
//! transforms cost about 20 %. A phase bound sets the default rather than an absolute
//! tolerance: the error scales with how hard the command excites the springs, so a command much
//! more violent than the case study's (e.g. the ±0.2 rad random zero-order-hold steps of the
//! single-joint tests) needs `Substeps::Auto` with ω_max h ≤ 0.02 or a fixed count; check with
//! twice the steps when in doubt. An adaptive method was not chosen: the command's jumps at
//! every sample (400 Hz) would make it restart at each, and the record is wanted at exactly
//! those instants.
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
//! ([`Health`]).
//!
//! # A base moving at t = 0
//!
//! [`State::base_twist`] may be non-zero: the simulator integrates a free base from any twist.
//! A plan made for such a base ([`crate::moving_base`]) is simulated from the scenario's
//! `base.initial_twist` ([`crate::study::simulate`]), and the metrics' desired base path is
//! propagated from the recorded initial twist.
//!
//! # Gravity
//!
//! The model's gravity g is given in the arm's root frame A; on a free base it is that vector
//! at t = 0 (when I coincides with B), fixed in the inertial frame I thereafter
//! ([`kinematics::inertial_gravity`]).
//!
//! - Fixed or controlled base: the links move under gravity; a controlled base is held against
//!   it, so its recorded hold wrench carries the weight (−m_total [c × g; g] for an arm at
//!   rest), and the energy balance includes the gravity potential.
//! - Free base: uniform gravity accelerates every body alike, so the motion relative to a frame
//!   falling freely with g is exactly the zero-gravity motion (equivalence principle). The
//!   simulator integrates that motion (the model without gravity) and records the inertial
//!   one: every point ½ g t² lower, every body velocity g t faster, the attitude and the joint
//!   motion unchanged; linear momentum grows by m_total g t. The health checks are taken in the
//!   falling frame, where they are the zero-gravity ones: the momentum drift there is
//!   h_I(t) − h_I(0) − ∫ gravity wrench (the wrench [c × m g; m g] integrated along the COM's
//!   path), and the energy balance is E = T + U_g less the terms of the fall, which cancel in
//!   closed form. Taken in I instead, a momentum drift δP would show up as δP × ½ g t² and
//!   δP·g t, growing with the fall without any new integration error.
//!
//! # Accuracy at the fine step (measured)
//!
//! With ω_max h ≤ 0.02 ([`Substeps::Auto`], [`DEFAULT_MAX_PHASE`]; m = 11 on the case study):
//!
//! - the free-base feedforward plan, 28 s + 30 s, differs from m = 18 by 1.7e-11 rad; the
//!   system momentum drifts by 4.1e-10 of its scale (9.2e-10 at m = 9, 5.8e-11 at m = 18) and
//!   the energy balance closes to 9e-12 of the stored energy;
//! - torque drive: converged to 3e-10 rad for m = 3 … 22; there the rounding of the motor
//!   propagator over 2.5·10⁵ steps, slowly forgotten through the motor's slow pole
//!   (−0.26 s⁻¹), sets the floor.
//!
//! `tests/sim_*.rs` check these properties on every run: closed-form single joints
//! (`sim_closed_forms`), fourth and sixth order (`sim_accuracy`), momentum and energy
//! (`sim_conservation`), torque drive against position drive, controlled base against the
//! momentum rate, a heavy free base against a fixed one (`sim_drives`).
//! `tests/sim_step.rs` checks the default step against the converged solution on the case
//! study and the modal integrator's exactness (`cargo test --release --test sim_step --
//! --ignored --nocapture` prints the table above).
//!
//! Cost (`benches/sim.rs`, one run measures the default, RK4 at its accuracy step and the
//! first default): on the idle build machine the default runs the 58 s case study in 254 ms on
//! a free base (228 times real time) and 201 ms on a fixed one (288 times), 1.3–1.5 times RK4 at
//! its accuracy step and 7 times the first default. Two thirds of the time is in the
//! articulated-body algorithm.
//!
//! # Use
//!
//! [`Simulator::run`] takes a [`Command`], an initial [`State`] and [`Settings`] and returns a
//! [`Run`]: the [`Record`] at the control instants, a [`Status`], the peak motor torques and the
//! [`Health`] checks (energy balance, momentum drift). [`evaluate`] compares a run with the
//! desired trajectory ([`Metrics`]); [`crate::plan::Plan`] builds the commands (`from_plan`);
//! [`locked_motor_frequencies`] gives the "brakes-on" modes.

pub mod control;
pub mod coupled;
pub mod design;
mod error;
pub mod etd;
mod from_plan;
pub mod kinematics;
pub mod metrics;
mod modal;
pub mod modes;
pub mod se3;
pub mod signal;
mod simulator;
mod system;

pub use crate::io::{SUMMARY_FILE, TRAJECTORY_FILE};
pub use control::{
    Encoder, FeedbackLoop, FeedbackSettings, Gains, LinkFeedback, LinkGains, LinkSensor,
    LoopSettings, LoopSummary, MotorLoop, Sensor, DEFAULT_BANDWIDTH,
};
pub use coupled::{CoupledDesign, CoupledLoop, CoupledSettings};
pub use design::{Design, LoopCheck};
pub use error::SimError;
pub use kinematics::{end_point_in_base, end_point_inertial};
pub use metrics::{
    evaluate, BaseMotion, EndPointMetrics, Evaluation, JointMetrics, Metrics, Overall,
};
pub use modal::REFRESH_ANGLE;
pub use modes::{frequencies_along, joint_space_inertia, locked_motor_frequencies};
pub use se3::BasePose;
pub use signal::{Hold, Sampled, Signal, SignalPoint};
pub use simulator::{
    Command, Health, Integrator, Progress, Record, Run, Settings, Simulator, State, Status,
    Substeps, DEFAULT_MAX_PHASE, DEFAULT_MOVING_PHASE, DEFAULT_QUIET_PHASE, MAX_INTERVALS,
    RK6_MOVING_PHASE,
};
