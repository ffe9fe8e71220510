//! `flextraj inspect`: the rigid-body dynamics of a scenario's robot at one state, as one JSON
//! object on standard output.

use anyhow::Context;
use flextraj::inspect::{input, inspect};
use flextraj::scenario::Scenario;
use std::path::PathBuf;

/// Arguments of `flextraj inspect`.
#[derive(clap::Args)]
#[command(after_help = "\
Output keys (SI units; joints root to tip; six-vectors angular first, in the base frame B):
  mass_matrix                 fixed-base joint-space mass matrix M(q), payload included
  bias                        RNEA(q, q̇, 0): Coriolis, centrifugal and gravity torques
  tau                         RNEA(q, q̇, q̈)
  floating_mass_matrix        (6+n)×(6+n) in [ω_B; v_B; q̇] order
  hold_wrench                 wrench on the base [n; f] holding it still (V_B = 0, α_B = 0)
  free_base_acc, free_qdd     free-floating forward dynamics for TAU at base twist W
  free_tau_zero_momentum      free-floating inverse dynamics at zero system momentum, with
  free_base_twist_zero_momentum and free_base_acc_zero_momentum
  momentum                    system momentum [angular about the base COM; linear] at W
  kinetic_energy              at base twist W, J
Vectors are comma-separated: --q 0,-0.6,0,1.2,0,0.6,0 (or --q=-0.1,…).")]
pub struct Args {
    /// Scenario file (TOML); the built-in case study when omitted.
    pub scenario: Option<PathBuf>,
    /// Joint angles q, rad (default zeros).
    #[arg(long, allow_hyphen_values = true, value_name = "Q")]
    pub q: Option<String>,
    /// Joint rates q̇, rad/s (default zeros).
    #[arg(long, allow_hyphen_values = true, value_name = "QD")]
    pub qd: Option<String>,
    /// Joint accelerations q̈, rad/s² (default zeros).
    #[arg(long, allow_hyphen_values = true, value_name = "QDD")]
    pub qdd: Option<String>,
    /// Joint torques τ for the free-floating forward dynamics, N·m (default zeros).
    #[arg(long, allow_hyphen_values = true, value_name = "TAU")]
    pub tau: Option<String>,
    /// Base twist W = [ω_B; v_B] in B, rad/s and m/s (default zeros).
    #[arg(long, allow_hyphen_values = true, value_name = "W")]
    pub base_twist: Option<String>,
}

/// Parses a comma-separated list of numbers (`None` when the option is not given); their
/// count and finiteness are checked by the library ([`flextraj::inspect::input`]).
pub fn parse_vector(name: &str, text: Option<&str>) -> anyhow::Result<Option<Vec<f64>>> {
    let Some(text) = text else {
        return Ok(None);
    };
    text.split(',')
        .enumerate()
        .map(|(i, s)| {
            let s = s.trim();
            s.parse()
                .with_context(|| format!("--{name}: entry {i} is '{s}', expected a number"))
        })
        .collect::<anyhow::Result<Vec<f64>>>()
        .map(Some)
}

/// Runs `flextraj inspect`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = Scenario::load(args.scenario.as_deref())?;
    for w in &scenario.warnings {
        eprintln!("warning: {w}");
    }
    let model = &scenario.model;
    let n = model.dof();
    let q = input("q", parse_vector("q", args.q.as_deref())?, n)?;
    let qd = input("qd", parse_vector("qd", args.qd.as_deref())?, n)?;
    let qdd = input("qdd", parse_vector("qdd", args.qdd.as_deref())?, n)?;
    let tau_in = input("tau", parse_vector("tau", args.tau.as_deref())?, n)?;
    let w = input(
        "base_twist",
        parse_vector("base-twist", args.base_twist.as_deref())?,
        6,
    )?;
    let r = inspect(model, &q, &qd, &qdd, &tau_in, &w)?;

    let out = flextraj::inspect::to_json(&scenario, [&q, &qd, &qdd, &tau_in, &w], &r);
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
