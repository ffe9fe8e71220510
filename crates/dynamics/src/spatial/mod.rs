//! Spatial (6-D) vector algebra after Featherstone, *Rigid Body Dynamics Algorithms* (2008), ch. 2.
//!
//! # Conventions
//!
//! - Six-vectors are **angular first**. A motion (twist, spatial velocity or acceleration) is
//!   `m = [ω; v]` with ω in rad/s and v the velocity of the point at the frame's origin in m/s;
//!   a force (wrench) is `f = [n; f]` with f in N and n the moment about the frame's origin in
//!   N·m. [`Motion`] and [`Force`] are distinct types; their pairing ⟨f, m⟩ = n·ω + f·v is a
//!   power in W.
//! - A [`Transform`] holds the **pose of a frame c in a frame p**: the rotation `R_pc` (columns:
//!   c's axes in p) and the translation `p_pc` (c's origin in p, m). It acts as the Plücker
//!   transform from c coordinates to p coordinates:
//!
//!   ```text
//!   motion:  ᵖX_c  = [ R      0 ]      force:  ᵖX_c* = [ R   p̃ R ]
//!                    [ p̃ R    R ]                      [ 0     R  ]
//!   ```
//!
//!   with p̃ the cross-product matrix of `p_pc`. Composition follows the frames:
//!   `pose_a_b * pose_b_c = pose_a_c`. Variable names carry frames: `x_a_b` is the pose of b
//!   in a, mapping b coordinates to a coordinates.
//! - An [`Inertia`] is stored as mass m (kg), first moment h = m c (kg·m, c the centre of mass)
//!   and rotational inertia Ī about the frame's origin (kg·m²):
//!
//!   ```text
//!   I = [ Ī     h̃  ]      Ī = I_c + m c̃ c̃ᵀ   (parallel-axis theorem)
//!       [ h̃ᵀ  m 1  ]
//!   ```
//!
//!   so that the momentum of a body moving with twist m is `I m` and its kinetic energy
//!   ½ mᵀ I m.
//! - Cross products: `crm(v) m = v × m` on motions and `crf(v) f = v ×* f` on forces, with
//!   `crf(v) = −crm(v)ᵀ`.

/// The vector-space operations of a six-vector type with `angular` and `linear` parts (the
/// same for [`Motion`] and [`Force`], which stay distinct types).
macro_rules! six_vector_ops {
    ($t:ident) => {
        impl std::ops::Add for $t {
            type Output = $t;
            #[inline]
            fn add(self, o: $t) -> $t {
                $t::new(self.angular + o.angular, self.linear + o.linear)
            }
        }

        impl std::ops::Sub for $t {
            type Output = $t;
            #[inline]
            fn sub(self, o: $t) -> $t {
                $t::new(self.angular - o.angular, self.linear - o.linear)
            }
        }

        impl std::ops::Neg for $t {
            type Output = $t;
            #[inline]
            fn neg(self) -> $t {
                $t::new(-self.angular, -self.linear)
            }
        }

        impl std::ops::Mul<f64> for $t {
            type Output = $t;
            #[inline]
            fn mul(self, s: f64) -> $t {
                $t::new(self.angular * s, self.linear * s)
            }
        }

        impl std::ops::AddAssign for $t {
            #[inline]
            fn add_assign(&mut self, o: $t) {
                self.angular += o.angular;
                self.linear += o.linear;
            }
        }

        impl std::ops::SubAssign for $t {
            #[inline]
            fn sub_assign(&mut self, o: $t) {
                self.angular -= o.angular;
                self.linear -= o.linear;
            }
        }
    };
}

mod force;
pub(crate) mod inertia;
mod motion;
mod transform;

pub use force::Force;
pub use inertia::Inertia;
pub use motion::{crf, crm, Motion};
pub use transform::Transform;

use nalgebra::{Matrix3, Vector3};

/// The cross-product matrix `ã` of a 3-vector: `ã b = a × b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}
