//! `flextraj optimize`: the shortest η of a scenario under its limits (paper eq. 19), written as
//! `trajectory.csv` (the plan at that η, as `flextraj plan` writes it) and `summary.json`.

use anyhow::{bail, Context};
use flextraj::feedforward::Feedforward;
use flextraj::optimize::constraints::Constraints;
use flextraj::optimize::{optimize, Problem, Progress, Settings, Solution, Stage};
use flextraj::profile::Kind;
use flextraj::scenario::{BaseMode, Scenario, ScenarioFile};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{json, Value};
use std::path::PathBuf;
use std::time::Instant;

use super::plan::{peaks_json, write_outputs};

/// Arguments of `flextraj optimize`.
#[derive(clap::Args)]
#[command(after_help = "\
Writes into --out:
  trajectory.csv  the plan at the optimal eta, in the format of `flextraj plan`
  summary.json    T_f and eta of the result and of the initial guess (the scenario's eta), the
                  gain (%), each binding constraint (joint or component, time, value, limit),
                  all continuous-time peaks, the discrete motor-model check at the samples, the
                  solver status, iterations, constraint evaluations and wall time.")]
pub struct Args {
    /// Scenario file (TOML); the built-in case study when omitted.
    pub scenario: Option<PathBuf>,
    /// Base mode; the scenario's when omitted.
    #[arg(long, value_enum)]
    pub base: Option<BaseMode>,
    /// Motor control rate, Hz, for the plan and the sampled check; the scenario's when omitted.
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub rate: Option<f64>,
    /// Safety margin: percent of every limit held in reserve (replaces the scenario's
    /// limits.margin).
    #[arg(long, value_name = "PCT", allow_hyphen_values = true)]
    pub margin: Option<f64>,
    /// Profile family; the scenario's when omitted.
    #[arg(long)]
    pub kind: Option<Kind>,
    /// Nelder–Mead runs besides the one from the scenario's η (more searches more widely).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub starts: Option<usize>,
    /// Offset into the sequence of screened shapes.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Loads the scenario with the margin override applied.
fn load(args: &Args) -> anyhow::Result<Scenario> {
    let (mut file, origin) = ScenarioFile::load(args.scenario.as_deref())?;
    if let Some(m) = args.margin {
        if !(m.is_finite() && (0.0..100.0).contains(&m)) {
            bail!("--margin {m}: expected a percentage in [0, 100)");
        }
        file.limits.margin = m;
    }
    Ok(Scenario::build(file, origin)?)
}

/// Runs `flextraj optimize`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let scenario = load(&args)?;
    let base = args.base.unwrap_or(scenario.base_mode);
    let kind = args.kind.unwrap_or(scenario.profile_kind);
    let rate = args.rate.unwrap_or(scenario.rate);
    if !(rate.is_finite() && rate > 0.0) {
        bail!("--rate {rate}: expected a finite rate > 0 Hz");
    }
    let constraints = Constraints::new(&scenario.limits, &scenario.joint_names, base)
        .with_context(|| format!("scenario '{}'", scenario.name))?;
    if base != BaseMode::Controlled
        && (scenario.limits.base_torque.is_some() || scenario.limits.base_force.is_some())
    {
        eprintln!(
            "note: base wrench limits apply to a controlled base only; ignored for a {base} base"
        );
    }
    let ff = Feedforward::new(&scenario.model, &scenario.path, base)?;
    let mut settings = Settings {
        kind,
        rate,
        seed: args.seed,
        ..Settings::default()
    };
    if let Some(s) = args.starts {
        settings.starts = s;
    }
    let problem = Problem {
        feedforward: &ff,
        constraints: &constraints,
        initial: scenario.eta,
    };

    let bar = ProgressBar::new(1);
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} [{bar:30}] {pos}/{len} evaluations")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut on_progress = |p: &Progress| {
        bar.set_length(p.budget as u64);
        bar.set_position(p.evaluations as u64);
        let stage = match p.stage {
            Stage::Screening => "screening".to_string(),
            Stage::Search { run, runs } => format!("search {run}/{runs}"),
            Stage::Verification => "verification".to_string(),
        };
        bar.set_message(format!("{stage}, best T_f {:.4} s", p.best_duration));
    };
    let solution = optimize(&problem, &settings, &mut on_progress)?;
    bar.finish_and_clear();

    let summary = summary(&scenario, base, &constraints, &settings, &solution, started);
    write_outputs(&args.out, &solution.plan, &summary)?;
    let binding = &constraints.channels()[solution.worst.channel];
    eprintln!(
        "optimize: T_f = {:.4} s (η₀: {:.4} s, gain {:.1} %), {} base, binding {} of '{}', {} -> {}",
        solution.duration,
        solution.initial.duration,
        solution.gain_percent,
        base,
        binding.quantity.key(),
        binding.name,
        format_status(&solution),
        args.out.display()
    );
    Ok(())
}

fn format_status(s: &Solution) -> &'static str {
    match s.status {
        flextraj::optimize::Status::Converged => "converged",
        flextraj::optimize::Status::BudgetExhausted => "budget exhausted",
    }
}

/// summary.json of a solution.
fn summary(
    scenario: &Scenario,
    base: BaseMode,
    constraints: &Constraints,
    settings: &Settings,
    s: &Solution,
    started: Instant,
) -> Value {
    let (peaks_v, binding) = peaks_json(scenario, &s.peaks, &scenario.limits);
    let eta = |e: flextraj::profile::Limits| json!([e.v, e.a, e.j, e.s]);
    let n = constraints.dof();
    let sampled_limit = constraints.channels()[s.sampled.joint.min(n - 1)].limit;
    let runs: Vec<Value> = s
        .runs
        .iter()
        .map(|r| {
            json!({
                "start_shape": r.start.x,
                "shape": r.shape.x,
                "T_f_estimate": r.duration,
                "iterations": r.iterations,
                "converged": r.converged,
            })
        })
        .collect();
    json!({
        "scenario": scenario.name,
        "base_mode": base,
        "joints": scenario.joint_names,
        "profile_kind": settings.kind,
        "rate": settings.rate,
        "T_f": s.duration,
        "eta": eta(s.eta),
        "shape_space": s.shape.space,
        "shape": s.shape.x,
        "reached": s.profile.reached(),
        "initial": {
            "eta": eta(s.initial.eta),
            "profile_kind": s.initial.kind,
            "T_f": s.initial.duration,
            "worst_ratio": s.initial.worst.ratio,
            "within_limits": s.initial.worst.ratio <= 1.0,
        },
        "gain_percent": s.gain_percent,
        "worst_ratio": s.worst.ratio,
        "binding": binding,
        "peaks": peaks_v,
        "sampled_motor_model": {
            "description": "discrete-time motor model (paper eqs. 12-18) at the control samples, as in trajectory.csv of plan",
            "worst_ratio": s.sampled.ratio,
            "joint": scenario.joint_names.get(s.sampled.joint),
            "time": s.sampled.time,
            "torque": s.sampled.torque,
            "limit": sampled_limit,
        },
        "status": s.status,
        "iterations": s.iterations,
        "constraint_evaluations": {
            "estimated": s.evaluations.estimated,
            "exact": s.evaluations.exact,
            "sampled": s.evaluations.sampled,
        },
        "non_monotone_scale_searches": s.non_monotone,
        "runs": runs,
        "limits": scenario.limits,
        "wall_time_s": started.elapsed().as_secs_f64(),
    })
}
