//! The limits η = [v, a, j, s] and which of them a profile reaches.

use serde::{Deserialize, Serialize};

use crate::ProfileError;

/// Bounds η on the magnitudes of the first four derivatives of the time law λ(t).
///
/// With λ in units of the distance D (for the paper's path parameter, λ ∈ [0, 1] is
/// dimensionless): `v` bounds |λ̇| in units/s, `a` bounds |λ̈| in units/s², `j` bounds |λ⃛| in
/// units/s³ and `s` bounds |λ⁗| in units/s⁴. All four must be finite and > 0
/// ([`Limits::validate`]); every constructor of [`crate::Profile`] checks them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Velocity bound, units/s.
    pub v: f64,
    /// Acceleration bound, units/s².
    pub a: f64,
    /// Jerk bound, units/s³.
    pub j: f64,
    /// Snap bound, units/s⁴.
    pub s: f64,
}

impl Limits {
    /// Limits from η = [v, a, j, s], validated.
    pub fn new(v: f64, a: f64, j: f64, s: f64) -> Result<Limits, ProfileError> {
        let limits = Limits { v, a, j, s };
        limits.validate()?;
        Ok(limits)
    }

    /// η as the array [v, a, j, s].
    pub fn to_array(self) -> [f64; 4] {
        [self.v, self.a, self.j, self.s]
    }

    /// Checks that every limit is finite and > 0; the error names the first one that is not.
    pub fn validate(&self) -> Result<(), ProfileError> {
        check_limit("v", "velocity |λ̇|", self.v)?;
        check_limit("a", "acceleration |λ̈|", self.a)?;
        check_limit("j", "jerk |λ⃛|", self.j)?;
        check_limit("s", "snap |λ⁗|", self.s)
    }
}

impl From<[f64; 4]> for Limits {
    /// Unvalidated limits from η = [v, a, j, s]; the profile constructors validate them.
    fn from(eta: [f64; 4]) -> Limits {
        Limits {
            v: eta[0],
            a: eta[1],
            j: eta[2],
            s: eta[3],
        }
    }
}

/// One limit: finite and > 0, or an error naming it.
pub(crate) fn check_limit(
    name: &'static str,
    quantity: &'static str,
    value: f64,
) -> Result<(), ProfileError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ProfileError::InvalidLimit {
            name,
            quantity,
            value,
        })
    }
}

/// A distance: finite and nonzero, or an error.
pub(crate) fn check_distance(value: f64) -> Result<(), ProfileError> {
    if value.is_finite() && value != 0.0 {
        Ok(())
    } else {
        Err(ProfileError::InvalidDistance { value })
    }
}

/// Which of the limits v, a, j a profile reaches (holds for a positive time or touches).
///
/// The snap of a bounded-snap profile is always ±s or 0, so s is not listed. For the lower
/// orders ([`crate::Profile::trapezoid`], [`crate::Profile::s_curve`]) the highest bounded
/// derivative is likewise always at its limit and is reported as reached; derivatives above the
/// order are reported as not reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Reached {
    /// |λ̇| reaches v.
    pub v: bool,
    /// |λ̈| reaches a.
    pub a: bool,
    /// |λ⃛| reaches j.
    pub j: bool,
}
