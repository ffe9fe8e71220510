//! A digital motor control loop per joint: position PID on the motor angle with the plan's
//! motor torque as feedforward, at the control rate.
//!
//! At each control instant t_j the encoder reads the motor angle, y_j = Q(q_m(t_j) + ν_j), with
//! ν_j Gaussian noise (seeded) and Q the rounding to the encoder's resolution 2π/2^B (motor
//! side). With the reference r_j (the plan's q_m at t_j) and e_j = r_j − y_j the feedback is
//!
//! ```text
//! u_fb,j = k_p e_j + k_d (e_j − e_{j−1}) / T_c + k_i T_c Σ_{i ≤ j} e_i
//! ```
//!
//! (the derivative from the same sampled differences for the reference and the measurement, so
//! that exact tracking at the samples gives zero feedback). The torque held over interval j is
//! τ_m = sat(τ_ff,j + u_fb,j−d), d ∈ {0, 1} samples of computation delay (1 by default: the
//! command computed from a sample goes out at the next instant), saturated at the motor torque
//! limit of the model. The feedforward τ_ff,j is the plan's torque command for interval j (known
//! in advance, so not delayed).
//!
//! # Gains from a bandwidth
//!
//! [`Gains::from_bandwidth`] tunes a PD for each joint from its locked-link motor model
//! (eq. 6 with q held): I_m q̈_m + b q̇_m + k q_m = τ_m, b = b_m + b_l/N², k = K/N². With a PD
//! the closed loop is I_m s² + (b + k_d) s + (k + k_p); the gains put its slow root at −ω_b
//! (ω_b = 2π f_b) and make the pair critically damped when the motor's own damping allows it:
//!
//! ```text
//! k_d = max(0, 2 I_m ω_b − b),   k_p = (b + k_d) ω_b − I_m ω_b² − k.
//! ```
//!
//! For the case study's heavily damped motors (b/I_m ≈ 5·10⁴ s⁻¹) that is a pure P loop, k_p ≈
//! b ω_b: 10 Hz gives k_p ≈ 500 N·m/rad. The sampled loop with one sample of delay is stable
//! for k_p T_c / b < 1 (the motor is a first-order lag much faster than T_c), about 50 Hz there;
//! [`DEFAULT_BANDWIDTH`] keeps a wide margin.

use super::Signal;
use super::SimError;
use flextraj_dynamics::Model;
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Default closed-loop bandwidth of [`Gains::from_bandwidth`], Hz.
pub const DEFAULT_BANDWIDTH: f64 = 10.0;

/// PID gains of one joint, motor side.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Gains {
    /// Proportional gain k_p, N·m/rad.
    pub kp: f64,
    /// Derivative gain k_d, N·m·s/rad.
    pub kd: f64,
    /// Integral gain k_i, N·m/(rad·s).
    pub ki: f64,
}

impl Gains {
    /// PD gains per joint for the closed-loop bandwidth `hz` (see the [module docs](self)).
    ///
    /// Errors: a bandwidth that is not finite and > 0, or one so low that the motor's own
    /// damping and spring exceed it (k_p would be negative), naming the joint.
    pub fn from_bandwidth(model: &Model, hz: f64) -> Result<Vec<Gains>, SimError> {
        if !(hz.is_finite() && hz > 0.0) {
            return Err(SimError::Invalid {
                item: "control bandwidth (Hz)".into(),
                value: hz,
                expected: "finite and > 0".into(),
            });
        }
        let w = 2.0 * std::f64::consts::PI * hz;
        model
            .drives()
            .iter()
            .zip(model.chain().joints())
            .map(|(d, j)| {
                let n2 = d.gear_ratio * d.gear_ratio;
                let b = d.motor_damping + d.link_damping / n2;
                let k = d.stiffness / n2;
                let kd = (2.0 * d.motor_inertia * w - b).max(0.0);
                let kp = (b + kd) * w - d.motor_inertia * w * w - k;
                if kp < 0.0 {
                    return Err(SimError::Invalid {
                        item: format!("control bandwidth (Hz) for joint '{}'", j.name),
                        value: hz,
                        expected: format!(
                            "high enough for a positive k_p (the locked-link motor alone has \
                             k = {k:.3} N·m/rad, b = {b:.3} N·m·s/rad)"
                        ),
                    });
                }
                Ok(Gains { kp, kd, ki: 0.0 })
            })
            .collect()
    }
}

/// The encoder: resolution and noise of the measured motor angle.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Encoder {
    /// Counts per motor revolution are 2^bits; None: no quantisation.
    pub bits: Option<u32>,
    /// Standard deviation of the Gaussian measurement noise, rad (motor side).
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for Encoder {
    fn default() -> Self {
        Self {
            bits: None,
            noise: 0.0,
            seed: 0,
        }
    }
}

impl Encoder {
    /// The resolution 2π/2^bits, rad, or 0 without quantisation.
    pub fn resolution(&self) -> f64 {
        self.bits
            .map_or(0.0, |b| 2.0 * std::f64::consts::PI / 2f64.powi(b as i32))
    }
}

/// A motor control loop per joint; see the [module docs](self).
#[derive(Clone, Copy)]
pub struct MotorLoop<'a> {
    /// Motor-angle reference r(t), motor side, rad: the value at each control instant is used.
    pub reference: &'a dyn Signal,
    /// Feedforward motor torque, N·m: its value at the start of each interval is held over it.
    pub feedforward: &'a dyn Signal,
    /// Gains per joint.
    pub gains: &'a [Gains],
    /// The encoder.
    pub encoder: Encoder,
    /// Computation delay, control samples (0 or 1).
    pub delay: usize,
}

impl MotorLoop<'_> {
    pub(crate) fn validate(&self, n: usize) -> Result<(), SimError> {
        self.validate_with(n, false)
    }

    /// As [`validate`](Self::validate); `signed`: gains of either sign (a state-feedback
    /// design's motor channel).
    fn validate_with(&self, n: usize, signed: bool) -> Result<(), SimError> {
        if self.gains.len() != n {
            return Err(SimError::Length {
                what: "loop gains".into(),
                len: self.gains.len(),
                expected: n,
            });
        }
        for (i, g) in self.gains.iter().enumerate() {
            for (name, v) in [("k_p", g.kp), ("k_d", g.kd), ("k_i", g.ki)] {
                if !(v.is_finite() && (signed || v >= 0.0)) {
                    return Err(SimError::Invalid {
                        item: format!("{name} of joint {}", i + 1),
                        value: v,
                        expected: if signed { "finite" } else { "finite and ≥ 0" }.into(),
                    });
                }
            }
        }
        if self.reference.channels() != n || self.feedforward.channels() != n {
            return Err(SimError::Length {
                what: "loop reference or feedforward channels".into(),
                len: self.reference.channels().min(self.feedforward.channels()),
                expected: n,
            });
        }
        if (self.reference.period() - self.feedforward.period()).abs()
            > 1e-12 * self.reference.period()
        {
            return Err(SimError::Invalid {
                item: "feedforward period (s)".into(),
                value: self.feedforward.period(),
                expected: format!("the reference's, {} s", self.reference.period()),
            });
        }
        if self.delay > 1 {
            return Err(SimError::Invalid {
                item: "computation delay (samples)".into(),
                value: self.delay as f64,
                expected: "0 or 1".into(),
            });
        }
        if !(self.encoder.noise.is_finite() && self.encoder.noise >= 0.0) {
            return Err(SimError::Invalid {
                item: "encoder noise (rad)".into(),
                value: self.encoder.noise,
                expected: "finite and ≥ 0".into(),
            });
        }
        if let Some(b) = self.encoder.bits {
            if !(1..=52).contains(&b) {
                return Err(SimError::Invalid {
                    item: "encoder bits".into(),
                    value: b as f64,
                    expected: "1 … 52".into(),
                });
            }
        }
        Ok(())
    }
}

/// What the loop did over a run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LoopSummary {
    /// Peak |τ_m| commanded (before saturation) per joint, N·m.
    pub peak_command: Vec<f64>,
    /// Time the command was saturated, per joint, s.
    pub saturated_time: Vec<f64>,
    /// Largest |feedback torque| per joint, N·m.
    pub peak_feedback: Vec<f64>,
}

/// The running controller: its memory and buffers.
pub(crate) struct Controller {
    n: usize,
    period: f64,
    limit: Vec<f64>,
    resolution: f64,
    noise: f64,
    rng: StdRng,
    prev_error: Vec<f64>,
    integral: Vec<f64>,
    pending: Vec<f64>,
    point: super::SignalPoint,
    link: Option<LinkState>,
    coupled: Option<CoupledState>,
    pub summary: LoopSummary,
}

/// What the controller adds to the motor channel: nothing, a link channel per joint, or the
/// centralised law (which replaces the motor channel's PID).
#[derive(Clone, Copy)]
pub(crate) enum Channel<'a> {
    Motor,
    Link(&'a LinkFeedback<'a>),
    Coupled(&'a CoupledLoop<'a>),
}

/// The centralised law's memory: previous errors [e_θ; e_q], the integral of e_q (with
/// integral action), the feedback torque applied over the current interval, the link
/// encoder's noise, the gain at the current λ and the error vector [e_θ; ė_θ; e_q; ė_q].
struct CoupledState {
    prev_error: Vec<f64>,
    integral: Vec<f64>,
    applied: Vec<f64>,
    rng: StdRng,
    gain: DMatrix<f64>,
    errors: DVector<f64>,
}

/// The link channel's memory: the previous errors, the sensor's noise and the plant's
/// stiffness and gear (what a torque sensor measures).
struct LinkState {
    prev_error: Vec<f64>,
    rng: StdRng,
    stiffness: Vec<f64>,
    gear: Vec<f64>,
}

impl Controller {
    pub fn new(model: &Model, lp: &MotorLoop<'_>) -> Self {
        let n = model.dof();
        Self {
            n,
            period: lp.reference.period(),
            limit: model.motor_torque_limit().to_vec(),
            resolution: lp.encoder.resolution(),
            noise: lp.encoder.noise,
            rng: StdRng::seed_from_u64(lp.encoder.seed),
            prev_error: vec![0.0; n],
            integral: vec![0.0; n],
            pending: vec![0.0; n],
            point: super::SignalPoint::zeros(n),
            link: None,
            coupled: None,
            summary: LoopSummary {
                peak_command: vec![0.0; n],
                saturated_time: vec![0.0; n],
                peak_feedback: vec![0.0; n],
            },
        }
    }

    /// The controller of a loop with a link channel as well ([`FeedbackLoop`]).
    pub fn with_link(model: &Model, fl: &FeedbackLoop<'_>) -> Self {
        let mut c = Self::new(model, &fl.motor);
        c.link = Some(LinkState {
            prev_error: vec![0.0; c.n],
            rng: StdRng::seed_from_u64(fl.link.sensor.seed),
            stiffness: model.drives().iter().map(|d| d.stiffness).collect(),
            gear: model.drives().iter().map(|d| d.gear_ratio).collect(),
        });
        c
    }

    /// The controller of the centralised law ([`CoupledLoop`]).
    pub fn with_coupled(model: &Model, cl: &CoupledLoop<'_>) -> Self {
        let mut c = Self::new(model, &cl.motor);
        let n = c.n;
        let cols = cl.design.columns(n);
        c.coupled = Some(CoupledState {
            prev_error: vec![0.0; 2 * n],
            integral: vec![0.0; n],
            applied: vec![0.0; n],
            rng: StdRng::seed_from_u64(cl.link_sensor.seed),
            gain: DMatrix::zeros(n, cols),
            errors: DVector::zeros(4 * n),
        });
        c
    }

    /// A standard normal sample (Box–Muller).
    fn gaussian(&mut self) -> f64 {
        gaussian(&mut self.rng)
    }

    /// The motor encoder's reading of `q_m`.
    fn read_motor(&mut self, q_m: f64) -> f64 {
        let mut y = q_m;
        if self.noise > 0.0 {
            y += self.noise * self.gaussian();
        }
        if self.resolution > 0.0 {
            y = (y / self.resolution).round() * self.resolution;
        }
        y
    }

    /// The motor channel's PID of joint `i` at instant `j` (reference in `self.point`), with
    /// `link` the link channel's part added when there is one.
    fn pid(&mut self, lp: &MotorLoop<'_>, j: usize, i: usize, q_m: f64, link: f64) -> f64 {
        let y = self.read_motor(q_m);
        let e = self.point.value[i] - y;
        let de = if j == 0 {
            0.0
        } else {
            (e - self.prev_error[i]) / self.period
        };
        self.prev_error[i] = e;
        self.integral[i] += e * self.period;
        let g = lp.gains[i];
        let fb = g.kp * e + g.kd * de + g.ki * self.integral[i];
        if self.link.is_some() {
            fb + link
        } else {
            fb
        }
    }

    /// The centralised law's feedback at instant `j` into `out` (before the delay).
    fn coupled_feedback(
        &mut self,
        cl: &CoupledLoop<'_>,
        j: usize,
        q_m: &[f64],
        q: &[f64],
        out: &mut DVector<f64>,
    ) {
        let n = self.n;
        let mut state = self.coupled.take().expect("a coupled controller");
        cl.motor.reference.eval(j, 0.0, &mut self.point);
        for (i, &angle) in q_m.iter().enumerate().take(n) {
            let y = self.read_motor(angle);
            state.errors[i] = self.point.value[i] - y;
        }
        cl.link_reference.eval(j, 0.0, &mut self.point);
        let s = &cl.link_sensor;
        for (i, &angle) in q.iter().enumerate().take(n) {
            let mut y = angle;
            if s.noise > 0.0 {
                y += s.noise * gaussian(&mut state.rng);
            }
            if s.resolution > 0.0 {
                y = (y / s.resolution).round() * s.resolution;
            }
            state.errors[2 * n + i] = self.point.value[i] - y;
        }
        for (block, prev) in [(0, 0), (2 * n, n)] {
            for i in 0..n {
                let e = state.errors[block + i];
                state.errors[block + n + i] = if j == 0 {
                    0.0
                } else {
                    (e - state.prev_error[prev + i]) / self.period
                };
                state.prev_error[prev + i] = e;
            }
        }
        let lambda = cl.lambda[j.min(cl.lambda.len() - 1)];
        cl.design.gain_at(lambda, &mut state.gain);
        out.gemv(1.0, &state.gain.columns(0, 4 * n), &state.errors, 0.0);
        let delay = cl.design.delay();
        // the feedback torque applied over this interval (with a delay, the pending one as the
        // saturation lets it through: the state of the design is the torque that acts)
        cl.motor.feedforward.eval(j, 0.0, &mut self.point);
        let mut saturated = false;
        for i in 0..n {
            let (ff, lim) = (self.point.value[i], self.limit[i]);
            let wanted = ff + self.pending[i];
            saturated |= delay == 1 && wanted.abs() > lim;
            state.applied[i] = wanted.clamp(-lim, lim) - ff;
        }
        for (i, o) in out.iter_mut().enumerate() {
            if delay == 1 {
                for (c, p) in state.applied.iter().enumerate() {
                    *o -= state.gain[(i, 4 * n + c)] * p;
                }
            }
            if cl.design.integral() {
                // the integral up to the previous instant: I_k = T Σ_{i<k} e_q,i
                for (c, z) in state.integral.iter().enumerate() {
                    *o += state.gain[(i, 4 * n + delay * n + c)] * z;
                }
            }
        }
        if delay == 0 {
            saturated = (0..n).any(|i| (self.point.value[i] + out[i]).abs() > self.limit[i]);
        }
        // conditional integration: the integral holds while the torque is saturated (no
        // wind-up of a loop that is not the one designed)
        if cl.design.integral() && !saturated {
            for i in 0..n {
                state.integral[i] += self.period * state.errors[2 * n + i];
            }
        }
        self.coupled = Some(state);
    }

    /// The torque to hold over interval `j` from the motor angles `q_m` (and, with a link
    /// channel or the centralised law, the link angles `q`) at t_j, into `out`.
    pub fn command(
        &mut self,
        lp: &MotorLoop<'_>,
        channel: Channel<'_>,
        j: usize,
        q_m: &[f64],
        q: &[f64],
        out: &mut DVector<f64>,
    ) {
        if let Channel::Coupled(cl) = channel {
            self.coupled_feedback(cl, j, q_m, q, out);
        }
        if let (Channel::Link(fl), Some(state)) = (channel, &mut self.link) {
            // the link channel's feedback, kept in `out` until the motor channel adds to it
            fl.reference.eval(j, 0.0, &mut self.point);
            let s = &fl.sensor;
            for i in 0..self.n {
                let mut y = match fl.kind {
                    LinkSensor::Encoder => q[i],
                    LinkSensor::Torque => state.stiffness[i] * (q_m[i] / state.gear[i] - q[i]),
                };
                if s.noise > 0.0 {
                    y += s.noise * gaussian(&mut state.rng);
                }
                if s.resolution > 0.0 {
                    y = (y / s.resolution).round() * s.resolution;
                }
                let e = self.point.value[i] - y;
                let de = if j == 0 {
                    0.0
                } else {
                    (e - state.prev_error[i]) / self.period
                };
                state.prev_error[i] = e;
                let g = fl.gains[i];
                out[i] = g.kp * e + g.kd * de - g.k_pending * self.pending[i];
            }
        }
        let coupled = matches!(channel, Channel::Coupled(_));
        lp.reference.eval(j, 0.0, &mut self.point);
        for i in 0..self.n {
            let fb = if coupled {
                out[i]
            } else {
                self.pid(lp, j, i, q_m[i], out[i])
            };
            let s = &mut self.summary;
            s.peak_feedback[i] = s.peak_feedback[i].max(fb.abs());
            let applied_fb = if lp.delay == 0 {
                fb
            } else {
                std::mem::replace(&mut self.pending[i], fb)
            };
            out[i] = applied_fb;
        }
        lp.feedforward.eval(j, 0.0, &mut self.point);
        for i in 0..self.n {
            let u = self.point.value[i] + out[i];
            let s = &mut self.summary;
            s.peak_command[i] = s.peak_command[i].max(u.abs());
            let lim = self.limit[i];
            out[i] = if u.abs() > lim {
                s.saturated_time[i] += self.period;
                u.signum() * lim
            } else {
                u
            };
        }
    }
}

/// A standard normal sample (Box–Muller).
fn gaussian(rng: &mut StdRng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// What measures the link side of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LinkSensor {
    /// A link-side encoder: the link angle q, rad.
    Encoder,
    /// A joint-torque sensor: the spring torque τ = K (q_m/N − q) of the plant, N·m.
    Torque,
}

/// Resolution, noise and seed of a sensor, in its own unit (rad or N·m).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Sensor {
    /// Quantisation step; 0: none.
    pub resolution: f64,
    /// Standard deviation of the Gaussian noise.
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
}

/// Gains of the link channel of one joint: on the error of the link measurement (reference −
/// reading), on its sampled rate, and on the feedback torque still pending from the previous
/// instant (a loop with one sample of delay; 0 otherwise).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct LinkGains {
    /// On the error, N·m/rad (encoder) or N·m/N·m (torque sensor).
    pub kp: f64,
    /// On its rate (backward difference), N·m·s/rad or s.
    pub kd: f64,
    /// On the pending feedback torque, dimensionless (subtracted).
    pub k_pending: f64,
}

/// The link channel of a [`FeedbackLoop`].
#[derive(Clone, Copy)]
pub struct LinkFeedback<'a> {
    /// The reference of the measurement at the control instants: q_d(t_j) (encoder, rad) or
    /// the spring torque of the plan (torque sensor, N·m).
    pub reference: &'a dyn Signal,
    /// What is measured.
    pub kind: LinkSensor,
    /// The sensor's resolution and noise.
    pub sensor: Sensor,
    /// Gains per joint.
    pub gains: &'a [LinkGains],
}

/// A loop per joint on the motor angle and on a link-side measurement (link angle or joint
/// torque), with the plan's τ_m as feedforward: the motor channel is a [`MotorLoop`] (its
/// integral gain unused by the designs), the link channel adds
/// k_p e + k_d ė − k_pending u_pending to the feedback before the delay and saturation.
#[derive(Clone, Copy)]
pub struct FeedbackLoop<'a> {
    /// The motor channel, reference, feedforward, delay and encoder.
    pub motor: MotorLoop<'a>,
    /// The link channel.
    pub link: LinkFeedback<'a>,
}

impl FeedbackLoop<'_> {
    pub(crate) fn validate(&self, n: usize) -> Result<(), SimError> {
        self.motor.validate_with(n, true)?;
        let l = &self.link;
        if l.gains.len() != n {
            return Err(SimError::Length {
                what: "link gains".into(),
                len: l.gains.len(),
                expected: n,
            });
        }
        for (i, g) in l.gains.iter().enumerate() {
            for (name, v) in [("k_p", g.kp), ("k_d", g.kd), ("k_pending", g.k_pending)] {
                if !v.is_finite() {
                    return Err(SimError::Invalid {
                        item: format!("link {name} of joint {}", i + 1),
                        value: v,
                        expected: "finite".into(),
                    });
                }
            }
        }
        validate_link_channel(
            l.reference,
            self.motor.reference.period(),
            [l.sensor.resolution, l.sensor.noise],
            n,
        )
    }
}

/// The checks every link channel shares: its reference has one channel per joint and the
/// motor reference's period, and its sensor's resolution and noise are finite and ≥ 0.
fn validate_link_channel(
    reference: &dyn Signal,
    motor_period: f64,
    [resolution, noise]: [f64; 2],
    n: usize,
) -> Result<(), SimError> {
    if reference.channels() != n {
        return Err(SimError::Length {
            what: "link reference channels".into(),
            len: reference.channels(),
            expected: n,
        });
    }
    if (reference.period() - motor_period).abs() > 1e-12 * motor_period {
        return Err(SimError::Invalid {
            item: "link reference period (s)".into(),
            value: reference.period(),
            expected: format!("the motor reference's, {motor_period} s"),
        });
    }
    for (name, v) in [
        ("link sensor resolution", resolution),
        ("link sensor noise", noise),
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

/// Default link-angle tolerance ε of the LQR weights of [`super::design`], rad.
pub const DEFAULT_TOLERANCE: f64 = 1e-3;

/// Default time scale T_i of the integral of the link error, s.
pub const DEFAULT_INTEGRAL_TIME: f64 = 0.05;

/// How the link-aware feedback is set up, as a user gives it (the motor encoder and the delay
/// are those of [`LoopSettings`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct FeedbackSettings {
    /// Link-angle tolerance ε of the design's weights, rad
    /// ([`DEFAULT_TOLERANCE`] when None).
    pub tolerance: Option<f64>,
    /// The link sensor: resolution and noise in rad (link encoder) or N·m (torque sensor).
    pub link_sensor: Sensor,
    /// The time scale of the integral of the link error of the centralised design, s
    /// ([`DEFAULT_INTEGRAL_TIME`] when None).
    pub integral_time: Option<f64>,
}

impl FeedbackSettings {
    /// The tolerance ε, rad.
    pub fn tolerance(&self) -> f64 {
        self.tolerance.unwrap_or(DEFAULT_TOLERANCE)
    }

    /// The integral time T_i of the centralised design, s.
    pub fn integral_time(&self) -> f64 {
        self.integral_time.unwrap_or(DEFAULT_INTEGRAL_TIME)
    }
}

/// How the loop is set up, as a user gives it: gains from a bandwidth unless given, the encoder
/// and the delay.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct LoopSettings {
    /// Closed-loop bandwidth, Hz ([`DEFAULT_BANDWIDTH`] when None and no gain is given).
    pub bandwidth: Option<f64>,
    /// k_p for every joint, N·m/rad (overrides the bandwidth's).
    pub kp: Option<f64>,
    /// k_d for every joint, N·m·s/rad (overrides the bandwidth's).
    pub kd: Option<f64>,
    /// k_i for every joint, N·m/(rad·s) (0 when None).
    pub ki: Option<f64>,
    /// The encoder.
    pub encoder: Encoder,
    /// Computation delay, samples (1 when None).
    pub delay: Option<usize>,
}

impl LoopSettings {
    /// The gains per joint: from the bandwidth, with the given gains replacing its values.
    ///
    /// Errors: those of [`Gains::from_bandwidth`]; a given gain that is not finite and ≥ 0.
    pub fn gains(&self, model: &Model) -> Result<Vec<Gains>, SimError> {
        let mut gains = Gains::from_bandwidth(model, self.bandwidth.unwrap_or(DEFAULT_BANDWIDTH))?;
        for (name, v) in [("k_p", self.kp), ("k_d", self.kd), ("k_i", self.ki)] {
            if let Some(v) = v {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(SimError::Invalid {
                        item: format!("loop gain {name}"),
                        value: v,
                        expected: "finite and ≥ 0".into(),
                    });
                }
            }
        }
        for g in &mut gains {
            g.kp = self.kp.unwrap_or(g.kp);
            g.kd = self.kd.unwrap_or(g.kd);
            g.ki = self.ki.unwrap_or(0.0);
        }
        Ok(gains)
    }

    /// The computation delay, samples.
    pub fn delay(&self) -> usize {
        self.delay.unwrap_or(1)
    }
}

/// The gains of a centralised law along the path, as the controller reads them
/// ([`super::coupled::CoupledDesign`] is the one the project designs).
pub trait GainSchedule: Sync {
    /// Columns of the gain matrix for n joints.
    fn columns(&self, n: usize) -> usize;
    /// The gain at the path parameter λ into `out` (n × columns).
    fn gain_at(&self, lambda: f64, out: &mut DMatrix<f64>);
    /// Samples of computation delay the gains were designed for.
    fn delay(&self) -> usize;
    /// Whether the law integrates the link error.
    fn integral(&self) -> bool;
    /// Errors when the schedule does not fit n joints.
    fn validate(&self, n: usize) -> Result<(), SimError>;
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
    pub design: &'a dyn GainSchedule,
    /// λ at the control instants (the last one held after them).
    pub lambda: &'a [f64],
}

impl CoupledLoop<'_> {
    pub(crate) fn validate(&self, n: usize) -> Result<(), SimError> {
        self.motor.validate(n)?;
        self.design.validate(n)?;
        if self.design.delay() != self.motor.delay {
            return Err(SimError::Invalid {
                item: "computation delay of the coupled gains (samples)".into(),
                value: self.design.delay() as f64,
                expected: format!("the loop's, {}", self.motor.delay),
            });
        }
        if self.lambda.is_empty() || !self.lambda.iter().all(|l| l.is_finite()) {
            return Err(SimError::Invalid {
                item: "path parameter λ of the control instants".into(),
                value: self.lambda.first().copied().unwrap_or(f64::NAN),
                expected: "at least one, all finite".into(),
            });
        }
        validate_link_channel(
            self.link_reference,
            self.motor.reference.period(),
            [self.link_sensor.resolution, self.link_sensor.noise],
            n,
        )
    }
}
