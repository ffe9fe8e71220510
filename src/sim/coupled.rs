//! Centralised link-aware feedback: one LQR on the coupled sampled plant of all n joints, with
//! integral action on the link error, scheduled along the path.
//!
//! # Why centralised
//!
//! The decentralised design of [`super::design`] treats each joint as if it carried the link
//! inertia M_ii alone; on the case study the payload couples the joints so strongly that no
//! per-joint gain set is stable (module docs there). Here the plant of the design is the one
//! the check uses: the n joints linearised about rest at a configuration with the full
//! joint-space inertia M(q) (crba, or the reduced inertia of a free base),
//!
//! ```text
//! I_m θ̈ = u − b_m θ̇ − τ/N,   M(q) q̈ = τ,   τ = K (θ/N − q) + b_l (θ̇/N − q̇)   (per joint)
//! ```
//!
//! state x = [θ (n), θ̇ (n), q (n), q̇ (n)], discretised exactly with the zero-order hold over
//! the control period T ([`super::design::zoh`]); with one sample of computation delay the
//! torque that acts over the interval is n more states, and with integral action the integral
//! z of the link error n more, z_{k+1} = z_k + T (q_k − q_d,k):
//! ξ_k = [x_k; u_{k−1}; z_k]. The gain K (n × [`columns`]: 4n, 5n or 6n) minimises
//!
//! ```text
//! Σ_k Σ_i (q_i,k − q_d,i,k)²/ε² + z_i,k²/(ε T_i)² + u_i,k²/τ_max,i²
//! ```
//!
//! (Bryson's rule: ε the link-angle tolerance, T_i the time scale of the integral,
//! [`DEFAULT_INTEGRAL_TIME`]; τ_max,i the joint's motor-torque limit), by the Riccati solver of
//! [`super::design`]. Gravity and the velocity terms are left out (zero at rest in zero
//! gravity), as in the check of the other loops.
//!
//! # Why an integral
//!
//! The law acts on errors against the plan: the motor angle against the plan's q_m = N (q_d +
//! τ/K), the link angle against q_d. On a plant whose K, payload or b_m differ from the model's
//! these references disagree: holding q = q_d needs another motor angle than the plan's, and a
//! law on both errors settles where K_θ e_θ + K_q e_q balances, not at e_q = 0. Without the
//! integral the link error of the acceleration and braking phases (where τ is large) stays
//! close to that of the feedforward alone; the integral of e_q removes it at the rate 1/T_i.
//! On an arm 10 % stiffer than its model the largest link error during the motion is 8.3·10⁻³
//! rad for the feedforward alone (position drive), 7.1·10⁻⁴ rad with the LQR without integral
//! and 9.1·10⁻⁵ rad with it (`tests/sim_coupled.rs`, `with_a_stiffer_arm_…`).
//!
//! # Gain schedule
//!
//! M(q) changes along the motion, so K is designed at [`SCHEDULE_POINTS`] points of the path
//! (the first control instants at or past λ = 0, 1/16, …, 1) and interpolated linearly in λ
//! between them; after the motion λ stays at its last value, and so does the gain. The law at
//! control instant k is
//!
//! ```text
//! u_fb,k = K_x(λ_k) [e_θ; ė_θ; e_q; ė_q] − K_u(λ_k) u_applied,k + K_z(λ_k) I_k
//! ```
//!
//! with e = reference − measurement (motor encoder for θ, link encoder for q), the rates
//! backward differences of the sampled errors (e_k − e_{k−1})/T as the motor loop takes them,
//! u_applied,k the feedback torque that acts over interval k (the pending one, as the motor's
//! saturation lets it through), and I_k = T Σ_{j<k} e_q,j = −z_k, which holds still while the
//! torque of any joint is saturated (conditional integration: the loop is then not the one
//! designed, and an integral would wind up). The torque u_ff,k + u_fb,k−1 is held over the
//! interval and saturated at the motor-torque limit, as in [`super::control`]. No observer is
//! needed: on these motors (b_m/I_m ≈ 4–5·10⁴ s⁻¹, a time constant of 20–26 µs against
//! T = 2.5 ms) the motor rate is settled within each interval, and the loop is checked with the
//! differences it runs.
//!
//! # The check
//!
//! [`check`] builds the sampled closed loop as it runs ([`closed_loop`]: plant, previous errors
//! of the backward differences, pending torque, integral) along the plan's own path: at the
//! control instant of every design point and at [`CHECK_POINTS`] instants inside each interval
//! between two, each with the configuration of that instant and the gain the schedule gives at
//! its λ, and returns the worst spectral radius, at the nominal gain and with the applied
//! feedback halved and doubled ([`GAIN_MARGIN`]). [`design`] raises ε fourfold (at most
//! [`BACKOFF_STEPS`] times) until the check passes with its margin, and refuses otherwise with
//! the radius found. (Linearly interpolated gains between design points are not LQR gains of
//! the configuration between them: with 5 or 9 design points the check fails between them on
//! the case study, free or fixed base, at every ε; with 17 it passes, every 100th control
//! instant included: `tests/sim_coupled.rs`.)
//!
//! # What it does on the case study
//!
//! On the built-in scenario (free base, 400 Hz, one sample of delay) the design stops at
//! ε = 4·10⁻³ rad with T_i = 0.05 s; the check's worst radius is 0.99695 at the gain and
//! 0.99944 / 0.99707 with the feedback halved / doubled (the slowest closed-loop mode decays
//! with a time constant of 0.8 s). The simulated loop follows the linear recursion of
//! [`closed_loop`] to 3·10⁻⁶ of a 7·10⁻⁸ rad release (the terms of second order grow to
//! 7·10⁻⁵ of it at 7·10⁻⁶ rad). Without model error it leaves the feedforward's tracking as it
//! is (1.1·10⁻⁸ rad during the motion against 1.1·10⁻⁶ rad for the torque feedforward alone).
//!
//! Under the case-study uncertainty (`scenarios/uncertainty/case_study.toml`: K and b_m ±10 %
//! normal, payload mass ±10 % uniform, payload COM 1 cm, base inertia 5 %, mount 5 mrad),
//! 1,000 trials, seed 1, free base, the same draws for every drive:
//!
//! ```text
//! flextraj plan --out plan
//! flextraj robustness --plan plan --uncertainty scenarios/uncertainty/case_study.toml \
//!     --trials 1000 --seed 1 --drive coupled-feedback --out robust-cf  # --drive position, torque
//! ```
//!
//! | feedforward run by | tracking p50 / p95 (rad) | residual p50 / p95 (rad) | peak τ_m / limit p95, max |
//! |---|---|---|---|
//! | position drive (motor angles exact) | 1.5·10⁻² / 3.0·10⁻² | 1.05·10⁻² / 2.07·10⁻² | (τ/N only) |
//! | torque drive (open loop) | 8.8·10⁻² / 1.7·10⁻¹ | 7.8·10⁻³ / 1.4·10⁻² | 76 %, 76 % |
//! | coupled feedback | 6.2·10⁻⁴ / 1.6·10⁻³ | 2.0·10⁻⁴ / 4.6·10⁻⁴ | 95 %, 100 % |
//!
//! (At the 95th percentile 19 times lower than with exact motor angles and 109 times lower than
//! the torque alone, whose error is mostly b_m's; the torque of the feedforward is 76 % of the
//! wrist joint left_w1's 50 N·m.) The loop designed on the
//! planning model, linearised on each trial's plant, is stable on all 1,000, on 75 of them
//! without the ±6 dB margin (worst radius 0.99897 at the gain, 1.0509 at double gain).
//!
//! **Where it fails.** In 29 of the 1,000 trials the loop saturates left_w1: planned exactly
//! for the trial's own plant, the motion needs more than the motor's 50 N·m in 16 of them (up
//! to 117 %) and 95–100 % in the other 13. 21 of the 29 track within 1.8·10⁻² rad during the
//! motion and settle (residual below 10⁻² rad); in 7, all needing more than 105 %, the
//! saturated loop does not recover and keeps swinging after the motion (residual 0.1–0.47
//! rad), and one more, at 103.5 %, ends with 4.2·10⁻² rad. The gains are high for large
//! errors — a 7·10⁻⁴ rad release asks for 345 N·m of a 50 N·m motor, saturates for 0.37 s and
//! recovers; ten times that does not — so the design is for a feedforward that is nearly right
//! and a motion the plant can make within its limits. (Tried on a few of those plants: a design
//! 16 times softer, ε = 6.4·10⁻², recovered, but tracked 2.5–4 times worse where nothing
//! saturates; scaling the feedback as a whole at the limit, to keep its direction, made the
//! swinging worse.)

pub use super::control::{CoupledLoop, DEFAULT_INTEGRAL_TIME};
use super::control::{GainSchedule, DEFAULT_TOLERANCE};
use super::design::{
    continuous, dare, plants, spectral_radius, zoh, JointPlant, LoopCheck, BACKOFF_STEPS,
    GAIN_MARGIN,
};
use super::modes::joint_space_inertia;
use super::SimError;
use crate::plan::Plan;
use crate::scenario::BaseMode;
use flextraj_dynamics::{Model, Workspace};
use nalgebra::{DMatrix, DVector};

/// Design points of the default gain schedule, equally spaced in λ from 0 to 1.
pub const SCHEDULE_POINTS: usize = 17;

/// Points of the path checked inside each interval between two design points (equally spaced
/// in λ), besides the design points themselves.
pub const CHECK_POINTS: usize = 3;

/// How the centralised law is designed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CoupledSettings {
    /// The first link-angle tolerance ε tried, rad (raised fourfold until the check passes).
    pub tolerance: f64,
    /// The time scale T_i of the integral of the link error, s; `None`: no integral action.
    pub integral_time: Option<f64>,
    /// Design points of the schedule (≥ 1).
    pub points: usize,
    /// Computation delay, samples (0 or 1).
    pub delay: usize,
}

impl Default for CoupledSettings {
    fn default() -> Self {
        CoupledSettings {
            tolerance: DEFAULT_TOLERANCE,
            integral_time: Some(DEFAULT_INTEGRAL_TIME),
            points: SCHEDULE_POINTS,
            delay: 1,
        }
    }
}

/// A motion as the schedule sees it: configurations at the control instants (joints ×
/// samples, rad) and the path parameter λ of each (non-decreasing).
#[derive(Clone, Copy, Debug)]
pub struct PathSamples<'a> {
    /// The configurations, one column per control instant, rad.
    pub q: &'a DMatrix<f64>,
    /// λ of each column.
    pub lambda: &'a [f64],
}

impl PathSamples<'_> {
    fn validate(&self, n: usize) -> Result<(), SimError> {
        if self.q.ncols() == 0 || self.q.nrows() != n || self.lambda.len() != self.q.ncols() {
            return Err(SimError::Length {
                what: format!(
                    "path samples of the coupled feedback (configurations of {n} joints, one λ \
                     each)"
                ),
                len: self.lambda.len().min(self.q.ncols()),
                expected: self.q.ncols().max(1),
            });
        }
        if let Some(bad) = self.lambda.iter().find(|l| !l.is_finite()) {
            return Err(SimError::Invalid {
                item: "path parameter λ of the coupled feedback's path samples".into(),
                value: *bad,
                expected: "finite".into(),
            });
        }
        if let Some(w) = self.lambda.windows(2).find(|w| w[1] < w[0]) {
            return Err(SimError::Invalid {
                item: "path parameter λ of the coupled feedback's path samples".into(),
                value: w[1],
                expected: format!("non-decreasing (it follows {})", w[0]),
            });
        }
        Ok(())
    }

    /// The first sample at or past `lambda`, else the last.
    fn sample_at(&self, lambda: f64) -> usize {
        self.lambda
            .iter()
            .position(|&l| l >= lambda)
            .unwrap_or(self.lambda.len() - 1)
    }

    /// The design points of a schedule of `points` gains: the first sample at or past each
    /// λ = λ_0 + (λ_last − λ_0) i/(points − 1), samples that coincide taken once.
    pub fn design_samples(&self, points: usize) -> Vec<usize> {
        let (first, last) = (self.lambda[0], self.lambda[self.lambda.len() - 1]);
        let mut picked: Vec<usize> = Vec::with_capacity(points);
        for i in 0..points.max(1) {
            let w = if points > 1 {
                i as f64 / (points - 1) as f64
            } else {
                0.0
            };
            let r = self.sample_at(first + (last - first) * w);
            if picked.last() != Some(&r) {
                picked.push(r);
            }
        }
        picked
    }
}

/// One gain of the schedule: the path parameter it was designed at, the configuration and K.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ScheduledGain {
    /// λ of the design point.
    pub lambda: f64,
    /// The configuration of the design point, rad.
    pub q: Vec<f64>,
    /// K on [θ, θ̇, q, q̇, pending (delay 1), integral (with integral action)] (rows: joints;
    /// [`CoupledDesign::columns`] columns).
    #[serde(serialize_with = "rows")]
    pub gain: DMatrix<f64>,
}

fn rows<S: serde::Serializer>(m: &DMatrix<f64>, s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(m.nrows()))?;
    for r in m.row_iter() {
        seq.serialize_element(&r.iter().copied().collect::<Vec<f64>>())?;
    }
    seq.end()
}

/// A centralised design: the tolerance it was found at, the law's structure, the schedule and
/// its check.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CoupledDesign {
    /// The link-angle tolerance ε of the weights, rad.
    pub tolerance: f64,
    /// Computation delay, samples (0 or 1).
    pub delay: usize,
    /// The time scale T_i of the integral of the link error, s (its weight 1/(ε T_i)²), or
    /// `None` without integral action.
    pub integral_time: Option<f64>,
    /// The gains, λ ascending.
    pub schedule: Vec<ScheduledGain>,
    /// The check of the sampled loop along the path.
    pub check: LoopCheck,
}

impl CoupledDesign {
    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.schedule.first().map_or(0, |g| g.gain.nrows())
    }

    /// The columns of each gain for `n` joints ([`columns`]).
    pub fn columns(&self, n: usize) -> usize {
        columns(n, self.delay, self.integral_time)
    }

    /// The gain at `lambda` (clamped to the schedule's range), interpolated linearly, into `out`.
    pub fn gain_at(&self, lambda: f64, out: &mut DMatrix<f64>) {
        let s = &self.schedule;
        let last = s.len() - 1;
        let k = s.partition_point(|g| g.lambda <= lambda);
        if k == 0 || last == 0 {
            out.copy_from(&s[0].gain);
        } else if k > last {
            out.copy_from(&s[last].gain);
        } else {
            let (a, b) = (&s[k - 1], &s[k]);
            let w = ((lambda - a.lambda) / (b.lambda - a.lambda)).clamp(0.0, 1.0);
            out.copy_from(&a.gain);
            *out *= 1.0 - w;
            out.zip_apply(&b.gain, |o, v| *o += w * v);
        }
    }

    /// The same design with every gain scaled by `factor` (its check not redone).
    pub fn scaled(&self, factor: f64) -> CoupledDesign {
        let mut d = self.clone();
        for g in &mut d.schedule {
            g.gain *= factor;
        }
        d
    }

    fn validate(&self, n: usize) -> Result<(), SimError> {
        let cols = self.columns(n);
        if self.schedule.is_empty()
            || self
                .schedule
                .iter()
                .any(|g| g.gain.nrows() != n || g.gain.ncols() != cols || g.q.len() != n)
        {
            return Err(SimError::Length {
                what: format!(
                    "rows of the coupled gains (each with {cols} columns and a configuration of \
                     {n} joints)"
                ),
                len: self.dof(),
                expected: n,
            });
        }
        if let Some(bad) = self
            .schedule
            .iter()
            .flat_map(|g| g.gain.iter())
            .find(|v| !v.is_finite())
        {
            return Err(SimError::Invalid {
                item: "coupled feedback gain".into(),
                value: *bad,
                expected: "finite".into(),
            });
        }
        if self
            .schedule
            .windows(2)
            .any(|w| w[1].lambda.partial_cmp(&w[0].lambda) != Some(std::cmp::Ordering::Greater))
        {
            return Err(SimError::Invalid {
                item: "path parameter λ of the coupled gains".into(),
                value: self.schedule.last().map_or(f64::NAN, |g| g.lambda),
                expected: "strictly ascending".into(),
            });
        }
        Ok(())
    }
}

/// The gain columns for `n` joints with `delay` samples of delay and integral action when
/// `integral_time` is given: 4n, n more with the delay, n more with the integral.
pub fn columns(n: usize, delay: usize, integral_time: Option<f64>) -> usize {
    4 * n + delay * n + usize::from(integral_time.is_some()) * n
}

/// The LQR gain of the coupled sampled plant (joints `joints`, joint-space inertia `m`, period
/// `t`, delay `delay` ∈ {0, 1}, the integral of the link error weighted with time scale
/// `integral_time`) for tolerances `eps` and torque scales `tau_max` per joint:
/// n × [`columns`], or `None` when the Riccati equation does not converge.
#[allow(clippy::too_many_arguments)]
pub fn lqr_coupled(
    joints: &[JointPlant],
    m: &DMatrix<f64>,
    t: f64,
    delay: usize,
    integral_time: Option<f64>,
    eps: &[f64],
    tau_max: &[f64],
) -> Option<DMatrix<f64>> {
    let n = joints.len();
    let (a, b) = continuous(joints, m).ok()?;
    let (phi, gamma) = zoh(&a, &b, t);
    let s = columns(n, delay, integral_time);
    let (pend, int) = (4 * n, 4 * n + delay * n);
    let mut ad = DMatrix::zeros(s, s);
    let mut bd = DMatrix::zeros(s, n);
    ad.view_mut((0, 0), (4 * n, 4 * n)).copy_from(&phi);
    if delay == 1 {
        ad.view_mut((0, pend), (4 * n, n)).copy_from(&gamma);
        for i in 0..n {
            bd[(pend + i, i)] = 1.0;
        }
    } else {
        bd.view_mut((0, 0), (4 * n, n)).copy_from(&gamma);
    }
    let mut q = DMatrix::zeros(s, s);
    for i in 0..n {
        q[(2 * n + i, 2 * n + i)] = 1.0 / (eps[i] * eps[i]);
    }
    if let Some(ti) = integral_time {
        // z_{k+1} = z_k + T (q_k − q_d,k)
        for i in 0..n {
            ad[(int + i, int + i)] = 1.0;
            ad[(int + i, 2 * n + i)] = t;
            q[(int + i, int + i)] = 1.0 / (eps[i] * ti).powi(2);
        }
    }
    // scaled so that R = I (the doubling iteration is better conditioned)
    let scale = DMatrix::from_diagonal(&DVector::from_column_slice(tau_max));
    let bs = &bd * &scale;
    let x = dare(&ad, &bs, &q, &DMatrix::identity(n, n))?;
    let btx = bs.transpose() * &x;
    let ks = (DMatrix::identity(n, n) + &btx * &bs).try_inverse()? * btx * ad;
    let k = scale * ks;
    k.iter().all(|v| v.is_finite()).then_some(k)
}

/// The transition matrix of the sampled closed loop with gain `k` as it runs (rates by
/// backward differences), state [x (4n) | e_θ,prev (n) | e_q,prev (n) | pending (n, delay 1) |
/// integral of e_q (n, with `integral`)], the applied feedback scaled by `alpha`.
pub fn closed_loop(
    phi: &DMatrix<f64>,
    gamma: &DMatrix<f64>,
    t: f64,
    k: &DMatrix<f64>,
    delay: usize,
    integral: bool,
    alpha: f64,
) -> DMatrix<f64> {
    let n = k.nrows();
    let s = 6 * n + delay * n + usize::from(integral) * n;
    let (em, el, pend, int) = (4 * n, 5 * n, 6 * n, 6 * n + delay * n);
    // u = K_x e + … with e = −x (deviation from the reference) and ė = (e − e_prev)/T
    let mut f = DMatrix::zeros(n, s);
    let kt = k.columns(0, n);
    let ktd = k.columns(n, n);
    let kq = k.columns(2 * n, n);
    let kqd = k.columns(3 * n, n);
    f.view_mut((0, 0), (n, n)).copy_from(&(-(kt + ktd / t)));
    f.view_mut((0, 2 * n), (n, n)).copy_from(&(-(kq + kqd / t)));
    f.view_mut((0, em), (n, n)).copy_from(&(-ktd / t));
    f.view_mut((0, el), (n, n)).copy_from(&(-kqd / t));
    if delay == 1 {
        f.view_mut((0, pend), (n, n))
            .copy_from(&(-k.columns(4 * n, n)));
    }
    if integral {
        // + K_z I with I_k = T Σ_{i<k} e_q,i (the design's z = −I)
        f.view_mut((0, int), (n, n))
            .copy_from(&k.columns(4 * n + delay * n, n));
    }
    let mut m = DMatrix::zeros(s, s);
    m.view_mut((0, 0), (4 * n, 4 * n)).copy_from(phi);
    if delay == 1 {
        m.view_mut((0, pend), (4 * n, n))
            .copy_from(&(gamma * alpha));
        m.view_mut((pend, 0), (n, s)).copy_from(&f);
    } else {
        let gf = gamma * &f * alpha;
        let mut top = m.view_mut((0, 0), (4 * n, s));
        top += gf;
    }
    for i in 0..n {
        m[(em + i, i)] = -1.0;
        m[(el + i, 2 * n + i)] = -1.0;
        if integral {
            // I_{k+1} = I_k + T e_q,k = I_k − T q_k
            m[(int + i, int + i)] = 1.0;
            m[(int + i, 2 * n + i)] = -t;
        }
    }
    m
}

/// The check of gain `k` on the plant of `joints` with joint-space inertia `m` at period `t`:
/// the spectral radius of [`closed_loop`] at the nominal gain and at [`GAIN_MARGIN`].
pub fn check_at(
    joints: &[JointPlant],
    m: &DMatrix<f64>,
    t: f64,
    k: &DMatrix<f64>,
    delay: usize,
    integral: bool,
) -> Result<LoopCheck, SimError> {
    let (a, b) = continuous(joints, m)?;
    let (phi, gamma) = zoh(&a, &b, t);
    let radius =
        |alpha: f64| spectral_radius(&closed_loop(&phi, &gamma, t, k, delay, integral, alpha));
    Ok(LoopCheck {
        spectral_radius: radius(1.0),
        spectral_radius_at_margin: GAIN_MARGIN.map(radius),
        gain_margin: GAIN_MARGIN,
    })
}

/// The samples of `path` at which [`check`] examines `design`: those of the design points and
/// [`CHECK_POINTS`] more inside each interval between two (equally spaced in λ, the first
/// sample at or past each).
pub fn check_samples(design: &CoupledDesign, path: &PathSamples<'_>) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::new();
    let s = &design.schedule;
    for (i, g) in s.iter().enumerate() {
        let here = path.sample_at(g.lambda);
        if out.last() != Some(&here) {
            out.push(here);
        }
        if let Some(next) = s.get(i + 1) {
            for j in 1..=CHECK_POINTS {
                let w = j as f64 / (CHECK_POINTS + 1) as f64;
                let r = path.sample_at(g.lambda + (next.lambda - g.lambda) * w);
                if out.last() != Some(&r) && path.lambda[r] < next.lambda {
                    out.push(r);
                }
            }
        }
    }
    out
}

/// The check of `design` on `model` (a `base` base, control period `period`, s) along `path`:
/// at each sample of [`check_samples`], the plant linearised at the path's configuration there
/// with the gain the schedule gives at its λ, the worst (see the [module docs](self)).
///
/// Errors: a design or path of another number of joints, gains of the wrong size or not
/// finite, a joint without motor inertia, a configuration the dynamics rejects.
pub fn check(
    model: &Model,
    ws: &mut Workspace,
    base: BaseMode,
    path: &PathSamples<'_>,
    period: f64,
    design: &CoupledDesign,
) -> Result<LoopCheck, SimError> {
    let n = model.dof();
    path.validate(n)?;
    design.validate(n)?;
    let joints = plants(model, &vec![0.0; n])?;
    let mut k = DMatrix::zeros(n, design.columns(n));
    let mut worst: Option<LoopCheck> = None;
    for r in check_samples(design, path) {
        let q: Vec<f64> = path.q.column(r).iter().copied().collect();
        let m = joint_space_inertia(model, ws, &q, base)?;
        design.gain_at(path.lambda[r], &mut k);
        let c = check_at(
            &joints,
            &m,
            period,
            &k,
            design.delay,
            design.integral_time.is_some(),
        )?;
        worst = Some(worst.map_or(c, |w| w.worst(c)));
    }
    Ok(worst.expect("at least one sample"))
}

/// The centralised design for `model` on a `base` base at control period `period` (s) along
/// `path`: K by LQR on the coupled sampled plant at each design point of
/// [`PathSamples::design_samples`], ε from the settings' tolerance up, fourfold, until
/// [`check`] passes with its margin.
///
/// Errors: a tolerance or integral time that is not finite and > 0, a delay other than 0 or 1,
/// no design point, a path that is not one ([`PathSamples`]), a joint without motor inertia,
/// and a model for which no ε up to 4^[`BACKOFF_STEPS`] times the tolerance gives a stable
/// loop (with the worst ρ found at the last).
pub fn design(
    model: &Model,
    ws: &mut Workspace,
    base: BaseMode,
    path: &PathSamples<'_>,
    period: f64,
    settings: &CoupledSettings,
) -> Result<CoupledDesign, SimError> {
    let n = model.dof();
    let CoupledSettings {
        tolerance,
        integral_time,
        points,
        delay,
    } = *settings;
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(SimError::Invalid {
            item: "link tolerance (rad)".into(),
            value: tolerance,
            expected: "finite and > 0".into(),
        });
    }
    if let Some(ti) = integral_time.filter(|ti| !(ti.is_finite() && *ti > 0.0)) {
        return Err(SimError::Invalid {
            item: "integral time of the link error (s)".into(),
            value: ti,
            expected: "finite and > 0".into(),
        });
    }
    if delay > 1 {
        return Err(SimError::Invalid {
            item: "computation delay (samples)".into(),
            value: delay as f64,
            expected: "0 or 1".into(),
        });
    }
    if points == 0 {
        return Err(SimError::Invalid {
            item: "design points of the coupled feedback's schedule".into(),
            value: 0.0,
            expected: "≥ 1".into(),
        });
    }
    if !(period.is_finite() && period > 0.0) {
        return Err(SimError::Invalid {
            item: "control period (s)".into(),
            value: period,
            expected: "finite and > 0".into(),
        });
    }
    path.validate(n)?;
    let joints = plants(model, &vec![0.0; n])?;
    let picked = path.design_samples(points);
    let inertias: Vec<DMatrix<f64>> = picked
        .iter()
        .map(|&r| {
            let q: Vec<f64> = path.q.column(r).iter().copied().collect();
            joint_space_inertia(model, ws, &q, base)
        })
        .collect::<Result<_, _>>()?;
    let limits = model.motor_torque_limit();
    let mut last = f64::NAN;
    for step in 0..=BACKOFF_STEPS {
        let eps = tolerance * 4f64.powi(step as i32);
        let gains: Option<Vec<DMatrix<f64>>> = inertias
            .iter()
            .map(|m| {
                lqr_coupled(
                    &joints,
                    m,
                    period,
                    delay,
                    integral_time,
                    &vec![eps; n],
                    limits,
                )
            })
            .collect();
        let Some(gains) = gains else { continue };
        let mut d = CoupledDesign {
            tolerance: eps,
            delay,
            integral_time,
            schedule: gains
                .into_iter()
                .zip(&picked)
                .map(|(gain, &r)| ScheduledGain {
                    lambda: path.lambda[r],
                    q: path.q.column(r).iter().copied().collect(),
                    gain,
                })
                .collect(),
            check: LoopCheck {
                spectral_radius: f64::NAN,
                spectral_radius_at_margin: [f64::NAN; 2],
                gain_margin: GAIN_MARGIN,
            },
        };
        d.check = check(model, ws, base, path, period, &d)?;
        last = d
            .check
            .spectral_radius_at_margin
            .iter()
            .fold(d.check.spectral_radius, |a, &b| a.max(b));
        if d.check.with_margin() {
            return Ok(d);
        }
    }
    Err(SimError::Invalid {
        item: "spectral radius of the coupled sampled feedback loop (centralised LQR)".into(),
        value: last,
        expected: format!(
            "≤ 1 with a gain margin of 1/2 … 2 for some link tolerance from {tolerance} up to {} \
             rad",
            tolerance * 4f64.powi(BACKOFF_STEPS as i32)
        ),
    })
}

/// The error of a design that found no stable loop, naming `drive` (as a user picks it);
/// other errors as they are.
pub(crate) fn for_drive(e: SimError, drive: &str) -> SimError {
    match e {
        SimError::Invalid {
            item,
            value,
            expected,
        } if item.starts_with("spectral radius") => SimError::Invalid {
            item: format!("drive {drive}: {item}"),
            value,
            expected,
        },
        e => e,
    }
}

/// [`design`] along `plan` (its rows' q and λ) at its control period.
pub fn design_for_plan(
    model: &Model,
    ws: &mut Workspace,
    base: BaseMode,
    plan: &Plan,
    settings: &CoupledSettings,
) -> Result<CoupledDesign, SimError> {
    let q = plan.matrix(&plan.q);
    let path = PathSamples {
        q: &q,
        lambda: &plan.lambda,
    };
    design(model, ws, base, &path, plan.period(), settings)
}

impl GainSchedule for CoupledDesign {
    fn columns(&self, n: usize) -> usize {
        CoupledDesign::columns(self, n)
    }
    fn gain_at(&self, lambda: f64, out: &mut DMatrix<f64>) {
        CoupledDesign::gain_at(self, lambda, out)
    }
    fn delay(&self) -> usize {
        self.delay
    }
    fn integral(&self) -> bool {
        self.integral_time.is_some()
    }
    fn validate(&self, n: usize) -> Result<(), SimError> {
        CoupledDesign::validate(self, n)
    }
}
