//! Stage 5 — verification: the exact continuous-time peaks, the paper's discrete motor model at
//! the samples, and the static floor that no time law can go below.
//!
//! - [`exact_worst`]: the worst ratio from [`crate::plan::peaks`] (every segment scanned from its
//!   left to its right end, so both sides of each snap switch, and refined by golden section).
//! - [`sampled_worst`]: the motor torque of the paper's discrete-time motor model (eqs. 12–18)
//!   in the sampled plan ([`crate::plan::sample`], [`crate::motor::DiscreteTorque`]): the
//!   constant torque τ_k over [t_k, t_k + h) that takes the sampled motor from q_m(t_k) to
//!   q_m(t_{k+1}), for every sample, against the motor-torque limits. It is an average of the
//!   continuous torque over the interval to O(h²), so it rarely binds; it is checked all the
//!   same, and the plan returned is this sampled plan.
//! - [`rest_worst`]: the ratio at rest, max over λ of |y(λ, 0, 0, 0, 0)| / y_max — the gravity
//!   torque G(λ)/N and the static base wrench. Every scaled profile tends to it as c → 0, so a
//!   value ≥ 1 makes the problem infeasible whatever the time law.

use super::constraints::{worst, Constraints, Worst};
use crate::feedforward::{Feedforward, Instant};
use crate::plan::{discrete_peaks, peaks, sample, PeakScratch, Peaks, Plan};
use flextraj_profile::Profile;

/// The exact continuous-time peaks of `profile` and their worst ratio.
pub fn exact_worst(
    ff: &Feedforward,
    constraints: &Constraints,
    profile: &Profile,
    scratch: &mut PeakScratch,
) -> (Peaks, Worst) {
    let p = peaks(ff, profile, scratch);
    let w = constraints.worst_of_peaks(&p);
    (p, w)
}

/// Worst discrete motor torque at the samples, as a ratio to the motor-torque limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledWorst {
    /// max_k,i |τ_k,i| / τ_max,i (0 when no motor-torque limit is set).
    pub ratio: f64,
    /// The joint where it occurs.
    pub joint: usize,
    /// The start t_k of the interval over which that torque is held, s.
    pub time: f64,
    /// The torque there, N·m (signed).
    pub torque: f64,
}

/// The plan of `profile` at `rate` Hz ([`crate::plan::sample`]) and the worst of its discrete
/// motor torques (module doc) against the motor-torque limits of `constraints`.
pub fn sampled_worst(
    ff: &Feedforward,
    constraints: &Constraints,
    profile: &Profile,
    rate: f64,
) -> Result<(Plan, SampledWorst), crate::plan::PlanError> {
    let plan = sample(ff, profile, rate)?;
    let inverse = &constraints.inverse_limits()[..ff.dof()];
    let mut out = SampledWorst {
        ratio: 0.0,
        joint: 0,
        time: 0.0,
        torque: 0.0,
    };
    for (joint, (peak, inv)) in discrete_peaks(&plan).iter().zip(inverse).enumerate() {
        if peak.abs * inv > out.ratio {
            out = SampledWorst {
                ratio: peak.abs * inv,
                joint,
                time: peak.time,
                torque: peak.value,
            };
        }
    }
    Ok((plan, out))
}

/// Points of the λ grid of [`rest_worst`].
const REST_GRID: usize = 512;

/// The worst ratio at rest over the path, and the λ where it occurs (module doc).
pub fn rest_worst(ff: &Feedforward, constraints: &Constraints) -> (Worst, f64) {
    let m = constraints.channels().len();
    let mut scratch = ff.scratch();
    let mut at = Instant::new(ff.dof());
    let mut values = vec![0.0; m];
    let mut best = (
        Worst {
            ratio: 0.0,
            channel: 0,
        },
        0.0,
    );
    for k in 0..=REST_GRID {
        let lambda = k as f64 / REST_GRID as f64;
        ff.eval(&[lambda, 0.0, 0.0, 0.0, 0.0], &mut scratch, &mut at);
        constraints.values(&at, &mut values);
        let w = worst(values.iter().map(|y| y.abs()), constraints.inverse_limits());
        if w.ratio > best.0.ratio {
            best = (w, lambda);
        }
    }
    best
}
