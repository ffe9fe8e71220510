//! `flextraj optimize`: the shortest η of a scenario under its limits (paper eq. 19), written as
//! `trajectory.csv` (the plan at that η, as `flextraj plan` writes it) and `summary.json`.

use anyhow::{bail, Context};
use flextraj::feedforward::Feedforward;
use flextraj::optimize::constraints::Constraints;
use flextraj::optimize::free::{optimize_free, FreeSettings, FreeSolution};
use flextraj::optimize::{optimize, Problem, Progress, Settings, Solution, Stage};
use flextraj::profile::Kind;
use flextraj::scenario::{BaseMode, Scenario, ScenarioFile};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{json, Value};
use std::path::PathBuf;
use std::time::Instant;

use super::plan::{peaks_json, write_outputs, write_time_law};

/// Which family of time laws to optimise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TimeLawFamily {
    /// The bounded-snap profile of η = [v, a, j, s] (paper eq. 19).
    BoundedSnap,
    /// A free-form law: piecewise-constant snap on M equal intervals, warm-started from the
    /// bounded-snap optimum.
    Free,
}

/// Arguments of `flextraj optimize`.
#[derive(clap::Args)]
#[command(after_help = "\
Writes into --out:
  trajectory.csv  the plan at the optimal eta, in the format of `flextraj plan`
  summary.json    T_f and eta of the result and of the initial guess (the scenario's eta), the
                  gain (%), each binding constraint (joint or component, time, value, limit),
                  all continuous-time peaks, the discrete motor-model check at the samples, the
                  solver status, iterations, constraint evaluations and wall time; with
                  --time-law free also the bounded-snap optimum it started from.
  timelaw.json    the exact time law: breakpoints and, per piece, [λ, λ̇, λ̈, λ⃛] at its start
                  and its snap (read back by `flextraj plan --time-law`).")]
pub struct Args {
    /// Scenario file (TOML); the built-in case study when omitted.
    pub scenario: Option<PathBuf>,
    /// Base mode; the scenario's when omitted.
    #[arg(long, value_enum)]
    pub base: Option<BaseMode>,
    /// Motor control rate, Hz, for the plan and the sampled check; the scenario's when omitted.
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// Safety margin: percent of every limit held in reserve (replaces the scenario's
    /// limits.margin).
    #[arg(long, value_name = "PCT")]
    pub margin: Option<f64>,
    /// Profile family; the scenario's when omitted.
    #[arg(long)]
    pub kind: Option<Kind>,
    /// Nelder–Mead runs besides the one from the scenario's η (more searches more widely).
    #[arg(long, value_name = "N")]
    pub starts: Option<usize>,
    /// Offset into the sequence of screened shapes.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Time-law family: the bounded-snap profile of η, or a free-form law.
    #[arg(long, value_enum, default_value_t = TimeLawFamily::BoundedSnap)]
    pub time_law: TimeLawFamily,
    /// Snap intervals M of the free-form law (--time-law free); none may be shorter than one
    /// control period.
    #[arg(long, value_name = "M", default_value_t = 300)]
    pub intervals: usize,
    /// Shortest snap phase of the bounded-snap optimum, in control periods (0: no bound).
    #[arg(long, value_name = "K", default_value_t = 0.0)]
    pub min_snap_periods: f64,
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
    if !(args.min_snap_periods.is_finite() && args.min_snap_periods >= 0.0) {
        bail!(
            "--min-snap-periods {}: expected a finite number of control periods ≥ 0",
            args.min_snap_periods
        );
    }
    if args.time_law == TimeLawFamily::Free && args.intervals == 0 {
        bail!("--intervals 0: expected at least 1 snap interval");
    }
    let mut settings = Settings {
        kind,
        rate,
        seed: args.seed,
        min_snap_periods: args.min_snap_periods,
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
    if args.time_law == TimeLawFamily::Free {
        bar.set_message(format!(
            "free-form law on {} intervals from T_f {:.4} s",
            args.intervals, solution.duration
        ));
        let free_settings = FreeSettings {
            intervals: args.intervals,
            rate,
            ..FreeSettings::default()
        };
        let free_started = Instant::now();
        let free = optimize_free(&problem, &free_settings, &solution.profile)?;
        let free_seconds = free_started.elapsed().as_secs_f64();
        bar.finish_and_clear();
        let mut summary = free_summary(&scenario, base, &constraints, &free, free_seconds);
        summary["bounded_snap"] =
            self::summary(&scenario, base, &constraints, &settings, &solution, started);
        summary["gain_over_bounded_snap_percent"] =
            json!(100.0 * (solution.duration - free.duration) / solution.duration);
        summary["wall_time_s"] = json!(started.elapsed().as_secs_f64());
        write_outputs(&args.out, &free.plan, &summary)?;
        write_time_law(&args.out, &free.profile)?;
        let binding = &constraints.channels()[free.worst.channel];
        eprintln!(
            "optimize: free-form T_f = {:.4} s on {} intervals (bounded-snap {:.4} s, gain {:.1} %), \
             {} base, binding {} of '{}', {} -> {}",
            free.duration,
            free.intervals,
            solution.duration,
            100.0 * (solution.duration - free.duration) / solution.duration,
            base,
            binding.quantity.key(),
            binding.name,
            if free.converged { "converged" } else { "iteration budget exhausted" },
            args.out.display()
        );
        return Ok(());
    }
    bar.finish_and_clear();

    let summary = summary(&scenario, base, &constraints, &settings, &solution, started);
    write_outputs(&args.out, &solution.plan, &summary)?;
    write_time_law(&args.out, &solution.profile)?;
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

/// summary.json of a free-form solution (the bounded-snap one is added by the caller).
fn free_summary(
    scenario: &Scenario,
    base: BaseMode,
    constraints: &Constraints,
    s: &FreeSolution,
    seconds: f64,
) -> Value {
    let (peaks_v, binding) = peaks_json(scenario, &s.peaks, &scenario.limits);
    let n = constraints.dof();
    let sampled_limit = constraints.channels()[s.sampled.joint.min(n - 1)].limit;
    json!({
        "scenario": scenario.name,
        "base_mode": base,
        "joints": scenario.joint_names,
        "time_law": "free",
        "profile_kind": Kind::Free,
        "rate": s.plan.rate,
        "T_f": s.duration,
        "intervals": s.intervals,
        "interval_s": s.duration / s.intervals as f64,
        "warm_start": {
            "description": "the bounded-snap optimum projected on the grid (node jerks differenced into interval snaps), at its largest feasible speed on the check points",
            "T_f_bounded_snap": s.warm_duration,
            "T_f_projected": s.projected_duration,
        },
        "T_f_check_points": s.checked_duration,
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
        "status": if s.converged { "converged" } else { "budget_exhausted" },
        "iterations": s.iterations,
        "accepted_steps": s.accepted,
        "constraint_evaluations": {
            "check_point_sweeps": s.evaluations.check_points,
            "linearisations": s.evaluations.linearisations,
            "exact": s.evaluations.exact,
            "sampled": s.evaluations.sampled,
        },
        "lp_time_s": s.lp_seconds,
        "free_time_s": seconds,
        "limits": scenario.limits,
    })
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
        "min_snap_periods": settings.min_snap_periods,
        "shortest_snap_phase_s": flextraj::optimize::shortest_snap_phase(&s.profile),
        "runs": runs,
        "limits": scenario.limits,
        "wall_time_s": started.elapsed().as_secs_f64(),
    })
}
