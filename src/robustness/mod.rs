//! How a plan degrades when the plant differs from the planning model: seeded Monte Carlo over
//! parameter errors, a one-at-a-time sensitivity table, and figures.
//!
//! # Uncertainty file
//!
//! A TOML table per uncertain parameter:
//!
//! ```toml
//! [stiffness]               # K of every joint, relative
//! distribution = "normal"   # "normal": spread = standard deviation; "uniform": half-width
//! spread = 0.1
//! bias = 0.0                # optional, added to every draw (a known error: spread = 0)
//! ```
//!
//! Relative parameters scale the nominal value by (1 + δ): `stiffness` (K), `motor_damping`
//! (b_m), `motor_inertia` (I_m), `gear_ratio` (N) — one draw per joint —, `payload_mass`,
//! `payload_inertia`, `base_mass`, `base_inertia` — one draw each. Absolute parameters add δ:
//! `link_damping` (b_l, N·m·s/rad, per joint, clamped at 0), `payload_com` (m, per axis of the
//! carrying body's frame), `mount_angle` (rad, a rotation vector of the arm's root in the base,
//! per axis), `mount_position` (m, per axis).
//!
//! # Trials
//!
//! Trial k draws from an RNG seeded with a mix of (seed, k) (`StdRng`, portable), so that its
//! draw does not depend on which thread runs it or in which order: the outcome is a function of
//! the seed. Each trial builds the perturbed [`Model`] and simulates every command of the case
//! (the same draw for all), by default in the position drive (perfect motor control of the
//! command's q_m) or through the motor loop ([`crate::sim::MotorLoop`], gains from the planning
//! model, the encoder noise of trial k seeded from (seed, k) as well). Per command it keeps:
//! the tracking error, max |q − q_d| over the joints and the control instants of the motion;
//! the residual vibration, the largest half swing of a joint after T_f; the peak motor torque over
//! the joints; for a free base the base attitude drift, the rotation between the base attitude
//! at the end of the run and that of the unperturbed plant under the same command. (In the
//! position drive the peak torque is the one eq. 6 needs for the held command, whose jumps carry
//! no rate: essentially τ/N; through the loop it is the torque applied.)
//!
//! The sensitivity table perturbs one parameter at a time to bias ± spread (every joint or axis
//! alike), all others exact, and sorts the parameters by the first command's worst tracking.
//!
//! # Measured on the case study
//!
//! `scenarios/uncertainty/case_study.toml` (K and b_m 10 % normal, payload mass 10 % uniform,
//! payload COM 1 cm, base inertia 5 %, mount attitude 5 mrad), 1,000 trials, seed 1, free base,
//! position drive, 28 s motion + 10 s settling:
//!
//! | command | tracking p50 / p95 (rad) | residual p50 / p95 (rad) | base drift p95 (rad) |
//! |---|---|---|---|
//! | feedforward | 2.4e-2 / 5.2e-2 (nominal 2.1e-10) | 1.8e-2 / 4.8e-2 | 1.5e-2 |
//! | naive | 1.07e-1 / 1.21e-1 | 4.7e-2 / 5.5e-2 | 3.1e-2 |
//! | fixed-base | 1.44e-1 / 1.88e-1 | 7.2e-2 / 1.14e-1 | 3.7e-2 |
//!
//! One at a time, the feedforward's tracking error is 1.0e-2 rad for K ∓ 10 %, 5.0e-3 for the
//! payload mass ∓ 10 %, 1.8e-3 for the base inertia ∓ 5 %, 7.5e-4 for the payload COM ∓ 1 cm,
//! 2.6e-4 for the mount ∓ 5 mrad, and b_m does not act in the position drive: the stiffness is
//! what an inverted command needs to know best. Cost: 1,000 trials of the three commands
//! (3 × 38 s simulated each at the default step) with the sensitivity table in 5 min 19 s on two
//! idle cores, 597 s of CPU, about 0.6 s of one core per trial (`flextraj robustness --trials
//! 1000`; 24 trials in `benches/robustness.rs`).

mod case;
mod outcome;
mod perturb;
mod run;
mod uncertainty;

pub use case::{Case, CaseCommand, CaseOptions, Execution};
pub use outcome::{
    CommandOutcome, Envelope, Percentiles, RobustnessOutcome, SensitivityRow, TrialMetrics,
};
pub use perturb::perturb;
pub use run::{monte_carlo, robustness};
pub use uncertainty::{trial_rng, Distribution, Draw, Parameter, Spread, Uncertainty};

/// `trials.csv` of an outcome (written by [`crate::io`]).
pub use crate::io::robustness::trials_csv;
/// The figures of an outcome (drawn by [`crate::report`]).
pub use crate::report::robustness_figures as figures;

use crate::sim::SimError;

/// An error of the robustness analysis.
#[derive(Debug, thiserror::Error)]
pub enum RobustnessError {
    /// The uncertainty file is wrong.
    #[error("{file}: {message}")]
    Uncertainty {
        /// The file (or a name for the text).
        file: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// Bad settings.
    #[error("{item} = {value}, expected {expected}")]
    Invalid {
        /// What.
        item: String,
        /// The value given.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A perturbed model could not be built.
    #[error("trial {trial}: the perturbed model is invalid ({message})")]
    Model {
        /// Trial index (or "sensitivity").
        trial: String,
        /// Why.
        message: String,
    },
    /// The simulator refused its input.
    #[error(transparent)]
    Sim(#[from] SimError),
}
