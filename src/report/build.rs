//! The figures and the page of a report.

use super::{CompareData, Contents, PlanData, RowFile, RunData};
use crate::scenario::Scenario;
use crate::sim::locked_motor_frequencies;
use crate::Error;
use flextraj_plot::figures::{self, Curve, Traces};
use flextraj_plot::spectrum::{Spectrum, SpectrumPlanner};
use flextraj_plot::{Figure, Report, Table};
use flextraj_profile::Profile;

/// A figure of a report, with its file stem and caption.
#[derive(Clone, Debug)]
pub struct ReportFigure {
    /// File name without extension (`motor-torques`, `spectrum`, …).
    pub stem: String,
    /// The figure.
    pub figure: Figure,
    /// Its caption on the page.
    pub caption: String,
}

/// Per-joint values of an optional list, e.g. the motor-torque limits; `None` when absent or
/// not one per joint.
fn per_joint(list: Option<&[f64]>, n: usize) -> Option<Vec<f64>> {
    list.filter(|l| l.len() == n).map(<[f64]>::to_vec)
}

/// The figures of a plan: motor torques (Fig. 7), joint speeds (Fig. 8), base wrench (Fig. 9,
/// controlled base), the profile, the spectrum (Fig. 10).
fn plan_figures(plan: &PlanData, scenario: &Scenario) -> Result<Vec<ReportFigure>, Error> {
    let n = plan.joints.len();
    let joints = plan.joint_refs();
    let limits = plan.limits.as_ref();
    let mut out = Vec::new();

    let torque = Traces {
        label: "τ_{m}",
        t: &plan.t,
        channels: &plan.tau_m,
    };
    let motor_limits = per_joint(limits.and_then(|l| l.motor_torque.as_deref()), n);
    let figure = match motor_limits {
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
    out.push(ReportFigure {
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
    let speed_limits = per_joint(limits.and_then(|l| l.joint_speed.as_deref()), n);
    out.push(ReportFigure {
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
        let torque = limits.and_then(|l| l.base_torque);
        let force = limits.and_then(|l| l.base_force);
        let bounds = match (torque, force) {
            (Some(t), Some(f)) => Some([t[0], t[1], t[2], f[0], f[1], f[2]]),
            _ => None,
        };
        out.push(ReportFigure {
            stem: "base-wrench".into(),
            figure: figures::base_wrench(&wrench, bounds.as_ref())?,
            caption: "Wrench f_{b} = [τ_{b}; F_{b}] that holds the controlled base still, on the \
                      base, in frame B, about the base centre of mass (N·m, N), with its limits \
                      (paper Fig. 9)."
                .into(),
        });
    }

    out.push(ReportFigure {
        stem: "profile".into(),
        figure: profile_figure(plan)?,
        caption: format!(
            "The {} motion profile λ(t) for η = {} and its four derivatives, with the bounds η.",
            plan.kind.as_str(),
            list(plan.eta.as_ref().map(|e| e.as_slice()))
        ),
    });

    let (figure, natural) = spectrum_figure(plan, scenario)?;
    out.push(ReportFigure {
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

/// λ(t) and its derivatives, segment by segment.
fn profile_figure(plan: &PlanData) -> Result<Figure, Error> {
    let (t, d) = profile_samples(&plan.profile, 2000);
    Ok(figures::profile(
        &t,
        [&d[0], &d[1], &d[2], &d[3], &d[4]],
        plan.eta.as_ref(),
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
fn spectrum_figure(plan: &PlanData, scenario: &Scenario) -> Result<(Figure, Vec<f64>), Error> {
    let model = &scenario.model;
    if model.dof() != plan.joints.len() {
        return Err(Error::Usage(format!(
            "'{}': {} joints, but scenario '{}' has {}",
            plan.dir.display(),
            plan.joints.len(),
            scenario.name,
            model.dof()
        )));
    }
    let mut ws = flextraj_dynamics::Workspace::new(model);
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
fn joint_angles_figure(plan: &PlanData, runs: &[&RunData]) -> Result<Figure, Error> {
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
fn tracking_error_figure(plan: &PlanData, runs: &[(String, &RunData)]) -> Result<Figure, Error> {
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

/// `x` with at most four significant digits (no trailing zeros), "—" when not finite (a
/// number a file cannot hold).
fn num(x: f64) -> String {
    if !x.is_finite() {
        return "—".into();
    }
    if x.fract() == 0.0 && x.abs() < 1e9 {
        return format!("{x:.0}");
    }
    if (1e-3..1e5).contains(&x.abs()) {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        let text = format!("{x:.digits$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    } else {
        format!("{x:.3e}")
    }
}

/// [`num`] of a value that may be absent.
fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "—".into(), num)
}

/// A text that may be absent.
fn text(s: Option<&str>) -> String {
    s.map_or_else(|| "—".into(), str::to_string)
}

fn percent(x: Option<f64>) -> String {
    match x {
        Some(r) if r.is_finite() => format!("{:.1} %", 100.0 * r),
        _ => "—".into(),
    }
}

fn list(v: Option<&[f64]>) -> String {
    match v {
        Some(a) => format!(
            "[{}]",
            a.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ")
        ),
        None => "—".into(),
    }
}

/// Scenario and settings of a plan as key/value pairs.
fn plan_key_values(plan: &PlanData) -> Vec<(String, String)> {
    let mut kv = vec![
        ("scenario".to_string(), plan.scenario.clone()),
        ("plan folder".into(), plan.dir.display().to_string()),
        ("base mode".into(), plan.base.to_string()),
        ("joints".into(), plan.joints.join(", ")),
        (
            "η = [λ̇_{max}, λ̈_{max}, λ⃛_{max}, λ⁗_{max}]".into(),
            list(plan.eta.as_ref().map(|e| e.as_slice())),
        ),
        ("profile".into(), plan.kind.as_str().to_string()),
        ("T_{f} [s]".into(), num(plan.motion_end)),
        ("control rate [Hz]".into(), num(plan.rate)),
        ("status".into(), text(plan.status.as_deref())),
    ];
    if let Some(limits) = &plan.limits {
        let torque = limits.base_torque.as_ref().map(|l| l.as_slice());
        let force = limits.base_force.as_ref().map(|l| l.as_slice());
        for (values, label) in [
            (limits.motor_torque.as_deref(), "τ_{m,max} [N·m]"),
            (limits.joint_speed.as_deref(), "q̇_{max} [rad/s]"),
            (torque, "τ_{b,max} [N·m]"),
            (force, "F_{b,max} [N]"),
        ] {
            if values.is_some() {
                kv.push((label.into(), list(values)));
            }
        }
    }
    kv
}

/// Peaks of the constrained quantities per joint and per base-wrench component.
fn peaks_table(plan: &PlanData) -> Table {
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
    for (list, constraint, quantity) in [
        (&plan.peaks.tau_m, "motor_torque", "|τ_{m}| [N·m]"),
        (&plan.peaks.qd, "joint_speed", "|q̇| [rad/s]"),
        (&plan.peaks.f_b, "base_wrench", "|f_{b}| [N·m, N]"),
    ] {
        for p in list {
            let cells = [
                quantity.to_string(),
                p.name.clone(),
                num(p.peak),
                opt(p.limit),
                percent(p.ratio),
                num(p.time),
            ];
            let binding = plan
                .binding
                .iter()
                .any(|b| b.constraint.as_deref() == Some(constraint) && b.name == p.name);
            table = if binding {
                table.emphasized_row(cells)
            } else {
                table.row(cells)
            };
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
    for b in &plan.binding {
        table = table.emphasized_row([
            text(b.constraint.as_deref()),
            b.name.clone(),
            num(b.peak),
            opt(b.limit),
            percent(b.ratio),
            num(b.time),
            num(b.lambda),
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
    let rows = run
        .metrics
        .joints
        .iter()
        .map(|m| (text(m.name.as_deref()), m));
    let all = std::iter::once(("all joints".to_string(), &run.metrics.overall));
    for (name, m) in rows.chain(all) {
        table = table.row([
            name,
            opt(m.rms_motion),
            opt(m.max_motion),
            opt(m.rms_after),
            opt(m.max_after),
            opt(m.residual_vibration),
        ]);
    }
    table
}

fn compare_table(rows: &[RowFile]) -> Table {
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
    for r in rows {
        table = table.row([
            text(r.base.as_deref()),
            text(r.command.as_deref()),
            opt(r.max_error_during),
            opt(r.max_error_after),
            opt(r.residual_vibration),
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

/// The report's page and its figures for `contents`, made with `scenario` (its name and
/// description head the page; its model gives the natural frequencies of the spectrum).
pub fn build(
    contents: &Contents,
    scenario: &Scenario,
) -> Result<(Report, Vec<ReportFigure>), Error> {
    let plan = contents.plan();
    let title = match contents {
        Contents::Plan(_) => "Plan",
        Contents::Optimize(_) => "Minimum-time plan",
        Contents::Simulate(..) => "Simulation",
        Contents::Compare(_) => "Comparisons",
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
            let o = p.optimized.clone().unwrap_or_default();
            report = report
                .section("Results")
                .key_values([
                    (
                        "initial η".to_string(),
                        list(o.initial_eta.as_ref().map(|e| e.as_slice())),
                    ),
                    ("initial T_{f} [s]".into(), opt(o.initial_t_f)),
                    ("optimised T_{f} [s]".into(), num(p.motion_end)),
                    ("time saved".into(), format!("{} %", opt(o.gain_percent))),
                    ("worst share of a limit".into(), percent(o.worst_ratio)),
                    ("status".into(), text(p.status.as_deref())),
                    (
                        "iterations".into(),
                        o.iterations.map_or_else(|| "—".into(), |i| i.to_string()),
                    ),
                ])
                .table(peaks_table(p));
        }
        Contents::Simulate(p, run) => {
            let settings = &run.settings;
            let base = text(settings.base_mode.as_deref());
            report = report
                .section("Results")
                .key_values([
                    ("command".to_string(), text(settings.command.as_deref())),
                    ("drive".into(), text(settings.drive.as_deref())),
                    ("simulated base".into(), base.clone()),
                    ("settle after T_{f} [s]".into(), opt(settings.settle)),
                ])
                .table(run_metrics_table(run))
                .table(peaks_table(p));
            figs.push(ReportFigure {
                stem: format!("joint-angles-{}-base", slug(&base)),
                figure: joint_angles_figure(p, &[&**run])?,
                caption: "Desired (dashed) and simulated link angles (rad); the grey line marks \
                          the end of the motion."
                    .into(),
            });
            figs.push(ReportFigure {
                stem: "tracking-error".into(),
                figure: tracking_error_figure(p, &[(run.label.clone(), &**run)])?,
                caption: "Envelope of the link error |q − q_{d}| (rad, log scale).".into(),
            });
        }
        Contents::Compare(CompareData { rows, groups, .. }) => {
            report = report.section("Results").table(compare_table(rows));
            for (i, (base, group_plan, runs)) in groups.iter().enumerate() {
                let runs: Vec<&RunData> = runs.iter().collect();
                figs.push(ReportFigure {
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
            figs.push(ReportFigure {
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
    let runs: Vec<&RunData> = match contents {
        Contents::Simulate(_, run) => vec![&**run],
        Contents::Compare(c) => c
            .groups
            .iter()
            .filter(|(_, p, _)| p.dir == plan.dir)
            .flat_map(|(_, _, runs)| runs.iter().take(2))
            .collect(),
        _ => Vec::new(),
    };
    if let Ok(figure) = super::view3d::start_end_figure(plan, scenario) {
        figs.push(ReportFigure {
            stem: "bodies".into(),
            figure,
            caption: "The bodies as their collision shapes at the start (solid) and the end \
                      (dashed) of the motion, seen along y and along z (orthographic, m)."
                .into(),
        });
    }
    if let Some(figure) = super::clearance::clearance_figure(plan, scenario)? {
        figs.push(ReportFigure {
            stem: "clearance".into(),
            figure,
            caption: "Smallest distance of each group of checked pairs (m) at the plan's \
                      samples against t, the closest pair of each group named, with the \
                      group's clearance (red); the certified minimum along the continuous \
                      motion is `clearance` in summary.json."
                .into(),
        });
    }
    report = report.section("3D view");
    report = match super::view3d::html(plan, &runs, scenario) {
        Ok(view) => report.html(view),
        Err(e) => report.text(format!("The 3D view is not available: {e}")),
    };
    report = report.section("Figures");
    for f in &figs {
        report = report.figure(f.figure.clone(), f.caption.clone());
    }
    Ok((report, figs))
}

#[cfg(test)]
mod tests {
    use super::*;
    use flextraj_profile::{Kind, Limits};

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
        assert_eq!(num(201.0), "201");
        assert_eq!(num(75.0), "75");
        assert_eq!(num(0.04), "0.04");
        assert_eq!(num(27.89587935652306), "27.9");
        assert_eq!(num(11.3274), "11.33");
        assert_eq!(num(2.46e-10), "2.460e-10");
        assert_eq!(num(f64::NAN), "—");
        assert_eq!(opt(None), "—");
        assert_eq!(text(Some("free")), "free");
        assert_eq!(percent(Some(0.6895)), "69.0 %");
        assert_eq!(percent(Some(f64::NAN)), "—");
        assert_eq!(list(Some(&[1.0, 0.5])), "[1, 0.5]");
        assert_eq!(slug("fixed base"), "fixed-base");
    }
}
