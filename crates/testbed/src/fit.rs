//! Fit of a second-order transfer function to a measured frequency response.
//!
//! # Model family
//!
//! G(s; θ) = (b₁ s + ω_n²) / (s² + 2ζω_n s + ω_n²): DC gain 1 and, for b₁ ≥ 0, a zero in the
//! left half-plane — the paper's two constraints (section 6.2). [`ModelFamily::NoZero`] fixes
//! b₁ = 0 (the paper's result); [`ModelFamily::LeftHalfPlaneZero`] fits b₁ ≥ 0.
//!
//! # Estimator
//!
//! Weighted nonlinear least squares on the complex error at the lines ω_k:
//!
//! ```text
//! min_θ Σ_k w_k² |G(jω_k; θ) − Ĝ_k|²,   θ = (ln ω_n, ln ζ, b₁),
//! ```
//!
//! with w_k = √2/σ̄_k from the per-line standard errors when the estimate has them, pooled over
//! neighbouring lines (each real component then has unit variance, so the cost per degree of
//! freedom is ≈ 1 for a model that fits to the noise), else w_k = 1/|Ĝ_k| (relative error). Logarithms keep ω_n and ζ positive.
//!
//! 1. Start: Levy's linearised fit. Multiplying by the denominator makes the error linear in
//!    (a₁, a₀, b₁) = (2ζω_n, ω_n², b₁):  a₁ (jω Ĝ) + a₀ (Ĝ − 1) − b₁ (jω) = ω² Ĝ, solved in the
//!    weighted least-squares sense. If it gives a₀ ≤ 0 or a₁ ≤ 0, the start is the resonance read
//!    off the data: ω_n at the largest |Ĝ|, ζ = 1/(2 max|Ĝ|) clamped to [0.01, 1].
//! 2. Levenberg–Marquardt with Marquardt's scaling: (JᵀJ + μ diag JᵀJ) δ = −Jᵀr, μ divided by 3
//!    after a successful step and multiplied by 4 after a failed one, analytic Jacobian.
//! 3. The bound b₁ ≥ 0: if the free optimum has b₁ < 0 the bound is active, and the constrained
//!    optimum is the fit with b₁ = 0 (reported by [`Fit::zero_constraint_active`]).
//!
//! Parameter standard errors come from the Gauss–Newton covariance (JᵀJ)⁻¹ s², s² the weighted
//! cost per degree of freedom.
//!
//! # Why hand-written
//!
//! The levenberg-marquardt crate (0.15, after MINPACK's lmder) was run on the same weighted
//! residuals and analytic Jacobian from the same Levy start, for [`ModelFamily::NoZero`] on the
//! paper's plant (4 periods, vision noise 0.01 rad) and on the eight random plants of the
//! identification tests. It finds the same optimum (ω_n and ζ agree to ≤ 1.2e-10 relative,
//! the cost to 9 digits) in 4–7 residual evaluations where this iteration takes 3–13 steps,
//! and both take about 30 µs a fit (here 27–31 µs including the covariance and the line table,
//! the crate 31–37 µs for the start and the iteration alone; a 2-core machine under load).
//! The crate is built on nalgebra 0.34 while the workspace uses 0.35: a switch compiles a
//! second nalgebra and simba (7 crates new to the workspace), converts every vector between
//! the two, and still needs this module's own code for the bound b₁ ≥ 0 and for JᵀJ at the
//! optimum (the standard errors). For three parameters and an iteration of about 50 lines,
//! the fit stays here.

use nalgebra::{Complex, DMatrix, DVector, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Result, TestbedError};
use crate::frf::FrequencyResponse;
use crate::plant::SecondOrder;

/// Which transfer functions the fit searches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ModelFamily {
    /// G(s) = ω_n² / (s² + 2ζω_n s + ω_n²): negligible transmission damping (the paper's result).
    #[default]
    NoZero,
    /// G(s) = (b₁ s + ω_n²) / (s² + 2ζω_n s + ω_n²) with b₁ ≥ 0.
    LeftHalfPlaneZero,
}

/// Settings of the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitSettings {
    /// Model family (default [`ModelFamily::NoZero`]).
    pub family: ModelFamily,
    /// Largest number of Levenberg–Marquardt iterations (default 200).
    pub max_iterations: usize,
    /// Stop when a step lowers the cost by less than this fraction (default 1e-12).
    pub tolerance: f64,
}

impl Default for FitSettings {
    fn default() -> Self {
        Self {
            family: ModelFamily::NoZero,
            max_iterations: 200,
            tolerance: 1e-12,
        }
    }
}

/// How the fit ended (a numerical outcome, not an error).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FitStatus {
    /// The cost stopped decreasing.
    Converged,
    /// The iteration limit was reached first.
    IterationLimit,
}

/// How the lines were weighted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Weighting {
    /// By the per-line standard errors pooled over neighbouring lines: w_k = √2/σ̄_k.
    StandardError,
    /// By the measured magnitude: w_k = 1/|Ĝ_k| (one period, no noise estimate).
    Relative,
}

/// Measured and fitted response at one line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineFit {
    /// Line frequency (Hz).
    pub frequency_hz: f64,
    /// Measured Ĝ(jω).
    pub measured: Complex<f64>,
    /// Fitted G(jω).
    pub model: Complex<f64>,
    /// |G − Ĝ| / |Ĝ|.
    pub relative_error: f64,
    /// 20 log₁₀(|G|/|Ĝ|) (dB).
    pub magnitude_error_db: f64,
    /// arg G − arg Ĝ, wrapped to (−180°, 180°] (degrees).
    pub phase_error_deg: f64,
}

/// The fitted plant and the fit's quality.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The fitted transfer function.
    pub model: SecondOrder,
    /// The family searched.
    pub family: ModelFamily,
    /// How the iteration ended.
    pub status: FitStatus,
    /// Levenberg–Marquardt iterations taken (after the bound became active, of the refit).
    pub iterations: usize,
    /// True when the free fit wanted b₁ < 0 and the bound b₁ = 0 was applied.
    pub zero_constraint_active: bool,
    /// How the lines were weighted.
    pub weighting: Weighting,
    /// √(Σ|G − Ĝ|² / Σ|Ĝ|²): the unweighted relative residual.
    pub normalised_residual: f64,
    /// Weighted cost per degree of freedom, Σ w²|G − Ĝ|² / (2K − p); ≈ 1 when the model fits to
    /// the noise and the weights are standard errors.
    pub cost_per_dof: f64,
    /// Standard error of ω_n (rad/s).
    pub natural_frequency_std: f64,
    /// Standard error of ζ.
    pub damping_ratio_std: f64,
    /// Per-line comparison, lowest frequency first.
    pub lines: Vec<LineFit>,
}

/// Fits a second-order plant to `frf` (see the module docs). Errors when the lines are fewer
/// than the parameters allow to judge (2K − p < 1).
pub fn fit_second_order(frf: &FrequencyResponse, settings: &FitSettings) -> Result<Fit> {
    let free = match settings.family {
        ModelFamily::NoZero => 2,
        ModelFamily::LeftHalfPlaneZero => 3,
    };
    let k = frf.lines.len();
    if 2 * k <= free {
        return Err(TestbedError::TooFewSamples {
            item: "frequency-response lines for the fit".to_owned(),
            found: k,
            needed: free / 2 + 1,
        });
    }
    let data = FitData::new(frf);
    let with_zero = settings.family == ModelFamily::LeftHalfPlaneZero;
    let mut run = levenberg_marquardt(&data, levy_start(&data, with_zero), with_zero, settings);
    let mut zero_constraint_active = false;
    if with_zero && run.params[2] < 0.0 {
        run = levenberg_marquardt(&data, levy_start(&data, false), false, settings);
        zero_constraint_active = true;
    }
    let p = run.params;
    let model = SecondOrder::with_zero(p[0].exp(), p[1].exp(), p[2].max(0.0))?;
    let dof = (2 * k - if zero_constraint_active { 2 } else { free }) as f64;
    let cost_per_dof = run.cost / dof;
    let covariance = run
        .normal_matrix
        .try_inverse()
        .map(|c| c * cost_per_dof)
        .unwrap_or_else(|| Matrix3::from_element(f64::INFINITY));
    let lines = data
        .omega
        .iter()
        .zip(&data.measured)
        .map(|(&w, &measured)| {
            let g = model.response(w);
            LineFit {
                frequency_hz: w / std::f64::consts::TAU,
                measured,
                model: g,
                relative_error: (g - measured).norm() / measured.norm(),
                magnitude_error_db: 20.0 * (g.norm() / measured.norm()).log10(),
                phase_error_deg: (g / measured).arg().to_degrees(),
            }
        })
        .collect();
    let residual2: f64 = data
        .omega
        .iter()
        .zip(&data.measured)
        .map(|(&w, g)| (model.response(w) - g).norm_sqr())
        .sum();
    let data2: f64 = data.measured.iter().map(|g| g.norm_sqr()).sum();
    Ok(Fit {
        model,
        family: settings.family,
        status: run.status,
        iterations: run.iterations,
        zero_constraint_active,
        weighting: data.weighting,
        normalised_residual: (residual2 / data2).sqrt(),
        cost_per_dof,
        natural_frequency_std: model.natural_frequency() * covariance[(0, 0)].sqrt(),
        damping_ratio_std: model.damping_ratio() * covariance[(1, 1)].sqrt(),
        lines,
    })
}

/// An identification as one serialisable record: the fitted model, its standard errors, the
/// fit's quality and the per-line fit — the JSON of `flextraj identify --json` and the dict of
/// the Python `identify`. Enumerations are written by their variant names ("NoZero",
/// "Converged", "StandardError"); a standard error with no estimate (a singular normal matrix)
/// is written `null` and reads back as +∞.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitRecord {
    /// The fitted transfer function.
    pub model: ModelRecord,
    /// Standard error of ω_n (rad/s).
    #[serde(deserialize_with = "null_as_infinite")]
    pub natural_frequency_std_rad_s: f64,
    /// Standard error of ζ.
    #[serde(deserialize_with = "null_as_infinite")]
    pub damping_ratio_std: f64,
    /// The family searched.
    pub family: ModelFamily,
    /// How the iteration ended.
    pub status: FitStatus,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// Whether the bound b₁ ≥ 0 is active.
    pub zero_constraint_active: bool,
    /// How the lines were weighted.
    pub weighting: Weighting,
    /// √(Σ|G − Ĝ|² / Σ|Ĝ|²).
    pub normalised_residual: f64,
    /// Weighted cost per degree of freedom.
    pub cost_per_dof: f64,
    /// Samples per excitation period of the frequency response.
    pub samples_per_period: usize,
    /// Periods averaged.
    pub periods_used: usize,
    /// The lines.
    pub lines: Vec<LineRecord>,
}

/// The fitted G(s) = (b₁ s + a₀)/(s² + a₁ s + a₀) of a [`FitRecord`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelRecord {
    /// [b₁, a₀].
    pub numerator: [f64; 2],
    /// [1, a₁, a₀].
    pub denominator: [f64; 3],
    /// ω_n (rad/s).
    pub natural_frequency_rad_s: f64,
    /// ω_n / 2π (Hz).
    pub natural_frequency_hz: f64,
    /// ζ.
    pub damping_ratio: f64,
    /// The zero −a₀/b₁ as a positive rate (rad/s), if any.
    pub zero_rad_s: Option<f64>,
}

/// One line of a [`FitRecord`]: complex values as [re, im].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineRecord {
    /// Line frequency (Hz).
    pub f_hz: f64,
    /// Measured Ĝ as [re, im].
    pub measured: [f64; 2],
    /// Fitted G as [re, im].
    pub model: [f64; 2],
    /// |G − Ĝ| / |Ĝ|.
    pub relative_error: f64,
    /// 20 log₁₀(|G|/|Ĝ|) (dB).
    pub magnitude_error_db: f64,
    /// arg G − arg Ĝ (degrees).
    pub phase_error_deg: f64,
}

impl FitRecord {
    /// The record of `fit`, made from the frequency response `frf`.
    pub fn new(fit: &Fit, frf: &FrequencyResponse) -> Self {
        let g = &fit.model;
        let (a1, a0) = g.denominator();
        Self {
            model: ModelRecord {
                numerator: [g.zero_coefficient(), a0],
                denominator: [1.0, a1, a0],
                natural_frequency_rad_s: g.natural_frequency(),
                natural_frequency_hz: g.natural_frequency_hz(),
                damping_ratio: g.damping_ratio(),
                zero_rad_s: g.zero(),
            },
            natural_frequency_std_rad_s: fit.natural_frequency_std,
            damping_ratio_std: fit.damping_ratio_std,
            family: fit.family,
            status: fit.status,
            iterations: fit.iterations,
            zero_constraint_active: fit.zero_constraint_active,
            weighting: fit.weighting,
            normalised_residual: fit.normalised_residual,
            cost_per_dof: fit.cost_per_dof,
            samples_per_period: frf.samples_per_period,
            periods_used: frf.periods_used,
            lines: fit
                .lines
                .iter()
                .map(|l| LineRecord {
                    f_hz: l.frequency_hz,
                    measured: [l.measured.re, l.measured.im],
                    model: [l.model.re, l.model.im],
                    relative_error: l.relative_error,
                    magnitude_error_db: l.magnitude_error_db,
                    phase_error_deg: l.phase_error_deg,
                })
                .collect(),
        }
    }
}

/// A number, or `null` for a standard error without an estimate, read as +∞.
fn null_as_infinite<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

/// Lines as the fit uses them: ω_k (rad/s), Ĝ_k and weights w_k.
struct FitData {
    omega: Vec<f64>,
    measured: Vec<Complex<f64>>,
    weight: Vec<f64>,
    weighting: Weighting,
}

impl FitData {
    fn new(frf: &FrequencyResponse) -> Self {
        let omega = frf
            .lines
            .iter()
            .map(|l| std::f64::consts::TAU * l.frequency_hz)
            .collect();
        let measured: Vec<Complex<f64>> = frf.lines.iter().map(|l| l.response).collect();
        let sigmas: Option<Vec<f64>> = frf.lines.iter().map(|l| l.std_error).collect();
        let (weight, weighting) = match sigmas {
            Some(s) if s.iter().all(|&x| x > 0.0) => {
                let w = smoothed(&s)
                    .into_iter()
                    .map(|x| std::f64::consts::SQRT_2 / x)
                    .collect();
                (w, Weighting::StandardError)
            }
            _ => (
                measured.iter().map(|g| 1.0 / g.norm()).collect(),
                Weighting::Relative,
            ),
        };
        Self {
            omega,
            measured,
            weight,
            weighting,
        }
    }
}

/// Per-line standard errors pooled over their neighbours: σ̄_k² is the mean of σ_j² over
/// |j − k| ≤ [`POOL_HALF_WIDTH`]. From P periods each σ_k carries only 2(P − 1) degrees of
/// freedom; pooling five lines gives five times more, and the noise spectrum is smooth across a
/// few line spacings.
fn smoothed(sigma: &[f64]) -> Vec<f64> {
    (0..sigma.len())
        .map(|k| {
            let window = &sigma
                [k.saturating_sub(POOL_HALF_WIDTH)..(k + POOL_HALF_WIDTH + 1).min(sigma.len())];
            (window.iter().map(|s| s * s).sum::<f64>() / window.len() as f64).sqrt()
        })
        .collect()
}

/// Half-width (in lines) of the window over which standard errors are pooled.
const POOL_HALF_WIDTH: usize = 2;

/// Levy's linearised fit, returning the start θ = (ln ω_n, ln ζ, b₁).
fn levy_start(data: &FitData, with_zero: bool) -> Vector3<f64> {
    let cols = if with_zero { 3 } else { 2 };
    let rows = 2 * data.omega.len();
    let mut a = DMatrix::zeros(rows, cols);
    let mut b = DVector::zeros(rows);
    for (i, ((&w, &g), &wt)) in data
        .omega
        .iter()
        .zip(&data.measured)
        .zip(&data.weight)
        .enumerate()
    {
        let s = Complex::new(0.0, w);
        let terms = [s * g, g - 1.0, -s];
        let rhs = -(s * s * g);
        for (part, row) in [(0, 2 * i), (1, 2 * i + 1)] {
            let pick = |c: Complex<f64>| if part == 0 { c.re } else { c.im };
            for (j, t) in terms.iter().take(cols).enumerate() {
                a[(row, j)] = wt * pick(*t);
            }
            b[row] = wt * pick(rhs);
        }
    }
    let solution = a.svd(true, true).solve(&b, 1e-14).ok();
    match solution {
        Some(x) if x[0] > 0.0 && x[1] > 0.0 && x.iter().all(|v| v.is_finite()) => {
            let omega_n = x[1].sqrt();
            let b1 = if with_zero { x[2].max(0.0) } else { 0.0 };
            Vector3::new(omega_n.ln(), (x[0] / (2.0 * omega_n)).ln(), b1)
        }
        _ => resonance_start(data),
    }
}

/// Start read off the data: the line of largest |Ĝ| and its height 1/(2ζ).
fn resonance_start(data: &FitData) -> Vector3<f64> {
    let (i, g) = data
        .measured
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
        .expect("the fit has at least two lines");
    let zeta = (0.5 / g.norm()).clamp(0.01, 1.0);
    Vector3::new(data.omega[i].ln(), zeta.ln(), 0.0)
}

/// G(jω) for raw parameters θ = (ln ω_n, ln ζ, b₁), b₁ unrestricted in sign.
fn model_response(p: &Vector3<f64>, omega: f64) -> Complex<f64> {
    let (w, z) = (p[0].exp(), p[1].exp());
    let s = Complex::new(0.0, omega);
    (s * p[2] + w * w) / (s * s + s * (2.0 * z * w) + w * w)
}

/// ∂G(jω)/∂θ for θ = (ln ω_n, ln ζ, b₁).
fn model_gradient(p: &Vector3<f64>, omega: f64) -> [Complex<f64>; 3] {
    let (w, z) = (p[0].exp(), p[1].exp());
    let s = Complex::new(0.0, omega);
    let num = s * p[2] + w * w;
    let den = s * s + s * (2.0 * z * w) + w * w;
    let den2 = den * den;
    let d_w = (den * (2.0 * w) - num * (s * (2.0 * z) + 2.0 * w)) / den2;
    let d_z = -(num * s * (2.0 * w)) / den2;
    [d_w * w, d_z * z, s / den]
}

struct LmRun {
    params: Vector3<f64>,
    cost: f64,
    normal_matrix: Matrix3<f64>,
    iterations: usize,
    status: FitStatus,
}

/// Weighted cost Σ w²|G − Ĝ|², normal matrix JᵀJ and gradient Jᵀr at `p`. With `with_zero`
/// false the b₁ row and column are replaced by the identity, freezing b₁.
fn normal_equations(
    data: &FitData,
    p: &Vector3<f64>,
    with_zero: bool,
) -> (f64, Matrix3<f64>, Vector3<f64>) {
    let mut cost = 0.0;
    let mut jtj = Matrix3::zeros();
    let mut jtr = Vector3::zeros();
    for ((&w, &g), &wt) in data.omega.iter().zip(&data.measured).zip(&data.weight) {
        let r = (model_response(p, w) - g) * wt;
        let grad = model_gradient(p, w).map(|d| d * wt);
        cost += r.norm_sqr();
        for i in 0..3 {
            jtr[i] += grad[i].re * r.re + grad[i].im * r.im;
            for j in 0..3 {
                jtj[(i, j)] += grad[i].re * grad[j].re + grad[i].im * grad[j].im;
            }
        }
    }
    if !with_zero {
        jtj.row_mut(2).fill(0.0);
        jtj.column_mut(2).fill(0.0);
        jtj[(2, 2)] = 1.0;
        jtr[2] = 0.0;
    }
    (cost, jtj, jtr)
}

fn levenberg_marquardt(
    data: &FitData,
    start: Vector3<f64>,
    with_zero: bool,
    settings: &FitSettings,
) -> LmRun {
    let mut p = start;
    let (mut cost, mut jtj, mut jtr) = normal_equations(data, &p, with_zero);
    let mut mu = 1e-3;
    for iteration in 1..=settings.max_iterations {
        let mut damped = jtj;
        for i in 0..3 {
            damped[(i, i)] += mu * jtj[(i, i)].max(1e-12);
        }
        let step = damped.cholesky().map(|c| c.solve(&(-jtr)));
        let accepted = step.and_then(|d| {
            let trial = p + d;
            let (c, a, g) = normal_equations(data, &trial, with_zero);
            (c.is_finite() && c < cost).then_some((trial, c, a, g))
        });
        match accepted {
            Some((trial, c, a, g)) => {
                let decrease = (cost - c) / cost.max(f64::MIN_POSITIVE);
                (p, cost, jtj, jtr) = (trial, c, a, g);
                mu = (mu / 3.0).max(1e-15);
                if decrease < settings.tolerance {
                    return LmRun::done(p, cost, jtj, iteration, FitStatus::Converged);
                }
            }
            None => {
                mu *= 4.0;
                if mu > 1e15 {
                    return LmRun::done(p, cost, jtj, iteration, FitStatus::Converged);
                }
            }
        }
    }
    LmRun::done(
        p,
        cost,
        jtj,
        settings.max_iterations,
        FitStatus::IterationLimit,
    )
}

impl LmRun {
    fn done(
        params: Vector3<f64>,
        cost: f64,
        normal_matrix: Matrix3<f64>,
        iterations: usize,
        status: FitStatus,
    ) -> Self {
        Self {
            params,
            cost,
            normal_matrix,
            iterations,
            status,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frf::FrfLine;

    fn exact_frf(g: &SecondOrder, freqs: impl Iterator<Item = f64>) -> FrequencyResponse {
        FrequencyResponse {
            lines: freqs
                .map(|f| FrfLine {
                    frequency_hz: f,
                    response: g.response(std::f64::consts::TAU * f),
                    std_error: None,
                    input_amplitude: 1.0,
                })
                .collect(),
            samples_per_period: 2000,
            periods_used: 1,
            step: 0.05,
        }
    }

    #[test]
    fn gradient_matches_central_differences() {
        let p = Vector3::new(0.7f64.ln(), 0.2f64.ln(), 0.3);
        let grad = model_gradient(&p, 0.9);
        let e = 1e-6;
        for (i, analytic) in grad.iter().enumerate() {
            let mut plus = p;
            let mut minus = p;
            plus[i] += e;
            minus[i] -= e;
            let numeric = (model_response(&plus, 0.9) - model_response(&minus, 0.9)) / (2.0 * e);
            assert!(
                (analytic - numeric).norm() < 1e-8,
                "{analytic} vs {numeric}"
            );
        }
    }

    #[test]
    fn exact_data_give_the_plant_back() {
        let truth = SecondOrder::paper();
        let frf = exact_frf(&truth, (1..=40).map(|k| 0.01 * k as f64));
        let fit = fit_second_order(&frf, &FitSettings::default()).unwrap();
        assert_eq!(fit.status, FitStatus::Converged);
        assert!((fit.model.natural_frequency() / truth.natural_frequency() - 1.0).abs() < 1e-9);
        assert!((fit.model.damping_ratio() / truth.damping_ratio() - 1.0).abs() < 1e-9);
        assert!(fit.normalised_residual < 1e-9);
    }

    #[test]
    fn a_zero_is_found_when_present_and_clamped_when_not() {
        let truth = SecondOrder::with_zero(0.5, 0.15, 0.05).unwrap();
        let frf = exact_frf(&truth, (1..=40).map(|k| 0.01 * k as f64));
        let settings = FitSettings {
            family: ModelFamily::LeftHalfPlaneZero,
            ..FitSettings::default()
        };
        let fit = fit_second_order(&frf, &settings).unwrap();
        assert!(!fit.zero_constraint_active);
        assert!((fit.model.zero_coefficient() - 0.05).abs() < 1e-8);
        assert!((fit.model.natural_frequency() - 0.5).abs() < 1e-8);

        // Data from a plant with a right-half-plane zero (b1 < 0): the bound must bind.
        let omega: Vec<f64> = (1..=40)
            .map(|k| std::f64::consts::TAU * 0.01 * k as f64)
            .collect();
        let mut frf = exact_frf(&truth, (1..=40).map(|k| 0.01 * k as f64));
        let rhp = Vector3::new(0.5f64.ln(), 0.15f64.ln(), -0.05);
        for (line, w) in frf.lines.iter_mut().zip(omega) {
            line.response = model_response(&rhp, w);
        }
        let fit = fit_second_order(&frf, &settings).unwrap();
        assert!(fit.zero_constraint_active);
        assert_eq!(fit.model.zero_coefficient(), 0.0);
    }

    #[test]
    fn too_few_lines_are_refused() {
        let frf = exact_frf(&SecondOrder::paper(), [0.05].into_iter());
        let e = fit_second_order(&frf, &FitSettings::default()).unwrap_err();
        assert!(e.to_string().contains("lines for the fit"), "{e}");
    }
}
