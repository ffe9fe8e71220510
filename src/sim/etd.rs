//! The exponential-time-differencing RK4 step (Cox & Matthews 2002) used for the motor states
//! of the torque drive.
//!
//! Per joint the motor obeys eq. 6, linear in x = [q_m; q̇_m] (motor side, rad, rad/s):
//!
//! ```text
//! ẋ = A x + n(t),   A = [ 0            1               ]
//!                       [ −K/(N² I_m)  −(b_m + b_l/N²)/I_m ],
//!                   n = [ 0; (τ_m + (K/N) q + (b_l/N) q̇) / I_m ],
//! ```
//!
//! where the forcing n carries the prescribed motor torque and the link state. A has a fast pole
//! near −b_m/I_m (≈ −5·10⁴ s⁻¹ for the case study), so an explicit step would need h < 5·10⁻⁵ s.
//! ETDRK4 integrates the linear part exactly and treats n like classical RK4 treats the whole
//! right-hand side: with the φ-functions φ₀(Z) = e^Z, φ_{j+1}(Z) = Z⁻¹(φ_j(Z) − 1/j!),
//!
//! ```text
//! a  = e^{Ah/2} x + (h/2) φ₁(Ah/2) n(x, t)
//! b  = e^{Ah/2} x + (h/2) φ₁(Ah/2) n(a, t + h/2)
//! c  = e^{Ah/2} a + (h/2) φ₁(Ah/2) (2 n(b, t + h/2) − n(x, t))
//! x⁺ = e^{Ah} x + h [(φ₁ − 3φ₂ + 4φ₃) n₁ + 2(φ₂ − 2φ₃)(n₂ + n₃) + (4φ₃ − φ₂) n₄]   (of Ah)
//! ```
//!
//! For A = 0 these are exactly the classical RK4 stages and weights, which is how the link
//! states (no linear part) advance in the same step. The scheme is exact for constant forcing,
//! so the quasi-static motor (q̇_m relaxed to (τ_m − τ/N)/b_m within ~20 µs) is reproduced
//! whatever the step. The φ-functions come from one 8×8 exponential (Sidje 1998):
//! exp([[Z, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0]]) has [φ₀ φ₁ φ₂ φ₃] as its first
//! block row, which also holds where Z is singular.

use nalgebra::{Matrix2, SMatrix};

/// The per-joint matrices of one ETDRK4 step of length h.
#[derive(Clone, Debug, PartialEq)]
pub struct EtdCoefficients {
    /// e^{Ah}.
    pub full: Matrix2<f64>,
    /// e^{Ah/2}.
    pub half: Matrix2<f64>,
    /// (h/2) φ₁(Ah/2), s.
    pub half_input: Matrix2<f64>,
    /// h (φ₁ − 3φ₂ + 4φ₃)(Ah), s.
    pub w1: Matrix2<f64>,
    /// h (φ₂ − 2φ₃)(Ah), s (applied to n₂ + n₃ with the factor 2 of the scheme).
    pub w23: Matrix2<f64>,
    /// h (4φ₃ − φ₂)(Ah), s.
    pub w4: Matrix2<f64>,
}

impl EtdCoefficients {
    /// The coefficients for the linear system matrix `a` (1/s) and the step `h` (s).
    pub fn new(a: &Matrix2<f64>, h: f64) -> Self {
        let [e_full, phi1, phi2, phi3] = phi_functions(&(a * h));
        let [e_half, phi1_half, _, _] = phi_functions(&(a * (0.5 * h)));
        Self {
            full: e_full,
            half: e_half,
            half_input: phi1_half * (0.5 * h),
            w1: (phi1 - phi2 * 3.0 + phi3 * 4.0) * h,
            w23: (phi2 - phi3 * 2.0) * h,
            w4: (phi3 * 4.0 - phi2) * h,
        }
    }
}

/// φ₀ … φ₃ of a 2×2 matrix, from the exponential of the augmented 8×8 matrix.
pub fn phi_functions(z: &Matrix2<f64>) -> [Matrix2<f64>; 4] {
    let mut w = SMatrix::<f64, 8, 8>::zeros();
    w.fixed_view_mut::<2, 2>(0, 0).copy_from(z);
    for j in 0..3 {
        w.fixed_view_mut::<2, 2>(2 * j, 2 * j + 2)
            .copy_from(&Matrix2::identity());
    }
    let e = w.exp();
    std::array::from_fn(|j| e.fixed_view::<2, 2>(0, 2 * j).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_functions_of_a_scalar_match_closed_forms() {
        let x = -3.7_f64;
        let [p0, p1, p2, p3] = phi_functions(&Matrix2::new(x, 0.0, 0.0, x));
        let e = x.exp();
        let expected = [
            e,
            (e - 1.0) / x,
            (e - 1.0 - x) / (x * x),
            (e - 1.0 - x - 0.5 * x * x) / (x * x * x),
        ];
        for (m, v) in [p0, p1, p2, p3].iter().zip(expected) {
            assert!(
                (m[(0, 0)] - v).abs() < 1e-14 * v.abs().max(1.0),
                "{} vs {v}",
                m[(0, 0)]
            );
            assert_eq!(m[(0, 1)], 0.0);
        }
    }

    #[test]
    fn phi_functions_of_zero_are_reciprocal_factorials() {
        let [p0, p1, p2, p3] = phi_functions(&Matrix2::zeros());
        let i = Matrix2::identity();
        assert_eq!(p0, i);
        assert_eq!(p1, i);
        assert!((p2 - i * 0.5).norm() < 1e-16);
        assert!((p3 - i / 6.0).norm() < 1e-16);
    }

    #[test]
    fn zero_matrix_gives_the_rk4_weights() {
        let c = EtdCoefficients::new(&Matrix2::zeros(), 0.1);
        let i = Matrix2::identity();
        assert!((c.w1 - i * (0.1 / 6.0)).norm() < 1e-17);
        assert!((c.w23 - i * (0.1 / 6.0)).norm() < 1e-17);
        assert!((c.w4 - i * (0.1 / 6.0)).norm() < 1e-17);
        assert!((c.half_input - i * 0.05).norm() < 1e-17);
    }

    #[test]
    fn constant_forcing_is_integrated_exactly() {
        // ẋ = A x + n with n constant: x(h) = e^{Ah} x + h φ₁(Ah) n, and the ETDRK4 weights sum
        // to h φ₁(Ah): w1 + 2 w23 (n₂ + n₃) + w4 with n₂ = n₃.
        let a = Matrix2::new(0.0, 1.0, -13_000.0, -50_600.0);
        let h = 2.5e-4;
        let c = EtdCoefficients::new(&a, h);
        let [_, phi1, _, _] = phi_functions(&(a * h));
        let sum = c.w1 + c.w23 * 4.0 + c.w4;
        assert!((sum - phi1 * h).norm() < 1e-15 * (phi1 * h).norm());
        // and the full step is the exponential of the half step squared
        assert!((c.half * c.half - c.full).norm() < 1e-14);
    }
}
