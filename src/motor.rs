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

use crate::path::HERMITE5;
use flextraj_dynamics::Drive;
use nalgebra::{Matrix2, SMatrix, Vector2};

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
// 1. Inverting the joint elasticity
// ---------------------------------------------------------------------------------------------

/// Which instant of its hold interval [t_k, t_k + h) a held command sample stands for (see the
/// module docs, section 5, for the link error each choice leaves).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HoldInstant {
    /// q_m(t_k): the hold then lags the command by h/2 (link error O(h)).
    Start,
    /// q_m(t_k + h/2): no lag; the hold's droop leaves (h²/24) q̈_m.
    Midpoint,
    /// (1/h) ∫ q_m over the interval: twice the midpoint's error, (h²/12) q̈_m.
    Average,
    /// q_m − (h²/24) q̈_m at t_k + h/2: the droop compensated, error O(h⁴). Recommended.
    CompensatedMidpoint,
}

/// ψ_j(ξ) = ξ ∫₀¹ e^{−ξ(1−s)} sʲ ds for ξ ≥ 0 (ψ_j(∞) = 1): the exact response of the filter
/// 1/(1 + T s) over a time ξT to the input (τ/ξT)ʲ.
fn psi(j: usize, xi: f64) -> f64 {
    if xi.is_infinite() {
        return 1.0;
    }
    if xi < 5.0 {
        // ψ_j = ξ j! Σ_m (−ξ)^m / (m + j + 1)!, terms shrinking after m ≈ ξ.
        let mut term = xi / (j as f64 + 1.0);
        let mut sum = term;
        for m in 0..80 {
            term *= -xi / (m as f64 + j as f64 + 2.0);
            sum += term;
            if term.abs() <= 1e-17 * sum.abs() {
                break;
            }
        }
        sum
    } else {
        (1..=j).fold(-(-xi).exp_m1(), |prev, i| 1.0 - i as f64 / xi * prev)
    }
}

/// The exact filter over a fraction θ of an interval: derivative r of q_m becomes
/// `decay` × (its old value) + `rows[r]` · [v0, v̇0, v̈0, v1, v̇1, v̈1] (the raw demand at both ends).
#[derive(Debug, Clone, Copy, PartialEq)]
struct FilterWeights {
    decay: f64,
    rows: [[f64; 6]; 3],
}

impl FilterWeights {
    /// For gain N/K, period h, x = h/T (∞ for b_l = 0) and fraction θ ∈ (0, 1].
    ///
    /// Over the scaled data d = [u0, h u̇0, h² ü0, u1, h u̇1, h² ü1] the Hermite coefficients are
    /// c = HERMITE5 d, and derivative r after θh is Σ_{j≥r} j!/(j−r)! c_j θ^{j−r} ψ_{j−r}(θx) / hʳ;
    /// the gain and the powers of h are folded into the weights here, once.
    fn new(gain: f64, h: f64, x: f64, theta: f64) -> Self {
        let xi = theta * x;
        let decay = if x.is_infinite() { 0.0 } else { (-xi).exp() };
        let data_scale = [1.0, h, h * h, 1.0, h, h * h].map(|s| gain * s);
        let rows = std::array::from_fn(|r| {
            std::array::from_fn(|m| {
                let filtered: f64 = (r..6)
                    .map(|j| {
                        let falling: f64 = ((j + 1 - r)..=j).map(|i| i as f64).product();
                        falling * theta.powi((j - r) as i32) * psi(j - r, xi) * HERMITE5[j][m]
                    })
                    .sum();
                filtered * data_scale[m] / h.powi(r as i32)
            })
        });
        Self { decay, rows }
    }
}

/// The exact inversion of one elastic joint (eq. 8) on a uniform grid of period h: built once
/// per drive and period, immutable. Each step costs a few six-term dot products.
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticInversion {
    /// N / K, rad/(N·m): u = (N/K) v.
    gain: f64,
    /// T = b_l / K, s.
    time_constant: f64,
    /// h, s.
    step: f64,
    /// Over the whole interval (θ = 1).
    whole: FilterWeights,
    /// Over its first half (θ = 1/2).
    half: FilterWeights,
    /// Row for q_m − (h²/24) q̈_m at the midpoint (decay: `half.decay`).
    compensated: [f64; 6],
    /// Row for the mean of the interpolant u over the interval.
    mean: [f64; 6],
}

impl ElasticInversion {
    /// For `drive` (validated as joint `joint`, for error messages) and control period `step`
    /// (h, s).
    pub fn new(joint: usize, drive: &Drive, step: f64) -> Result<Self, MotorError> {
        validate_drive(joint, drive)?;
        validate_period(step)?;
        let gain = drive.gear_ratio / drive.stiffness;
        let time_constant = drive.link_damping / drive.stiffness;
        let x = if time_constant == 0.0 {
            f64::INFINITY
        } else {
            step / time_constant
        };
        let half = FilterWeights::new(gain, step, x, 0.5);
        let droop = step * step / 24.0;
        let data_scale = [1.0, step, step * step, 1.0, step, step * step].map(|s| gain * s);
        Ok(Self {
            gain,
            time_constant,
            step,
            whole: FilterWeights::new(gain, step, x, 1.0),
            half,
            compensated: std::array::from_fn(|m| half.rows[0][m] - droop * half.rows[2][m]),
            mean: std::array::from_fn(|m| {
                let mean: f64 = (0..6).map(|j| HERMITE5[j][m] / (j as f64 + 1.0)).sum();
                mean * data_scale[m]
            }),
        })
    }

    /// The filter's time constant T = b_l / K, s (0: algebraic inversion).
    pub fn time_constant(&self) -> f64 {
        self.time_constant
    }

    /// The control period h, s.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// How long after the link has stopped the motor needs to come within `tolerance` (rad,
    /// motor side) of its final angle N v_final / K, from the motor state `at` and the constant
    /// final demand `v_final` (N·m): T ln(|q_m − N v_final/K| / tolerance), or 0 when already
    /// within it (always for b_l = 0). With the demand constant the filter relaxes purely
    /// exponentially, and holding the final command that long keeps the link at rest.
    pub fn settling_time(&self, at: &MotorJet, v_final: f64, tolerance: f64) -> f64 {
        let gap = (at[0] - self.gain * v_final).abs();
        if self.time_constant == 0.0 || gap <= tolerance {
            0.0
        } else {
            self.time_constant * (gap / tolerance).ln()
        }
    }

    /// The motor at the first sample: the steady state q_m = N v / K. For b_l = 0 the rate and
    /// acceleration are N v̇ / K and N v̈ / K; for b_l > 0 they follow from the filter,
    /// q̇_m = (u − q_m)/T = 0 and q̈_m = u̇ / T.
    pub fn start(&self, demand: &Demand) -> MotorJet {
        let u = demand.map(|d| self.gain * d);
        if self.time_constant == 0.0 {
            u
        } else {
            [u[0], 0.0, u[1] / self.time_constant]
        }
    }

    /// The motor one period later, exactly (for the quintic interpolant of the demand between
    /// `d0` at t_k and `d1` at t_k + h), from the motor `at` t_k.
    pub fn advance(&self, at: &MotorJet, d0: &Demand, d1: &Demand) -> MotorJet {
        if self.time_constant == 0.0 {
            // The algebraic case, which the weights reproduce up to rounding.
            return d1.map(|d| self.gain * d);
        }
        let data = interval_data(d0, d1);
        let w = &self.whole;
        std::array::from_fn(|r| w.decay * at[r] + dot(&w.rows[r], &data))
    }

    /// The value to hold over [t_k, t_k + h) for the choice `instant`, from the motor at both
    /// ends of the interval (`at`, `next`, as from [`Self::advance`]) and the demand there.
    pub fn hold(
        &self,
        instant: HoldInstant,
        at: &MotorJet,
        next: &MotorJet,
        d0: &Demand,
        d1: &Demand,
    ) -> f64 {
        let data = interval_data(d0, d1);
        let decay = self.half.decay;
        match instant {
            HoldInstant::Start => at[0],
            HoldInstant::Midpoint => decay * at[0] + dot(&self.half.rows[0], &data),
            HoldInstant::Average => {
                dot(&self.mean, &data) - self.time_constant * (next[0] - at[0]) / self.step
            }
            HoldInstant::CompensatedMidpoint => {
                let droop = self.step * self.step / 24.0;
                decay * (at[0] - droop * at[2]) + dot(&self.compensated, &data)
            }
        }
    }
}

/// The demand at both ends of an interval, as one six-vector [v0, v̇0, v̈0, v1, v̇1, v̈1].
fn interval_data(d0: &Demand, d1: &Demand) -> [f64; 6] {
    [d0[0], d0[1], d0[2], d1[0], d1[1], d1[2]]
}

fn dot(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The inversion of every joint along a trajectory sampled at period h, streaming: call
/// [`Self::start`] with the first sample, then [`Self::advance`] with each following one.
/// Buffers are sized once; no allocation per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorInversion {
    joints: Vec<ElasticInversion>,
    hold: HoldInstant,
    motor: Vec<MotorJet>,
    demand: Vec<Demand>,
}

impl MotorInversion {
    /// For the `drives` (one per joint, root to tip), control period `step` (s) and the hold
    /// choice `hold` used by [`Self::advance`].
    pub fn new(drives: &[Drive], step: f64, hold: HoldInstant) -> Result<Self, MotorError> {
        let joints = drives
            .iter()
            .enumerate()
            .map(|(j, d)| ElasticInversion::new(j, d, step))
            .collect::<Result<Vec<_>, _>>()?;
        let n = joints.len();
        Ok(Self {
            joints,
            hold,
            motor: vec![[0.0; 3]; n],
            demand: vec![[0.0; 3]; n],
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The per-joint inversions.
    pub fn joints(&self) -> &[ElasticInversion] {
        &self.joints
    }

    /// Starts at the first sample: `demand` per joint, the steady motor written into `motor`.
    pub fn start(&mut self, demand: &[Demand], motor: &mut [MotorJet]) -> Result<(), MotorError> {
        let n = self.dof();
        check_length("demand", demand.len(), n)?;
        check_length("motor output", motor.len(), n)?;
        for j in 0..n {
            self.motor[j] = self.joints[j].start(&demand[j]);
            self.demand[j] = demand[j];
            motor[j] = self.motor[j];
        }
        Ok(())
    }

    /// Advances one period to the next sample, whose demand per joint is `demand`: writes the
    /// motor there into `motor`, and into `held` the command to hold over the interval just
    /// crossed (at the instant chosen at construction).
    pub fn advance(
        &mut self,
        demand: &[Demand],
        motor: &mut [MotorJet],
        held: &mut [f64],
    ) -> Result<(), MotorError> {
        let n = self.dof();
        check_length("demand", demand.len(), n)?;
        check_length("motor output", motor.len(), n)?;
        check_length("held output", held.len(), n)?;
        for j in 0..n {
            let joint = &self.joints[j];
            let next = joint.advance(&self.motor[j], &self.demand[j], &demand[j]);
            held[j] = joint.hold(
                self.hold,
                &self.motor[j],
                &next,
                &self.demand[j],
                &demand[j],
            );
            self.motor[j] = next;
            self.demand[j] = demand[j];
            motor[j] = next;
        }
        Ok(())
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

// ---------------------------------------------------------------------------------------------
// 3. The discrete-time motor model (eqs. 12–18)
// ---------------------------------------------------------------------------------------------

/// How the link state z = [q, q̇] is held between samples in the discrete motor model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkHold {
    /// z_k held over the interval, as the paper does: O(h) lag in the spring term.
    Zero,
    /// z interpolated linearly from z_k to z_{k+1} (first-order hold): O(h²).
    Linear,
}

/// The exact discretisation of one motor (eq. 14 with τ_m held over each interval):
/// x_{k+1} = A_d x_k + B_d τ_k + G_0 z_k + G_1 z_{k+1}, x = [q_m, q̇_m], z = [q, q̇].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteMotor {
    a_d: Matrix2<f64>,
    b_d: Vector2<f64>,
    g_0: Matrix2<f64>,
    g_1: Matrix2<f64>,
}

impl DiscreteMotor {
    /// For `drive` (joint `joint`, for error messages; the model needs I_m > 0), period `step`
    /// (s) and the link hold `hold`. One 7 × 7 matrix exponential of the augmented system
    /// [x, τ, z, ż] with ẋ = A x + B τ + E z, ż = const over the interval.
    pub fn new(joint: usize, drive: &Drive, step: f64, hold: LinkHold) -> Result<Self, MotorError> {
        validate_drive(joint, drive)?;
        validate_period(step)?;
        if drive.motor_inertia <= 0.0 {
            return Err(MotorError::Drive {
                joint,
                field: "motor inertia I_m",
                value: drive.motor_inertia,
                unit: "kg·m²",
                expected: "> 0 for the discrete motor model",
            });
        }
        let (k, n, i_m) = (drive.stiffness, drive.gear_ratio, drive.motor_inertia);
        let damping = drive.motor_damping + drive.link_damping / (n * n);
        // Augmented state: x (0, 1), τ (2), z (3, 4), ż (5, 6).
        let mut m = SMatrix::<f64, 7, 7>::zeros();
        m[(0, 1)] = 1.0;
        m[(1, 0)] = -k / (n * n * i_m);
        m[(1, 1)] = -damping / i_m;
        m[(1, 2)] = 1.0 / i_m;
        m[(1, 3)] = k / (n * i_m);
        m[(1, 4)] = drive.link_damping / (n * i_m);
        m[(3, 5)] = 1.0;
        m[(4, 6)] = 1.0;
        let phi = (m * step).exp();
        let a_d = phi.fixed_view::<2, 2>(0, 0).into_owned();
        let b_d = phi.fixed_view::<2, 1>(0, 2).into_owned();
        let g_z = phi.fixed_view::<2, 2>(0, 3).into_owned();
        let g_dz = phi.fixed_view::<2, 2>(0, 5).into_owned();
        let (g_0, g_1) = match hold {
            LinkHold::Zero => (g_z, Matrix2::zeros()),
            LinkHold::Linear => (g_z - g_dz / step, g_dz / step),
        };
        Ok(Self { a_d, b_d, g_0, g_1 })
    }

    /// A_d = e^{A h}.
    pub fn a_d(&self) -> &Matrix2<f64> {
        &self.a_d
    }

    /// B_d = ∫₀ʰ e^{A s} ds B: the state change per N·m of held torque.
    pub fn b_d(&self) -> &Vector2<f64> {
        &self.b_d
    }

    /// G_0: the state change per unit of z_k.
    pub fn g_0(&self) -> &Matrix2<f64> {
        &self.g_0
    }

    /// G_1: the state change per unit of z_{k+1} (zero for [`LinkHold::Zero`]).
    pub fn g_1(&self) -> &Matrix2<f64> {
        &self.g_1
    }

    /// The zero of the sampled motor C (zI − A_d)⁻¹ B_d: the pole of the torque recursion
    /// (|zero| < 1: disturbances decay as zeroᵏ; near −1: alternating, slowly decaying).
    pub fn sampling_zero(&self) -> f64 {
        self.a_d[(1, 1)] - self.a_d[(0, 1)] * self.b_d[1] / self.b_d[0]
    }

    /// The motor state one period later under the held torque `tau`, from `x` = [q_m, q̇_m]
    /// with the link at `z0` (t_k) and `z1` (t_{k+1}).
    pub fn step(&self, x: &[f64; 2], tau: f64, z0: &LinkState, z1: &LinkState) -> [f64; 2] {
        let next = self.free_response(x, z0, z1) + self.b_d * tau;
        [next[0], next[1]]
    }

    /// One step of the O(1) deconvolution (eq. 18): the held torque τ_k that takes the motor
    /// from `x` = [q_m, q̇_m] at t_k to the motor angle `q_m_next` at t_{k+1}, with the link at
    /// `z0`, `z1`; returns τ_k (N·m) and the state at t_{k+1}.
    pub fn torque_step(
        &self,
        x: &[f64; 2],
        q_m_next: f64,
        z0: &LinkState,
        z1: &LinkState,
    ) -> (f64, [f64; 2]) {
        let free = self.free_response(x, z0, z1);
        let tau = (q_m_next - free[0]) / self.b_d[0];
        let rate = free[1] + self.b_d[1] * tau;
        (tau, [q_m_next, rate])
    }

    /// The rate state at t_k for which the held torque from q_m(t_k) = `q_m` to `q_m_next` is
    /// `tau` (the inverse of [`Self::torque_step`] in the rate; A_d[0][1] > 0 for h > 0).
    fn rate_for_torque(
        &self,
        q_m: f64,
        q_m_next: f64,
        z0: &LinkState,
        z1: &LinkState,
        tau: f64,
    ) -> f64 {
        let without_rate = self.free_response(&[q_m, 0.0], z0, z1)[0] + self.b_d[0] * tau;
        (q_m_next - without_rate) / self.a_d[(0, 1)]
    }

    fn free_response(&self, x: &[f64; 2], z0: &LinkState, z1: &LinkState) -> Vector2<f64> {
        self.a_d * Vector2::new(x[0], x[1])
            + self.g_0 * Vector2::new(z0[0], z0[1])
            + self.g_1 * Vector2::new(z1[0], z1[1])
    }
}

/// The discrete motor torque of every joint along a trajectory, streaming (the O(n) form of
/// eq. 18): [`Self::start`] with the first sample, then [`Self::advance`] with each following one.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteTorque {
    motors: Vec<DiscreteMotor>,
    state: Vec<[f64; 2]>,
    link: Vec<LinkState>,
    /// With `pinned`, the first held torques asked for by [`Self::start_pinned`].
    first_torque: Vec<f64>,
    pinned: bool,
}

impl DiscreteTorque {
    /// For `drives` (one per joint), period `step` (s) and link hold `hold`.
    pub fn new(drives: &[Drive], step: f64, hold: LinkHold) -> Result<Self, MotorError> {
        let motors = drives
            .iter()
            .enumerate()
            .map(|(j, d)| DiscreteMotor::new(j, d, step, hold))
            .collect::<Result<Vec<_>, _>>()?;
        let n = motors.len();
        Ok(Self {
            motors,
            state: vec![[0.0; 2]; n],
            link: vec![[0.0; 2]; n],
            first_torque: vec![0.0; n],
            pinned: false,
        })
    }

    /// The per-joint discrete motors.
    pub fn motors(&self) -> &[DiscreteMotor] {
        &self.motors
    }

    /// Starts from the motor state `motor` (its [q_m, q̇_m] is the model's initial state) and the
    /// link state `link` at the first sample.
    pub fn start(&mut self, motor: &[MotorJet], link: &[LinkState]) -> Result<(), MotorError> {
        let n = self.motors.len();
        check_length("motor", motor.len(), n)?;
        check_length("link", link.len(), n)?;
        for j in 0..n {
            self.state[j] = [motor[j][0], motor[j][1]];
            self.link[j] = link[j];
        }
        self.pinned = false;
        Ok(())
    }

    /// Starts like [`Self::start`], but with each motor's rate state chosen so that the first
    /// held torque equals `first_torque[j]` (N·m), e.g. the continuous τ_m at t_0 + h/2. The
    /// sampled motor's rate q̇_m(t_0) is not the rate of the piecewise-constant-torque motion
    /// that best follows the smooth q_m (for a pure inertia that is q̇_m − h² q⃛_m/12); starting
    /// from it excites the recursion's own mode, the sampling zero, which rings for
    /// inertia-dominated motors. Pinning the first torque removes that excitation. The rate is
    /// solved for at the first [`Self::advance`], which knows q_m(t_1).
    pub fn start_pinned(
        &mut self,
        motor: &[MotorJet],
        link: &[LinkState],
        first_torque: &[f64],
    ) -> Result<(), MotorError> {
        check_length("first torque", first_torque.len(), self.motors.len())?;
        self.start(motor, link)?;
        self.first_torque.copy_from_slice(first_torque);
        self.pinned = true;
        Ok(())
    }

    /// Advances to the next sample, with motor angles `motor[j][0]` and link states `link` there:
    /// writes into `tau` the torque held over the interval just crossed, N·m.
    pub fn advance(
        &mut self,
        motor: &[MotorJet],
        link: &[LinkState],
        tau: &mut [f64],
    ) -> Result<(), MotorError> {
        let n = self.motors.len();
        check_length("motor", motor.len(), n)?;
        check_length("link", link.len(), n)?;
        check_length("torque output", tau.len(), n)?;
        for j in 0..n {
            if self.pinned {
                let rate = self.motors[j].rate_for_torque(
                    self.state[j][0],
                    motor[j][0],
                    &self.link[j],
                    &link[j],
                    self.first_torque[j],
                );
                self.state[j][1] = rate;
            }
            let (t, x) =
                self.motors[j].torque_step(&self.state[j], motor[j][0], &self.link[j], &link[j]);
            tau[j] = t;
            self.state[j] = x;
            self.link[j] = link[j];
        }
        self.pinned = false;
        Ok(())
    }
}
