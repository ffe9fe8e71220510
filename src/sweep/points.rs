//! The points of a sweep: a grid over the fields' values, or seeded random draws.

use super::{invalid, FieldSpec, Spacing, SweepError};

/// The values of one field on a grid.
fn field_values(i: usize, f: &FieldSpec) -> Result<Vec<f64>, SweepError> {
    let item = |k: &str| format!("field[{i}] ('{}').{k}", f.path);
    if let Some(v) = &f.values {
        if f.from.is_some() || f.to.is_some() || f.steps.is_some() {
            return Err(invalid(
                item("values"),
                "given with from/to/steps, expected one or the other",
            ));
        }
        if v.is_empty() {
            return Err(invalid(
                item("values"),
                "empty, expected at least one value",
            ));
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(invalid(
                item("values"),
                format!("{x}, expected finite values"),
            ));
        }
        return Ok(v.clone());
    }
    let (from, to) = range(i, f)?;
    let steps = f.steps.ok_or_else(|| {
        invalid(
            item("steps"),
            "missing, expected the number of grid values (or `values = [...]`)",
        )
    })?;
    if steps == 0 || (steps == 1 && from != to) {
        return Err(invalid(
            item("steps"),
            format!("{steps}, expected at least 2 values from {from} to {to}"),
        ));
    }
    if steps == 1 {
        return Ok(vec![from]);
    }
    let last = (steps - 1) as f64;
    Ok((0..steps)
        .map(|k| {
            let t = k as f64 / last;
            match (k, f.scale) {
                (0, _) => from,
                (k, _) if k == steps - 1 => to,
                (_, Spacing::Linear) => from + t * (to - from),
                (_, Spacing::Log) => (from.ln() + t * (to.ln() - from.ln())).exp(),
            }
        })
        .collect())
}

/// The checked range of a field.
fn range(i: usize, f: &FieldSpec) -> Result<(f64, f64), SweepError> {
    let item = |k: &str| format!("field[{i}] ('{}').{k}", f.path);
    let from = f.from.ok_or_else(|| invalid(item("from"), "missing"))?;
    let to = f.to.ok_or_else(|| invalid(item("to"), "missing"))?;
    if !(from.is_finite() && to.is_finite() && from <= to) {
        return Err(invalid(
            item("from"),
            format!("range [{from}, {to}], expected finite bounds with from ≤ to"),
        ));
    }
    if f.scale == Spacing::Log && from <= 0.0 {
        return Err(invalid(
            item("scale"),
            format!("log spacing over [{from}, {to}], expected from > 0"),
        ));
    }
    Ok((from, to))
}

pub(super) fn grid(fields: &[FieldSpec]) -> Result<Vec<Vec<f64>>, SweepError> {
    let axes = fields
        .iter()
        .enumerate()
        .map(|(i, f)| field_values(i, f))
        .collect::<Result<Vec<_>, _>>()?;
    let count = axes
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.len()))
        .filter(|&n| n <= MAX_POINTS)
        .ok_or_else(|| invalid("field", format!("more than {MAX_POINTS} grid points")))?;
    Ok((0..count)
        .map(|mut id| {
            let mut p = vec![0.0; axes.len()];
            for (k, a) in axes.iter().enumerate().rev() {
                p[k] = a[id % a.len()];
                id /= a.len();
            }
            p
        })
        .collect())
}

/// Largest number of points of one sweep.
pub const MAX_POINTS: usize = 10_000_000;

pub(super) fn random(
    fields: &[FieldSpec],
    points: Option<usize>,
    seed: u64,
) -> Result<Vec<Vec<f64>>, SweepError> {
    let n =
        points.ok_or_else(|| invalid("points", "missing, expected the number of random points"))?;
    if n == 0 || n > MAX_POINTS {
        return Err(invalid(
            "points",
            format!("{n}, expected 1 to {MAX_POINTS}"),
        ));
    }
    let ranges = fields
        .iter()
        .enumerate()
        .map(|(i, f)| {
            if f.values.is_some() || f.steps.is_some() {
                return Err(invalid(
                    format!("field[{i}] ('{}')", f.path),
                    "values/steps given in a random sweep, expected from and to",
                ));
            }
            range(i, f)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((0..n)
        .map(|id| {
            let mut state = seed ^ (id as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
            fields
                .iter()
                .zip(&ranges)
                .map(|(f, &(lo, hi))| {
                    let u = unit(splitmix64(&mut state));
                    match f.scale {
                        Spacing::Linear => lo + u * (hi - lo),
                        Spacing::Log => (lo.ln() + u * (hi.ln() - lo.ln())).exp(),
                    }
                })
                .collect()
        })
        .collect())
}

/// SplitMix64 (Steele, Lea & Flood 2014): a fixed, documented generator, so that a seed names
/// the same points in every version of the program.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform number in [0, 1) from 53 random bits.
fn unit(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}
