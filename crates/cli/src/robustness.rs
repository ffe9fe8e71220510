//! `flextraj robustness`: seeded Monte Carlo of a plan's commands on plants that differ from
//! the planning model, written as `robustness.json`, `trials.csv` and figures.

use crate::simulate::LoopArgs;
use flextraj::io::{trajectory, write_robustness_folder};
use flextraj::robustness::{robustness, Case, CaseOptions, Execution, Uncertainty};
use flextraj::scenario::{BaseMode, Scenario};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// How the commands are executed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RobustDrive {
    /// Motor angles follow the command exactly.
    Position,
    /// Through the motor loop (see `flextraj simulate --drive loop`).
    Loop,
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
Writes into --out: robustness.json (percentiles per command, sensitivity table), trials.csv (one
row per trial and command), histograms.svg, envelope.svg.")]
pub struct Args {
    /// Scenario file (TOML); the built-in case study when omitted.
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
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs `flextraj robustness`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = Scenario::load(args.scenario.as_deref())?;
    let (_, plan) = trajectory::read(&args.plan)?;
    let uncertainty = Uncertainty::read(&args.uncertainty)?;
    let fixed = match &args.fixed_base_plan {
        Some(dir) => Some((trajectory::read(dir)?.1, dir.as_path())),
        None => None,
    };
    let options = CaseOptions {
        base: args.base,
        settle: args.settle,
        execution: match args.drive {
            RobustDrive::Position => Execution::Position,
            RobustDrive::Loop => Execution::Loop(args.control.settings()),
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
        "robustness: {} trials in {:.1} s ({} base, seed {})",
        outcome.trials, outcome.wall_time_s, outcome.base, outcome.seed
    );
    eprintln!(
        "{:<12} {:>24} {:>24} {:>20} {:>22}",
        "command",
        "tracking p50/p95 (rad)",
        "residual p50/p95 (rad)",
        "peak τ_m p95 (N m)",
        "base drift p95 (rad)"
    );
    for c in &outcome.commands {
        eprintln!(
            "{:<12} {:>11.3e}/{:<12.3e} {:>11.3e}/{:<12.3e} {:>20.3} {:>22.3e}",
            c.name,
            c.tracking.p50,
            c.tracking.p95,
            c.residual.p50,
            c.residual.p95,
            c.peak_torque.p95,
            c.base_drift.p95
        );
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
