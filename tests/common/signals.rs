//! Analytic signals: the septic smoothstep and the case study's smooth motion built on it, and
//! polynomials with their derivatives (including the C⁴ smoothstep of the motor tests).

use super::{Q_A, Q_B};
use flextraj::sim::{Signal, SignalPoint};
use nalgebra::{DMatrix, DVector};

/// The septic smoothstep s(x) = 35x⁴ − 84x⁵ + 70x⁶ − 20x⁷ on [0, 1] and its first two
/// derivatives (zero velocity, acceleration and jerk at both ends).
pub fn smoothstep(x: f64) -> [f64; 3] {
    if x <= 0.0 {
        return [0.0; 3];
    }
    if x >= 1.0 {
        return [1.0, 0.0, 0.0];
    }
    let x3 = x * x * x;
    [
        x3 * x * (35.0 - 84.0 * x + 70.0 * x * x - 20.0 * x3),
        x3 * (140.0 - 420.0 * x + 420.0 * x * x - 140.0 * x3),
        x * x * (420.0 - 1680.0 * x + 2100.0 * x * x - 840.0 * x3),
    ]
}

/// q_d(t) = q_a + s(t/T)(q_b − q_a) as an analytic signal (control period `period`).
pub struct Smooth {
    pub q_a: DVector<f64>,
    pub q_b: DVector<f64>,
    pub duration: f64,
    pub period: f64,
    /// Each channel multiplied by this (e.g. gear ratios for the naive command).
    pub scale: DVector<f64>,
}

impl Smooth {
    /// From q_a to q_b in `duration` seconds.
    pub fn case_study(duration: f64, period: f64, scale: DVector<f64>) -> Self {
        Self {
            q_a: DVector::from_row_slice(&Q_A),
            q_b: DVector::from_row_slice(&Q_B),
            duration,
            period,
            scale,
        }
    }

    /// The signal, its rate and acceleration at time t.
    pub fn at(&self, t: f64, out: &mut SignalPoint) {
        let [s, ds, dds] = smoothstep(t / self.duration);
        for i in 0..self.q_a.len() {
            let d = (self.q_b[i] - self.q_a[i]) * self.scale[i];
            out.value[i] = self.q_a[i] * self.scale[i] + d * s;
            out.rate[i] = d * ds / self.duration;
            out.accel[i] = d * dds / (self.duration * self.duration);
        }
    }

    /// Samples at the control instants up to T, channels × K.
    pub fn samples(&self) -> DMatrix<f64> {
        let k = (self.duration / self.period).round() as usize + 1;
        let mut p = SignalPoint::zeros(self.q_a.len());
        let mut m = DMatrix::zeros(self.q_a.len(), k);
        for j in 0..k {
            self.at(j as f64 * self.period, &mut p);
            m.set_column(j, &p.value);
        }
        m
    }
}

impl Signal for Smooth {
    fn channels(&self) -> usize {
        self.q_a.len()
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn eval(&self, interval: usize, local: f64, out: &mut SignalPoint) {
        self.at(interval as f64 * self.period + local, out);
    }
}

/// Polynomial p(t) = Σ c_k tᵏ and its derivatives.
#[derive(Clone)]
pub struct Poly(pub Vec<f64>);

impl Poly {
    /// The derivative of order `order`.
    pub fn derivative(&self, order: usize) -> Poly {
        let mut c = self.0.clone();
        for _ in 0..order {
            c = c
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, v)| k as f64 * v)
                .collect();
            if c.is_empty() {
                c.push(0.0);
            }
        }
        Poly(c)
    }
    /// p(t) by Horner's rule.
    pub fn at(&self, t: f64) -> f64 {
        self.0.iter().rev().fold(0.0, |acc, c| acc * t + c)
    }
    /// p, ṗ and p̈ at t.
    pub fn jet(&self, t: f64) -> [f64; 3] {
        std::array::from_fn(|k| self.derivative(k).at(t))
    }
}

/// q_d(t) = Δ s(t/T_f) with the C⁴ smoothstep s(x) = 126x⁵ − 420x⁶ + 540x⁷ − 315x⁸ + 70x⁹.
pub struct Smoothstep {
    pub delta: f64,
    pub duration: f64,
}

impl Smoothstep {
    /// q_d and its derivatives of order 0..=4 at t (constant outside [0, T_f]).
    pub fn jet(&self, t: f64) -> [f64; 5] {
        let x = (t / self.duration).clamp(0.0, 1.0);
        let s = Poly(vec![
            0.0, 0.0, 0.0, 0.0, 0.0, 126.0, -420.0, 540.0, -315.0, 70.0,
        ]);
        let inside = (0.0..=self.duration).contains(&t);
        std::array::from_fn(|k| {
            if k > 0 && !inside {
                0.0
            } else {
                self.delta * s.derivative(k).at(x) / self.duration.powi(k as i32)
            }
        })
    }
}
