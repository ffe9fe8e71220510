//! Errors: invalid input, named with its value and what was expected.

/// Why a profile could not be built.
///
/// Every variant names the offending item, its value and what was expected, so that the
/// message alone tells the user what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// A limit of η is zero, negative, infinite or NaN.
    #[error("limit {name} ({quantity}) = {value}, expected a finite value > 0")]
    InvalidLimit {
        /// Short name of the limit: `v`, `a`, `j` or `s`.
        name: &'static str,
        /// What the limit bounds, e.g. `"velocity |λ̇|"`.
        quantity: &'static str,
        /// The value given.
        value: f64,
    },
    /// The distance is zero, infinite or NaN.
    #[error("distance D = {value}, expected a finite nonzero value")]
    InvalidDistance {
        /// The value given.
        value: f64,
    },
    /// The limits and the distance are so far apart that T_f or a phase overflows f64.
    #[error(
        "distance D = {distance} under limits [{v}, {a}, {j}, {s}] gives T_f = {duration} s, \
         expected a finite duration: D and η are outside the range of f64 arithmetic"
    )]
    OutOfRange {
        /// The distance asked for.
        distance: f64,
        /// The velocity limit v.
        v: f64,
        /// The acceleration limit a.
        a: f64,
        /// The jerk limit j.
        j: f64,
        /// The snap limit s.
        s: f64,
        /// The duration computed.
        duration: f64,
    },
    /// The minimum-time profile has no finite structure for this distance: the velocity limit
    /// is active, and the time-optimal snap then switches infinitely often (see
    /// [`crate::optimal`]).
    #[error(
        "minimum-time profile for |D| = {distance} has no finite structure: the velocity \
         limit v = {v} is active for |D| > {max_distance} (it is then entered through \
         infinitely many snap switches); expected |D| <= {max_distance}, or use the recursive profile"
    )]
    OptimalNotFinite {
        /// The distance asked for, |D|.
        distance: f64,
        /// The velocity limit v.
        v: f64,
        /// The largest |D| for which the minimum-time profile is finite,
        /// [`crate::optimal_max_distance`].
        max_distance: f64,
    },
    /// A free-form time law was asked for from limits η: it is built from its snaps or from a
    /// record instead.
    #[error(
        "profile kind 'free' has no construction from limits η: it is built from its snaps \
         (Profile::from_snaps, the optimiser) or read from a time-law record; expected kind \
         'recursive' or 'optimal' with η"
    )]
    FreeFromLimits,
    /// A free-form law or a time-law record is malformed.
    #[error("time law: {item} = {value}, expected {expected}")]
    TimeLaw {
        /// What is wrong, e.g. `"piece 3 start λ̇"`.
        item: String,
        /// The offending value.
        value: f64,
        /// What was expected.
        expected: String,
    },
}
