//! Reading a plan folder written by `flextraj plan`, and the commands a simulation builds from
//! it.
//!
//! `DIR/trajectory.csv` has one row per control sample k at t_k = k/rate with the header
//! `t,lambda,q_1..q_n,qd_1..qd_n,q_m_1..q_m_n,tau_m_1..tau_m_n[,f_b_1..f_b_6]`: the desired
//! link angle q_d (rad) and rate q̇_d (rad/s), the motor command q_m (motor side, rad) and the
//! motor torque τ_m (motor side, N·m) of the plan. `DIR/summary.json` gives at least `rate`
//! (Hz), `T_f` (s, the end of the motion), `base_mode` and `scenario`.
//!
//! Reading only checks the files; which command is simulated is chosen afterwards:
//! [`Plan::motor_position_command`] (the feedforward q_m), [`Plan::naive_command`]
//! (q_m = N q_d, rigid joints assumed) or [`Plan::motor_torque_command`] (τ_m), and
//! [`Plan::desired`] gives q_d(t) between the rows (cubic Hermite through q_d and q̇_d, exact
//! at the rows).

use super::signal::{Hold, Sampled};
use super::SimError;
use crate::scenario::BaseMode;
use nalgebra::DMatrix;
use std::path::{Path, PathBuf};

/// Name of the trajectory file in a plan folder.
pub const TRAJECTORY_FILE: &str = "trajectory.csv";
/// Name of the summary file in a plan folder.
pub const SUMMARY_FILE: &str = "summary.json";

/// A plan as read from its folder. Matrices are joints × samples (column k = row k of the
/// file).
#[derive(Clone, Debug)]
pub struct Plan {
    /// The folder it was read from.
    pub dir: PathBuf,
    /// Scenario name recorded by the planner.
    pub scenario: String,
    /// Base mode the plan was made for.
    pub base_mode: BaseMode,
    /// Control rate, Hz.
    pub rate: f64,
    /// End of the motion T_f, s.
    pub motion_end: f64,
    /// Sample times t_k, s.
    pub t: Vec<f64>,
    /// Desired link angles q_d, rad.
    pub q: DMatrix<f64>,
    /// Desired link rates q̇_d, rad/s.
    pub qd: DMatrix<f64>,
    /// Motor command q_m, rad, motor side.
    pub q_m: DMatrix<f64>,
    /// Motor torque τ_m, N·m, motor side.
    pub tau_m: DMatrix<f64>,
}

impl Plan {
    /// Reads `dir/trajectory.csv` and `dir/summary.json`.
    ///
    /// Errors name the file, and the line and column where one is at fault: a missing file, a
    /// missing column, a field that is not a finite number, rows not at t_k = k/rate, fewer
    /// than two rows, a summary without `rate`, `T_f`, `base_mode` or `scenario`.
    pub fn read(dir: &Path) -> Result<Plan, SimError> {
        let summary_path = dir.join(SUMMARY_FILE);
        let summary_text = read_text(&summary_path)?;
        let trajectory_path = dir.join(TRAJECTORY_FILE);
        let trajectory_text = read_text(&trajectory_path)?;
        Self::parse(dir, &trajectory_text, &summary_text)
    }

    /// Parses the two files' contents; `dir` names them in errors.
    pub fn parse(dir: &Path, trajectory_csv: &str, summary_json: &str) -> Result<Plan, SimError> {
        let summary = Summary::parse(&dir.join(SUMMARY_FILE), summary_json)?;
        let table = Table::parse(&dir.join(TRAJECTORY_FILE), trajectory_csv, summary.rate)?;
        let last = *table.t.last().expect("at least two rows");
        let period = 1.0 / summary.rate;
        if summary.motion_end > last + 0.5 * period {
            return Err(SimError::PlanFile {
                file: dir.join(SUMMARY_FILE),
                line: None,
                column: None,
                message: format!(
                    "T_f = {} s lies after the last row of {TRAJECTORY_FILE} (t = {last} s)",
                    summary.motion_end
                ),
            });
        }
        Ok(Plan {
            dir: dir.to_owned(),
            scenario: summary.scenario,
            base_mode: summary.base_mode,
            rate: summary.rate,
            motion_end: summary.motion_end,
            t: table.t,
            q: table.q,
            qd: table.qd,
            q_m: table.q_m,
            tau_m: table.tau_m,
        })
    }

    /// Number of joints n.
    pub fn joints(&self) -> usize {
        self.q.nrows()
    }

    /// Control period 1/rate, s.
    pub fn period(&self) -> f64 {
        1.0 / self.rate
    }

    /// The desired link trajectory q_d(t), rad: cubic Hermite through the rows' q_d and q̇_d.
    pub fn desired(&self) -> Result<Sampled, SimError> {
        Sampled::hermite("desired q", self.period(), self.q.clone(), self.qd.clone())
    }

    /// The plan's motor command q_m (motor side, rad), reconstructed by `hold`.
    pub fn motor_position_command(&self, hold: Hold) -> Result<Sampled, SimError> {
        Sampled::new("motor command q_m", self.period(), self.q_m.clone(), hold)
    }

    /// The motor angle at the control instants, q_m(t_k) (motor side, rad), as the reference of
    /// a motor loop, held per interval.
    ///
    /// `flextraj plan` writes in row k the value q_m(t_k + T_c/2) that a zero-order hold of the
    /// position should hold (its summary's `command_instant`). The angle at t_k lies between
    /// rows k − 1 and k: the cubic through the four nearest rows gives
    /// q_m(t_k) = (−q_{k−2} + 9 q_{k−1} + 9 q_k − q_{k+1}) / 16 (error O(T_c⁴)), the mean of two
    /// rows next to the ends, and row 0 at t_0 (the plan starts at rest).
    pub fn motor_angle_reference(&self) -> Result<Sampled, SimError> {
        let m = &self.q_m;
        let last = m.ncols() - 1;
        let samples = DMatrix::from_fn(m.nrows(), m.ncols(), |i, k| {
            if k == 0 {
                m[(i, 0)]
            } else if k >= 2 && k < last {
                (-m[(i, k - 2)] + 9.0 * m[(i, k - 1)] + 9.0 * m[(i, k)] - m[(i, k + 1)]) / 16.0
            } else {
                0.5 * (m[(i, k - 1)] + m[(i, k)])
            }
        });
        Sampled::new(
            "motor angle reference q_m(t_k)",
            self.period(),
            samples,
            Hold::Zoh,
        )
    }

    /// The naive command q_m = N q_d (motor side, rad), reconstructed by `hold`;
    /// `gear_ratios` holds N per joint.
    pub fn naive_command(&self, gear_ratios: &[f64], hold: Hold) -> Result<Sampled, SimError> {
        if gear_ratios.len() != self.joints() {
            return Err(SimError::Length {
                what: "gear ratios".into(),
                len: gear_ratios.len(),
                expected: self.joints(),
            });
        }
        let mut samples = self.q.clone();
        for (mut row, &n) in samples.row_iter_mut().zip(gear_ratios) {
            row *= n;
        }
        Sampled::new("naive command N q_d", self.period(), samples, hold)
    }

    /// The plan's motor torque τ_m (motor side, N·m) as a command reconstructed by `hold`.
    ///
    /// The plan's rows are point samples τ_m(t_k) of the continuous torque. A zero-order hold
    /// (a digital torque loop) holds over [t_k, t_{k+1}) their mean (τ_k + τ_{k+1})/2, the
    /// interval's torque to O(T_c²) — holding τ_k itself would delay the torque by half a
    /// period (in the case study that alone moves the links by 5e-5 rad). Linear and cubic
    /// holds interpolate the samples.
    pub fn motor_torque_command(&self, hold: Hold) -> Result<Sampled, SimError> {
        let mut samples = self.tau_m.clone();
        if hold == Hold::Zoh {
            for k in 0..samples.ncols() - 1 {
                let mean = (self.tau_m.column(k) + self.tau_m.column(k + 1)) * 0.5;
                samples.set_column(k, &mean);
            }
        }
        Sampled::new("motor torque τ_m", self.period(), samples, hold)
    }
}

fn read_text(path: &Path) -> Result<String, SimError> {
    std::fs::read_to_string(path).map_err(|e| SimError::PlanFile {
        file: path.to_owned(),
        line: None,
        column: None,
        message: format!("cannot be read: {e}"),
    })
}

struct Summary {
    scenario: String,
    base_mode: BaseMode,
    rate: f64,
    motion_end: f64,
}

impl Summary {
    fn parse(file: &Path, text: &str) -> Result<Summary, SimError> {
        let err = |line: Option<u64>, column: Option<usize>, message: String| SimError::PlanFile {
            file: file.to_owned(),
            line,
            column,
            message,
        };
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            err(
                Some(e.line() as u64),
                Some(e.column()),
                format!("not valid JSON: {e}"),
            )
        })?;
        let field = |name: &str| {
            value
                .get(name)
                .ok_or_else(|| err(None, None, format!("field '{name}' is missing")))
        };
        let number = |name: &str, positive: bool| -> Result<f64, SimError> {
            let v = field(name)?;
            let x = v.as_f64().ok_or_else(|| {
                err(
                    None,
                    None,
                    format!("field '{name}' = {v}, expected a number"),
                )
            })?;
            let ok = x.is_finite() && if positive { x > 0.0 } else { x >= 0.0 };
            if ok {
                Ok(x)
            } else {
                let bound = if positive { "> 0" } else { "≥ 0" };
                Err(err(
                    None,
                    None,
                    format!("field '{name}' = {x}, expected finite and {bound}"),
                ))
            }
        };
        let rate = number("rate", true)?;
        let motion_end = number("T_f", false)?;
        let mode = field("base_mode")?;
        let base_mode = serde_json::from_value::<BaseMode>(mode.clone()).map_err(|_| {
            err(
                None,
                None,
                format!(
                    "field 'base_mode' = {mode}, expected \"fixed\", \"controlled\" or \"free\""
                ),
            )
        })?;
        let name = field("scenario")?;
        let scenario = match name {
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Object(o) => o
                .get("name")
                .and_then(|n| n.as_str())
                .map(str::to_owned)
                .ok_or_else(|| err(None, None, "field 'scenario' has no string 'name'".into()))?,
            other => {
                return Err(err(
                    None,
                    None,
                    format!("field 'scenario' = {other}, expected a name"),
                ))
            }
        };
        Ok(Summary {
            scenario,
            base_mode,
            rate,
            motion_end,
        })
    }
}

struct Table {
    t: Vec<f64>,
    q: DMatrix<f64>,
    qd: DMatrix<f64>,
    q_m: DMatrix<f64>,
    tau_m: DMatrix<f64>,
}

/// Column indices of the four per-joint groups.
struct Columns {
    t: usize,
    groups: [Vec<usize>; 4],
}

const GROUPS: [&str; 4] = ["q", "qd", "q_m", "tau_m"];

impl Columns {
    fn find(file: &Path, header: &csv::StringRecord) -> Result<Columns, SimError> {
        let index = |name: &str| header.iter().position(|h| h.trim() == name);
        let missing = |name: String| SimError::PlanFile {
            file: file.to_owned(),
            line: Some(1),
            column: None,
            message: format!(
                "column '{name}' is missing (expected t,lambda,q_1..q_n,qd_1..qd_n,\
                 q_m_1..q_m_n,tau_m_1..tau_m_n)"
            ),
        };
        let t = index("t").ok_or_else(|| missing("t".into()))?;
        let n = (1..)
            .take_while(|i| index(&format!("q_{i}")).is_some())
            .count();
        if n == 0 {
            return Err(missing("q_1".into()));
        }
        let mut groups: [Vec<usize>; 4] = Default::default();
        for (group, prefix) in groups.iter_mut().zip(GROUPS) {
            for i in 1..=n {
                let name = format!("{prefix}_{i}");
                group.push(index(&name).ok_or_else(|| missing(name))?);
            }
        }
        Ok(Columns { t, groups })
    }
}

impl Table {
    fn parse(file: &Path, text: &str, rate: f64) -> Result<Table, SimError> {
        let err = |line: Option<u64>, column: Option<usize>, message: String| SimError::PlanFile {
            file: file.to_owned(),
            line,
            column,
            message,
        };
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(text.as_bytes());
        let header = reader
            .headers()
            .map_err(|e| err(Some(1), None, format!("header cannot be read: {e}")))?
            .clone();
        let columns = Columns::find(file, &header)?;
        let n = columns.groups[0].len();
        let mut t = Vec::new();
        let mut data: [Vec<f64>; 4] = Default::default();
        let period = 1.0 / rate;
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map(|p| p.line());
                err(line, None, format!("not a valid CSV row: {e}"))
            })?;
            let line = record.position().map(|p| p.line());
            let field = |c: usize| -> Result<f64, SimError> {
                let text = record.get(c).ok_or_else(|| {
                    err(
                        line,
                        Some(c + 1),
                        format!("row has {} fields, expected {}", record.len(), header.len()),
                    )
                })?;
                match text.trim().parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(err(
                        line,
                        Some(c + 1),
                        format!("'{}' = '{text}' is not a finite number", &header[c]),
                    )),
                }
            };
            let k = t.len();
            let tk = field(columns.t)?;
            let expected = k as f64 * period;
            if (tk - expected).abs() > 1e-6 * period.max(expected * 1e-3) {
                return Err(err(
                    line,
                    Some(columns.t + 1),
                    format!("t = {tk} s, expected k/rate = {expected} s for row {k} at {rate} Hz"),
                ));
            }
            t.push(expected);
            for (values, group) in data.iter_mut().zip(&columns.groups) {
                for &c in group {
                    values.push(field(c)?);
                }
            }
        }
        if t.len() < 2 {
            return Err(err(
                None,
                None,
                format!("{} data rows, expected at least 2", t.len()),
            ));
        }
        let k = t.len();
        let [q, qd, q_m, tau_m] = data.map(|v| DMatrix::from_vec(n, k, v));
        Ok(Table {
            t,
            q,
            qd,
            q_m,
            tau_m,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SUMMARY: &str = r#"{"scenario": "two", "base_mode": "fixed", "rate": 10.0, "T_f": 0.1}"#;
    const CSV: &str = "t,lambda,q_1,q_2,qd_1,qd_2,q_m_1,q_m_2,tau_m_1,tau_m_2\n\
                       0,0,0.1,0.2,0,0,2,4,0,0\n\
                       0.1,0.5,0.3,0.4,1,1,6,8,1,2\n\
                       0.2,1,0.5,0.6,0,0,10,12,0,0\n";

    #[test]
    fn reads_columns_by_name() {
        let plan = Plan::parse(Path::new("p"), CSV, SUMMARY).unwrap();
        assert_eq!(plan.joints(), 2);
        assert_eq!(plan.q[(1, 2)], 0.6);
        assert_eq!(plan.q_m[(0, 1)], 6.0);
        assert_eq!(plan.tau_m[(1, 1)], 2.0);
        assert_eq!(plan.base_mode, BaseMode::Fixed);
        let naive = plan.naive_command(&[10.0, 20.0], Hold::Zoh).unwrap();
        assert_eq!(naive.samples()[(1, 1)], 8.0);
    }

    #[test]
    fn held_torque_is_the_interval_mean_of_the_samples() {
        let plan = Plan::parse(Path::new("p"), CSV, SUMMARY).unwrap();
        let held = plan.motor_torque_command(Hold::Zoh).unwrap();
        assert_eq!(
            held.samples().row(1).iter().copied().collect::<Vec<_>>(),
            [1.0, 1.0, 0.0]
        );
        let linear = plan.motor_torque_command(Hold::Linear).unwrap();
        assert_eq!(linear.samples(), &plan.tau_m);
    }

    #[test]
    fn bad_field_names_line_and_column() {
        let bad = CSV.replace("0.3,0.4", "0.3,x");
        let e = Plan::parse(Path::new("p"), &bad, SUMMARY).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("trajectory.csv, line 3, column 4"), "{msg}");
        assert!(msg.contains("'q_2'"), "{msg}");
    }

    #[test]
    fn missing_column_and_field_are_named() {
        let bad = CSV.replace("tau_m_2", "tau_2");
        let msg = Plan::parse(Path::new("p"), &bad, SUMMARY)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("column 'tau_m_2' is missing"), "{msg}");
        let msg = Plan::parse(
            Path::new("p"),
            CSV,
            r#"{"scenario":"a","base_mode":"free","rate":10}"#,
        )
        .unwrap_err()
        .to_string();
        assert!(
            msg.contains("summary.json") && msg.contains("'T_f' is missing"),
            "{msg}"
        );
    }

    #[test]
    fn irregular_time_is_rejected() {
        let bad = CSV.replace("\n0.2,", "\n0.25,");
        let msg = Plan::parse(Path::new("p"), &bad, SUMMARY)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("line 4, column 1"), "{msg}");
    }
}
