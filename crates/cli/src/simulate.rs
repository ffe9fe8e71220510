//! `flextraj simulate`: the forward simulation of a plan's command on the elastic system,
//! written as `simulation.csv` and `summary.json`.

use anyhow::bail;
use flextraj::io::{provenance, trajectory, write_sim_folder};
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::{Encoder, FeedbackSettings, Hold, Integrator, LoopSettings, Sensor};
use flextraj::study::{self, CommandKind, Drive, SimulateOptions};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// The motor control loop of `--drive loop`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct LoopArgs {
    /// Closed-loop bandwidth of the motor loop, Hz (gains tuned from the locked-link motor
    /// model); 10 Hz by default.
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub bandwidth: Option<f64>,
    /// Proportional gain for every joint, N·m/rad (replaces the bandwidth's).
    #[arg(long, value_name = "N_M_PER_RAD", allow_hyphen_values = true)]
    pub kp: Option<f64>,
    /// Derivative gain for every joint, N·m·s/rad (replaces the bandwidth's).
    #[arg(long, value_name = "N_M_S_PER_RAD", allow_hyphen_values = true)]
    pub kd: Option<f64>,
    /// Integral gain for every joint, N·m/(rad·s); 0 by default.
    #[arg(long, value_name = "N_M_PER_RAD_S", allow_hyphen_values = true)]
    pub ki: Option<f64>,
    /// Encoder resolution, bits per motor revolution; exact readings by default.
    #[arg(long, value_name = "B")]
    pub encoder_bits: Option<u32>,
    /// Standard deviation of the encoder noise, rad (motor side); 0 by default.
    #[arg(long, value_name = "RAD", allow_hyphen_values = true)]
    pub noise: Option<f64>,
    /// Seed of the encoder noise; 0 by default.
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Computation delay of the loop, samples (0 or 1); 1 by default.
    #[arg(long, value_name = "SAMPLES")]
    pub delay: Option<usize>,
}

impl LoopArgs {
    /// The flags of the loop that were given, as typed.
    pub fn given(&self) -> Vec<&'static str> {
        [
            (self.bandwidth.is_some(), "--bandwidth"),
            (self.kp.is_some(), "--kp"),
            (self.kd.is_some(), "--kd"),
            (self.ki.is_some(), "--ki"),
            (self.encoder_bits.is_some(), "--encoder-bits"),
            (self.noise.is_some(), "--noise"),
            (self.seed.is_some(), "--seed"),
            (self.delay.is_some(), "--delay"),
        ]
        .into_iter()
        .filter_map(|(given, flag)| given.then_some(flag))
        .collect()
    }

    /// Refuses loop flags given for a drive without the loop (`drive` as typed): they would
    /// have no effect.
    pub fn refuse_without_loop(&self, drive: &str) -> anyhow::Result<()> {
        let given = self.given();
        if given.is_empty() {
            return Ok(());
        }
        bail!(
            "{} set{} the motor loop, which --drive {drive} does not use: pass --drive loop, or \
             leave {} out",
            given.join(", "),
            if given.len() == 1 { "s" } else { "" },
            if given.len() == 1 { "it" } else { "them" }
        )
    }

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

/// The link channel of `--drive state-feedback`, `--drive torque-feedback` and `--drive
/// coupled-feedback`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct FeedbackArgs {
    /// Link-angle tolerance of the feedback design's weights, rad (gains by LQR on the sampled
    /// single-joint model, or on the coupled arm for coupled-feedback, raised fourfold until
    /// the sampled loop is stable with margin); 1e-3 by default.
    #[arg(long, value_name = "RAD", allow_hyphen_values = true)]
    pub tolerance: Option<f64>,
    /// Resolution of the link sensor: rad (link encoder) or N m (torque sensor); exact by
    /// default.
    #[arg(long, value_name = "STEP", allow_hyphen_values = true)]
    pub link_resolution: Option<f64>,
    /// Standard deviation of the link sensor's noise, rad or N m; 0 by default.
    #[arg(long, value_name = "SIGMA", allow_hyphen_values = true)]
    pub link_noise: Option<f64>,
    /// Seed of the link sensor's noise; 1 by default.
    #[arg(long, value_name = "S")]
    pub link_seed: Option<u64>,
    /// Time scale of the integral of the link error in the weights of --drive
    /// coupled-feedback, s; 0.05 by default.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub integral_time: Option<f64>,
}

impl FeedbackArgs {
    /// The flags of the feedback design that were given, as typed.
    pub fn given(&self) -> Vec<&'static str> {
        [
            (self.tolerance.is_some(), "--tolerance"),
            (self.link_resolution.is_some(), "--link-resolution"),
            (self.link_noise.is_some(), "--link-noise"),
            (self.link_seed.is_some(), "--link-seed"),
            (self.integral_time.is_some(), "--integral-time"),
        ]
        .into_iter()
        .filter_map(|(given, flag)| given.then_some(flag))
        .collect()
    }

    /// Refuses feedback flags given for a drive without the link feedback (`drive` as typed,
    /// `with` the drives that use them): they would have no effect.
    pub fn refuse_without_feedback(&self, drive: &str, with: &str) -> anyhow::Result<()> {
        let given = self.given();
        if given.is_empty() {
            return Ok(());
        }
        bail!(
            "{} set{} the link feedback, which --drive {drive} does not use: pass --drive {with}, \
             or leave {} out",
            given.join(", "),
            if given.len() == 1 { "s" } else { "" },
            if given.len() == 1 { "it" } else { "them" }
        )
    }

    /// The library's feedback settings.
    pub fn settings(&self) -> FeedbackSettings {
        FeedbackSettings {
            tolerance: self.tolerance,
            link_sensor: Sensor {
                resolution: self.link_resolution.unwrap_or(0.0),
                noise: self.link_noise.unwrap_or(0.0),
                seed: self.link_seed.unwrap_or(1),
            },
            integral_time: self.integral_time,
        }
    }
}

/// Arguments of `flextraj simulate`.
#[derive(clap::Args)]
#[command(after_help = "\
Reads PLAN/trajectory.csv and PLAN/summary.json (written by `flextraj plan`), and the scenario the
plan was made from (PLAN/scenario.toml) when no SCENARIO is given. Writes into --out:
  simulation.csv  t,q_1..q_n,qd_1..qd_n[,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz]
                  ,err_1..err_n[,f_b_1..f_b_6] at the control instants t_j = j/rate: link angles
                  (rad) and rates (rad/s); for a free base the pose of the base frame B (origin
                  at the base COM) in the inertial frame (B at t = 0), m and a unit quaternion;
                  the link error q - q_d (rad); for a controlled base the wrench [n; f] that
                  holds it (in B, about the base COM, N m and N).
  summary.json    settings, RMS and max link error during (t <= T_f) and after the motion, the
                  residual vibration, end-point (payload COM) error, base motion, peak motor
                  torque, energy and momentum checks, locked-motor frequencies, wall time and
                  real-time factor.
  scenario.toml   the scenario simulated (and its model file when not built in)
  manifest.json   which command wrote the folder, and its files.")]
pub struct Args {
    /// Scenario file (TOML); the plan's own (PLAN/scenario.toml) when omitted, or the built-in
    /// case study for a plan folder without one. A scenario that differs from the plan's is
    /// refused unless --other-scenario is given.
    pub scenario: Option<PathBuf>,
    /// Plan folder written by `flextraj plan`.
    #[arg(long, value_name = "DIR")]
    pub plan: PathBuf,
    /// Motor command to simulate.
    #[arg(long, value_parser = crate::values::named::<flextraj::study::CommandKind>(), default_value_t = CommandKind::Feedforward)]
    pub command: CommandKind,
    /// Prescribed quantity: motor position q_m or motor torque τ_m, or a loop: on q_m (loop),
    /// on q_m and the link angle (state-feedback), on q_m and the joint torque
    /// (torque-feedback), one centralised law on q_m and the link angles of all joints
    /// (coupled-feedback).
    #[arg(long, value_parser = crate::values::named::<flextraj::study::Drive>(), default_value_t = Drive::Position)]
    pub drive: Drive,
    /// Reconstruction of the command between control samples. The plan's q_m is the command
    /// held over each interval; its τ_m are samples τ_m(t_k) of the continuous torque, which the
    /// zero-order hold holds at their interval mean (τ_k + τ_{k+1})/2.
    #[arg(long, value_parser = crate::values::named::<flextraj::sim::Hold>(), default_value_t = Hold::Zoh)]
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
    #[arg(long, value_parser = crate::values::named::<flextraj::scenario::BaseMode>())]
    pub base: Option<BaseMode>,
    /// Integration steps per control period; by default chosen from the fastest locked-motor
    /// mode for link angles within 1e-8 rad of the converged solution (on the case study one
    /// sixth-order step while the command changes, one RK4 step while it is constant).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub substeps: Option<usize>,
    /// Integrator of the link rows: rk6 (sixth order while the command changes, RK4 while it is
    /// constant; the torque and loop drives use RK4), rk4, or modal (ETDRK4 on the locked-motor
    /// modes).
    #[arg(long, default_value = "rk6", value_parser = crate::values::named::<flextraj::sim::Integrator>())]
    pub integrator: Integrator,
    /// The motor loop of --drive loop (encoder and delay also of the feedback drives).
    #[command(flatten)]
    pub control: LoopArgs,
    /// The link channel of the feedback drives.
    #[command(flatten)]
    pub feedback: FeedbackArgs,
    /// Simulate a plan made from another scenario than the one given (e.g. to see how a plan
    /// fares on a different robot).
    #[arg(long, requires = "scenario")]
    pub other_scenario: bool,
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// The scenario to run the plan of `plan_dir` (header `header`) on: `given` (a SCENARIO
/// argument) when it is the plan's own or `other` allows another, else the plan's own copy
/// (`scenario.toml`), or the built-in case study for a plan folder without one that was made
/// from it. A mismatch is an error naming both.
pub fn plan_scenario(
    plan_dir: &std::path::Path,
    header: &trajectory::Header,
    given: Option<&std::path::Path>,
    other: bool,
) -> anyhow::Result<Scenario> {
    let own = provenance::read(plan_dir)?;
    match (given, own) {
        (None, Some(own)) => Ok(own),
        (None, None) => {
            let builtin = Scenario::load(None)?;
            if header.scenario != builtin.name {
                bail!(
                    "plan '{}' was made from scenario '{}' and holds no copy of it ({}): pass \
                     that scenario file",
                    plan_dir.display(),
                    header.scenario,
                    flextraj::io::SCENARIO_FILE
                );
            }
            Ok(builtin)
        }
        (Some(path), own) => {
            let given = Scenario::load(Some(path))?;
            let same = match &own {
                Some(own) => provenance::same_scenario(&given, own),
                None => given.name == header.scenario,
            };
            if !same && !other {
                bail!(
                    "plan '{}' was made from scenario '{}'{}, not from '{}' ({}); pass \
                     --other-scenario to run it on this one anyway",
                    plan_dir.display(),
                    header.scenario,
                    if own.is_some() {
                        " as recorded in its scenario.toml"
                    } else {
                        ""
                    },
                    given.name,
                    path.display()
                );
            }
            Ok(given)
        }
    }
}

/// Runs `flextraj simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.drive != Drive::Loop {
        args.control.refuse_without_loop(args.drive.as_str())?;
    }
    match args.drive {
        Drive::CoupledFeedback => {}
        Drive::StateFeedback | Drive::TorqueFeedback => {
            if args.feedback.integral_time.is_some() {
                bail!(
                    "--integral-time sets the integral of the coupled feedback, which --drive {} \
                     does not use: pass --drive coupled-feedback, or leave it out",
                    args.drive
                );
            }
        }
        other => args.feedback.refuse_without_feedback(
            other.as_str(),
            "state-feedback, torque-feedback or coupled-feedback",
        )?,
    }
    let (header, plan) = trajectory::read(&args.plan)?;
    let scenario = plan_scenario(
        &args.plan,
        &header,
        args.scenario.as_deref(),
        args.other_scenario,
    )?;
    crate::warn(&scenario);
    let options = SimulateOptions {
        command: args.command,
        drive: args.drive,
        hold: args.hold,
        settle: args.settle,
        base: args.base,
        substeps: args.substeps,
        integrator: args.integrator,
        plan_source: args.plan.clone(),
        plan_scenario: header.scenario.clone(),
        control: args.control.settings(),
        feedback: args.feedback.settings(),
    };
    let intervals = if args.settle.is_finite() && args.settle >= 0.0 {
        ((plan.duration + args.settle) * plan.rate - 1e-9)
            .ceil()
            .max(0.0) as u64
    } else {
        0
    };
    let bar = ProgressBar::new(intervals);
    bar.set_style(
        ProgressStyle::with_template("simulate {bar:40} {msg} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut last_drawn = 0u64;
    let rate = plan.rate;
    let result = study::simulate(&scenario, &plan, &options, &mut |p| {
        let j = (p.t * rate).round() as u64;
        if j >= last_drawn + 40 || j == intervals {
            last_drawn = j;
            bar.set_position(j);
            bar.set_message(format!("t = {:.1} / {:.1} s", p.t, p.end));
        }
    });
    bar.finish_and_clear();
    let outcome = result?;
    let mut inputs = vec![args.plan.as_path()];
    inputs.extend(args.scenario.as_deref());
    write_sim_folder(&args.out, &outcome, &scenario, &inputs)?;
    let s = &outcome.summary;
    let m = &s.metrics.overall;
    eprintln!(
        "simulate: {} {} command on a {} base, {:.2} s in {:.2} s ({:.0}x real time); \
         max error {:.3e} rad during the motion, {} after, residual vibration {} -> {}",
        args.command.as_str(),
        args.drive.as_str(),
        outcome.base,
        s.settings.t_end,
        s.wall_time_s,
        s.real_time_factor,
        m.max_motion,
        m.max_after.map_or("-".into(), |x| format!("{x:.3e} rad")),
        m.residual_vibration
            .map_or("-".into(), |x| format!("{x:.3e} rad")),
        args.out.display()
    );
    if let Some(c) = &s.control {
        let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        eprintln!(
            "simulate: motor loop peak command {:.3} N m, longest saturation {:.3} s, peak feedback {:.3e} N m",
            max(&c.peak_command_n_m),
            max(&c.saturated_time_s),
            max(&c.peak_feedback_n_m),
        );
    }
    if let Some(message) = outcome.divergence().or_else(|| outcome.saturation()) {
        bail!("{message}");
    }
    Ok(())
}
