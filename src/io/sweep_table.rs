//! The table of a sweep (`sweep.csv`): its header and records, reading back the rows of an
//! interrupted run, and appending one row at a time.

use crate::sweep::{Row, Status, Sweep, SweepError};
use std::path::{Path, PathBuf};

impl Row {
    /// The row as the table may hold it: a result that is not finite (T_f, η, the worst
    /// ratio) would be written as `NaN` or `inf` beside a status that claims a plan, so the
    /// point becomes `failed` with the field named in its reason and its results left empty.
    pub(crate) fn finite_or_failed(self) -> Row {
        let mut bad = None;
        let mut check = |name: &str, v: Option<f64>| {
            if let (None, Some(x)) = (&bad, v) {
                if !x.is_finite() {
                    bad = Some(format!("{name} = {x} is not a finite number"));
                }
            }
        };
        check("T_f", self.duration);
        check("T_f_bounded_snap", self.bounded_snap_duration);
        for (k, name) in ["eta_v", "eta_a", "eta_j", "eta_s"].iter().enumerate() {
            check(name, self.eta.map(|e| e[k]));
        }
        check("worst_ratio", self.worst_ratio);
        match bad {
            None => self,
            Some(reason) => Row {
                status: Status::Failed,
                duration: None,
                bounded_snap_duration: None,
                eta: None,
                worst_ratio: None,
                binding: String::new(),
                reason,
                ..self
            },
        }
    }
}

impl Sweep {
    /// The header of the table (`T_f_bounded_snap` after `T_f` in a free-form sweep only).
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["point".to_string()];
        h.extend(self.fields());
        h.push("status".into());
        h.push("T_f".into());
        if self.free_form() {
            h.push("T_f_bounded_snap".into());
        }
        h.extend(
            [
                "eta_v",
                "eta_a",
                "eta_j",
                "eta_s",
                "worst_ratio",
                "binding",
                "wall_time_s",
                "reason",
            ]
            .map(String::from),
        );
        h
    }

    /// The fields of one row of the table.
    pub fn record(&self, r: &Row) -> Vec<String> {
        let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        let mut rec = vec![r.point.to_string()];
        rec.extend(r.inputs.iter().map(|v| v.to_string()));
        rec.push(r.status.key().to_string());
        rec.push(opt(r.duration));
        if self.free_form() {
            rec.push(opt(r.bounded_snap_duration));
        }
        for k in 0..4 {
            rec.push(opt(r.eta.map(|e| e[k])));
        }
        rec.push(opt(r.worst_ratio));
        rec.push(r.binding.clone());
        rec.push(r.wall_time.to_string());
        rec.push(r.reason.clone());
        rec
    }

    /// Parses one record of the table (the inverse of [`Sweep::record`]).
    fn parse_record(&self, rec: &csv::StringRecord) -> Result<Row, String> {
        let m = self.fields.len();
        let columns = self.header().len();
        if rec.len() != columns {
            return Err(format!("{} columns, expected {columns}", rec.len()));
        }
        let num = |i: usize| -> Result<f64, String> {
            rec[i]
                .parse::<f64>()
                .map_err(|_| format!("column {} is '{}', expected a number", i + 1, &rec[i]))
        };
        let opt = |i: usize| -> Result<Option<f64>, String> {
            if rec[i].is_empty() {
                Ok(None)
            } else {
                num(i).map(Some)
            }
        };
        let point: usize = rec[0]
            .parse()
            .map_err(|_| format!("point id '{}' is not an integer", &rec[0]))?;
        let inputs = (1..=m).map(num).collect::<Result<Vec<_>, _>>()?;
        let status = Status::parse(&rec[m + 1])
            .ok_or_else(|| format!("status '{}' is not known", &rec[m + 1]))?;
        let (bounded_snap_duration, e) = if self.free_form() {
            (opt(m + 3)?, m + 4)
        } else {
            (None, m + 3)
        };
        let eta = match (opt(e)?, opt(e + 1)?, opt(e + 2)?, opt(e + 3)?) {
            (Some(v), Some(a), Some(j), Some(s)) => Some([v, a, j, s]),
            _ => None,
        };
        Ok(Row {
            point,
            inputs,
            status,
            duration: opt(m + 2)?,
            bounded_snap_duration,
            eta,
            worst_ratio: opt(e + 4)?,
            binding: rec[e + 5].to_string(),
            wall_time: num(e + 6)?,
            reason: rec[e + 7].to_string(),
        })
    }

    /// Opens (or creates) the table, reads back its complete rows and checks them against this
    /// sweep; the file is cut after the last complete line, ready for appending.
    pub(crate) fn open_table(&self, path: &Path) -> Result<(Vec<Row>, TableFile), SweepError> {
        use std::io::{Read, Seek, SeekFrom};
        let io = |source| SweepError::Io {
            path: path.to_owned(),
            source,
        };
        let mismatch = |message: String| SweepError::Mismatch {
            path: path.to_owned(),
            message,
        };
        let mut f = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(io)?;
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).map_err(io)?;
        // Keep whole lines only: a row cut short by an interruption is run again.
        let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        bytes.truncate(keep);
        f.set_len(keep as u64).map_err(io)?;
        f.seek(SeekFrom::End(0)).map_err(io)?;
        let mut file = TableFile {
            file: f,
            path: path.to_owned(),
        };
        let header = self.header();
        let spec_path = spec_file(path);
        let has_rows = bytes.iter().filter(|&&b| b == b'\n').count() > 1;
        let fingerprint = self.fingerprint();
        match std::fs::read(&spec_path) {
            Ok(text) => {
                let theirs: serde_json::Value = serde_json::from_slice(&text).map_err(|e| {
                    mismatch(format!(
                        "its sweep record '{}' is not valid JSON ({e})",
                        spec_path.display()
                    ))
                })?;
                if let Some(difference) = first_difference(&theirs, &fingerprint, "") {
                    return Err(mismatch(format!(
                        "the sweep that wrote it had {} (its record '{}')",
                        difference,
                        spec_path.display()
                    )));
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound && has_rows => {
                return Err(mismatch(format!(
                    "it has rows but no record '{}' of the sweep that wrote them, so they cannot \
                     be checked against this one",
                    spec_path.display()
                )));
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(source) => {
                return Err(SweepError::Io {
                    path: spec_path,
                    source,
                })
            }
        }
        crate::io::write_atomic(&spec_path, crate::io::json_text(&fingerprint).as_bytes())?;
        if bytes.is_empty() {
            file.append(&header)?;
            return Ok((Vec::new(), file));
        }
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(&bytes[..]);
        let mut records = reader.records();
        let first = records
            .next()
            .transpose()
            .map_err(|e| mismatch(e.to_string()))?
            .unwrap_or_default();
        if first.iter().ne(header.iter().map(String::as_str)) {
            return Err(mismatch(format!(
                "header '{}', expected '{}'",
                first.iter().collect::<Vec<_>>().join(","),
                header.join(",")
            )));
        }
        let mut rows = Vec::new();
        let mut seen = vec![false; self.points.len()];
        for (line, rec) in records.enumerate() {
            let rec = rec.map_err(|e| mismatch(e.to_string()))?;
            let row = self
                .parse_record(&rec)
                .map_err(|m| mismatch(format!("line {}: {m}", line + 2)))?;
            let Some(expected) = self.points.get(row.point) else {
                return Err(mismatch(format!(
                    "line {}: point {} but this sweep has {} points",
                    line + 2,
                    row.point,
                    self.points.len()
                )));
            };
            if let Some(k) =
                (0..expected.len()).find(|&k| expected[k].to_bits() != row.inputs[k].to_bits())
            {
                return Err(mismatch(format!(
                    "line {}: point {} has {} = {}, but this sweep gives {}",
                    line + 2,
                    row.point,
                    self.fields[k].text(),
                    row.inputs[k],
                    expected[k]
                )));
            }
            if std::mem::replace(&mut seen[row.point], true) {
                continue; // the same point twice (a rerun): keep the first row
            }
            rows.push(row);
        }
        Ok((rows, file))
    }
}

impl Sweep {
    /// What identifies this sweep's rows: the base scenario, what each point runs, the fields
    /// and every point's inputs (as a count and a digest of their bits). Written beside the
    /// table (`sweep.spec.json`) when it is created, and compared when a table is resumed.
    pub fn fingerprint(&self) -> serde_json::Value {
        // FNV-1a over the bits of every input, point by point: a fixed, documented hash.
        let mut digest: u64 = 0xcbf2_9ce4_8422_2325;
        for x in self.points.iter().flatten() {
            for b in x.to_bits().to_le_bytes() {
                digest ^= u64::from(b);
                digest = digest.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        serde_json::json!({
            "scenario": self.base.name,
            "run": self.run,
            "optimize": self.optimize,
            "fields": self.fields(),
            "points": self.points.len(),
            "points_digest": format!("{digest:016x}"),
            "base": self.base_json,
        })
    }
}

/// The record of the sweep that wrote `table` (`sweep.csv` → `sweep.spec.json`).
pub fn spec_file(table: &Path) -> PathBuf {
    table.with_extension("spec.json")
}

/// The first path at which `theirs` (a table's record) and `ours` differ, with both values
/// (abridged), or `None` when they are equal.
fn first_difference(
    theirs: &serde_json::Value,
    ours: &serde_json::Value,
    at: &str,
) -> Option<String> {
    use serde_json::Value;
    let join = |k: &str| {
        if at.is_empty() {
            k.to_owned()
        } else {
            format!("{at}.{k}")
        }
    };
    match (theirs, ours) {
        (Value::Object(a), Value::Object(b)) => {
            for (k, v) in b {
                match a.get(k) {
                    Some(w) => {
                        if let Some(d) = first_difference(w, v, &join(k)) {
                            return Some(d);
                        }
                    }
                    None => return Some(format!("{} is absent, this sweep has it", join(k))),
                }
            }
            a.keys()
                .find(|k| !b.contains_key(*k))
                .map(|k| format!("{} is set, this sweep has none", join(k)))
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => a
            .iter()
            .zip(b)
            .enumerate()
            .find_map(|(i, (w, v))| first_difference(w, v, &format!("{at}[{i}]"))),
        (a, b) if a == b => None,
        (a, b) => Some(format!(
            "{} = {}, this sweep has {}",
            if at.is_empty() { "the record" } else { at },
            crate::limits::abridged(&a.to_string(), 120),
            crate::limits::abridged(&b.to_string(), 120)
        )),
    }
}

/// The table file, open for appending.
pub(crate) struct TableFile {
    file: std::fs::File,
    path: PathBuf,
}

impl TableFile {
    /// Appends one record in one write, so that a row is in the file whole or (after a kill in
    /// the write) cut short, which resuming drops.
    pub(crate) fn append(&mut self, rec: &[String]) -> Result<(), SweepError> {
        use std::io::Write;
        self.file
            .write_all(&record_bytes(rec))
            .map_err(|source| SweepError::Io {
                path: self.path.clone(),
                source,
            })
    }
}

/// One CSV record, quoted where needed, with its line end.
pub(crate) fn record_bytes(rec: &[String]) -> Vec<u8> {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    // Writing to a Vec cannot fail.
    let _ = w.write_record(rec);
    w.into_inner().unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use crate::sweep::{Row, Status};

    fn planned() -> Row {
        Row {
            point: 3,
            inputs: vec![1.0],
            status: Status::WithinLimits,
            duration: Some(2.0),
            bounded_snap_duration: None,
            eta: Some([1.0, 2.0, 3.0, 4.0]),
            worst_ratio: Some(0.5),
            binding: "motor_torque:j1".into(),
            wall_time: 0.1,
            reason: String::new(),
        }
    }

    #[test]
    fn a_non_finite_result_makes_the_point_failed_naming_the_field() {
        assert_eq!(planned().finite_or_failed(), planned());
        let mut r = planned();
        r.eta = Some([1.0, 2.0, f64::INFINITY, 4.0]);
        let r = r.finite_or_failed();
        assert_eq!(r.status, Status::Failed);
        assert_eq!(r.reason, "eta_j = inf is not a finite number");
        assert_eq!((r.duration, r.eta, r.worst_ratio), (None, None, None));
        assert_eq!((r.point, r.inputs.clone()), (3, vec![1.0]));
        let mut r = planned();
        r.worst_ratio = Some(f64::NAN);
        assert_eq!(
            r.finite_or_failed().reason,
            "worst_ratio = NaN is not a finite number"
        );
    }
}
