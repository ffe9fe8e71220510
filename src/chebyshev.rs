//! Adaptive piecewise Chebyshev interpolation of smooth vector-valued functions of one variable,
//! with exact first and second derivatives of the interpolant.
//!
//! Along a fixed path the rigid-body terms of the feedforward are functions of the path variable
//! λ alone (see [`crate::pathdyn`]). They are smooth (analytic on each smooth piece of the path),
//! so a Chebyshev series converges geometrically: a few dozen coefficients reproduce them to
//! near machine precision, and the derivatives d/dλ, d²/dλ² come exactly from the series.
//!
//! # Method
//!
//! On an interval [lo, hi], with x = (2λ − lo − hi)/(hi − lo) ∈ [−1, 1], the interpolant of degree
//! n through the n + 1 Chebyshev points of the first kind x_j = cos(π (j + ½)/(n + 1)) is
//! p(x) = Σ_{k=0}^{n} c_k T_k(x) with c_k = (2 − δ_{k0})/(n + 1) Σ_j f(x_j) T_k(x_j) (a discrete
//! cosine transform). The degree doubles from 8 until the last quarter of the coefficients falls
//! below `tol` times the largest coefficient of that component (or a tenth of the largest of all
//! components, whichever is larger, so that a component that is zero up to rounding does not
//! hold the fit back); an interval that does not converge by `max_degree` is halved.
//!
//! Rounding noise in f puts a floor under the tail that no halving lowers; an interval whose
//! tail is already below 1e-9 of its scale and that one halving did not shrink by 16 (a smooth
//! function's degree-8 tail shrinks by ≈ 2⁹ = 512) is taken as converged. Without that test
//! the fit of the path dynamics along 80 random waypoints took 99,417 pieces and 14 s; with
//! it, 6,143 pieces and 0.9 s. An interval is halved at most 12 times, and not at all once f
//! is not finite (a base mounted 1e308 m away made NaN, which never converges, and took
//! 2.4 GB before this bound).
//!
//! The derivative series follow from c'_{k−1} = c'_{k+1} + 2k c_k (k = n … 1), with c'_0 halved,
//! scaled by 2/(hi − lo) per derivative.
//!
//! # Evaluation cost
//!
//! The value series of every component and the two derivative series of the first `deriv`
//! components (the ones a caller differentiates: [`Chebyshev::fit_with_derivatives`]) are
//! *lanes*; each piece stores its coefficients lane-blocked, four lanes per block and degree
//! after degree within a block (`[block][k][lane]`). Evaluation computes the T_k(x) once by
//! their three-term recurrence, then runs each block's four accumulators through the degrees in
//! registers: (n + 1) multiply–adds per lane, no load or store of an accumulator in the degree
//! loop, and the four lanes of a block in one or two vector registers. Each lane is summed in
//! the order T_0, T_1, …, T_n, the order of the plain row-by-row sum.
//!
//! This small module is written here rather than taken from a crate because no maintained Rust
//! crate offers adaptive vector-valued Chebyshev interpolation with derivative series and an
//! allocation-free evaluation.

use std::f64::consts::PI;

/// Smallest scale, relative to the largest component, against which a component's tail is
/// judged.
const RELATIVE_FLOOR: f64 = 0.1;

/// Settings of the adaptive fit.
#[derive(Clone, Copy, Debug)]
pub struct FitSettings {
    /// Relative tolerance on the trailing coefficients (per component, relative to its scale).
    pub tol: f64,
    /// Absolute floor below which a coefficient counts as zero.
    pub abs_tol: f64,
    /// Largest degree tried on one interval before it is halved.
    pub max_degree: usize,
    /// Smallest interval length; a piece this short that has not converged is kept as it is.
    pub min_width: f64,
}

impl Default for FitSettings {
    fn default() -> Self {
        Self {
            tol: 1e-14,
            abs_tol: 1e-300,
            max_degree: 64,
            min_width: 1e-6,
        }
    }
}

/// Lanes per coefficient block (module doc).
const BLOCK: usize = 4;

/// One Chebyshev piece on [lo, hi].
#[derive(Clone, Debug)]
struct Piece {
    lo: f64,
    hi: f64,
    /// Number of coefficients per series (degree + 1).
    len: usize,
    /// Coefficients lane-blocked (module doc): entry `b * len + k` holds degree k of lanes
    /// 4b … 4b + 3, the lanes being the values of all `dim` components, then the first
    /// derivatives of the first `deriv` components, then their second derivatives; lanes past
    /// the last are zero.
    blocks: Vec<[f64; BLOCK]>,
}

/// A piecewise Chebyshev interpolant of a function R → R^dim on [lo, hi], with the first two
/// derivatives of its first `deriv` components.
#[derive(Clone, Debug)]
pub struct Chebyshev {
    dim: usize,
    deriv: usize,
    pieces: Vec<Piece>,
    max_len: usize,
}

/// The interpolant's value and first two derivatives at one point, written by
/// [`Chebyshev::eval_into`]: `value` has `dim` entries, `d1` and `d2` one per component with
/// derivatives.
pub struct Jet<'a> {
    /// f(λ).
    pub value: &'a mut [f64],
    /// df/dλ.
    pub d1: &'a mut [f64],
    /// d²f/dλ².
    pub d2: &'a mut [f64],
}

impl Chebyshev {
    /// Fits `f` on each interval `[breaks[i], breaks[i+1]]` separately (the function need only
    /// be smooth inside each interval), with the derivatives of every component. `f(λ, out)`
    /// writes the `dim` components at λ.
    ///
    /// `breaks` must be strictly increasing with at least two entries; the caller guarantees it.
    pub fn fit<F>(breaks: &[f64], dim: usize, settings: FitSettings, f: F) -> Self
    where
        F: FnMut(f64, &mut [f64]),
    {
        Self::fit_with_derivatives(breaks, dim, dim, settings, f)
    }

    /// [`Self::fit`], keeping the derivative series of the first `deriv` ≤ `dim` components only
    /// (the others are evaluated as values alone). The pieces and coefficients are those of
    /// [`Self::fit`]: the fit judges every component.
    pub fn fit_with_derivatives<F>(
        breaks: &[f64],
        dim: usize,
        deriv: usize,
        settings: FitSettings,
        mut f: F,
    ) -> Self
    where
        F: FnMut(f64, &mut [f64]),
    {
        debug_assert!(breaks.len() >= 2);
        let deriv = deriv.min(dim);
        let mut pieces = Vec::new();
        let mut buf = vec![0.0; dim];
        for w in breaks.windows(2) {
            fit_interval(
                w[0],
                w[1],
                (dim, deriv),
                &settings,
                &mut f,
                &mut buf,
                &mut pieces,
                f64::INFINITY,
                0,
            );
        }
        let max_len = pieces.iter().map(|p| p.len).max().unwrap_or(1);
        Self {
            dim,
            deriv,
            pieces,
            max_len,
        }
    }

    /// Number of components.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of components with derivative series (the first ones).
    pub fn deriv(&self) -> usize {
        self.deriv
    }

    /// Number of pieces and the largest number of coefficients on one piece.
    pub fn size(&self) -> (usize, usize) {
        (self.pieces.len(), self.max_len)
    }

    fn lanes(&self) -> usize {
        self.dim + 2 * self.deriv
    }

    /// Length of the scratch buffer [`Self::eval_into`] needs.
    pub fn scratch_len(&self) -> usize {
        self.max_len + self.lanes().div_ceil(BLOCK) * BLOCK
    }

    /// Evaluates value and first two derivatives at `lambda` (clamped to the fitted range) into
    /// `jet`. `scratch` holds at least [`Self::scratch_len`] entries. Allocation-free.
    pub fn eval_into(&self, lambda: f64, scratch: &mut [f64], jet: Jet<'_>) {
        let lanes = self.eval_lanes(lambda, scratch);
        let (d, e) = (self.dim, self.deriv);
        jet.value.copy_from_slice(&lanes[..d]);
        jet.d1.copy_from_slice(&lanes[d..d + e]);
        jet.d2.copy_from_slice(&lanes[d + e..d + 2 * e]);
    }

    /// Evaluates every lane at `lambda` (clamped to the fitted range) and returns them, in
    /// `scratch` (at least [`Self::scratch_len`] entries): the `dim` values, then the first
    /// derivatives of the first [`Self::deriv`] components, then their second derivatives.
    /// Allocation-free.
    pub fn eval_lanes<'s>(&self, lambda: f64, scratch: &'s mut [f64]) -> &'s [f64] {
        let piece = self.piece_at(lambda);
        let x = ((2.0 * lambda - piece.lo - piece.hi) / (piece.hi - piece.lo)).clamp(-1.0, 1.0);
        let len = piece.len;
        let (t, acc) = scratch.split_at_mut(self.max_len);
        let t = &mut t[..len];
        t[0] = 1.0;
        if len > 1 {
            t[1] = x;
        }
        for k in 2..len {
            t[k] = 2.0 * x * t[k - 1] - t[k - 2];
        }
        accumulate(&piece.blocks, t, acc);
        &acc[..self.lanes()]
    }

    fn piece_at(&self, lambda: f64) -> &Piece {
        // Pieces are few (usually one per path segment): a binary search on their upper ends.
        let idx = self
            .pieces
            .partition_point(|p| p.hi < lambda)
            .min(self.pieces.len() - 1);
        &self.pieces[idx]
    }
}

/// `acc[4b + l] = Σ_k blocks[b len + k][l] T_k` for every block b (len = `t.len()`).
///
/// On x86-64 processors with AVX the same loop is compiled for 256-bit registers and chosen at
/// run time: one multiply and one add per block and degree instead of two of each. The sums are
/// the same, in the same order and without fused multiply–adds, so both versions give the same
/// bits.
#[inline]
fn accumulate(blocks: &[[f64; BLOCK]], t: &[f64], acc: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the processor supports AVX (checked just above), the only requirement of
        // `accumulate_avx`.
        unsafe { accumulate_avx(blocks, t, acc) };
        return;
    }
    accumulate_blocks(blocks, t, acc);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn accumulate_avx(blocks: &[[f64; BLOCK]], t: &[f64], acc: &mut [f64]) {
    accumulate_blocks(blocks, t, acc);
}

#[inline(always)]
fn accumulate_blocks(blocks: &[[f64; BLOCK]], t: &[f64], acc: &mut [f64]) {
    let len = t.len();
    for (out, coefs) in acc.chunks_exact_mut(BLOCK).zip(blocks.chunks_exact(len)) {
        // Four independent sums in registers, each in the order T_0 … T_n.
        let mut a = [0.0f64; BLOCK];
        for (c, &tk) in coefs.iter().zip(t) {
            a[0] += c[0] * tk;
            a[1] += c[1] * tk;
            a[2] += c[2] * tk;
            a[3] += c[3] * tk;
        }
        out.copy_from_slice(&a);
    }
}

/// Largest tail (relative to its component's scale) at which a fit that stops improving under
/// halving is taken as converged: the function's own rounding noise, not a lack of smoothness.
const NOISE_CEILING: f64 = 1e-9;
/// Least reduction of the relative tail that one halving must bring for the fit to keep
/// splitting. A smooth function's degree-n tail shrinks by ≈ 2^(n+1) per halving (512 at
/// degree 8); rounding noise does not shrink at all.
const HALVING_GAIN: f64 = 16.0;

/// Most halvings of one interval between breaks (at most 2¹² = 4,096 pieces on it): a function
/// that has not converged by then is not smooth at any useful scale.
const MAX_DEPTH: u32 = 12;

#[allow(clippy::too_many_arguments)]
fn fit_interval<F>(
    lo: f64,
    hi: f64,
    (dim, deriv): (usize, usize),
    settings: &FitSettings,
    f: &mut F,
    buf: &mut [f64],
    out: &mut Vec<Piece>,
    parent_tail: f64,
    depth: u32,
) where
    F: FnMut(f64, &mut [f64]),
{
    let mut n = 8usize;
    loop {
        let coeffs = chebyshev_coefficients(lo, hi, n, dim, f, buf);
        let len = n + 1;
        // A component's tail is judged against its own scale, but never against less than
        // RELATIVE_FLOOR times the largest component: a component that is zero up to rounding
        // (a wrench axis the path never loads) would otherwise never converge.
        let scale_of = |i: usize| {
            (0..len)
                .map(|k| coeffs[k * dim + i].abs())
                .fold(0.0, f64::max)
        };
        let global = (0..dim).map(scale_of).fold(0.0, f64::max);
        let tail_start = len - len / 4;
        let mut converged = true;
        // The worst tail relative to its component's scale.
        let mut tail = 0.0f64;
        for i in 0..dim {
            let scale = scale_of(i).max(RELATIVE_FLOOR * global);
            for k in tail_start..len {
                let c = coeffs[k * dim + i].abs();
                converged &= c <= settings.tol * scale + settings.abs_tol;
                if scale > 0.0 {
                    tail = tail.max(c / scale);
                }
            }
        }
        // Rounding noise in f (inverse dynamics sums large terms that cancel) puts a floor
        // under the tail that no halving lowers: without this test a noisy piece would split
        // down to `min_width` (measured: 99,417 pieces and 14 s for 80 random waypoints).
        let plateau = n * 2 > settings.max_degree
            && tail <= NOISE_CEILING
            && tail * HALVING_GAIN > parent_tail;
        // A function that is not finite cannot be fitted by splitting (NaN never converges):
        // the piece is kept as it is, and the caller's checks of the outputs name the cause.
        let hopeless = coeffs.iter().any(|c| !c.is_finite())
            || (n * 2 > settings.max_degree && depth >= MAX_DEPTH);
        if converged
            || plateau
            || hopeless
            || (n * 2 > settings.max_degree && hi - lo <= settings.min_width)
        {
            out.push(make_piece(lo, hi, len, (dim, deriv), coeffs));
            return;
        }
        if n * 2 > settings.max_degree {
            let mid = 0.5 * (lo + hi);
            fit_interval(
                lo,
                mid,
                (dim, deriv),
                settings,
                f,
                buf,
                out,
                tail,
                depth + 1,
            );
            fit_interval(
                mid,
                hi,
                (dim, deriv),
                settings,
                f,
                buf,
                out,
                tail,
                depth + 1,
            );
            return;
        }
        n *= 2;
    }
}

/// Coefficients of the degree-n interpolant through the Chebyshev points of the first kind.
fn chebyshev_coefficients<F>(
    lo: f64,
    hi: f64,
    n: usize,
    dim: usize,
    f: &mut F,
    buf: &mut [f64],
) -> Vec<f64>
where
    F: FnMut(f64, &mut [f64]),
{
    let len = n + 1;
    let mut values = vec![0.0; len * dim];
    for j in 0..len {
        let x = (PI * (j as f64 + 0.5) / len as f64).cos();
        let lambda = 0.5 * (lo + hi) + 0.5 * (hi - lo) * x;
        f(lambda, buf);
        values[j * dim..(j + 1) * dim].copy_from_slice(buf);
    }
    let mut coeffs = vec![0.0; len * dim];
    for k in 0..len {
        let w = if k == 0 { 1.0 } else { 2.0 } / len as f64;
        for j in 0..len {
            let tk = (PI * k as f64 * (j as f64 + 0.5) / len as f64).cos();
            for i in 0..dim {
                coeffs[k * dim + i] += w * tk * values[j * dim + i];
            }
        }
    }
    coeffs
}

/// Derivative series of a Chebyshev series (same layout, one fewer meaningful row; the
/// returned vector keeps `len` rows with the last set to zero), scaled by `scale`.
fn derivative(coeffs: &[f64], len: usize, dim: usize, scale: f64) -> Vec<f64> {
    let mut d = vec![0.0; len * dim];
    if len < 2 {
        return d;
    }
    for i in 0..dim {
        // c'_{k-1} = c'_{k+1} + 2 k c_k, for k = len-1 down to 1.
        let mut next = 0.0; // c'_{k+1}
        let mut cur = 0.0; // c'_k
        for k in (1..len).rev() {
            let prev = next + 2.0 * k as f64 * coeffs[k * dim + i];
            d[(k - 1) * dim + i] = prev;
            next = cur;
            cur = prev;
        }
        d[i] *= 0.5;
    }
    for v in &mut d {
        *v *= scale;
    }
    d
}

fn make_piece(lo: f64, hi: f64, len: usize, (dim, deriv): (usize, usize), c0: Vec<f64>) -> Piece {
    let scale = 2.0 / (hi - lo);
    let c1 = derivative(&c0, len, dim, scale);
    let c2 = derivative(&c1, len, dim, scale);
    // Lane l at degree k: values of every component, then the derivatives of the first `deriv`.
    let coefficient = |lane: usize, k: usize| {
        if lane < dim {
            c0[k * dim + lane]
        } else if lane < dim + deriv {
            c1[k * dim + lane - dim]
        } else if lane < dim + 2 * deriv {
            c2[k * dim + lane - dim - deriv]
        } else {
            0.0
        }
    };
    let blocks = (dim + 2 * deriv).div_ceil(BLOCK);
    let mut out = Vec::with_capacity(blocks * len);
    for b in 0..blocks {
        for k in 0..len {
            out.push(std::array::from_fn(|l| coefficient(b * BLOCK + l, k)));
        }
    }
    Piece {
        lo,
        hi,
        len,
        blocks: out,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(ch: &Chebyshev, x: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let d = ch.dim();
        let (mut v, mut d1, mut d2) = (vec![0.0; d], vec![0.0; d], vec![0.0; d]);
        let mut s = vec![0.0; ch.scratch_len()];
        ch.eval_into(
            x,
            &mut s,
            Jet {
                value: &mut v,
                d1: &mut d1,
                d2: &mut d2,
            },
        );
        (v, d1, d2)
    }

    #[test]
    fn reproduces_analytic_functions_and_their_derivatives() {
        let ch = Chebyshev::fit(&[0.0, 1.0], 3, FitSettings::default(), |x, out| {
            out[0] = (3.0 * x).sin();
            out[1] = (x * x).exp();
            out[2] = 1.0 / (1.0 + x);
        });
        for i in 0..=50 {
            let x = i as f64 / 50.0;
            let (v, d1, d2) = eval(&ch, x);
            let ex = [
                (
                    (3.0 * x).sin(),
                    3.0 * (3.0 * x).cos(),
                    -9.0 * (3.0 * x).sin(),
                ),
                (
                    (x * x).exp(),
                    2.0 * x * (x * x).exp(),
                    (2.0 + 4.0 * x * x) * (x * x).exp(),
                ),
                (
                    1.0 / (1.0 + x),
                    -1.0 / (1.0 + x).powi(2),
                    2.0 / (1.0 + x).powi(3),
                ),
            ];
            for c in 0..3 {
                assert!(
                    (v[c] - ex[c].0).abs() < 1e-13 * ex[c].0.abs().max(1.0),
                    "value {c} at {x}"
                );
                assert!(
                    (d1[c] - ex[c].1).abs() < 1e-11,
                    "d1 {c} at {x}: {} vs {}",
                    d1[c],
                    ex[c].1
                );
                assert!(
                    (d2[c] - ex[c].2).abs() < 1e-8,
                    "d2 {c} at {x}: {} vs {}",
                    d2[c],
                    ex[c].2
                );
            }
        }
    }

    /// The blocked evaluation gives the bits of the plain row-by-row sum
    /// Σ_k c_k T_k (accumulated from 0 in the order k = 0 … n), for values and derivatives.
    #[test]
    fn blocked_evaluation_equals_the_row_by_row_sum_bit_for_bit() {
        let f = |x: f64, out: &mut [f64]| {
            for (i, o) in out.iter_mut().enumerate() {
                *o = (1.0 + i as f64 * x).sin() * (0.3 * x * i as f64).exp();
            }
        };
        let (lo, hi, dim) = (0.2, 0.9, 7);
        for deriv in [7, 3, 0] {
            // A loose tolerance: one piece of degree 8, whose nodes the test knows.
            let settings = FitSettings {
                max_degree: 8,
                tol: 1e-3,
                ..FitSettings::default()
            };
            let ch = Chebyshev::fit_with_derivatives(&[lo, hi], dim, deriv, settings, f);
            assert_eq!(ch.size().0, 1, "one piece on a short interval");
            let len = ch.size().1;
            let mut buf = vec![0.0; dim];
            let c0 = chebyshev_coefficients(lo, hi, len - 1, dim, &mut { f }, &mut buf);
            let c1 = derivative(&c0, len, dim, 2.0 / (hi - lo));
            let c2 = derivative(&c1, len, dim, 2.0 / (hi - lo));
            let mut scratch = vec![0.0; ch.scratch_len()];
            for j in 0..=40 {
                let lambda = lo + (hi - lo) * j as f64 / 40.0;
                let x = ((2.0 * lambda - lo - hi) / (hi - lo)).clamp(-1.0, 1.0);
                let mut t = vec![1.0, x];
                for k in 2..len {
                    t.push(2.0 * x * t[k - 1] - t[k - 2]);
                }
                let sum = |c: &[f64], i: usize| {
                    let mut acc = 0.0;
                    for (k, tk) in t.iter().enumerate().take(len) {
                        acc += c[k * dim + i] * tk;
                    }
                    acc
                };
                let lanes = ch.eval_lanes(lambda, &mut scratch).to_vec();
                for (i, v) in lanes[..dim].iter().enumerate() {
                    assert_eq!(v.to_bits(), sum(&c0, i).to_bits(), "value {i}");
                }
                for i in 0..deriv {
                    assert_eq!(lanes[dim + i].to_bits(), sum(&c1, i).to_bits(), "d1 {i}");
                    assert_eq!(lanes[dim + deriv + i].to_bits(), sum(&c2, i).to_bits());
                }
            }
        }
    }

    #[test]
    fn piecewise_fit_handles_a_kink_at_a_break() {
        // |x - 0.3| is smooth on each side of the break.
        let ch = Chebyshev::fit(&[0.0, 0.3, 1.0], 1, FitSettings::default(), |x, out| {
            out[0] = (x - 0.3).abs();
        });
        assert_eq!(ch.size().0, 2);
        for &x in &[0.0, 0.1, 0.29, 0.31, 0.7, 1.0] {
            let (v, d1, _) = eval(&ch, x);
            assert!((v[0] - (x - 0.3f64).abs()).abs() < 1e-14);
            assert!((d1[0] - (x - 0.3f64).signum()).abs() < 1e-12);
        }
    }

    #[test]
    fn a_component_that_is_rounding_noise_does_not_stall_the_fit() {
        let ch = Chebyshev::fit(&[0.0, 1.0], 2, FitSettings::default(), |x, out| {
            out[0] = 1e3 * x.sin();
            // Deterministic "noise" at the level of rounding.
            out[1] = 1e-17 * ((x * 1e6).sin() * 1e3).fract();
        });
        assert_eq!(ch.size().0, 1, "one piece suffices");
    }

    #[test]
    fn splits_intervals_that_need_a_high_degree() {
        let settings = FitSettings {
            max_degree: 16,
            ..FitSettings::default()
        };
        let ch = Chebyshev::fit(&[0.0, 1.0], 1, settings, |x, out| out[0] = (40.0 * x).sin());
        assert!(ch.size().0 > 1);
        for i in 0..=100 {
            let x = i as f64 / 100.0;
            let (v, _, _) = eval(&ch, x);
            assert!((v[0] - (40.0 * x).sin()).abs() < 1e-12);
        }
    }
}
