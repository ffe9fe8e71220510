//! Spatial rigid-body inertia.

use super::{skew, Force, Motion, Transform};
use crate::Error;
use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector3};
use std::ops::{Add, AddAssign};

/// The spatial inertia of a rigid body (or of several bodies rigidly joined), expressed in a
/// frame that the holder names, about that frame's origin.
///
/// Stored as mass m (kg), first moment h = m c (kg·m, c the centre of mass in the frame) and
/// rotational inertia Ī about the origin (kg·m²); as a 6×6 matrix (angular first)
/// `I = [[Ī, h̃], [h̃ᵀ, m 1]]` with `Ī = I_c + m c̃ c̃ᵀ`. Inertias expressed in the same frame
/// add.
///
/// In a TOML or JSON file an inertia is written `{ mass = m, com = [x, y, z], inertia_com =
/// [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]] }`: mass (kg), centre of mass (m) and
/// rotational inertia about the centre of mass (kg·m², axes of the frame).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "InertiaRepr", into = "InertiaRepr")]
pub struct Inertia {
    mass: f64,
    first_moment: Vector3<f64>,
    inertia_origin: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// No mass at all.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            inertia_origin: Matrix3::zeros(),
        }
    }

    /// From mass m (kg), centre of mass c (m) and rotational inertia about the centre of mass
    /// `I_c` (kg·m², frame axes), by the parallel-axis theorem `Ī = I_c + m c̃ c̃ᵀ`.
    ///
    /// No check is made here; [`validate`](Self::validate) tells whether a rigid body can have
    /// these values.
    pub fn from_com(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Self {
        let c = skew(&com);
        Self {
            mass,
            first_moment: com * mass,
            inertia_origin: inertia_com + c * c.transpose() * mass,
        }
    }

    /// A point mass m (kg) at `position` (m).
    pub fn point_mass(mass: f64, position: Vector3<f64>) -> Self {
        Self::from_com(mass, position, Matrix3::zeros())
    }

    /// Mass m, kg.
    #[inline]
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// First moment h = m c, kg·m.
    #[inline]
    pub fn first_moment(&self) -> &Vector3<f64> {
        &self.first_moment
    }

    /// Rotational inertia Ī about the frame's origin, kg·m².
    #[inline]
    pub fn inertia_origin(&self) -> &Matrix3<f64> {
        &self.inertia_origin
    }

    /// Centre of mass c = h / m (m); the origin if the mass is zero.
    pub fn com(&self) -> Vector3<f64> {
        if self.mass == 0.0 {
            Vector3::zeros()
        } else {
            self.first_moment / self.mass
        }
    }

    /// Rotational inertia about the centre of mass, `I_c = Ī + h̃ h̃ / m` (kg·m², frame axes);
    /// Ī itself if the mass is zero.
    pub fn inertia_com(&self) -> Matrix3<f64> {
        if self.mass == 0.0 {
            self.inertia_origin
        } else {
            let h = skew(&self.first_moment);
            self.inertia_origin + h * h / self.mass
        }
    }

    /// The momentum `I m` of the body moving with twist m (both in this inertia's frame):
    /// `[Ī ω + h × v; m v − h × ω]`.
    #[inline]
    pub fn apply(&self, m: &Motion) -> Force {
        Force::new(
            self.inertia_origin * m.angular + self.first_moment.cross(&m.linear),
            m.linear * self.mass - self.first_moment.cross(&m.angular),
        )
    }

    /// Kinetic energy ½ mᵀ I m (J) of the body moving with twist m (in this inertia's frame).
    #[inline]
    pub fn kinetic_energy(&self, m: &Motion) -> f64 {
        0.5 * m.dot(&self.apply(m))
    }

    /// This inertia, given in frame c, expressed in frame p, where `x_p_c` is the pose of c
    /// in p: `ᵖX_c* I ᶜX_p`. With y = R h:
    /// `h_p = y + m p`, `Ī_p = R Ī Rᵀ − ỹ p̃ − p̃ ỹ − m p̃ p̃`.
    #[inline]
    pub fn transform(&self, x_p_c: &Transform) -> Inertia {
        let r = x_p_c.rotation();
        let p = skew(x_p_c.translation());
        let y = r * self.first_moment;
        let yx = skew(&y);
        Inertia {
            mass: self.mass,
            first_moment: y + x_p_c.translation() * self.mass,
            inertia_origin: r * self.inertia_origin * r.transpose()
                - yx * p
                - p * yx
                - p * p * self.mass,
        }
    }

    /// This inertia, given in frame p, expressed in frame c, where `x_p_c` is the pose of c
    /// in p: `ᶜX_p* I ᵖX_c`.
    #[inline]
    pub fn inverse_transform(&self, x_p_c: &Transform) -> Inertia {
        self.transform(&x_p_c.inverse())
    }

    /// The 6×6 matrix `[[Ī, h̃], [h̃ᵀ, m 1]]`.
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut i = Matrix6::zeros();
        let h = skew(&self.first_moment);
        i.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&self.inertia_origin);
        i.fixed_view_mut::<3, 3>(0, 3).copy_from(&h);
        i.fixed_view_mut::<3, 3>(3, 0).copy_from(&h.transpose());
        i.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * self.mass));
        i
    }

    /// Checks that a rigid body can have this inertia: finite entries, mass > 0, and a
    /// rotational inertia about the centre of mass that is symmetric (to 1e-12 relative),
    /// positive definite, and whose principal moments satisfy the triangle inequality
    /// `I₁ ≤ I₂ + I₃` (to 1e-12 relative). `item` names the body in the error.
    pub fn validate(&self, item: &str) -> Result<(), Error> {
        check_finite_positive(item, "mass", self.mass, " kg")?;
        let entries = self
            .first_moment
            .iter()
            .chain(self.inertia_origin.iter())
            .copied();
        if let Some(bad) = entries.clone().find(|x| !x.is_finite()) {
            return Err(Error::InvalidValue {
                item: item.to_string(),
                quantity: "inertia entry".into(),
                value: bad,
                unit: "",
                expected: "finite",
            });
        }
        validate_rotational_inertia(item, &self.inertia_com())
    }
}

/// Checks that `i` (kg·m²) is the rotational inertia about the centre of mass of some rigid
/// body: symmetric, positive definite, principal moments obeying the triangle inequality (all
/// to 1e-12 relative to its largest entry).
pub(crate) fn validate_rotational_inertia(item: &str, i: &Matrix3<f64>) -> Result<(), Error> {
    let scale = i.amax();
    let sym = (i + i.transpose()) * 0.5;
    let moments = if sym.iter().all(|x| x.is_finite()) {
        let mut e: [f64; 3] = SymmetricEigen::new(sym).eigenvalues.into();
        e.sort_by(f64::total_cmp);
        e
    } else {
        [f64::NAN; 3]
    };
    let fail = |reason| {
        Err(Error::InertiaNotPhysical {
            item: item.to_string(),
            reason,
            moments,
        })
    };
    if !moments.iter().all(|x| x.is_finite()) {
        return fail("has entries that are not finite");
    }
    if (i - i.transpose()).amax() > 1e-12 * scale {
        return fail("is not symmetric");
    }
    if moments[0] <= 0.0 {
        return fail("is not positive definite");
    }
    if moments[2] > (moments[0] + moments[1]) * (1.0 + 1e-12) {
        return fail("violates the triangle inequality");
    }
    Ok(())
}

/// `Ok` if `value` is finite and > 0; otherwise an [`Error::InvalidValue`].
pub(crate) fn check_finite_positive(
    item: &str,
    quantity: &str,
    value: f64,
    unit: &'static str,
) -> Result<(), Error> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidValue {
            item: item.to_string(),
            quantity: quantity.to_string(),
            value,
            unit,
            expected: "finite and > 0",
        })
    }
}

impl Add for Inertia {
    type Output = Inertia;
    #[inline]
    fn add(mut self, o: Inertia) -> Inertia {
        self += o;
        self
    }
}

impl AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.inertia_origin += o.inertia_origin;
    }
}

/// File form of an [`Inertia`].
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct InertiaRepr {
    mass: f64,
    #[serde(default)]
    com: [f64; 3],
    inertia_com: [[f64; 3]; 3],
}

impl TryFrom<InertiaRepr> for Inertia {
    type Error = String;
    fn try_from(r: InertiaRepr) -> Result<Self, String> {
        let values = std::iter::once(r.mass)
            .chain(r.com)
            .chain(r.inertia_com.iter().flatten().copied());
        if let Some(bad) = values.into_iter().find(|x| !x.is_finite()) {
            return Err(format!("inertia entry {bad}, expected finite numbers"));
        }
        Ok(Inertia::from_com(
            r.mass,
            Vector3::from(r.com),
            Matrix3::from_fn(|i, j| r.inertia_com[i][j]),
        ))
    }
}

impl From<Inertia> for InertiaRepr {
    fn from(i: Inertia) -> Self {
        let c = i.com();
        let ic = i.inertia_com();
        InertiaRepr {
            mass: i.mass,
            com: [c.x, c.y, c.z],
            inertia_com: [
                [ic[(0, 0)], ic[(0, 1)], ic[(0, 2)]],
                [ic[(1, 0)], ic[(1, 1)], ic[(1, 2)]],
                [ic[(2, 0)], ic[(2, 1)], ic[(2, 2)]],
            ],
        }
    }
}
