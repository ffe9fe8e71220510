//! A plan: the feedforward sampled at the control rate, with the exact continuous-time peaks of
//! every constrained quantity.
//!
//! [`sample`] evaluates the [`Feedforward`] at t_k = k/rate for k = 0 … ⌈T_f·rate⌉ (the last
//! sample at or after the end of the motion) and the motor command for each hold. [`peaks`] finds, in continuous time, the largest |τ_m,i|,
//! |q̇_i| and |f_b,c| over the motion: every constrained quantity is smooth between two snap
//! switches of the profile and may jump at a switch (τ_m through I_m q̈_m ∝ λ⁗), so each profile
//! segment is scanned on its own from its right limit to its left limit, on a grid fine for the
//! segment's polynomial time law, and the best grid points are refined by golden-section search.
//! A sampled check alone can miss a snap phase shorter than one control period.

use crate::feedforward::{Feedforward, Instant, Scratch};
use crate::motor::{
    motor_torque, DiscreteTorque, HoldInstant, LinkHold, MotorError, MotorInversion,
};
use crate::scenario::BaseMode;
use flextraj_profile::{Profile, Segment};

/// Where and how large one peak is.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Peak {
    /// Largest absolute value.
    pub abs: f64,
    /// The signed value there.
    pub value: f64,
    /// Time, s.
    pub time: f64,
    /// Path variable there.
    pub lambda: f64,
}

impl Default for Peak {
    fn default() -> Self {
        Self {
            abs: 0.0,
            value: 0.0,
            time: 0.0,
            lambda: 0.0,
        }
    }
}

/// Continuous-time peaks of a plan, one entry per joint (or wrench component).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Peaks {
    /// |τ_m,i|, N·m.
    pub tau_m: Vec<Peak>,
    /// |q̇_i|, rad/s.
    pub qd: Vec<Peak>,
    /// |f_b,c| (controlled base), [n; f] in B; empty otherwise.
    pub f_b: Vec<Peak>,
}

/// The sampled plan. Sample-major arrays: entry `k * n + i` is joint i at sample k.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Number of joints.
    pub n: usize,
    /// Control rate, Hz.
    pub rate: f64,
    /// Base mode.
    pub base_mode: BaseMode,
    /// Duration of the motion T_f, s.
    pub duration: f64,
    /// Sample times t_k = k / rate, s.
    pub t: Vec<f64>,
    /// λ(t_k).
    pub lambda: Vec<f64>,
    /// Desired link angle q_d(t_k), rad.
    pub q: Vec<f64>,
    /// Desired link rate q̇_d(t_k), rad/s.
    pub qd: Vec<f64>,
    /// Motor command held over [t_k, t_k + 1/rate), rad (motor side): see [`sample`].
    pub q_m: Vec<f64>,
    /// Motor torque τ_m(t_k) in continuous time, N·m.
    pub tau_m: Vec<f64>,
    /// Motor torque held over [t_k, t_k + 1/rate) by the paper's discrete motor model, N·m;
    /// empty when a drive has no motor inertia.
    pub tau_m_discrete: Vec<f64>,
    /// Base wrench f_b(t_k) (controlled base), 6 per sample, else empty.
    pub f_b: Vec<f64>,
    /// The naive command q_m = N q_d at the same instants as `q_m`, rad.
    pub q_m_naive: Vec<f64>,
}

/// Samples the feedforward of `ff` along `profile` at `rate` Hz.
///
/// The motor command comes from the exact inversion of eq. 8 ([`MotorInversion`], algebraic for
/// b_l = 0, the exact first-order filter for b_l > 0), held as
/// [`HoldInstant::CompensatedMidpoint`]: the command at the middle of the hold, less the hold's
/// own droop (h²/24) q̈_m, so that the staircase matches the continuous command to O(h⁴). The
/// discrete motor torque is the paper's ZOH motor model (eqs. 12–18) inverted sample by sample
/// ([`DiscreteTorque`], link state interpolated linearly between samples); it is absent when a
/// drive has no motor inertia (the model needs I_m > 0).
///
/// Errors, before anything is allocated: a rate that is not finite and positive, fewer than
/// [`MIN_PLAN_INTERVALS`](crate::limits::MIN_PLAN_INTERVALS) control intervals over the motion (the
/// samples could not represent it), more than
/// [`MAX_PLAN_SAMPLES`](crate::limits::MAX_PLAN_SAMPLES) rows (the settling rows of b_l > 0
/// included). After sampling: any value that is not finite, named
/// with its column, joint and time.
pub fn sample(ff: &Feedforward, profile: &Profile, rate: f64) -> Result<Plan, PlanError> {
    let n = ff.dof();
    let duration = profile.duration();
    let count = crate::limits::plan_samples(duration, rate)?;
    let h = 1.0 / rate;
    // Rows a settling motor (b_l > 0) may add, reserved in the bound too.
    let settle_rows = if ff.algebraic() {
        0
    } else {
        (MAX_SETTLE_S * rate).ceil() as usize
    };
    if count + settle_rows > crate::limits::MAX_PLAN_SAMPLES {
        return Err(crate::limits::LimitError::above(
            format!(
                "rate {rate} Hz over T_f = {duration} s and up to {MAX_SETTLE_S} s of motor \
                 settling (b_l > 0)"
            ),
            "plan samples",
            (count + settle_rows) as f64,
            crate::limits::MAX_PLAN_SAMPLES as u64,
            "MAX_PLAN_SAMPLES",
            "lower the rate",
        )
        .into());
    }
    let mut s = ff.scratch();
    let mut at = Instant::new(n);
    let controlled = ff.base_mode() == BaseMode::Controlled;
    let inversion = MotorInversion::new(ff.drives(), h, HoldInstant::CompensatedMidpoint)?;
    let discrete = if ff.drives().iter().all(|d| d.motor_inertia > 0.0) {
        Some(DiscreteTorque::new(ff.drives(), h, LinkHold::Linear)?)
    } else {
        None
    };
    let mut plan = Plan {
        n,
        rate,
        base_mode: ff.base_mode(),
        duration,
        t: Vec::with_capacity(count),
        lambda: Vec::with_capacity(count),
        q: Vec::with_capacity(count * n),
        qd: Vec::with_capacity(count * n),
        q_m: Vec::with_capacity(count * n),
        tau_m: Vec::with_capacity(count * n),
        tau_m_discrete: Vec::with_capacity(if discrete.is_some() { count * n } else { 0 }),
        f_b: Vec::with_capacity(if controlled { count * 6 } else { 0 }),
        q_m_naive: Vec::with_capacity(count * n),
    };
    // The per-joint steps of `MotorInversion` and `DiscreteTorque`, run here joint by joint on
    // state kept in this loop (the same arithmetic as their `start` / `advance`).
    let joints = inversion.joints();
    let motors = discrete.as_ref().map(|d| d.motors());
    let drives = &ff.drives()[..n];
    // Motor jet, demand and link state at the last sample; the discrete motor's state.
    let mut motor = vec![[0.0; 3]; n];
    let mut demand = vec![[0.0; 3]; n];
    let mut link = vec![[0.0; 2]; n];
    let mut state = vec![[0.0; 2]; n];
    let mut cursor = Cursor::new(profile);
    // With b_l > 0 the motor keeps relaxing after the link has stopped: keep sampling (the
    // command then converges to N q_final) until every motor is within SETTLE_TOL of its final
    // angle, at most MAX_SETTLE_S longer. One sample past the last closes the last hold.
    let mut last = count;
    let mut k = 0;
    loop {
        let t = k as f64 * h;
        ff.eval_demand_at(t, &cursor.eval(t), &mut s, &mut at);
        let (q, qd) = (&at.q.order(0)[..n], &at.q.order(1)[..n]);
        let demand_now = &at.demand[..n];
        if k == 0 {
            for j in 0..n {
                motor[j] = joints[j].start(&demand_now[j]);
                state[j] = [motor[j][0], motor[j][1]];
            }
        } else {
            for j in 0..n {
                let joint = &joints[j];
                let next = joint.advance(&motor[j], &demand[j], &demand_now[j]);
                plan.q_m.push(joint.hold(
                    HoldInstant::CompensatedMidpoint,
                    &motor[j],
                    &next,
                    &demand[j],
                    &demand_now[j],
                ));
                motor[j] = next;
            }
            if let Some(motors) = motors {
                for j in 0..n {
                    let z = [q[j], qd[j]];
                    let (tau, x) = motors[j].torque_step(&state[j], motor[j][0], &link[j], &z);
                    plan.tau_m_discrete.push(tau);
                    state[j] = x;
                }
            }
        }
        for j in 0..n {
            demand[j] = demand_now[j];
            link[j] = [q[j], qd[j]];
        }
        if k == last {
            let settled = joints
                .iter()
                .zip(motor.iter().zip(demand_now))
                .all(|(j, (m, d))| j.settling_time(m, d[0], SETTLE_TOL) == 0.0);
            if settled || (k - count) as f64 * h >= MAX_SETTLE_S {
                break;
            }
            last += 1;
        }
        plan.t.push(t);
        plan.lambda.push(at.lambda[0]);
        plan.q.extend_from_slice(q);
        plan.qd.extend_from_slice(qd);
        for j in 0..n {
            plan.q_m_naive.push(drives[j].gear_ratio * q[j]);
            plan.tau_m
                .push(motor_torque(&drives[j], &motor[j], &link[j]));
        }
        if controlled {
            plan.f_b.extend_from_slice(&at.f_b);
        }
        k += 1;
    }
    check_finite(&plan)?;
    Ok(plan)
}

/// The time law at increasing times, as [`Profile::eval`] gives it (the same segment and the
/// same arithmetic), without a search per instant: the segment is found by walking forward.
struct Cursor<'a> {
    segments: &'a [Segment],
    index: usize,
    duration: f64,
    distance: f64,
}

impl<'a> Cursor<'a> {
    fn new(profile: &'a Profile) -> Self {
        Self {
            segments: profile.segments(),
            index: 0,
            duration: profile.duration(),
            distance: profile.distance(),
        }
    }

    /// [λ, λ̇, λ̈, λ⃛, λ⁗] at `t` ≥ the previous call's time.
    fn eval(&mut self, t: f64) -> [f64; 5] {
        if t.is_nan() {
            return [f64::NAN; 5];
        }
        if t < 0.0 || self.segments.is_empty() {
            return [0.0; 5];
        }
        if t >= self.duration {
            return [self.distance, 0.0, 0.0, 0.0, 0.0];
        }
        // The last segment starting at or before t (Profile::eval's partition point).
        while self.index + 1 < self.segments.len() && self.segments[self.index + 1].t0 <= t {
            self.index += 1;
        }
        let segment = &self.segments[self.index];
        segment.state_at(t - segment.t0)
    }
}

/// Why a plan could not be sampled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The motor model refused the drives or the period.
    #[error(transparent)]
    Motor(#[from] MotorError),
    /// The rate and the motion's duration give too few or too many samples.
    #[error(transparent)]
    Size(#[from] crate::limits::LimitError),
    /// A sampled value is not finite: the inputs are outside the range of f64 arithmetic.
    #[error(
        "plan column '{column}', joint {joint}, at t = {time} s: value {value} is not finite \
         (the scenario's numbers or η are outside the range of f64 arithmetic)"
    )]
    NotFinite {
        /// The column (`q`, `qd`, `q_m`, `tau_m`, `f_b`, `tau_m_discrete`).
        column: &'static str,
        /// Index of the joint (or wrench component), from 0.
        joint: usize,
        /// Time of the sample, s.
        time: f64,
        /// The value.
        value: f64,
    },
}

/// The first non-finite value of a plan, as an error.
fn check_finite(plan: &Plan) -> Result<(), PlanError> {
    let columns: [(&'static str, &[f64], usize); 7] = [
        ("lambda", &plan.lambda, 1),
        ("q", &plan.q, plan.n),
        ("qd", &plan.qd, plan.n),
        ("q_m", &plan.q_m, plan.n),
        ("tau_m", &plan.tau_m, plan.n),
        ("tau_m_discrete", &plan.tau_m_discrete, plan.n),
        ("f_b", &plan.f_b, 6),
    ];
    for (column, values, width) in columns {
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            let k = i / width.max(1);
            return Err(PlanError::NotFinite {
                column,
                joint: i % width.max(1),
                time: plan.t.get(k).copied().unwrap_or(k as f64 / plan.rate),
                value: values[i],
            });
        }
    }
    Ok(())
}

/// Largest |·| of one joint-major column set at the samples.
fn column_peaks(plan: &Plan, values: &[f64], width: usize) -> Vec<Peak> {
    let mut best = vec![Peak::default(); width];
    for (k, row) in values.chunks_exact(width).enumerate() {
        for (b, &y) in best.iter_mut().zip(row) {
            if y.abs() > b.abs {
                *b = Peak {
                    abs: y.abs(),
                    value: y,
                    time: plan.t[k],
                    lambda: plan.lambda[k],
                };
            }
        }
    }
    best
}

/// Peaks of τ_m, q̇ and f_b at the samples of a plan only (used when b_l > 0).
pub fn sampled_peaks(plan: &Plan) -> Peaks {
    Peaks {
        tau_m: column_peaks(plan, &plan.tau_m, plan.n),
        qd: column_peaks(plan, &plan.qd, plan.n),
        f_b: if plan.f_b.is_empty() {
            Vec::new()
        } else {
            column_peaks(plan, &plan.f_b, 6)
        },
    }
}

/// Peaks of the discrete motor torque (held over each interval; `time` is the interval's
/// start). Empty when the plan has none.
pub fn discrete_peaks(plan: &Plan) -> Vec<Peak> {
    if plan.tau_m_discrete.is_empty() {
        Vec::new()
    } else {
        column_peaks(plan, &plan.tau_m_discrete, plan.n)
    }
}

/// How close (rad, motor side) every motor must be to its final angle before a plan with
/// b_l > 0 ends.
const SETTLE_TOL: f64 = 1e-9;
/// The longest a plan goes on after the motion for the motors to settle, s.
pub(crate) const MAX_SETTLE_S: f64 = 60.0;

/// Scratch for [`peaks`]: reuse across calls (the optimiser calls it per candidate).
pub struct PeakScratch {
    s: Scratch,
    at: Instant,
    values: Vec<f64>,
}

impl PeakScratch {
    /// Buffers for `ff`.
    pub fn new(ff: &Feedforward) -> Self {
        let n = ff.dof();
        Self {
            s: ff.scratch(),
            at: Instant::new(n),
            values: vec![0.0; channels(ff)],
        }
    }
}

fn channels(ff: &Feedforward) -> usize {
    2 * ff.dof()
        + if ff.base_mode() == BaseMode::Controlled {
            6
        } else {
            0
        }
}

/// All constrained quantities at the profile state `lam`: [τ_m; q̇; f_b].
fn quantities(ff: &Feedforward, t: f64, lam: &[f64; 5], ps: &mut PeakScratch) {
    let n = ff.dof();
    ff.eval_at(t, lam, &mut ps.s, &mut ps.at);
    ps.values[..n].copy_from_slice(&ps.at.tau_m);
    ps.values[n..2 * n].copy_from_slice(ps.at.q.order(1));
    if ff.base_mode() == BaseMode::Controlled {
        ps.values[2 * n..].copy_from_slice(&ps.at.f_b);
    }
}

/// Grid points per segment: enough that each channel, a smooth function of a degree-4
/// polynomial time law on the segment, is resolved before refinement.
const GRID_PER_SEGMENT: usize = 24;
/// Extra grid density on long segments, points per second.
const GRID_PER_SECOND: f64 = 8.0;

/// Segments refined per channel.
const REFINED: usize = 3;

fn grid_points(seg: &Segment) -> usize {
    GRID_PER_SEGMENT + (seg.duration * GRID_PER_SECOND).ceil() as usize
}

/// The exact continuous-time peaks of τ_m, q̇ and f_b along `profile` (module doc).
pub fn peaks(ff: &Feedforward, profile: &Profile, ps: &mut PeakScratch) -> Peaks {
    let n = ff.dof();
    let m = channels(ff);
    let mut best = vec![Peak::default(); m];
    // Candidate brackets per channel: (segment index, grid index) of grid maxima.
    let segments: Vec<Segment> = profile
        .segments()
        .iter()
        .copied()
        .filter(|s| s.duration > 0.0)
        .collect();
    // Per channel and segment, the best grid point: (|y|, tau).
    let mut seg_best = vec![(0.0f64, 0.0f64); m * segments.len()];
    for (si, seg) in segments.iter().enumerate() {
        let pts = grid_points(seg);
        for g in 0..=pts {
            let tau = seg.duration * g as f64 / pts as f64;
            let lam = seg.state_at(tau);
            quantities(ff, seg.t0 + tau, &lam, ps);
            for c in 0..m {
                let y = ps.values[c];
                let sb = &mut seg_best[c * segments.len() + si];
                if y.abs() > sb.0 || g == 0 {
                    *sb = (y.abs(), tau);
                }
                if y.abs() > best[c].abs {
                    best[c] = Peak {
                        abs: y.abs(),
                        value: y,
                        time: seg.t0 + tau,
                        lambda: lam[0],
                    };
                }
            }
        }
    }
    // Refine, per channel, the best grid points of the (at most REFINED) segments that come
    // within 2 % of the channel's best: the peak lies within one grid step of one of them.
    let mut order: Vec<usize> = Vec::with_capacity(segments.len());
    for c in 0..m {
        let row = &seg_best[c * segments.len()..(c + 1) * segments.len()];
        order.clear();
        order.extend((0..segments.len()).filter(|&si| row[si].0 >= 0.98 * best[c].abs));
        order.sort_by(|&x, &y| row[y].0.total_cmp(&row[x].0));
        for &si in order.iter().take(REFINED) {
            let seg = &segments[si];
            let h = seg.duration / grid_points(seg) as f64;
            let tau = row[si].1;
            let (lo, hi) = ((tau - h).max(0.0), (tau + h).min(seg.duration));
            let (tau_star, y_star) = golden_max(lo, hi, |x| {
                quantities(ff, seg.t0 + x, &seg.state_at(x), ps);
                ps.values[c]
            });
            if y_star.abs() > best[c].abs {
                best[c] = Peak {
                    abs: y_star.abs(),
                    value: y_star,
                    time: seg.t0 + tau_star,
                    lambda: seg.state_at(tau_star)[0],
                };
            }
        }
    }
    Peaks {
        tau_m: best[..n].to_vec(),
        qd: best[n..2 * n].to_vec(),
        f_b: best[2 * n..].to_vec(),
    }
}

/// Maximises |f| on [lo, hi] by golden-section search; returns the argmax and the signed value.
fn golden_max(lo: f64, hi: f64, mut f: impl FnMut(f64) -> f64) -> (f64, f64) {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let (mut a, mut b) = (lo, hi);
    let mut x1 = b - INV_PHI * (b - a);
    let mut x2 = a + INV_PHI * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..40 {
        if b - a <= 1e-9 * (1.0 + hi.abs()) {
            break;
        }
        if f1.abs() > f2.abs() {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - INV_PHI * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + INV_PHI * (b - a);
            f2 = f(x2);
        }
    }
    if f1.abs() > f2.abs() {
        (x1, f1)
    } else {
        (x2, f2)
    }
}
