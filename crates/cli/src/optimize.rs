//! `flextraj optimize`: the shortest η of a scenario under its limits (paper eq. 19), written as
//! `trajectory.csv` (the plan at that η, as `flextraj plan` writes it) and `summary.json`.

use flextraj::io::{write_plan_folder, FolderKind};
use flextraj::optimize::{Progress, Solution, Stage};
use flextraj::profile::Kind;
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::study::{self, OptimizeOptions, TimeLawFamily};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// Arguments of `flextraj optimize`.
#[derive(clap::Args)]
#[command(after_help = "\
Writes into --out:
  trajectory.csv  the plan at the optimal eta, in the format of `flextraj plan`
  summary.json    T_f and eta of the result and of the initial guess (the scenario's eta), the
                  gain (%), each binding constraint (joint or component, time, value, limit),
                  all continuous-time peaks, the discrete motor-model check at the samples, the
                  solver status, iterations, constraint evaluations and wall time; with
                  --time-law free, the free-form law's figures and the bounded-snap optimum it
                  started from under bounded_snap.
  timelaw.json    the exact time law: breakpoints and, per piece, [λ, λ̇, λ̈, λ⃛] at its start
                  and its snap.
  scenario.toml   the scenario as used, margin applied (and its model file when not built in)
  manifest.json   which command wrote the folder, and its files.")]
pub struct Args {
    /// Scenario file (TOML); the built-in case study when omitted.
    pub scenario: Option<PathBuf>,
    /// Base mode; the scenario's when omitted.
    #[arg(long, value_parser = crate::values::named::<flextraj::scenario::BaseMode>())]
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
    /// Time-law family: the bounded-snap profile of η, or a free-form law (piecewise-constant
    /// snap on --intervals equal intervals) warm-started from the bounded-snap optimum.
    #[arg(long, value_parser = crate::values::named::<flextraj::study::TimeLawFamily>(), default_value = "bounded-snap")]
    pub time_law: TimeLawFamily,
    /// Snap intervals M of the free-form law; none may be shorter than one control period.
    #[arg(long, value_name = "M", default_value_t = 300)]
    pub intervals: usize,
    /// Shortest snap phase of the bounded-snap optimum, in control periods (0: no bound).
    #[arg(
        long,
        value_name = "K",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub min_snap_periods: f64,
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs `flextraj optimize`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = Scenario::load(args.scenario.as_deref())?;
    crate::warn(&scenario);
    let options = OptimizeOptions {
        base: args.base,
        rate: args.rate,
        margin: args.margin,
        kind: args.kind,
        starts: args.starts,
        seed: args.seed,
        min_snap_periods: args.min_snap_periods,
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
    if args.time_law == TimeLawFamily::Free {
        let outcome =
            study::optimize_free_law(&scenario, &options, args.intervals, &mut on_progress);
        bar.finish_and_clear();
        let outcome = outcome?;
        write_folder(
            &args,
            &outcome.warnings,
            &outcome.solution.plan,
            &outcome.solution.profile,
            &outcome.summary,
            &outcome.scenario,
        )?;
        let (s, b) = (&outcome.solution, &outcome.bounded_snap);
        let binding = &outcome.constraints.channels()[s.worst.channel];
        eprintln!(
            "optimize: free-form T_f = {:.4} s on {} intervals (bounded-snap {:.4} s, gain {:.1} %), \
             {} base, binding {} of '{}', {} -> {}",
            s.duration,
            s.intervals,
            b.duration,
            outcome.summary.gain_over_bounded_snap_percent,
            outcome.summary.base_mode,
            binding.quantity.key(),
            binding.name,
            outcome.summary.status,
            args.out.display()
        );
        return Ok(());
    }
    let outcome = match study::optimize(&scenario, &options, &mut on_progress) {
        Ok(o) => o,
        Err(e) => {
            bar.finish_and_clear();
            return Err(e.into());
        }
    };
    bar.finish_and_clear();
    write_folder(
        &args,
        &outcome.warnings,
        &outcome.solution.plan,
        &outcome.solution.profile,
        &outcome.summary,
        &outcome.scenario,
    )?;
    let solution = &outcome.solution;
    let binding = &outcome.constraints.channels()[solution.worst.channel];
    eprintln!(
        "optimize: T_f = {:.4} s (η₀: {:.4} s, gain {:.1} %), {} base, binding {} of '{}', {} -> {}",
        solution.duration,
        solution.initial.duration,
        solution.gain_percent,
        outcome.summary.base_mode,
        binding.quantity.key(),
        binding.name,
        format_status(solution),
        args.out.display()
    );
    Ok(())
}

/// Prints the optimisation's notes and writes its folder (either time law).
fn write_folder(
    args: &Args,
    warnings: &[String],
    plan: &flextraj::plan::Plan,
    law: &flextraj::profile::Profile,
    summary: &impl serde::Serialize,
    scenario: &Scenario,
) -> anyhow::Result<()> {
    for w in warnings {
        eprintln!("note: {w}");
    }
    let inputs: Vec<&std::path::Path> = args.scenario.as_deref().into_iter().collect();
    write_plan_folder(
        &args.out,
        FolderKind::Optimize,
        plan,
        law,
        summary,
        scenario,
        &inputs,
    )?;
    Ok(())
}

fn format_status(s: &Solution) -> &'static str {
    match s.status {
        flextraj::optimize::Status::Converged => "converged",
        flextraj::optimize::Status::BudgetExhausted => "budget exhausted",
    }
}
