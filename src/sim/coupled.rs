//! Centralised link-aware feedback: one LQR on the coupled sampled plant of all n joints.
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
//! the control period T, and with one sample of computation delay the pending torque as n more
//! states, ξ_k = [x_k; u_{k−1}]. The gain matrix K (n × 4n, or n × 5n with the delay) minimises
//! Σ Σ_i (q_i,k − q_d,i,k)²/ε² + u_i,k²/τ_max,i² (Bryson's rule: ε the link-angle tolerance,
//! τ_max,i the joint's motor-torque limit), by the Riccati solver of [`super::design`].
//!
//! # Gain schedule
//!
//! M(q) changes along the motion, so K is designed at several points of the path (the plan's
//! λ = 0, ¼, ½, ¾, 1 by default, [`SCHEDULE_POINTS`]) and interpolated linearly in λ between
//! them; after the motion λ = 1 and the last gain holds. The law at control instant k is
//!
//! ```text
//! u_fb,k = K_x(λ_k) [e_θ; ė_θ; e_q; ė_q] − K_u(λ_k) u_fb,k−1
//! ```
//!
//! with e = reference − measurement (motor encoder for θ, link encoder for q) and the rates
//! backward differences of the sampled errors (e_k − e_{k−1})/T, as the motor loop takes them.
//! No observer is needed: on these motors (b_m/I_m ≈ 5·10⁴ s⁻¹, a time constant of 20 µs
//! against T = 2.5 ms) the motor rate is settled within each interval, and the backward
//! difference of the link angle lags the link rate by T/2 on modes below 1 Hz; the loop is
//! checked with the differences it runs (below), and its radius differs from the exact-rate
//! loop's by less than 3·10⁻⁶ on the case study.
//!
//! # The check
//!
//! [`check`] builds the sampled closed loop of the schedule as it runs — plant, backward
//! differences (previous errors as states), pending torque — at every design point with its own
//! gain and at the midpoints between design points (configuration and gain both interpolated),
//! and returns the worst spectral radius, at the nominal gain and with the applied feedback
//! halved and doubled ([`GAIN_MARGIN`]). [`design`] raises ε fourfold (at most
//! [`BACKOFF_STEPS`] times) until the check passes with its margin, and refuses otherwise.

use super::design::{continuous, dare, plants, spectral_radius, zoh, JointPlant, LoopCheck};
use super::control::{MotorLoop, Sensor};
use super::design::{BACKOFF_STEPS, GAIN_MARGIN};
use super::modes::joint_space_inertia;
use super::{Signal, SimError};
use crate::scenario::BaseMode;
use flextraj_dynamics::{Model, Workspace};
use nalgebra::DMatrix;

/// Design points of the default gain schedule, equally spaced in λ from 0 to 1.
pub const SCHEDULE_POINTS: usize = 5;

/// One gain of the schedule: the path parameter it was designed at and K.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ScheduledGain {
    /// λ of the design point.
    pub lambda: f64,
    /// The configuration of the design point, rad.
    pub q: Vec<f64>,
    /// K, n × (4n + n·delay), on [θ, θ̇, q, q̇, pending] (rows: joints).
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

/// A centralised design: the tolerance it was found at, the delay, the schedule and its check.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CoupledDesign {
    /// The link-angle tolerance ε of the weights, rad.
    pub tolerance: f64,
    /// Computation delay, samples (0 or 1).
    pub delay: usize,
    /// The gains, λ ascending.
    pub schedule: Vec<ScheduledGain>,
    /// The check of the sampled loop.
    pub check: LoopCheck,
}

impl CoupledDesign {
    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.schedule.first().map_or(0, |g| g.gain.nrows())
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
}

/// The LQR gain of the coupled sampled plant (joints `joints`, joint-space inertia `m`, period
/// `t`, delay `delay` ∈ {0, 1}) for tolerances `eps` and torque scales `tau_max` per joint:
/// n × (4n + n·delay), or `None` when the Riccati equation does not converge.
pub fn lqr_coupled(
    joints: &[JointPlant],
    m: &DMatrix<f64>,
    t: f64,
    delay: usize,
    eps: &[f64],
    tau_max: &[f64],
) -> Option<DMatrix<f64>> {
    let n = joints.len();
    let (a, b) = continuous(joints, m).ok()?;
    let (phi, gamma) = zoh(&a, &b, t);
    let s = 4 * n + delay * n;
    let mut ad = DMatrix::zeros(s, s);
    let mut bd = DMatrix::zeros(s, n);
    ad.view_mut((0, 0), (4 * n, 4 * n)).copy_from(&phi);
    if delay == 1 {
        ad.view_mut((0, 4 * n), (4 * n, n)).copy_from(&gamma);
        for i in 0..n {
            bd[(4 * n + i, i)] = 1.0;
        }
    } else {
        bd.view_mut((0, 0), (4 * n, n)).copy_from(&gamma);
    }
    let mut q = DMatrix::zeros(s, s);
    let mut r = DMatrix::zeros(n, n);
    for i in 0..n {
        q[(2 * n + i, 2 * n + i)] = 1.0 / (eps[i] * eps[i]);
        r[(i, i)] = 1.0 / (tau_max[i] * tau_max[i]);
    }
    // scaled so that R = I (the Riccati iteration is better conditioned)
    let scale = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        n,
        tau_max.iter().copied(),
    ));
    let bs = &bd * &scale;
    let x = dare(&ad, &bs, &q, &DMatrix::identity(n, n))?;
    let btx = bs.transpose() * &x;
    let ks = (DMatrix::identity(n, n) + &btx * &bs).try_inverse()? * btx * ad;
    let k = scale * ks;
    k.iter().all(|v| v.is_finite()).then_some(k)
}

/// The transition matrix of the sampled closed loop with gain `k` as it runs (rates by
/// backward differences), state [x (4n) | e_θ,prev (n) | e_q,prev (n) | pending (n, delay 1)],
/// the applied feedback scaled by `alpha`.
pub fn closed_loop(
    phi: &DMatrix<f64>,
    gamma: &DMatrix<f64>,
    t: f64,
    k: &DMatrix<f64>,
    delay: usize,
    alpha: f64,
) -> DMatrix<f64> {
    let n = k.nrows();
    let s = 6 * n + delay * n;
    let (em, el, pend) = (4 * n, 5 * n, 6 * n);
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
    let mut m = DMatrix::zeros(s, s);
    m.view_mut((0, 0), (4 * n, 4 * n)).copy_from(phi);
    if delay == 1 {
        f.view_mut((0, pend), (n, n))
            .copy_from(&(-k.columns(4 * n, n)));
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
    }
    m
}

/// The check of gain `k` on the plant of `joints` with joint-space inertia `m` at period `t`.
pub fn check_at(
    joints: &[JointPlant],
    m: &DMatrix<f64>,
    t: f64,
    k: &DMatrix<f64>,
    delay: usize,
) -> Result<LoopCheck, SimError> {
    let (a, b) = continuous(joints, m)?;
    let (phi, gamma) = zoh(&a, &b, t);
    let radius = |alpha: f64| spectral_radius(&closed_loop(&phi, &gamma, t, k, delay, alpha));
    Ok(LoopCheck {
        spectral_radius: radius(1.0),
        spectral_radius_at_margin: GAIN_MARGIN.map(radius),
        gain_margin: GAIN_MARGIN,
    })
}

/// The check of `design` on `model` (a `base` base, period `period`, s): at each design point
/// with its gain and at each midpoint between two with the interpolated configuration and gain,
/// the worst (see the [module docs](self)).
///
/// Errors: a design of another number of joints or of the wrong gain size, a joint without
/// motor inertia, a configuration the dynamics rejects.
pub fn check(
    model: &Model,
    ws: &mut Workspace,
    base: BaseMode,
    period: f64,
    design: &CoupledDesign,
) -> Result<LoopCheck, SimError> {
    let n = model.dof();
    let cols = 4 * n + design.delay * n;
    if design.schedule.is_empty()
        || design
            .schedule
            .iter()
            .any(|g| g.gain.nrows() != n || g.gain.ncols() != cols || g.q.len() != n)
    {
        return Err(SimError::Length {
            what: format!("rows of the coupled gains (each with {cols} columns)"),
            len: design.dof(),
            expected: n,
        });
    }
    let joints = plants(model, &vec![0.0; n])?;
    let mut points: Vec<(f64, Vec<f64>)> = Vec::new();
    for (i, g) in design.schedule.iter().enumerate() {
        points.push((g.lambda, g.q.clone()));
        if let Some(next) = design.schedule.get(i + 1) {
            let mid = g.q.iter().zip(&next.q).map(|(a, b)| 0.5 * (a + b)).collect();
            points.push((0.5 * (g.lambda + next.lambda), mid));
        }
    }
    let mut k = DMatrix::zeros(n, cols);
    let mut worst: Option<LoopCheck> = None;
    for (lambda, q) in &points {
        let m = joint_space_inertia(model, ws, q, base)?;
        design.gain_at(*lambda, &mut k);
        let c = check_at(&joints, &m, period, &k, design.delay)?;
        worst = Some(worst.map_or(c, |w| w.worst(c)));
    }
    Ok(worst.expect("at least one point"))
}

/// The centralised design for `model` on a `base` base at control period `period` (s) with
/// `delay` samples of delay: K by LQR on the coupled sampled plant at each column of
/// `configurations` (joints × points, rad) at path parameters `lambdas` (ascending), ε from
/// `tolerance` (rad) up, fourfold, until [`check`] passes with its margin.
///
/// Errors: a tolerance that is not finite and > 0, a delay other than 0 or 1, no design point
/// or λ not ascending, a joint without motor inertia, and a model for which no ε up to
/// 4^[`BACKOFF_STEPS`] times the tolerance gives a stable loop (with the worst ρ found).
#[allow(clippy::too_many_arguments)]
pub fn design(
    model: &Model,
    ws: &mut Workspace,
    base: BaseMode,
    configurations: &DMatrix<f64>,
    lambdas: &[f64],
    period: f64,
    delay: usize,
    tolerance: f64,
) -> Result<CoupledDesign, SimError> {
    let n = model.dof();
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(SimError::Invalid {
            item: "link tolerance (rad)".into(),
            value: tolerance,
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
    if configurations.ncols() == 0
        || configurations.nrows() != n
        || lambdas.len() != configurations.ncols()
    {
        return Err(SimError::Length {
            what: "design points of the coupled feedback (configurations and λ)".into(),
            len: lambdas.len().min(configurations.ncols()),
            expected: configurations.ncols().max(1),
        });
    }
    if lambdas.windows(2).any(|w| !(w[1] > w[0])) || !lambdas.iter().all(|l| l.is_finite()) {
        return Err(SimError::Invalid {
            item: "path parameter λ of the coupled feedback's design points".into(),
            value: lambdas.iter().copied().fold(f64::NAN, f64::max),
            expected: "finite and strictly ascending".into(),
        });
    }
    let joints = plants(model, &vec![0.0; n])?;
    let inertias: Vec<DMatrix<f64>> = configurations
        .column_iter()
        .map(|q| joint_space_inertia(model, ws, q.clone_owned().as_slice(), base))
        .collect::<Result<_, _>>()?;
    let limits = model.motor_torque_limit();
    let mut last = f64::NAN;
    for step in 0..=BACKOFF_STEPS {
        let eps = tolerance * 4f64.powi(step as i32);
        let gains: Option<Vec<DMatrix<f64>>> = inertias
            .iter()
            .map(|m| lqr_coupled(&joints, m, period, delay, &vec![eps; n], limits))
            .collect();
        let Some(gains) = gains else { continue };
        let mut d = CoupledDesign {
            tolerance: eps,
            delay,
            schedule: gains
                .into_iter()
                .zip(configurations.column_iter())
                .zip(lambdas)
                .map(|((gain, q), &lambda)| ScheduledGain {
                    lambda,
                    q: q.iter().copied().collect(),
                    gain,
                })
                .collect(),
            check: LoopCheck {
                spectral_radius: f64::NAN,
                spectral_radius_at_margin: [f64::NAN; 2],
                gain_margin: GAIN_MARGIN,
            },
        };
        d.check = check(model, ws, base, period, &d)?;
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
            "≤ 1 with a gain margin of 1/2 … 2 for some link tolerance up to {} rad",
            tolerance * 4f64.powi(BACKOFF_STEPS as i32)
        ),
    })
}

/// The centralised feedback as the simulator runs it ([`super::Command::Coupled`]): the motor
/// encoder and the link encoder, the schedule's gains at the plan's λ, the plan's τ_m as
/// feedforward, delay and saturation as in the motor loop.
#[derive(Clone, Copy)]
pub struct CoupledLoop<'a> {
    /// Motor-angle reference, feedforward torque, motor encoder and delay (its PID gains are
    /// not used: zero).
    pub motor: MotorLoop<'a>,
    /// The link-angle reference q_d(t_k), rad.
    pub link_reference: &'a dyn Signal,
    /// The link encoder's resolution and noise, rad.
    pub link_sensor: Sensor,
    /// The gains.
    pub design: &'a CoupledDesign,
    /// λ at the control instants (the last one held after them).
    pub lambda: &'a [f64],
}

impl CoupledLoop<'_> {
    pub(crate) fn validate(&self, n: usize) -> Result<(), SimError> {
        self.motor.validate(n)?;
        let cols = 4 * n + self.design.delay * n;
        if self.design.schedule.is_empty()
            || self
                .design
                .schedule
                .iter()
                .any(|g| g.gain.nrows() != n || g.gain.ncols() != cols)
        {
            return Err(SimError::Length {
                what: format!("rows of the coupled gains (each with {cols} columns)"),
                len: self.design.dof(),
                expected: n,
            });
        }
        if self.design.delay != self.motor.delay {
            return Err(SimError::Invalid {
                item: "computation delay of the coupled gains (samples)".into(),
                value: self.design.delay as f64,
                expected: format!("the loop's, {}", self.motor.delay),
            });
        }
        if let Some(bad) = self
            .design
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
        if self.link_reference.channels() != n {
            return Err(SimError::Length {
                what: "link reference channels".into(),
                len: self.link_reference.channels(),
                expected: n,
            });
        }
        let period = self.motor.reference.period();
        if (self.link_reference.period() - period).abs() > 1e-12 * period {
            return Err(SimError::Invalid {
                item: "link reference period (s)".into(),
                value: self.link_reference.period(),
                expected: format!("the motor reference's, {period} s"),
            });
        }
        if self.lambda.is_empty() || !self.lambda.iter().all(|l| l.is_finite()) {
            return Err(SimError::Invalid {
                item: "path parameter λ of the control instants".into(),
                value: self.lambda.first().copied().unwrap_or(f64::NAN),
                expected: "at least one, all finite".into(),
            });
        }
        for (name, v) in [
            ("link sensor resolution", self.link_sensor.resolution),
            ("link sensor noise", self.link_sensor.noise),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::Invalid {
                    item: name.into(),
                    value: v,
                    expected: "finite and ≥ 0".into(),
                });
            }
        }
        Ok(())
    }
}
