//! The error type of the testbed crate: invalid input, named with its value and what was
//! expected. Numerical outcomes (a fit that stopped at its iteration limit, a zero constraint that
//! became active) are not errors: they are statuses on the result.

/// Invalid input to a testbed computation.
///
/// Every message names the item, the value found and what was expected, so that a user reading it
/// can fix the data or the scenario without reading the code.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TestbedError {
    /// A scalar parameter is outside its valid range (or not finite).
    #[error("{item} = {value}, expected {expected}")]
    InvalidParameter {
        /// The parameter, with its unit where it has one (e.g. "natural frequency ω_n (rad/s)").
        item: String,
        /// The value given.
        value: f64,
        /// The valid range, in words (e.g. "> 0 and finite").
        expected: String,
    },
    /// An excitation period that is not a whole number (≥ 4) of the record's samples.
    #[error("period {period} s is {samples} samples of {step} s, expected a whole number ≥ 4")]
    PeriodSamples {
        /// The period given (s).
        period: f64,
        /// Period / sample step.
        samples: f64,
        /// The record's sample step (s).
        step: f64,
    },
    /// A data column holds a value that is not finite.
    #[error("column '{column}', row {row}: value {value} is not finite, expected a number")]
    NotFinite {
        /// The column name (e.g. "q_m").
        column: &'static str,
        /// Zero-based data row (header excluded).
        row: usize,
        /// The offending value.
        value: f64,
    },
    /// The columns of a record have different lengths.
    #[error("column '{column}' has {found} rows, expected {expected} (the length of column 't')")]
    LengthMismatch {
        /// The column name.
        column: &'static str,
        /// Its length.
        found: usize,
        /// The length of the time column.
        expected: usize,
    },
    /// Time does not increase strictly, or its steps are not uniform.
    #[error("time column 't', row {row}: step {step} s, expected {expected}")]
    BadTimeStep {
        /// Zero-based row of the sample that ends the offending step.
        row: usize,
        /// The step found (s).
        step: f64,
        /// What was expected, in words (e.g. "0.05 s ± 1e-6 s (uniform sampling)").
        expected: String,
    },
    /// Too little data for the requested computation.
    #[error("{item}: {found}, expected at least {needed}")]
    TooFewSamples {
        /// What is short (e.g. "whole periods of the excitation after discarding 1").
        item: String,
        /// How many were found.
        found: usize,
        /// How many are needed.
        needed: usize,
    },
    /// A signal that must vary is constant (up to rounding).
    #[error(
        "column '{column}' is constant (peak-to-peak {peak_to_peak:e}), expected an excitation"
    )]
    NoExcitation {
        /// The column name.
        column: &'static str,
        /// Its peak-to-peak value.
        peak_to_peak: f64,
    },
    /// The motion profile could not be built.
    #[error("motion profile: {0}")]
    Profile(#[from] flextraj_profile::ProfileError),
    /// A size computed from input is above its limit ([`crate::limits`]).
    #[error(
        "{input} gives {} {what}, more than the limit of {limit} \
         (flextraj_testbed::limits::{constant})",
        crate::limits::num(*needed)
    )]
    TooLarge {
        /// The input that caused it, with its value.
        input: String,
        /// What was counted ("move samples").
        what: &'static str,
        /// The size it would have needed.
        needed: f64,
        /// The limit.
        limit: u64,
        /// The name of the limit's constant.
        constant: &'static str,
    },
    /// The input is not periodic over the record, so its spectrum has no exact lines.
    #[error("column 'q_m' is not periodic over {duration} s of data, expected a periodic excitation repeated at least twice (a multisine)")]
    NotPeriodic {
        /// The record's duration (s).
        duration: f64,
    },
}

/// Result alias of the testbed crate.
pub type Result<T> = std::result::Result<T, TestbedError>;

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(item: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(TestbedError::InvalidParameter {
            item: item.to_owned(),
            value,
            expected: "> 0 and finite".to_owned(),
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(item: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(TestbedError::InvalidParameter {
            item: item.to_owned(),
            value,
            expected: "≥ 0 and finite".to_owned(),
        })
    }
}
