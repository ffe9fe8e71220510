//! Testbed records: CSV files with a header naming the columns `t` (s), `q_m` (rad) and `q`
//! (rad), uniformly sampled — a measured (or virtual) identification experiment.

use super::{read_text, IoError};
use flextraj_testbed::Record;
use std::fmt::Write as _;
use std::path::Path;

/// The text of a record file `t,q_m,q`.
pub fn write(record: &Record) -> String {
    let mut out = String::from("t,q_m,q\n");
    for k in 0..record.len() {
        let _ = writeln!(
            out,
            "{},{},{}",
            record.t()[k],
            record.q_m()[k],
            record.q()[k]
        );
    }
    out
}

/// Parses a record; `path` names the file in errors (line and column of a bad field).
pub fn parse(path: &Path, text: &str) -> Result<Record, crate::Error> {
    let err = |line: Option<u64>, message: String| IoError::Format {
        file: path.to_owned(),
        line,
        column: None,
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| err(Some(1), format!("header cannot be read: {e}")))?
        .clone();
    let column = |name: &str| {
        headers.iter().position(|h| h == name).ok_or_else(|| {
            err(
                Some(1),
                format!(
                    "no column '{name}' (columns: {}), expected t, q_m and q",
                    headers.iter().collect::<Vec<_>>().join(", ")
                ),
            )
        })
    };
    let idx = [column("t")?, column("q_m")?, column("q")?];
    let mut cols: [Vec<f64>; 3] = Default::default();
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(|e| {
            err(
                e.position().map(|p| p.line()),
                format!("data row {}: {e}", row + 1),
            )
        })?;
        let line = record.position().map(|p| p.line());
        for (values, (&i, name)) in cols.iter_mut().zip(idx.iter().zip(["t", "q_m", "q"])) {
            let field = record.get(i).unwrap_or("");
            let value = field.parse::<f64>().map_err(|_| {
                err(
                    line,
                    format!(
                        "data row {}, column '{name}': '{field}' is not a number",
                        row + 1
                    ),
                )
            })?;
            values.push(value);
        }
    }
    let [t, q_m, q] = cols;
    Record::new(t, q_m, q).map_err(|e| crate::Error::from(e).context(path.display().to_string()))
}

/// Reads a record file.
pub fn read(path: &Path) -> Result<Record, crate::Error> {
    parse(path, &read_text(path)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_reads_back_as_written() {
        let t: Vec<f64> = (0..5).map(|k| k as f64 * 0.05).collect();
        let q_m: Vec<f64> = t.iter().map(|t| (3.0 * t).sin()).collect();
        let q: Vec<f64> = t.iter().map(|t| 0.1 + t * t / 3.0).collect();
        let record = Record::new(t, q_m, q).unwrap();
        let text = write(&record);
        let again = parse(Path::new("r.csv"), &text).unwrap();
        assert_eq!(again.t(), record.t());
        assert_eq!(again.q_m(), record.q_m());
        assert_eq!(again.q(), record.q());
    }

    #[test]
    fn bad_fields_are_named() {
        let msg = parse(Path::new("r.csv"), "t,q_m,q\n0,1,2\n0.1,x,2\n")
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("r.csv, line 3") && msg.contains("'q_m'"),
            "{msg}"
        );
        let msg = parse(Path::new("r.csv"), "t,u,q\n0,1,2\n")
            .unwrap_err()
            .to_string();
        assert!(msg.contains("no column 'q_m'"), "{msg}");
    }
}
