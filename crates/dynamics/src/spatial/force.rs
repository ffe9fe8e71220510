//! Force six-vectors [n; f].

use nalgebra::{Vector3, Vector6};

/// A force vector (wrench, or momentum) `[n; f]`, angular first, expressed in some frame that
/// the holder names: f the force (N) and n the moment (N·m) about that frame's origin. For
/// momenta the units are kg·m²/s and kg·m/s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Angular part n (moment about the frame's origin).
    pub angular: Vector3<f64>,
    /// Linear part f.
    pub linear: Vector3<f64>,
}

impl Force {
    /// The force `[angular; linear]`.
    pub fn new(angular: Vector3<f64>, linear: Vector3<f64>) -> Self {
        Self { angular, linear }
    }

    /// The zero force.
    pub fn zero() -> Self {
        Self::default()
    }

    /// From a column `[n; f]`.
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self::new(v.fixed_rows::<3>(0).into(), v.fixed_rows::<3>(3).into())
    }

    /// As a column `[n; f]`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.angular.x,
            self.angular.y,
            self.angular.z,
            self.linear.x,
            self.linear.y,
            self.linear.z,
        )
    }

    /// True if every component is finite.
    pub fn is_finite(&self) -> bool {
        self.angular
            .iter()
            .chain(self.linear.iter())
            .all(|x| x.is_finite())
    }
}

six_vector_ops!(Force);
