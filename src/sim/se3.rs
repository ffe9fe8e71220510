//! The base pose on SE(3) and its integration from the base body twist.
//!
//! The pose of the base frame B in the inertial frame I is g = (R_IB, p_IB): attitude R_IB (a
//! unit quaternion, B's axes in I) and the position p_IB of B's origin (the base COM), m. The
//! inertial frame is B at t = 0. With the body twist V_B = [ω_B; v_B] (B components, v_B the
//! velocity of the base COM), the kinematics are
//!
//! ```text
//! ġ = g V̂_B,   i.e.   Ṙ_IB = R_IB ω̃_B,   ṗ_IB = R_IB v_B.
//! ```
//!
//! # Exponential map
//!
//! For ξ = [φ; ρ] (rad, m) in B components, exp(ξ̂) = (exp(φ̃), J(φ) ρ) with the left Jacobian
//! of SO(3)
//!
//! ```text
//! J(φ) ρ = ρ + (1 − cos θ)/θ² φ × ρ + (θ − sin θ)/θ³ φ × (φ × ρ),   θ = |φ|,
//! ```
//!
//! evaluated by its Taylor series below θ = 1e-3.
//!
//! # Integrator (commutator-free Lie-group RK4)
//!
//! Over a step of length h whose four classical RK4 stages give the twists ξ₁ … ξ₄ (at t,
//! t + h/2, t + h/2, t + h), the pose advances as (Celledoni, Marthinsen & Owren 2003, CF4, for
//! right-trivialised motion)
//!
//! ```text
//! g(t + h) = g(t) · exp(h(¼ξ₁ + ⅙ξ₂ + ⅙ξ₃ − 1⁄12 ξ₄)) · exp(h(−1⁄12 ξ₁ + ⅙ξ₂ + ⅙ξ₃ + ¼ξ₄)),
//! ```
//!
//! fourth order like the RK4 that produces the stages, with R_IB orthonormal by construction
//! (the quaternion is renormalised after each product against round-off).

use nalgebra::{Quaternion, UnitQuaternion, Vector3, Vector6};

/// Pose of the base frame B in the inertial frame I (= B at t = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BasePose {
    /// Attitude R_IB: B's axes in I.
    pub attitude: UnitQuaternion<f64>,
    /// Position of B's origin (the base COM) in I, m.
    pub position: Vector3<f64>,
}

impl Default for BasePose {
    fn default() -> Self {
        Self::identity()
    }
}

impl BasePose {
    /// B coincides with I.
    pub fn identity() -> Self {
        Self {
            attitude: UnitQuaternion::identity(),
            position: Vector3::zeros(),
        }
    }

    /// g ← g · exp(ξ̂) for a body-frame increment ξ = [φ; ρ] (rad, m, B components).
    pub fn compose_exp(&mut self, xi: &Vector6<f64>) {
        let phi = xi.fixed_rows::<3>(0).into_owned();
        let rho = xi.fixed_rows::<3>(3).into_owned();
        self.position += self.attitude * so3_left_jacobian_apply(&phi, &rho);
        self.attitude *= so3_exp(&phi);
        self.attitude.renormalize_fast();
    }

    /// Rotation angle of R_IB, rad in [0, π]: the attitude change since t = 0.
    pub fn rotation_angle(&self) -> f64 {
        self.attitude.angle()
    }

    /// Point `p_b` (B components, m) in the inertial frame, m.
    pub fn apply_point(&self, p_b: &Vector3<f64>) -> Vector3<f64> {
        self.attitude * p_b + self.position
    }

    /// The advance of one step of length `h` (s) from the four RK4 stage twists (body twists
    /// [ω_B; v_B] in B, rad/s and m/s); see the [module docs](self).
    pub fn advance_cf4(&mut self, h: f64, xi: [&Vector6<f64>; 4]) {
        let first = (xi[0] * 0.25 + (xi[1] + xi[2]) / 6.0 - xi[3] / 12.0) * h;
        let second = (-xi[0] / 12.0 + (xi[1] + xi[2]) / 6.0 + xi[3] * 0.25) * h;
        self.compose_exp(&first);
        self.compose_exp(&second);
    }
}

/// exp(φ̃) as a unit quaternion: (cos θ/2, sin(θ/2)/θ · φ).
pub fn so3_exp(phi: &Vector3<f64>) -> UnitQuaternion<f64> {
    let theta2 = phi.norm_squared();
    let theta = theta2.sqrt();
    let (w, s) = if theta < 1e-3 {
        // cos(θ/2) and sin(θ/2)/θ to O(θ⁶)
        (
            1.0 - theta2 / 8.0 + theta2 * theta2 / 384.0,
            0.5 - theta2 / 48.0 + theta2 * theta2 / 3840.0,
        )
    } else {
        ((0.5 * theta).cos(), (0.5 * theta).sin() / theta)
    };
    UnitQuaternion::new_unchecked(Quaternion::new(w, s * phi.x, s * phi.y, s * phi.z))
}

/// J(φ) ρ, the left Jacobian of SO(3) applied to ρ; see the [module docs](self).
pub fn so3_left_jacobian_apply(phi: &Vector3<f64>, rho: &Vector3<f64>) -> Vector3<f64> {
    let theta2 = phi.norm_squared();
    let (a, b) = if theta2 < 1e-6 {
        (
            0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0,
            1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0,
        )
    } else {
        let theta = theta2.sqrt();
        (
            (1.0 - theta.cos()) / theta2,
            (theta - theta.sin()) / (theta2 * theta),
        )
    };
    let c = phi.cross(rho);
    rho + c * a + phi.cross(&c) * b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_matches_axis_angle() {
        for phi in [
            Vector3::new(0.3, -0.2, 0.9),
            Vector3::new(1e-5, 2e-5, -1e-5),
        ] {
            let q = so3_exp(&phi);
            let reference = UnitQuaternion::from_scaled_axis(phi);
            assert!(q.angle_to(&reference) < 1e-15);
        }
    }

    #[test]
    fn constant_twist_is_a_screw_motion() {
        // A constant body twist for time T: a helix about the axis ω through the point
        // ω × v / |ω|², exactly exp(T ξ̂) — compare the integrator (many steps) with one exp.
        let xi = Vector6::new(0.0, 0.0, 0.7, 0.2, 0.0, 0.1);
        let mut stepped = BasePose::identity();
        for _ in 0..1000 {
            stepped.advance_cf4(0.01, [&xi; 4]);
        }
        // closed form: rotation 7 rad about z; in the xy-plane a circle of radius 0.2/0.7
        // centred at (0, 0.2/0.7); z advances 0.1·10.
        let (w, v) = (0.7_f64, 0.2_f64);
        let th = w * 10.0;
        let expected = Vector3::new(v / w * th.sin(), v / w * (1.0 - th.cos()), 1.0);
        assert!((stepped.position - expected).norm() < 1e-12);
        assert!((stepped.rotation_angle() - (2.0 * std::f64::consts::PI - th).abs()).abs() < 1e-12);
    }

    #[test]
    fn cf4_is_fourth_order_for_a_varying_twist() {
        // ω(t) about changing axes: compare h and h/2 against a fine reference.
        let twist =
            |t: f64| Vector6::new(t.sin(), 0.5 * (2.0 * t).cos(), 0.3 + t, 0.1, t * t, -0.2);
        let run = |steps: usize| {
            let h = 2.0 / steps as f64;
            let mut g = BasePose::identity();
            for k in 0..steps {
                let t = k as f64 * h;
                let (a, b, c) = (twist(t), twist(t + 0.5 * h), twist(t + h));
                g.advance_cf4(h, [&a, &b, &b, &c]);
            }
            g
        };
        let reference = run(4096);
        let err = |g: BasePose| {
            (g.position - reference.position).norm() + g.attitude.angle_to(&reference.attitude)
        };
        let (e1, e2) = (err(run(32)), err(run(64)));
        let order = (e1 / e2).log2();
        assert!(
            order > 3.8 && order < 4.3,
            "observed order {order} ({e1:e}, {e2:e})"
        );
    }
}
