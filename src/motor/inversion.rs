//! Section 1 of the [module doc](super): the exact inversion of the joint elasticity (eq. 8) and
//! the held command of each control interval.

use super::{check_length, validate_drive, validate_period, Demand, MotorError, MotorJet};
use crate::path::HERMITE5;
use flextraj_dynamics::Drive;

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
