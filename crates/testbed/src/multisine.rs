//! Schroeder-phased multisine excitation for frequency-response identification.
//!
//! # Signal
//!
//! A sum of cosines at consecutive harmonics k = k_lo … k_hi of a base frequency f₀ (Hz), all of
//! one amplitude a (rad):
//!
//! ```text
//! u(t) = a Σ_{i=1}^{n} cos(2π k_i f₀ t + φ_i),   φ_i = −π i (i − 1) / n,
//! ```
//!
//! the Schroeder phases for a flat power spectrum (Schroeder 1970; Bayard 1993 uses them for plant
//! set estimation). They spread the lines' peaks in time so that the crest factor (peak over RMS)
//! stays near √2 … 1.8 instead of √(2n) for equal phases: more energy per line for a given peak
//! command. The general law for line powers p_j is φ_k = φ₁ − 2π Σ_{j<k} (k − j) p_j; with
//! p_j = 1/n it reduces to the above.
//!
//! # Sampling
//!
//! The command is sampled at a rate f_s (Hz) and zero-order held. The period 1/f₀ must hold an
//! integer number N = f_s/f₀ of samples: then each line falls exactly on a DFT bin of one period
//! and the identification has no leakage. The amplitude a is chosen so that the largest sampled
//! value over a period has magnitude equal to the requested peak.

use std::f64::consts::{PI, TAU};

use crate::error::{positive, Result, TestbedError};
use crate::limits::{check, num, MAX_DESIGN_WORK, MAX_HARMONICS, MAX_RECORD_SAMPLES};

/// What the user asks of a multisine excitation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultisineDesign {
    /// Base frequency f₀ (Hz): the line spacing and the inverse of the period.
    pub base_frequency_hz: f64,
    /// Excited band [lowest, highest] (Hz): every harmonic of f₀ inside it is excited.
    pub band_hz: [f64; 2],
    /// Peak command |u| over the sampled period (rad).
    pub peak: f64,
    /// Number of periods in the command (the identification discards the first, transient ones).
    pub periods: usize,
    /// Command sample rate f_s (Hz); f_s / f₀ must be an integer.
    pub rate_hz: f64,
}

/// A designed multisine: harmonics, Schroeder phases and the line amplitude that meets the peak.
#[derive(Debug, Clone, PartialEq)]
pub struct Multisine {
    design: MultisineDesign,
    samples_per_period: usize,
    harmonics: Vec<usize>,
    phases: Vec<f64>,
    amplitude: f64,
}

impl Multisine {
    /// Designs the multisine; errors name a parameter out of range, a band with no harmonic of
    /// f₀ below the Nyquist frequency f_s/2, or a period that is not a whole number of samples.
    pub fn design(design: MultisineDesign) -> Result<Self> {
        let f0 = positive("multisine base frequency f0 (Hz)", design.base_frequency_hz)?;
        let rate = positive("command rate (Hz)", design.rate_hz)?;
        positive("multisine peak command (rad)", design.peak)?;
        if design.periods == 0 {
            return Err(TestbedError::TooFewSamples {
                item: "multisine periods".to_owned(),
                found: 0,
                needed: 1,
            });
        }
        let ratio = rate / f0;
        let samples_per_period = ratio.round();
        check(
            || {
                format!(
                    "command rate {rate} Hz over base frequency f0 = {} Hz",
                    num(f0)
                )
            },
            "samples per multisine period",
            samples_per_period,
            MAX_RECORD_SAMPLES as u64,
            "MAX_RECORD_SAMPLES",
        )?;
        check(
            || {
                format!(
                    "{} periods of {samples_per_period} samples (f_s/f0 = {rate} Hz / {f0} Hz)",
                    design.periods
                )
            },
            "multisine command samples",
            design.periods as f64 * samples_per_period,
            MAX_RECORD_SAMPLES as u64,
            "MAX_RECORD_SAMPLES",
        )?;
        if (ratio - samples_per_period).abs() > 1e-9 * ratio || samples_per_period < 4.0 {
            return Err(TestbedError::InvalidParameter {
                item: "samples per multisine period f_s/f0".to_owned(),
                value: ratio,
                expected: "an integer ≥ 4 (choose f0 = f_s / N)".to_owned(),
            });
        }
        let samples_per_period = samples_per_period as usize;
        let [lo, hi] = design.band_hz;
        let nyquist = samples_per_period.div_ceil(2) - 1;
        let k_lo = ((lo / f0) - 1e-9).ceil().max(1.0);
        let k_hi = ((hi / f0) + 1e-9).floor().min(nyquist as f64);
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) || k_hi < k_lo {
            return Err(TestbedError::InvalidParameter {
                item: format!("multisine band upper edge (Hz), lower edge {lo} Hz"),
                value: hi,
                expected: format!(
                    "a band containing a multiple of f0 = {f0} Hz between {f0} Hz and the \
                     Nyquist limit {} Hz",
                    nyquist as f64 * f0
                ),
            });
        }
        let lines = check(
            || format!("band [{lo}, {hi}] Hz at base frequency f0 = {} Hz", num(f0)),
            "multisine lines",
            k_hi - k_lo + 1.0,
            MAX_HARMONICS as u64,
            "MAX_HARMONICS",
        )?;
        check(
            || format!("{lines} lines over {samples_per_period} samples per period"),
            "line evaluations to design the multisine",
            lines as f64 * samples_per_period as f64,
            MAX_DESIGN_WORK,
            "MAX_DESIGN_WORK",
        )?;
        let harmonics: Vec<usize> = (k_lo as usize..=k_hi as usize).collect();
        let n = harmonics.len() as f64;
        let phases = (0..harmonics.len())
            .map(|i| -PI * (i as f64) * (i as f64 + 1.0) / n)
            .collect();
        let mut signal = Self {
            design,
            samples_per_period,
            harmonics,
            phases,
            amplitude: 1.0,
        };
        let unit_peak = (0..samples_per_period)
            .map(|k| signal.eval(k as f64 / rate).abs())
            .fold(0.0, f64::max);
        signal.amplitude = design.peak / unit_peak;
        Ok(signal)
    }

    /// The design this signal was built from.
    pub fn design_input(&self) -> &MultisineDesign {
        &self.design
    }

    /// Samples per period N = f_s / f₀.
    pub fn samples_per_period(&self) -> usize {
        self.samples_per_period
    }

    /// The excited harmonics k (line frequencies k f₀).
    pub fn harmonics(&self) -> &[usize] {
        &self.harmonics
    }

    /// The Schroeder phases φ_i (rad), one per harmonic.
    pub fn phases(&self) -> &[f64] {
        &self.phases
    }

    /// The amplitude a of each line (rad).
    pub fn line_amplitude(&self) -> f64 {
        self.amplitude
    }

    /// Crest factor of the sampled signal: peak / RMS over one period (RMS = a √(n/2)).
    pub fn crest_factor(&self) -> f64 {
        self.design.peak / (self.amplitude * (self.harmonics.len() as f64 / 2.0).sqrt())
    }

    /// The command u(t) (rad) at time `t` (s), as the continuous sum of cosines.
    pub fn eval(&self, t: f64) -> f64 {
        let w0 = TAU * self.design.base_frequency_hz;
        self.amplitude
            * self
                .harmonics
                .iter()
                .zip(&self.phases)
                .map(|(&k, &phi)| (w0 * k as f64 * t + phi).cos())
                .sum::<f64>()
    }

    /// Writes the whole command, `periods × N` samples u(k / f_s) (rad), into `out` (cleared
    /// first). One period is computed and repeated, so the periods are bit-identical.
    pub fn sample_into(&self, out: &mut Vec<f64>) {
        out.clear();
        let n = self.samples_per_period;
        out.reserve(n * self.design.periods);
        out.extend((0..n).map(|k| self.eval(k as f64 / self.design.rate_hz)));
        for _ in 1..self.design.periods {
            out.extend_from_within(0..n);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn design() -> MultisineDesign {
        MultisineDesign {
            base_frequency_hz: 0.01,
            band_hz: [0.01, 0.4],
            peak: 0.3,
            periods: 3,
            rate_hz: 20.0,
        }
    }

    #[test]
    fn lines_are_exact_dft_bins_with_equal_amplitude() {
        let m = Multisine::design(design()).unwrap();
        let mut u = Vec::new();
        m.sample_into(&mut u);
        let n = m.samples_per_period();
        assert_eq!(n, 2000);
        assert_eq!(u.len(), 3 * n);
        assert_eq!(m.harmonics(), (1..=40).collect::<Vec<_>>().as_slice());
        // DFT of one period: |U_k| = a N / 2 on the lines, 0 elsewhere.
        for k in 0..60 {
            let (mut re, mut im) = (0.0, 0.0);
            for (i, ui) in u[..n].iter().enumerate() {
                let arg = -TAU * (k * i) as f64 / n as f64;
                re += ui * arg.cos();
                im += ui * arg.sin();
            }
            let mag = (re * re + im * im).sqrt();
            let expected = if (1..=40).contains(&k) {
                m.line_amplitude() * n as f64 / 2.0
            } else {
                0.0
            };
            assert!(
                (mag - expected).abs() < 1e-9,
                "bin {k}: {mag} vs {expected}"
            );
        }
        let peak = u.iter().fold(0.0f64, |p, x| p.max(x.abs()));
        assert!((peak - 0.3).abs() < 1e-12);
    }

    #[test]
    fn schroeder_phases_keep_the_crest_factor_low() {
        let m = Multisine::design(design()).unwrap();
        // Equal phases would give √(2n) ≈ 8.9 for n = 40.
        assert!(m.crest_factor() < 2.0, "crest factor {}", m.crest_factor());
        assert!(m.crest_factor() >= 2f64.sqrt() * 0.99);
    }

    #[test]
    fn bad_designs_are_refused_with_the_reason() {
        let e = Multisine::design(MultisineDesign {
            base_frequency_hz: 0.03,
            ..design()
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("integer"), "{e}");
        let e = Multisine::design(MultisineDesign {
            band_hz: [11.0, 12.0],
            ..design()
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("Nyquist"), "{e}");
        let e = Multisine::design(MultisineDesign {
            peak: 0.0,
            ..design()
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("peak") && e.contains("> 0"), "{e}");
    }
}
