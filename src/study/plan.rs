//! `plan`: the feedforward of a scenario for one η, with its peaks and status.

use crate::feedforward::Feedforward;
use crate::plan::{discrete_peaks, peaks, sample, sampled_peaks, Peak, PeakScratch, Peaks, Plan};
use crate::scenario::{BaseMode, PlanLimits, Scenario};
use crate::Error;
use flextraj_profile::{Kind, Limits, Profile};
use serde::{Deserialize, Serialize};

/// What a plan may change from the scenario's settings; `None` keeps the scenario's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlanOptions {
    /// Time-law limits η.
    pub eta: Option<Limits>,
    /// Base mode.
    pub base: Option<BaseMode>,
    /// Motor control rate, Hz.
    pub rate: Option<f64>,
    /// Profile family.
    pub kind: Option<Kind>,
}

/// Whether every constrained quantity stays within its limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanStatus {
    /// Every peak at or below its limit.
    WithinLimits,
    /// At least one peak above its limit.
    LimitsExceeded,
}

/// One peak with its limit: a row of `summary.json`'s `peaks` and `binding`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PeakEntry {
    /// Joint or wrench component (`n_x` … `f_z`).
    pub name: String,
    /// Largest |value|.
    pub peak: f64,
    /// The signed value there.
    pub value: f64,
    /// When, s.
    pub time: f64,
    /// λ there.
    pub lambda: f64,
    /// The limit, when the scenario sets one.
    pub limit: Option<f64>,
    /// peak / limit.
    pub ratio: Option<f64>,
    /// In `binding` only: `motor_torque`, `joint_speed` or `base_wrench`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constraint: Option<String>,
}

impl PeakEntry {
    fn new(name: &str, p: &Peak, limit: Option<f64>) -> PeakEntry {
        PeakEntry {
            name: name.to_string(),
            peak: p.abs,
            value: p.value,
            time: p.time,
            lambda: p.lambda,
            limit,
            ratio: limit.map(|l| p.abs / l),
            constraint: None,
        }
    }
}

/// The peaks of every constrained quantity with their limits.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PeakTables {
    /// |τ_m| per joint, N·m.
    pub tau_m: Vec<PeakEntry>,
    /// |q̇| per joint, rad/s.
    pub qd: Vec<PeakEntry>,
    /// |f_b| per component (controlled base), [n; f] in B.
    pub f_b: Vec<PeakEntry>,
}

/// Names of the base-wrench components.
const WRENCH: [&str; 6] = ["n_x", "n_y", "n_z", "f_x", "f_y", "f_z"];

/// The peaks with their limits (`joints` names the joints).
pub fn peak_tables(joints: &[String], peaks: &Peaks, limits: &PlanLimits) -> PeakTables {
    let rows = |list: &[Peak], names: &[&str], lim: Option<Vec<f64>>| -> Vec<PeakEntry> {
        list.iter()
            .enumerate()
            .map(|(i, p)| PeakEntry::new(names[i], p, lim.as_ref().map(|l| l[i])))
            .collect()
    };
    let joint_names: Vec<&str> = joints.iter().map(String::as_str).collect();
    PeakTables {
        tau_m: rows(&peaks.tau_m, &joint_names, limits.motor_torque.clone()),
        qd: rows(&peaks.qd, &joint_names, limits.joint_speed.clone()),
        f_b: rows(&peaks.f_b, &WRENCH, base_limits(limits)),
    }
}

/// The base-wrench limits per component, ∞ where only torque or force is limited.
fn base_limits(limits: &PlanLimits) -> Option<Vec<f64>> {
    match (limits.base_torque, limits.base_force) {
        (None, None) => None,
        (t, f) => {
            let t = t.unwrap_or([f64::INFINITY; 3]);
            let f = f.unwrap_or([f64::INFINITY; 3]);
            Some(vec![t[0], t[1], t[2], f[0], f[1], f[2]])
        }
    }
}

/// How close to the largest ratio a peak must be to count as binding.
const BINDING_FRACTION: f64 = 0.995;

/// The binding constraints: the peak with the largest ratio to its limit, every peak within
/// 0.5 % of it, and every peak above its limit — in the order motor torque, joint speed, base
/// wrench, each root to tip.
pub fn binding(tables: &PeakTables) -> Vec<PeakEntry> {
    let groups = [
        ("motor_torque", &tables.tau_m),
        ("joint_speed", &tables.qd),
        ("base_wrench", &tables.f_b),
    ];
    let max = groups
        .iter()
        .flat_map(|(_, list)| list.iter().filter_map(|e| e.ratio))
        .fold(0.0, f64::max);
    groups
        .iter()
        .flat_map(|(kind, list)| {
            list.iter()
                .filter(|e| {
                    e.ratio
                        .is_some_and(|r| r >= BINDING_FRACTION * max || r > 1.0)
                })
                .map(|e| PeakEntry {
                    constraint: Some(kind.to_string()),
                    ..e.clone()
                })
        })
        .collect()
}

/// The status a set of binding constraints gives.
fn status(binding: &[PeakEntry]) -> PlanStatus {
    if binding.iter().all(|e| e.ratio.unwrap_or(0.0) <= 1.0) {
        PlanStatus::WithinLimits
    } else {
        PlanStatus::LimitsExceeded
    }
}

/// `summary.json` of a plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanSummary {
    /// Scenario name.
    pub scenario: String,
    /// Base mode of the plan.
    pub base_mode: BaseMode,
    /// Joint names, root to tip.
    pub joints: Vec<String>,
    /// η = [v, a, j, s]; `null` for a plan along a time law read from a record.
    pub eta: Option<[f64; 4]>,
    /// Profile family.
    pub profile_kind: Kind,
    /// Duration of the motion, s.
    #[serde(rename = "T_f")]
    pub t_f: f64,
    /// Control rate, Hz.
    pub rate: f64,
    /// Rows of trajectory.csv.
    pub samples: usize,
    /// Which instant a q_m row stands for.
    pub command_instant: String,
    /// Within limits or not.
    pub status: PlanStatus,
    /// How the peaks were found.
    pub peak_method: String,
    /// The peaks with their limits.
    pub peaks: PeakTables,
    /// Peaks of the paper's discrete motor torque at the samples.
    pub discrete_motor_torque_peaks: Vec<PeakEntry>,
    /// The binding constraints.
    pub binding: Vec<PeakEntry>,
    /// The limits (margin applied).
    pub limits: PlanLimits,
    /// The smallest distance of every measured pair of bodies along the motion
    /// ([`crate::geometry`]); absent when the scenario has no pair to measure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance: Option<crate::geometry::Clearance>,
    /// Compute time, s.
    pub compute_time_s: f64,
}

/// The fields every plan-like `summary.json` has (plan and optimize folders), for readers.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct PlanRecord {
    /// Scenario name.
    pub scenario: String,
    /// Base mode of the plan.
    pub base_mode: BaseMode,
    /// Joint names, root to tip.
    pub joints: Vec<String>,
    /// η = [v, a, j, s]; `null` for a plan along a time law read from a record.
    pub eta: Option<[f64; 4]>,
    /// Profile family.
    pub profile_kind: Kind,
    /// Duration of the motion, s.
    #[serde(rename = "T_f")]
    pub t_f: f64,
    /// Control rate, Hz.
    pub rate: f64,
    /// Status, for plans: within limits or not.
    #[serde(default)]
    pub status: Option<serde_json::Value>,
    /// The peaks with their limits.
    pub peaks: PeakTables,
    /// The binding constraints.
    pub binding: Vec<PeakEntry>,
    /// Optimize folders: T_f of the initial guess and the gain.
    #[serde(default)]
    pub gain_percent: Option<f64>,
    /// The clearance along the motion, when the folder records one.
    #[serde(default)]
    pub clearance: Option<crate::geometry::Clearance>,
}

/// Everything `plan` computes for one η.
#[derive(Clone, Debug)]
pub struct PlanOutcome {
    /// The time law.
    pub profile: Profile,
    /// The samples at the control rate.
    pub plan: Plan,
    /// Peaks of the constrained quantities.
    pub peaks: Peaks,
    /// Whether `peaks` are the exact continuous-time ones (b_l = 0) or taken at the samples.
    pub exact_peaks: bool,
    /// The record written as `summary.json`.
    pub summary: PlanSummary,
}

/// The instant a q_m row stands for.
const COMMAND_INSTANT: &str = "midpoint of each zero-order hold: row k holds q_m(t_k + 1/(2 rate))";
const EXACT_PEAKS: &str =
    "continuous time: every profile segment scanned and refined, both sides of each snap switch";
const SAMPLED_PEAKS: &str = "at the samples (b_l > 0)";

/// η = [v, a, j, s] from a list of values (as the command line's `V,A,J,S` or a Python list gives it): four
/// values, or an error naming the count; the values themselves are checked with the profile.
pub fn eta_from_values(values: &[f64]) -> Result<Limits, Error> {
    let [v, a, j, s] = <[f64; 4]>::try_from(values).map_err(|_| Error::Invalid {
        item: "eta".into(),
        value: format!("({} values given)", values.len()),
        expected: "4 values V,A,J,S".into(),
    })?;
    Ok(Limits { v, a, j, s })
}

/// Checks a control rate.
pub(crate) fn check_rate(rate: f64) -> Result<(), Error> {
    if rate.is_finite() && rate > 0.0 {
        Ok(())
    } else {
        Err(Error::Invalid {
            item: "rate".into(),
            value: rate.to_string(),
            expected: "a finite rate > 0 Hz".into(),
        })
    }
}

/// Plans `scenario` with `options`: builds the path dynamics, the profile and the samples, and
/// finds the peaks (exact in continuous time for b_l = 0, at the samples otherwise).
pub fn plan(scenario: &Scenario, options: &PlanOptions) -> Result<PlanOutcome, Error> {
    let started = std::time::Instant::now();
    let base = options.base.unwrap_or(scenario.base_mode);
    // the rate is checked before the path dynamics are fitted, not after
    check_rate(options.rate.unwrap_or(scenario.rate))?;
    let ff = Feedforward::new(&scenario.model, &scenario.path, base)?;
    plan_with(&ff, scenario, options, started)
}

/// [`plan()`] with a feedforward already built for the scenario's path and the base mode of
/// `options` (the path dynamics are fitted once per path); `started` is when the work began,
/// for the summary's compute time.
pub fn plan_with(
    ff: &Feedforward,
    scenario: &Scenario,
    options: &PlanOptions,
    started: std::time::Instant,
) -> Result<PlanOutcome, Error> {
    let eta = options.eta.unwrap_or(scenario.eta);
    let kind = options.kind.unwrap_or(scenario.profile_kind);
    let rate = options.rate.unwrap_or(scenario.rate);
    check_rate(rate)?;
    let profile = Profile::new(kind, eta, 1.0).map_err(|e| Error::from(e).context("time law"))?;
    plan_along(ff, scenario, profile, Some(eta), rate, started)
}

/// The plan of `scenario` along a given time law `law` (for instance one read back from a
/// `timelaw.json` record: [`Profile::from_record`]), at `rate` Hz (the scenario's when `None`),
/// with a feedforward built for the scenario's path and the wanted base mode.
pub fn plan_law(
    ff: &Feedforward,
    scenario: &Scenario,
    law: Profile,
    rate: Option<f64>,
    started: std::time::Instant,
) -> Result<PlanOutcome, Error> {
    let rate = rate.unwrap_or(scenario.rate);
    check_rate(rate)?;
    if (law.distance() - 1.0).abs() > 1e-9 {
        return Err(Error::Invalid {
            item: "time law distance".into(),
            value: law.distance().to_string(),
            expected: "1: a time law along the path, λ from 0 to 1".into(),
        });
    }
    plan_along(ff, scenario, law, None, rate, started)
}

/// The plan of `scenario` along a given time law `law` (a `timelaw.json` record read back by
/// [`crate::io::read_time_law`]): the feedforward for the scenario's path and the base mode of
/// `options`, at its rate (its η and kind are not used: the law is given).
pub fn plan_time_law(
    scenario: &Scenario,
    options: &PlanOptions,
    law: Profile,
) -> Result<PlanOutcome, Error> {
    let started = std::time::Instant::now();
    let base = options.base.unwrap_or(scenario.base_mode);
    let ff = Feedforward::new(&scenario.model, &scenario.path, base)?;
    plan_law(&ff, scenario, law, options.rate, started)
}

/// `ff` for the scenario's moving free base along `profile`: the base's momentum and pose on a
/// grid of one control period, up to T_f plus a second (plus the motors' settling time when
/// b_l > 0).
pub(crate) fn moving_feedforward(
    ff: &Feedforward,
    scenario: &Scenario,
    profile: &Profile,
    rate: f64,
) -> Result<Feedforward, Error> {
    let settle = if ff.algebraic() {
        0.0
    } else {
        crate::plan::MAX_SETTLE_S
    };
    let horizon = profile.duration() + 1.0 + settle;
    Ok(ff.with_base_motion(
        &scenario.model,
        profile,
        scenario.initial_twist(),
        1.0 / rate,
        horizon,
    )?)
}

fn plan_along(
    ff: &Feedforward,
    scenario: &Scenario,
    profile: Profile,
    eta: Option<Limits>,
    rate: f64,
    started: std::time::Instant,
) -> Result<PlanOutcome, Error> {
    let kind = profile.kind();
    let clearance = super::clearance(scenario, &profile)?;
    // A free base moving at t = 0: its momentum along this time law.
    let moving;
    let ff = if ff.base_mode() == BaseMode::Free && scenario.base_moves() {
        moving = moving_feedforward(ff, scenario, &profile, rate)?;
        &moving
    } else {
        ff
    };
    let plan = sample(ff, &profile, rate)?;
    let exact_peaks = ff.algebraic();
    let peaks = if exact_peaks {
        let mut ps = PeakScratch::new(ff);
        peaks(ff, &profile, &mut ps)
    } else {
        // With b_l > 0 the motor follows a filter whose state lives on the sample grid.
        sampled_peaks(&plan)
    };
    let tables = peak_tables(&scenario.joint_names, &peaks, &scenario.limits);
    let binding = binding(&tables);
    let lim = scenario.limits.motor_torque.as_ref();
    let discrete = discrete_peaks(&plan)
        .iter()
        .enumerate()
        .map(|(i, p)| PeakEntry::new(&scenario.joint_names[i], p, lim.map(|l| l[i])))
        .collect();
    let summary = PlanSummary {
        scenario: scenario.name.clone(),
        base_mode: ff.base_mode(),
        joints: scenario.joint_names.clone(),
        eta: eta.map(|e| e.to_array()),
        profile_kind: kind,
        t_f: profile.duration(),
        rate,
        samples: plan.t.len(),
        command_instant: COMMAND_INSTANT.into(),
        status: status(&binding),
        peak_method: if exact_peaks {
            EXACT_PEAKS
        } else {
            SAMPLED_PEAKS
        }
        .into(),
        peaks: tables,
        discrete_motor_torque_peaks: discrete,
        binding,
        limits: scenario.limits.clone(),
        clearance,
        compute_time_s: started.elapsed().as_secs_f64(),
    };
    Ok(PlanOutcome {
        profile,
        plan,
        peaks,
        exact_peaks,
        summary,
    })
}
