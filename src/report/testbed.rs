//! Figures of the single-joint testbed that no folder report draws: the Bode diagram of an
//! identification (`flextraj identify --plot`).

use crate::testbed::Fit;
use crate::Error;
use flextraj_plot::figures::{bode, FrequencyResponse};
use flextraj_plot::Figure;
use nalgebra::Complex;

/// Bode diagram of the fitted model (a line over a log grid spanning the lines, widened by 2 on
/// each side) and of the measured lines (markers), phases unwrapped.
pub fn bode_figure(fit: &Fit) -> Result<Figure, Error> {
    let lo = fit.lines.first().map_or(0.01, |l| l.frequency_hz) / 2.0;
    let hi = fit.lines.last().map_or(1.0, |l| l.frequency_hz) * 2.0;
    let model_f: Vec<f64> = (0..400)
        .map(|i| lo * (hi / lo).powf(i as f64 / 399.0))
        .collect();
    let model_g: Vec<Complex<f64>> = model_f
        .iter()
        .map(|f| fit.model.response(std::f64::consts::TAU * f))
        .collect();
    let data_f: Vec<f64> = fit.lines.iter().map(|l| l.frequency_hz).collect();
    let data_g: Vec<Complex<f64>> = fit.lines.iter().map(|l| l.measured).collect();
    let gains = |g: &[Complex<f64>]| g.iter().map(|c| c.norm()).collect::<Vec<_>>();
    let (model_gain, model_phase) = (gains(&model_g), unwrapped_phase(&model_g));
    let (data_gain, data_phase) = (gains(&data_g), unwrapped_phase(&data_g));
    let label = format!(
        "model: f_n = {:.4} Hz, ζ = {:.4}",
        fit.model.natural_frequency_hz(),
        fit.model.damping_ratio()
    );
    let model = FrequencyResponse {
        label: &label,
        frequency: &model_f,
        gain: &model_gain,
        phase: &model_phase,
    };
    let data = FrequencyResponse {
        label: "measured",
        frequency: &data_f,
        gain: &data_gain,
        phase: &data_phase,
    };
    Ok(bode(&model, Some(&data))?)
}

/// Phases (rad) of `g` unwrapped along the sequence, starting in (−π, π].
fn unwrapped_phase(g: &[Complex<f64>]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(g.len());
    for c in g {
        let raw = c.arg();
        let phase = match out.last() {
            Some(&prev) => {
                raw + std::f64::consts::TAU * ((prev - raw) / std::f64::consts::TAU).round()
            }
            None => raw,
        };
        out.push(phase);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::unwrapped_phase;
    use nalgebra::Complex;

    #[test]
    fn phases_are_unwrapped_across_minus_pi() {
        // A phase falling steadily from 0 to −3π: no jump of 2π between neighbours.
        let g: Vec<Complex<f64>> = (0..=30)
            .map(|k| Complex::from_polar(1.0, -std::f64::consts::PI * k as f64 / 10.0))
            .collect();
        let p = unwrapped_phase(&g);
        for (k, w) in p.windows(2).enumerate() {
            assert!(
                (w[1] - w[0] + std::f64::consts::PI / 10.0).abs() < 1e-12,
                "{k}: {w:?}"
            );
        }
        assert!((p[30] + 3.0 * std::f64::consts::PI).abs() < 1e-12);
    }
}
