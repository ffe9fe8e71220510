//! `flextraj robustness`: seeded Monte Carlo of a plan's commands on plants that differ from
//! the planning model, written as `robustness.json`, `trials.csv` and figures.

use crate::simulate::{plan_scenario, FeedbackArgs, LoopArgs};
use anyhow::bail;
use flextraj::io::{provenance, trajectory, write_robustness_folder};
use flextraj::robustness::{robustness, Case, CaseOptions, Execution, Uncertainty};
use flextraj::scenario::BaseMode;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// How the commands are executed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RobustDrive {
    /// Motor angles follow the command exactly.
    Position,
    /// The command's motor torque, open loop (see `flextraj simulate --drive torque`).
    Torque,
    /// Through the motor loop (see `flextraj simulate --drive loop`).
    Loop,
    /// Through the centralised feedback on the motor and link encoders, designed once on the
    /// planning model (see `flextraj simulate --drive coupled-feedback`).
    CoupledFeedback,
}

impl RobustDrive {
    /// The name on the command line.
    fn as_str(self) -> &'static str {
        match self {
            RobustDrive::Position => "position",
            RobustDrive::Torque => "torque",
            RobustDrive::Loop => "loop",
            RobustDrive::CoupledFeedback => "coupled-feedback",
        }
    }
}

/// Arguments of `flextraj robustness`.
#[derive(clap::Args)]
#[command(after_help = "\
The uncertainty file has one table per uncertain parameter, e.g.
  [stiffness]
  distribution = \"normal\"   # or \"uniform\" (spread = half-width)
  spread = 0.1              # relative for stiffness, motor_damping, motor_inertia, gear_ratio,
  bias = 0.0                #   payload_mass, payload_inertia, base_mass, base_inertia; absolute
                            #   for link_damping (N m s/rad), payload_com, mount_position (m),
                            #   mount_angle (rad)
Writes into --out: robustness.json (percentiles per command, trials that saturated, sensitivity
table; with --drive coupled-feedback the loop's check on the planning model and on every trial's
plant), trials.csv (one row per trial and command), histograms.svg, envelope.svg. The draws
depend on --seed and the trial alone: runs with different --drive see the same plants.")]
pub struct Args {
    /// Scenario file (TOML); the plan's own (PLAN/scenario.toml) when omitted. A scenario that
    /// differs from the plan's (or the fixed-base plan's) is refused unless --other-scenario is
    /// given.
    pub scenario: Option<PathBuf>,
    /// Plan folder written by `flextraj plan` (its feedforward and the naive command are run).
    #[arg(long, value_name = "DIR")]
    pub plan: PathBuf,
    /// A plan made for a fixed base (`flextraj plan --base fixed`), run as the base-unaware
    /// command.
    #[arg(long, value_name = "DIR")]
    pub fixed_base_plan: Option<PathBuf>,
    /// Uncertainty file (TOML).
    #[arg(long, value_name = "FILE")]
    pub uncertainty: PathBuf,
    /// Number of trials.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub trials: usize,
    /// Seed of the draws.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Time simulated after the end of the motion, s.
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0)]
    pub settle: f64,
    /// Base mode; the plan's when omitted.
    #[arg(long, value_parser = crate::values::named::<flextraj::scenario::BaseMode>())]
    pub base: Option<BaseMode>,
    /// How the motors follow the commands.
    #[arg(long, value_enum, default_value_t = RobustDrive::Position)]
    pub drive: RobustDrive,
    /// The motor loop of --drive loop.
    #[command(flatten)]
    pub control: LoopArgs,
    /// The design of --drive coupled-feedback.
    #[command(flatten)]
    pub feedback: FeedbackArgs,
    /// Run plans made from another scenario than the one given on it (e.g. to see how a plan
    /// fares on a different robot).
    #[arg(long, requires = "scenario")]
    pub other_scenario: bool,
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs `flextraj robustness`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.drive != RobustDrive::Loop {
        args.control.refuse_without_loop(args.drive.as_str())?;
    }
    if args.drive != RobustDrive::CoupledFeedback {
        args.feedback
            .refuse_without_feedback(args.drive.as_str(), "coupled-feedback")?;
    }
    if args.trials > 0 {
        // (0 is the library's error: "trials = 0, expected ≥ 1")
        flextraj::limits::trials(args.trials, "--trials")?;
    }
    let (header, plan) = trajectory::read(&args.plan)?;
    let scenario = plan_scenario(
        &args.plan,
        &header,
        args.scenario.as_deref(),
        args.other_scenario,
    )?;
    crate::warn(&scenario);
    let uncertainty = Uncertainty::read(&args.uncertainty)?;
    let fixed = match &args.fixed_base_plan {
        Some(dir) => {
            let (fixed_header, fixed) = trajectory::read(dir)?;
            // The base-unaware plan must be of the same scenario, as the plan itself.
            if !args.other_scenario {
                if let Some(own) = provenance::read(dir)? {
                    if !provenance::same_scenario(&own, &scenario) {
                        bail!(
                            "fixed-base plan '{}' was made from scenario '{}' (its \
                             scenario.toml), not from '{}' of plan '{}'; pass --other-scenario \
                             with a SCENARIO to run them anyway",
                            dir.display(),
                            fixed_header.scenario,
                            scenario.name,
                            args.plan.display()
                        );
                    }
                } else if fixed_header.scenario != scenario.name {
                    bail!(
                        "fixed-base plan '{}' was made from scenario '{}', not from '{}' of plan \
                         '{}'",
                        dir.display(),
                        fixed_header.scenario,
                        scenario.name,
                        args.plan.display()
                    );
                }
            }
            Some((fixed, dir.as_path()))
        }
        None => None,
    };
    let options = CaseOptions {
        base: args.base,
        settle: args.settle,
        execution: match args.drive {
            RobustDrive::Position => Execution::Position,
            RobustDrive::Torque => Execution::Torque,
            RobustDrive::Loop => Execution::Loop(args.control.settings()),
            RobustDrive::CoupledFeedback => Execution::CoupledFeedback(args.feedback.settings()),
        },
    };
    let case = Case::from_plans(
        scenario.model.clone(),
        &plan,
        &args.plan,
        fixed.as_ref().map(|(p, dir)| (p, *dir)),
        options,
    )?;
    let bar = ProgressBar::new(args.trials as u64);
    bar.set_style(
        ProgressStyle::with_template("robustness {bar:40} {pos}/{len} trials (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let outcome = robustness(&case, &uncertainty, args.trials, args.seed, &|| bar.inc(1))?;
    bar.finish_and_clear();

    let mut inputs = vec![args.plan.as_path(), args.uncertainty.as_path()];
    inputs.extend(args.fixed_base_plan.as_deref());
    inputs.extend(args.scenario.as_deref());
    write_robustness_folder(&args.out, &outcome, &scenario, &inputs)?;
    eprintln!(
        "robustness: {} trials in {:.1} s ({} base, seed {}, drive {})",
        outcome.trials,
        outcome.wall_time_s,
        outcome.base,
        outcome.seed,
        args.drive.as_str()
    );
    eprintln!(
        "{:<12} {:>24} {:>24} {:>20} {:>16} {:>22}",
        "command",
        "tracking p50/p95 (rad)",
        "residual p50/p95 (rad)",
        "peak τ_m p95 (N m)",
        "of limit p95/max",
        "base drift p95 (rad)"
    );
    for c in &outcome.commands {
        eprintln!(
            "{:<12} {:>11.3e}/{:<12.3e} {:>11.3e}/{:<12.3e} {:>20.3} {:>7.1}%/{:<7.1}% {:>22.3e}",
            c.name,
            c.tracking.p50,
            c.tracking.p95,
            c.residual.p50,
            c.residual.p95,
            c.peak_torque.p95,
            100.0 * c.peak_torque_ratio.p95,
            100.0 * c.peak_torque_ratio.max,
            c.base_drift.p95
        );
    }
    if let Some(l) = &outcome.loop_check {
        let at = |c: &flextraj::sim::LoopCheck| {
            format!(
                "{:.6} ({:.6} / {:.6} at {} / {} of the gain)",
                c.spectral_radius,
                c.spectral_radius_at_margin[0],
                c.spectral_radius_at_margin[1],
                c.gain_margin[0],
                c.gain_margin[1]
            )
        };
        eprintln!(
            "coupled feedback designed at ε = {} rad{}: spectral radius {} on the planning model, \
             worst over the trials' plants {}; unstable on {} plants, without the margin on {}",
            l.tolerance,
            l.integral_time
                .map_or(String::new(), |t| format!(", T_i = {t} s")),
            at(&l.nominal),
            at(&l.worst),
            l.unstable,
            l.without_margin
        );
        if l.unstable > 0 {
            eprintln!(
                "warning: the coupled feedback designed on the planning model is unstable on {} \
                 of the {} trials' plants (linearised)",
                l.unstable, outcome.trials
            );
        }
    }
    for c in outcome.commands.iter().filter(|c| c.saturated > 0) {
        eprintln!(
            "warning: {} saturated the motor torque in {} of {} trials (the loop was then not the \
             one designed)",
            c.name, c.saturated, outcome.trials
        );
    }
    // Diverged trials are a status the exit code carries: the table is written, with NaN
    // figures for them.
    let failed: Vec<String> = outcome
        .commands
        .iter()
        .filter(|c| c.diverged > 0)
        .map(|c| {
            format!(
                "{} diverged in {} of {} trials",
                c.name, c.diverged, outcome.trials
            )
        })
        .collect();
    if outcome
        .commands
        .iter()
        .all(|c| c.diverged == outcome.trials)
    {
        bail!(
            "no trial completed ({}); the table is written to '{}' (no figures)",
            failed.join(", "),
            args.out.display()
        );
    }
    for f in &failed {
        eprintln!("warning: {f} (their rows in trials.csv are NaN)");
    }
    if let Some(worst) = outcome.sensitivity.first() {
        eprintln!(
            "largest one-at-a-time effect on the feedforward tracking: {} -> {}",
            worst.parameter.name(),
            args.out.display()
        );
    }
    Ok(())
}
