//! The single flexible joint as a linear plant from motor angle q_m to link angle q.
//!
//! # Model
//!
//! A link of inertia J joined to a position-controlled motor by a torsional spring K with
//! transmission damping b_l, and damped to the ground (the air film, the table) by b:
//!
//! ```text
//! J q̈ = K (q_m − q) + b_l (q̇_m − q̇) − b q̇
//! ```
//!
//! gives, in monic form,
//!
//! ```text
//!          q(s)      b₁ s + ω_n²
//! G(s) = ─────── = ───────────────────────,   ω_n² = K/J,  2ζω_n = (b_l + b)/J,  b₁ = b_l/J.
//!        q_m(s)    s² + 2ζω_n s + ω_n²
//! ```
//!
//! DC gain is 1 by construction (a static motor angle is a static link angle) and the zero
//! −ω_n²/b₁ lies in the left half-plane whenever b₁ ≥ 0, the two constraints the paper places on
//! its fit (section 6.2). The paper's identified plant has no zero (b_l ≈ 0):
//!
//! ```text
//! G(s) = 0.0695 / (0.281 s² + 0.0322 s + 0.0695),  ω_n = 0.4973 rad/s (0.0792 Hz), ζ = 0.1152.
//! ```
//!
//! # Discretisation
//!
//! In controllable canonical form, x = [x₁, x₂], ẋ₁ = x₂, ẋ₂ = −ω_n² x₁ − 2ζω_n x₂ + u,
//! q = ω_n² x₁ + b₁ x₂. With u held constant over a step h (zero-order hold) the state moves
//! exactly as x_{k+1} = Φ x_k + Γ u_k, where Φ and Γ are the blocks of the matrix exponential
//!
//! ```text
//! exp([A B; 0 0] h) = [Φ Γ; 0 1].
//! ```
//!
//! At rest with q = q_m = c the state is x = [c/ω_n², 0].
//!
//! Units: angles in rad, time in s, ω_n in rad/s, b₁ in 1/s.

use nalgebra::{Complex, Matrix2, Matrix3, RowVector2, Vector2};
use serde::{Deserialize, Serialize};

use crate::error::{non_negative, positive, Result};

/// Second-order transfer function with unit DC gain and an optional left-half-plane zero:
/// G(s) = (b₁ s + ω_n²) / (s² + 2ζω_n s + ω_n²), from motor angle q_m (rad) to link angle q (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrder {
    omega_n: f64,
    zeta: f64,
    b1: f64,
}

/// The coefficients of a second-order plant in the form the paper prints,
/// G(s) = (b1 s + b0) / (a2 s² + a1 s + b0): the same b0 in numerator and denominator makes the
/// DC gain 1. Used in scenario files.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coefficients {
    /// s² coefficient of the denominator (s²), > 0.
    pub a2: f64,
    /// s coefficient of the denominator (s), ≥ 0.
    pub a1: f64,
    /// Constant term of numerator and denominator (dimensionless after scaling), > 0.
    pub b0: f64,
    /// s coefficient of the numerator (s), ≥ 0 (zero in the left half-plane); 0 for no zero.
    #[serde(default)]
    pub b1: f64,
}

impl Coefficients {
    /// The plant the paper identified on its air-bearing testbed (eq. 20):
    /// G(s) = 0.0695 / (0.281 s² + 0.0322 s + 0.0695).
    pub const PAPER: Coefficients = Coefficients {
        a2: 0.281,
        a1: 0.0322,
        b0: 0.0695,
        b1: 0.0,
    };
}

impl SecondOrder {
    /// A plant without zero, G(s) = ω_n² / (s² + 2ζω_n s + ω_n²).
    ///
    /// `omega_n` in rad/s must be > 0; `zeta` (dimensionless) must be ≥ 0.
    pub fn new(omega_n: f64, zeta: f64) -> Result<Self> {
        Self::with_zero(omega_n, zeta, 0.0)
    }

    /// A plant with numerator b₁ s + ω_n² (`b1` in 1/s, ≥ 0: zero at −ω_n²/b₁ in the left
    /// half-plane, none for b₁ = 0).
    pub fn with_zero(omega_n: f64, zeta: f64, b1: f64) -> Result<Self> {
        Ok(Self {
            omega_n: positive("natural frequency ω_n (rad/s)", omega_n)?,
            zeta: non_negative("damping ratio ζ", zeta)?,
            b1: non_negative("numerator coefficient b1 (1/s)", b1)?,
        })
    }

    /// The plant from the paper's printed form (see [`Coefficients`]).
    pub fn from_coefficients(c: &Coefficients) -> Result<Self> {
        let a2 = positive("denominator coefficient a2 (s²)", c.a2)?;
        let a1 = non_negative("denominator coefficient a1 (s)", c.a1)?;
        let b0 = positive("constant coefficient b0", c.b0)?;
        let b1 = non_negative("numerator coefficient b1 (s)", c.b1)?;
        let omega_n = (b0 / a2).sqrt();
        Self::with_zero(omega_n, a1 / (2.0 * a2 * omega_n), b1 / a2)
    }

    /// The paper's identified plant, [`Coefficients::PAPER`].
    pub fn paper() -> Self {
        Self::from_coefficients(&Coefficients::PAPER).expect("the paper's coefficients are valid")
    }

    /// Natural frequency ω_n (rad/s).
    pub fn natural_frequency(&self) -> f64 {
        self.omega_n
    }

    /// Natural frequency f_n = ω_n / 2π (Hz).
    pub fn natural_frequency_hz(&self) -> f64 {
        self.omega_n / std::f64::consts::TAU
    }

    /// Damping ratio ζ (dimensionless).
    pub fn damping_ratio(&self) -> f64 {
        self.zeta
    }

    /// Numerator coefficient b₁ (1/s); 0 when the plant has no zero.
    pub fn zero_coefficient(&self) -> f64 {
        self.b1
    }

    /// The zero −ω_n²/b₁ (rad/s), `None` when b₁ = 0.
    pub fn zero(&self) -> Option<f64> {
        (self.b1 > 0.0).then(|| -self.omega_n * self.omega_n / self.b1)
    }

    /// The monic coefficients `(a1, a0)` of the denominator s² + a1 s + a0: a1 = 2ζω_n (1/s),
    /// a0 = ω_n² (1/s²).
    pub fn denominator(&self) -> (f64, f64) {
        (2.0 * self.zeta * self.omega_n, self.omega_n * self.omega_n)
    }

    /// The coefficients scaled so that the denominator's constant term equals `b0`, for printing
    /// in the paper's form (b1 s + b0)/(a2 s² + a1 s + b0).
    pub fn coefficients(&self, b0: f64) -> Coefficients {
        let (a1, a0) = self.denominator();
        let scale = b0 / a0;
        Coefficients {
            a2: scale,
            a1: a1 * scale,
            b0,
            b1: self.b1 * scale,
        }
    }

    /// The same plant with ω_n and ζ multiplied by the given factors (b₁ unchanged): a parameter
    /// mismatch between a model and the plant it stands for.
    pub fn scaled(&self, natural_frequency: f64, damping_ratio: f64) -> Result<Self> {
        positive("natural-frequency factor", natural_frequency)?;
        positive("damping-ratio factor", damping_ratio)?;
        Self::with_zero(
            self.omega_n * natural_frequency,
            self.zeta * damping_ratio,
            self.b1,
        )
    }

    /// Frequency response G(jω) at angular frequency `omega` (rad/s).
    pub fn response(&self, omega: f64) -> Complex<f64> {
        let s = Complex::new(0.0, omega);
        let (a1, a0) = self.denominator();
        (s * self.b1 + a0) / (s * s + s * a1 + a0)
    }

    /// The exact zero-order-hold discretisation for step `h` (s), validated > 0.
    pub fn discretise(&self, h: f64) -> Result<Discrete> {
        positive("sample period h (s)", h)?;
        let (a1, a0) = self.denominator();
        #[rustfmt::skip]
        let augmented = Matrix3::new(
            0.0, 1.0, 0.0,
            -a0, -a1, 1.0,
            0.0, 0.0, 0.0,
        ) * h;
        let e = augmented.exp();
        Ok(Discrete {
            phi: e.fixed_view::<2, 2>(0, 0).into_owned(),
            gamma: e.fixed_view::<2, 1>(0, 2).into_owned(),
            c: RowVector2::new(a0, self.b1),
            a0,
        })
    }
}

/// A plant discretised exactly for a zero-order-held input: x_{k+1} = Φ x_k + Γ u_k, q_k = C x_k.
///
/// Built once by [`SecondOrder::discretise`]; [`Discrete::simulate_into`] allocates nothing
/// beyond growing its output buffer.
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete {
    phi: Matrix2<f64>,
    gamma: Vector2<f64>,
    c: RowVector2<f64>,
    a0: f64,
}

impl Discrete {
    /// Simulates from rest at q = q_m = `rest` (rad): input sample `u[k]` (rad) is held over
    /// [t_k, t_k + h); `q[k]` (rad) is the output at t_k, so `q[0]` = `rest` and `q[k]` depends on
    /// u[0..k]. Writes `u.len() + 1` samples into `q` (cleared first): the last is the output at
    /// the end of the last hold interval.
    pub fn simulate_into(&self, rest: f64, u: &[f64], q: &mut Vec<f64>) {
        q.clear();
        q.reserve(u.len() + 1);
        let mut x = Vector2::new(rest / self.a0, 0.0);
        q.push(self.output(&x));
        for &uk in u {
            x = self.phi * x + self.gamma * uk;
            q.push(self.output(&x));
        }
    }

    fn output(&self, x: &Vector2<f64>) -> f64 {
        (self.c * x)[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn paper_plant_has_the_printed_mode() {
        let g = SecondOrder::paper();
        // ω_n² = 0.0695/0.281, ζ = 0.0322 / (2 √(0.281·0.0695)).
        assert_relative_eq!(
            g.natural_frequency(),
            (0.0695f64 / 0.281).sqrt(),
            max_relative = 1e-15
        );
        assert_relative_eq!(
            g.damping_ratio(),
            0.0322 / (2.0 * (0.281f64 * 0.0695).sqrt()),
            max_relative = 1e-14
        );
        assert_relative_eq!(g.response(0.0).re, 1.0, epsilon = 1e-15);
        let c = g.coefficients(0.0695);
        assert_relative_eq!(c.a2, 0.281, max_relative = 1e-14);
        assert_relative_eq!(c.a1, 0.0322, max_relative = 1e-14);
    }

    #[test]
    fn response_at_resonance_is_one_over_two_zeta_in_quadrature() {
        let g = SecondOrder::new(2.0, 0.05).unwrap();
        let r = g.response(2.0);
        assert_relative_eq!(r.re, 0.0, epsilon = 1e-15);
        assert_relative_eq!(r.im, -1.0 / (2.0 * 0.05), max_relative = 1e-14);
    }

    #[test]
    fn step_response_matches_the_closed_form() {
        // Underdamped step response without zero:
        // q(t) = 1 − e^{−ζω t} (cos ω_d t + ζ/√(1−ζ²) sin ω_d t).
        let g = SecondOrder::paper();
        let h = 0.05;
        let d = g.discretise(h).unwrap();
        let mut q = Vec::new();
        d.simulate_into(0.0, &vec![1.0; 800], &mut q);
        let (w, z) = (g.natural_frequency(), g.damping_ratio());
        let wd = w * (1.0 - z * z).sqrt();
        for (k, qk) in q.iter().enumerate() {
            let t = k as f64 * h;
            let exact = 1.0
                - (-z * w * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin());
            assert!((qk - exact).abs() < 1e-12, "t = {t}: {qk} vs {exact}");
        }
    }

    #[test]
    fn rest_is_an_equilibrium_and_zero_adds_the_derivative_of_the_step_response() {
        let g = SecondOrder::with_zero(1.3, 0.4, 0.5).unwrap();
        let d = g.discretise(0.01).unwrap();
        let mut q = Vec::new();
        d.simulate_into(0.7, &[0.7; 50], &mut q);
        assert!(q.iter().all(|qk| (qk - 0.7).abs() < 1e-13));
        // With a zero, the step response is s(t) + (b1/ω²) ṡ(t) where s is the step response
        // without zero; ṡ(0) = 0, s̈(0) = ω², so q(h) ≈ b1 h + O(h²) for a unit step.
        let h = 1e-4;
        let d = g.discretise(h).unwrap();
        d.simulate_into(0.0, &[1.0], &mut q);
        assert_relative_eq!(q[1] / h, 0.5, max_relative = 1e-3);
    }

    #[test]
    fn invalid_parameters_are_named() {
        let err = SecondOrder::new(-1.0, 0.1).unwrap_err().to_string();
        assert!(
            err.contains("natural frequency") && err.contains("-1"),
            "{err}"
        );
        let err = SecondOrder::from_coefficients(&Coefficients {
            a2: 0.281,
            a1: 0.0322,
            b0: 0.0695,
            b1: -0.1,
        })
        .unwrap_err()
        .to_string();
        assert!(err.contains("b1") && err.contains("≥ 0"), "{err}");
    }
}
