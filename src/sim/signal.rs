//! Signals of time built from control samples: motor commands and the desired link trajectory.
//!
//! A control loop at rate r = 1/T_c issues sample k at t_k = k T_c. The simulator steps whole
//! control intervals [t_k, t_k + T_c], so a [`Signal`] is evaluated as (interval k, local time
//! s ∈ [0, T_c]); at s = T_c it gives the left limit of the interval, so a command that jumps at
//! t_{k+1} is never seen early. A signal gives its value and first two time derivatives.
//!
//! [`Sampled`] holds K samples u_0 … u_{K−1} (one column per sample) and reconstructs between
//! them with a [`Hold`]:
//!
//! - [`Hold::Zoh`]: u(t) = u_k on [t_k, t_{k+1}) — the zero-order hold of a digital motor
//!   loop; u̇ = ü = 0 inside an interval (the jumps carry no rate).
//! - [`Hold::Linear`]: u(t) = u_k + (u_{k+1} − u_k) s/T_c; u̇ constant per interval, ü = 0.
//! - [`Hold::Cubic`]: the cubic Hermite interpolant (C¹) with slopes
//!   m_k = (u_{k+1} − u_{k−1}) / (2 T_c) inside and m_0 = m_{K−1} = 0 at the ends (the command
//!   starts and ends at rest).
//!
//! [`Sampled::hermite`] takes the slopes as given (the plan's link rates q̇_d at the rows): the
//! desired trajectory between plan rows.
//!
//! After the last sample (t ≥ t_{K−1}) every hold keeps u_{K−1} with zero derivatives.
//!
//! Cubic Hermite on one interval, σ = s/T_c:
//! u = h₀₀ u_k + h₁₀ T_c m_k + h₀₁ u_{k+1} + h₁₁ T_c m_{k+1} with h₀₀ = 2σ³ − 3σ² + 1,
//! h₁₀ = σ³ − 2σ² + σ, h₀₁ = −2σ³ + 3σ², h₁₁ = σ³ − σ².

use super::SimError;
use nalgebra::{DMatrix, DVector};

/// A signal's value and first two time derivatives at one instant, one entry per channel.
#[derive(Clone, Debug, PartialEq)]
pub struct SignalPoint {
    /// u, in the signal's unit.
    pub value: DVector<f64>,
    /// du/dt, unit/s.
    pub rate: DVector<f64>,
    /// d²u/dt², unit/s².
    pub accel: DVector<f64>,
}

impl SignalPoint {
    /// A point of `channels` zeros.
    pub fn zeros(channels: usize) -> Self {
        Self {
            value: DVector::zeros(channels),
            rate: DVector::zeros(channels),
            accel: DVector::zeros(channels),
        }
    }
}

/// A vector function of time on control intervals of length [`period`](Signal::period).
///
/// Implementations must not allocate in [`eval`](Signal::eval): it runs several times per
/// integration step.
pub trait Signal: Send + Sync {
    /// Number of channels (joints).
    fn channels(&self) -> usize;
    /// Control period T_c, s.
    fn period(&self) -> f64;
    /// Writes the value and derivatives at t = `interval`·T_c + `local` into `out`, with
    /// `local` ∈ [0, T_c]; at `local` = T_c the left limit of the interval.
    fn eval(&self, interval: usize, local: f64, out: &mut SignalPoint);
}

/// Evaluates `signal` at an absolute time t ≥ 0, s (the right limit at a sample instant).
pub fn eval_at(signal: &dyn Signal, t: f64, out: &mut SignalPoint) {
    let period = signal.period();
    let k = (t / period).floor().max(0.0);
    let local = (t - k * period).clamp(0.0, period);
    signal.eval(k as usize, local, out);
}

/// How a sampled signal is reconstructed between samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Hold {
    /// Zero-order hold: each sample held over its interval.
    Zoh,
    /// Linear interpolation between samples.
    Linear,
    /// Cubic Hermite with central-difference slopes (zero at the ends).
    Cubic,
}

impl Hold {
    /// Every reconstruction, in the order of the command line's help.
    pub const ALL: [Hold; 3] = [Hold::Zoh, Hold::Linear, Hold::Cubic];

    /// The name used on the command line and in files: `zoh`, `linear` or `cubic`.
    pub fn as_str(self) -> &'static str {
        match self {
            Hold::Zoh => "zoh",
            Hold::Linear => "linear",
            Hold::Cubic => "cubic",
        }
    }
}

impl std::fmt::Display for Hold {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[derive(Clone, Debug)]
enum Reconstruction {
    Zoh,
    Linear,
    /// Slopes per sample, unit/s, same shape as the samples.
    Hermite(DMatrix<f64>),
}

/// A signal given by samples at a fixed rate; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct Sampled {
    period: f64,
    /// channels × K, column k = sample k.
    samples: DMatrix<f64>,
    reconstruction: Reconstruction,
}

impl Sampled {
    /// The signal of the columns of `samples` (channels × K) at period `period` (s), held by
    /// `hold`. `name` names the signal in errors.
    ///
    /// Errors: a period that is not finite and > 0, no sample, a non-finite sample.
    pub fn new(
        name: &str,
        period: f64,
        samples: DMatrix<f64>,
        hold: Hold,
    ) -> Result<Self, SimError> {
        check(name, period, &samples)?;
        let reconstruction = match hold {
            Hold::Zoh => Reconstruction::Zoh,
            Hold::Linear => Reconstruction::Linear,
            Hold::Cubic => Reconstruction::Hermite(central_slopes(&samples, period)),
        };
        Ok(Self {
            period,
            samples,
            reconstruction,
        })
    }

    /// The cubic Hermite interpolant of `samples` (channels × K) with the given `slopes`
    /// (same shape, unit/s) at period `period` (s).
    pub fn hermite(
        name: &str,
        period: f64,
        samples: DMatrix<f64>,
        slopes: DMatrix<f64>,
    ) -> Result<Self, SimError> {
        check(name, period, &samples)?;
        if slopes.shape() != samples.shape() {
            return Err(SimError::Length {
                what: format!("{name} slopes"),
                len: slopes.len(),
                expected: samples.len(),
            });
        }
        check_finite(&format!("{name} slope"), &slopes)?;
        Ok(Self {
            period,
            samples,
            reconstruction: Reconstruction::Hermite(slopes),
        })
    }

    /// Number of samples K.
    pub fn len(&self) -> usize {
        self.samples.ncols()
    }

    /// Always false: a sampled signal has at least one sample.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The samples, channels × K.
    pub fn samples(&self) -> &DMatrix<f64> {
        &self.samples
    }

    /// Time of the last sample, (K − 1) T_c, s.
    pub fn last_time(&self) -> f64 {
        (self.len() - 1) as f64 * self.period
    }
}

fn check(name: &str, period: f64, samples: &DMatrix<f64>) -> Result<(), SimError> {
    if !(period.is_finite() && period > 0.0) {
        return Err(SimError::Invalid {
            item: format!("{name} period (s)"),
            value: period,
            expected: "finite and > 0".into(),
        });
    }
    if samples.ncols() == 0 {
        return Err(SimError::Length {
            what: format!("{name} samples"),
            len: 0,
            expected: 1,
        });
    }
    check_finite(&format!("{name} sample"), samples)
}

fn check_finite(what: &str, m: &DMatrix<f64>) -> Result<(), SimError> {
    for (k, col) in m.column_iter().enumerate() {
        if let Some((i, &v)) = col.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SimError::Invalid {
                item: format!("{what} {k}, channel {}", i + 1),
                value: v,
                expected: "finite".into(),
            });
        }
    }
    Ok(())
}

/// Central-difference slopes, zero at both ends.
fn central_slopes(samples: &DMatrix<f64>, period: f64) -> DMatrix<f64> {
    let (n, k) = samples.shape();
    let mut slopes = DMatrix::zeros(n, k);
    for j in 1..k.saturating_sub(1) {
        let d = (samples.column(j + 1) - samples.column(j - 1)) / (2.0 * period);
        slopes.set_column(j, &d);
    }
    slopes
}

impl Signal for Sampled {
    fn channels(&self) -> usize {
        self.samples.nrows()
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn eval(&self, interval: usize, local: f64, out: &mut SignalPoint) {
        let last = self.len() - 1;
        if interval >= last {
            out.value.copy_from(&self.samples.column(last));
            out.rate.fill(0.0);
            out.accel.fill(0.0);
            return;
        }
        let (u0, u1) = (
            self.samples.column(interval),
            self.samples.column(interval + 1),
        );
        let tc = self.period;
        match &self.reconstruction {
            Reconstruction::Zoh => {
                out.value.copy_from(&u0);
                out.rate.fill(0.0);
                out.accel.fill(0.0);
            }
            Reconstruction::Linear => {
                let sigma = local / tc;
                for i in 0..u0.len() {
                    out.value[i] = u0[i] + (u1[i] - u0[i]) * sigma;
                    out.rate[i] = (u1[i] - u0[i]) / tc;
                    out.accel[i] = 0.0;
                }
            }
            Reconstruction::Hermite(slopes) => {
                let (m0, m1) = (slopes.column(interval), slopes.column(interval + 1));
                let s = local / tc;
                let (s2, s3) = (s * s, s * s * s);
                let h = [
                    2.0 * s3 - 3.0 * s2 + 1.0,
                    s3 - 2.0 * s2 + s,
                    -2.0 * s3 + 3.0 * s2,
                    s3 - s2,
                ];
                let dh = [
                    6.0 * s2 - 6.0 * s,
                    3.0 * s2 - 4.0 * s + 1.0,
                    -6.0 * s2 + 6.0 * s,
                    3.0 * s2 - 2.0 * s,
                ];
                let ddh = [12.0 * s - 6.0, 6.0 * s - 4.0, 6.0 - 12.0 * s, 6.0 * s - 2.0];
                for i in 0..u0.len() {
                    let c = [u0[i], tc * m0[i], u1[i], tc * m1[i]];
                    let dot = |w: &[f64; 4]| w.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>();
                    out.value[i] = dot(&h);
                    out.rate[i] = dot(&dh) / tc;
                    out.accel[i] = dot(&ddh) / (tc * tc);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(hold: Hold) -> Sampled {
        // u_k = k², three samples at period 0.5 s
        let s = DMatrix::from_row_slice(1, 4, &[0.0, 1.0, 4.0, 9.0]);
        Sampled::new("test", 0.5, s, hold).unwrap()
    }

    #[test]
    fn zoh_holds_and_keeps_left_limit() {
        let sig = ramp(Hold::Zoh);
        let mut p = SignalPoint::zeros(1);
        sig.eval(1, 0.5, &mut p);
        assert_eq!(p.value[0], 1.0);
        eval_at(&sig, 1.0, &mut p);
        assert_eq!(p.value[0], 4.0);
        sig.eval(7, 0.1, &mut p);
        assert_eq!(p.value[0], 9.0);
    }

    #[test]
    fn linear_interpolates() {
        let sig = ramp(Hold::Linear);
        let mut p = SignalPoint::zeros(1);
        sig.eval(1, 0.25, &mut p);
        assert_eq!(p.value[0], 2.5);
        assert_eq!(p.rate[0], 6.0);
    }

    #[test]
    fn hermite_reproduces_a_cubic_exactly() {
        // u(t) = t³ − t with exact slopes: Hermite interpolation is exact for cubics.
        let f = |t: f64| t * t * t - t;
        let df = |t: f64| 3.0 * t * t - 1.0;
        let tc = 0.3;
        let times: Vec<f64> = (0..5).map(|k| k as f64 * tc).collect();
        let s = DMatrix::from_iterator(1, 5, times.iter().map(|&t| f(t)));
        let m = DMatrix::from_iterator(1, 5, times.iter().map(|&t| df(t)));
        let sig = Sampled::hermite("test", tc, s, m).unwrap();
        let mut p = SignalPoint::zeros(1);
        for &t in &[0.05, 0.31, 0.77, 1.1] {
            eval_at(&sig, t, &mut p);
            assert!((p.value[0] - f(t)).abs() < 1e-13);
            assert!((p.rate[0] - df(t)).abs() < 1e-12);
            assert!((p.accel[0] - 6.0 * t).abs() < 1e-11);
        }
    }

    #[test]
    fn cubic_hold_is_c1_with_rest_ends() {
        let sig = ramp(Hold::Cubic);
        let mut left = SignalPoint::zeros(1);
        let mut right = SignalPoint::zeros(1);
        sig.eval(0, 0.5, &mut left);
        sig.eval(1, 0.0, &mut right);
        assert!((left.value[0] - right.value[0]).abs() < 1e-15);
        assert!((left.rate[0] - right.rate[0]).abs() < 1e-14);
        assert!((right.rate[0] - 4.0).abs() < 1e-14); // (4 − 0) / (2 · 0.5)
        sig.eval(0, 0.0, &mut left);
        assert_eq!(left.rate[0], 0.0);
    }

    #[test]
    fn bad_samples_are_named() {
        let s = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, f64::NAN, 2.0]);
        let e = Sampled::new("motor command", 0.01, s, Hold::Zoh).unwrap_err();
        assert_eq!(
            e.to_string(),
            "motor command sample 0, channel 2 = NaN, expected finite"
        );
        let e = Sampled::new("x", -1.0, DMatrix::zeros(1, 1), Hold::Zoh).unwrap_err();
        assert!(e.to_string().contains("period"));
    }
}
