//! `flextraj robustness`: seeded Monte Carlo of a plan's commands on plants that differ from
//! the planning model, written as `robustness.json`, `trials.csv` and figures.

use crate::simulate::LoopArgs;
use flextraj::io::{csv_text, json_text, trajectory, FolderKind, OutputFolder};
use flextraj::plan::Plan;
use flextraj::robustness::{figures, robustness, Case, CaseCommand, Execution, Uncertainty};
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::{Hold, Sampled, SimError};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::DMatrix;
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
    #[arg(long, value_parser = crate::values::base_mode())]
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

fn command(
    name: &str,
    q_m: Sampled,
    reference: Sampled,
    feedforward: Sampled,
    plan: &Plan,
) -> CaseCommand {
    CaseCommand {
        name: name.into(),
        q_m0: nalgebra::DVector::from_column_slice(&plan.q_m[..plan.n]),
        q_m,
        reference,
        feedforward,
    }
}

/// Runs `flextraj robustness`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = Scenario::load(args.scenario.as_deref())?;
    let model = scenario.model.clone();
    let (_, plan) = trajectory::read(&args.plan)?;
    let n = model.dof();
    if plan.n != n {
        return Err(SimError::PlanMismatch {
            dir: args.plan.clone(),
            message: format!(
                "{} joints, but scenario '{}' has {n}",
                plan.n, scenario.name
            ),
        }
        .into());
    }
    let uncertainty = Uncertainty::read(&args.uncertainty)?;
    let gear: Vec<f64> = model.drives().iter().map(|d| d.gear_ratio).collect();
    let zero = Sampled::new(
        "no feedforward",
        plan.period(),
        DMatrix::zeros(n, 1),
        Hold::Zoh,
    )?;
    let naive = plan.naive_command(&gear, Hold::Zoh)?;
    let mut commands = vec![
        command(
            "feedforward",
            plan.motor_position_command(Hold::Zoh)?,
            plan.motor_angle_reference()?,
            plan.motor_torque_command(Hold::Zoh)?,
            &plan,
        ),
        CaseCommand {
            q_m0: naive_start(&plan, &gear),
            ..command("naive", naive.clone(), naive, zero, &plan)
        },
    ];
    if let Some(dir) = &args.fixed_base_plan {
        let (_, fixed) = trajectory::read(dir)?;
        if fixed.base_mode != BaseMode::Fixed || fixed.q.len() != plan.q.len() {
            return Err(SimError::PlanMismatch {
                dir: dir.clone(),
                message:
                    "--fixed-base-plan expects a plan of the same motion made with --base fixed"
                        .into(),
            }
            .into());
        }
        commands.push(command(
            "fixed-base",
            fixed.motor_position_command(Hold::Zoh)?,
            fixed.motor_angle_reference()?,
            fixed.motor_torque_command(Hold::Zoh)?,
            &fixed,
        ));
    }
    let case = Case {
        model,
        base: args.base.unwrap_or(plan.base_mode),
        commands,
        desired: plan.matrix(&plan.q),
        q0: nalgebra::DVector::from_column_slice(&plan.q[..n]),
        motion_end: plan.duration,
        settle: args.settle,
        execution: match args.drive {
            RobustDrive::Position => Execution::Position,
            RobustDrive::Loop => Execution::Loop(args.control.settings()),
        },
    };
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
    let folder = OutputFolder::begin(&args.out, FolderKind::Robustness, &inputs)?;
    folder.file("robustness.json", json_text(&outcome).as_bytes())?;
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
    let names: Vec<&str> = outcome.commands.iter().map(|c| c.name.as_str()).collect();
    let mut rows = Vec::new();
    for (k, r) in outcome.per_trial.iter().enumerate() {
        for (ci, m) in r.iter().enumerate() {
            rows.push(vec![
                k as f64,
                ci as f64,
                m.tracking,
                m.residual,
                m.peak_torque,
                m.base_drift,
            ]);
        }
    }
    let mut csv = format!(
        "# command index: {}\n",
        names
            .iter()
            .enumerate()
            .map(|(i, n)| format!("{i} = {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    csv.push_str(&csv_text(&header, rows.into_iter()));
    folder.file("trials.csv", csv.as_bytes())?;
    for (name, figure) in figures(&outcome) {
        folder.file(
            &format!("{name}.svg"),
            flextraj::plot::to_svg_string(&figure)?.as_bytes(),
        )?;
    }
    for (name, bytes) in flextraj::io::provenance::files(&scenario)? {
        folder.file(&name, &bytes)?;
    }
    folder.commit()?;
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

/// The naive command's motor angles at t = 0: N q_d(0).
fn naive_start(plan: &Plan, gear: &[f64]) -> nalgebra::DVector<f64> {
    let mut q = nalgebra::DVector::from_column_slice(&plan.q[..plan.n]);
    for (x, n) in q.iter_mut().zip(gear) {
        *x *= n;
    }
    q
}
