//! The motor side of an elastic joint: the motor trajectory q_m(t) that makes the link follow a
//! given torque demand (paper eq. 8), the motor torque τ_m it costs (eq. 6, in continuous time
//! and with the paper's discrete-time motor model, eqs. 12–18), the naive command, and which
//! instant a zero-order-held command sample should stand for.
//!
//! Everything here is per joint and independent of the rigid-body dynamics: it takes the
//! link-side demand v(t) (and the link trajectory q(t)) as numbers, and one
//! [`Drive`] per joint (stiffness K, link damping b_l, gear ratio N, motor inertia I_m, motor
//! damping b_m). Angles: q on the link side, q_m on the motor side (q_m/N is its link-side
//! equivalent). SI units throughout.
//!
//! # 1. Inverting the joint elasticity (eq. 8)
//!
//! The rigid-body dynamics give the link torque τ(t) the link needs to follow q(t). The spring–
//! damper must supply it: τ = K (q_m/N − q) + b_l (q̇_m/N − q̇) (eq. 5). With the demand
//!
//! ```text
//! v(t) = τ(t) + K q(t) + b_l q̇(t)              (N·m; eqs. 7 and 11)
//! ```
//!
//! this reads (K/N) q_m + (b_l/N) q̇_m = v, i.e. with u = N v / K and T = b_l / K
//!
//! ```text
//! q_m + T q̇_m = u            (u: the motor angle a rigid spring would need, rad)
//! ```
//!
//! - b_l = 0: q_m = u = N v / K, and q̇_m = N v̇ / K, q̈_m = N v̈ / K from the demand's derivatives.
//! - b_l > 0: q_m is u through the first-order low pass 1/(1 + T s) (eq. 8), started from the
//!   steady state q_m(0) = N v(0)/K (the motor at rest holding the initial spring torque; then
//!   q̇_m(0) = 0 and q̈_m(0) = u̇(0)/T). [`ElasticInversion`] solves it *exactly* on each control
//!   interval [t_k, t_k + h]: u is interpolated by the quintic Hermite polynomial that matches
//!   u, u̇, ü at both ends (error O(h⁶ u⁽⁶⁾); u̇, ü come from v̇, v̈, which need q⃛ and q⁗), and the
//!   convolution with the exponential kernel is done in closed form. With σ = (t − t_k)/h and
//!   the interpolant u = Σ c_j σʲ, the solution a fraction θ into the interval is
//!
//!   ```text
//!   q_m(t_k + θh) = e^{−θx} q_m(t_k) + Σ_j c_j θʲ ψ_j(θx),     x = h/T,
//!   ψ_j(ξ) = ξ ∫₀¹ e^{−ξ(1−s)} sʲ ds     (ψ_0 = 1 − e^{−ξ},  ψ_j = 1 − (j/ξ) ψ_{j−1})
//!   ```
//!
//!   and q̇_m, q̈_m obey the same filter driven by u̇ and ü (whose interpolants are the
//!   derivatives of u's). ψ_j is evaluated by its power series for ξ < 5 and by the (then
//!   stable) recurrence above; as b_l → 0, x → ∞, e^{−θx} → 0, ψ_j → 1 and the filter tends
//!   continuously to the algebraic case (which the code then takes directly). The map from the
//!   interval's demand data to the new motor state is a fixed set of weights, precomputed once
//!   per joint.
//!
//! With b_l > 0 the motor keeps moving after the link has stopped: q_m relaxes to N v_final/K
//! with time constant T while the spring and damper torques cancel on the link. A plan should
//! go on commanding it until the gap is negligible ([`ElasticInversion::settling_time`]).
//!
//! # 2. Motor torque in continuous time (eq. 6)
//!
//! ```text
//! τ_m = I_m q̈_m + b_m q̇_m + (K/N)(q_m/N − q) + (b_l/N)(q̇_m/N − q̇)      (N·m, motor side)
//! ```
//!
//! ([`motor_torque`]). Along an exact inversion the last two terms are τ/N, the rigid-body
//! torque reflected through the gear.
//!
//! # 3. The paper's discrete-time motor model (eqs. 12–18) and its O(n) equivalent
//!
//! The motor state x = [q_m, q̇_m] obeys ẋ = A x + B τ_m + E z with the link state z = [q, q̇]:
//!
//! ```text
//! A = [ 0, 1 ; −K/(N² I_m), −(b_m + b_l/N²)/I_m ],  B = [0 ; 1/I_m],  E = [0, 0 ; K/(N I_m), b_l/(N I_m)]
//! ```
//!
//! τ_m is held constant over each control interval (zero-order hold: the motor amplifier's
//! torque command). The paper also treats z as held samples ([`LinkHold::Zero`]); but z is the
//! link's own smooth trajectory, and holding it lags it by h/2 on average, an O(h) error in the
//! spring term. [`LinkHold::Linear`] interpolates z linearly between samples (first-order hold),
//! which makes that error O(h²) at no cost. The exact discretisation over one interval is
//!
//! ```text
//! x_{k+1} = A_d x_k + B_d τ_k + G_0 z_k + G_1 z_{k+1}     (G_1 = 0 for the zero-order hold)
//! ```
//!
//! from one matrix exponential of the augmented system ([`DiscreteMotor`]). Stacking
//! q_m,k = C x_k (C = [1, 0]) over the trajectory gives the paper's L V̄ = H τ̄ + P z̄ (eq. 17),
//! where L V̄ are the motor-angle samples (here: the exact ones from section 1), H is lower
//! triangular Toeplitz with the Markov parameters C A_d^{i} B_d, and τ̄ = H⁻¹ (L V̄ − P z̄)
//! (eq. 18). Forward substitution through a lower-triangular Toeplitz matrix is the recursion
//!
//! ```text
//! τ_k = (q_m,k+1 − C (A_d x_k + G_0 z_k + G_1 z_{k+1})) / (C B_d),  then x_{k+1} as above,
//! ```
//!
//! O(1) per sample instead of O(n²) memory and O(n²) work ([`DiscreteMotor::torque_step`],
//! [`DiscreteTorque`]); a test proves it equal to the matrix form.
//!
//! Stability of the recursion: it is the inverse of the sampled motor, so its own dynamics are
//! the zero of C (zI − A_d)⁻¹ B_d ([`DiscreteMotor::sampling_zero`]), and a disturbance of one
//! sample decays as zeroᵏ. Over one interval the motor behaves like 1/(s (I_m s + b)) with
//! a = b/I_m, b = b_m + b_l/N², and the zero is about −1/(a h − 1) for a h ≫ 1 and
//! −(1 − a h/3) for a h ≪ 1. The case-study drives have a ≈ 5·10⁴ 1/s: at 400 Hz a h ≈ 126 and
//! the zero is −0.008, so a disturbance is gone after two samples. An inertia-dominated motor
//! (measured: I_m = 10⁻² kg·m², b_m = 10⁻³ N·m·s/rad, zero −0.99992) instead rings: started
//! from the sampled rate q̇_m(t_0), the torque carries an alternating ripple of O(h) (1.9·10⁻⁵ N·m
//! on a 0.78 N·m peak at 800 Hz, halving with h) that never dies out. The sampled rate is not the
//! rate of the piecewise-constant-torque motion that follows the smooth q_m (for a pure inertia
//! that rate is q̇_m − h² q⃛_m/12); [`DiscreteTorque::start_pinned`] fixes the first torque
//! instead (to the continuous τ_m at t_0 + h/2), which puts the recursion on its smooth
//! solution: the ripple drops to O(h²) (1.5·10⁻⁶ N·m at 800 Hz).
//!
//! What the discrete torque means: τ_k is the constant torque that takes the sampled motor from
//! q_m(t_k) to q_m(t_{k+1}). It agrees with the continuous τ_m at mid-interval, t_k + h/2, to
//! O(h) with the paper's held link state and to O(h²) with the linear link hold. Measured on a
//! single elastic joint with a case-study motor (peak |τ_m| 43 N·m): 1.6·10⁻² N·m (zero hold)
//! and 1.7·10⁻⁵ N·m (linear hold) at 400 Hz. Between samples it says nothing: the continuous
//! τ_m is the one to check against limits.
//!
//! # 4. The naive command
//!
//! q_m = N q_d ([`naive_command`]): the command for rigid joints.
//!
//! # 5. Which instant a zero-order-held sample should stand for
//!
//! The motor command is applied by a zero-order hold: sample k is held over [t_k, t_k + h). The
//! link is a lightly damped second-order system driven by K q_m / N, with its resonance far
//! below the sampling frequency, so it responds to the *low-frequency content* of the held
//! command; the components near multiples of 2π/h are attenuated by about (ω_n h / 2π)².
//! Holding samples f(t_k + δ) of a smooth command f gives, below the sampling frequency, the
//! spectrum F(ω) e^{iω(δ − h/2)} sinc(ωh/2) (the hold's delay and droop), i.e. in time
//!
//! | held value ([`HoldInstant`])            | low-frequency command              | order |
//! |-----------------------------------------|------------------------------------|-------|
//! | `Start`: f(t_k)                         | f(t − h/2) ≈ f − (h/2) ḟ           | O(h)  |
//! | `Midpoint`: f(t_k + h/2)                | f + (h²/24) f̈                      | O(h²) |
//! | `Average`: (1/h)∫ f over the interval   | f + (h²/12) f̈ (the box filter twice) | O(h²) |
//! | `CompensatedMidpoint`: f − (h²/24) f̈ at t_k + h/2 | f + O(h⁴)                 | O(h⁴) |
//!
//! The link error is that command error passed through the link (unit gain at low frequency).
//! Holding q_m(t_k) makes the link lag by h/2: a tracking error of (h/2)|q̇_d| during the motion
//! (1.25 ms × speed at 400 Hz). The midpoint removes the lag and leaves (h²/24)|q̈_d|; the
//! average is *twice* as bad as the midpoint, because averaging is itself a box filter. The
//! recommendation is **`CompensatedMidpoint`**: the midpoint value corrected by the hold's droop,
//! which needs q̈_m at the midpoint (available from the inversion) and leaves an O(h⁴) error;
//! `Midpoint` is the simple second choice and enough at 400 Hz for smooth motions.
//!
//! With link damping b_l > 0 a held command also kicks the link at every step, through the
//! damper (an impulse b_l Δq_m / N): the link ripples by about (b_l/J) |q̇_d| h²/16 within each
//! interval, O(h²) whatever the sample instant.
//!
//! Measured (`tests/motor_hold_instants.rs`: a rigid link J = 50 kg·m² on a
//! case-study spring, a 0.5 rad smoothstep in 4 s, peak speed 0.31 rad/s, 400 Hz, simulated
//! exactly under the held command), max link error during the motion:
//!
//! | b_l (N·m·s/rad) | `Start` | `Midpoint` | `Average` | `CompensatedMidpoint` | naive N q_d |
//! |-----------------|---------|------------|-----------|-----------------------|-------------|
//! | 0               | 3.8e-4  | 7.6e-8     | 1.5e-7    | 7.9e-13               | 2.7e-2      |
//! | 5               | 3.8e-4  | 8.5e-8     | 1.6e-7    | 1.4e-8 (the ripple)   | 2.7e-2      |
//!
//! (rad); the residual vibration after the motion is below 1e-12 rad for every choice: the
//! lag of `Start` is a delay of the whole motion, not an excitation.
//!
//! [`ElasticInversion::hold`] computes every choice from the interval's data: the midpoint state
//! by the same exact filter run over half an interval, and the average from
//! (1/h)∫ q_m = (1/h)∫ u − T (q_m(t_{k+1}) − q_m(t_k))/h.
//!
//! # Hot loops
//!
//! [`ElasticInversion`], [`DiscreteMotor`] are immutable per joint; the multi-joint
//! [`MotorInversion`] and [`DiscreteTorque`] hold their state in buffers sized once, and write into
//! caller-provided slices: no allocation per sample.

mod discrete;
mod inversion;

pub use discrete::{DiscreteMotor, DiscreteTorque, LinkHold};
pub use inversion::{ElasticInversion, HoldInstant, MotorInversion};

use flextraj_dynamics::Drive;

/// Errors from invalid drives, periods or buffer sizes.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotorError {
    /// The control period is not a finite positive number.
    #[error("control period h = {value} s, expected a finite value > 0")]
    Period {
        /// The period given, s.
        value: f64,
    },
    /// A drive parameter is out of range.
    #[error("drive of joint {joint}: {field} = {value} {unit}, expected {expected}")]
    Drive {
        /// Index of the joint (root to tip).
        joint: usize,
        /// The parameter, with its symbol.
        field: &'static str,
        /// Its value.
        value: f64,
        /// Its unit.
        unit: &'static str,
        /// What was expected.
        expected: &'static str,
    },
    /// A buffer has the wrong length.
    #[error("{what} has {got} entries, expected {expected} (one per joint)")]
    Length {
        /// Which argument.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of joints.
        expected: usize,
    },
}

/// The link-side demand at one instant: [v, v̇, v̈] (N·m, N·m/s, N·m/s²), v = τ + K q + b_l q̇.
pub type Demand = [f64; 3];

/// The motor trajectory at one instant: [q_m, q̇_m, q̈_m] (rad, rad/s, rad/s², motor side).
pub type MotorJet = [f64; 3];

/// The link state at one instant: [q, q̇] (rad, rad/s, link side).
pub type LinkState = [f64; 2];

/// Checks one drive: K > 0, N > 0, b_l, I_m, b_m ≥ 0, all finite. `joint` names it in errors.
pub fn validate_drive(joint: usize, drive: &Drive) -> Result<(), MotorError> {
    let fields = [
        ("stiffness K", drive.stiffness, "N·m/rad", true),
        ("gear ratio N", drive.gear_ratio, "", true),
        ("link damping b_l", drive.link_damping, "N·m·s/rad", false),
        ("motor inertia I_m", drive.motor_inertia, "kg·m²", false),
        ("motor damping b_m", drive.motor_damping, "N·m·s/rad", false),
    ];
    for (field, value, unit, strictly) in fields {
        let ok = value.is_finite() && if strictly { value > 0.0 } else { value >= 0.0 };
        if !ok {
            return Err(MotorError::Drive {
                joint,
                field,
                value,
                unit,
                expected: if strictly {
                    "a finite value > 0"
                } else {
                    "a finite value ≥ 0"
                },
            });
        }
    }
    Ok(())
}

fn validate_period(step: f64) -> Result<(), MotorError> {
    if step.is_finite() && step > 0.0 {
        Ok(())
    } else {
        Err(MotorError::Period { value: step })
    }
}

fn check_length(what: &'static str, got: usize, expected: usize) -> Result<(), MotorError> {
    if got == expected {
        Ok(())
    } else {
        Err(MotorError::Length {
            what,
            got,
            expected,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// 2. Motor torque in continuous time, 4. the naive command
// ---------------------------------------------------------------------------------------------

/// The motor torque of eq. 6, N·m (motor side):
/// τ_m = I_m q̈_m + b_m q̇_m + (K/N)(q_m/N − q) + (b_l/N)(q̇_m/N − q̇), for the motor jet `motor`
/// = [q_m, q̇_m, q̈_m] and the link state `link` = [q, q̇].
pub fn motor_torque(drive: &Drive, motor: &MotorJet, link: &LinkState) -> f64 {
    let inv_n = 1.0 / drive.gear_ratio;
    let [q_m, dq_m, ddq_m] = *motor;
    let [q, dq] = *link;
    drive.motor_inertia * ddq_m
        + drive.motor_damping * dq_m
        + inv_n * (drive.stiffness * (q_m * inv_n - q) + drive.link_damping * (dq_m * inv_n - dq))
}

/// The naive command for rigid joints, q_m = N q_d, with its rate and acceleration, from the
/// desired link angle, rate and acceleration `desired` = [q_d, q̇_d, q̈_d] (rad, rad/s, rad/s²).
pub fn naive_command(drive: &Drive, desired: &[f64; 3]) -> MotorJet {
    desired.map(|q| drive.gear_ratio * q)
}
