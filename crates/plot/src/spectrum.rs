//! Fourier magnitude of sampled signals, for the spectrum figure ([`crate::figures::spectrum`],
//! paper Fig. 10): does a motion excite the arm's flexible modes?
//!
//! # Maths
//!
//! A signal `x(t)` known at `t_k = k Δt`, `k = 0 … n−1`, and zero outside, has the continuous
//! Fourier transform `X(f) = ∫ x(t) e^{−j2πft} dt`, approximated by the rectangle rule
//!
//! ```text
//! X(f_m) ≈ Δt Σ_k x_k e^{−j2π m k / N},   f_m = m / (N Δt),  m = 0 … N/2,
//! ```
//!
//! computed with one FFT of length `N ≥ n` (zero padding refines the frequency grid; it does
//! not change the transform). For a signal that is smooth and vanishes with its first
//! derivatives at both ends the rule is accurate to `O(Δt⁴)` or better. Units: `|X|` is the
//! unit of `x` times seconds, `f` is in Hz.
//!
//! A point-to-point motion `q(t)` does not vanish at the end (it rests at its goal), but its
//! rate `q̇(t)` does. Since `q(t) − q(0)` is the integral of `q̇`, its transform is
//! `Q̇(f) / (j2πf)` for `f > 0` (plus a Dirac term at `f = 0`), so
//! [`SpectrumPlanner::motion_magnitude`] returns `|Q(f)| = |Q̇(f)| / (2πf)` on the bins `f > 0`
//! (unit of `q` times seconds, e.g. rad·s). This is the "magnitude response of the desired
//! trajectory" of the paper, free of the leakage that a plain FFT of `q` would show.
//!
//! # Cost
//!
//! A [`SpectrumPlanner`] plans its FFT and allocates its buffers once; each call then works in
//! them and in the caller's [`Spectrum`], without allocating once that has grown to size.

use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

use crate::error::Error;

/// A one-sided magnitude spectrum.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Spectrum {
    /// Bin frequencies, Hz, increasing.
    pub frequency: Vec<f64>,
    /// Fourier magnitude at each bin, in the signal's unit times seconds.
    pub magnitude: Vec<f64>,
}

/// A planned FFT of fixed length with its buffers, reused across calls.
pub struct SpectrumPlanner {
    fft: Arc<dyn Fft<f64>>,
    buffer: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl std::fmt::Debug for SpectrumPlanner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpectrumPlanner")
            .field("len", &self.len())
            .finish()
    }
}

impl SpectrumPlanner {
    /// A planner for FFTs of length `n_fft` (≥ 2; powers of two are fastest).
    pub fn new(n_fft: usize) -> Result<Self, Error> {
        if n_fft < 2 {
            return Err(Error::InvalidValue {
                item: "FFT length".into(),
                value: n_fft as f64,
                expected: "≥ 2",
            });
        }
        let fft = FftPlanner::new().plan_fft_forward(n_fft);
        let scratch = vec![Complex::default(); fft.get_inplace_scratch_len()];
        Ok(Self {
            fft,
            buffer: vec![Complex::default(); n_fft],
            scratch,
        })
    }

    /// A planner whose length is the power of two at least `oversampling × len` (zero padding
    /// by that factor gives a frequency grid `oversampling` times finer than `1 / (len Δt)`).
    pub fn for_signal(len: usize, oversampling: usize) -> Result<Self, Error> {
        Self::new(
            (len.max(1) * oversampling.max(1))
                .next_power_of_two()
                .max(2),
        )
    }

    /// The FFT length `N`.
    pub fn len(&self) -> usize {
        self.buffer.len()
    }

    /// Always false: a planner has at least two bins (kept for the `len` convention).
    pub fn is_empty(&self) -> bool {
        self.buffer.is_empty()
    }

    /// `|X(f_m)|` for `m = 0 … N/2` of `samples` taken every `dt` seconds (see the module
    /// docs), written into `out`.
    pub fn fourier_magnitude(
        &mut self,
        samples: &[f64],
        dt: f64,
        out: &mut Spectrum,
    ) -> Result<(), Error> {
        self.transform(samples, dt)?;
        let n = self.len();
        let bins = n / 2 + 1;
        out.frequency.clear();
        out.magnitude.clear();
        out.frequency
            .extend((0..bins).map(|m| m as f64 / (n as f64 * dt)));
        out.magnitude
            .extend(self.buffer[..bins].iter().map(|c| dt * c.norm()));
        Ok(())
    }

    /// `|Q(f_m)| = |Q̇(f_m)| / (2π f_m)` for `m = 1 … N/2` from the rate `rate` of a motion,
    /// sampled every `dt` seconds from rest to rest (see the module docs), written into `out`.
    pub fn motion_magnitude(
        &mut self,
        rate: &[f64],
        dt: f64,
        out: &mut Spectrum,
    ) -> Result<(), Error> {
        self.fourier_magnitude(rate, dt, out)?;
        out.frequency.remove(0);
        out.magnitude.remove(0);
        for (m, f) in out.magnitude.iter_mut().zip(&out.frequency) {
            *m /= std::f64::consts::TAU * f;
        }
        Ok(())
    }

    /// Loads `samples` zero-padded into the buffer and transforms it in place.
    fn transform(&mut self, samples: &[f64], dt: f64) -> Result<(), Error> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::InvalidValue {
                item: "sample period Δt [s]".into(),
                value: dt,
                expected: "finite and > 0",
            });
        }
        if samples.len() > self.len() {
            return Err(Error::Shape {
                item: format!("signal for an FFT of length {}", self.len()),
                what: "samples",
                got: samples.len(),
                expected: self.len(),
            });
        }
        if let Some((k, &v)) = samples.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::InvalidValue {
                item: format!("signal sample {k}"),
                value: v,
                expected: "a finite number",
            });
        }
        for (b, &s) in self.buffer.iter_mut().zip(samples) {
            *b = Complex::new(s, 0.0);
        }
        for b in &mut self.buffer[samples.len()..] {
            *b = Complex::default();
        }
        self.fft
            .process_with_scratch(&mut self.buffer, &mut self.scratch);
        Ok(())
    }
}

/// One-shot [`SpectrumPlanner::fourier_magnitude`] with 4× zero padding.
pub fn fourier_magnitude(samples: &[f64], dt: f64) -> Result<Spectrum, Error> {
    let mut out = Spectrum::default();
    SpectrumPlanner::for_signal(samples.len(), 4)?.fourier_magnitude(samples, dt, &mut out)?;
    Ok(out)
}

/// One-shot [`SpectrumPlanner::motion_magnitude`] with 4× zero padding.
pub fn motion_magnitude(rate: &[f64], dt: f64) -> Result<Spectrum, Error> {
    let mut out = Spectrum::default();
    SpectrumPlanner::for_signal(rate.len(), 4)?.motion_magnitude(rate, dt, &mut out)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    fn sinc(x: f64) -> f64 {
        if x.abs() < 1e-12 {
            1.0
        } else {
            (PI * x).sin() / (PI * x)
        }
    }

    #[test]
    fn a_sampled_pulse_gives_the_dirichlet_kernel_exactly() {
        let (n, dt) = (50, 0.02);
        let pulse = vec![1.0; n];
        let mut planner = SpectrumPlanner::new(512).unwrap();
        let mut s = Spectrum::default();
        planner.fourier_magnitude(&pulse, dt, &mut s).unwrap();
        assert_eq!(s.frequency.len(), 257);
        for (&f, &m) in s.frequency.iter().zip(&s.magnitude).skip(1) {
            let exact = dt * ((PI * f * n as f64 * dt).sin() / (PI * f * dt).sin()).abs();
            assert!((m - exact).abs() < 1e-12, "f = {f}: {m} vs {exact}");
        }
        assert!((s.magnitude[0] - n as f64 * dt).abs() < 1e-12);
    }

    #[test]
    fn a_gaussian_transforms_into_a_gaussian() {
        let (dt, sigma, t0) = (0.01, 0.5, 5.0);
        let x: Vec<f64> = (0..1001)
            .map(|k| (-(k as f64 * dt - t0).powi(2) / (2.0 * sigma * sigma)).exp())
            .collect();
        let s = fourier_magnitude(&x, dt).unwrap();
        let peak = sigma * TAU.sqrt();
        for (&f, &m) in s.frequency.iter().zip(&s.magnitude) {
            let exact = peak * (-2.0 * PI * PI * sigma * sigma * f * f).exp();
            assert!((m - exact).abs() < 1e-9 * peak, "f = {f}: {m} vs {exact}");
        }
    }

    #[test]
    fn a_cosine_bell_motion_matches_its_closed_form() {
        // q̇(t) = (Δ/T)(1 − cos 2πt/T) on [0, T]: q goes from 0 to Δ.
        let (delta, period, dt): (f64, f64, f64) = (0.7, 10.0, 1e-3);
        let n = (period / dt).round() as usize;
        let rate: Vec<f64> = (0..=n)
            .map(|k| delta / period * (1.0 - (TAU * k as f64 * dt / period).cos()))
            .collect();
        let s = motion_magnitude(&rate, dt).unwrap();
        assert!(s.frequency[0] > 0.0);
        for (&f, &m) in s.frequency.iter().zip(&s.magnitude).take(2000) {
            let u = f * period;
            let exact =
                delta * (sinc(u) + 0.5 * sinc(u - 1.0) + 0.5 * sinc(u + 1.0)).abs() / (TAU * f);
            assert!(
                (m - exact).abs() < 1e-8 * delta * period,
                "f = {f}: {m} vs {exact}"
            );
        }
    }

    #[test]
    fn the_fft_agrees_with_a_direct_sum() {
        let dt = 0.05;
        let x: Vec<f64> = (0..37).map(|k| ((k * k) % 11) as f64 - 4.0).collect();
        let mut planner = SpectrumPlanner::new(64).unwrap();
        let mut s = Spectrum::default();
        planner.fourier_magnitude(&x, dt, &mut s).unwrap();
        for m in [0usize, 1, 7, 20, 32] {
            let f = m as f64 / (64.0 * dt);
            let (re, im) = x.iter().enumerate().fold((0.0, 0.0), |(re, im), (k, &v)| {
                let phase = -TAU * f * k as f64 * dt;
                (re + v * phase.cos(), im + v * phase.sin())
            });
            let direct = dt * (re * re + im * im).sqrt();
            assert!((s.magnitude[m] - direct).abs() < 1e-12, "bin {m}");
        }
    }

    #[test]
    fn bad_inputs_are_refused() {
        let mut planner = SpectrumPlanner::new(8).unwrap();
        let mut s = Spectrum::default();
        assert!(planner.fourier_magnitude(&[1.0; 9], 0.1, &mut s).is_err());
        assert!(planner.fourier_magnitude(&[1.0; 4], 0.0, &mut s).is_err());
        assert!(planner
            .fourier_magnitude(&[1.0, f64::NAN], 0.1, &mut s)
            .is_err());
        assert!(SpectrumPlanner::new(1).is_err());
    }
}
