//! `flextraj optimize`: the shortest η of a scenario under its limits (paper eq. 19), written as
//! `trajectory.csv` (the plan at that η, as `flextraj plan` writes it) and `summary.json`.

use flextraj::io::{write_plan_folder, FolderKind};
use flextraj::optimize::{Progress, Solution, Stage};
use flextraj::pathopt::PathSettings;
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
  With --path free, summary.json also holds the fixed path's optimum (fixed_path), the
  search (evaluations, generations, history) and the joint-limit margin, and scenario.toml
  holds the optimised path exactly as [path.bspline]: `flextraj plan DIR/scenario.toml
  --time-law DIR/timelaw.json` plans the same motion.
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
    /// Snap intervals M of the free-form law (default 300); none may be shorter than one
    /// control period. Only with --time-law free.
    #[arg(long, value_name = "M")]
    pub intervals: Option<usize>,
    /// Shortest snap phase of the bounded-snap optimum, in control periods (0: no bound).
    #[arg(
        long,
        value_name = "K",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub min_snap_periods: f64,
    /// Path: the scenario's fixed path, or a path of free shape (a clamped B-spline between
    /// the same end configurations, optimised with the free-form time law; implies
    /// --time-law free).
    #[arg(long, value_name = "PATH", default_value = "fixed", value_parser = ["fixed", "free"])]
    pub path: String,
    /// Control points of the free path's B-spline (the two ends fixed).
    #[arg(long, value_name = "N", default_value_t = PathSettings::default().control_points)]
    pub control_points: usize,
    /// Snap intervals of the inner solves during the free path's search.
    #[arg(long, value_name = "M", default_value_t = PathSettings::default().search_intervals)]
    pub search_intervals: usize,
    /// Most inner solves of the free path's search.
    #[arg(long, value_name = "N", default_value_t = PathSettings::default().max_evaluations)]
    pub path_evaluations: usize,
    /// First trust radius of the free path's control points, rad.
    #[arg(long, value_name = "RAD", default_value_t = PathSettings::default().step)]
    pub path_step: f64,
    /// With --path free: a goal pose of the payload (or of --goal-link) in the base frame
    /// instead of the scenario's last waypoint, position X,Y,Z in m; the end configuration may
    /// then move along the arm's self-motion.
    #[arg(long, allow_hyphen_values = true, value_name = "X,Y,Z")]
    pub goal_xyz: Option<String>,
    /// Orientation of the goal pose, roll-pitch-yaw in rad (default zeros).
    #[arg(long, allow_hyphen_values = true, value_name = "R,P,Y")]
    pub goal_rpy: Option<String>,
    /// The link the goal pose is of (default: the payload).
    #[arg(long, value_name = "NAME")]
    pub goal_link: Option<String>,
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
    if args.path == "free" {
        let intervals = args
            .intervals
            .unwrap_or(flextraj::optimize::free::FreeSettings::default().intervals);
        let settings = PathSettings {
            control_points: args.control_points,
            search_intervals: args.search_intervals,
            max_evaluations: args.path_evaluations,
            step: args.path_step,
            ..PathSettings::default()
        };
        let outcome = match &args.goal_xyz {
            None => study::optimize_free_path(
                &scenario,
                &options,
                intervals,
                &settings,
                &mut on_progress,
            ),
            Some(xyz) => {
                let three = |name: &str, v: Option<Vec<f64>>| -> anyhow::Result<[f64; 3]> {
                    let v = v.unwrap_or_else(|| vec![0.0; 3]);
                    <[f64; 3]>::try_from(v.as_slice())
                        .map_err(|_| anyhow::anyhow!("--{name}: {} values, expected 3", v.len()))
                };
                let goal = study::IkOptions {
                    link: args.goal_link.clone(),
                    xyz: three(
                        "goal-xyz",
                        crate::inspect::parse_vector("goal-xyz", Some(xyz))?,
                    )?,
                    rpy: three(
                        "goal-rpy",
                        crate::inspect::parse_vector("goal-rpy", args.goal_rpy.as_deref())?,
                    )?,
                    start: None,
                };
                study::optimize_free_path_to_pose(
                    &scenario,
                    &options,
                    intervals,
                    &settings,
                    &goal,
                    &mut on_progress,
                )
            }
        };
        bar.finish_and_clear();
        let outcome = outcome?;
        let s = &outcome.solution.free;
        write_folder(
            &args,
            &outcome.warnings,
            &s.plan,
            &s.profile,
            &outcome.summary,
            &outcome.scenario,
        )?;
        let binding = &outcome.fixed.constraints.channels()[s.worst.channel];
        let clearance = match &outcome.summary.clearance {
            Some(c) => match (
                c.start_margin,
                c.result_margin,
                c.result.pairs.iter().filter(|p| p.check).min_by(|a, b| {
                    (a.distance - a.clearance).total_cmp(&(b.distance - b.clearance))
                }),
            ) {
                (Some(before), Some(after), Some(p)) => format!(
                    ", closest checked pair '{}'–'{}' {:.4} m beyond its clearance (start path \
                     {:.4} m)",
                    p.a, p.b, after, before
                ),
                _ => String::new(),
            },
            None => String::new(),
        };
        eprintln!(
            "optimize: free path T_f = {:.4} s on {} intervals (fixed path {:.4} s, gain {:.1} %), \
             {} base, binding {} of '{}', {} inner solves{clearance} -> {}",
            s.duration,
            s.intervals,
            outcome.summary.t_f_fixed_path,
            outcome.summary.gain_over_fixed_path_percent,
            outcome.summary.base_mode,
            binding.quantity.key(),
            binding.name,
            outcome.summary.search.evaluations,
            args.out.display()
        );
        return Ok(());
    }
    if args.time_law != TimeLawFamily::Free {
        if let Some(m) = args.intervals {
            anyhow::bail!(
                "--intervals {m} is the number of snap intervals of the free-form law and has no \
                 effect on the bounded-snap optimum: pass --time-law free, or leave --intervals out"
            );
        }
    }
    if args.time_law == TimeLawFamily::Free {
        let intervals = args
            .intervals
            .unwrap_or(flextraj::optimize::free::FreeSettings::default().intervals);
        let outcome = study::optimize_free_law(&scenario, &options, intervals, &mut on_progress);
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
