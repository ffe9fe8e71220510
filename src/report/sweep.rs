//! The figure of a design sweep.

use crate::sweep::{Row, RunKind, Sweep};

/// The figure of a sweep: T_f against each swept field, one panel per field (planned points
/// only; points without a plan are counted in the panel title). A free-form sweep draws the
/// bounded-snap optimum beside the free-form T_f. A sweep of plans at η₀ also gets the worst
/// constraint ratio against each field (T_f only changes there with η).
pub fn sweep_figure(sweep: &Sweep, rows: &[Row]) -> crate::plot::Figure {
    use crate::plot::{Figure, Panel, Series};
    let fields = sweep.fields();
    let planned: Vec<&Row> = rows.iter().filter(|r| r.duration.is_some()).collect();
    let missing = rows.len() - planned.len();
    let plan_run = sweep.run_kind() == RunKind::Plan;
    let columns = fields.len().min(2);
    let panels = fields.len() * if plan_run { 2 } else { 1 };
    let rows_n = panels.div_ceil(columns);
    let mut fig = Figure::new(
        format!(
            "flextraj sweep: {} points ({})",
            rows.len(),
            if plan_run {
                "planned at η₀"
            } else if sweep.free_form() {
                "optimised, free-form law"
            } else {
                "optimised"
            }
        ),
        900 * columns as u32,
        (520 * rows_n as u32).min(crate::plot::figure::MAX_SIDE),
    )
    .columns(columns);
    let quantities: &[(&str, &str)] = if plan_run {
        &[("T_f", "T_f [s]"), ("worst ratio", "worst |y| / y_max")]
    } else {
        &[("T_f", "T_f [s]")]
    };
    for (q, (label, axis)) in quantities.iter().enumerate() {
        for (k, name) in fields.iter().enumerate() {
            let mut pts: Vec<(f64, f64)> = planned
                .iter()
                .filter_map(|r| {
                    let y = if q == 0 { r.duration } else { r.worst_ratio };
                    y.map(|y| (r.inputs[k], y))
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            let title = if missing > 0 {
                format!("{label}: {name} ({missing} points without a plan)")
            } else {
                format!("{label}: {name}")
            };
            let series = |label: &str, x: Vec<f64>, y: Vec<f64>| {
                if fields.len() == 1 {
                    Series::line(label, x, y)
                } else {
                    Series::markers(label, x, y)
                }
            };
            let mut panel = Panel::new(title).labels(name.clone(), *axis);
            if q == 0 && sweep.free_form() {
                // the bounded-snap optimum each free-form law started from, for comparison
                let mut pts: Vec<(f64, f64)> = planned
                    .iter()
                    .filter_map(|r| r.bounded_snap_duration.map(|y| (r.inputs[k], y)))
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                let (xb, yb): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
                panel = panel
                    .series(series("T_f, free-form law", x, y))
                    .series(series("T_f, bounded snap", xb, yb));
            } else {
                panel = panel.series(series(label, x, y));
            }
            fig = fig.panel(panel);
        }
    }
    fig
}
