//! `simulation.csv`: a simulated run at the control instants t_j = j/rate, header
//! `t,q_1..q_n,qd_1..qd_n` then, for a free base, `base_x,base_y,base_z,base_qw,base_qx,
//! base_qy,base_qz` (the pose of B in the inertial frame, m and a unit quaternion), then
//! `err_1..err_n` (the link error q − q_d, rad) and, for a controlled base, `f_b_1..f_b_6` (the
//! wrench [n; f] that holds it, in B, about the base COM).

use super::{columns, csv_text, IoError, SIMULATION_FILE};
use crate::scenario::BaseMode;
use crate::sim::{Evaluation, Run};
use std::path::Path;

/// Names of the base-pose columns of a free base.
pub const BASE_POSE_COLUMNS: [&str; 7] = [
    "base_x", "base_y", "base_z", "base_qw", "base_qx", "base_qy", "base_qz",
];

/// The text of `simulation.csv` for a run on a `base` base and its evaluation.
pub fn write(run: &Run, evaluation: &Evaluation, base: BaseMode) -> String {
    let rec = &run.record;
    let n = rec.q.nrows();
    let mut header = vec!["t".to_string()];
    header.extend(columns("q", n));
    header.extend(columns("qd", n));
    let free = base == BaseMode::Free;
    if free {
        header.extend(BASE_POSE_COLUMNS.map(String::from));
    }
    header.extend(columns("err", n));
    let controlled = base == BaseMode::Controlled;
    if controlled {
        header.extend(columns("f_b", 6));
    }
    let rows = (0..rec.len()).map(|j| {
        let mut row = Vec::with_capacity(header.len());
        row.push(rec.t[j]);
        row.extend(rec.q.column(j).iter());
        row.extend(rec.qd.column(j).iter());
        if free {
            let g = &rec.base_pose[j];
            row.extend(g.position.iter());
            let q = g.attitude.quaternion();
            row.extend([q.w, q.i, q.j, q.k]);
        }
        row.extend(evaluation.link_error.column(j).iter());
        if controlled {
            row.extend(rec.hold_wrench[j].iter());
        }
        row
    });
    csv_text(&header, rows)
}

/// A `simulation.csv` as read: instant-major arrays (entry `j * n + i` is joint i at instant j).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Simulated {
    /// Number of joints.
    pub n: usize,
    /// t_j, s.
    pub t: Vec<f64>,
    /// Link angles, rad.
    pub q: Vec<f64>,
    /// Link rates, rad/s.
    pub qd: Vec<f64>,
    /// Base pose [x, y, z, q_w, q_x, q_y, q_z] per instant (free base), else empty.
    pub base_pose: Vec<[f64; 7]>,
    /// Link error q − q_d, rad.
    pub err: Vec<f64>,
    /// Hold wrench, 6 per instant (controlled base), else empty.
    pub f_b: Vec<f64>,
}

impl Simulated {
    /// Joint `i` over the run.
    pub fn joint(values: &[f64], n: usize, i: usize) -> Vec<f64> {
        values.iter().skip(i).step_by(n.max(1)).copied().collect()
    }
}

/// Parses `simulation.csv` text; `file` names it in errors.
pub fn parse(file: &Path, text: &str) -> Result<Simulated, IoError> {
    let err = |line: Option<u64>, column: Option<usize>, message: String| IoError::Format {
        file: file.to_owned(),
        line,
        column,
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let names = reader
        .headers()
        .map_err(|e| err(Some(1), None, format!("header cannot be read: {e}")))?
        .clone();
    let index = |name: &str| names.iter().position(|h| h.trim() == name);
    let missing = |name: &str| {
        err(
            Some(1),
            None,
            format!("column '{name}' is missing (expected t,q_1..q_n,qd_1..qd_n,…,err_1..err_n)"),
        )
    };
    let n = (1..)
        .take_while(|i| index(&format!("q_{i}")).is_some())
        .count();
    if n == 0 {
        return Err(missing("q_1"));
    }
    let group = |prefix: &str, count: usize| -> Result<Vec<usize>, IoError> {
        (1..=count)
            .map(|i| {
                let name = format!("{prefix}_{i}");
                index(&name).ok_or_else(|| missing(&name))
            })
            .collect()
    };
    let t = index("t").ok_or_else(|| missing("t"))?;
    let (q, qd, e) = (group("q", n)?, group("qd", n)?, group("err", n)?);
    let pose = match index(BASE_POSE_COLUMNS[0]) {
        Some(_) => Some(
            BASE_POSE_COLUMNS
                .iter()
                .map(|c| index(c).ok_or_else(|| missing(c)))
                .collect::<Result<Vec<_>, _>>()?,
        ),
        None => None,
    };
    let f_b = match index("f_b_1") {
        Some(_) => Some(group("f_b", 6)?),
        None => None,
    };
    let mut out = Simulated {
        n,
        ..Simulated::default()
    };
    for record in reader.records() {
        let record = record.map_err(|e| {
            err(
                e.position().map(|p| p.line()),
                None,
                format!("not a valid CSV row: {e}"),
            )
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
            text.trim().parse::<f64>().map_err(|_| {
                err(
                    line,
                    Some(c + 1),
                    format!("'{}' = '{text}' is not a number", &names[c]),
                )
            })
        };
        out.t.push(field(t)?);
        for (values, cols) in [(&mut out.q, &q), (&mut out.qd, &qd), (&mut out.err, &e)] {
            for &c in cols {
                values.push(field(c)?);
            }
        }
        if let Some(cols) = &pose {
            let mut p = [0.0; 7];
            for (x, &c) in p.iter_mut().zip(cols) {
                *x = field(c)?;
            }
            out.base_pose.push(p);
        }
        if let Some(cols) = &f_b {
            for &c in cols {
                out.f_b.push(field(c)?);
            }
        }
    }
    Ok(out)
}

/// Reads `dir/simulation.csv`.
pub fn read(dir: &Path) -> Result<Simulated, IoError> {
    let path = dir.join(SIMULATION_FILE);
    parse(&path, &super::read_text(&path)?)
}
