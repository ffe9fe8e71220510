//! The report of a result: the figures of the paper (Figs. 5–10) and a self-contained HTML page,
//! drawn from typed records.
//!
//! A [`Contents`] is what a report shows — a plan, an optimisation, a simulation or the
//! section 6.1 comparison — built either from the outcomes of [`crate::study`] in memory
//! ([`Contents::from_plan`], [`Contents::from_optimize`], [`Contents::from_simulation`],
//! [`Contents::from_comparison`]) or from a folder written by the `flextraj` command line
//! ([`Contents::read`]), read back through [`crate::io`]: `trajectory.csv` with
//! [`io::trajectory::read`], `simulation.csv` with [`io::simulation::read`] and the summaries
//! with [`io::read_json`] into typed records. Both paths give the same report: the files hold
//! every number in its shortest round-trip form, so a plan read back equals the plan in memory
//! sample for sample, and the page and the figures are the same text. [`build`] turns the
//! contents into the [`Report`](flextraj_plot::Report) and its figures.
//!
//! What a folder holds decides what is drawn:
//!
//! | folder | recognised by | figures |
//! |---|---|---|
//! | plan, optimize | `trajectory.csv` + `summary.json` | motor torques, joint speeds, base wrench (controlled base), profile, spectrum |
//! | simulate | `simulation.csv` + `summary.json` naming its plan | the plan's, plus joint angles and tracking error of the run |
//! | compare | `compare.json` | joint angles per base (Figs. 5–6), tracking errors of every run, the figures of the plan made for the scenario's base mode |
//!
//! The profile λ(t) and its derivatives come from the outcome's profile in memory, and from a
//! folder are rebuilt from its η and profile family with [`Profile::new`], or, for a plan along
//! a free-form law (no η), read from its exact record `timelaw.json` ([`Profile::from_record`]);
//! the duration is checked against the folder's `T_f`. The spectrum is the Fourier magnitude `|Q_j(f)| =
//! |Q̇_j(f)| / (2π f)` of each desired joint rate (rad·s against Hz) with the arm's
//! locked-motor natural frequencies at the first and the last configuration of the plan, for
//! the plan's base mode ([`crate::sim::locked_motor_frequencies`]).
//!
//! The summaries are read into records of their own (Deserialize subsets of the study's
//! summaries, in the manner of [`crate::study::PlanRecord`]) rather than into the full summary
//! types: a report needs a dozen fields of each, every field it only shows is optional (a folder
//! written before the field existed still gives a report, with "—" there), and a NaN, which
//! JSON holds as `null`, reads as absent instead of failing the whole read. Reading the
//! built-in case study's compare folder this way and drawing its report takes as long as the
//! hand-written CSV and JSON look-ups it replaces (5.6–6.3 s against 6.6–7.2 s for the whole
//! `flextraj report --format svg`, measured at a load average of 14 on two cores), and the
//! page and every SVG are byte for byte the same.
//!
//! Units as in the files: s, rad, rad/s, N·m, N; the base wrench is `[τ_b; F_b]` on the base, in
//! frame B, about the base centre of mass.

mod build;
mod clearance;
mod records;
mod robustness;
mod sweep;
mod view3d;

pub use build::{build, ReportFigure};
pub use robustness::robustness_figures;
pub use sweep::sweep_figure;
pub use view3d::geometry as view_geometry;

use crate::io::{
    self, IoError, COMPARE_FILE, SIMULATION_FILE, SUMMARY_FILE, TIMELAW_FILE, TRAJECTORY_FILE,
};
use crate::plan::Plan;
use crate::scenario::{BaseMode, PlanLimits, Scenario};
use crate::study::{
    Comparison, OptimizeOutcome, PeakEntry, PeakTables, PlanOutcome, SimOutcome, SimSummary,
};
use crate::Error;
use flextraj_profile::{Kind, Limits, Profile, TimeLaw};
use records::{CompareFile, MetricsFile, PlanFile, RowFile, RowMetrics, SettingsFile, SimFile};
use std::path::{Path, PathBuf};

/// A plan as a report shows it: its settings, peaks and samples (per joint).
#[derive(Clone, Debug)]
pub struct PlanData {
    dir: PathBuf,
    scenario: String,
    joints: Vec<String>,
    base: BaseMode,
    rate: f64,
    motion_end: f64,
    eta: Option<[f64; 4]>,
    kind: Kind,
    profile: Profile,
    status: Option<String>,
    peaks: PeakTables,
    binding: Vec<PeakEntry>,
    limits: Option<PlanLimits>,
    optimized: Option<Optimized>,
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    tau_m: Vec<Vec<f64>>,
    f_b: Option<Vec<Vec<f64>>>,
}

/// What an optimisation adds to its plan.
#[derive(Clone, Debug, Default)]
struct Optimized {
    initial_eta: Option<[f64; 4]>,
    initial_t_f: Option<f64>,
    gain_percent: Option<f64>,
    worst_ratio: Option<f64>,
    iterations: Option<usize>,
}

/// A simulated run as a report shows it: its settings, metrics and samples (per joint).
#[derive(Clone, Debug)]
pub struct RunData {
    label: String,
    settings: SettingsFile,
    metrics: MetricsFile,
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    err: Vec<Vec<f64>>,
    /// Pose of B per instant, `[x, y, z, q_w, q_x, q_y, q_z]` (free base), else empty.
    base_pose: Vec<[f64; 7]>,
}

/// A comparison as a report shows it.
#[derive(Clone, Debug)]
pub struct CompareData {
    scenario: String,
    rows: Vec<RowFile>,
    /// The plan made for the scenario's base mode (or the first one).
    plan: PlanData,
    /// Per base, in the order of the rows: the plan its first row simulates, and its runs.
    groups: Vec<(String, PlanData, Vec<RunData>)>,
}

/// What a report shows.
#[derive(Clone, Debug)]
pub enum Contents {
    /// A plan.
    Plan(PlanData),
    /// A minimum-time plan.
    Optimize(PlanData),
    /// A simulation of a plan.
    Simulate(PlanData, Box<RunData>),
    /// The section 6.1 comparison.
    Compare(CompareData),
}

/// One column of samples per joint (or wrench component).
type Columns = Vec<Vec<f64>>;

/// Per-joint columns of instant-major values (`values[k * n + i]` is joint i at sample k).
fn per_joint(values: &[f64], n: usize) -> Columns {
    (0..n)
        .map(|i| values.iter().skip(i).step_by(n.max(1)).copied().collect())
        .collect()
}

/// The time law of a plan folder. A bounded-snap plan's is the profile of its η and family
/// ([`Profile::new`]), as before the exact record existed: for the optimizer's plans the record
/// `timelaw.json` differs from it in the last bits of the segment durations, which moves one
/// sample and the axis labels of the profile figure by a pixel. A plan along a free-form law
/// (no η) has its profile from its record ([`Profile::from_record`]).
fn read_law(dir: &Path, record: &PlanFile) -> Result<Profile, Error> {
    let file = dir.join(TIMELAW_FILE);
    match record.eta {
        Some(eta) if record.profile_kind != Kind::Free => bounded_snap(record.profile_kind, eta)
            .map_err(|e| {
                e.context(format!(
                    "'{}': the time law of its η cannot be rebuilt",
                    dir.display()
                ))
            }),
        _ if file.is_file() => {
            let law: TimeLaw = io::read_json(&file)?;
            Profile::from_record(&law)
                .map_err(|e| Error::from(e).context(format!("'{}'", file.display())))
        }
        _ => Err(IoError::format(
            &dir.join(SUMMARY_FILE),
            format!("no η and no {TIMELAW_FILE}: the time law cannot be rebuilt"),
        )
        .into()),
    }
}

/// The bounded-snap profile of `kind` for η over λ ∈ [0, 1].
fn bounded_snap(kind: Kind, eta: [f64; 4]) -> Result<Profile, Error> {
    Ok(Profile::new(kind, eta_limits(eta), 1.0)?)
}

/// The serde name of a unit enum value (`within_limits`, `converged`, …).
fn serde_name(value: &impl serde::Serialize) -> Option<String> {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => Some(s),
        _ => None,
    }
}

fn eta_limits(eta: [f64; 4]) -> Limits {
    let [v, a, j, s] = eta;
    Limits { v, a, j, s }
}

impl PlanData {
    /// The samples of `plan`, per joint.
    fn samples(plan: &Plan) -> (Columns, Columns, Columns, Option<Columns>) {
        let n = plan.n;
        let f_b = (!plan.f_b.is_empty()).then(|| per_joint(&plan.f_b, 6));
        (
            per_joint(&plan.q, n),
            per_joint(&plan.qd, n),
            per_joint(&plan.tau_m, n),
            f_b,
        )
    }

    /// A plan outcome, as if written to (or read from) `dir`.
    fn from_outcome(outcome: &PlanOutcome, dir: &Path) -> PlanData {
        let s = &outcome.summary;
        let (q, qd, tau_m, f_b) = PlanData::samples(&outcome.plan);
        PlanData {
            dir: dir.to_owned(),
            scenario: s.scenario.clone(),
            joints: s.joints.clone(),
            base: s.base_mode,
            rate: s.rate,
            motion_end: s.t_f,
            eta: s.eta,
            kind: s.profile_kind,
            profile: outcome.profile.clone(),
            status: serde_name(&s.status),
            peaks: s.peaks.clone(),
            binding: s.binding.clone(),
            limits: Some(s.limits.clone()),
            optimized: None,
            t: outcome.plan.t.clone(),
            q,
            qd,
            tau_m,
            f_b,
        }
    }

    /// A plan or optimize folder, read through [`io::trajectory::read`] and [`io::read_json`].
    fn read(dir: &Path) -> Result<PlanData, Error> {
        let file = dir.join(SUMMARY_FILE);
        let record: PlanFile = io::read_json(&file)?;
        if record.joints.is_empty() {
            return Err(IoError::format(&file, "no joint names under 'joints'").into());
        }
        let (header, plan) = io::trajectory::read(dir)?;
        let n = record.joints.len();
        if plan.n != n {
            return Err(IoError::format(
                &dir.join(TRAJECTORY_FILE),
                format!("{} joints, but its summary names {n}", plan.n),
            )
            .into());
        }
        let profile = read_law(dir, &record)?;
        let duration = profile.duration();
        if (duration - record.t_f).abs() > 1e-6 * record.t_f.max(1.0) {
            return Err(IoError::format(
                &file,
                format!(
                    "T_f = {} s, but the {} time law of the folder lasts {duration} s",
                    record.t_f,
                    record.profile_kind.as_str()
                ),
            )
            .into());
        }
        let optimized = (record.initial.is_some() || record.bounded_snap.is_some()).then(|| {
            let initial = record.initial.as_ref();
            Optimized {
                initial_eta: initial.and_then(|i| i.eta),
                initial_t_f: initial.and_then(|i| i.t_f),
                gain_percent: record.gain_percent,
                worst_ratio: record.worst_ratio,
                iterations: record.iterations,
            }
        });
        let (q, qd, tau_m, f_b) = PlanData::samples(&plan);
        Ok(PlanData {
            dir: dir.to_owned(),
            scenario: record.scenario,
            joints: record.joints,
            base: header.base_mode,
            rate: header.rate,
            motion_end: header.motion_end,
            eta: record.eta,
            kind: record.profile_kind,
            profile,
            status: record.status,
            peaks: record.peaks,
            binding: record.binding,
            limits: record.limits,
            optimized,
            t: plan.t,
            q,
            qd,
            tau_m,
            f_b,
        })
    }

    /// The configuration at sample `k`.
    fn configuration(&self, k: usize) -> Vec<f64> {
        self.q.iter().map(|c| c[k]).collect()
    }

    fn joint_refs(&self) -> Vec<&str> {
        self.joints.iter().map(String::as_str).collect()
    }
}

impl RunData {
    /// A simulation outcome, its legend `label`.
    fn from_outcome(outcome: &SimOutcome, label: String) -> RunData {
        let rec = &outcome.run.record;
        let rows = |m: &nalgebra::DMatrix<f64>| -> Vec<Vec<f64>> {
            (0..m.nrows())
                .map(|i| m.row(i).iter().copied().collect())
                .collect()
        };
        RunData {
            label,
            settings: SettingsFile::from_summary(&outcome.summary),
            metrics: MetricsFile::from_summary(&outcome.summary),
            t: rec.t.to_vec(),
            q: rows(&rec.q),
            err: rows(&outcome.evaluation.link_error),
            base_pose: rec
                .base_pose
                .iter()
                .map(|g| {
                    let (p, q) = (g.position, g.attitude.quaternion());
                    [p.x, p.y, p.z, q.w, q.i, q.j, q.k]
                })
                .collect(),
        }
    }

    /// A simulate folder with `n` joints, read through [`io::simulation::read`].
    fn read(dir: &Path, label: String, n: usize) -> Result<RunData, Error> {
        let record: SimFile = io::read_json(&dir.join(SUMMARY_FILE))?;
        let run = io::simulation::read(dir)?;
        if run.n != n {
            return Err(IoError::format(
                &dir.join(SIMULATION_FILE),
                format!("{} joints, but its plan has {n}", run.n),
            )
            .into());
        }
        Ok(RunData {
            label,
            settings: record.settings,
            metrics: record.metrics,
            t: run.t,
            q: per_joint(&run.q, n),
            err: per_joint(&run.err, n),
            base_pose: run.base_pose,
        })
    }

    /// The plan folder named in a simulate summary: as written, else next to `dir` under the
    /// same folder name (a moved tree).
    fn plan_dir(dir: &Path) -> Result<PathBuf, Error> {
        let file = dir.join(SUMMARY_FILE);
        let record: SimFile = io::read_json(&file)?;
        let named = PathBuf::from(&record.plan);
        let sibling = named
            .file_name()
            .and_then(|name| dir.parent().map(|p| p.join(name)));
        [Some(named.clone()), sibling]
            .into_iter()
            .flatten()
            .find(|p| p.join(TRAJECTORY_FILE).is_file())
            .ok_or_else(|| {
                IoError::format(
                    &file,
                    format!(
                        "its plan folder '{}' holds no {TRAJECTORY_FILE} (nor does one of that \
                         name next to it)",
                        named.display()
                    ),
                )
                .into()
            })
    }
}

impl Contents {
    /// The report of a plan in memory; `dir` is the folder it is (or will be) written to,
    /// shown on the page.
    pub fn from_plan(outcome: &PlanOutcome, dir: &Path) -> Contents {
        Contents::Plan(PlanData::from_outcome(outcome, dir))
    }

    /// The report of an optimisation in memory; `dir` as for [`Contents::from_plan`].
    pub fn from_optimize(outcome: &OptimizeOutcome, dir: &Path) -> Contents {
        let s = &outcome.summary;
        let solution = &outcome.solution;
        let (q, qd, tau_m, f_b) = PlanData::samples(&solution.plan);
        Contents::Optimize(PlanData {
            dir: dir.to_owned(),
            scenario: s.scenario.clone(),
            joints: s.joints.clone(),
            base: s.base_mode,
            rate: s.rate,
            motion_end: s.t_f,
            eta: Some(s.eta),
            kind: s.profile_kind,
            // As read back from the folder (see `read_law`).
            profile: bounded_snap(s.profile_kind, s.eta)
                .unwrap_or_else(|_| solution.profile.clone()),
            status: serde_name(&s.status),
            peaks: s.peaks.clone(),
            binding: s.binding.clone(),
            limits: Some(s.limits.clone()),
            optimized: Some(Optimized {
                initial_eta: Some(s.initial.eta),
                initial_t_f: Some(s.initial.t_f),
                gain_percent: Some(s.gain_percent),
                worst_ratio: Some(s.worst_ratio),
                iterations: Some(s.iterations),
            }),
            t: solution.plan.t.clone(),
            q,
            qd,
            tau_m,
            f_b,
        })
    }

    /// The report of a simulation in memory and the plan it simulated (whose folder is the
    /// one the simulation's summary names).
    pub fn from_simulation(plan: &PlanOutcome, run: &SimOutcome) -> Contents {
        let plan = PlanData::from_outcome(plan, Path::new(&run.summary.plan));
        Contents::Simulate(
            plan,
            Box::new(RunData::from_outcome(run, "simulated".into())),
        )
    }

    /// The report of a comparison in memory; `dir` is the folder it is (or will be) written
    /// to, `base` the scenario's base mode (whose plan the page shows).
    pub fn from_comparison(comparison: &Comparison, dir: &Path, base: BaseMode) -> Contents {
        let plans = [
            ("plan-fixed", &comparison.plan_fixed),
            ("plan-free", &comparison.plan_free),
        ];
        let plan_of = |folder: &str| {
            let (name, outcome) = plans
                .iter()
                .find(|(name, _)| *name == folder)
                .unwrap_or(&plans[0]);
            PlanData::from_outcome(outcome, &dir.join(name))
        };
        let mut groups: Vec<(String, PlanData, Vec<RunData>)> = Vec::new();
        for row in &comparison.rows {
            let run = RunData::from_outcome(&row.outcome, row.command.to_string());
            match groups.iter_mut().find(|(b, _, _)| b == row.base) {
                Some((_, _, runs)) => runs.push(run),
                None => groups.push((row.base.to_string(), plan_of(row.plan_folder), vec![run])),
            }
        }
        let main = plans
            .iter()
            .find(|(_, p)| p.summary.base_mode == base)
            .unwrap_or(&plans[0]);
        let rows = comparison
            .summary
            .rows
            .iter()
            .map(|r| {
                let finite = |x: f64| x.is_finite().then_some(x);
                RowFile {
                    base: Some(r.base.clone()),
                    command: Some(r.command.clone()),
                    folder: r.folder.clone(),
                    max_error_during: finite(r.max_error_during),
                    max_error_after: finite(r.max_error_after),
                    residual_vibration: finite(r.residual_vibration),
                }
            })
            .collect();
        Contents::Compare(CompareData {
            scenario: comparison.summary.scenario.clone(),
            rows,
            plan: PlanData::from_outcome(main.1, &dir.join(main.0)),
            groups,
        })
    }

    /// The contents of a folder written by `plan`, `optimize`, `simulate` or `compare`, read
    /// through [`crate::io`]; `scenario_base` is the scenario's base mode (a comparison shows
    /// the plan made for it).
    pub fn read(dir: &Path, scenario_base: BaseMode) -> Result<Contents, Error> {
        if !dir.is_dir() {
            return Err(Error::Usage(format!(
                "'{}' does not exist or is not a folder",
                dir.display()
            )));
        }
        if dir.join(COMPARE_FILE).is_file() {
            return read_compare(dir, scenario_base);
        }
        if dir.join(SIMULATION_FILE).is_file() {
            let plan = PlanData::read(&RunData::plan_dir(dir)?)?;
            let run = RunData::read(dir, "simulated".into(), plan.joints.len())?;
            return Ok(Contents::Simulate(plan, Box::new(run)));
        }
        if dir.join(TRAJECTORY_FILE).is_file() {
            let plan = PlanData::read(dir)?;
            return Ok(if plan.optimized.is_some() {
                Contents::Optimize(plan)
            } else {
                Contents::Plan(plan)
            });
        }
        Err(Error::Usage(format!(
            "'{}' holds none of {COMPARE_FILE}, {SIMULATION_FILE} or {TRAJECTORY_FILE}: expected \
             a folder written by flextraj plan, optimize, simulate or compare",
            dir.display()
        )))
    }

    /// The plan whose settings, peaks and figures the page shows.
    fn plan(&self) -> &PlanData {
        match self {
            Contents::Plan(p) | Contents::Optimize(p) | Contents::Simulate(p, _) => p,
            Contents::Compare(c) => &c.plan,
        }
    }

    /// The name of the scenario the contents were made with.
    pub fn scenario_name(&self) -> &str {
        match self {
            Contents::Compare(c) => &c.scenario,
            _ => &self.plan().scenario,
        }
    }

    /// Refuses to report contents made with another scenario than `scenario` (the spectrum and
    /// the page's text come from the scenario); `dir` names the contents in the message.
    pub fn check_scenario(&self, dir: &Path, scenario: &Scenario) -> Result<(), Error> {
        let name = self.scenario_name();
        if name == scenario.name {
            Ok(())
        } else {
            Err(Error::Usage(format!(
                "'{}' was made with scenario '{name}', but scenario '{}' is loaded: pass the \
                 scenario file as the second argument",
                dir.display(),
                scenario.name
            )))
        }
    }
}

/// The plan folder that the simulate folder `dir` names in its summary: as written, else the
/// folder of that name next to `dir`.
pub fn plan_folder_of(dir: &Path) -> Result<PathBuf, Error> {
    RunData::plan_dir(dir)
}

fn read_compare(dir: &Path, scenario_base: BaseMode) -> Result<Contents, Error> {
    let file = dir.join(COMPARE_FILE);
    let record: CompareFile = io::read_json(&file)?;
    if record.rows.is_empty() {
        return Err(IoError::format(&file, "no 'rows', expected the comparison table").into());
    }
    let mut groups: Vec<(String, PlanData, Vec<RunData>)> = Vec::new();
    for row in &record.rows {
        let folder = dir.join(&row.folder);
        let base = row.base.clone().unwrap_or_default();
        let label = row.command.clone().unwrap_or_default();
        let plan_dir = RunData::plan_dir(&folder)?;
        match groups.iter_mut().find(|(b, _, _)| *b == base) {
            Some((_, plan, runs)) => runs.push(RunData::read(&folder, label, plan.joints.len())?),
            None => {
                let plan = PlanData::read(&plan_dir)?;
                let run = RunData::read(&folder, label, plan.joints.len())?;
                groups.push((base, plan, vec![run]));
            }
        }
    }
    let plans = ["plan-fixed", "plan-controlled", "plan-free"]
        .iter()
        .map(|name| dir.join(name))
        .filter(|p| p.join(TRAJECTORY_FILE).is_file())
        .map(|p| PlanData::read(&p))
        .collect::<Result<Vec<_>, Error>>()?;
    let plan = match plans.iter().position(|p| p.base == scenario_base) {
        Some(i) => plans.into_iter().nth(i),
        None => plans.into_iter().next(),
    }
    .ok_or_else(|| IoError::format(dir, "no plan-fixed or plan-free folder"))?;
    Ok(Contents::Compare(CompareData {
        scenario: record.scenario,
        rows: record.rows,
        plan,
        groups,
    }))
}

impl SettingsFile {
    fn from_summary(s: &SimSummary) -> SettingsFile {
        SettingsFile {
            command: Some(s.settings.command.as_str().to_string()),
            drive: Some(s.settings.drive.as_str().to_string()),
            base_mode: serde_name(&s.settings.base_mode),
            settle: Some(s.settings.settle),
        }
    }
}

impl MetricsFile {
    fn from_summary(s: &SimSummary) -> MetricsFile {
        let finite = |x: f64| x.is_finite().then_some(x);
        let m = &s.metrics;
        MetricsFile {
            joints: m
                .joints
                .iter()
                .map(|j| RowMetrics {
                    name: Some(j.name.clone()),
                    rms_motion: finite(j.rms_motion),
                    max_motion: finite(j.max_motion),
                    rms_after: j.rms_after.and_then(finite),
                    max_after: j.max_after.and_then(finite),
                    residual_vibration: j.residual_vibration.and_then(finite),
                })
                .collect(),
            overall: RowMetrics {
                name: None,
                rms_motion: finite(m.overall.rms_motion),
                max_motion: finite(m.overall.max_motion),
                rms_after: m.overall.rms_after.and_then(finite),
                max_after: m.overall.max_after.and_then(finite),
                residual_vibration: m.overall.residual_vibration.and_then(finite),
            },
        }
    }
}

#[cfg(test)]
mod tests;
