//! `flextraj sweep`: many optimisations or plans of one scenario over a grid or a random sample
//! of its fields (see `flextraj::sweep` for the SWEEP.toml format), written as one table and a
//! figure.

use anyhow::{bail, Context};
use flextraj::io::{ensure_dir, write_atomic};
use flextraj::sweep::{figure, RunOptions, Status, Sweep, SweepProgress};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `flextraj sweep`.
#[derive(clap::Args)]
#[command(after_help = "\
Writes into --out:
  sweep.csv   one row per point: point id, the swept fields, status, T_f (with
              time_law = \"free\": the free-form law's, then T_f_bounded_snap, the bounded-snap
              optimum it started from), eta_v..eta_s, worst_ratio, binding (quantity:name),
              wall_time_s, reason (points without a plan). Rows are appended as points
              finish; run the same command again to resume an interrupted sweep (the progress
              bar then counts the missing points only). Complete tables are sorted by point id.
  sweep.png   T_f against each swept field (also sweep.svg).")]
pub struct Args {
    /// Sweep file (TOML): the base scenario, the fields and their values, what to run.
    pub sweep: PathBuf,
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Worker threads; one per core when omitted (or RAYON_NUM_THREADS).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Run at most N of the missing points, then stop (the table stays resumable).
    #[arg(long, value_name = "N")]
    pub limit: Option<usize>,
}

/// Runs `flextraj sweep`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let sweep = Sweep::load(&args.sweep)?;
    ensure_dir(&args.out)?;
    let table = args.out.join("sweep.csv");
    // The bar counts the points computed in this run only (a resumed sweep's rows read back
    // are named in its message), so that its rate and time left are this run's.
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} sweep [{bar:30}] {pos}/{len} points run{msg}, {eta} left",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let options = RunOptions {
        threads: args.threads,
        limit: args.limit,
    };
    let on_progress = |p: &SweepProgress<'_>| {
        if p.row.is_none() {
            bar.set_length(p.to_run as u64);
            if p.resumed > 0 {
                bar.set_message(format!(" ({} read back)", p.resumed));
            }
        }
        bar.set_position(p.finished as u64);
    };
    let result = sweep.run(Some(&table), &options, &on_progress);
    let t = result?;
    bar.finish_and_clear();
    let planned = t.rows.iter().filter(|r| r.status.planned()).count();
    let infeasible = t
        .rows
        .iter()
        .filter(|r| r.status == Status::Infeasible)
        .count();
    // A figure needs a planned point: a sweep whose every point failed still has its table,
    // with each point's reason, and says so.
    if t.complete && planned > 0 {
        let fig = figure(&sweep, &t.rows);
        let png = flextraj::plot::to_png_bytes(&fig).context("sweep figure")?;
        write_atomic(&args.out.join("sweep.png"), &png)?;
        let svg = flextraj::plot::to_svg_string(&fig).context("sweep figure")?;
        write_atomic(&args.out.join("sweep.svg"), svg.as_bytes())?;
    }
    eprintln!(
        "sweep: {} of {} points ({} read back), {planned} planned, {infeasible} infeasible, {} other, {:.1} s{} -> {}",
        t.rows.len(),
        sweep.points().len(),
        t.resumed,
        t.rows.len() - planned - infeasible,
        started.elapsed().as_secs_f64(),
        if t.complete { "" } else { "; incomplete: run again to resume" },
        args.out.display()
    );
    if planned == 0 && !t.rows.is_empty() {
        let first = &t.rows[0];
        bail!(
            "no point of the sweep has a plan ({} points; point {}: {}: {}); see the reason of \
             each point in '{}' (no figure written)",
            t.rows.len(),
            first.point,
            first.status.key(),
            first.reason,
            table.display()
        );
    }
    Ok(())
}
