//! `flextraj plan`: the feedforward of a scenario for one η, written as `trajectory.csv` and
//! `summary.json`.

use anyhow::{bail, Context};
use flextraj::feedforward::Feedforward;
use flextraj::output::{columns, csv_text, ensure_dir, write_atomic};
use flextraj::plan::{
    discrete_peaks, peaks, sample, sampled_peaks, Peak, PeakScratch, Peaks, Plan,
};
use flextraj::profile::{Kind, Limits, Profile};
use flextraj::scenario::{BaseMode, PlanLimits, Scenario};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;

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
                  and its snap.")]
pub struct Args {
    /// Scenario file (TOML); the built-in case study when omitted.
    pub scenario: Option<PathBuf>,
    /// Time-law limits η = V,A,J,S (λ's speed, acceleration, jerk, snap); the scenario's when
    /// omitted.
    #[arg(long, value_name = "V,A,J,S")]
    pub eta: Option<String>,
    /// Base mode; the scenario's when omitted.
    #[arg(long, value_enum)]
    pub base: Option<BaseMode>,
    /// Motor control rate, Hz; the scenario's when omitted.
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// Profile family; the scenario's when omitted.
    #[arg(long)]
    pub kind: Option<Kind>,
    /// Plan from an exact time law (a `timelaw.json` of `flextraj plan` or `optimize`) instead
    /// of η.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["eta", "kind"])]
    pub time_law: Option<PathBuf>,
    /// Output folder (created if needed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Parses `V,A,J,S`.
pub fn parse_eta(text: &str) -> anyhow::Result<Limits> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .with_context(|| format!("--eta: '{s}' is not a number"))
        })
        .collect::<anyhow::Result<_>>()?;
    let [v, a, j, s] = v[..] else {
        bail!("--eta: {} values given, expected 4 (V,A,J,S)", v.len());
    };
    Ok(Limits { v, a, j, s })
}

/// Everything `plan`-like commands compute for one η.
pub struct Computed {
    /// The profile.
    pub profile: Profile,
    /// Samples.
    pub plan: Plan,
    /// Peaks of the constrained quantities.
    pub peaks: Peaks,
    /// Whether `peaks` are the exact continuous-time ones (b_l = 0) or sampled.
    pub exact_peaks: bool,
}

/// Peaks of the paper's discrete motor torque per joint, with the limits.
fn discrete_json(scenario: &Scenario, plan: &Plan) -> Value {
    let lim = scenario.limits.motor_torque.as_ref();
    Value::from(
        discrete_peaks(plan)
            .iter()
            .enumerate()
            .map(|(i, p)| peak_json(&scenario.joint_names[i], p, lim.map(|l| l[i])))
            .collect::<Vec<_>>(),
    )
}

/// Builds the feedforward and the plan for a scenario with overrides.
pub fn compute(
    scenario: &Scenario,
    base: BaseMode,
    eta: Limits,
    kind: Kind,
    rate: f64,
) -> anyhow::Result<(Feedforward, Computed)> {
    if !(rate.is_finite() && rate > 0.0) {
        bail!("--rate {rate}: expected a finite rate > 0 Hz");
    }
    let profile = Profile::new(kind, eta, 1.0).context("time law")?;
    compute_profile(scenario, base, profile, rate)
}

/// Builds the feedforward and the plan for a scenario along a given time law.
pub fn compute_profile(
    scenario: &Scenario,
    base: BaseMode,
    profile: Profile,
    rate: f64,
) -> anyhow::Result<(Feedforward, Computed)> {
    if !(rate.is_finite() && rate > 0.0) {
        bail!("--rate {rate}: expected a finite rate > 0 Hz");
    }
    let ff = Feedforward::new(&scenario.model, &scenario.path, base)?;
    let plan = sample(&ff, &profile, rate)?;
    let exact_peaks = ff.algebraic();
    let peaks = if ff.algebraic() {
        let mut ps = PeakScratch::new(&ff);
        peaks(&ff, &profile, &mut ps)
    } else {
        // With b_l > 0 the motor follows a filter whose state lives on the sample grid.
        sampled_peaks(&plan)
    };
    Ok((
        ff,
        Computed {
            profile,
            exact_peaks,
            plan,
            peaks,
        },
    ))
}

/// The rows of trajectory.csv.
pub fn trajectory_csv(plan: &Plan) -> String {
    let n = plan.n;
    let mut header = vec!["t".to_string(), "lambda".to_string()];
    header.extend(columns("q", n));
    header.extend(columns("qd", n));
    header.extend(columns("q_m", n));
    header.extend(columns("tau_m", n));
    let controlled = !plan.f_b.is_empty();
    if controlled {
        header.extend(columns("f_b", 6));
    }
    let rows = (0..plan.t.len()).map(|k| {
        let mut row = Vec::with_capacity(header.len());
        row.push(plan.t[k]);
        row.push(plan.lambda[k]);
        for col in [&plan.q, &plan.qd, &plan.q_m, &plan.tau_m] {
            row.extend_from_slice(&col[k * n..(k + 1) * n]);
        }
        if controlled {
            row.extend_from_slice(&plan.f_b[k * 6..(k + 1) * 6]);
        }
        row
    });
    csv_text(&header, rows)
}

/// One peak with its limit, as JSON.
fn peak_json(name: &str, p: &Peak, limit: Option<f64>) -> Value {
    json!({
        "name": name,
        "peak": p.abs,
        "value": p.value,
        "time": p.time,
        "lambda": p.lambda,
        "limit": limit,
        "ratio": limit.map(|l| p.abs / l),
    })
}

/// Peaks with their limits, and the binding constraints (the largest ratio, and every ratio
/// within 0.5 % of it or above 1).
pub fn peaks_json(scenario: &Scenario, peaks: &Peaks, limits: &PlanLimits) -> (Value, Value) {
    let names = &scenario.joint_names;
    let wrench = ["n_x", "n_y", "n_z", "f_x", "f_y", "f_z"];
    let mut all = Vec::new();
    let mut entries = |kind: &str, list: &[Peak], names: &[String], lim: Option<Vec<f64>>| {
        let mut out = Vec::new();
        for (i, p) in list.iter().enumerate() {
            let l = lim.as_ref().map(|l| l[i]);
            let v = peak_json(&names[i], p, l);
            if let Some(r) = l.map(|l| p.abs / l) {
                all.push((r, kind.to_string(), v.clone()));
            }
            out.push(v);
        }
        Value::from(out)
    };
    let wrench_names: Vec<String> = wrench.iter().map(|s| s.to_string()).collect();
    let base_lim = match (limits.base_torque, limits.base_force) {
        (None, None) => None,
        (t, f) => {
            let t = t.unwrap_or([f64::INFINITY; 3]);
            let f = f.unwrap_or([f64::INFINITY; 3]);
            Some(vec![t[0], t[1], t[2], f[0], f[1], f[2]])
        }
    };
    let peaks_v = json!({
        "tau_m": entries("motor_torque", &peaks.tau_m, names, limits.motor_torque.clone()),
        "qd": entries("joint_speed", &peaks.qd, names, limits.joint_speed.clone()),
        "f_b": entries("base_wrench", &peaks.f_b, &wrench_names, base_lim),
    });
    let max = all.iter().map(|(r, _, _)| *r).fold(0.0, f64::max);
    let binding: Vec<Value> = all
        .into_iter()
        .filter(|(r, _, _)| *r >= 0.995 * max || *r > 1.0)
        .map(|(_, kind, mut v)| {
            v["constraint"] = Value::from(kind);
            v
        })
        .collect();
    (peaks_v, Value::from(binding))
}

/// Writes trajectory.csv and summary.json into `dir`.
pub fn write_outputs(dir: &Path, plan: &Plan, summary: &Value) -> anyhow::Result<()> {
    ensure_dir(dir)?;
    write_atomic(&dir.join("trajectory.csv"), trajectory_csv(plan).as_bytes())?;
    write_atomic(
        &dir.join("summary.json"),
        (serde_json::to_string_pretty(summary)? + "\n").as_bytes(),
    )?;
    Ok(())
}

/// Writes the exact time law of `profile` as `timelaw.json` into `dir`.
pub fn write_time_law(dir: &Path, profile: &Profile) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(&profile.to_record())? + "\n";
    write_atomic(&dir.join("timelaw.json"), text.as_bytes())?;
    Ok(())
}

/// Reads a time law written by [`write_time_law`] (validated: [`Profile::from_record`]).
pub fn read_time_law(file: &Path) -> anyhow::Result<Profile> {
    let text = std::fs::read_to_string(file)
        .with_context(|| format!("cannot read time law '{}'", file.display()))?;
    let record: flextraj::profile::TimeLaw = serde_json::from_str(&text)
        .with_context(|| format!("'{}': not a time-law record", file.display()))?;
    Profile::from_record(&record).with_context(|| format!("'{}'", file.display()))
}

/// Runs `flextraj plan`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let scenario = Scenario::load(args.scenario.as_deref())?;
    let eta = match &args.eta {
        Some(t) => parse_eta(t)?,
        None => scenario.eta,
    };
    let base = args.base.unwrap_or(scenario.base_mode);
    let kind = args.kind.unwrap_or(scenario.profile_kind);
    let rate = args.rate.unwrap_or(scenario.rate);
    let (_, c) = match &args.time_law {
        Some(file) => compute_profile(&scenario, base, read_time_law(file)?, rate)?,
        None => compute(&scenario, base, eta, kind, rate)?,
    };
    let from_file = args.time_law.is_some();
    let (peaks_v, binding) = peaks_json(&scenario, &c.peaks, &scenario.limits);
    let within = binding
        .as_array()
        .is_none_or(|b| b.iter().all(|v| v["ratio"].as_f64().unwrap_or(0.0) <= 1.0));
    let summary = json!({
        "scenario": scenario.name,
        "base_mode": base,
        "joints": scenario.joint_names,
        "eta": if from_file { Value::Null } else { json!([eta.v, eta.a, eta.j, eta.s]) },
        "profile_kind": c.profile.kind(),
        "time_law_file": args.time_law.as_ref().map(|f| f.display().to_string()),
        "T_f": c.profile.duration(),
        "rate": rate,
        "samples": c.plan.t.len(),
        "command_instant": "midpoint of each zero-order hold: row k holds q_m(t_k + 1/(2 rate))",
        "status": if within { "within_limits" } else { "limits_exceeded" },
        "peak_method": if c.exact_peaks { "continuous time: every profile segment scanned and refined, both sides of each snap switch" } else { "at the samples (b_l > 0)" },
        "peaks": peaks_v,
        "discrete_motor_torque_peaks": discrete_json(&scenario, &c.plan),
        "binding": binding,
        "limits": scenario.limits,
        "compute_time_s": started.elapsed().as_secs_f64(),
    });
    write_outputs(&args.out, &c.plan, &summary)?;
    write_time_law(&args.out, &c.profile)?;
    eprintln!(
        "plan: T_f = {:.6} s, {} samples at {rate} Hz, {} base, {} -> {}",
        c.profile.duration(),
        c.plan.t.len(),
        base,
        if within {
            "within limits"
        } else {
            "LIMITS EXCEEDED"
        },
        args.out.display()
    );
    Ok(())
}
