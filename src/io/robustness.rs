//! `trials.csv` of a robustness analysis.

use crate::robustness::RobustnessOutcome;

/// `trials.csv`: one row per trial and command (trial, command index, tracking, residual,
/// peak torque, base drift, peak torque over the motor's limit), the command indices named in
/// a comment line.
pub fn trials_csv(outcome: &RobustnessOutcome) -> String {
    let header: Vec<String> = [
        "trial",
        "command",
        "tracking",
        "residual",
        "peak_torque",
        "base_drift",
        "peak_torque_ratio",
    ]
    .map(String::from)
    .to_vec();
    let rows = outcome.per_trial.iter().enumerate().flat_map(|(k, r)| {
        r.iter().enumerate().map(move |(ci, m)| {
            vec![
                k as f64,
                ci as f64,
                m.tracking,
                m.residual,
                m.peak_torque,
                m.base_drift,
                m.peak_torque_ratio,
            ]
        })
    });
    let names: Vec<String> = outcome
        .commands
        .iter()
        .enumerate()
        .map(|(i, c)| format!("{i} = {}", c.name))
        .collect();
    let mut csv = format!("# command index: {}\n", names.join(", "));
    csv.push_str(&crate::io::csv_text(&header, rows));
    csv
}
