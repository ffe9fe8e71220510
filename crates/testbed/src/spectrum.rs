//! How much of a move's spectrum reaches a flexible mode.
//!
//! For a rest-to-rest move q_d(t) of distance D over [0, T], define the normalised spectrum
//!
//! ```text
//! S(f) = |∫₀ᵀ q̇_d(t) e^{−j2πft} dt| / |D|,    S(0) = 1.
//! ```
//!
//! S is the magnitude spectrum of the move relative to a step of the same size: the desired
//! trajectory's own magnitude is |Q_d(f)| = |D| S(f)/(2πf), the curve the paper plots in its
//! Figure 10. S has a direct meaning for a lightly damped mode: driven by the naive command
//! q_m = q_d, an undamped oscillator q̈ + ω_n²q = ω_n²q_m is left, once the move is over, vibrating
//! about its goal with amplitude exactly |D| S(f_n) (the residual vibration ratio of input shaping:
//! a step leaves |D|). So S(f_n) ≈ 1 means the move hits the mode as hard as a step, S(f_n) ≪ 1
//! that the move is slow enough not to excite it.
//!
//! The integral is evaluated by composite Simpson quadrature on q̇_d from the profile's
//! analytic derivative.

use std::f64::consts::TAU;

use nalgebra::Complex;

use crate::error::{positive, Result};
use crate::inversion::Reference;

/// Quadrature nodes over a move's duration (an even number of Simpson intervals).
const SIMPSON_INTERVALS: usize = 4096;

/// A move sampled once for spectral evaluation: Simpson-weighted q̇_d at uniform nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct MoveSpectrum {
    duration: f64,
    distance: f64,
    weighted_rate: Vec<f64>,
}

impl MoveSpectrum {
    /// Samples `reference` over [0, `duration`] (s); `distance` D (rad) is the move's length,
    /// nonzero.
    pub fn new(reference: &impl Reference, duration: f64, distance: f64) -> Result<Self> {
        positive("move duration (s)", duration)?;
        positive("move distance |D| (rad)", distance.abs())?;
        let n = SIMPSON_INTERVALS;
        let dt = duration / n as f64;
        let weighted_rate = (0..=n)
            .map(|i| {
                let w = match i {
                    0 => 1.0,
                    i if i == n => 1.0,
                    i if i % 2 == 1 => 4.0,
                    _ => 2.0,
                };
                w * dt / 3.0 * reference.eval(i as f64 * dt)[1]
            })
            .collect();
        Ok(Self {
            duration,
            distance,
            weighted_rate,
        })
    }

    /// S(f) at `frequency_hz` (Hz): the move's spectrum relative to a step (dimensionless).
    pub fn ratio(&self, frequency_hz: f64) -> f64 {
        let n = self.weighted_rate.len() - 1;
        let dt = self.duration / n as f64;
        let rotate = Complex::from_polar(1.0, -TAU * frequency_hz * dt);
        let mut phasor = Complex::new(1.0, 0.0);
        let mut sum = Complex::new(0.0, 0.0);
        for &w in &self.weighted_rate {
            sum += phasor * w;
            phasor *= rotate;
        }
        sum.norm() / self.distance.abs()
    }

    /// |Q_d(f)| = |D| S(f) / (2πf) (rad·s): the magnitude spectrum of the desired trajectory.
    pub fn magnitude(&self, frequency_hz: f64) -> f64 {
        self.distance.abs() * self.ratio(frequency_hz) / (TAU * frequency_hz)
    }

    /// The edge of the main lobe (Hz): the first local minimum of S(f), searched on a grid of
    /// spacing 1/(1000 T) up to 20/T (returns 20/T if S keeps falling). A mode below this edge
    /// sits inside the band the move excites at full strength; above it only side lobes reach
    /// it. For a constant-velocity move (S = |sinc fT|) the edge is 1/T.
    pub fn main_lobe_hz(&self) -> f64 {
        let df = 1.0 / (1000.0 * self.duration);
        let mut previous = self.ratio(0.0);
        for i in 1..=20_000 {
            let f = i as f64 * df;
            let s = self.ratio(f);
            if s > previous {
                return f - df;
            }
            previous = s;
        }
        20.0 / self.duration
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Cosine-velocity move: q̇ = (D/T)(1 − cos 2πt/T); closed-form spectrum
    /// S(f) = |sinc(fT)| / |1 − (fT)²| with sinc x = sin πx/(πx).
    fn cosine_move(t_end: f64, d: f64) -> impl Fn(f64) -> [f64; 5] {
        move |t: f64| {
            let w = 2.0 * PI / t_end;
            [
                d / t_end * (t - (w * t).sin() / w),
                d / t_end * (1.0 - (w * t).cos()),
                d / t_end * w * (w * t).sin(),
                d / t_end * w * w * (w * t).cos(),
                -d / t_end * w * w * w * (w * t).sin(),
            ]
        }
    }

    #[test]
    fn spectrum_matches_the_closed_form() {
        let (t_end, d) = (10.0, 1.3);
        let s = MoveSpectrum::new(&cosine_move(t_end, d), t_end, d).unwrap();
        for f in [0.0, 0.013, 0.05, 0.0792, 0.15, 0.23, 0.5] {
            let x: f64 = f * t_end;
            let sinc = if x == 0.0 {
                1.0
            } else {
                (PI * x).sin() / (PI * x)
            };
            let exact = (sinc / (1.0 - x * x)).abs();
            assert!(
                (s.ratio(f) - exact).abs() < 1e-9,
                "f = {f}: {} vs {exact}",
                s.ratio(f)
            );
        }
        // The closed form's first zero is at fT = 2.
        assert!((s.main_lobe_hz() - 2.0 / t_end).abs() <= 1e-3 / t_end);
    }

    #[test]
    fn residual_vibration_of_an_undamped_mode_is_d_times_s() {
        // Exact response of q̈ + ω²q = ω² q_d to the cosine move, integrated by the plant's exact
        // ZOH discretisation on a fine grid, then the residual amplitude after the move.
        let (t_end, d) = (10.0, 1.0);
        let reference = cosine_move(t_end, d);
        let g = crate::plant::SecondOrder::new(TAU * 0.0792, 0.0).unwrap();
        let h = 1e-3;
        let steps = (t_end / h).round() as usize;
        let u: Vec<f64> = (0..steps)
            .map(|k| reference((k as f64 + 0.5) * h)[0])
            .collect();
        let mut q = Vec::new();
        g.discretise(h).unwrap().simulate_into(0.0, &u, &mut q);
        let w = g.natural_frequency();
        let (e, e_dot) = (q[steps] - d, (q[steps] - q[steps - 1]) / h);
        let amplitude = (e * e + (e_dot / w).powi(2)).sqrt();
        let s = MoveSpectrum::new(&reference, t_end, d)
            .unwrap()
            .ratio(0.0792);
        assert!((amplitude - d * s).abs() < 2e-3, "{amplitude} vs {}", d * s);
    }
}
