//! Gains of the link-aware feedback from the model, and the stability check of a sampled loop.
//!
//! # The single-joint model
//!
//! Per joint, motor angle θ (motor side), link angle q, the link-side inertia J the joint sees
//! (the diagonal M_ii of [`joint_space_inertia`] at the first configuration: crba for a fixed
//! or controlled base, the reduced inertia of a free base), eqs. 5–6 linearised about rest:
//!
//! ```text
//! I_m θ̈ = u − b_m θ̇ − τ/N,   J q̈ = τ,   τ = K (θ/N − q) + b_l (θ̇/N − q̇)
//! ```
//!
//! with x = [θ, θ̇, q, q̇] and the feedback torque u held over each control period T
//! (zero-order hold), x_{k+1} = Φ x_k + Γ u_k exactly (Φ, Γ from the exponential of
//! [[A, B], [0, 0]] T). With one sample of computation delay the torque applied over period k
//! is the one computed at k − 1, and the model carries it as a fifth state:
//! ξ_k = [x_k; u_{k−1}].
//!
//! # State feedback by LQR
//!
//! The gains minimise Σ (q_k − q_d,k)²/ε² + u_k²/τ_max² (Bryson's rule: ε the link-angle
//! tolerance, [`DEFAULT_TOLERANCE`] unless given; τ_max the joint's motor-torque limit) on the
//! sampled model above, so the sampling and the delay are part of the design. The discrete
//! algebraic Riccati equation is solved by the structure-preserving doubling algorithm (Chu,
//! Fan & Lin 2005), written here for these 4×4 and 5×5 problems (no maintained Rust crate
//! solves a DARE; the dense linear algebra is nalgebra's). The law u = −K ξ acts on the errors
//! against the plan (reference minus measurement), the rates taken as backward differences of
//! the sampled errors as the motor loop does ([`super::control`]), and the pending torque of
//! a delayed loop.
//!
//! - **state feedback** ([`LinkSensor::Encoder`]): motor encoder and link encoder, the gains
//!   on (θ, θ̇, q, q̇) as they come;
//! - **joint-torque feedback** ([`LinkSensor::Torque`]): motor encoder and a torque sensor
//!   on the spring, the same law written in (θ, θ̇, τ, τ̇) through q = θ/N − τ/K (the full-state
//!   torque-feedback form of elastic-joint control). It damps the link as well, but a torque
//!   sensor does not see the link angle: when the plant's K differs from the model's, the link
//!   angle it regulates is off by τ (1/K_model − 1/K_true), the feedforward's own error.
//!
//! If a joint's loop fails the check below, ε is raised fourfold until it passes (at most
//! [`BACKOFF_STEPS`] times), and again for all joints if the coupled check fails: the gains
//! follow from the model, its limits and the control rate alone.
//!
//! # What the check finds on the case study
//!
//! Each joint's own loop passes the check, but the coupled arm does not, at any ε up to
//! 65 rad (`tests/sim_feedback.rs`; `flextraj simulate --drive state-feedback` refuses before
//! running): the payload couples the joints so strongly that the inertia a joint sees with
//! the others free, 1/(M⁻¹)_ii, is 0.1–50 kg·m² against M_ii = 850–15,000 kg·m², and feedback
//! of the link rate through these velocity-source motors (b_m/I_m ≈ 5·10⁴ s⁻¹) acts as a
//! stiffness, whose sampled phase lag undamps a coupled mode at any gain (ρ > 1 even with the
//! link-rate gain alone). Designing each joint for 1/(M⁻¹)_ii instead passes the check at
//! ε = 0.064 rad, where the feedback no longer lowers the error of a 10 % stiffness error.
//! A decentralised design for this arm needs a passive structure (the motor made a series
//! damper through torque feedback, or modal coordinates), not static per-joint LQR gains; the
//! centralised design of [`super::coupled`], one LQR on the coupled plant, passes the check.
//! On a single joint the design does what it should; the torque-sensor form, however, does
//! not hold a plant 10 % stiffer than its model (its gains on τ assume the model's K).
//!
//! # Stability of the sampled loop
//!
//! [`check`] builds the closed loop exactly as it runs: the n coupled joints linearised at a
//! configuration (the full joint-space inertia, not its diagonal), discretised with the ZOH,
//! the controller's memory (previous errors for the backward differences, the integral, the
//! pending torque), and returns the spectral radius ρ of its transition matrix; ρ ≤ 1 + 1e-9
//! is stable (ρ = 1 exactly: a loop without position feedback, whose joints may drift). The
//! margin: the loop must stay stable with the applied feedback torque scaled by 1/2 and by 2
//! (a gain margin of ±6 dB, e.g. a motor-torque constant off by that much). Gravity and the
//! velocity terms are left out of the linearisation (zero at rest in zero gravity).

use super::control::{Gains, LinkGains, LinkSensor};
use super::modes::joint_space_inertia;
use super::SimError;
use crate::scenario::BaseMode;
use flextraj_dynamics::{Model, Workspace};
use nalgebra::DMatrix;

/// Default link-angle tolerance ε of the LQR weights, rad (kept with the settings that use it).
pub use super::control::DEFAULT_TOLERANCE;

/// How many times ε may be raised fourfold before the design gives up.
pub const BACKOFF_STEPS: usize = 8;

/// Actuator-gain factors at which the sampled loop must stay stable (the margin).
pub const GAIN_MARGIN: [f64; 2] = [0.5, 2.0];

/// Spectral radius above which a sampled loop is unstable.
const UNSTABLE: f64 = 1.0 + 1e-9;

/// The law whose sampled loop [`check`] examines: per joint, the motor channel's PID and,
/// optionally, the link channel's gains and what it measures.
#[derive(Clone, Copy, Debug)]
pub struct Law<'a> {
    /// Motor-channel gains per joint.
    pub motor: &'a [Gains],
    /// Link-channel gains per joint and the sensor.
    pub link: Option<(&'a [LinkGains], LinkSensor)>,
    /// Computation delay, samples (0 or 1).
    pub delay: usize,
}

/// The outcome of [`check`]: the worst spectral radius over the configurations checked, at the
/// nominal gain and at the margin's factors.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LoopCheck {
    /// ρ at the nominal gain.
    pub spectral_radius: f64,
    /// ρ with the applied feedback scaled by [`GAIN_MARGIN`].
    pub spectral_radius_at_margin: [f64; 2],
    /// The gain factors of the margin.
    pub gain_margin: [f64; 2],
}

impl LoopCheck {
    /// True when the loop is stable at the nominal gain.
    pub fn stable(&self) -> bool {
        self.spectral_radius <= UNSTABLE
    }

    /// True when it is stable at every factor of the margin as well.
    pub fn with_margin(&self) -> bool {
        self.stable()
            && self
                .spectral_radius_at_margin
                .iter()
                .all(|&r| r <= UNSTABLE)
    }

    pub(crate) fn worst(self, other: LoopCheck) -> LoopCheck {
        LoopCheck {
            spectral_radius: self.spectral_radius.max(other.spectral_radius),
            spectral_radius_at_margin: [
                self.spectral_radius_at_margin[0].max(other.spectral_radius_at_margin[0]),
                self.spectral_radius_at_margin[1].max(other.spectral_radius_at_margin[1]),
            ],
            gain_margin: self.gain_margin,
        }
    }
}

/// The drive constants of one joint and the link-side inertia it sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointPlant {
    /// K, N·m/rad.
    pub stiffness: f64,
    /// b_l, N·m·s/rad.
    pub link_damping: f64,
    /// N.
    pub gear: f64,
    /// I_m, kg·m².
    pub motor_inertia: f64,
    /// b_m, N·m·s/rad.
    pub motor_damping: f64,
    /// J, kg·m² (link side).
    pub inertia: f64,
}

/// The continuous-time matrices (A, B) of n joints with joint-space inertia `m`, state
/// [θ (n), θ̇ (n), q (n), q̇ (n)], input u (n).
pub fn continuous(
    joints: &[JointPlant],
    m: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), SimError> {
    let n = joints.len();
    let m_inv =
        m.clone()
            .cholesky()
            .map(|c| c.inverse())
            .ok_or_else(|| SimError::NotPositiveDefinite {
                what: "the joint-space inertia of the loop's linearisation".into(),
            })?;
    let mut a = DMatrix::zeros(4 * n, 4 * n);
    let mut b = DMatrix::zeros(4 * n, n);
    // τ = Σ over the state: τ_i = (K/N) θ_i + (b_l/N) θ̇_i − K q_i − b_l q̇_i
    let mut tau = DMatrix::zeros(n, 4 * n);
    for (i, j) in joints.iter().enumerate() {
        tau[(i, i)] = j.stiffness / j.gear;
        tau[(i, n + i)] = j.link_damping / j.gear;
        tau[(i, 2 * n + i)] = -j.stiffness;
        tau[(i, 3 * n + i)] = -j.link_damping;
    }
    for (i, j) in joints.iter().enumerate() {
        a[(i, n + i)] = 1.0;
        a[(2 * n + i, 3 * n + i)] = 1.0;
        // I_m θ̈ = u − b_m θ̇ − τ/N
        for c in 0..4 * n {
            a[(n + i, c)] = -tau[(i, c)] / (j.gear * j.motor_inertia);
        }
        a[(n + i, n + i)] -= j.motor_damping / j.motor_inertia;
        b[(n + i, i)] = 1.0 / j.motor_inertia;
    }
    let qdd = &m_inv * &tau;
    a.rows_mut(3 * n, n).copy_from(&qdd);
    Ok((a, b))
}

/// The zero-order-hold discretisation (Φ, Γ) of (A, B) for the period `t`.
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, t: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (s, m) = (a.nrows(), b.ncols());
    let mut aug = DMatrix::zeros(s + m, s + m);
    aug.view_mut((0, 0), (s, s)).copy_from(&(a * t));
    aug.view_mut((0, s), (s, m)).copy_from(&(b * t));
    let e = aug.exp();
    (
        e.view((0, 0), (s, s)).into_owned(),
        e.view((0, s), (s, m)).into_owned(),
    )
}

/// The solution X of the discrete algebraic Riccati equation
/// X = Aᵀ X A − Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q, by structure-preserving doubling; `None`
/// when it does not converge (an unstabilisable pair).
pub fn dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let s = a.nrows();
    let id = DMatrix::<f64>::identity(s, s);
    let r_inv = r.clone().try_inverse()?;
    let mut ak = a.clone();
    let mut gk = b * r_inv * b.transpose();
    let mut hk = q.clone();
    for _ in 0..200 {
        let w = (&id + &gk * &hk).lu();
        let wa = w.solve(&ak)?;
        let wg = w.solve(&gk)?;
        let h_next = &hk + ak.transpose() * &hk * &wa;
        let g_next = &gk + &ak * wg * ak.transpose();
        let a_next = &ak * wa;
        let change = (&h_next - &hk).norm();
        let scale = h_next.norm();
        hk = (&h_next + h_next.transpose()) * 0.5;
        gk = (&g_next + g_next.transpose()) * 0.5;
        ak = a_next;
        if !scale.is_finite() {
            return None;
        }
        if change <= 1e-13 * scale {
            return Some(hk);
        }
    }
    None
}

/// The LQR gain K = (R + Bᵀ X B)⁻¹ Bᵀ X A of the sampled model of one joint for the tolerance
/// `eps` (rad), torque scale `tau_max` (N·m), period `t` (s) and delay `delay` (0 or 1):
/// [k_θ, k_θ̇, k_q, k_q̇, k_pending] (the last 0 without delay).
pub fn lqr_gain(
    joint: &JointPlant,
    t: f64,
    delay: usize,
    eps: f64,
    tau_max: f64,
) -> Option<[f64; 5]> {
    let (a, b) = continuous(
        std::slice::from_ref(joint),
        &DMatrix::from_element(1, 1, joint.inertia),
    )
    .ok()?;
    let (phi, gamma) = zoh(&a, &b, t);
    let s = if delay == 1 { 5 } else { 4 };
    let mut ad = DMatrix::zeros(s, s);
    let mut bd = DMatrix::zeros(s, 1);
    ad.view_mut((0, 0), (4, 4)).copy_from(&phi);
    if delay == 1 {
        ad.view_mut((0, 4), (4, 1)).copy_from(&gamma);
        bd[(4, 0)] = 1.0;
    } else {
        bd.view_mut((0, 0), (4, 1)).copy_from(&gamma);
    }
    let mut q = DMatrix::zeros(s, s);
    q[(2, 2)] = (tau_max / eps).powi(2);
    let r = DMatrix::from_element(1, 1, 1.0);
    let x = dare(&ad, &bd, &q, &r)?;
    let btx = bd.transpose() * &x;
    let k = (r + &btx * &bd).try_inverse()? * btx * ad;
    let mut out = [0.0; 5];
    for (c, o) in out.iter_mut().enumerate().take(s) {
        *o = k[(0, c)];
    }
    Some(out).filter(|o| o.iter().all(|v| v.is_finite()))
}

/// The gains of a design, per joint, with the tolerance they were found at and their check.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Design {
    /// Motor-channel gains (k_i = 0).
    pub motor: Vec<Gains>,
    /// Link-channel gains.
    pub link: Vec<LinkGains>,
    /// What the link channel measures.
    pub sensor: LinkSensor,
    /// The link-angle tolerance ε each joint's gains were found at, rad.
    pub tolerance: Vec<f64>,
    /// The link-side inertia J of each joint's design, kg·m².
    pub inertia: Vec<f64>,
    /// The coupled check at the configurations given.
    pub check: LoopCheck,
}

/// The drives of `model` as single-joint plants with link-side inertias `inertia`.
pub(crate) fn plants(model: &Model, inertia: &[f64]) -> Result<Vec<JointPlant>, SimError> {
    model
        .drives()
        .iter()
        .zip(model.chain().joints())
        .zip(inertia)
        .map(|((d, j), &m)| {
            if d.motor_inertia <= 0.0 {
                return Err(SimError::MotorInertia {
                    joint: j.name.clone(),
                    value: d.motor_inertia,
                });
            }
            Ok(JointPlant {
                stiffness: d.stiffness,
                link_damping: d.link_damping,
                gear: d.gear_ratio,
                motor_inertia: d.motor_inertia,
                motor_damping: d.motor_damping,
                inertia: m,
            })
        })
        .collect()
}

/// Motor and link gains of one joint from the LQR gain `k` for the sensor `sensor`.
fn channel_gains(k: [f64; 5], joint: &JointPlant, sensor: LinkSensor) -> (Gains, LinkGains) {
    match sensor {
        LinkSensor::Encoder => (
            Gains {
                kp: k[0],
                kd: k[1],
                ki: 0.0,
            },
            LinkGains {
                kp: k[2],
                kd: k[3],
                k_pending: k[4],
            },
        ),
        // k_q e_q = k_q (e_θ/N − e_τ/K)
        LinkSensor::Torque => (
            Gains {
                kp: k[0] + k[2] / joint.gear,
                kd: k[1] + k[3] / joint.gear,
                ki: 0.0,
            },
            LinkGains {
                kp: -k[2] / joint.stiffness,
                kd: -k[3] / joint.stiffness,
                k_pending: k[4],
            },
        ),
    }
}

/// The state-feedback design for `model` on a `base` base at the control period `period` (s)
/// with `delay` samples of delay and link sensor `sensor`: each joint's gains by LQR on its
/// sampled single-joint model, J the diagonal of the joint-space inertia at the first column of
/// `configurations` (joints × configurations, rad); ε from `tolerance` (rad) up, fourfold,
/// until each joint's own loop and then the coupled loop at every configuration pass the check
/// with its margin.
///
/// Errors: a tolerance that is not finite and > 0, a delay other than 0 or 1, a joint without
/// motor inertia, no configuration, and a model for which no ε up to 4^[`BACKOFF_STEPS`] times
/// the tolerance gives a stable loop (naming the joint, or the coupled loop, and ρ).
#[allow(clippy::too_many_arguments)]
pub fn state_feedback(
    model: &Model,
    ws: &mut Workspace,
    base: BaseMode,
    configurations: &DMatrix<f64>,
    period: f64,
    delay: usize,
    sensor: LinkSensor,
    tolerance: f64,
) -> Result<Design, SimError> {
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
    if configurations.ncols() == 0 || configurations.nrows() != model.dof() {
        return Err(SimError::Length {
            what: "configurations of the loop design".into(),
            len: configurations.nrows() * configurations.ncols().min(1),
            expected: model.dof(),
        });
    }
    let inertias: Vec<DMatrix<f64>> = configurations
        .column_iter()
        .map(|q| joint_space_inertia(model, ws, q.clone_owned().as_slice(), base))
        .collect::<Result<_, _>>()?;
    let diagonal: Vec<f64> = inertias[0].diagonal().iter().copied().collect();
    let joints = plants(model, &diagonal)?;
    let limits = model.motor_torque_limit();
    let names: Vec<&str> = model
        .chain()
        .joints()
        .iter()
        .map(|j| j.name.as_str())
        .collect();
    let mut tolerance_per_joint = vec![tolerance; joints.len()];
    let mut gains: Vec<(Gains, LinkGains)> = Vec::with_capacity(joints.len());
    for (i, joint) in joints.iter().enumerate() {
        let single = DMatrix::from_element(1, 1, joint.inertia);
        let mut found = None;
        let mut last = f64::NAN;
        for step in 0..=BACKOFF_STEPS {
            let eps = tolerance * 4f64.powi(step as i32);
            let Some(k) = lqr_gain(joint, period, delay, eps, limits[i]) else {
                continue;
            };
            let (m, l) = channel_gains(k, joint, sensor);
            let law = Law {
                motor: std::slice::from_ref(&m),
                link: Some((std::slice::from_ref(&l), sensor)),
                delay,
            };
            let c = check_at(std::slice::from_ref(joint), &single, period, &law)?;
            last = c.spectral_radius_at_margin[1].max(c.spectral_radius);
            if c.with_margin() {
                found = Some((m, l, eps));
                break;
            }
        }
        let (m, l, eps) = found.ok_or_else(|| SimError::Invalid {
            item: format!(
                "spectral radius of the sampled state-feedback loop of joint '{}'",
                names[i]
            ),
            value: last,
            expected: format!(
                "≤ 1 with a gain margin of 1/2 … 2 for some link tolerance up to {} rad",
                tolerance * 4f64.powi(BACKOFF_STEPS as i32)
            ),
        })?;
        tolerance_per_joint[i] = eps;
        gains.push((m, l));
    }
    let mut design = Design {
        motor: gains.iter().map(|g| g.0).collect(),
        link: gains.iter().map(|g| g.1).collect(),
        sensor,
        tolerance: tolerance_per_joint,
        inertia: diagonal,
        check: LoopCheck {
            spectral_radius: f64::NAN,
            spectral_radius_at_margin: [f64::NAN; 2],
            gain_margin: GAIN_MARGIN,
        },
    };
    for step in 0..=BACKOFF_STEPS {
        let law = Law {
            motor: &design.motor,
            link: Some((&design.link, sensor)),
            delay,
        };
        let mut worst: Option<LoopCheck> = None;
        for m in &inertias {
            let c = check_at(&joints, m, period, &law)?;
            worst = Some(worst.map_or(c, |w| w.worst(c)));
        }
        let worst = worst.expect("at least one configuration");
        design.check = worst;
        if worst.with_margin() {
            return Ok(design);
        }
        if step == BACKOFF_STEPS {
            break;
        }
        for (i, joint) in joints.iter().enumerate() {
            design.tolerance[i] *= 4.0;
            let k = lqr_gain(joint, period, delay, design.tolerance[i], limits[i]).ok_or_else(
                || SimError::Invalid {
                    item: format!("link tolerance (rad) of joint '{}'", names[i]),
                    value: design.tolerance[i],
                    expected: "a tolerance at which the Riccati equation converges".into(),
                },
            )?;
            let (m, l) = channel_gains(k, joint, sensor);
            design.motor[i] = m;
            design.link[i] = l;
        }
    }
    Err(SimError::Invalid {
        item: "spectral radius of the coupled sampled state-feedback loop".into(),
        value: design.check.spectral_radius,
        expected: "≤ 1 with a gain margin of 1/2 … 2".into(),
    })
}

/// The check of `law` on `model` at the joint-space inertia of each column of
/// `configurations` (joints × configurations) on a `base` base, period `period` (s): the worst
/// spectral radius over them (see the [module docs](self)).
///
/// Errors: gains of the wrong length, a joint without motor inertia, a configuration the
/// dynamics rejects.
pub fn check(
    model: &Model,
    ws: &mut Workspace,
    base: BaseMode,
    configurations: &DMatrix<f64>,
    period: f64,
    law: &Law<'_>,
) -> Result<LoopCheck, SimError> {
    let n = model.dof();
    if law.motor.len() != n || law.link.is_some_and(|(l, _)| l.len() != n) {
        return Err(SimError::Length {
            what: "loop gains".into(),
            len: law.motor.len(),
            expected: n,
        });
    }
    let mut worst: Option<LoopCheck> = None;
    for q in configurations.column_iter() {
        let m = joint_space_inertia(model, ws, q.clone_owned().as_slice(), base)?;
        let diagonal: Vec<f64> = m.diagonal().iter().copied().collect();
        let c = check_at(&plants(model, &diagonal)?, &m, period, law)?;
        worst = Some(worst.map_or(c, |w| w.worst(c)));
    }
    worst.ok_or_else(|| SimError::Length {
        what: "configurations of the loop check".into(),
        len: 0,
        expected: n,
    })
}

/// [`check`] for given joints and joint-space inertia.
pub fn check_at(
    joints: &[JointPlant],
    inertia: &DMatrix<f64>,
    period: f64,
    law: &Law<'_>,
) -> Result<LoopCheck, SimError> {
    let (a, b) = continuous(joints, inertia)?;
    let (phi, gamma) = zoh(&a, &b, period);
    let radius =
        |alpha: f64| spectral_radius(&closed_loop(joints, &phi, &gamma, period, law, alpha));
    Ok(LoopCheck {
        spectral_radius: radius(1.0),
        spectral_radius_at_margin: GAIN_MARGIN.map(radius),
        gain_margin: GAIN_MARGIN,
    })
}

/// The transition matrix of the sampled closed loop, state
/// [x (4n) | e_motor,prev (n) | e_link,prev (n) | integral (n) | pending (n)], the applied
/// feedback scaled by `alpha`.
pub fn closed_loop(
    joints: &[JointPlant],
    phi: &DMatrix<f64>,
    gamma: &DMatrix<f64>,
    t: f64,
    law: &Law<'_>,
    alpha: f64,
) -> DMatrix<f64> {
    let n = joints.len();
    let s = 8 * n;
    let (em, el, int, pend) = (4 * n, 5 * n, 6 * n, 7 * n);
    // measurement rows: motor θ_i; link q_i (encoder) or τ_i (torque sensor)
    let mut cm = DMatrix::zeros(n, 4 * n);
    let mut cl = DMatrix::zeros(n, 4 * n);
    for (i, j) in joints.iter().enumerate() {
        cm[(i, i)] = 1.0;
        match law.link.map(|(_, s)| s) {
            Some(LinkSensor::Torque) => {
                cl[(i, i)] = j.stiffness / j.gear;
                cl[(i, n + i)] = j.link_damping / j.gear;
                cl[(i, 2 * n + i)] = -j.stiffness;
                cl[(i, 3 * n + i)] = -j.link_damping;
            }
            _ => cl[(i, 2 * n + i)] = 1.0,
        }
    }
    // fb = F S
    let mut f = DMatrix::zeros(n, s);
    for i in 0..n {
        let g = law.motor[i];
        let l = law.link.map_or(LinkGains::default(), |(l, _)| l[i]);
        let on_e_m = g.kp + g.kd / t + g.ki * t;
        let on_e_l = l.kp + l.kd / t;
        for c in 0..4 * n {
            f[(i, c)] = -on_e_m * cm[(i, c)] - on_e_l * cl[(i, c)];
        }
        f[(i, em + i)] = -g.kd / t;
        f[(i, el + i)] = -l.kd / t;
        f[(i, int + i)] = g.ki;
        if law.delay == 1 {
            f[(i, pend + i)] = -l.k_pending;
        }
    }
    let mut m = DMatrix::zeros(s, s);
    m.view_mut((0, 0), (4 * n, 4 * n)).copy_from(phi);
    if law.delay == 1 {
        m.view_mut((0, pend), (4 * n, n))
            .copy_from(&(gamma * alpha));
        m.view_mut((pend, 0), (n, s)).copy_from(&f);
    } else {
        let gf = gamma * &f * alpha;
        let mut top = m.view_mut((0, 0), (4 * n, s));
        top += gf;
    }
    m.view_mut((em, 0), (n, 4 * n)).copy_from(&(-&cm));
    m.view_mut((el, 0), (n, 4 * n)).copy_from(&(-&cl));
    // the integral, where it acts (without k_i it is a state the loop never sees)
    for i in 0..n {
        if law.motor[i].ki != 0.0 {
            for c in 0..4 * n {
                m[(int + i, c)] = -cm[(i, c)] * t;
            }
            m[(int + i, int + i)] = 1.0;
        }
    }
    m
}

/// The largest |λ| of a square matrix by Gelfand's formula ρ = lim ‖M^k‖^{1/k}, k = 2^48 by
/// repeated squaring, normalised at each step: the transient growth of these strongly
/// non-normal matrices adds at most log(cond)/2^48 (about 1e-13). (Their eigenvalues from the
/// real Schur form were off by 1e-8 near the unit circle, too coarse to tell a marginal loop.)
pub fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    if !m.iter().all(|x| x.is_finite()) {
        return f64::INFINITY;
    }
    let mut p = m.clone();
    let mut log = 0.0;
    let mut weight = 1.0;
    for _ in 0..48 {
        let norm = p.norm();
        if norm == 0.0 {
            return 0.0;
        }
        p /= norm;
        log += weight * norm.ln();
        p = &p * &p;
        weight *= 0.5;
    }
    (log + weight * p.norm().ln()).exp()
}
