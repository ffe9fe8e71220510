//! `flextraj compare`: the two comparisons of the paper's section 6.1 on one scenario at its η —
//! fixed base, naive vs feedforward command (Fig. 5); free base, the base-unaware (fixed-base)
//! feedforward vs the free-floating one (Fig. 6) — simulated and printed as a table.

use flextraj::io::write_compare_folder;
use flextraj::scenario::Scenario;
use flextraj::study::{self, CompareOptions};
use std::path::PathBuf;

/// Arguments of `flextraj compare`.
#[derive(clap::Args)]
#[command(after_help = "\
Writes into --out: plan-fixed/ and plan-free/ (as `flextraj plan`), and one simulate folder per
row of the table (fixed-naive/, fixed-feedforward/, free-fixed-base/, free-feedforward/),
compare.json with the table, the scenario copy and manifest.json. The folder is written whole:
a failed run leaves the previous one as it was.")]
pub struct Args {
    /// Scenario file (TOML); the built-in case study when omitted.
    pub scenario: Option<PathBuf>,
    /// Time simulated after the end of the motion, s.
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 30.0,
        allow_hyphen_values = true
    )]
    pub settle: f64,
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR", default_value = "out/compare")]
    pub out: PathBuf,
}

/// Runs `flextraj compare`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = Scenario::load(args.scenario.as_deref())?;
    crate::warn(&scenario);
    let options = CompareOptions {
        settle: args.settle,
        out: args.out.clone(),
    };
    let comparison = study::compare(&scenario, &options, &mut |_| {})?;
    let inputs: Vec<&std::path::Path> = args.scenario.as_deref().into_iter().collect();
    write_compare_folder(&args.out, &comparison, &scenario, &inputs)?;
    println!(
        "{:<11} {:<36} {:>14} {:>14} {:>14}",
        "base", "command", "max err (rad)", "after (rad)", "residual (rad)"
    );
    let or_dash = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3e}"));
    for row in &comparison.summary.rows {
        println!(
            "{:<11} {:<36} {:>14.3e} {:>14} {:>14}",
            row.base,
            row.command,
            row.max_error_during,
            or_dash(row.max_error_after),
            or_dash(row.residual_vibration)
        );
    }
    // A diverged row is written and printed like the others, and the command fails, as
    // `simulate` does for a diverged run.
    let diverged: Vec<String> = comparison
        .summary
        .rows
        .iter()
        .zip(&comparison.rows)
        .filter_map(|(row, r)| {
            r.outcome
                .divergence()
                .map(|m| format!("{} / {}: {m}", row.base, row.command))
        })
        .collect();
    if !diverged.is_empty() {
        anyhow::bail!(
            "{} (compare.json and every row's folder are written)",
            diverged.join("; ")
        );
    }
    Ok(())
}
