//! Frequency response at the excited lines of a periodic excitation.
//!
//! # Estimator
//!
//! The record is cut into whole periods of N samples (N found from the command's exact
//! periodicity, or given). The first `discard_periods` periods hold the start-up transient and are
//! dropped; on each remaining period p the DFT
//!
//! ```text
//! U_p(k) = Σ_{n=0}^{N−1} u_p[n] e^{−j2πkn/N},   Y_p(k) likewise,
//! ```
//!
//! is taken at every excited bin k (|U(k)| at least `min_line_fraction` of the largest bin), and
//! the response is the ratio of the period means, Ĝ(k) = Ȳ(k)/Ū(k). With P ≥ 2 periods the
//! spread of the per-period ratios Y_p/U_p gives the standard error of Ĝ(k),
//! σ(k) = std_p(Y_p/U_p)/√P, used to weight the fit.
//!
//! # Zero-order hold
//!
//! The command is a staircase: sample u_k held over [t_k, t_k + h). The ratio of sampled spectra is
//! then the plant seen through the hold, G(jω) e^{−jωh/2} sinc(ωh/2) (sinc x = sin x / x), plus
//! aliases G(j(ω + m 2π/h)) that a low-pass plant makes negligible (for the paper's plant at
//! 0.5 Hz and h = 0.05 s, below 10⁻⁴ relative). With `zero_order_hold` set, the estimate is divided
//! by the hold's response so that Ĝ is the continuous-time G(jω).

use std::f64::consts::TAU;

use nalgebra::Complex;

use crate::error::{Result, TestbedError};
use crate::record::Record;

/// What the frequency-response estimator is asked to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfSettings {
    /// Samples per excitation period; `None` finds the shortest exact period of q_m.
    pub samples_per_period: Option<usize>,
    /// Leading periods dropped as transient (default 1).
    pub discard_periods: usize,
    /// Keep only lines inside [lowest, highest] (Hz); `None` keeps every excited line.
    pub band_hz: Option<[f64; 2]>,
    /// A DFT bin counts as excited when |U(k)| ≥ this fraction of the largest bin (default 0.05).
    pub min_line_fraction: f64,
    /// The command was zero-order held: divide the estimate by the hold's response (default true).
    pub zero_order_hold: bool,
}

impl Default for FrfSettings {
    fn default() -> Self {
        Self {
            samples_per_period: None,
            discard_periods: 1,
            band_hz: None,
            min_line_fraction: 0.05,
            zero_order_hold: true,
        }
    }
}

/// The response at one excited line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfLine {
    /// Line frequency (Hz).
    pub frequency_hz: f64,
    /// Estimated G(jω) = q/q_m (dimensionless, complex).
    pub response: Complex<f64>,
    /// Standard error of `response` (absolute, same units), when two or more periods were used.
    pub std_error: Option<f64>,
    /// Amplitude of the command line (rad).
    pub input_amplitude: f64,
}

/// Estimated frequency response at the excited lines, lowest frequency first.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponse {
    /// The lines.
    pub lines: Vec<FrfLine>,
    /// Samples per period N.
    pub samples_per_period: usize,
    /// Periods averaged (after discarding the transient ones).
    pub periods_used: usize,
    /// Sample period h (s).
    pub step: f64,
}

/// Estimates the frequency response of q/q_m from a record of a periodic excitation.
///
/// Errors: a constant q_m or q ([`TestbedError::NoExcitation`]), a q_m that is not periodic
/// ([`TestbedError::NotPeriodic`]), fewer than one whole period left after the discarded ones or
/// fewer than 3 excited lines in the band ([`TestbedError::TooFewSamples`]).
pub fn estimate_frf(record: &Record, settings: &FrfSettings) -> Result<FrequencyResponse> {
    for (column, values) in [("q_m", record.q_m()), ("q", record.q())] {
        let (lo, hi) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
            return Err(TestbedError::NoExcitation {
                column,
                peak_to_peak: hi - lo,
            });
        }
    }
    let n = match settings.samples_per_period {
        Some(n) if n >= 4 => n,
        Some(n) => {
            return Err(TestbedError::TooFewSamples {
                item: "samples per period".to_owned(),
                found: n,
                needed: 4,
            })
        }
        None => find_period(record.q_m()).ok_or(TestbedError::NotPeriodic {
            duration: record.len() as f64 * record.step(),
        })?,
    };
    let periods = record.len() / n;
    let needed = settings.discard_periods + 1;
    if periods < needed {
        return Err(TestbedError::TooFewSamples {
            item: format!(
                "whole periods of {n} samples ({} s) in the record, with {} discarded as transient",
                n as f64 * record.step(),
                settings.discard_periods
            ),
            found: periods,
            needed,
        });
    }
    let used = periods - settings.discard_periods;
    let first = settings.discard_periods * n;
    let u = &record.q_m()[first..first + used * n];
    let y = &record.q()[first..first + used * n];

    let h = record.step();
    let f0 = 1.0 / (n as f64 * h);
    let mean_u = dft_bins(u, n, used);
    let largest = mean_u.iter().skip(1).map(|c| c.norm()).fold(0.0, f64::max);
    let excited: Vec<usize> = (1..mean_u.len())
        .filter(|&k| mean_u[k].norm() >= settings.min_line_fraction * largest)
        .filter(|&k| {
            settings
                .band_hz
                .is_none_or(|[lo, hi]| (lo - 1e-9 * f0..=hi + 1e-9 * f0).contains(&(k as f64 * f0)))
        })
        .collect();
    if excited.len() < 3 {
        return Err(TestbedError::TooFewSamples {
            item: format!(
                "excited lines (|U| ≥ {} of the largest) in the band",
                settings.min_line_fraction
            ),
            found: excited.len(),
            needed: 3,
        });
    }

    let lines = excited
        .into_iter()
        .map(|k| {
            let spectra: Vec<(Complex<f64>, Complex<f64>)> = u
                .chunks_exact(n)
                .zip(y.chunks_exact(n))
                .map(|(up, yp)| (dft_bin(up, k), dft_bin(yp, k)))
                .collect();
            let u_mean = spectra.iter().map(|s| s.0).sum::<Complex<f64>>() / used as f64;
            let y_mean = spectra.iter().map(|s| s.1).sum::<Complex<f64>>() / used as f64;
            let hold = if settings.zero_order_hold {
                zero_order_hold_response(TAU * k as f64 * f0, h)
            } else {
                Complex::new(1.0, 0.0)
            };
            let response = y_mean / u_mean / hold;
            let std_error = (used >= 2).then(|| {
                let var = spectra
                    .iter()
                    .map(|(up, yp)| (yp / up / hold - response).norm_sqr())
                    .sum::<f64>()
                    / (used - 1) as f64;
                (var / used as f64).sqrt()
            });
            FrfLine {
                frequency_hz: k as f64 * f0,
                response,
                std_error,
                input_amplitude: 2.0 * u_mean.norm() / n as f64,
            }
        })
        .collect();
    Ok(FrequencyResponse {
        lines,
        samples_per_period: n,
        periods_used: used,
        step: h,
    })
}

/// Response of a zero-order hold of period `h` (s) at `omega` (rad/s), normalised to 1 at DC:
/// (1 − e^{−jωh}) / (jωh) = e^{−jωh/2} sin(ωh/2)/(ωh/2).
pub fn zero_order_hold_response(omega: f64, h: f64) -> Complex<f64> {
    let x = omega * h / 2.0;
    let sinc = if x == 0.0 { 1.0 } else { x.sin() / x };
    Complex::from_polar(sinc, -x)
}

/// The shortest N ≥ 4 such that u[i + N] = u[i] (to 10⁻³ of the peak, so that data printed
/// with a few digits still qualify) over the record, with at
/// least two whole periods in it.
fn find_period(u: &[f64]) -> Option<usize> {
    let peak = u.iter().fold(0.0f64, |p, v| p.max(v.abs()));
    let tol = 1e-3 * peak;
    (4..=u.len() / 2).find(|&n| u.iter().zip(&u[n..]).all(|(a, b)| (a - b).abs() <= tol))
}

/// DFT bin k of one period `x` (length N).
fn dft_bin(x: &[f64], k: usize) -> Complex<f64> {
    let n = x.len();
    let w = Complex::from_polar(1.0, -TAU * k as f64 / n as f64);
    // Horner evaluation of Σ x[i] wⁱ from the last sample down (exact bin, no leakage).
    x.iter()
        .rev()
        .fold(Complex::new(0.0, 0.0), |acc, &xi| acc * w + xi)
}

/// Magnitudes are not needed per period to find the excited bins: the DFT is linear, so the
/// bins of the mean period are the mean of the periods' bins. Returns bins 0 … ⌈N/2⌉ − 1 (below
/// the Nyquist bin) of the mean period.
fn dft_bins(x: &[f64], n: usize, periods: usize) -> Vec<Complex<f64>> {
    let mut mean = vec![0.0; n];
    for period in x.chunks_exact(n).take(periods) {
        mean.iter_mut()
            .zip(period)
            .for_each(|(m, v)| *m += v / periods as f64);
    }
    (0..n.div_ceil(2)).map(|k| dft_bin(&mean, k)).collect()
}
