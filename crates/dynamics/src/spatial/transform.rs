//! Poses of frames and their Plücker transforms.

use super::{skew, Force, Motion};
use crate::Error;
use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3};
use std::ops::Mul;

/// The pose of a frame c in a frame p: rotation `R_pc` (c's axes as columns in p coordinates)
/// and translation `p_pc` (c's origin in p coordinates, m).
///
/// It acts on six-vectors as the Plücker transform from c coordinates to p coordinates
/// ([`apply_motion`](Self::apply_motion), [`apply_force`](Self::apply_force)) and, inverted,
/// from p to c ([`inverse_apply_motion`](Self::inverse_apply_motion),
/// [`inverse_apply_force`](Self::inverse_apply_force)). Poses compose as frames do:
/// `x_a_b * x_b_c = x_a_c`.
///
/// In a TOML or JSON file a transform is written `{ xyz = [x, y, z], rotation = [[r11, r12,
/// r13], [r21, r22, r23], [r31, r32, r33]] }` (rows of `R_pc`), or with `rpy = [roll, pitch,
/// yaw]` (rad, URDF convention `R = R_z(yaw) R_y(pitch) R_x(roll)`) instead of `rotation`; a
/// missing rotation means the identity. A rotation matrix read from a file must be orthonormal
/// to 1e-9.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "TransformRepr", into = "TransformRepr")]
pub struct Transform {
    rotation: Matrix3<f64>,
    translation: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity pose (c coincides with p).
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// The pose with rotation `R_pc` and translation `p_pc` (m).
    pub fn new(rotation: Rotation3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation: rotation.into_inner(),
            translation,
        }
    }

    /// A pure translation by `p_pc` (m).
    pub fn from_translation(translation: Vector3<f64>) -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation,
        }
    }

    /// From a URDF `<origin xyz rpy>`: `R_pc = R_z(yaw) R_y(pitch) R_x(roll)`, angles in rad.
    pub fn from_xyz_rpy(xyz: Vector3<f64>, rpy: Vector3<f64>) -> Self {
        Self {
            rotation: Rotation3::from_euler_angles(rpy.x, rpy.y, rpy.z).into_inner(),
            translation: xyz,
        }
    }

    /// The rotation by `angle` (rad) about the unit `axis` through the origin (Rodrigues):
    /// `R = cos θ 1 + sin θ ã + (1 − cos θ) a aᵀ`. The axis must be a unit vector.
    #[inline]
    pub fn from_axis_angle(axis: &Vector3<f64>, angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        Self {
            rotation: rodrigues(axis, s, c),
            translation: Vector3::zeros(),
        }
    }

    /// From a rotation matrix that is checked to be orthonormal with determinant +1 within
    /// `1e-9` (Frobenius norm of `RᵀR − 1`); `item` names the transform in the error.
    pub fn from_matrix(
        rotation: Matrix3<f64>,
        translation: Vector3<f64>,
        item: &str,
    ) -> Result<Self, Error> {
        if let Some(&bad) = translation.iter().find(|x| !x.is_finite()) {
            return Err(Error::InvalidValue {
                item: item.to_string(),
                quantity: "translation component".into(),
                value: bad,
                unit: " m",
                expected: "finite",
            });
        }
        let error = (rotation.transpose() * rotation - Matrix3::identity())
            .norm()
            .max((rotation.determinant() - 1.0).abs());
        if error.is_nan() || error > 1e-9 {
            return Err(Error::NotARotation {
                item: item.to_string(),
                error,
            });
        }
        Ok(Self {
            rotation,
            translation,
        })
    }

    /// The rotation `R_pc`.
    #[inline]
    pub fn rotation(&self) -> &Matrix3<f64> {
        &self.rotation
    }

    /// The translation `p_pc` (c's origin in p, m).
    #[inline]
    pub fn translation(&self) -> &Vector3<f64> {
        &self.translation
    }

    /// `x_a_b.compose(x_b_c) = x_a_c` (the same as `x_a_b * x_b_c`).
    #[inline]
    pub fn compose(&self, x_b_c: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * x_b_c.rotation,
            translation: self.translation + self.rotation * x_b_c.translation,
        }
    }

    /// The pose of p in c.
    #[inline]
    pub fn inverse(&self) -> Transform {
        let rt = self.rotation.transpose();
        Transform {
            translation: -(rt * self.translation),
            rotation: rt,
        }
    }

    /// A point given in c coordinates, in p coordinates: `R x + p` (m).
    #[inline]
    pub fn apply_point(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * x + self.translation
    }

    /// A point given in p coordinates, in c coordinates: `Rᵀ (x − p)` (m).
    #[inline]
    pub fn inverse_apply_point(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.tr_mul(&(x - self.translation))
    }

    /// A motion given in c coordinates, in p coordinates: `[R ω; R v + p × R ω]`.
    #[inline]
    pub fn apply_motion(&self, m: &Motion) -> Motion {
        let w = self.rotation * m.angular;
        Motion::new(w, self.rotation * m.linear + self.translation.cross(&w))
    }

    /// A motion given in p coordinates, in c coordinates: `[Rᵀ ω; Rᵀ (v − p × ω)]`.
    #[inline]
    pub fn inverse_apply_motion(&self, m: &Motion) -> Motion {
        Motion::new(
            self.rotation.tr_mul(&m.angular),
            self.rotation
                .tr_mul(&(m.linear - self.translation.cross(&m.angular))),
        )
    }

    /// A force given in c coordinates, in p coordinates: `[R n + p × R f; R f]`.
    #[inline]
    pub fn apply_force(&self, f: &Force) -> Force {
        let lin = self.rotation * f.linear;
        Force::new(
            self.rotation * f.angular + self.translation.cross(&lin),
            lin,
        )
    }

    /// A force given in p coordinates, in c coordinates: `[Rᵀ (n − p × f); Rᵀ f]`.
    #[inline]
    pub fn inverse_apply_force(&self, f: &Force) -> Force {
        Force::new(
            self.rotation
                .tr_mul(&(f.angular - self.translation.cross(&f.linear))),
            self.rotation.tr_mul(&f.linear),
        )
    }

    /// The 6×6 matrix `ᵖX_c = [[R, 0], [p̃ R, R]]` acting on motions (c → p).
    pub fn motion_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(skew(&self.translation) * self.rotation));
        x
    }

    /// The 6×6 matrix `ᵖX_c* = [[R, p̃ R], [0, R]]` acting on forces (c → p); it equals
    /// `(ᶜX_p)ᵀ`, the inverse transpose of [`motion_matrix`](Self::motion_matrix).
    pub fn force_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(skew(&self.translation) * self.rotation));
        x
    }

    /// This pose followed by a rotation by `angle` about the unit `axis` of c (rad): the pose
    /// of a revolute joint's child frame, `self * Transform::from_axis_angle(axis, angle)`,
    /// computed with one sine/cosine and no intermediate transform.
    #[inline]
    pub fn then_rotate(&self, axis: &Vector3<f64>, angle: f64) -> Transform {
        let (s, c) = angle.sin_cos();
        Transform {
            rotation: self.rotation * rodrigues(axis, s, c),
            translation: self.translation,
        }
    }
}

/// Rodrigues' formula from the sine and cosine of the angle about the unit `a`.
#[inline]
fn rodrigues(a: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let k = 1.0 - c;
    let (x, y, z) = (a.x, a.y, a.z);
    Matrix3::new(
        c + k * x * x,
        k * x * y - s * z,
        k * x * z + s * y,
        k * x * y + s * z,
        c + k * y * y,
        k * y * z - s * x,
        k * x * z - s * y,
        k * y * z + s * x,
        c + k * z * z,
    )
}

impl Mul for Transform {
    type Output = Transform;
    /// `x_a_b * x_b_c = x_a_c`.
    #[inline]
    fn mul(self, o: Transform) -> Transform {
        self.compose(&o)
    }
}

impl Mul<&Transform> for &Transform {
    type Output = Transform;
    /// `x_a_b * x_b_c = x_a_c`.
    #[inline]
    fn mul(self, o: &Transform) -> Transform {
        self.compose(o)
    }
}

/// File form of a [`Transform`].
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct TransformRepr {
    #[serde(default)]
    xyz: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rpy: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rotation: Option<[[f64; 3]; 3]>,
}

impl TryFrom<TransformRepr> for Transform {
    type Error = String;
    fn try_from(r: TransformRepr) -> Result<Self, String> {
        let xyz = Vector3::from(r.xyz);
        match (r.rpy, r.rotation) {
            (Some(_), Some(_)) => Err("give either `rpy` or `rotation`, not both".into()),
            (Some(rpy), None) => {
                if rpy.iter().all(|x| x.is_finite()) {
                    Transform::from_matrix(
                        Transform::from_xyz_rpy(xyz, Vector3::from(rpy)).rotation,
                        xyz,
                        "transform",
                    )
                    .map_err(|e| e.to_string())
                } else {
                    Err(format!("rpy = {rpy:?} rad, expected finite angles"))
                }
            }
            (None, Some(rows)) => {
                let m = Matrix3::from_fn(|i, j| rows[i][j]);
                if m.iter().all(|x| x.is_finite()) {
                    Transform::from_matrix(m, xyz, "transform").map_err(|e| e.to_string())
                } else {
                    Err(format!("rotation = {rows:?}, expected finite entries"))
                }
            }
            (None, None) => Transform::from_matrix(Matrix3::identity(), xyz, "transform")
                .map_err(|e| e.to_string()),
        }
    }
}

impl From<Transform> for TransformRepr {
    fn from(t: Transform) -> Self {
        let r = &t.rotation;
        TransformRepr {
            xyz: [t.translation.x, t.translation.y, t.translation.z],
            rpy: None,
            rotation: Some([
                [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
                [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
                [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
            ]),
        }
    }
}
