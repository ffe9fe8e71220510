//! The files of `flextraj testbed`: the virtual Table 3 and what goes with it, each with a
//! writer and, for the tables a user reads back, a reader. [`write_testbed_folder`] writes them
//! all as one folder, the same from the command line and from Python.
//!
//! | file | writer | reader |
//! |---|---|---|
//! | testbed scenario (`scenarios/testbed.toml`) | — | [`read_scenario`], [`parse_scenario`] |
//! | `table3.csv` | [`table3_csv`] | [`parse_table3`] |
//! | `moves.csv` | [`moves_csv`] | [`parse_moves`] |
//! | `spectrum.csv`, `spectrum.png` | [`spectrum_csv`], [`spectrum_figure`] | — |
//! | `trace_<T>s.csv` | [`trace_csv`] | — |
//! | `summary.json` | [`super::finite_json_text`] of the [`TestbedReport`] | — |
//! | `mismatch_grid.csv`, `mismatch_grid.png` | [`mismatch_grid_csv`], [`mismatch_grid_figure`] | [`parse_mismatch_grid`] |
//!
//! Numbers are written in Rust's shortest form that reads back to the same f64.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use flextraj_plot::figures::{Curve, RatioPanel};
use flextraj_plot::Figure;
use flextraj_testbed::{
    CaseResult, CommandKind, GridPoint, MoveResult, Scenario, TestbedReport, Trace,
};

use super::{FolderKind, IoError, OutputFolder, SUMMARY_FILE};

/// Name of the virtual Table 3.
pub const TABLE3_FILE: &str = "table3.csv";
/// Name of the table of the moves.
pub const MOVES_FILE: &str = "moves.csv";
/// Name of the table of the moves' spectra.
pub const SPECTRUM_FILE: &str = "spectrum.csv";
/// Name of the figure of the moves' spectra against the mode (the paper's Figure 10).
pub const SPECTRUM_FIGURE: &str = "spectrum.png";
/// Name of the mismatch-grid table.
pub const MISMATCH_GRID_FILE: &str = "mismatch_grid.csv";
/// Name of the mismatch-grid figure.
pub const MISMATCH_GRID_FIGURE: &str = "mismatch_grid.png";

/// The paper's inverted/naive RMSE ratios of Table 3: 0.242/0.308 (10 s), 0.082/0.107 (20 s).
pub const PAPER_RATIOS: [(f64, f64); 2] = [(10.0, 0.242 / 0.308), (20.0, 0.082 / 0.107)];

/// Name of the trace file of a move of `duration` s: `trace_<T>s.csv`.
pub fn trace_file(duration: f64) -> String {
    format!("trace_{duration}s.csv")
}

/// Reads a testbed scenario file (TOML, the format of `scenarios/testbed.toml`).
pub fn read_scenario(path: &Path) -> Result<Scenario, IoError> {
    parse_scenario(path, &super::read_text(path)?)
}

/// Parses a testbed scenario; `path` names it in errors (with the parser's line and column).
pub fn parse_scenario(path: &Path, text: &str) -> Result<Scenario, IoError> {
    toml::from_str(text).map_err(|e| IoError::Format {
        file: path.to_owned(),
        line: None,
        column: None,
        message: format!("not a testbed scenario: {}", e.to_string().trim_end()),
    })
}

/// A testbed folder: `table3.csv`, `moves.csv`, `spectrum.csv`, `spectrum.png`,
/// `trace_<T>s.csv` per move, `summary.json`, and with `grid` `mismatch_grid.csv` and
/// `mismatch_grid.png`; then the manifest. `inputs` are the files the command read (refused as
/// outputs).
pub fn write_testbed_folder(
    target: &Path,
    report: &TestbedReport,
    grid: Option<&[GridPoint]>,
    inputs: &[&Path],
) -> Result<PathBuf, crate::Error> {
    let summary = super::finite_json_text(report, &target.join(SUMMARY_FILE), &|_| false)?;
    let folder = OutputFolder::begin(target, FolderKind::Testbed, inputs)?;
    folder.file(TABLE3_FILE, table3_csv(report).as_bytes())?;
    folder.file(MOVES_FILE, moves_csv(report).as_bytes())?;
    if !report.traces.is_empty() {
        folder.file(SPECTRUM_FILE, spectrum_csv(report).as_bytes())?;
        let figure = spectrum_figure(report)?;
        folder.file(SPECTRUM_FIGURE, &flextraj_plot::to_png_bytes(&figure)?)?;
    }
    for tr in &report.traces {
        folder.file(&trace_file(tr.duration), trace_csv(tr).as_bytes())?;
    }
    folder.file(SUMMARY_FILE, summary.as_bytes())?;
    if let Some(points) = grid {
        folder.file(MISMATCH_GRID_FILE, mismatch_grid_csv(points).as_bytes())?;
        let figure = mismatch_grid_figure(points)?;
        folder.file(MISMATCH_GRID_FIGURE, &flextraj_plot::to_png_bytes(&figure)?)?;
    }
    Ok(folder.commit()?)
}

const TABLE3_COLUMNS: [&str; 7] = [
    "duration",
    "command",
    "mean_rmse",
    "std_rmse",
    "noise_free_rmse",
    "max_error",
    "residual_amplitude",
];

/// The text of `table3.csv`: one row per case (duration, command, mean and STD of the RMSE,
/// noise-free RMSE, largest error, residual amplitude, then the RMSE of each trial).
pub fn table3_csv(report: &TestbedReport) -> String {
    let trials = report.cases.first().map_or(0, |c| c.rmse.len());
    let mut table = TABLE3_COLUMNS.join(",");
    for i in 1..=trials {
        let _ = write!(table, ",rmse_trial_{i}");
    }
    table.push('\n');
    for c in &report.cases {
        let _ = write!(
            table,
            "{},{},{},{},{},{},{}",
            c.duration,
            c.command.label(),
            c.mean_rmse,
            c.std_rmse,
            c.noise_free_rmse,
            c.max_error,
            c.residual_amplitude
        );
        for r in &c.rmse {
            let _ = write!(table, ",{r}");
        }
        table.push('\n');
    }
    table
}

/// Parses `table3.csv`; `path` names the file in errors.
pub fn parse_table3(path: &Path, text: &str) -> Result<Vec<CaseResult>, IoError> {
    let err = |line: usize, message: String| IoError::Format {
        file: path.to_owned(),
        line: Some(line as u64),
        column: None,
        message,
    };
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.is_empty());
    let header: Vec<&str> = lines.next().map_or(vec![], |(_, l)| l.split(',').collect());
    let fixed = TABLE3_COLUMNS.len();
    let trials = header.len().saturating_sub(fixed);
    let expected: Vec<String> = TABLE3_COLUMNS
        .iter()
        .map(|s| s.to_string())
        .chain((1..=trials).map(|i| format!("rmse_trial_{i}")))
        .collect();
    if header.len() < fixed || header != expected {
        return Err(err(
            1,
            format!(
                "header '{}', expected '{}'",
                header.join(","),
                expected.join(",")
            ),
        ));
    }
    lines
        .map(|(i, line)| {
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != header.len() {
                return Err(err(
                    i + 1,
                    format!("{} fields, expected {}", fields.len(), header.len()),
                ));
            }
            let command = match fields[1] {
                "naive" => CommandKind::Naive,
                "inverted" => CommandKind::Inverted,
                other => {
                    return Err(err(
                        i + 1,
                        format!("command '{other}', expected naive or inverted"),
                    ))
                }
            };
            let mut numbers = Vec::with_capacity(fields.len() - 1);
            for (j, f) in fields.iter().enumerate().filter(|(j, _)| *j != 1) {
                numbers.push(f.parse::<f64>().map_err(|_| {
                    err(
                        i + 1,
                        format!("column '{}': '{f}' is not a number", header[j]),
                    )
                })?);
            }
            Ok(CaseResult {
                duration: numbers[0],
                command,
                mean_rmse: numbers[1],
                std_rmse: numbers[2],
                noise_free_rmse: numbers[3],
                max_error: numbers[4],
                residual_amplitude: numbers[5],
                rmse: numbers[6..].to_vec(),
            })
        })
        .collect()
}

const MOVES_HEADER: [&str; 8] = [
    "duration",
    "eta_v",
    "eta_a",
    "eta_j",
    "eta_s",
    "peak_rate",
    "spectrum_at_mode",
    "main_lobe_hz",
];

/// The text of `moves.csv`: per move its duration, scaled limits η, peak rate, spectrum ratio
/// at the mode and main-lobe edge.
pub fn moves_csv(report: &TestbedReport) -> String {
    let header: Vec<String> = MOVES_HEADER.iter().map(|s| s.to_string()).collect();
    super::csv_text(
        &header,
        report.moves.iter().map(|m| {
            let [v, a, j, s] = m.eta;
            vec![
                m.duration,
                v,
                a,
                j,
                s,
                m.peak_rate,
                m.spectrum_at_mode,
                m.main_lobe_hz,
            ]
        }),
    )
}

/// Parses `moves.csv`; `path` names the file in errors.
pub fn parse_moves(path: &Path, text: &str) -> Result<Vec<MoveResult>, IoError> {
    Ok(numeric_rows(path, text, &MOVES_HEADER)?
        .into_iter()
        .map(|r| MoveResult {
            duration: r[0],
            eta: [r[1], r[2], r[3], r[4]],
            peak_rate: r[5],
            spectrum_at_mode: r[6],
            main_lobe_hz: r[7],
        })
        .collect())
}

/// The move distance of the report's traces (rad), from the first trace.
fn distance(report: &TestbedReport) -> f64 {
    report.traces.first().map_or(0.0, |tr| {
        tr.q_d.last().copied().unwrap_or(0.0) - tr.q_d.first().copied().unwrap_or(0.0)
    })
}

/// The text of `spectrum.csv`: frequency, then per move its spectrum ratio S(f) and the
/// magnitude |Q_d(f)| = |D| S(f)/(2πf) (rad·s).
pub fn spectrum_csv(report: &TestbedReport) -> String {
    let mut spectrum = String::from("f_hz");
    for tr in &report.traces {
        let _ = write!(spectrum, ",S_{0}s,Qd_mag_{0}s", tr.duration);
    }
    spectrum.push('\n');
    let Some(first) = report.traces.first() else {
        return spectrum;
    };
    let distance = distance(report);
    for (i, f) in first.spectrum_hz.iter().enumerate() {
        let _ = write!(spectrum, "{f}");
        for tr in &report.traces {
            let ratio = tr.spectrum_ratio[i];
            let magnitude = distance.abs() * ratio / (std::f64::consts::TAU * f);
            let _ = write!(spectrum, ",{ratio},{magnitude}");
        }
        spectrum.push('\n');
    }
    spectrum
}

/// The moves' spectra |Q_d(f)| against the true plant's mode (the paper's Figure 10).
pub fn spectrum_figure(report: &TestbedReport) -> Result<Figure, flextraj_plot::Error> {
    let distance = distance(report);
    let labels: Vec<String> = report
        .traces
        .iter()
        .map(|tr| format!("{} s move", tr.duration))
        .collect();
    let magnitudes: Vec<Vec<f64>> = report
        .traces
        .iter()
        .map(|tr| {
            tr.spectrum_hz
                .iter()
                .zip(&tr.spectrum_ratio)
                .map(|(f, r)| distance.abs() * r / (std::f64::consts::TAU * f))
                .collect()
        })
        .collect();
    let curves: Vec<Curve> = report
        .traces
        .iter()
        .zip(&labels)
        .zip(&magnitudes)
        .map(|((tr, label), y)| Curve {
            label,
            x: &tr.spectrum_hz,
            y,
        })
        .collect();
    flextraj_plot::figures::spectrum(&curves, &[report.plant_natural_frequency_hz])
}

/// The text of `trace_<T>s.csv`: per sample t, q_d, then for the naive and the inverted command
/// the held command, the true and the measured (trial 1) link angle. The last row closes the
/// window: no command is held after it, its command fields are empty.
pub fn trace_csv(tr: &Trace) -> String {
    let mut csv = String::from(
        "t,q_d,q_m_naive,q_naive,q_measured_naive,q_m_inverted,q_inverted,q_measured_inverted\n",
    );
    for k in 0..tr.t.len() {
        let command = |u: &[f64]| u.get(k).map_or(String::new(), |v| v.to_string());
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{}",
            tr.t[k],
            tr.q_d[k],
            command(&tr.naive_command),
            tr.naive_link[k],
            tr.naive_measured[k],
            command(&tr.inverted_command),
            tr.inverted_link[k],
            tr.inverted_measured[k]
        );
    }
    csv
}

/// The mismatch grid as a figure: per move a panel of the inverted/naive RMSE ratio against
/// the ω_n factor, one line per ζ factor, with the paper's ratio marked for its 10 s and 20 s
/// moves.
pub fn mismatch_grid_figure(points: &[GridPoint]) -> Result<Figure, flextraj_plot::Error> {
    let mut durations: Vec<f64> = Vec::new();
    let mut zetas: Vec<f64> = Vec::new();
    for p in points {
        if !durations.contains(&p.duration) {
            durations.push(p.duration);
        }
        if !zetas.contains(&p.damping_ratio_factor) {
            zetas.push(p.damping_ratio_factor);
        }
    }
    let labels: Vec<String> = zetas.iter().map(|z| format!("ζ × {z}")).collect();
    let titles: Vec<String> = durations.iter().map(|d| format!("{d} s move")).collect();
    let series: Vec<Vec<(Vec<f64>, Vec<f64>)>> = durations
        .iter()
        .map(|&d| {
            zetas
                .iter()
                .map(|&z| {
                    points
                        .iter()
                        .filter(|p| p.duration == d && p.damping_ratio_factor == z)
                        .map(|p| (p.natural_frequency_factor, p.ratio))
                        .unzip()
                })
                .collect()
        })
        .collect();
    let curves: Vec<Vec<Curve>> = series
        .iter()
        .map(|per_zeta| {
            per_zeta
                .iter()
                .zip(&labels)
                .map(|((x, y), label)| Curve { label, x, y })
                .collect()
        })
        .collect();
    let marks: Vec<Vec<f64>> = durations
        .iter()
        .map(|&d| {
            PAPER_RATIOS
                .iter()
                .filter(|(t, _)| *t == d)
                .map(|(_, r)| *r)
                .collect()
        })
        .collect();
    let panels: Vec<RatioPanel> = titles
        .iter()
        .zip(&curves)
        .zip(&marks)
        .map(|((title, curves), marks)| RatioPanel {
            title,
            curves,
            marks,
            marks_label: "paper, Table 3",
        })
        .collect();
    flextraj_plot::figures::ratio_panels(
        "Gain of inversion under mis-identification",
        "true ω_n / model ω_n",
        "RMSE inverted / naive",
        &panels,
    )
}

const GRID_HEADER: [&str; 8] = [
    "natural_frequency_factor",
    "damping_ratio_factor",
    "duration",
    "naive_rmse",
    "inverted_rmse",
    "ratio",
    "naive_noise_free_rmse",
    "inverted_noise_free_rmse",
];

/// The text of `mismatch_grid.csv`: one row per grid point and move.
pub fn mismatch_grid_csv(points: &[GridPoint]) -> String {
    let header: Vec<String> = GRID_HEADER.iter().map(|s| s.to_string()).collect();
    super::csv_text(
        &header,
        points.iter().map(|p| {
            vec![
                p.natural_frequency_factor,
                p.damping_ratio_factor,
                p.duration,
                p.naive_rmse,
                p.inverted_rmse,
                p.ratio,
                p.naive_noise_free_rmse,
                p.inverted_noise_free_rmse,
            ]
        }),
    )
}

/// Parses `mismatch_grid.csv`; `path` names the file in errors.
pub fn parse_mismatch_grid(path: &Path, text: &str) -> Result<Vec<GridPoint>, IoError> {
    Ok(numeric_rows(path, text, &GRID_HEADER)?
        .into_iter()
        .map(|r| GridPoint {
            natural_frequency_factor: r[0],
            damping_ratio_factor: r[1],
            duration: r[2],
            naive_rmse: r[3],
            inverted_rmse: r[4],
            ratio: r[5],
            naive_noise_free_rmse: r[6],
            inverted_noise_free_rmse: r[7],
        })
        .collect())
}

/// The rows of a CSV file of numbers whose header must be exactly `header`.
fn numeric_rows(path: &Path, text: &str, header: &[&str]) -> Result<Vec<Vec<f64>>, IoError> {
    let mut lines = text.lines().enumerate();
    let found = lines.next().map_or("", |(_, l)| l);
    if found != header.join(",") {
        return Err(IoError::Format {
            file: path.to_owned(),
            line: Some(1),
            column: None,
            message: format!("header '{found}', expected '{}'", header.join(",")),
        });
    }
    lines
        .filter(|(_, l)| !l.is_empty())
        .map(|(i, line)| {
            let row = line
                .split(',')
                .enumerate()
                .map(|(j, field)| {
                    field.parse::<f64>().map_err(|_| IoError::Format {
                        file: path.to_owned(),
                        line: Some(i as u64 + 1),
                        column: None,
                        message: format!(
                            "column '{}': '{field}' is not a number",
                            header.get(j).copied().unwrap_or("(extra)")
                        ),
                    })
                })
                .collect::<Result<Vec<f64>, IoError>>()?;
            if row.len() != header.len() {
                return Err(IoError::Format {
                    file: path.to_owned(),
                    line: Some(i as u64 + 1),
                    column: None,
                    message: format!("{} fields, expected {}", row.len(), header.len()),
                });
            }
            Ok(row)
        })
        .collect()
}

/// The Bode data of an identification (`identify --bode-csv`): per line, the frequency (Hz),
/// the measured and the fitted magnitude (dB) and phase (deg), and the line's relative error.
pub fn bode_csv(fit: &flextraj_testbed::Fit) -> String {
    let mut s = String::from(
        "f_hz,measured_mag_db,measured_phase_deg,model_mag_db,model_phase_deg,relative_error\n",
    );
    for l in &fit.lines {
        let db = |c: nalgebra::Complex<f64>| 20.0 * c.norm().log10();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{}",
            l.frequency_hz,
            db(l.measured),
            l.measured.arg().to_degrees(),
            db(l.model),
            l.model.arg().to_degrees(),
            l.relative_error
        );
    }
    s
}

/// A sampled command as CSV `t,q_m` (`flextraj multisine`): sample k at k / `rate_hz`.
pub fn command_csv(samples: &[f64], rate_hz: f64) -> String {
    let mut csv = String::from("t,q_m\n");
    for (k, uk) in samples.iter().enumerate() {
        let _ = writeln!(csv, "{},{uk}", k as f64 / rate_hz);
    }
    csv
}

#[cfg(test)]
mod tests {
    use super::*;
    use flextraj_testbed::{mismatch_grid, MismatchGrid, Scenario};

    #[test]
    fn the_fit_record_round_trips_through_json() {
        use flextraj_testbed::*;
        let mut u = Vec::new();
        Multisine::design(MultisineDesign {
            base_frequency_hz: 0.01,
            band_hz: [0.01, 0.4],
            peak: 0.3,
            periods: 3,
            rate_hz: 20.0,
        })
        .unwrap()
        .sample_into(&mut u);
        let plant = SecondOrder::with_zero(0.5, 0.1, 0.05).unwrap();
        let record = simulate_measurement(&plant, &u, 20.0, 0.001, 1).unwrap();
        let frf = estimate_frf(&record, &FrfSettings::default()).unwrap();
        let settings = FitSettings {
            family: ModelFamily::LeftHalfPlaneZero,
            ..FitSettings::default()
        };
        let fit = fit_second_order(&frf, &settings).unwrap();
        let mut rec = FitRecord::new(&fit, &frf);
        assert!(rec.model.zero_rad_s.is_some());
        let text = super::super::json_text(&rec);
        assert!(text.contains("\"family\": \"LeftHalfPlaneZero\""), "{text}");
        let back: FitRecord = super::super::parse_json(Path::new("fit.json"), &text).unwrap();
        assert_eq!(back, rec);
        // A standard error without an estimate is written null and read back as +∞.
        rec.damping_ratio_std = f64::INFINITY;
        let text = super::super::json_text(&rec);
        assert!(text.contains("\"damping_ratio_std\": null"), "{text}");
        let back: FitRecord = super::super::parse_json(Path::new("fit.json"), &text).unwrap();
        assert_eq!(back, rec);
    }

    #[test]
    fn scenarios_are_read_and_refused_by_name() {
        let text = "[plant]\nnatural_frequency_factor = 0.55\n[loop]\ndelay_samples = 3\n";
        let s = parse_scenario(Path::new("s.toml"), text).unwrap();
        assert_eq!(s.plant.natural_frequency_factor, 0.55);
        assert_eq!(s.control_loop.delay_samples, 3);
        assert_eq!(s.moves, Scenario::default().moves);
        let e = parse_scenario(Path::new("s.toml"), "[loop]\nrate = 20\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.toml") && e.contains("rate"), "{e}");
    }

    #[test]
    fn table3_and_moves_round_trip() {
        let report = flextraj_testbed::run_testbed(&Scenario::default()).unwrap();
        let text = table3_csv(&report);
        assert_eq!(
            parse_table3(Path::new("t.csv"), &text).unwrap(),
            report.cases
        );
        assert!(text.lines().next().unwrap().ends_with(",rmse_trial_5"));
        let text = moves_csv(&report);
        assert_eq!(
            parse_moves(Path::new("m.csv"), &text).unwrap(),
            report.moves
        );
        let bad = table3_csv(&report).replacen(",naive,", ",rigid,", 1);
        let e = parse_table3(Path::new("t.csv"), &bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.csv") && e.contains("'rigid'"), "{e}");
        let short = table3_csv(&report).replacen("\n10,naive,", "\n10,", 1);
        let e = parse_table3(Path::new("t.csv"), &short)
            .unwrap_err()
            .to_string();
        assert!(e.contains("fields, expected 12"), "{e}");
    }

    #[test]
    fn spectrum_and_trace_files_hold_every_sample() {
        let report = flextraj_testbed::run_testbed(&Scenario::default()).unwrap();
        let spectrum = spectrum_csv(&report);
        assert_eq!(
            spectrum.lines().count(),
            1 + report.traces[0].spectrum_hz.len()
        );
        assert_eq!(
            spectrum.lines().next().unwrap(),
            "f_hz,S_10s,Qd_mag_10s,S_20s,Qd_mag_20s"
        );
        let tr = &report.traces[0];
        let trace = trace_csv(tr);
        assert_eq!(trace.lines().count(), 1 + tr.t.len());
        // The last row holds no command; every other row parses back to the trace's numbers.
        let last = trace.lines().last().unwrap();
        assert_eq!(last.split(',').nth(2), Some(""));
        let row: Vec<f64> = trace
            .lines()
            .nth(3)
            .unwrap()
            .split(',')
            .map(|f| f.parse().unwrap())
            .collect();
        assert_eq!(
            row,
            vec![
                tr.t[2],
                tr.q_d[2],
                tr.naive_command[2],
                tr.naive_link[2],
                tr.naive_measured[2],
                tr.inverted_command[2],
                tr.inverted_link[2],
                tr.inverted_measured[2]
            ]
        );
        assert_eq!(trace_file(10.0), "trace_10s.csv");
    }

    #[test]
    fn mismatch_grid_round_trips() {
        let grid = MismatchGrid {
            natural_frequency_factors: vec![0.9, 1.0],
            damping_ratio_factors: vec![0.5],
        };
        let points = mismatch_grid(&Scenario::default(), &grid).unwrap();
        let text = mismatch_grid_csv(&points);
        let back = parse_mismatch_grid(Path::new("g.csv"), &text).unwrap();
        assert_eq!(back, points);
        let e = parse_mismatch_grid(Path::new("g.csv"), &text.replacen("ratio", "rho", 1))
            .unwrap_err()
            .to_string();
        assert!(e.contains("g.csv") && e.contains("header"), "{e}");
        let bad = text.replacen("\n0.9,", "\nx,", 1);
        let e = parse_mismatch_grid(Path::new("g.csv"), &bad)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'x' is not a number") && e.contains("line 2"),
            "{e}"
        );
    }
}
