//! The figures of a robustness analysis.

use crate::robustness::{RobustnessOutcome, TrialMetrics};

/// Figures of an outcome: histograms of the four figures per command, and the error envelopes.
pub fn robustness_figures(
    outcome: &RobustnessOutcome,
) -> Vec<(&'static str, flextraj_plot::Figure)> {
    use flextraj_plot::{Figure, Panel, Series};
    let mut hist = Figure::new("Monte Carlo: distributions over the trials", 1200, 800).columns(2);
    type Pick = (&'static str, &'static str, fn(&TrialMetrics) -> f64);
    let picks: [Pick; 4] = [
        (
            "tracking error during the motion",
            "max |q − q_d| [rad]",
            |m| m.tracking,
        ),
        ("residual vibration", "half swing after T_f [rad]", |m| {
            m.residual
        }),
        ("peak motor torque", "max |τ_m| [N·m]", |m| m.peak_torque),
        ("base attitude drift", "rotation [rad]", |m| m.base_drift),
    ];
    for (title, label, f) in picks {
        let mut panel = Panel::new(title).labels(label, "trials");
        for (ci, c) in outcome.commands.iter().enumerate() {
            let values: Vec<f64> = outcome.per_trial.iter().map(|r| f(&r[ci])).collect();
            let (x, y) = histogram_steps(&values, 30);
            panel = panel.series(Series::line(c.name.clone(), x, y));
        }
        hist = hist.panel(panel);
    }
    let mut env = Figure::new("Monte Carlo: link error envelope", 1200, 500);
    let mut panel =
        Panel::new("max over joints |q − q_d|: median (solid) and 95th percentile (dashed)")
            .labels("t [s]", "error [rad]")
            .scales(flextraj_plot::Scale::Linear, flextraj_plot::Scale::Log10);
    for (c, (p50, p95)) in outcome.commands.iter().zip(&outcome.envelope.bands) {
        let keep = |v: &Vec<f64>| -> (Vec<f64>, Vec<f64>) {
            outcome
                .envelope
                .t
                .iter()
                .zip(v)
                .filter(|(_, y)| **y > 0.0 && y.is_finite())
                .map(|(t, y)| (*t, *y))
                .unzip()
        };
        let (x, y) = keep(p50);
        panel = panel.series(Series::line(format!("{} median", c.name), x, y));
        let (x, y) = keep(p95);
        panel = panel.series(Series::dashed(format!("{} 95 %", c.name), x, y));
    }
    env = env.panel(panel);
    vec![("histograms", hist), ("envelope", env)]
}

/// A histogram of `values` in `bins` bins as a staircase (x, y) for a line series.
fn histogram_steps(values: &[f64], bins: usize) -> (Vec<f64>, Vec<f64>) {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.is_empty() {
        return (vec![0.0, 1.0], vec![0.0, 0.0]);
    }
    let lo = finite.iter().cloned().fold(f64::INFINITY, f64::min);
    let mut hi = finite.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if hi <= lo {
        hi = lo + lo.abs().max(1e-12) * 1e-3;
    }
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0.0; bins];
    for v in finite {
        let b = (((v - lo) / width) as usize).min(bins - 1);
        counts[b] += 1.0;
    }
    let mut x = vec![lo];
    let mut y = vec![0.0];
    for (b, c) in counts.iter().enumerate() {
        let (a, e) = (lo + b as f64 * width, lo + (b + 1) as f64 * width);
        x.extend([a, e]);
        y.extend([*c, *c]);
    }
    x.push(hi);
    y.push(0.0);
    (x, y)
}
