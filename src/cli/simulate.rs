//! `flextraj simulate`: the forward simulation of a plan's command on the elastic system,
//! written as `simulation.csv` and `summary.json`.

use anyhow::{bail, Context};
use flextraj::output::{columns, csv_text, ensure_dir, write_atomic};
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::{
    evaluate, frequencies_along, locked_motor_frequencies, Command, Encoder, Evaluation, Hold,
    LoopSettings, MotorLoop, Plan, Run, Sampled, Settings, Signal, SignalPoint, SimError,
    Simulator, State, Status, Substeps,
};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{json, Value};
use std::path::PathBuf;
use std::time::Instant;

/// Which motor command to simulate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CommandKind {
    /// The plan's feedforward q_m (or τ_m with --drive torque).
    Feedforward,
    /// Rigid joints assumed: q_m = N q_d from the plan's q columns.
    Naive,
    /// The feedforward of a plan made for a fixed base, simulated (by default) on a free base.
    FixedBase,
}

/// Which quantity the command prescribes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Drive {
    /// Motor angle prescribed (perfect motor control).
    Position,
    /// Motor torque prescribed, through the motor dynamics (eq. 6).
    Torque,
    /// Motor torque from a digital position loop per joint on q_m at the control rate, with
    /// the plan's τ_m as feedforward (see --bandwidth, --kp, --encoder-bits, --noise).
    Loop,
}

/// The motor control loop of `--drive loop`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct LoopArgs {
    /// Closed-loop bandwidth of the motor loop, Hz (gains tuned from the locked-link motor
    /// model); 10 Hz by default.
    #[arg(long, value_name = "HZ")]
    pub bandwidth: Option<f64>,
    /// Proportional gain for every joint, N·m/rad (replaces the bandwidth's).
    #[arg(long, value_name = "N_M_PER_RAD")]
    pub kp: Option<f64>,
    /// Derivative gain for every joint, N·m·s/rad (replaces the bandwidth's).
    #[arg(long, value_name = "N_M_S_PER_RAD")]
    pub kd: Option<f64>,
    /// Integral gain for every joint, N·m/(rad·s); 0 by default.
    #[arg(long, value_name = "N_M_PER_RAD_S")]
    pub ki: Option<f64>,
    /// Encoder resolution, bits per motor revolution; exact readings by default.
    #[arg(long, value_name = "B")]
    pub encoder_bits: Option<u32>,
    /// Standard deviation of the encoder noise, rad (motor side); 0 by default.
    #[arg(long, value_name = "RAD")]
    pub noise: Option<f64>,
    /// Seed of the encoder noise; 0 by default.
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Computation delay of the loop, samples (0 or 1); 1 by default.
    #[arg(long, value_name = "SAMPLES")]
    pub delay: Option<usize>,
}

impl LoopArgs {
    /// The library's loop settings.
    pub fn settings(&self) -> LoopSettings {
        LoopSettings {
            bandwidth: self.bandwidth,
            kp: self.kp,
            kd: self.kd,
            ki: self.ki,
            encoder: Encoder {
                bits: self.encoder_bits,
                noise: self.noise.unwrap_or(0.0),
                seed: self.seed.unwrap_or(0),
            },
            delay: self.delay,
        }
    }
}

/// Arguments of `flextraj simulate`.
#[derive(clap::Args)]
#[command(after_help = "\
Reads PLAN/trajectory.csv and PLAN/summary.json (written by `flextraj plan`). Writes into --out:
  simulation.csv  t,q_1..q_n,qd_1..qd_n[,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz]
                  ,err_1..err_n[,f_b_1..f_b_6] at the control instants t_j = j/rate: link angles
                  (rad) and rates (rad/s); for a free base the pose of the base frame B (origin
                  at the base COM) in the inertial frame (B at t = 0), m and a unit quaternion;
                  the link error q - q_d (rad); for a controlled base the wrench [n; f] that
                  holds it (in B, about the base COM, N m and N).
  summary.json    settings, RMS and max link error during (t <= T_f) and after the motion, the
                  residual vibration, end-point (payload COM) error, base motion, peak motor
                  torque, energy and momentum checks, locked-motor frequencies, wall time and
                  real-time factor.")]
pub struct Args {
    /// Scenario file (TOML); the built-in case study when omitted.
    pub scenario: Option<PathBuf>,
    /// Plan folder written by `flextraj plan`.
    #[arg(long, value_name = "DIR")]
    pub plan: PathBuf,
    /// Motor command to simulate.
    #[arg(long, value_enum, default_value_t = CommandKind::Feedforward)]
    pub command: CommandKind,
    /// Prescribed quantity: motor position q_m or motor torque τ_m.
    #[arg(long, value_enum, default_value_t = Drive::Position)]
    pub drive: Drive,
    /// Reconstruction of the command between control samples. The plan's q_m is the command
    /// held over each interval; its τ_m are samples τ_m(t_k) of the continuous torque, which the
    /// zero-order hold holds at their interval mean (τ_k + τ_{k+1})/2.
    #[arg(long, value_enum, default_value_t = Hold::Zoh)]
    pub hold: Hold,
    /// Time simulated after the end of the motion, command held, s.
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 30.0,
        allow_negative_numbers = true
    )]
    pub settle: f64,
    /// Base mode; the plan's when omitted (free for --command fixed-base).
    #[arg(long, value_enum)]
    pub base: Option<BaseMode>,
    /// Integration steps per control period; by default 3 while the command changes and 1
    /// while it is constant (link angles within 1e-8 rad of the converged solution on the
    /// case study).
    #[arg(long, value_name = "N")]
    pub substeps: Option<usize>,
    /// The motor loop of --drive loop.
    #[command(flatten)]
    pub control: LoopArgs,
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs `flextraj simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let scenario = Scenario::load(args.scenario.as_deref())?;
    let model = &scenario.model;
    let plan = Plan::read(&args.plan)?;
    let n = model.dof();
    if plan.joints() != n {
        return Err(SimError::PlanMismatch {
            dir: args.plan.clone(),
            message: format!(
                "{} joints in {}, but scenario '{}' has {n}",
                plan.joints(),
                flextraj::sim::TRAJECTORY_FILE,
                scenario.name
            ),
        }
        .into());
    }
    let base = match (args.command, args.base) {
        (CommandKind::FixedBase, _) if plan.base_mode != BaseMode::Fixed => {
            return Err(SimError::PlanMismatch {
                dir: args.plan.clone(),
                message: format!(
                    "--command fixed-base expects a plan made with --base fixed, this one is for a {} base",
                    plan.base_mode
                ),
            }
            .into())
        }
        (_, Some(b)) => b,
        (CommandKind::FixedBase, None) => BaseMode::Free,
        (_, None) => plan.base_mode,
    };
    let hold = args.hold;
    let gear: Vec<f64> = model.drives().iter().map(|d| d.gear_ratio).collect();
    let signal: Sampled = match (args.command, args.drive) {
        (CommandKind::Naive, Drive::Torque | Drive::Loop) => bail!(
            "--command naive is a motor position (q_m = N q_d); --drive {} needs the plan's τ_m \
             (--command feedforward or fixed-base)",
            value_name(args.drive)
        ),
        (CommandKind::Naive, Drive::Position) => plan.naive_command(&gear, hold)?,
        (_, Drive::Position) => plan.motor_position_command(hold)?,
        (_, Drive::Torque) => plan.motor_torque_command(hold)?,
        // the loop holds its feedforward per interval: the interval means of the plan's τ_m
        (_, Drive::Loop) => plan.motor_torque_command(Hold::Zoh)?,
    };
    let loop_settings = args.control.settings();
    let reference = plan.motor_angle_reference()?;
    let gains = match args.drive {
        Drive::Loop => loop_settings.gains(model)?,
        _ => Vec::new(),
    };
    let motor_loop = MotorLoop {
        reference: &reference,
        feedforward: &signal,
        gains: &gains,
        encoder: loop_settings.encoder,
        delay: loop_settings.delay(),
    };
    let q0 = plan.q.column(0).clone_owned();
    let q_m0 = match args.drive {
        Drive::Position => {
            let mut p = SignalPoint::zeros(n);
            signal.eval(0, 0.0, &mut p);
            p.value
        }
        Drive::Torque | Drive::Loop => plan.q_m.column(0).clone_owned(),
    };
    let initial = State::at_rest(q0, q_m0);
    let settings = Settings {
        base,
        motion_end: plan.motion_end,
        settle: args.settle,
        substeps: args.substeps.map_or(Substeps::default(), Substeps::Fixed),
    };
    let command = match args.drive {
        Drive::Position => Command::MotorPosition(&signal),
        Drive::Torque => Command::MotorTorque(&signal),
        Drive::Loop => Command::MotorLoop(&motor_loop),
    };

    let intervals = if args.settle.is_finite() && args.settle >= 0.0 {
        settings.intervals(plan.period()) as u64
    } else {
        0
    };
    let bar = ProgressBar::new(intervals);
    bar.set_style(
        ProgressStyle::with_template("simulate {bar:40} {msg} (eta {eta})")
            .expect("a valid template"),
    );
    let mut sim = Simulator::new(model);
    let sim_started = Instant::now();
    let mut last_drawn = 0u64;
    let run = sim.run(command, &initial, &settings, &mut |p| {
        let j = (p.t * plan.rate).round() as u64;
        if j >= last_drawn + 40 || j == intervals {
            last_drawn = j;
            bar.set_position(j);
            bar.set_message(format!("t = {:.1} / {:.1} s", p.t, p.end));
        }
    })?;
    let wall = sim_started.elapsed().as_secs_f64();
    bar.finish_and_clear();

    let desired = plan.desired()?;
    let evaluation = evaluate(
        model,
        sim.workspace(),
        &run,
        &desired,
        plan.motion_end,
        base,
    )?;
    let first = plan.q.column(0).clone_owned();
    let last = plan.q.column(plan.q.ncols() - 1).clone_owned();
    let ws = sim.workspace();
    let f_start = locked_motor_frequencies(model, ws, first.as_slice(), base)?;
    let f_end = locked_motor_frequencies(model, ws, last.as_slice(), base)?;
    // along the plan, about once a second
    let stride = (plan.rate.round() as usize).max(1);
    let picks: Vec<usize> = (0..plan.t.len()).step_by(stride).collect();
    let along = frequencies_along(model, ws, &plan.q.select_columns(&picks), base)?;

    ensure_dir(&args.out)?;
    let csv_path = args.out.join("simulation.csv");
    write_atomic(
        &csv_path,
        simulation_csv(&run, &evaluation, base).as_bytes(),
    )?;
    let simulated = run.record.t.last().copied().unwrap_or(0.0);
    let summary = json!({
        "scenario": scenario.name,
        "plan": args.plan.display().to_string(),
        "plan_scenario": plan.scenario,
        "plan_base_mode": plan.base_mode,
        "joints": scenario.joint_names,
        "settings": {
            "command": args.command,
            "drive": args.drive,
            "hold": hold,
            "base_mode": base,
            "rate": plan.rate,
            "T_f": plan.motion_end,
            "settle": args.settle,
            "t_end": simulated,
            "substeps": run.substeps,
            "quiet_substeps": run.quiet_substeps,
            "step": run.step(),
        },
        "status": status_json(&run.status),
        "metrics": evaluation.metrics,
        "health": health_json(&run),
        "control": run.control.as_ref().map(|c| json!({
            "settings": loop_settings,
            "gains": gains,
            "peak_command_n_m": c.peak_command,
            "saturated_time_s": c.saturated_time,
            "peak_feedback_n_m": c.peak_feedback,
        })),
        "locked_motor_frequencies_hz": {
            "start": f_start.as_slice(),
            "end": f_end.as_slice(),
            "along": {
                "t": picks.iter().map(|&k| plan.t[k]).collect::<Vec<_>>(),
                "hz": along.column_iter().map(|c| c.iter().copied().collect::<Vec<_>>()).collect::<Vec<_>>(),
            },
        },
        "wall_time_s": wall,
        "real_time_factor": simulated / wall.max(1e-12),
        "total_time_s": started.elapsed().as_secs_f64(),
    });
    let summary_path = args.out.join("summary.json");
    let text = serde_json::to_string_pretty(&summary).context("summary.json")?;
    write_atomic(&summary_path, text.as_bytes())?;

    let m = &evaluation.metrics.overall;
    eprintln!(
        "simulate: {} {} command on a {base} base, {simulated:.2} s in {wall:.2} s ({:.0}x real time); \
         max error {:.3e} rad during the motion, {} after, residual vibration {} -> {}",
        value_name(args.command),
        value_name(args.drive),
        simulated / wall.max(1e-12),
        m.max_motion,
        m.max_after.map_or("-".into(), |x| format!("{x:.3e} rad")),
        m.residual_vibration.map_or("-".into(), |x| format!("{x:.3e} rad")),
        args.out.display()
    );
    if let Some(c) = &run.control {
        eprintln!(
            "simulate: motor loop peak command {:.3} N m, longest saturation {:.3} s, peak feedback {:.3e} N m",
            c.peak_command.iter().cloned().fold(0.0, f64::max),
            c.saturated_time.iter().cloned().fold(0.0, f64::max),
            c.peak_feedback.iter().cloned().fold(0.0, f64::max),
        );
    }
    if let Status::Diverged { t, reason } = &run.status {
        bail!("the simulation diverged at t = {t} s ({reason}); the outputs stop there");
    }
    Ok(())
}

/// The name a value has on the command line.
fn value_name(v: impl clap::ValueEnum) -> String {
    v.to_possible_value()
        .map_or_else(String::new, |p| p.get_name().to_owned())
}

fn status_json(status: &Status) -> Value {
    match status {
        Status::Completed => json!("completed"),
        Status::Diverged { t, reason } => json!({ "diverged": { "t": t, "reason": reason } }),
    }
}

fn health_json(run: &Run) -> Value {
    let h = &run.health;
    json!({
        "energy_residual_j": h.energy_residual,
        "energy_scale_j": h.energy_scale,
        "energy_residual_relative": h.relative_energy_residual(),
        "momentum_drift": h.momentum_drift.map(|d| json!({ "angular_n_m_s": d[0], "linear_n_s": d[1] })),
        "momentum_scale": h.momentum_scale.map(|d| json!({ "angular_n_m_s": d[0], "linear_n_s": d[1] })),
        "momentum_drift_relative": h.relative_momentum_drift(),
    })
}

/// The rows of simulation.csv (see the command's help).
fn simulation_csv(run: &Run, evaluation: &Evaluation, base: BaseMode) -> String {
    let rec = &run.record;
    let n = rec.q.nrows();
    let mut header = vec!["t".to_string()];
    header.extend(columns("q", n));
    header.extend(columns("qd", n));
    let free = base == BaseMode::Free;
    if free {
        header.extend(
            [
                "base_x", "base_y", "base_z", "base_qw", "base_qx", "base_qy", "base_qz",
            ]
            .map(String::from),
        );
    }
    header.extend(columns("err", n));
    let controlled = base == BaseMode::Controlled;
    if controlled {
        header.extend(columns("f_b", 6));
    }
    let rows = (0..rec.len()).map(|j| {
        let mut row = Vec::with_capacity(header.len());
        row.push(rec.t[j]);
        row.extend(rec.q.column(j).iter());
        row.extend(rec.qd.column(j).iter());
        if free {
            let g = &rec.base_pose[j];
            row.extend(g.position.iter());
            let q = g.attitude.quaternion();
            row.extend([q.w, q.i, q.j, q.k]);
        }
        row.extend(evaluation.link_error.column(j).iter());
        if controlled {
            row.extend(rec.hold_wrench[j].iter());
        }
        row
    });
    csv_text(&header, rows)
}
