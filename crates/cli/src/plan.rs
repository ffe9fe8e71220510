//! `flextraj plan`: the feedforward of a scenario for one η, written as `trajectory.csv` and
//! `summary.json`.

use anyhow::Context;
use flextraj::io::{read_time_law, write_plan_folder, FolderKind};
use flextraj::profile::{Kind, Limits};
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::study::{self, PlanOptions, PlanStatus};
use std::path::PathBuf;

/// Arguments of `flextraj plan`.
#[derive(clap::Args)]
#[command(after_help = "\
Writes into --out:
  trajectory.csv  t,lambda,q_1..q_n,qd_1..qd_n,q_m_1..q_m_n,tau_m_1..tau_m_n[,f_b_1..f_b_6]
                  one row per control sample t_k = k/rate; q_m of row k is the motor command held
                  over [t_k, t_k + 1/rate) (its value at the middle of the hold); f_b (controlled
                  base) is [n; f] on the base, in B, about the base COM.
  summary.json    scenario, base mode, eta, T_f, continuous-time peaks of |tau_m|, |qd|, |f_b|
                  per joint or component (value, time, lambda, limit), the binding constraints.
  timelaw.json    the exact time law: breakpoints and, per piece, [λ, λ̇, λ̈, λ⃛] at its start
                  and its snap.
  scenario.toml   the scenario as used (and model.toml or model.urdf when its model is a file)
  manifest.json   which command wrote the folder, and its files.
The folder is replaced whole: a failed run leaves the previous outputs as they were.")]
pub struct Args {
    /// Scenario file (TOML); the built-in case study when omitted.
    pub scenario: Option<PathBuf>,
    /// Time-law limits η = V,A,J,S (λ's speed, acceleration, jerk, snap); the scenario's when
    /// omitted.
    #[arg(long, value_name = "V,A,J,S", allow_hyphen_values = true)]
    pub eta: Option<String>,
    /// Base mode; the scenario's when omitted.
    #[arg(long, value_parser = crate::values::named::<flextraj::scenario::BaseMode>())]
    pub base: Option<BaseMode>,
    /// Motor control rate, Hz; the scenario's when omitted.
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub rate: Option<f64>,
    /// Profile family; the scenario's when omitted.
    #[arg(long)]
    pub kind: Option<Kind>,
    /// Plan along an exact time law (a `timelaw.json` of `flextraj plan` or `optimize`)
    /// instead of the profile of η.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["eta", "kind"])]
    pub time_law: Option<PathBuf>,
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Parses `V,A,J,S` (the count is checked by [`study::eta_from_values`]).
pub fn parse_eta(text: &str) -> anyhow::Result<Limits> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .with_context(|| format!("--eta: '{s}' is not a number"))
        })
        .collect::<anyhow::Result<_>>()?;
    Ok(study::eta_from_values(&v)?)
}

/// Runs `flextraj plan`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = Scenario::load(args.scenario.as_deref())?;
    crate::warn(&scenario);
    let options = PlanOptions {
        eta: args.eta.as_deref().map(parse_eta).transpose()?,
        base: args.base,
        rate: args.rate,
        kind: args.kind,
    };
    let outcome = match &args.time_law {
        None => study::plan(&scenario, &options)?,
        Some(file) => study::plan_time_law(&scenario, &options, read_time_law(file)?)?,
    };
    let mut inputs: Vec<&std::path::Path> = args.scenario.as_deref().into_iter().collect();
    inputs.extend(args.time_law.as_deref());
    write_plan_folder(
        &args.out,
        FolderKind::Plan,
        &outcome.plan,
        &outcome.profile,
        &outcome.summary,
        &scenario,
        &inputs,
    )?;
    let s = &outcome.summary;
    eprintln!(
        "plan: T_f = {:.6} s, {} samples at {} Hz, {} base, {} -> {}",
        s.t_f,
        s.samples,
        s.rate,
        s.base_mode,
        match s.status {
            PlanStatus::WithinLimits => "within limits",
            PlanStatus::LimitsExceeded => "LIMITS EXCEEDED",
        },
        args.out.display()
    );
    Ok(())
}
