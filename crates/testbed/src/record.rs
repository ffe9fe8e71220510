//! A measured record of the testbed: uniformly sampled time t (s), motor command q_m (rad) and
//! link angle q (rad), validated once on construction.
//!
//! Validation refuses, with the row and value: columns of unequal length, values that are not
//! finite, time that does not increase strictly, and steps that differ from the mean step
//! h = (t_last − t_0)/(n − 1) by more than [`TIME_STEP_TOLERANCE`] · h (the DFT over whole periods
//! assumes uniform sampling).

use crate::error::{Result, TestbedError};

/// Largest relative deviation of a time step from the mean step that a record may have.
pub const TIME_STEP_TOLERANCE: f64 = 1e-3;

/// Uniformly sampled testbed data: `t` (s), `q_m` (rad, the command in force over
/// [t_k, t_k + h)), `q` (rad, the link angle measured at t_k).
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    t: Vec<f64>,
    q_m: Vec<f64>,
    q: Vec<f64>,
    step: f64,
}

impl Record {
    /// Validates and stores the three columns (see the module docs for what is refused).
    pub fn new(t: Vec<f64>, q_m: Vec<f64>, q: Vec<f64>) -> Result<Self> {
        for (column, values) in [("q_m", &q_m), ("q", &q)] {
            if values.len() != t.len() {
                return Err(TestbedError::LengthMismatch {
                    column,
                    found: values.len(),
                    expected: t.len(),
                });
            }
        }
        for (column, values) in [("t", &t), ("q_m", &q_m), ("q", &q)] {
            if let Some((row, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(TestbedError::NotFinite { column, row, value });
            }
        }
        if t.len() < 2 {
            return Err(TestbedError::TooFewSamples {
                item: "rows in the record".to_owned(),
                found: t.len(),
                needed: 2,
            });
        }
        let n = t.len();
        let step = (t[n - 1] - t[0]) / (n - 1) as f64;
        if let Some((row, pair)) = t.windows(2).enumerate().find(|(_, p)| p[1] <= p[0]) {
            return Err(TestbedError::BadTimeStep {
                row: row + 1,
                step: pair[1] - pair[0],
                expected: "> 0 (strictly increasing time)".to_owned(),
            });
        }
        for (row, pair) in t.windows(2).enumerate() {
            let dt = pair[1] - pair[0];
            if (dt - step).abs() > TIME_STEP_TOLERANCE * step {
                return Err(TestbedError::BadTimeStep {
                    row: row + 1,
                    step: dt,
                    expected: format!(
                        "{step} s ± {} s (uniform sampling)",
                        TIME_STEP_TOLERANCE * step
                    ),
                });
            }
        }
        Ok(Self { t, q_m, q, step })
    }

    /// Sample times (s).
    pub fn t(&self) -> &[f64] {
        &self.t
    }

    /// Motor command q_m (rad), held over each sample interval.
    pub fn q_m(&self) -> &[f64] {
        &self.q_m
    }

    /// Measured link angle q (rad).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Always false: a valid record has at least two samples.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Mean sample period h (s).
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The samples in one excitation period of `period` s: a whole number ≥ 4 of steps (to
    /// 1e-6 relative), or [`TestbedError::PeriodSamples`].
    pub fn samples_per_period(&self, period: f64) -> Result<usize> {
        let n = period / self.step;
        if n.is_finite() && (n - n.round()).abs() < 1e-6 * n && n.round() >= 4.0 {
            Ok(n.round() as usize)
        } else {
            Err(TestbedError::PeriodSamples {
                period,
                samples: n,
                step: self.step,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(n: usize) -> Vec<f64> {
        (0..n).map(|k| k as f64 * 0.05).collect()
    }

    #[test]
    fn valid_record_reports_its_step() {
        let r = Record::new(ramp(5), vec![0.0; 5], vec![0.0; 5]).unwrap();
        assert!((r.step() - 0.05).abs() < 1e-15);
        assert_eq!(r.len(), 5);
    }

    #[test]
    fn nan_is_refused_with_column_and_row() {
        let mut q = vec![0.0; 5];
        q[3] = f64::NAN;
        let e = Record::new(ramp(5), vec![0.0; 5], q).unwrap_err();
        assert!(
            matches!(e, TestbedError::NotFinite { column: "q", row: 3, value } if value.is_nan())
        );
        assert!(e.to_string().contains("column 'q', row 3"), "{e}");
    }

    #[test]
    fn time_must_increase_uniformly() {
        let mut t = ramp(6);
        t.swap(2, 3);
        let e = Record::new(t, vec![0.0; 6], vec![0.0; 6])
            .unwrap_err()
            .to_string();
        assert!(e.contains("strictly increasing"), "{e}");
        let mut t = ramp(6);
        t[3] += 0.01;
        let e = Record::new(t, vec![0.0; 6], vec![0.0; 6])
            .unwrap_err()
            .to_string();
        assert!(e.contains("uniform sampling") && e.contains("row 3"), "{e}");
    }

    #[test]
    fn short_or_ragged_records_are_refused() {
        let e = Record::new(vec![0.0], vec![0.0], vec![0.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("at least 2"), "{e}");
        let e = Record::new(ramp(3), vec![0.0; 2], vec![0.0; 3])
            .unwrap_err()
            .to_string();
        assert!(e.contains("'q_m' has 2 rows, expected 3"), "{e}");
    }
}
