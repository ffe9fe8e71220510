//! `simulate`: the forward simulation of a plan's command on the elastic system, evaluated.

use crate::plan::Plan;
use crate::scenario::{BaseMode, Scenario};
use crate::sim::coupled::{self, CoupledDesign};
use crate::sim::design::{self, Design, Law, LoopCheck};
use crate::sim::{
    evaluate, frequencies_along, locked_motor_frequencies, Command, CoupledLoop, Evaluation,
    FeedbackLoop, FeedbackSettings, Gains, Hold, Integrator, LinkFeedback, LinkSensor,
    LoopSettings, Metrics, MotorLoop, Progress, Run, Sampled, Settings, Signal, SignalPoint,
    SimError, Simulator, State, Status, Substeps,
};
use crate::Error;
use serde::Serialize;
use std::path::PathBuf;

/// Which motor command to simulate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CommandKind {
    /// The plan's feedforward q_m (or τ_m with the torque drive).
    Feedforward,
    /// Rigid joints assumed: q_m = N q_d from the plan's q columns.
    Naive,
    /// The feedforward of a plan made for a fixed base, simulated (by default) on a free base.
    FixedBase,
}

impl CommandKind {
    /// Every kind, in the order of the command line's help.
    pub const ALL: [CommandKind; 3] = [
        CommandKind::Feedforward,
        CommandKind::Naive,
        CommandKind::FixedBase,
    ];

    /// The name used on the command line and in files.
    pub fn as_str(self) -> &'static str {
        match self {
            CommandKind::Feedforward => "feedforward",
            CommandKind::Naive => "naive",
            CommandKind::FixedBase => "fixed-base",
        }
    }
}

impl std::fmt::Display for CommandKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Which quantity the command prescribes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Drive {
    /// Motor angle prescribed (perfect motor control).
    Position,
    /// Motor torque prescribed, through the motor dynamics (eq. 6).
    Torque,
    /// Motor torque from a digital position loop per joint on q_m at the control rate, with
    /// the plan's τ_m as feedforward ([`crate::sim::control`]).
    Loop,
    /// Full-state feedback per joint on the motor and link encoders (q_m, q̇_m, q, q̇), gains
    /// by LQR on the sampled single-joint model, the plan's τ_m as feedforward
    /// ([`crate::sim::design`]).
    StateFeedback,
    /// The same design on the motor encoder and a joint-torque sensor (q_m, q̇_m, τ, τ̇).
    TorqueFeedback,
    /// One centralised law on the motor and link encoders of all joints, gains by LQR on the
    /// coupled sampled plant scheduled along the path, the plan's τ_m as feedforward
    /// ([`crate::sim::coupled`]).
    CoupledFeedback,
}

impl Drive {
    /// Every drive, in the order of the command line's help.
    pub const ALL: [Drive; 6] = [
        Drive::Position,
        Drive::Torque,
        Drive::Loop,
        Drive::StateFeedback,
        Drive::TorqueFeedback,
        Drive::CoupledFeedback,
    ];

    /// The name used on the command line and in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Drive::Position => "position",
            Drive::Torque => "torque",
            Drive::Loop => "loop",
            Drive::StateFeedback => "state-feedback",
            Drive::TorqueFeedback => "torque-feedback",
            Drive::CoupledFeedback => "coupled-feedback",
        }
    }

    /// The link sensor of a feedback drive, `None` for the others.
    pub fn link_sensor(self) -> Option<LinkSensor> {
        match self {
            Drive::StateFeedback => Some(LinkSensor::Encoder),
            Drive::TorqueFeedback => Some(LinkSensor::Torque),
            _ => None,
        }
    }
}

impl std::fmt::Display for Drive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// How to simulate a plan.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulateOptions {
    /// Which command.
    pub command: CommandKind,
    /// Position or torque drive.
    pub drive: Drive,
    /// Reconstruction of the command between control samples.
    pub hold: Hold,
    /// Time simulated after the end of the motion, command held, s.
    pub settle: f64,
    /// Base mode; the plan's when `None` (free for the fixed-base command).
    pub base: Option<BaseMode>,
    /// Integration steps per control period; from the fastest locked-motor mode when `None`.
    pub substeps: Option<usize>,
    /// The integrator ([`Integrator::Rk6`] by default).
    pub integrator: Integrator,
    /// Where the plan came from (its folder), for the summary and messages.
    pub plan_source: PathBuf,
    /// The scenario name the plan was made for.
    pub plan_scenario: String,
    /// The motor loop of [`Drive::Loop`] (its encoder and delay also those of the feedback
    /// drives).
    pub control: LoopSettings,
    /// The link channel of [`Drive::StateFeedback`], [`Drive::TorqueFeedback`] and
    /// [`Drive::CoupledFeedback`] (a link encoder).
    pub feedback: FeedbackSettings,
}

impl Default for SimulateOptions {
    fn default() -> Self {
        SimulateOptions {
            command: CommandKind::Feedforward,
            drive: Drive::Position,
            hold: Hold::Zoh,
            settle: 30.0,
            base: None,
            substeps: None,
            integrator: Integrator::default(),
            plan_source: PathBuf::new(),
            plan_scenario: String::new(),
            control: LoopSettings::default(),
            feedback: FeedbackSettings::default(),
        }
    }
}

/// Progress of a simulation: simulated time, end time (s) and the control intervals done.
pub type SimProgress = Progress;

/// Settings of a run, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimSettingsSummary {
    /// The command.
    pub command: CommandKind,
    /// The drive.
    pub drive: Drive,
    /// The hold.
    pub hold: Hold,
    /// The simulated base mode.
    pub base_mode: BaseMode,
    /// Control rate, Hz.
    pub rate: f64,
    /// End of the motion, s.
    #[serde(rename = "T_f")]
    pub t_f: f64,
    /// Settling time, s.
    pub settle: f64,
    /// Last recorded instant, s.
    pub t_end: f64,
    /// The integrator asked for.
    pub integrator: Integrator,
    /// True when the intervals where the command changes were integrated by sixth-order steps
    /// (the default integrator with the position drive), false for RK4 / ETDRK4.
    pub sixth_order: bool,
    /// Integration steps per control period while the command changes.
    pub substeps: usize,
    /// Integration steps per control period while it is constant.
    pub quiet_substeps: usize,
    /// Integration step, s.
    pub step: f64,
}

/// The motor loop of a run, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControlSummary {
    /// The loop as set up.
    pub settings: LoopSettings,
    /// The gains per joint.
    pub gains: Vec<Gains>,
    /// Peak commanded torque per joint, N·m.
    pub peak_command_n_m: Vec<f64>,
    /// Time in saturation per joint, s.
    pub saturated_time_s: Vec<f64>,
    /// Peak feedback torque per joint, N·m.
    pub peak_feedback_n_m: Vec<f64>,
    /// The stability check of the sampled loop on the linearised plant.
    pub stability: LoopCheck,
    /// The link channel's design (feedback drives).
    pub feedback: Option<FeedbackSummary>,
    /// The centralised design ([`Drive::CoupledFeedback`]; its motor-channel `gains` are
    /// zero, the law is this one).
    pub coupled: Option<CoupledSummary>,
}

/// The centralised feedback of a run, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoupledSummary {
    /// As set up.
    pub settings: FeedbackSettings,
    /// The design: tolerance, delay, gain schedule, check.
    pub design: CoupledDesign,
}

/// The link-aware feedback of a run, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FeedbackSummary {
    /// As set up.
    pub settings: FeedbackSettings,
    /// The design: gains per joint, tolerances, inertias, check.
    pub design: Design,
}

/// How a run ended, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// It reached its end.
    Completed,
    /// The state stopped being finite.
    Diverged {
        /// When, s.
        t: f64,
        /// What failed.
        reason: String,
    },
    /// It reached its end, but the loop's torque was saturated (clipped at the motor-torque
    /// limit) on these joints: the loop was not the one designed.
    Saturated {
        /// The joints, by name.
        joints: Vec<String>,
        /// The longest time in saturation over them, s.
        time_s: f64,
    },
}

/// Angular and linear parts of a momentum figure.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MomentumPair {
    /// N·m·s.
    pub angular_n_m_s: f64,
    /// N·s.
    pub linear_n_s: f64,
}

/// Health checks, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HealthSummary {
    /// max |E − E(0) − w|, J.
    pub energy_residual_j: f64,
    /// Energy scale, J.
    pub energy_scale_j: f64,
    /// Their ratio.
    pub energy_residual_relative: f64,
    /// Momentum drift (free base).
    pub momentum_drift: Option<MomentumPair>,
    /// Momentum scale (free base).
    pub momentum_scale: Option<MomentumPair>,
    /// Drift relative to scale.
    pub momentum_drift_relative: Option<f64>,
}

/// Locked-motor frequencies along the plan, about once a second.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrequenciesAlong {
    /// Times, s.
    pub t: Vec<f64>,
    /// Frequencies per time, Hz.
    pub hz: Vec<Vec<f64>>,
}

/// Locked-motor frequencies, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frequencies {
    /// At the first configuration, Hz.
    pub start: Vec<f64>,
    /// At the last one, Hz.
    pub end: Vec<f64>,
    /// Along the plan.
    pub along: FrequenciesAlong,
}

/// `summary.json` of a simulation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimSummary {
    /// Scenario name.
    pub scenario: String,
    /// The plan's folder.
    pub plan: String,
    /// The scenario the plan was made for.
    pub plan_scenario: String,
    /// The base mode the plan was made for.
    pub plan_base_mode: BaseMode,
    /// Joint names.
    pub joints: Vec<String>,
    /// Settings of the run.
    pub settings: SimSettingsSummary,
    /// How it ended.
    pub status: RunStatus,
    /// Tracking metrics.
    pub metrics: Metrics,
    /// Health checks.
    pub health: HealthSummary,
    /// The motor loop (loop drive only).
    pub control: Option<ControlSummary>,
    /// Locked-motor frequencies.
    pub locked_motor_frequencies_hz: Frequencies,
    /// Wall time of the integration, s.
    pub wall_time_s: f64,
    /// Simulated time per wall time.
    pub real_time_factor: f64,
    /// Wall time of the whole call, s.
    pub total_time_s: f64,
}

/// The result of [`simulate()`].
#[derive(Clone, Debug)]
pub struct SimOutcome {
    /// The simulated base mode.
    pub base: BaseMode,
    /// The run.
    pub run: Run,
    /// Its evaluation against the plan's desired motion.
    pub evaluation: Evaluation,
    /// The record written as `summary.json`.
    pub summary: SimSummary,
}

impl SimOutcome {
    /// The error of a diverged run (its outputs stop there), `None` for a completed one.
    pub fn divergence(&self) -> Option<String> {
        match &self.run.status {
            Status::Diverged { t, reason } => Some(format!(
                "the simulation diverged at t = {t} s ({reason}); the outputs stop there"
            )),
            Status::Completed => None,
        }
    }

    /// The error of a run whose loop saturated (its outputs are complete), `None` otherwise.
    pub fn saturation(&self) -> Option<String> {
        match &self.summary.status {
            RunStatus::Saturated { joints, time_s } => Some(format!(
                "the loop's motor torque was saturated on {} for up to {time_s} s: the \
                 feedback is not the loop designed (lower the gains, or the plan's torque)",
                joints.join(", ")
            )),
            _ => None,
        }
    }
}

fn mismatch(options: &SimulateOptions, message: String) -> Error {
    SimError::PlanMismatch {
        dir: options.plan_source.clone(),
        message,
    }
    .into()
}

/// Simulates `plan`'s command on `scenario`'s elastic system and evaluates the run;
/// `on_progress` hears about it about every 40 control intervals.
pub fn simulate(
    scenario: &Scenario,
    plan: &Plan,
    options: &SimulateOptions,
    on_progress: &mut dyn FnMut(Progress),
) -> Result<SimOutcome, Error> {
    let started = std::time::Instant::now();
    let model = &scenario.model;
    let n = model.dof();
    if plan.n != n {
        return Err(mismatch(
            options,
            format!(
                "{} joints in {}, but scenario '{}' has {n}",
                plan.n,
                crate::io::TRAJECTORY_FILE,
                scenario.name
            ),
        ));
    }
    let base = match (options.command, options.base) {
        (CommandKind::FixedBase, _) if plan.base_mode != BaseMode::Fixed => {
            return Err(mismatch(
                options,
                format!(
                    "command fixed-base expects a plan made for a fixed base, this one is for a {} base",
                    plan.base_mode
                ),
            ))
        }
        (_, Some(b)) => b,
        (CommandKind::FixedBase, None) => BaseMode::Free,
        (_, None) => plan.base_mode,
    };
    let hold = options.hold;
    let gear: Vec<f64> = model.drives().iter().map(|d| d.gear_ratio).collect();
    let feedback = options.drive.link_sensor();
    let signal: Sampled = match (options.command, options.drive) {
        // feedback alone: the naive reference, no feedforward torque
        (
            CommandKind::Naive,
            Drive::StateFeedback | Drive::TorqueFeedback | Drive::CoupledFeedback,
        ) => Sampled::new(
            "no feedforward",
            plan.period(),
            nalgebra::DMatrix::zeros(n, plan.t.len()),
            Hold::Zoh,
        )?,
        (CommandKind::Naive, Drive::Torque | Drive::Loop) => {
            return Err(Error::Usage(format!(
                "command naive is a motor position (q_m = N q_d); drive {} needs the \
                 plan's τ_m (command feedforward or fixed-base)",
                options.drive
            )))
        }
        (CommandKind::Naive, Drive::Position) => plan.naive_command(&gear, hold)?,
        (_, Drive::Position) => plan.motor_position_command(hold)?,
        (_, Drive::Torque) => plan.motor_torque_command(hold)?,
        // the loop holds its feedforward per interval: the interval means of the plan's τ_m
        (
            _,
            Drive::Loop | Drive::StateFeedback | Drive::TorqueFeedback | Drive::CoupledFeedback,
        ) => plan.motor_torque_command(Hold::Zoh)?,
    };
    let rows = plan.t.len();
    let mut ws = flextraj_dynamics::Workspace::new(model);
    // the configurations the loop is checked at: start, middle and end of the plan
    let configurations = {
        let q = plan.matrix(&plan.q);
        nalgebra::DMatrix::from_columns(&[q.column(0), q.column(rows / 2), q.column(rows - 1)])
    };
    // The loop's reference and gains, built for the loop drives only.
    let naive_reference = || -> Result<Sampled, SimError> {
        let mut m = plan.matrix(&plan.q);
        for (mut row, &g) in m.row_iter_mut().zip(&gear) {
            row *= g;
        }
        Sampled::new("naive reference N q_d(t_k)", plan.period(), m, Hold::Zoh)
    };
    let loop_reference = || -> Result<Sampled, SimError> {
        match options.command {
            CommandKind::Naive => naive_reference(),
            _ => plan.motor_angle_reference(),
        }
    };
    // the centralised design, refused (naming the drive) when no stable one is found
    let coupled_design = match options.drive {
        Drive::CoupledFeedback => Some(
            coupled::design_for_plan(
                model,
                &mut ws,
                base,
                plan,
                &coupled::CoupledSettings {
                    tolerance: options.feedback.tolerance(),
                    integral_time: Some(options.feedback.integral_time()),
                    points: coupled::SCHEDULE_POINTS,
                    delay: options.control.delay(),
                },
            )
            .map_err(|e| coupled::for_drive(e, Drive::CoupledFeedback.as_str()))?,
        ),
        _ => None,
    };
    let (reference, gains, design) = match (options.drive, feedback) {
        (Drive::CoupledFeedback, _) => (
            Some(loop_reference()?),
            vec![
                Gains {
                    kp: 0.0,
                    kd: 0.0,
                    ki: 0.0
                };
                n
            ],
            None,
        ),
        (Drive::Loop, _) => (
            Some(plan.motor_angle_reference()?),
            options.control.gains(model)?,
            None,
        ),
        (_, Some(sensor)) => {
            let d = design::state_feedback(
                model,
                &mut ws,
                base,
                &configurations,
                plan.period(),
                options.control.delay(),
                sensor,
                options.feedback.tolerance(),
            )?;
            (Some(loop_reference()?), d.motor.clone(), Some(d))
        }
        _ => (None, Vec::new(), None),
    };
    // the sampled loop's stability on the linearised plant, before running
    let stability = match (&design, options.drive) {
        (Some(d), _) => Some(d.check),
        (None, Drive::CoupledFeedback) => coupled_design.as_ref().map(|d| d.check),
        (None, Drive::Loop) => {
            let law = Law {
                motor: &gains,
                link: None,
                delay: options.control.delay(),
            };
            let c = design::check(model, &mut ws, base, &configurations, plan.period(), &law)?;
            if !c.with_margin() {
                return Err(SimError::Invalid {
                    item: format!(
                        "spectral radius of the sampled motor loop at {} Hz (k_p = {}, k_d = {}, \
                         k_i = {} on the first joint)",
                        plan.rate, gains[0].kp, gains[0].kd, gains[0].ki
                    ),
                    value: c.spectral_radius.max(c.spectral_radius_at_margin[1]),
                    expected: format!(
                        "≤ 1 at the gains and at {} and {} times them (a lower bandwidth or \
                         lower gains)",
                        design::GAIN_MARGIN[0],
                        design::GAIN_MARGIN[1]
                    ),
                }
                .into());
            }
            Some(c)
        }
        _ => None,
    };
    // the link channel's reference: q_d(t_k), or the plan's spring torque K (q_m(t_k)/N − q_d(t_k))
    let link_reference = match (options.drive, feedback, &reference) {
        (Drive::CoupledFeedback, _, _) | (_, Some(LinkSensor::Encoder), _) => Some(Sampled::new(
            "link reference q_d(t_k)",
            plan.period(),
            plan.matrix(&plan.q),
            Hold::Zoh,
        )?),
        (_, Some(LinkSensor::Torque), Some(r)) => {
            let q = plan.matrix(&plan.q);
            let mut tau = r.samples().clone();
            for (i, d) in model.drives().iter().enumerate() {
                for k in 0..tau.ncols() {
                    tau[(i, k)] = d.stiffness * (tau[(i, k)] / d.gear_ratio - q[(i, k)]);
                }
            }
            Some(Sampled::new(
                "joint torque reference",
                plan.period(),
                tau,
                Hold::Zoh,
            )?)
        }
        _ => None,
    };
    let q0 = nalgebra::DVector::from_column_slice(&plan.q[..n]);
    let q_m0 = match options.drive {
        Drive::Position => {
            let mut p = SignalPoint::zeros(n);
            signal.eval(0, 0.0, &mut p);
            p.value
        }
        _ => match (&reference, options.command) {
            // feedback alone starts where its reference does
            (Some(r), CommandKind::Naive) => r.samples().column(0).into_owned(),
            _ => nalgebra::DVector::from_column_slice(&plan.q_m[..n]),
        },
    };
    let mut initial = State::at_rest(q0, q_m0);
    if base == BaseMode::Free {
        // a free base that moves at t = 0 (the plan was made from the same twist)
        initial.base_twist = nalgebra::Vector6::from_row_slice(&scenario.initial_twist());
    }
    let settings = Settings {
        base,
        motion_end: plan.duration,
        settle: options.settle,
        substeps: options
            .substeps
            .map_or(Substeps::default(), Substeps::Fixed),
    };
    let motor_loop = reference.as_ref().map(|reference| MotorLoop {
        reference,
        feedforward: &signal,
        gains: &gains,
        encoder: options.control.encoder,
        delay: options.control.delay(),
    });
    let feedback_loop = match (&motor_loop, &link_reference, &design) {
        (Some(lp), Some(reference), Some(d)) => Some(FeedbackLoop {
            motor: *lp,
            link: LinkFeedback {
                reference,
                kind: d.sensor,
                sensor: options.feedback.link_sensor,
                gains: &d.link,
            },
        }),
        _ => None,
    };
    let coupled_loop = match (&motor_loop, &link_reference, &coupled_design) {
        (Some(lp), Some(link_reference), Some(design)) => Some(CoupledLoop {
            motor: *lp,
            link_reference,
            link_sensor: options.feedback.link_sensor,
            design,
            lambda: &plan.lambda,
        }),
        _ => None,
    };
    let command = match (&feedback_loop, &motor_loop, options.drive) {
        (Some(fl), _, _) => Command::Feedback(fl),
        (None, _, _) if coupled_loop.is_some() => {
            Command::Coupled(coupled_loop.as_ref().expect("just matched"))
        }
        (None, Some(lp), _) => Command::MotorLoop(lp),
        (None, None, Drive::Torque) => Command::MotorTorque(&signal),
        (None, None, _) => Command::MotorPosition(&signal),
    };
    let mut sim = Simulator::new(model).with_integrator(options.integrator);
    let sim_started = std::time::Instant::now();
    let run = sim.run(command, &initial, &settings, on_progress)?;
    let wall = sim_started.elapsed().as_secs_f64();

    let desired = plan.desired()?;
    let evaluation = evaluate(model, sim.workspace(), &run, &desired, plan.duration, base)?;
    let ws = sim.workspace();
    let f_start = locked_motor_frequencies(model, ws, &plan.q[..n], base)?;
    let f_end = locked_motor_frequencies(model, ws, &plan.q[(rows - 1) * n..rows * n], base)?;
    // along the plan, about once a second
    let stride = (plan.rate.round() as usize).max(1);
    let picks: Vec<usize> = (0..rows).step_by(stride).collect();
    let q_picked = nalgebra::DMatrix::from_fn(n, picks.len(), |i, j| plan.q[picks[j] * n + i]);
    let along = frequencies_along(model, ws, &q_picked, base)?;
    let simulated = run.record.t.last().copied().unwrap_or(0.0);
    let h = &run.health;
    let pair = |d: [f64; 2]| MomentumPair {
        angular_n_m_s: d[0],
        linear_n_s: d[1],
    };
    let summary = SimSummary {
        scenario: scenario.name.clone(),
        plan: options.plan_source.display().to_string(),
        plan_scenario: options.plan_scenario.clone(),
        plan_base_mode: plan.base_mode,
        joints: scenario.joint_names.clone(),
        settings: SimSettingsSummary {
            command: options.command,
            drive: options.drive,
            hold,
            base_mode: base,
            rate: plan.rate,
            t_f: plan.duration,
            settle: options.settle,
            t_end: simulated,
            integrator: options.integrator,
            sixth_order: run.sixth_order,
            substeps: run.substeps,
            quiet_substeps: run.quiet_substeps,
            step: run.step(),
        },
        status: match &run.status {
            Status::Completed => match &run.control {
                Some(c) if c.saturated_time.iter().any(|&t| t > 0.0) => RunStatus::Saturated {
                    joints: scenario
                        .joint_names
                        .iter()
                        .zip(&c.saturated_time)
                        .filter(|(_, &t)| t > 0.0)
                        .map(|(j, _)| j.clone())
                        .collect(),
                    time_s: c.saturated_time.iter().copied().fold(0.0, f64::max),
                },
                _ => RunStatus::Completed,
            },
            Status::Diverged { t, reason } => RunStatus::Diverged {
                t: *t,
                reason: reason.clone(),
            },
        },
        metrics: evaluation.metrics.clone(),
        health: HealthSummary {
            energy_residual_j: h.energy_residual,
            energy_scale_j: h.energy_scale,
            energy_residual_relative: h.relative_energy_residual(),
            momentum_drift: h.momentum_drift.map(pair),
            momentum_scale: h.momentum_scale.map(pair),
            momentum_drift_relative: h.relative_momentum_drift(),
        },
        control: run.control.as_ref().map(|c| ControlSummary {
            settings: options.control,
            gains: gains.clone(),
            peak_command_n_m: c.peak_command.clone(),
            saturated_time_s: c.saturated_time.clone(),
            peak_feedback_n_m: c.peak_feedback.clone(),
            stability: stability.expect("checked for every loop drive"),
            feedback: design.clone().map(|design| FeedbackSummary {
                settings: options.feedback,
                design,
            }),
            coupled: coupled_design.clone().map(|design| CoupledSummary {
                settings: options.feedback,
                design,
            }),
        }),
        locked_motor_frequencies_hz: Frequencies {
            start: f_start.as_slice().to_vec(),
            end: f_end.as_slice().to_vec(),
            along: FrequenciesAlong {
                t: picks.iter().map(|&k| plan.t[k]).collect(),
                hz: along
                    .column_iter()
                    .map(|c| c.iter().copied().collect())
                    .collect(),
            },
        },
        wall_time_s: wall,
        real_time_factor: simulated / wall.max(1e-12),
        total_time_s: started.elapsed().as_secs_f64(),
    };
    Ok(SimOutcome {
        base,
        run,
        evaluation,
        summary,
    })
}
