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
//! A draw never makes the plant meaningless. A normal draw is truncated at ±4 standard
//! deviations ([`NORMAL_TRUNCATION`]: beyond, it is drawn again), so every δ lies in bias ±
//! 4·spread (normal) or bias ± spread (uniform); a relative parameter whose lowest δ gives a
//! factor 1 + δ ≤ 0 (a stiffness, inertia, mass or gear ratio ≤ 0; for `motor_damping`, < 0: a
//! negative damping) is an error when the file is read, naming the parameter, its spread and
//! the bound (`[stiffness]` uniform with spread 1.5 draws K ≤ 0; normal with spread 0.3 reaches
//! δ = −1.2). The link damping, absolute, is clamped at 0 instead.
//!
//! # Trials
//!
//! Trial k draws from an RNG seeded with a mix of (seed, k) (`StdRng`, portable), so that its
//! draw does not depend on which thread runs it or in which order: the outcome is a function of
//! the seed. Each trial builds the perturbed `Model` and simulates every command of the case
//! (the same draw for all), by default in the position drive (perfect motor control of the
//! command's q_m), in the torque drive (the command's motor torque, open loop), through the
//! motor loop ([`crate::sim::MotorLoop`], gains from the planning model, the encoder noise of
//! trial k seeded from (seed, k) as well) or through the centralised feedback
//! ([`crate::sim::coupled`]: designed once on the planning model along the plan's path, the
//! link encoder's noise of trial k seeded from (seed, k); the design's sampled loop is also
//! checked, linearised, on every trial's plant). The draws depend on the seed and the trial
//! alone, so runs with different drives and the same seed see the same plants. Per command it
//! keeps: the tracking error, max |q − q_d| over the joints and the control instants of the
//! motion; the residual vibration, the largest half swing of a joint after T_f; the peak motor
//! torque over the joints, and against each motor's limit; for a free base the base attitude
//! drift, the rotation between the base attitude at the end of the run and that of the
//! unperturbed plant under the same command; whether the loop saturated. (In the position
//! drive the peak torque is the one eq. 6 needs for the held command, whose jumps carry no
//! rate: essentially τ/N; in the torque drive and through a loop it is the torque applied.)
//!
//! The sensitivity table perturbs one parameter at a time to bias ± spread (every joint or axis
//! alike), all others exact, and sorts the parameters by the first command's worst tracking.
//!
//! The figures of the case study (1,000 trials) and their cost are in the README ("Measured
//! figures"); `benches/robustness.rs` runs 24 trials.

mod case;
mod outcome;
mod perturb;
mod run;
mod uncertainty;

pub use case::{Case, CaseCommand, CaseOptions, Execution};
pub use outcome::{
    CommandOutcome, Envelope, LoopChecks, Percentiles, RobustnessOutcome, SensitivityRow,
    TrialMetrics,
};
pub use perturb::perturb;
pub use run::{monte_carlo, robustness};
pub use uncertainty::{
    trial_rng, Distribution, Draw, Parameter, Spread, Uncertainty, NORMAL_TRUNCATION,
};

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
