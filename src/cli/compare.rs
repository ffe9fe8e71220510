//! `flextraj compare`: the two comparisons of the paper's section 6.1 on one scenario at its η —
//! fixed base, naive vs feedforward command (Fig. 5); free base, the base-unaware (fixed-base)
//! feedforward vs the free-floating one (Fig. 6) — simulated and printed as a table.

use crate::cli::{plan, simulate};
use anyhow::Context;
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::{Hold, SUMMARY_FILE};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Arguments of `flextraj compare`.
#[derive(clap::Args)]
#[command(after_help = "\
Writes into --out: plan-fixed/ and plan-free/ (as `flextraj plan`), and one simulate folder per
row of the table (fixed-naive/, fixed-feedforward/, free-fixed-base/, free-feedforward/), and
compare.json with the table.")]
pub struct Args {
    /// Scenario file (TOML); the built-in case study when omitted.
    pub scenario: Option<PathBuf>,
    /// Time simulated after the end of the motion, s.
    #[arg(long, value_name = "SECONDS", default_value_t = 30.0)]
    pub settle: f64,
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR", default_value = "out/compare")]
    pub out: PathBuf,
}

fn make_plan(scenario_path: Option<&Path>, base: BaseMode, out: &Path) -> anyhow::Result<()> {
    plan::run(plan::Args {
        scenario: scenario_path.map(Path::to_path_buf),
        eta: None,
        base: Some(base),
        rate: None,
        kind: None,
        out: out.to_path_buf(),
    })
}

fn simulate_row(
    scenario_path: Option<&Path>,
    plan_dir: &Path,
    command: simulate::CommandKind,
    base: BaseMode,
    settle: f64,
    out: &Path,
) -> anyhow::Result<Value> {
    simulate::run(simulate::Args {
        scenario: scenario_path.map(Path::to_path_buf),
        plan: plan_dir.to_path_buf(),
        command,
        drive: simulate::Drive::Position,
        hold: Hold::Zoh,
        settle,
        base: Some(base),
        substeps: None,
        control: Default::default(),
        out: out.to_path_buf(),
    })?;
    let path = out.join(SUMMARY_FILE);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    Ok(serde_json::from_str(&text)?)
}

/// Runs `flextraj compare`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = Scenario::load(args.scenario.as_deref())?;
    let sp = args.scenario.as_deref();
    let out = &args.out;
    make_plan(sp, BaseMode::Fixed, &out.join("plan-fixed"))?;
    make_plan(sp, BaseMode::Free, &out.join("plan-free"))?;
    use simulate::CommandKind::{Feedforward, FixedBase, Naive};
    let rows = [
        (
            "fixed base",
            "naive q_m = N q_d",
            "fixed-naive",
            "plan-fixed",
            Naive,
            BaseMode::Fixed,
        ),
        (
            "fixed base",
            "feedforward (eq. 7)",
            "fixed-feedforward",
            "plan-fixed",
            Feedforward,
            BaseMode::Fixed,
        ),
        (
            "free base",
            "fixed-base feedforward",
            "free-fixed-base",
            "plan-fixed",
            FixedBase,
            BaseMode::Free,
        ),
        (
            "free base",
            "free-floating feedforward (eq. 11)",
            "free-feedforward",
            "plan-free",
            Feedforward,
            BaseMode::Free,
        ),
    ];
    let mut table = Vec::new();
    println!(
        "{:<11} {:<36} {:>14} {:>14} {:>14}",
        "base", "command", "max err (rad)", "after (rad)", "residual (rad)"
    );
    for (base_name, command_name, dir, plan_dir, command, base) in rows {
        let s = simulate_row(
            sp,
            &out.join(plan_dir),
            command,
            base,
            args.settle,
            &out.join(dir),
        )?;
        let o = &s["metrics"]["overall"];
        let get = |k: &str| o[k].as_f64().unwrap_or(f64::NAN);
        let (during, after, residual) = (
            get("max_motion"),
            get("max_after"),
            get("residual_vibration"),
        );
        println!(
            "{base_name:<11} {command_name:<36} {during:>14.3e} {after:>14.3e} {residual:>14.3e}"
        );
        table.push(json!({
            "base": base_name, "command": command_name, "folder": dir,
            "max_error_during": during, "max_error_after": after, "residual_vibration": residual,
        }));
    }
    let summary = json!({ "scenario": scenario.name, "eta": [scenario.eta.v, scenario.eta.a, scenario.eta.j, scenario.eta.s], "rate": scenario.rate, "rows": table });
    flextraj::output::write_atomic(
        &out.join("compare.json"),
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )?;
    Ok(())
}
