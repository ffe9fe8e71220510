//! Ready-made figures in the vocabulary of Carabis & Wen (2022), from plain arrays.
//!
//! | builder | shows | paper |
//! |---|---|---|
//! | [`joint_angles`] | desired link angles `q_d(t)` against simulated ones, one panel per joint | Figs. 5–6 |
//! | [`tracking_error`] | envelope of `|q(t) − q_d(t)|` on a log scale, one panel per run | — |
//! | [`motor_torques`] | motor torques `τ_m(t)` with `±τ_max` | Fig. 7 |
//! | [`joint_speeds`] | link speeds `q̇(t)` with `±q̇_max` | Fig. 8 |
//! | [`base_wrench`] | base torque and force `f_b = [τ_b; F_b]` (frame B) with limits | Fig. 9 |
//! | [`profile`] | the motion profile `λ(t)` and its four derivatives with the bounds `η` | — |
//! | [`spectrum`] | Fourier magnitude of the desired motion against natural frequencies | Fig. 10 |
//! | [`bode`] | magnitude (dB) and phase of a transfer function, model line and data markers | Fig. 10 |
//! | [`ratio_panels`] | a ratio of two errors against a factor, one panel per case, a line at 1 | Table 3 |
//!
//! Every builder checks the shapes of its inputs ([`Error::Shape`]) and returns an ordinary
//! [`Figure`], which the caller may still adjust (title, size, legend) before rendering.
//! Quantities are SI: time in s, angles in rad, torques in N·m, forces in N, frequencies in Hz.

use crate::color::{palette, Color, BLACK, GREY, LIMIT_RED, PALETTE};
use crate::error::Error;
use crate::figure::{Figure, FigureLegend, LegendPosition, Panel, RefLine, Scale, Series};

/// Sampled time histories of several channels (e.g. one per joint) sharing one time axis.
#[derive(Debug, Clone, Copy)]
pub struct Traces<'a> {
    /// Name of the run, used in legends (e.g. `"naive"`, `"feedforward"`).
    pub label: &'a str,
    /// Sample times, s.
    pub t: &'a [f64],
    /// `channels[j][k]` is channel `j` at `t[k]`.
    pub channels: &'a [Vec<f64>],
}

/// One curve `y(x)` with a legend label.
#[derive(Debug, Clone, Copy)]
pub struct Curve<'a> {
    /// Legend text.
    pub label: &'a str,
    /// Abscissae.
    pub x: &'a [f64],
    /// Ordinates.
    pub y: &'a [f64],
}

/// A frequency response `G(j2πf) = gain · e^{j·phase}`.
#[derive(Debug, Clone, Copy)]
pub struct FrequencyResponse<'a> {
    /// Legend text (e.g. `"model G(s)"`, `"measured"`).
    pub label: &'a str,
    /// Frequencies, Hz (> 0).
    pub frequency: &'a [f64],
    /// `|G|`, dimensionless ratio (drawn in dB, `20 log₁₀ |G|`).
    pub gain: &'a [f64],
    /// `∠G`, rad (drawn in degrees, as given: unwrap it first if needed).
    pub phase: &'a [f64],
}

/// Colours of successive runs: the first (often the naive command) in vermilion, the second
/// (often the feedforward command) in blue, then the rest of the palette.
const RUN_COLORS: [Color; 6] = [
    PALETTE[1], PALETTE[0], PALETTE[2], PALETTE[3], PALETTE[4], PALETTE[5],
];

fn run_color(i: usize) -> Color {
    RUN_COLORS[i % RUN_COLORS.len()]
}

/// Figure width, pixels.
const WIDTH: u32 = 1400;
/// Height of the title band and margins, pixels.
const HEADER: u32 = 60;

/// Height of one grid row, pixels.
fn row_height(rows: usize) -> u32 {
    if rows >= 4 {
        245
    } else {
        290
    }
}

/// A figure of one panel per joint: one column up to three joints, two beyond.
fn joint_grid(title: &str, panels: Vec<Panel>) -> Figure {
    let columns = if panels.len() <= 3 { 1 } else { 2 };
    let rows = panels.len().div_ceil(columns);
    let height = HEADER + rows as u32 * row_height(rows);
    let width = if columns == 1 { 1100 } else { WIDTH };
    Figure {
        title: title.into(),
        width,
        height,
        columns,
        panels,
        legend: FigureLegend::Shared,
    }
}

fn check_traces(traces: &Traces<'_>, what: &str, channels: usize) -> Result<(), Error> {
    if traces.channels.len() != channels {
        return Err(Error::Shape {
            item: format!("{what} '{}'", traces.label),
            what: "channels",
            got: traces.channels.len(),
            expected: channels,
        });
    }
    for (j, c) in traces.channels.iter().enumerate() {
        if c.len() != traces.t.len() {
            return Err(Error::Shape {
                item: format!("{what} '{}', channel {}", traces.label, j + 1),
                what: "samples",
                got: c.len(),
                expected: traces.t.len(),
            });
        }
    }
    Ok(())
}

fn check_limits(limits: &[f64], what: &str, joints: &[&str]) -> Result<(), Error> {
    if limits.len() != joints.len() {
        return Err(Error::Shape {
            item: what.into(),
            what: "values",
            got: limits.len(),
            expected: joints.len(),
        });
    }
    for (l, name) in limits.iter().zip(joints) {
        if !(l.is_finite() && *l > 0.0) {
            return Err(Error::InvalidValue {
                item: format!("{what} of joint '{name}'"),
                value: *l,
                expected: "finite and > 0",
            });
        }
    }
    Ok(())
}

/// `v` with three significant digits, typographic minus.
fn sig3(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    s.replace('-', "\u{2212}")
}

/// `v` with at most three significant digits and no trailing zeros (`0.04`, `1500`).
fn short(v: f64) -> String {
    let s = sig3(v);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Running maximum of `|v|` over the centred window `k − half ..= k + half` (a monotone deque,
/// O(n)); non-finite samples stay NaN so that they show as gaps.
fn envelope(values: &[f64], half: usize) -> Vec<f64> {
    let abs = |k: usize| {
        let v = values[k].abs();
        if v.is_finite() {
            v
        } else {
            f64::NEG_INFINITY
        }
    };
    let n = values.len();
    let mut out = Vec::with_capacity(n);
    let mut window: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
    let mut next = 0;
    for (k, value) in values.iter().enumerate() {
        while next < n && next <= k + half {
            while window.back().is_some_and(|&b| abs(b) <= abs(next)) {
                window.pop_back();
            }
            window.push_back(next);
            next += 1;
        }
        while window.front().is_some_and(|&f| f + half < k) {
            window.pop_front();
        }
        out.push(if value.is_finite() {
            window.front().map_or(f64::NAN, |&f| abs(f))
        } else {
            f64::NAN
        });
    }
    out
}

fn end_of_motion(t_f: Option<f64>) -> Option<RefLine> {
    t_f.map(|t| RefLine::new("end of motion", vec![t], GREY))
}

/// Desired against simulated link angles, one panel per joint (paper Figs. 5 and 6).
///
/// `desired` and every run of `runs` hold one channel per joint of `joints`, angles in rad.
/// The desired angle is drawn dashed black over the runs; `motion_end` (s), if given, marks the
/// end of the planned motion, after which residual oscillation shows.
pub fn joint_angles(
    joints: &[&str],
    desired: &Traces<'_>,
    runs: &[Traces<'_>],
    motion_end: Option<f64>,
) -> Result<Figure, Error> {
    check_traces(desired, "desired joint angles", joints.len())?;
    for r in runs {
        check_traces(r, "simulated joint angles", joints.len())?;
    }
    let panels = joints
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let mut p = Panel::new(*name).labels("t [s]", "q [rad]");
            for (i, r) in runs.iter().enumerate() {
                p = p.series(
                    Series::line(r.label, r.t.to_vec(), r.channels[j].clone()).color(run_color(i)),
                );
            }
            p = p.series(
                Series::dashed(
                    desired.label,
                    desired.t.to_vec(),
                    desired.channels[j].clone(),
                )
                .color(BLACK),
            );
            if let Some(line) = end_of_motion(motion_end) {
                p = p.vline(line);
            }
            p
        })
        .collect();
    Ok(joint_grid("Joint angles: desired and simulated", panels))
}

/// Half-width, in samples, of a window of 1/200 of the duration of the record `t`.
fn half_window(t: &[f64]) -> usize {
    match (t.first(), t.last()) {
        (Some(a), Some(b)) if t.len() > 1 && b > a => {
            let dt = (b - a) / (t.len() - 1) as f64;
            ((b - a) / 400.0 / dt).round() as usize
        }
        _ => 0,
    }
}

/// Tracking errors on a log axis, one panel per run, one series per joint (errors in rad,
/// given signed).
///
/// The raw `|e_j(t)|` of an oscillation dips towards zero at every crossing, which on a log
/// axis hides its size; each series is therefore the running maximum of `|e_j|` over a centred
/// window of 1/200 of the record's duration (its envelope). Exact zeros are dropped. All panels
/// share one y range, from the largest error down to at most ten decades below it, so that
/// runs compare at a glance.
pub fn tracking_error(
    joints: &[&str],
    runs: &[Traces<'_>],
    motion_end: Option<f64>,
) -> Result<Figure, Error> {
    for r in runs {
        check_traces(r, "tracking error", joints.len())?;
    }
    let positive = || {
        runs.iter()
            .flat_map(|r| r.channels.iter().flatten())
            .map(|e| e.abs())
            .filter(|e| e.is_finite() && *e > 0.0)
    };
    let top = positive().fold(0.0, f64::max);
    let bottom = positive().fold(f64::INFINITY, f64::min).max(top * 1e-10);
    let panels: Vec<Panel> = runs
        .iter()
        .map(|r| {
            let mut p = Panel::new(format!("Tracking error, {}", r.label))
                .labels("t [s]", "|q − q_{d}| [rad]")
                .scales(Scale::Linear, Scale::Log10);
            if top > 0.0 {
                p = p.y_range(bottom / 2.0, top * 2.0);
            }
            for (j, name) in joints.iter().enumerate() {
                let abs = envelope(&r.channels[j], half_window(r.t));
                p = p.series(Series::line(*name, r.t.to_vec(), abs).color(palette(j)));
            }
            if let Some(line) = end_of_motion(motion_end) {
                p = p.vline(line);
            }
            p
        })
        .collect();
    let rows = panels.len().max(1);
    Ok(Figure {
        title: "Tracking error |q − q_{d}| (envelope, log scale)".into(),
        width: WIDTH,
        height: HEADER + 40 + rows as u32 * 330,
        columns: 1,
        panels,
        legend: FigureLegend::Shared,
    })
}

/// One panel per joint of a signal and its symmetric limits, titled with the peak value and
/// its share of the limit, marked "(binding)" from 99.5 %.
fn limited_grid(
    title: &str,
    joints: &[&str],
    signal: &Traces<'_>,
    limits: Option<&[f64]>,
    unit: &str,
    y_label: &str,
    limit_label: &str,
) -> Figure {
    let panels = joints
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let values = &signal.channels[j];
            let peak = values
                .iter()
                .filter(|v| v.is_finite())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let mut p = Panel::new(*name).labels("t [s]", y_label).series(
                Series::line(signal.label, signal.t.to_vec(), values.clone()).color(PALETTE[0]),
            );
            match limits {
                Some(limits) => {
                    let l = limits[j];
                    let share = 100.0 * peak / l;
                    let binding = if share >= 99.5 { " (binding)" } else { "" };
                    p.title = format!(
                        "{name}: peak {} {unit}, {share:.0} % of limit{binding}",
                        sig3(peak)
                    );
                    p = p.hline(RefLine::new(limit_label, vec![-l, l], LIMIT_RED));
                }
                None => p.title = format!("{name}: peak {} {unit}", sig3(peak)),
            }
            p
        })
        .collect();
    joint_grid(title, panels)
}

/// Motor torques with their limits `±τ_max`, one panel per joint (paper Fig. 7); each panel
/// title gives the joint's peak torque and its share of the limit, "(binding)" from 99.5 %.
///
/// `torque` holds one channel per joint, N·m; `limits[j] > 0` is joint `j`'s `τ_max`, N·m.
pub fn motor_torques(
    joints: &[&str],
    torque: &Traces<'_>,
    limits: &[f64],
) -> Result<Figure, Error> {
    check_traces(torque, "motor torques", joints.len())?;
    check_limits(limits, "motor torque limit τ_max", joints)?;
    Ok(limited_grid(
        "Motor torques and their limits",
        joints,
        torque,
        Some(limits),
        "N·m",
        "motor torque [N·m]",
        "limit ±τ_{max}",
    ))
}

/// Link-side joint speeds, with their limits `±q̇_max` when given, one panel per joint
/// (paper Fig. 8).
///
/// `speed` holds one channel per joint, rad/s; `limits[j] > 0`, rad/s.
pub fn joint_speeds(
    joints: &[&str],
    speed: &Traces<'_>,
    limits: Option<&[f64]>,
) -> Result<Figure, Error> {
    check_traces(speed, "joint speeds", joints.len())?;
    if let Some(l) = limits {
        check_limits(l, "joint speed limit q̇_max", joints)?;
    }
    let title = if limits.is_some() {
        "Joint speeds and their limits"
    } else {
        "Joint speeds"
    };
    Ok(limited_grid(
        title,
        joints,
        speed,
        limits,
        "rad/s",
        "joint speed [rad/s]",
        "limit ±q̇_{max}",
    ))
}

/// The distinct symmetric limit lines `±l` of `limits`, under one legend entry.
fn symmetric_limits(limits: &[f64], unit: &str) -> RefLine {
    let mut values: Vec<f64> = Vec::new();
    for &l in limits {
        if !values.contains(&l) {
            values.push(l);
        }
    }
    let label = if values.len() == 1 {
        format!("limit ±{} {unit}", short(values[0]))
    } else {
        "limits".to_string()
    };
    let lines = values.iter().flat_map(|&l| [-l, l]).collect();
    RefLine::new(label, lines, LIMIT_RED)
}

/// Base torque and force that keep a controlled base still, with their limits (paper Fig. 9).
///
/// `wrench` holds the six components of `f_b = [τ_b; F_b]` (angular first), acting on the base,
/// in frame B, moment about the base centre of mass: torques in N·m, forces in N. `limits`, if
/// given, are the six per-component bounds (> 0) in the same order.
pub fn base_wrench(wrench: &Traces<'_>, limits: Option<&[f64; 6]>) -> Result<Figure, Error> {
    check_traces(wrench, "base wrench", 6)?;
    const NAMES: [&str; 6] = ["τ_{x}", "τ_{y}", "τ_{z}", "F_{x}", "F_{y}", "F_{z}"];
    if let Some(l) = limits {
        check_limits(l, "base wrench limit", &NAMES)?;
    }
    let half = |first: usize, title: &str, y_label: &str, unit: &str| {
        let mut p = Panel::new(title).labels("t [s]", y_label);
        for k in 0..3 {
            p = p.series(
                Series::line(
                    NAMES[first + k],
                    wrench.t.to_vec(),
                    wrench.channels[first + k].clone(),
                )
                .color(palette(k)),
            );
        }
        if let Some(l) = limits {
            p = p.hline(symmetric_limits(&l[first..first + 3], unit));
        }
        p
    };
    Ok(Figure {
        title: "Base actuation keeping the base still (frame B)".into(),
        width: 1100,
        height: HEADER + 2 * 330,
        columns: 1,
        panels: vec![
            half(0, "Base torque τ_{b}", "torque [N·m]", "N·m"),
            half(3, "Base force F_{b}", "force [N]", "N"),
        ],
        legend: FigureLegend::PerPanel,
    })
}

/// The motion profile `λ(t)` and its first four time derivatives, in five stacked panels,
/// with the bounds `η = [λ̇_max, λ̈_max, λ⃛_max, λ⁗_max]` (1/s … 1/s⁴) drawn as `±` lines when
/// given.
///
/// `derivatives[k]` is `dᵏλ/dtᵏ` at the times `t` (s), `k = 0 … 4`.
pub fn profile(
    t: &[f64],
    derivatives: [&[f64]; 5],
    bounds: Option<&[f64; 4]>,
) -> Result<Figure, Error> {
    const LABELS: [&str; 5] = [
        "λ [–]",
        "dλ/dt [1/s]",
        "d²λ/dt² [1/s²]",
        "d³λ/dt³ [1/s³]",
        "d⁴λ/dt⁴ [1/s⁴]",
    ];
    const TITLES: [&str; 5] = [
        "Path parameter λ",
        "Speed dλ/dt",
        "Acceleration d²λ/dt²",
        "Jerk d³λ/dt³",
        "Snap d⁴λ/dt⁴",
    ];
    const UNITS: [&str; 4] = ["1/s", "1/s²", "1/s³", "1/s⁴"];
    for (k, d) in derivatives.iter().enumerate() {
        if d.len() != t.len() {
            return Err(Error::Shape {
                item: format!("profile derivative of order {k}"),
                what: "samples",
                got: d.len(),
                expected: t.len(),
            });
        }
    }
    if let Some(b) = bounds {
        for (k, &v) in b.iter().enumerate() {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidValue {
                    item: format!("profile bound η_{}", k + 1),
                    value: v,
                    expected: "finite and > 0",
                });
            }
        }
    }
    let panels = (0..5)
        .map(|k| {
            let mut p = Panel::new(TITLES[k])
                .labels(if k == 4 { "t [s]" } else { "" }, LABELS[k])
                .series(Series::line("", t.to_vec(), derivatives[k].to_vec()).color(PALETTE[0]))
                .legend(LegendPosition::UpperRight);
            if let (Some(b), true) = (bounds, k > 0) {
                let v = b[k - 1];
                p = p.hline(RefLine::new(
                    format!("bound ±{} {}", short(v), UNITS[k - 1]),
                    vec![-v, v],
                    LIMIT_RED,
                ));
            }
            p
        })
        .collect();
    Ok(Figure {
        title: "Motion profile λ(t) and its derivatives".into(),
        width: 1100,
        height: HEADER + 5 * 190,
        columns: 1,
        panels,
        legend: FigureLegend::PerPanel,
    })
}

/// Fourier magnitude of the desired motion on log–log axes, with vertical lines at the
/// natural frequencies `natural_hz` (Hz) of the arm (paper Fig. 10).
///
/// Each curve is a magnitude against frequency (Hz), e.g. from
/// [`crate::spectrum::motion_magnitude`] for each joint, in rad·s. The y axis spans ten decades
/// below the largest magnitude; the x axis runs from the first positive frequency up to twice
/// the highest natural frequency, or to where the magnitudes have fallen below that floor,
/// whichever is further (and never past the data).
pub fn spectrum(curves: &[Curve<'_>], natural_hz: &[f64]) -> Result<Figure, Error> {
    for c in curves {
        if c.x.len() != c.y.len() {
            return Err(Error::Shape {
                item: format!("spectrum '{}'", c.label),
                what: "magnitudes",
                got: c.y.len(),
                expected: c.x.len(),
            });
        }
    }
    if let Some(&f) = natural_hz.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        return Err(Error::InvalidValue {
            item: "natural frequency [Hz]".into(),
            value: f,
            expected: "finite and > 0",
        });
    }
    let points = || {
        curves
            .iter()
            .flat_map(|c| c.x.iter().zip(c.y))
            .filter(|(f, m)| **f > 0.0 && **m > 0.0 && f.is_finite() && m.is_finite())
    };
    let peak = points().map(|(_, m)| *m).fold(0.0, f64::max);
    let floor = peak * 1e-10;
    let f_first = points().map(|(f, _)| *f).fold(f64::INFINITY, f64::min);
    let f_data = points().map(|(f, _)| *f).fold(0.0, f64::max);
    let f_alive = points()
        .filter(|(_, m)| **m >= floor)
        .map(|(f, _)| *f)
        .fold(0.0, f64::max);
    let f_modes = natural_hz.iter().fold(0.0f64, |m, f| m.max(*f)) * 2.0;
    let mut p = Panel::new("")
        .labels("f [Hz]", "|Q(f)| [rad·s]")
        .scales(Scale::Log10, Scale::Log10);
    if peak > 0.0 && f_data > f_first {
        let f_last = f_alive.max(f_modes).min(f_data);
        if f_last > f_first {
            p = p.x_range(f_first, f_last);
        }
        p = p.y_range(floor, peak * 3.0);
    }
    for (i, c) in curves.iter().enumerate() {
        p = p.series(Series::line(c.label, c.x.to_vec(), c.y.to_vec()).color(palette(i)));
    }
    if !natural_hz.is_empty() {
        p = p.vline(RefLine::new(
            "natural frequencies",
            natural_hz.to_vec(),
            GREY,
        ));
    }
    Ok(Figure {
        title: "Spectrum of the desired motion and the arm's natural frequencies".into(),
        width: 1100,
        height: 620,
        columns: 1,
        panels: vec![p],
        legend: FigureLegend::PerPanel,
    })
}

mod testbed;
pub use testbed::{bode, ratio_panels, RatioPanel};

#[cfg(test)]
mod tests;
