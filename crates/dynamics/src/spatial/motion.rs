//! Motion six-vectors [ω; v] and the motion cross product.

use super::{skew, Force};
use nalgebra::{Matrix6, Vector3, Vector6};

/// A motion vector (twist, spatial velocity or spatial acceleration) `[ω; v]`, angular first,
/// expressed in some frame that the holder names: ω (rad/s) and v, the velocity (m/s) of the
/// point at that frame's origin. For accelerations the units are rad/s² and m/s².
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Angular part ω.
    pub angular: Vector3<f64>,
    /// Linear part v (of the frame's origin).
    pub linear: Vector3<f64>,
}

impl Motion {
    /// The motion `[angular; linear]`.
    pub fn new(angular: Vector3<f64>, linear: Vector3<f64>) -> Self {
        Self { angular, linear }
    }

    /// The zero motion.
    pub fn zero() -> Self {
        Self::default()
    }

    /// From a column `[ω; v]`.
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self::new(v.fixed_rows::<3>(0).into(), v.fixed_rows::<3>(3).into())
    }

    /// From a slice `[ω_x, ω_y, ω_z, v_x, v_y, v_z]` (at least six entries; the rest ignored).
    ///
    /// Returns `None` if the slice is shorter than six.
    pub fn from_slice(s: &[f64]) -> Option<Self> {
        (s.len() >= 6).then(|| {
            Self::new(
                Vector3::new(s[0], s[1], s[2]),
                Vector3::new(s[3], s[4], s[5]),
            )
        })
    }

    /// As a column `[ω; v]`.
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

    /// The motion cross product `self × m` (Featherstone's `crm(self) m`):
    /// `[ω × ω_m; ω × v_m + v × ω_m]`.
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion::new(
            self.angular.cross(&m.angular),
            self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        )
    }

    /// The force cross product `self ×* f` (Featherstone's `crf(self) f`):
    /// `[ω × n + v × f; ω × f]`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force::new(
            self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
            self.angular.cross(&f.linear),
        )
    }

    /// The power pairing ⟨f, self⟩ = n·ω + f·v (W when the motion is a twist).
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.angular.dot(&f.angular) + self.linear.dot(&f.linear)
    }

    /// True if every component is finite.
    pub fn is_finite(&self) -> bool {
        self.angular
            .iter()
            .chain(self.linear.iter())
            .all(|x| x.is_finite())
    }
}

/// The 6×6 matrix of `v ×`, acting on motions: `[[ω̃, 0], [ṽ, ω̃]]`.
pub fn crm(v: &Motion) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    let w = skew(&v.angular);
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&v.linear));
    m
}

/// The 6×6 matrix of `v ×*`, acting on forces: `[[ω̃, ṽ], [0, ω̃]] = −crm(v)ᵀ`.
pub fn crf(v: &Motion) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    let w = skew(&v.angular);
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&v.linear));
    m
}

six_vector_ops!(Motion);
