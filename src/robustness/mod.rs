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
//! # Trials
//!
//! Trial k draws from an RNG seeded with a mix of (seed, k) (`StdRng`, portable), so that its
//! draw does not depend on which thread runs it or in which order: the outcome is a function of
//! the seed. Each trial builds the perturbed [`Model`] and simulates every command of the case
//! (the same draw for all), by default in the position drive (perfect motor control of the
//! command's q_m) or through the motor loop ([`crate::sim::MotorLoop`], gains from the planning
//! model, the encoder noise of trial k seeded from (seed, k) as well). Per command it keeps:
//! the tracking error, max |q − q_d| over the joints and the control instants of the motion;
//! the residual vibration, the largest half swing of a joint after T_f; the peak motor torque over
//! the joints; for a free base the base attitude drift, the rotation between the base attitude
//! at the end of the run and that of the unperturbed plant under the same command. (In the
//! position drive the peak torque is the one eq. 6 needs for the held command, whose jumps carry
//! no rate: essentially τ/N; through the loop it is the torque applied.)
//!
//! The sensitivity table perturbs one parameter at a time to bias ± spread (every joint or axis
//! alike), all others exact, and sorts the parameters by the first command's worst tracking.
//!
//! # Measured on the case study
//!
//! `scenarios/uncertainty/case_study.toml` (K and b_m 10 % normal, payload mass 10 % uniform,
//! payload COM 1 cm, base inertia 5 %, mount attitude 5 mrad), 1,000 trials, seed 1, free base,
//! position drive, 28 s motion + 10 s settling:
//!
//! | command | tracking p50 / p95 (rad) | residual p50 / p95 (rad) | base drift p95 (rad) |
//! |---|---|---|---|
//! | feedforward | 2.4e-2 / 5.2e-2 (nominal 2.1e-10) | 1.8e-2 / 4.8e-2 | 1.5e-2 |
//! | naive | 1.07e-1 / 1.21e-1 | 4.7e-2 / 5.5e-2 | 3.1e-2 |
//! | fixed-base | 1.44e-1 / 1.88e-1 | 7.2e-2 / 1.14e-1 | 3.7e-2 |
//!
//! One at a time, the feedforward's tracking error is 1.0e-2 rad for K ∓ 10 %, 5.0e-3 for the
//! payload mass ∓ 10 %, 1.8e-3 for the base inertia ∓ 5 %, 7.5e-4 for the payload COM ∓ 1 cm,
//! 2.6e-4 for the mount ∓ 5 mrad, and b_m does not act in the position drive: the stiffness is
//! what an inverted command needs to know best. Cost: 1,000 trials of the three commands
//! (3 × 38 s simulated each at the default step) with the sensitivity table in 5 min 19 s on two
//! idle cores, 597 s of CPU, about 0.6 s of one core per trial (`flextraj robustness --trials
//! 1000`; 24 trials in `benches/robustness.rs`).

use crate::plan::Plan;
use crate::scenario::BaseMode;
use crate::sim::{
    Command, Encoder, Gains, Hold, LoopSettings, MotorLoop, Run, Sampled, Settings, Signal,
    SimError, Simulator, State, Status, Substeps,
};
use flextraj_dynamics::{Inertia, Model, Transform};
use nalgebra::{DMatrix, DVector, Rotation3, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use std::path::Path;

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

/// An uncertain parameter of the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Parameter {
    /// Joint stiffness K, relative, per joint.
    Stiffness,
    /// Motor damping b_m, relative, per joint.
    MotorDamping,
    /// Motor inertia I_m, relative, per joint.
    MotorInertia,
    /// Gear ratio N, relative, per joint.
    GearRatio,
    /// Link damping b_l, absolute (N·m·s/rad), per joint.
    LinkDamping,
    /// Payload mass, relative.
    PayloadMass,
    /// Payload COM position, absolute (m), per axis.
    PayloadCom,
    /// Payload rotational inertia, relative.
    PayloadInertia,
    /// Base mass, relative.
    BaseMass,
    /// Base rotational inertia, relative.
    BaseInertia,
    /// Mount attitude of the arm's root in the base, absolute rotation vector (rad).
    MountAngle,
    /// Mount position of the arm's root in the base, absolute (m), per axis.
    MountPosition,
}

impl Parameter {
    /// Every parameter, in the order of the tables.
    pub const ALL: [Parameter; 12] = [
        Parameter::Stiffness,
        Parameter::MotorDamping,
        Parameter::MotorInertia,
        Parameter::GearRatio,
        Parameter::LinkDamping,
        Parameter::PayloadMass,
        Parameter::PayloadCom,
        Parameter::PayloadInertia,
        Parameter::BaseMass,
        Parameter::BaseInertia,
        Parameter::MountAngle,
        Parameter::MountPosition,
    ];

    /// The name in the uncertainty file.
    pub fn name(self) -> &'static str {
        match self {
            Parameter::Stiffness => "stiffness",
            Parameter::MotorDamping => "motor_damping",
            Parameter::MotorInertia => "motor_inertia",
            Parameter::GearRatio => "gear_ratio",
            Parameter::LinkDamping => "link_damping",
            Parameter::PayloadMass => "payload_mass",
            Parameter::PayloadCom => "payload_com",
            Parameter::PayloadInertia => "payload_inertia",
            Parameter::BaseMass => "base_mass",
            Parameter::BaseInertia => "base_inertia",
            Parameter::MountAngle => "mount_angle",
            Parameter::MountPosition => "mount_position",
        }
    }

    fn from_name(name: &str) -> Option<Parameter> {
        Parameter::ALL.into_iter().find(|p| p.name() == name)
    }

    /// How many values one draw has for a model of `n` joints.
    fn width(self, n: usize) -> usize {
        match self {
            Parameter::Stiffness
            | Parameter::MotorDamping
            | Parameter::MotorInertia
            | Parameter::GearRatio
            | Parameter::LinkDamping => n,
            Parameter::PayloadCom | Parameter::MountAngle | Parameter::MountPosition => 3,
            _ => 1,
        }
    }
}

/// The distribution of a parameter's error δ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// Gaussian, standard deviation = spread.
    Normal,
    /// Uniform on [−spread, spread].
    Uniform,
}

/// How one parameter is uncertain.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Spread {
    /// The parameter.
    pub parameter: Parameter,
    /// Its distribution.
    pub distribution: Distribution,
    /// Standard deviation (normal) or half-width (uniform), ≥ 0.
    pub spread: f64,
    /// Added to every draw.
    pub bias: f64,
}

/// The uncertain parameters (those not listed are exact).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Uncertainty {
    /// One entry per uncertain parameter, in file order.
    pub parameters: Vec<Spread>,
}

impl Uncertainty {
    /// Reads an uncertainty file (see the [module docs](self)).
    pub fn read(path: &Path) -> Result<Uncertainty, RobustnessError> {
        let text = std::fs::read_to_string(path).map_err(|e| RobustnessError::Uncertainty {
            file: path.display().to_string(),
            message: format!("cannot be read: {e}"),
        })?;
        Self::parse(&path.display().to_string(), &text)
    }

    /// Parses the text of an uncertainty file; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Uncertainty, RobustnessError> {
        let fail = |message: String| RobustnessError::Uncertainty {
            file: file.to_string(),
            message,
        };
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| fail(format!("not valid TOML: {e}")))?;
        let valid = || {
            Parameter::ALL
                .iter()
                .map(|p| p.name())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut parameters = Vec::new();
        for (name, value) in &table {
            let parameter = Parameter::from_name(name).ok_or_else(|| {
                fail(format!(
                    "unknown parameter '{name}', expected one of {}",
                    valid()
                ))
            })?;
            let entry = value.as_table().ok_or_else(|| {
                fail(format!(
                    "[{name}] must be a table with distribution and spread"
                ))
            })?;
            for key in entry.keys() {
                if !["distribution", "spread", "bias"].contains(&key.as_str()) {
                    return Err(fail(format!(
                        "[{name}]: unknown key '{key}', expected distribution, spread, bias"
                    )));
                }
            }
            let number = |key: &str, default: Option<f64>| -> Result<f64, RobustnessError> {
                match entry.get(key) {
                    None => default.ok_or_else(|| fail(format!("[{name}]: missing '{key}'"))),
                    Some(v) => v
                        .as_float()
                        .or_else(|| v.as_integer().map(|i| i as f64))
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| {
                            fail(format!("[{name}].{key} = {v}, expected a finite number"))
                        }),
                }
            };
            let spread = number("spread", None)?;
            if spread < 0.0 {
                return Err(fail(format!("[{name}].spread = {spread}, expected ≥ 0")));
            }
            let bias = number("bias", Some(0.0))?;
            let distribution = match entry.get("distribution").map(|v| v.as_str()) {
                None => Distribution::Normal,
                Some(Some("normal")) => Distribution::Normal,
                Some(Some("uniform")) => Distribution::Uniform,
                Some(other) => {
                    return Err(fail(format!(
                        "[{name}].distribution = {}, expected \"normal\" or \"uniform\"",
                        other.map_or_else(
                            || entry["distribution"].to_string(),
                            |s| format!("\"{s}\"")
                        )
                    )))
                }
            };
            parameters.push(Spread {
                parameter,
                distribution,
                spread,
                bias,
            });
        }
        Ok(Uncertainty { parameters })
    }

    /// One draw for a model of `n` joints.
    pub fn draw(&self, rng: &mut StdRng, n: usize) -> Draw {
        Draw {
            values: self
                .parameters
                .iter()
                .map(|s| {
                    let v = (0..s.parameter.width(n))
                        .map(|_| {
                            let unit = match s.distribution {
                                Distribution::Normal => gaussian(rng),
                                Distribution::Uniform => rng.random_range(-1.0..=1.0),
                            };
                            s.bias + s.spread * unit
                        })
                        .collect();
                    (s.parameter, v)
                })
                .collect(),
        }
    }
}

/// A standard normal sample (Box–Muller).
fn gaussian(rng: &mut StdRng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// The RNG of trial `trial` for `seed`: independent of threads and order.
pub fn trial_rng(seed: u64, trial: usize) -> StdRng {
    let mix = |mut z: u64| {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    StdRng::seed_from_u64(mix(seed ^ mix(trial as u64)))
}

/// The seed of the encoder noise of trial `trial` (the loop execution): the same for every
/// command of the trial; `usize::MAX` for the nominal and sensitivity runs.
fn noise_seed(seed: u64, trial: usize) -> u64 {
    trial_rng(seed ^ 0x006E_6F69_7365, trial).random()
}

/// The errors δ of one trial, per parameter.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Draw {
    /// (parameter, δ per joint or axis).
    pub values: Vec<(Parameter, Vec<f64>)>,
}

/// The plant of `model` with the errors of `draw` (see the [module docs](self)).
///
/// Errors: a payload parameter on a model without payload, a perturbed value the model rejects
/// (e.g. a non-positive stiffness).
pub fn perturb(model: &Model, draw: &Draw) -> Result<Model, String> {
    let mut spec = model.clone().into_spec();
    for (p, v) in &draw.values {
        let scale = |x: f64, d: f64| x * (1.0 + d);
        match p {
            Parameter::Stiffness => spec
                .drives
                .iter_mut()
                .zip(v)
                .for_each(|(d, &e)| d.stiffness = scale(d.stiffness, e)),
            Parameter::MotorDamping => spec
                .drives
                .iter_mut()
                .zip(v)
                .for_each(|(d, &e)| d.motor_damping = scale(d.motor_damping, e)),
            Parameter::MotorInertia => spec
                .drives
                .iter_mut()
                .zip(v)
                .for_each(|(d, &e)| d.motor_inertia = scale(d.motor_inertia, e)),
            Parameter::GearRatio => spec
                .drives
                .iter_mut()
                .zip(v)
                .for_each(|(d, &e)| d.gear_ratio = scale(d.gear_ratio, e)),
            Parameter::LinkDamping => spec
                .drives
                .iter_mut()
                .zip(v)
                .for_each(|(d, &e)| d.link_damping = (d.link_damping + e).max(0.0)),
            Parameter::PayloadMass | Parameter::PayloadCom | Parameter::PayloadInertia => {
                let payload = spec
                    .payload
                    .as_mut()
                    .ok_or_else(|| format!("{}: the model has no payload", p.name()))?;
                match p {
                    Parameter::PayloadMass => payload.mass = scale(payload.mass, v[0]),
                    Parameter::PayloadInertia => {
                        payload.inertia_com *= 1.0 + v[0];
                    }
                    _ => {
                        let r = Rotation3::from_matrix_unchecked(*payload.pose.rotation());
                        let t = payload.pose.translation() + Vector3::new(v[0], v[1], v[2]);
                        payload.pose = Transform::new(r, t);
                    }
                }
            }
            Parameter::BaseMass | Parameter::BaseInertia => {
                let i = spec.base.inertia;
                let (mut mass, mut rot) = (i.mass(), i.inertia_com());
                if *p == Parameter::BaseMass {
                    mass = scale(mass, v[0]);
                } else {
                    rot *= 1.0 + v[0];
                }
                spec.base.inertia = Inertia::from_com(mass, i.com(), rot);
            }
            Parameter::MountAngle | Parameter::MountPosition => {
                let x = spec.base.root_pose;
                let mut r = Rotation3::from_matrix_unchecked(*x.rotation());
                let mut t = *x.translation();
                let d = Vector3::new(v[0], v[1], v[2]);
                if *p == Parameter::MountAngle {
                    r = Rotation3::new(d) * r;
                } else {
                    t += d;
                }
                spec.base.root_pose = Transform::new(r, t);
            }
        }
    }
    Model::new(spec).map_err(|e| e.to_string())
}

/// How the commands are executed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Execution {
    /// The motor angles follow the command exactly (position drive).
    Position,
    /// Through the motor loop, with these settings; gains from the planning model.
    Loop(LoopSettings),
}

/// One command of the comparison.
pub struct CaseCommand {
    /// Its name in the tables ("feedforward", "naive", "fixed-base").
    pub name: String,
    /// Motor angle command q_m (position drive), motor side.
    pub q_m: Sampled,
    /// Motor angle reference at the control instants (loop).
    pub reference: Sampled,
    /// Feedforward motor torque held per interval (loop); zero for a command without one.
    pub feedforward: Sampled,
    /// Initial motor angles, motor side, rad.
    pub q_m0: DVector<f64>,
}

/// What is compared: the planning model, the commands, the desired motion and the run settings.
pub struct Case {
    /// The planning model (the nominal plant).
    pub model: Model,
    /// Base mode of the runs.
    pub base: BaseMode,
    /// The commands, all run on every draw.
    pub commands: Vec<CaseCommand>,
    /// Desired link angles at the control instants (joints × samples), rad; held after the last.
    pub desired: DMatrix<f64>,
    /// Initial link angles, rad.
    pub q0: DVector<f64>,
    /// T_f, s.
    pub motion_end: f64,
    /// Time simulated after T_f, s.
    pub settle: f64,
    /// Position drive or loop.
    pub execution: Execution,
}

/// The figures of one run of one command.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct TrialMetrics {
    /// max |q − q_d| during the motion, rad.
    pub tracking: f64,
    /// Largest half swing of a joint after T_f, rad.
    pub residual: f64,
    /// Peak |τ_m| over the joints, N·m.
    pub peak_torque: f64,
    /// Base attitude at the end relative to the unperturbed run's, rad (free base; else 0).
    pub base_drift: f64,
}

/// Percentiles of one figure over the trials.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Percentiles {
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest.
    pub max: f64,
    /// Mean.
    pub mean: f64,
}

impl Percentiles {
    /// Of `values` (linear interpolation between order statistics).
    pub fn of(values: &[f64]) -> Percentiles {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let at = |p: f64| {
            if v.is_empty() {
                return f64::NAN;
            }
            let x = p * (v.len() - 1) as f64;
            let (i, f) = (x.floor() as usize, x - x.floor());
            v[i] + (v[(i + 1).min(v.len() - 1)] - v[i]) * f
        };
        Percentiles {
            p5: at(0.05),
            p50: at(0.5),
            p95: at(0.95),
            max: v.last().copied().unwrap_or(f64::NAN),
            mean: v.iter().sum::<f64>() / v.len().max(1) as f64,
        }
    }
}

/// The distributions of one command's figures.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CommandOutcome {
    /// The command.
    pub name: String,
    /// Its figures on the unperturbed plant.
    pub nominal: TrialMetrics,
    /// Tracking error during the motion, rad.
    pub tracking: Percentiles,
    /// Residual vibration, rad.
    pub residual: Percentiles,
    /// Peak motor torque, N·m.
    pub peak_torque: Percentiles,
    /// Base attitude drift, rad.
    pub base_drift: Percentiles,
    /// Trials whose run diverged (their figures are left out).
    pub diverged: usize,
}

/// One row of the one-at-a-time sensitivity table: a parameter at bias ± spread (every joint
/// or axis alike), all others exact.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SensitivityRow {
    /// The parameter.
    pub parameter: Parameter,
    /// The error applied, δ = bias ± spread.
    pub delta: [f64; 2],
    /// Per command (same order as the outcome's): the figures at −spread and +spread.
    pub metrics: Vec<[TrialMetrics; 2]>,
}

/// The outcome of [`robustness`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RobustnessOutcome {
    /// Number of trials.
    pub trials: usize,
    /// Seed.
    pub seed: u64,
    /// Base mode.
    pub base: BaseMode,
    /// How the commands were executed.
    pub execution: Execution,
    /// The uncertainty.
    pub uncertainty: Uncertainty,
    /// Per command.
    pub commands: Vec<CommandOutcome>,
    /// One-at-a-time sensitivity, sorted by the feedforward (first) command's largest tracking
    /// error, worst first.
    pub sensitivity: Vec<SensitivityRow>,
    /// Per trial and command, the figures (trials × commands).
    #[serde(skip)]
    pub per_trial: Vec<Vec<TrialMetrics>>,
    /// Error envelope: times (s) and per command the median and 95th percentile over the trials
    /// of max_i |q_i − q_d,i| at those times.
    #[serde(skip)]
    pub envelope: Envelope,
    /// Wall time, s.
    pub wall_time_s: f64,
}

/// Error envelopes over time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Envelope {
    /// Times, s.
    pub t: Vec<f64>,
    /// Per command: (median, 95th percentile) per time, rad.
    pub bands: Vec<(Vec<f64>, Vec<f64>)>,
}

/// How [`Case::from_plans`] runs the commands.
#[derive(Clone, Copy, Debug)]
pub struct CaseOptions {
    /// Base mode of the runs; the plan's when `None`.
    pub base: Option<BaseMode>,
    /// Time simulated after T_f, s.
    pub settle: f64,
    /// Position drive or loop.
    pub execution: Execution,
}

impl Default for CaseOptions {
    fn default() -> Self {
        CaseOptions {
            base: None,
            settle: 10.0,
            execution: Execution::Position,
        }
    }
}

impl CaseCommand {
    /// A plan's own command: its q_m (zero-order held), motor angle reference and feedforward
    /// torque, starting at its first q_m.
    pub fn of_plan(name: &str, plan: &Plan) -> Result<CaseCommand, SimError> {
        Ok(CaseCommand {
            name: name.into(),
            q_m: plan.motor_position_command(Hold::Zoh)?,
            reference: plan.motor_angle_reference()?,
            feedforward: plan.motor_torque_command(Hold::Zoh)?,
            q_m0: DVector::from_column_slice(&plan.q_m[..plan.n]),
        })
    }

    /// The naive command of a plan, q_m = N q_d, without feedforward torque, starting at
    /// N q_d(0).
    pub fn naive(plan: &Plan, gear: &[f64]) -> Result<CaseCommand, SimError> {
        let naive = plan.naive_command(gear, Hold::Zoh)?;
        let zero = Sampled::new(
            "no feedforward",
            plan.period(),
            DMatrix::zeros(plan.n, 1),
            Hold::Zoh,
        )?;
        let q_m0 = DVector::from_iterator(
            plan.n,
            plan.q[..plan.n].iter().zip(gear).map(|(q, n)| q * n),
        );
        Ok(CaseCommand {
            name: "naive".into(),
            q_m: naive.clone(),
            reference: naive,
            feedforward: zero,
            q_m0,
        })
    }
}

impl Case {
    /// The comparison of `flextraj robustness`: the feedforward of `plan` (read from
    /// `plan_dir`), its naive command and, given `fixed_base` (a plan of the same motion made
    /// for a fixed base, and its folder), that plan's command as the base-unaware one, all on
    /// `model`.
    ///
    /// Errors: a plan with another number of joints than the model, a fixed-base plan that is
    /// not one or not of the same motion (each naming the folder).
    pub fn from_plans(
        model: Model,
        plan: &Plan,
        plan_dir: &Path,
        fixed_base: Option<(&Plan, &Path)>,
        options: CaseOptions,
    ) -> Result<Case, SimError> {
        let n = model.dof();
        if plan.n != n {
            return Err(SimError::PlanMismatch {
                dir: plan_dir.to_path_buf(),
                message: format!("{} joints, but the model has {n}", plan.n),
            });
        }
        let gear: Vec<f64> = model.drives().iter().map(|d| d.gear_ratio).collect();
        let mut commands = vec![
            CaseCommand::of_plan("feedforward", plan)?,
            CaseCommand::naive(plan, &gear)?,
        ];
        if let Some((fixed, dir)) = fixed_base {
            if fixed.base_mode != BaseMode::Fixed || fixed.q.len() != plan.q.len() {
                return Err(SimError::PlanMismatch {
                    dir: dir.to_path_buf(),
                    message:
                        "--fixed-base-plan expects a plan of the same motion made with --base fixed"
                            .into(),
                });
            }
            commands.push(CaseCommand::of_plan("fixed-base", fixed)?);
        }
        Ok(Case {
            model,
            base: options.base.unwrap_or(plan.base_mode),
            commands,
            desired: plan.matrix(&plan.q),
            q0: DVector::from_column_slice(&plan.q[..n]),
            motion_end: plan.duration,
            settle: options.settle,
            execution: options.execution,
        })
    }
}

/// `trials.csv`: one row per trial and command (trial, command index, tracking, residual,
/// peak torque, base drift), the command indices named in a comment line.
pub fn trials_csv(outcome: &RobustnessOutcome) -> String {
    let header: Vec<String> = [
        "trial",
        "command",
        "tracking",
        "residual",
        "peak_torque",
        "base_drift",
    ]
    .map(String::from)
    .to_vec();
    let rows = outcome.per_trial.iter().enumerate().flat_map(|(k, r)| {
        r.iter().enumerate().map(move |(ci, m)| {
            vec![
                k as f64,
                ci as f64,
                m.tracking,
                m.residual,
                m.peak_torque,
                m.base_drift,
            ]
        })
    });
    let names: Vec<String> = outcome
        .commands
        .iter()
        .enumerate()
        .map(|(i, c)| format!("{i} = {}", c.name))
        .collect();
    let mut csv = format!("# command index: {}\n", names.join(", "));
    csv.push_str(&crate::io::csv_text(&header, rows));
    csv
}

/// Control instants per point of the error envelope.
const ENVELOPE_STRIDE: usize = 40;

struct TrialResult {
    metrics: Vec<Option<TrialMetrics>>,
    envelope: Vec<Vec<f64>>,
}

impl Case {
    fn settings(&self) -> Settings {
        Settings {
            base: self.base,
            motion_end: self.motion_end,
            settle: self.settle,
            substeps: Substeps::default(),
        }
    }

    /// Runs command `c` on `plant`, the encoder noise (loop) seeded with `noise_seed`.
    fn simulate(
        &self,
        plant: &Model,
        gains: &[Gains],
        c: &CaseCommand,
        noise_seed: u64,
    ) -> Result<Run, SimError> {
        let mut sim = Simulator::new(plant);
        let initial = State::at_rest(self.q0.clone(), c.q_m0.clone());
        let settings = self.settings();
        match self.execution {
            Execution::Position => sim.run(
                Command::MotorPosition(&c.q_m),
                &initial,
                &settings,
                &mut |_| {},
            ),
            Execution::Loop(ls) => {
                let lp = MotorLoop {
                    reference: &c.reference,
                    feedforward: &c.feedforward,
                    gains,
                    encoder: Encoder {
                        seed: noise_seed,
                        ..ls.encoder
                    },
                    delay: ls.delay(),
                };
                sim.run(Command::MotorLoop(&lp), &initial, &settings, &mut |_| {})
            }
        }
    }

    /// The figures of a run, and the envelope samples.
    fn figures(
        &self,
        run: &Run,
        nominal_attitude: Option<&nalgebra::UnitQuaternion<f64>>,
    ) -> (TrialMetrics, Vec<f64>) {
        let rec = &run.record;
        let last = self.desired.ncols() - 1;
        let mut m = TrialMetrics::default();
        let n = rec.q.nrows();
        let mut lo = vec![f64::INFINITY; n];
        let mut hi = vec![f64::NEG_INFINITY; n];
        let mut envelope = Vec::with_capacity(rec.len() / ENVELOPE_STRIDE + 1);
        for j in 0..rec.len() {
            let d = self.desired.column(j.min(last));
            let q = rec.q.column(j);
            let e = (q - d).abs().max();
            if rec.t[j] <= self.motion_end {
                m.tracking = m.tracking.max(e);
            } else {
                for i in 0..n {
                    lo[i] = lo[i].min(q[i]);
                    hi[i] = hi[i].max(q[i]);
                }
            }
            if j % ENVELOPE_STRIDE == 0 {
                envelope.push(e);
            }
        }
        m.residual = (0..n)
            .filter(|&i| hi[i] >= lo[i])
            .map(|i| 0.5 * (hi[i] - lo[i]))
            .fold(0.0, f64::max);
        m.peak_torque = run.peak_motor_torque.iter().cloned().fold(0.0, f64::max);
        if let (Some(g), Some(nominal)) = (rec.base_pose.last(), nominal_attitude) {
            m.base_drift = nominal.rotation_to(&g.attitude).angle();
        }
        (m, envelope)
    }
}

/// Seeded Monte Carlo of `case` over `uncertainty`, `trials` trials in parallel, then the
/// one-at-a-time sensitivity; `progress` is called once per finished run of the trials (from
/// any thread).
///
/// Errors: zero trials, a case without commands, an invalid perturbed model (naming the trial
/// and why), the simulator's input errors.
pub fn robustness(
    case: &Case,
    uncertainty: &Uncertainty,
    trials: usize,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> Result<RobustnessOutcome, RobustnessError> {
    analyse(case, uncertainty, trials, seed, progress, true)
}

/// [`robustness`] without the sensitivity table (left empty): the Monte Carlo alone.
pub fn monte_carlo(
    case: &Case,
    uncertainty: &Uncertainty,
    trials: usize,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> Result<RobustnessOutcome, RobustnessError> {
    analyse(case, uncertainty, trials, seed, progress, false)
}

fn analyse(
    case: &Case,
    uncertainty: &Uncertainty,
    trials: usize,
    seed: u64,
    progress: &(dyn Fn() + Sync),
    with_sensitivity: bool,
) -> Result<RobustnessOutcome, RobustnessError> {
    let started = std::time::Instant::now();
    if trials == 0 {
        return Err(RobustnessError::Invalid {
            item: "trials".into(),
            value: "0".into(),
            expected: "≥ 1".into(),
        });
    }
    if case.commands.is_empty() {
        return Err(RobustnessError::Invalid {
            item: "commands".into(),
            value: "none".into(),
            expected: "at least one".into(),
        });
    }
    let n = case.model.dof();
    let gains = match case.execution {
        Execution::Loop(ls) => ls.gains(&case.model)?,
        Execution::Position => Vec::new(),
    };
    // the unperturbed plant: nominal figures and reference attitudes
    let mut nominal = Vec::new();
    let mut attitudes = Vec::new();
    for c in &case.commands {
        let run = case.simulate(&case.model, &gains, c, noise_seed(seed, usize::MAX))?;
        let attitude = run.record.base_pose.last().map(|g| g.attitude);
        let (m, _) = case.figures(&run, attitude.as_ref());
        nominal.push(m);
        attitudes.push(attitude);
    }
    let one = |plant: &Model, noise: u64| -> Result<TrialResult, RobustnessError> {
        let mut metrics = Vec::new();
        let mut envelope = Vec::new();
        for (c, attitude) in case.commands.iter().zip(&attitudes) {
            let run = case.simulate(plant, &gains, c, noise)?;
            if run.status == Status::Completed {
                let (m, e) = case.figures(&run, attitude.as_ref());
                metrics.push(Some(m));
                envelope.push(e);
            } else {
                metrics.push(None);
                envelope.push(Vec::new());
            }
        }
        Ok(TrialResult { metrics, envelope })
    };
    let results: Vec<TrialResult> = (0..trials)
        .into_par_iter()
        .map(|k| {
            let draw = uncertainty.draw(&mut trial_rng(seed, k), n);
            let plant = perturb(&case.model, &draw).map_err(|message| RobustnessError::Model {
                trial: k.to_string(),
                message,
            })?;
            let r = one(&plant, noise_seed(seed, k));
            progress();
            r
        })
        .collect::<Result<_, _>>()?;

    let commands = case
        .commands
        .iter()
        .enumerate()
        .map(|(ci, c)| {
            let got: Vec<TrialMetrics> = results.iter().filter_map(|r| r.metrics[ci]).collect();
            let pick = |f: fn(&TrialMetrics) -> f64| {
                Percentiles::of(&got.iter().map(f).collect::<Vec<_>>())
            };
            CommandOutcome {
                name: c.name.clone(),
                nominal: nominal[ci],
                tracking: pick(|m| m.tracking),
                residual: pick(|m| m.residual),
                peak_torque: pick(|m| m.peak_torque),
                base_drift: pick(|m| m.base_drift),
                diverged: trials - got.len(),
            }
        })
        .collect();

    // error envelopes
    let len = results
        .iter()
        .flat_map(|r| r.envelope.iter().map(Vec::len))
        .max()
        .unwrap_or(0);
    let period = case.commands[0].q_m.period();
    let mut envelope = Envelope {
        t: (0..len)
            .map(|k| (k * ENVELOPE_STRIDE) as f64 * period)
            .collect(),
        bands: Vec::new(),
    };
    for ci in 0..case.commands.len() {
        let (mut p50, mut p95) = (Vec::with_capacity(len), Vec::with_capacity(len));
        for k in 0..len {
            let column: Vec<f64> = results
                .iter()
                .filter_map(|r| r.envelope[ci].get(k).copied())
                .collect();
            let p = Percentiles::of(&column);
            p50.push(p.p50);
            p95.push(p.p95);
        }
        envelope.bands.push((p50, p95));
    }

    // one at a time
    let rows: Vec<(Spread, f64)> = uncertainty
        .parameters
        .iter()
        .filter(|s| with_sensitivity && (s.spread > 0.0 || s.bias != 0.0))
        .flat_map(|s| {
            let spread = if s.spread > 0.0 { s.spread } else { 0.0 };
            [(*s, s.bias - spread), (*s, s.bias + spread)]
        })
        .collect();
    let runs: Vec<Vec<TrialMetrics>> = rows
        .par_iter()
        .map(|(s, delta)| {
            let draw = Draw {
                values: vec![(s.parameter, vec![*delta; s.parameter.width(n)])],
            };
            let plant = perturb(&case.model, &draw).map_err(|message| RobustnessError::Model {
                trial: format!("sensitivity of {}", s.parameter.name()),
                message,
            })?;
            let r = one(&plant, noise_seed(seed, usize::MAX))?;
            Ok(r.metrics
                .into_iter()
                .map(Option::unwrap_or_default)
                .collect())
        })
        .collect::<Result<_, RobustnessError>>()?;
    let mut sensitivity: Vec<SensitivityRow> = rows
        .chunks(2)
        .zip(runs.chunks(2))
        .map(|(r, m)| SensitivityRow {
            parameter: r[0].0.parameter,
            delta: [r[0].1, r[1].1],
            metrics: (0..case.commands.len())
                .map(|ci| [m[0][ci], m[1][ci]])
                .collect(),
        })
        .collect();
    let worst = |row: &SensitivityRow| row.metrics[0][0].tracking.max(row.metrics[0][1].tracking);
    sensitivity.sort_by(|a, b| worst(b).total_cmp(&worst(a)));

    Ok(RobustnessOutcome {
        trials,
        seed,
        base: case.base,
        execution: case.execution,
        uncertainty: uncertainty.clone(),
        commands,
        sensitivity,
        per_trial: results
            .into_iter()
            .map(|r| {
                r.metrics
                    .into_iter()
                    .map(Option::unwrap_or_default)
                    .collect()
            })
            .collect(),
        envelope,
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}

/// Figures of an outcome: histograms of the four figures per command, and the error envelopes.
pub fn figures(outcome: &RobustnessOutcome) -> Vec<(&'static str, flextraj_plot::Figure)> {
    use flextraj_plot::{Figure, Panel, Series};
    let mut hist = Figure::new("Monte Carlo: distributions over the trials", 1200, 800).columns(2);
    type Pick = (&'static str, &'static str, fn(&TrialMetrics) -> f64);
    let picks: [Pick; 4] = [
        (
            "tracking error during the motion",
            "max |q − q_d| [rad]",
            |m| m.tracking,
        ),
        ("residual vibration", "half swing after T_f [rad]", |m| {
            m.residual
        }),
        ("peak motor torque", "max |τ_m| [N·m]", |m| m.peak_torque),
        ("base attitude drift", "rotation [rad]", |m| m.base_drift),
    ];
    for (title, label, f) in picks {
        let mut panel = Panel::new(title).labels(label, "trials");
        for (ci, c) in outcome.commands.iter().enumerate() {
            let values: Vec<f64> = outcome.per_trial.iter().map(|r| f(&r[ci])).collect();
            let (x, y) = histogram_steps(&values, 30);
            panel = panel.series(Series::line(c.name.clone(), x, y));
        }
        hist = hist.panel(panel);
    }
    let mut env = Figure::new("Monte Carlo: link error envelope", 1200, 500);
    let mut panel =
        Panel::new("max over joints |q − q_d|: median (solid) and 95th percentile (dashed)")
            .labels("t [s]", "error [rad]")
            .scales(flextraj_plot::Scale::Linear, flextraj_plot::Scale::Log10);
    for (c, (p50, p95)) in outcome.commands.iter().zip(&outcome.envelope.bands) {
        let keep = |v: &Vec<f64>| -> (Vec<f64>, Vec<f64>) {
            outcome
                .envelope
                .t
                .iter()
                .zip(v)
                .filter(|(_, y)| **y > 0.0 && y.is_finite())
                .map(|(t, y)| (*t, *y))
                .unzip()
        };
        let (x, y) = keep(p50);
        panel = panel.series(Series::line(format!("{} median", c.name), x, y));
        let (x, y) = keep(p95);
        panel = panel.series(Series::dashed(format!("{} 95 %", c.name), x, y));
    }
    env = env.panel(panel);
    vec![("histograms", hist), ("envelope", env)]
}

/// A histogram of `values` in `bins` bins as a staircase (x, y) for a line series.
fn histogram_steps(values: &[f64], bins: usize) -> (Vec<f64>, Vec<f64>) {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.is_empty() {
        return (vec![0.0, 1.0], vec![0.0, 0.0]);
    }
    let lo = finite.iter().cloned().fold(f64::INFINITY, f64::min);
    let mut hi = finite.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if hi <= lo {
        hi = lo + lo.abs().max(1e-12) * 1e-3;
    }
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0.0; bins];
    for v in finite {
        let b = (((v - lo) / width) as usize).min(bins - 1);
        counts[b] += 1.0;
    }
    let mut x = vec![lo];
    let mut y = vec![0.0];
    for (b, c) in counts.iter().enumerate() {
        let (a, e) = (lo + b as f64 * width, lo + (b + 1) as f64 * width);
        x.extend([a, e]);
        y.extend([*c, *c]);
    }
    x.push(hi);
    y.push(0.0);
    (x, y)
}
