//! `flextraj report`: the figures of the paper (Figs. 5–10) and a self-contained HTML report
//! from a folder written by `plan`, `optimize`, `simulate` or `compare`.
//!
//! What the folder holds decides what is drawn:
//!
//! | folder | recognised by | figures |
//! |---|---|---|
//! | plan, optimize | `trajectory.csv` + `summary.json` | motor torques, joint speeds, base wrench (controlled base), profile, spectrum |
//! | simulate | `simulation.csv` + `summary.json` naming its plan | the plan's, plus joint angles and tracking error of the run |
//! | compare | `compare.json` | joint angles per base (Figs. 5–6), tracking errors of every run, the figures of the plan made for the scenario's base mode |
//!
//! The profile λ(t) and its derivatives are recomputed from the folder's η and profile family
//! with [`flextraj::profile::Profile`] on the plan's sample times (its duration is checked
//! against the folder's `T_f`). The spectrum is the Fourier magnitude `|Q_j(f)| = |Q̇_j(f)| /
//! (2π f)` of each desired joint rate (rad·s against Hz) with the arm's locked-motor natural
//! frequencies at the first and the last configuration of the plan, for the plan's base mode
//! ([`flextraj::sim::locked_motor_frequencies`]).
//!
//! Units as in the files: s, rad, rad/s, N·m, N; the base wrench is `[τ_b; F_b]` on the base, in
//! frame B, about the base centre of mass.

use anyhow::{bail, Context};
use flextraj::io::{ensure_dir, write_atomic, FolderKind, OutputFolder};
use flextraj::plot::figures::{self, Curve, Traces};
use flextraj::plot::spectrum::{Spectrum, SpectrumPlanner};
use flextraj::plot::{Figure, Report, Table};
use flextraj::profile::{Kind, Limits, Profile};
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::locked_motor_frequencies;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Image formats written for each figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// PNG only.
    Png,
    /// SVG only.
    Svg,
    /// Both PNG and SVG.
    Both,
}

/// Arguments of `flextraj report`.
#[derive(clap::Args)]
#[command(after_help = "\
Reads a folder written by `flextraj plan`, `optimize`, `simulate` or `compare`. Writes into --out
(DIR by default):
  figures/<name>.png and/or .svg   joint-angles-<base>-base, tracking-error (simulate, compare),
                                   motor-torques, joint-speeds, base-wrench (controlled base),
                                   profile, spectrum
  report.html                      scenario, results, binding constraints and every figure, in
                                   one file that refers to no other resource.")]
pub struct Args {
    /// Folder written by plan, optimize, simulate or compare.
    pub dir: PathBuf,
    /// Scenario file (TOML) the folder was made from; by default the folder's own copy
    /// (DIR/scenario.toml), or the built-in case study for a folder without one.
    pub scenario: Option<PathBuf>,
    /// Output folder (created if needed); DIR when omitted.
    #[arg(long, value_name = "DIR2")]
    pub out: Option<PathBuf>,
    /// Image formats of the figure files.
    #[arg(long, value_enum, default_value_t = Format::Both)]
    pub format: Format,
}

/// The numeric columns of a CSV file, by header name.
struct Columns {
    path: PathBuf,
    header: Vec<String>,
    data: Vec<Vec<f64>>,
}

impl Columns {
    fn read(path: &Path) -> anyhow::Result<Columns> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read '{}'", path.display()))?;
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .with_context(|| format!("'{}': empty file, expected a header line", path.display()))?
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let mut data = vec![Vec::new(); header.len()];
        for (row, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != header.len() {
                bail!(
                    "'{}', row {}: {} values, expected {} (one per header column)",
                    path.display(),
                    row + 1,
                    cells.len(),
                    header.len()
                );
            }
            for ((column, cell), name) in data.iter_mut().zip(cells).zip(&header) {
                let v = cell.trim().parse::<f64>().with_context(|| {
                    format!(
                        "'{}', row {}, column '{name}': '{cell}' is not a number",
                        path.display(),
                        row + 1
                    )
                })?;
                column.push(v);
            }
        }
        Ok(Columns {
            path: path.to_owned(),
            header,
            data,
        })
    }

    fn has(&self, name: &str) -> bool {
        self.header.iter().any(|h| h == name)
    }

    fn get(&self, name: &str) -> anyhow::Result<&[f64]> {
        match self.header.iter().position(|h| h == name) {
            Some(i) => Ok(&self.data[i]),
            None => bail!("'{}': no column '{name}'", self.path.display()),
        }
    }

    /// Columns `prefix_1 … prefix_n`.
    fn group(&self, prefix: &str, n: usize) -> anyhow::Result<Vec<Vec<f64>>> {
        (1..=n)
            .map(|i| self.get(&format!("{prefix}_{i}")).map(<[f64]>::to_vec))
            .collect()
    }
}

fn read_json(path: &Path) -> anyhow::Result<Value> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read '{}'", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("'{}': not valid JSON", path.display()))
}

fn number(summary: &Value, key: &str, file: &Path) -> anyhow::Result<f64> {
    summary[key].as_f64().with_context(|| {
        format!(
            "'{}': key '{key}' is {}, expected a number",
            file.display(),
            summary[key]
        )
    })
}

/// Per-joint values of a list, e.g. the motor-torque limits; `None` when absent or null.
fn per_joint(value: &Value, n: usize) -> Option<Vec<f64>> {
    let list: Vec<f64> = value.as_array()?.iter().filter_map(Value::as_f64).collect();
    (list.len() == n).then_some(list)
}

/// A plan or optimize folder.
struct PlanData {
    dir: PathBuf,
    summary: Value,
    joints: Vec<String>,
    base: BaseMode,
    rate: f64,
    motion_end: f64,
    eta: Limits,
    kind: Kind,
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    tau_m: Vec<Vec<f64>>,
    f_b: Option<Vec<Vec<f64>>>,
}

impl PlanData {
    fn read(dir: &Path) -> anyhow::Result<PlanData> {
        let file = dir.join("summary.json");
        let summary = read_json(&file)?;
        let joints: Vec<String> = summary["joints"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|v| v.as_str().map(String::from))
                    .collect()
            })
            .unwrap_or_default();
        if joints.is_empty() {
            bail!("'{}': no joint names under 'joints'", file.display());
        }
        let n = joints.len();
        let base: BaseMode =
            serde_json::from_value(summary["base_mode"].clone()).with_context(|| {
                format!(
                    "'{}': base_mode {}, expected fixed, controlled or free",
                    file.display(),
                    summary["base_mode"]
                )
            })?;
        let kind: Kind = match &summary["profile_kind"] {
            Value::Null => Kind::default(),
            v => serde_json::from_value(v.clone()).with_context(|| {
                format!(
                    "'{}': profile_kind {v}, expected recursive or optimal",
                    file.display()
                )
            })?,
        };
        let eta = match per_joint(&summary["eta"], 4).as_deref() {
            Some(&[v, a, j, s]) => Limits { v, a, j, s },
            _ => bail!(
                "'{}': eta {}, expected four numbers [V, A, J, S]",
                file.display(),
                summary["eta"]
            ),
        };
        let cols = Columns::read(&dir.join("trajectory.csv"))?;
        let f_b = if cols.has("f_b_1") {
            Some(cols.group("f_b", 6)?)
        } else {
            None
        };
        Ok(PlanData {
            rate: number(&summary, "rate", &file)?,
            motion_end: number(&summary, "T_f", &file)?,
            t: cols.get("t")?.to_vec(),
            q: cols.group("q", n)?,
            qd: cols.group("qd", n)?,
            tau_m: cols.group("tau_m", n)?,
            f_b,
            dir: dir.to_owned(),
            summary,
            joints,
            base,
            eta,
            kind,
        })
    }

    fn joint_refs(&self) -> Vec<&str> {
        self.joints.iter().map(String::as_str).collect()
    }

    /// The configuration at sample `k`.
    fn configuration(&self, k: usize) -> Vec<f64> {
        self.q.iter().map(|c| c[k]).collect()
    }
}

/// A simulate folder.
struct RunData {
    label: String,
    summary: Value,
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    err: Vec<Vec<f64>>,
}

impl RunData {
    fn read(dir: &Path, label: String, n: usize) -> anyhow::Result<RunData> {
        let summary = read_json(&dir.join("summary.json"))?;
        let cols = Columns::read(&dir.join("simulation.csv"))?;
        Ok(RunData {
            label,
            summary,
            t: cols.get("t")?.to_vec(),
            q: cols.group("q", n)?,
            err: cols.group("err", n)?,
        })
    }

    /// The plan folder named in a simulate summary: as written, else next to `dir` under the
    /// same folder name (a moved tree).
    fn plan_dir(dir: &Path) -> anyhow::Result<PathBuf> {
        let file = dir.join("summary.json");
        let summary = read_json(&file)?;
        let named = summary["plan"].as_str().with_context(|| {
            format!(
                "'{}': no 'plan' folder named, expected a simulate summary",
                file.display()
            )
        })?;
        let named = PathBuf::from(named);
        let sibling = named
            .file_name()
            .and_then(|name| dir.parent().map(|p| p.join(name)));
        [Some(named.clone()), sibling]
            .into_iter()
            .flatten()
            .find(|p| p.join("trajectory.csv").is_file())
            .with_context(|| {
                format!(
                    "'{}': its plan folder '{}' holds no trajectory.csv (nor does one of that name next to it)",
                    file.display(),
                    named.display()
                )
            })
    }
}

/// What a folder holds.
enum Contents {
    Plan(PlanData),
    Optimize(PlanData),
    Simulate(PlanData, RunData),
    Compare {
        summary: Value,
        plan: PlanData,
        groups: Vec<(String, PlanData, Vec<RunData>)>,
    },
}

fn detect(dir: &Path, scenario_base: BaseMode) -> anyhow::Result<Contents> {
    if !dir.is_dir() {
        bail!("'{}' does not exist or is not a folder", dir.display());
    }
    if dir.join("compare.json").is_file() {
        return read_compare(dir, scenario_base);
    }
    if dir.join("simulation.csv").is_file() {
        let plan = PlanData::read(&RunData::plan_dir(dir)?)?;
        let run = RunData::read(dir, "simulated".into(), plan.joints.len())?;
        return Ok(Contents::Simulate(plan, run));
    }
    if dir.join("trajectory.csv").is_file() {
        let plan = PlanData::read(dir)?;
        let optimized = plan.summary.get("initial").is_some();
        return Ok(if optimized {
            Contents::Optimize(plan)
        } else {
            Contents::Plan(plan)
        });
    }
    bail!(
        "'{}' holds none of compare.json, simulation.csv or trajectory.csv: expected a folder \
         written by flextraj plan, optimize, simulate or compare",
        dir.display()
    )
}

fn read_compare(dir: &Path, scenario_base: BaseMode) -> anyhow::Result<Contents> {
    let file = dir.join("compare.json");
    let summary = read_json(&file)?;
    let rows = summary["rows"]
        .as_array()
        .filter(|r| !r.is_empty())
        .with_context(|| {
            format!(
                "'{}': no 'rows', expected the comparison table",
                file.display()
            )
        })?;
    let mut groups: Vec<(String, PlanData, Vec<RunData>)> = Vec::new();
    for row in rows {
        let text = |k: &str| row[k].as_str().unwrap_or_default().to_string();
        let folder = dir.join(text("folder"));
        let base = text("base");
        let plan_dir = RunData::plan_dir(&folder)?;
        match groups.iter_mut().find(|(b, _, _)| *b == base) {
            Some((_, plan, runs)) => {
                runs.push(RunData::read(&folder, text("command"), plan.joints.len())?)
            }
            None => {
                let plan = PlanData::read(&plan_dir)?;
                let run = RunData::read(&folder, text("command"), plan.joints.len())?;
                groups.push((base, plan, vec![run]));
            }
        }
    }
    let plan_dir = ["plan-fixed", "plan-controlled", "plan-free"]
        .iter()
        .map(|name| dir.join(name))
        .filter(|p| p.join("trajectory.csv").is_file())
        .map(|p| PlanData::read(&p))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let plan = match plan_dir.iter().position(|p| p.base == scenario_base) {
        Some(i) => plan_dir.into_iter().nth(i),
        None => plan_dir.into_iter().next(),
    }
    .with_context(|| format!("'{}': no plan-fixed or plan-free folder", dir.display()))?;
    Ok(Contents::Compare {
        summary,
        plan,
        groups,
    })
}

/// A figure to write, with its file stem and caption.
struct Rendered {
    stem: String,
    figure: Figure,
    caption: String,
}

/// The figures of a plan: motor torques (Fig. 7), joint speeds (Fig. 8), base wrench (Fig. 9,
/// controlled base), the profile, the spectrum (Fig. 10).
fn plan_figures(plan: &PlanData, scenario: &Scenario) -> anyhow::Result<Vec<Rendered>> {
    let n = plan.joints.len();
    let joints = plan.joint_refs();
    let limits = &plan.summary["limits"];
    let mut out = Vec::new();

    let torque = Traces {
        label: "τ_{m}",
        t: &plan.t,
        channels: &plan.tau_m,
    };
    let figure = match per_joint(&limits["motor_torque"], n) {
        Some(l) => figures::motor_torques(&joints, &torque, &l)?,
        None => {
            let mut f = figures::joint_speeds(&joints, &torque, None)?;
            f.title = "Motor torques".into();
            for p in &mut f.panels {
                p.y_label = "motor torque [N·m]".into();
                p.title = p.title.replace("rad/s", "N·m");
            }
            f
        }
    };
    out.push(Rendered {
        stem: "motor-torques".into(),
        figure,
        caption: format!(
            "Motor torques τ_{{m}}(t) of the {} plan (N·m) with their limits ±τ_{{max}} (paper Fig. 7).",
            plan.base
        ),
    });

    let speed = Traces {
        label: "q̇_{d}",
        t: &plan.t,
        channels: &plan.qd,
    };
    let speed_limits = per_joint(&limits["joint_speed"], n);
    out.push(Rendered {
        stem: "joint-speeds".into(),
        figure: figures::joint_speeds(&joints, &speed, speed_limits.as_deref())?,
        caption: "Desired link speeds q̇_{d}(t) (rad/s), with their limits ±q̇_{max} where the \
                  scenario sets them (paper Fig. 8)."
            .into(),
    });

    if let Some(f_b) = &plan.f_b {
        let wrench = Traces {
            label: "f_{b}",
            t: &plan.t,
            channels: f_b,
        };
        let torque = per_joint(&limits["base_torque"], 3);
        let force = per_joint(&limits["base_force"], 3);
        let bounds = match (torque, force) {
            (Some(t), Some(f)) => Some([t[0], t[1], t[2], f[0], f[1], f[2]]),
            _ => None,
        };
        out.push(Rendered {
            stem: "base-wrench".into(),
            figure: figures::base_wrench(&wrench, bounds.as_ref())?,
            caption: "Wrench f_{b} = [τ_{b}; F_{b}] that holds the controlled base still, on the \
                      base, in frame B, about the base centre of mass (N·m, N), with its limits \
                      (paper Fig. 9)."
                .into(),
        });
    }

    out.push(Rendered {
        stem: "profile".into(),
        figure: profile_figure(plan)?,
        caption: format!(
            "The {} motion profile λ(t) for η = {} and its four derivatives, with the bounds η.",
            plan.kind.as_str(),
            list(&plan.summary["eta"])
        ),
    });

    let (figure, natural) = spectrum_figure(plan, scenario)?;
    out.push(Rendered {
        stem: "spectrum".into(),
        figure,
        caption: format!(
            "Fourier magnitude of the desired joint motions |Q_{{j}}(f)| = |Q̇_{{j}}(f)|/(2πf) \
             against the arm's locked-motor natural frequencies ({} base) at the first and last \
             configuration of the path: {} Hz (paper Fig. 10).",
            plan.base,
            natural
                .iter()
                .map(|f| format!("{f:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    });
    Ok(out)
}

/// λ(t) and its derivatives recomputed from η, segment by segment.
fn profile_figure(plan: &PlanData) -> anyhow::Result<Figure> {
    let profile = Profile::new(plan.kind, plan.eta, 1.0).with_context(|| {
        format!(
            "'{}': the time law of its η cannot be rebuilt",
            plan.dir.display()
        )
    })?;
    let duration = profile.duration();
    if (duration - plan.motion_end).abs() > 1e-6 * plan.motion_end.max(1.0) {
        bail!(
            "'{}': T_f = {} s, but the {} profile of its η lasts {duration} s",
            plan.dir.display(),
            plan.motion_end,
            plan.kind.as_str()
        );
    }
    let (t, d) = profile_samples(&profile, 2000);
    let bounds = plan.eta.to_array();
    Ok(figures::profile(
        &t,
        [&d[0], &d[1], &d[2], &d[3], &d[4]],
        Some(&bounds),
    )?)
}

/// `[λ, λ̇, λ̈, λ⃛, λ⁗]` sampled segment by segment from each segment's own polynomial, about
/// `points` samples in all: every segment contributes its start (right-hand limits) and its end
/// (left-hand limits), so each snap pulse shows at full height however short it is (the
/// recursive profile's snap phases can be shorter than a control period).
fn profile_samples(profile: &Profile, points: usize) -> (Vec<f64>, [Vec<f64>; 5]) {
    let total = profile.duration();
    let mut t = Vec::with_capacity(points + 32);
    let mut d: [Vec<f64>; 5] = Default::default();
    for segment in profile.segments().iter().filter(|s| s.duration > 0.0) {
        let m = ((segment.duration / total * points as f64).ceil() as usize).max(1);
        for k in 0..=m {
            let tau = segment.duration * k as f64 / m as f64;
            t.push(segment.t0 + tau);
            for (column, value) in d.iter_mut().zip(segment.state_at(tau)) {
                column.push(value);
            }
        }
    }
    (t, d)
}

/// The spectrum of the desired joint rates and the natural frequencies drawn on it (Hz).
fn spectrum_figure(plan: &PlanData, scenario: &Scenario) -> anyhow::Result<(Figure, Vec<f64>)> {
    let model = &scenario.model;
    if model.dof() != plan.joints.len() {
        bail!(
            "'{}': {} joints, but scenario '{}' has {}",
            plan.dir.display(),
            plan.joints.len(),
            scenario.name,
            model.dof()
        );
    }
    let mut ws = flextraj::dynamics::Workspace::new(model);
    let last = plan.t.len().saturating_sub(1);
    let mut natural = Vec::new();
    for k in [0, last] {
        let f = locked_motor_frequencies(model, &mut ws, &plan.configuration(k), plan.base)?;
        natural.extend(f.iter().copied().filter(|f| *f > 0.0));
    }
    natural.sort_by(f64::total_cmp);
    let mut planner = SpectrumPlanner::for_signal(plan.t.len(), 4)?;
    let mut spectra = Vec::with_capacity(plan.qd.len());
    for rate in &plan.qd {
        let mut s = Spectrum::default();
        planner.motion_magnitude(rate, 1.0 / plan.rate, &mut s)?;
        spectra.push(s);
    }
    let curves: Vec<Curve<'_>> = spectra
        .iter()
        .zip(&plan.joints)
        .map(|(s, name)| Curve {
            label: name,
            x: &s.frequency,
            y: &s.magnitude,
        })
        .collect();
    Ok((figures::spectrum(&curves, &natural)?, natural))
}

/// Desired angles held at their final value up to `t_end`, so that they span the runs.
fn desired_until(plan: &PlanData, t_end: f64) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mut t = plan.t.clone();
    let mut q = plan.q.clone();
    if t.last().is_some_and(|&l| t_end > l) {
        t.push(t_end);
        for c in &mut q {
            let last = c[c.len() - 1];
            c.push(last);
        }
    }
    (t, q)
}

/// Joint angles desired vs simulated (Figs. 5–6).
fn joint_angles_figure(plan: &PlanData, runs: &[&RunData]) -> anyhow::Result<Figure> {
    let t_end = runs
        .iter()
        .filter_map(|r| r.t.last().copied())
        .fold(0.0, f64::max);
    let (t, q) = desired_until(plan, t_end);
    let desired = Traces {
        label: "desired q_{d}",
        t: &t,
        channels: &q,
    };
    let traces: Vec<Traces<'_>> = runs
        .iter()
        .map(|r| Traces {
            label: &r.label,
            t: &r.t,
            channels: &r.q,
        })
        .collect();
    Ok(figures::joint_angles(
        &plan.joint_refs(),
        &desired,
        &traces,
        Some(plan.motion_end),
    )?)
}

/// Tracking errors of `runs`, each with its legend label.
fn tracking_error_figure(plan: &PlanData, runs: &[(String, &RunData)]) -> anyhow::Result<Figure> {
    let traces: Vec<Traces<'_>> = runs
        .iter()
        .map(|(label, r)| Traces {
            label,
            t: &r.t,
            channels: &r.err,
        })
        .collect();
    Ok(figures::tracking_error(
        &plan.joint_refs(),
        &traces,
        Some(plan.motion_end),
    )?)
}

/// `v` with at most four significant digits (no trailing zeros), "—" when absent.
fn num(v: &Value) -> String {
    if let Some(i) = v.as_i64() {
        return i.to_string();
    }
    match v.as_f64() {
        Some(x) if x.fract() == 0.0 && x.abs() < 1e9 => format!("{x:.0}"),
        Some(x) if (1e-3..1e5).contains(&x.abs()) => {
            let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
            let text = format!("{x:.digits$}");
            if text.contains('.') {
                text.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                text
            }
        }
        Some(x) => format!("{x:.3e}"),
        None => match v {
            Value::String(s) => s.clone(),
            Value::Bool(b) => b.to_string(),
            _ => "—".into(),
        },
    }
}

fn percent(v: &Value) -> String {
    v.as_f64()
        .map_or("—".into(), |r| format!("{:.1} %", 100.0 * r))
}

fn list(v: &Value) -> String {
    match v.as_array() {
        Some(a) => format!("[{}]", a.iter().map(num).collect::<Vec<_>>().join(", ")),
        None => num(v),
    }
}

/// Scenario and settings of a plan as key/value pairs.
fn plan_key_values(plan: &PlanData) -> Vec<(String, String)> {
    let s = &plan.summary;
    let mut kv = vec![
        ("scenario".to_string(), num(&s["scenario"])),
        ("plan folder".into(), plan.dir.display().to_string()),
        ("base mode".into(), plan.base.to_string()),
        ("joints".into(), plan.joints.join(", ")),
        (
            "η = [λ̇_{max}, λ̈_{max}, λ⃛_{max}, λ⁗_{max}]".into(),
            list(&s["eta"]),
        ),
        ("profile".into(), plan.kind.as_str().to_string()),
        ("T_{f} [s]".into(), num(&s["T_f"])),
        ("control rate [Hz]".into(), num(&s["rate"])),
        ("status".into(), num(&s["status"])),
    ];
    let limits = &s["limits"];
    for (key, label) in [
        ("motor_torque", "τ_{m,max} [N·m]"),
        ("joint_speed", "q̇_{max} [rad/s]"),
        ("base_torque", "τ_{b,max} [N·m]"),
        ("base_force", "F_{b,max} [N]"),
    ] {
        if !limits[key].is_null() {
            kv.push((label.into(), list(&limits[key])));
        }
    }
    kv
}

/// Peaks of the constrained quantities per joint and per base-wrench component.
fn peaks_table(plan: &PlanData) -> Table {
    let peaks = &plan.summary["peaks"];
    let binding: Vec<(String, String)> = plan.summary["binding"]
        .as_array()
        .map(|b| {
            b.iter()
                .map(|v| (num(&v["constraint"]), num(&v["name"])))
                .collect()
        })
        .unwrap_or_default();
    let mut table = Table::new(
        "Peak values over the motion",
        [
            "quantity",
            "joint / component",
            "peak",
            "limit",
            "share of limit",
            "at t [s]",
        ],
    );
    for (key, constraint, quantity) in [
        ("tau_m", "motor_torque", "|τ_{m}| [N·m]"),
        ("qd", "joint_speed", "|q̇| [rad/s]"),
        ("f_b", "base_wrench", "|f_{b}| [N·m, N]"),
    ] {
        for p in peaks[key].as_array().into_iter().flatten() {
            let cells = [
                quantity.to_string(),
                num(&p["name"]),
                num(&p["peak"]),
                num(&p["limit"]),
                percent(&p["ratio"]),
                num(&p["time"]),
            ];
            if binding.contains(&(constraint.to_string(), num(&p["name"]))) {
                table = table.emphasized_row(cells);
            } else {
                table = table.row(cells);
            }
        }
    }
    table
}

fn binding_table(plan: &PlanData) -> Table {
    let mut table = Table::new(
        "Binding constraints (the largest share of its limit, and any within 0.5 % of it)",
        [
            "constraint",
            "joint / component",
            "peak",
            "limit",
            "share",
            "t [s]",
            "λ",
        ],
    );
    for b in plan.summary["binding"].as_array().into_iter().flatten() {
        table = table.emphasized_row([
            num(&b["constraint"]),
            num(&b["name"]),
            num(&b["peak"]),
            num(&b["limit"]),
            percent(&b["ratio"]),
            num(&b["time"]),
            num(&b["lambda"]),
        ]);
    }
    table
}

fn run_metrics_table(run: &RunData) -> Table {
    let mut table = Table::new(
        format!("Tracking error of the {} run, q − q_{{d}} [rad]", run.label),
        [
            "joint",
            "RMS during",
            "max during",
            "RMS after",
            "max after",
            "residual vibration",
        ],
    );
    let metrics = &run.summary["metrics"];
    let rows = metrics["joints"].as_array().into_iter().flatten();
    for (name, m) in rows.map(|m| (num(&m["name"]), m)).chain(std::iter::once((
        "all joints".to_string(),
        &metrics["overall"],
    ))) {
        table = table.row([
            name,
            num(&m["rms_motion"]),
            num(&m["max_motion"]),
            num(&m["rms_after"]),
            num(&m["max_after"]),
            num(&m["residual_vibration"]),
        ]);
    }
    table
}

fn compare_table(summary: &Value) -> Table {
    let mut table = Table::new(
        "Section 6.1 comparisons: link error q − q_{d} [rad]",
        [
            "base",
            "command",
            "max during motion",
            "max after",
            "residual vibration",
        ],
    );
    for r in summary["rows"].as_array().into_iter().flatten() {
        table = table.row([
            num(&r["base"]),
            num(&r["command"]),
            num(&r["max_error_during"]),
            num(&r["max_error_after"]),
            num(&r["residual_vibration"]),
        ]);
    }
    table
}

fn slug(text: &str) -> String {
    let s: String = text
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    s.split('-')
        .filter(|p| !p.is_empty())
        .collect::<Vec<_>>()
        .join("-")
}

/// The figures and the report's page for what the folder holds.
fn build(contents: &Contents, scenario: &Scenario) -> anyhow::Result<(Report, Vec<Rendered>)> {
    let (title, plan) = match contents {
        Contents::Plan(p) => ("Plan", p),
        Contents::Optimize(p) => ("Minimum-time plan", p),
        Contents::Simulate(p, _) => ("Simulation", p),
        Contents::Compare { plan, .. } => ("Comparisons", plan),
    };
    let mut report = Report::new(format!("flextraj · {title}: {}", scenario.name))
        .section("Scenario")
        .text(scenario.description.clone())
        .key_values(plan_key_values(plan));
    let mut figs = Vec::new();
    match contents {
        Contents::Plan(p) => {
            report = report.section("Results").table(peaks_table(p));
        }
        Contents::Optimize(p) => {
            let s = &p.summary;
            report = report
                .section("Results")
                .key_values([
                    ("initial η".to_string(), list(&s["initial"]["eta"])),
                    ("initial T_{f} [s]".into(), num(&s["initial"]["T_f"])),
                    ("optimised T_{f} [s]".into(), num(&s["T_f"])),
                    (
                        "time saved".into(),
                        format!("{} %", num(&s["gain_percent"])),
                    ),
                    ("worst share of a limit".into(), percent(&s["worst_ratio"])),
                    ("status".into(), num(&s["status"])),
                    ("iterations".into(), num(&s["iterations"])),
                ])
                .table(peaks_table(p));
        }
        Contents::Simulate(p, run) => {
            let settings = &run.summary["settings"];
            report = report
                .section("Results")
                .key_values([
                    ("command".to_string(), num(&settings["command"])),
                    ("drive".into(), num(&settings["drive"])),
                    ("simulated base".into(), num(&settings["base_mode"])),
                    ("settle after T_{f} [s]".into(), num(&settings["settle"])),
                ])
                .table(run_metrics_table(run))
                .table(peaks_table(p));
            figs.push(Rendered {
                stem: format!("joint-angles-{}-base", slug(&num(&settings["base_mode"]))),
                figure: joint_angles_figure(p, &[run])?,
                caption: "Desired (dashed) and simulated link angles (rad); the grey line marks \
                          the end of the motion."
                    .into(),
            });
            figs.push(Rendered {
                stem: "tracking-error".into(),
                figure: tracking_error_figure(p, &[(run.label.clone(), run)])?,
                caption: "Envelope of the link error |q − q_{d}| (rad, log scale).".into(),
            });
        }
        Contents::Compare {
            summary, groups, ..
        } => {
            report = report.section("Results").table(compare_table(summary));
            for (i, (base, group_plan, runs)) in groups.iter().enumerate() {
                let runs: Vec<&RunData> = runs.iter().collect();
                figs.push(Rendered {
                    stem: format!("joint-angles-{}", slug(base)),
                    figure: joint_angles_figure(group_plan, &runs)?,
                    caption: format!(
                        "{base}: desired (dashed) and simulated link angles (rad) for the {} \
                         commands (paper Fig. {}).",
                        runs.iter()
                            .map(|r| r.label.as_str())
                            .collect::<Vec<_>>()
                            .join(" and "),
                        5 + i
                    ),
                });
            }
            let labelled: Vec<(String, &RunData)> = groups
                .iter()
                .flat_map(|(base, _, runs)| {
                    runs.iter()
                        .map(move |r| (format!("{base}, {}", r.label), r))
                })
                .collect();
            figs.push(Rendered {
                stem: "tracking-error".into(),
                figure: tracking_error_figure(plan, &labelled)?,
                caption: "Envelope of the link error |q − q_{d}| of every run (rad, log scale, \
                          shared range)."
                    .into(),
            });
        }
    }
    report = report
        .section("Binding constraints")
        .table(binding_table(plan));
    figs.extend(plan_figures(plan, scenario)?);
    report = report.section("Figures");
    for f in &figs {
        report = report.figure(f.figure.clone(), f.caption.clone());
    }
    Ok((report, figs))
}

/// Runs `flextraj report`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let own = if args.scenario.is_none() {
        flextraj::io::provenance::read(&args.dir)?
    } else {
        None
    };
    let scenario = match own {
        Some(s) => s,
        None => Scenario::load(args.scenario.as_deref())?,
    };
    let contents = detect(&args.dir, scenario.base_mode)?;
    let made_with = match &contents {
        Contents::Plan(p) | Contents::Optimize(p) | Contents::Simulate(p, _) => &p.summary,
        Contents::Compare { summary, .. } => summary,
    };
    if let Some(name) = made_with["scenario"].as_str() {
        if name != scenario.name {
            bail!(
                "'{}' was made with scenario '{name}', but scenario '{}' is loaded: pass the \
                 scenario file as the second argument",
                args.dir.display(),
                scenario.name
            );
        }
    }
    let (report, figs) = build(&contents, &scenario)?;
    let out = args.out.unwrap_or_else(|| args.dir.clone());
    let figures_dir = out.join("figures");
    ensure_dir(&out)?;
    // The figures are written as one folder, swapped in whole; then the page that shows them.
    let folder = OutputFolder::begin(&figures_dir, FolderKind::Figures, &[])?;
    for f in &figs {
        if matches!(args.format, Format::Png | Format::Both) {
            let bytes = flextraj::plot::to_png_bytes(&f.figure)
                .with_context(|| format!("figure '{}'", f.stem))?;
            folder.file(&format!("{}.png", f.stem), &bytes)?;
        }
        if matches!(args.format, Format::Svg | Format::Both) {
            let svg = flextraj::plot::to_svg_string(&f.figure)
                .with_context(|| format!("figure '{}'", f.stem))?;
            folder.file(&format!("{}.svg", f.stem), svg.as_bytes())?;
        }
    }
    let html = report.to_html().context("report.html")?;
    folder.commit()?;
    write_atomic(&out.join("report.html"), html.as_bytes())?;
    eprintln!(
        "report: {} figures ({}) -> {}, report -> {}",
        figs.len(),
        figs.iter()
            .map(|f| f.stem.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        figures_dir.display(),
        out.join("report.html").display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_samples_keep_every_snap_pulse_and_both_sides_of_each_switch() {
        // A snap bound so large that its pulses last far less than a 400 Hz period.
        let eta = Limits {
            v: 0.16,
            a: 0.063,
            j: 0.0247,
            s: 350.0,
        };
        let profile = Profile::new(Kind::Recursive, eta, 1.0).unwrap();
        let (t, d) = profile_samples(&profile, 2000);
        assert_eq!(t[0], 0.0);
        assert!((t[t.len() - 1] - profile.duration()).abs() < 1e-12);
        assert!(t.windows(2).all(|w| w[1] >= w[0]), "times never go back");
        assert!((d[0][d[0].len() - 1] - 1.0).abs() < 1e-12, "λ(T_f) = 1");
        assert!(d[0].iter().all(|&l| (-1e-12..=1.0 + 1e-12).contains(&l)));
        let peak = |k: usize| d[k].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert_eq!(peak(4), eta.s, "the snap pulses reach ±s");
        for (k, bound) in [(1, eta.v), (2, eta.a), (3, eta.j)] {
            assert!(
                peak(k) <= bound * (1.0 + 1e-12),
                "order {k} within its bound"
            );
        }
        for &s in &d[4] {
            assert!(s == 0.0 || s.abs() == eta.s, "snap {s} is 0 or ±s");
        }
        assert!(t.len() >= 2000 && t.len() < 2100, "{} samples", t.len());
    }

    #[test]
    fn numbers_in_tables() {
        assert_eq!(num(&serde_json::json!(201)), "201");
        assert_eq!(num(&serde_json::json!(75.0)), "75");
        assert_eq!(num(&serde_json::json!(0.04)), "0.04");
        assert_eq!(num(&serde_json::json!(27.89587935652306)), "27.9");
        assert_eq!(num(&serde_json::json!(11.3274)), "11.33");
        assert_eq!(num(&serde_json::json!(2.46e-10)), "2.460e-10");
        assert_eq!(num(&serde_json::json!(null)), "—");
        assert_eq!(num(&serde_json::json!("free")), "free");
        assert_eq!(percent(&serde_json::json!(0.6895)), "69.0 %");
        assert_eq!(slug("fixed base"), "fixed-base");
    }
}
