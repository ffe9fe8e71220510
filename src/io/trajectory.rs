//! `trajectory.csv`: the sampled plan, one row per control sample t_k = k/rate, header
//! `t,lambda,q_1..q_n,qd_1..qd_n,q_m_1..q_m_n,tau_m_1..tau_m_n` and, for a controlled base,
//! `f_b_1..f_b_6` ([n; f] on the base, in B, about the base COM). `q_*` is the desired link
//! angle (rad), `qd_*` its rate (rad/s), `q_m_*` the motor command held over [t_k, t_k + 1/rate)
//! (motor side, rad), `tau_m_*` the motor torque τ_m(t_k) (motor side, N·m).
//!
//! Numbers are written in the shortest form that reads back to the same f64, so a plan read
//! from its file equals the plan in memory, sample for sample.

use super::{columns, csv_text, IoError, SUMMARY_FILE, TRAJECTORY_FILE};
use crate::plan::Plan;
use crate::scenario::BaseMode;
use std::path::Path;

/// The text of `trajectory.csv` for `plan`.
pub fn write(plan: &Plan) -> String {
    let n = plan.n;
    let mut header = vec!["t".to_string(), "lambda".to_string()];
    header.extend(columns("q", n));
    header.extend(columns("qd", n));
    header.extend(columns("q_m", n));
    header.extend(columns("tau_m", n));
    let controlled = !plan.f_b.is_empty();
    if controlled {
        header.extend(columns("f_b", 6));
    }
    let rows = (0..plan.t.len()).map(|k| {
        let mut row = Vec::with_capacity(header.len());
        row.push(plan.t[k]);
        row.push(plan.lambda[k]);
        for col in [&plan.q, &plan.qd, &plan.q_m, &plan.tau_m] {
            row.extend_from_slice(&col[k * n..(k + 1) * n]);
        }
        if controlled {
            row.extend_from_slice(&plan.f_b[k * 6..(k + 1) * 6]);
        }
        row
    });
    csv_text(&header, rows)
}

/// What a reader of `trajectory.csv` needs from the folder's `summary.json`: the control rate,
/// the end of the motion, the base mode, the scenario's name, and the number of samples when
/// the summary records it.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Scenario name recorded by the planner.
    pub scenario: String,
    /// Base mode the plan was made for.
    pub base_mode: BaseMode,
    /// Control rate, Hz.
    pub rate: f64,
    /// End of the motion T_f, s.
    pub motion_end: f64,
    /// Number of rows the planner wrote, when recorded.
    pub samples: Option<usize>,
}

impl Header {
    /// Parses the fields of a plan's `summary.json` text; `file` names it in errors.
    pub fn parse(file: &Path, text: &str) -> Result<Header, IoError> {
        let err = |message: String| IoError::format(file, message);
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| IoError::Format {
            file: file.to_owned(),
            line: Some(e.line() as u64),
            column: Some(e.column()),
            message: format!("not valid JSON: {e}"),
        })?;
        let field = |name: &str| {
            value
                .get(name)
                .ok_or_else(|| err(format!("field '{name}' is missing")))
        };
        let number = |name: &str, positive: bool| -> Result<f64, IoError> {
            let v = field(name)?;
            let x = v
                .as_f64()
                .ok_or_else(|| err(format!("field '{name}' = {v}, expected a number")))?;
            let ok = x.is_finite() && if positive { x > 0.0 } else { x >= 0.0 };
            if ok {
                Ok(x)
            } else {
                let bound = if positive { "> 0" } else { "≥ 0" };
                Err(err(format!(
                    "field '{name}' = {x}, expected finite and {bound}"
                )))
            }
        };
        let rate = number("rate", true)?;
        let motion_end = number("T_f", false)?;
        let mode = field("base_mode")?;
        let base_mode = serde_json::from_value::<BaseMode>(mode.clone()).map_err(|_| {
            err(format!(
                "field 'base_mode' = {mode}, expected \"fixed\", \"controlled\" or \"free\""
            ))
        })?;
        let scenario = match field("scenario")? {
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Object(o) => o
                .get("name")
                .and_then(|n| n.as_str())
                .map(str::to_owned)
                .ok_or_else(|| err("field 'scenario' has no string 'name'".into()))?,
            other => return Err(err(format!("field 'scenario' = {other}, expected a name"))),
        };
        let samples =
            match value.get("samples") {
                None => None,
                Some(v) => Some(v.as_u64().map(|s| s as usize).ok_or_else(|| {
                    err(format!("field 'samples' = {v}, expected a count of rows"))
                })?),
            };
        Ok(Header {
            scenario,
            base_mode,
            rate,
            motion_end,
            samples,
        })
    }
}

/// Column indices of the per-joint groups.
struct Columns {
    t: usize,
    lambda: Option<usize>,
    groups: [Vec<usize>; 4],
    f_b: Option<Vec<usize>>,
}

const GROUPS: [&str; 4] = ["q", "qd", "q_m", "tau_m"];

impl Columns {
    fn find(file: &Path, header: &csv::StringRecord) -> Result<Columns, IoError> {
        let index = |name: &str| header.iter().position(|h| h.trim() == name);
        let missing = |name: String| IoError::Format {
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
        let f_b = match index("f_b_1") {
            None => None,
            Some(_) => Some(
                (1..=6)
                    .map(|i| {
                        let name = format!("f_b_{i}");
                        index(&name).ok_or_else(|| missing(name))
                    })
                    .collect::<Result<Vec<_>, _>>()?,
            ),
        };
        Ok(Columns {
            t,
            lambda: index("lambda"),
            groups,
            f_b,
        })
    }
}

/// Parses `trajectory.csv` text into a [`Plan`] with the header's rate, base mode and T_f;
/// `dir` names the files in errors.
///
/// Checks: every named column present, every field a finite number, rows at t_k = k/rate, at
/// least two rows, T_f not after the last row, the row count equal to the summary's `samples`
/// where recorded, and λ at rest from T_f on (a summary whose T_f disagrees with the trajectory
/// is refused, not simulated). The discrete motor torque and the naive command are not in the
/// file: the plan read has them empty.
pub fn parse(dir: &Path, text: &str, header: &Header) -> Result<Plan, IoError> {
    let file = dir.join(TRAJECTORY_FILE);
    let file = file.as_path();
    let err = |line: Option<u64>, column: Option<usize>, message: String| IoError::Format {
        file: file.to_owned(),
        line,
        column,
        message,
    };
    let rate = header.rate;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let names = reader
        .headers()
        .map_err(|e| err(Some(1), None, format!("header cannot be read: {e}")))?
        .clone();
    let columns = Columns::find(file, &names)?;
    let n = columns.groups[0].len();
    let mut plan = Plan {
        n,
        rate,
        base_mode: header.base_mode,
        duration: header.motion_end,
        t: Vec::new(),
        lambda: Vec::new(),
        q: Vec::new(),
        qd: Vec::new(),
        q_m: Vec::new(),
        tau_m: Vec::new(),
        tau_m_discrete: Vec::new(),
        f_b: Vec::new(),
        q_m_naive: Vec::new(),
    };
    let period = 1.0 / rate;
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line());
            err(line, None, format!("not a valid CSV row: {e}"))
        })?;
        let line = record.position().map(|p| p.line());
        let field = |c: usize| -> Result<f64, IoError> {
            let text = record.get(c).ok_or_else(|| {
                err(
                    line,
                    Some(c + 1),
                    format!("row has {} fields, expected {}", record.len(), names.len()),
                )
            })?;
            match text.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(err(
                    line,
                    Some(c + 1),
                    format!("'{}' = '{text}' is not a finite number", &names[c]),
                )),
            }
        };
        let k = plan.t.len();
        let tk = field(columns.t)?;
        let expected = k as f64 * period;
        if (tk - expected).abs() > 1e-6 * period.max(expected * 1e-3) {
            return Err(err(
                line,
                Some(columns.t + 1),
                format!("t = {tk} s, expected k/rate = {expected} s for row {k} at {rate} Hz"),
            ));
        }
        plan.t.push(expected);
        plan.lambda.push(match columns.lambda {
            Some(c) => field(c)?,
            None => f64::NAN,
        });
        let targets = [&mut plan.q, &mut plan.qd, &mut plan.q_m, &mut plan.tau_m];
        for (values, group) in targets.into_iter().zip(&columns.groups) {
            for &c in group {
                values.push(field(c)?);
            }
        }
        if let Some(f_b) = &columns.f_b {
            for &c in f_b {
                plan.f_b.push(field(c)?);
            }
        }
    }
    let rows = plan.t.len();
    if rows < 2 {
        return Err(err(
            None,
            None,
            format!("{rows} data rows, expected at least 2"),
        ));
    }
    let summary = dir.join(SUMMARY_FILE);
    if let Some(samples) = header.samples {
        if samples != rows {
            return Err(IoError::format(
                &summary,
                format!(
                    "'samples' = {samples}, but {TRAJECTORY_FILE} has {rows} data rows: the two \
                     files are not from the same run"
                ),
            ));
        }
    }
    let last = plan.t[rows - 1];
    if header.motion_end > last + 0.5 * period {
        return Err(IoError::format(
            &summary,
            format!(
                "T_f = {} s lies after the last row of {TRAJECTORY_FILE} (t = {last} s)",
                header.motion_end
            ),
        ));
    }
    check_rest_after_motion(&plan, &summary)?;
    Ok(plan)
}

/// λ must be at its final value at every row from T_f on (the time law is exactly at rest
/// there): otherwise the summary's T_f is not this trajectory's. (Before T_f, λ may come within
/// rounding of its end — it approaches it as (T_f − t)⁴ — so no check is made there.)
fn check_rest_after_motion(plan: &Plan, summary: &Path) -> Result<(), IoError> {
    let rows = plan.t.len();
    let end = plan.lambda[rows - 1];
    if !end.is_finite() {
        return Ok(()); // no λ column: nothing to compare
    }
    let tol = 1e-12 * end.abs().max(1.0);
    let first_after = plan
        .t
        .iter()
        .position(|&t| t >= plan.duration - 1e-9 * plan.duration.max(1.0))
        .unwrap_or(rows - 1);
    if let Some(k) = (first_after..rows).find(|&k| (plan.lambda[k] - end).abs() > tol) {
        return Err(IoError::format(
            summary,
            format!(
                "T_f = {} s, but {TRAJECTORY_FILE} still moves at t = {} s (λ = {}, final {end}): \
                 the two files are not from the same run",
                plan.duration, plan.t[k], plan.lambda[k]
            ),
        ));
    }
    Ok(())
}

/// Reads `dir/trajectory.csv` with the header of `dir/summary.json`.
pub fn read(dir: &Path) -> Result<(Header, Plan), IoError> {
    let summary_path = dir.join(SUMMARY_FILE);
    let header = Header::parse(&summary_path, &super::read_text(&summary_path)?)?;
    let plan = parse(dir, &super::read_text(&dir.join(TRAJECTORY_FILE))?, &header)?;
    Ok((header, plan))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SUMMARY: &str = r#"{"scenario": "two", "base_mode": "fixed", "rate": 10.0, "T_f": 0.2}"#;
    const CSV: &str = "t,lambda,q_1,q_2,qd_1,qd_2,q_m_1,q_m_2,tau_m_1,tau_m_2\n\
                       0,0,0.1,0.2,0,0,2,4,0,0\n\
                       0.1,0.5,0.3,0.4,1,1,6,8,1,2\n\
                       0.2,1,0.5,0.6,0,0,10,12,0,0\n";

    fn parsed(csv: &str, summary: &str) -> Result<Plan, IoError> {
        let header = Header::parse(Path::new("p/summary.json"), summary)?;
        parse(Path::new("p"), csv, &header)
    }

    #[test]
    fn reads_columns_by_name() {
        let plan = parsed(CSV, SUMMARY).unwrap();
        assert_eq!(plan.n, 2);
        assert_eq!(plan.q[2 * 2 + 1], 0.6);
        assert_eq!(plan.q_m[2], 6.0);
        assert_eq!(plan.tau_m[2 + 1], 2.0);
        assert_eq!(plan.base_mode, BaseMode::Fixed);
        assert_eq!(plan.lambda, [0.0, 0.5, 1.0]);
    }

    #[test]
    fn writing_then_reading_gives_the_same_plan() {
        let plan = parsed(CSV, SUMMARY).unwrap();
        let text = write(&plan);
        let again = parsed(&text, SUMMARY).unwrap();
        assert_eq!(again.q, plan.q);
        assert_eq!(again.qd, plan.qd);
        assert_eq!(again.q_m, plan.q_m);
        assert_eq!(again.tau_m, plan.tau_m);
        assert_eq!(again.t, plan.t);
        assert_eq!(write(&again), text);
    }

    #[test]
    fn bad_field_names_line_and_column() {
        let bad = CSV.replace("0.3,0.4", "0.3,x");
        let msg = parsed(&bad, SUMMARY).unwrap_err().to_string();
        assert!(msg.contains("trajectory.csv, line 3, column 4"), "{msg}");
        assert!(msg.contains("'q_2'"), "{msg}");
    }

    #[test]
    fn missing_column_and_field_are_named() {
        let bad = CSV.replace("tau_m_2", "tau_2");
        let msg = parsed(&bad, SUMMARY).unwrap_err().to_string();
        assert!(msg.contains("column 'tau_m_2' is missing"), "{msg}");
        let msg = parsed(CSV, r#"{"scenario":"a","base_mode":"free","rate":10}"#)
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
        let msg = parsed(&bad, SUMMARY).unwrap_err().to_string();
        assert!(msg.contains("line 4, column 1"), "{msg}");
    }

    #[test]
    fn a_summary_from_another_run_is_refused() {
        // T_f edited to end before the trajectory stops moving.
        let early = SUMMARY.replace("\"T_f\": 0.2", "\"T_f\": 0.1");
        let msg = parsed(CSV, &early).unwrap_err().to_string();
        assert!(msg.contains("still moves"), "{msg}");
        // A sample count that is not the file's.
        let count = SUMMARY.replace('}', ", \"samples\": 7}");
        let msg = parsed(CSV, &count).unwrap_err().to_string();
        assert!(msg.contains("'samples' = 7"), "{msg}");
        // T_f after the last row.
        let late = SUMMARY.replace("\"T_f\": 0.2", "\"T_f\": 0.4");
        let msg = parsed(CSV, &late).unwrap_err().to_string();
        assert!(msg.contains("lies after the last row"), "{msg}");
    }
}
