//! The single flexible-joint testbed: the identification command, a virtual measurement, the
//! identification of G(s) and the inverse-model command of a bounded-snap move.

use crate::compute::eta_of;
use crate::{json_to_py, OrPy, Res};
use anyhow::{bail, Context};
use flextraj::testbed::{
    estimate_frf, fit_second_order, inverse_command_into, mismatch_grid, naive_command_into,
    run_testbed, simulate_measurement, BoundedSnapMove, CommandGrid, FitRecord, FitSettings,
    FrfSettings, HoldSample, MismatchGrid, ModelFamily, Multisine, MultisineDesign, Record,
    Scenario, SecondOrder,
};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use std::path::PathBuf;

/// The plant G(s) = (b1 s + ω²)/(s² + 2ζω s + ω²); the paper's when ω and ζ are omitted.
fn plant(omega_n: Option<f64>, zeta: Option<f64>, zero: f64) -> Res<SecondOrder> {
    let paper = SecondOrder::paper();
    let w = omega_n.unwrap_or(paper.natural_frequency());
    let z = zeta.unwrap_or(paper.damping_ratio());
    Ok(if zero > 0.0 {
        SecondOrder::with_zero(w, z, zero)?
    } else {
        SecondOrder::new(w, z)?
    })
}

/// The Schroeder-phased multisine identification command of `flextraj multisine`: the
/// samples q_m (rad) at `rate` Hz.
#[pyfunction]
#[pyo3(signature = (f0=0.01, band=(0.01, 0.4), peak=0.3, periods=None, rate=20.0))]
fn multisine<'py>(
    py: Python<'py>,
    f0: f64,
    band: (f64, f64),
    peak: f64,
    periods: Option<&Bound<'py, PyAny>>,
    rate: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let periods: usize = crate::whole_opt("periods", periods, "a count ≥ 1")?.unwrap_or(4);
    let u = py
        .detach(|| -> Res<Vec<f64>> {
            let signal = Multisine::design(MultisineDesign {
                base_frequency_hz: f0,
                band_hz: [band.0, band.1],
                peak,
                periods,
                rate_hz: rate,
            })?;
            let mut u = Vec::new();
            signal.sample_into(&mut u);
            Ok(u)
        })
        .or_py()?;
    Ok(PyArray1::from_vec(py, u))
}

/// A virtual measurement of `command` (rad, zero-order held at `rate` Hz) through the plant
/// (the paper's G(s) by default), with Gaussian noise of standard deviation `noise` (rad):
/// returns (t, q_m, q).
#[pyfunction]
#[pyo3(signature = (command, rate=20.0, noise=0.0, seed=None, omega_n=None, zeta=None, zero=0.0))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn measure<'py>(
    py: Python<'py>,
    command: PyReadonlyArray1<'py, f64>,
    rate: f64,
    noise: f64,
    seed: Option<&Bound<'py, PyAny>>,
    omega_n: Option<f64>,
    zeta: Option<f64>,
    zero: f64,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let seed: u64 = crate::whole_opt("seed", seed, "a seed in [0, 2⁶⁴)")?.unwrap_or(0);
    let u = crate::compute::values(&command);
    let r = py
        .detach(|| -> Res<Record> {
            let g = plant(omega_n, zeta, zero)?;
            Ok(simulate_measurement(&g, &u, rate, noise, seed)?)
        })
        .or_py()?;
    Ok((
        PyArray1::from_slice(py, r.t()),
        PyArray1::from_slice(py, r.q_m()),
        PyArray1::from_slice(py, r.q()),
    ))
}

/// Identifies G(s) = q/q_m from a uniformly sampled record (t, q_m, q), as `flextraj identify
/// --json`: a dict with the model (natural frequency, damping, zero), its standard errors and
/// the per-line fit.
#[pyfunction]
#[pyo3(signature = (t, q_m, q, band=None, period=None, discard=None, zero=false, hold=true))]
#[allow(clippy::too_many_arguments)]
fn identify<'py>(
    py: Python<'py>,
    t: PyReadonlyArray1<'py, f64>,
    q_m: PyReadonlyArray1<'py, f64>,
    q: PyReadonlyArray1<'py, f64>,
    band: Option<(f64, f64)>,
    period: Option<f64>,
    discard: Option<&Bound<'py, PyAny>>,
    zero: bool,
    hold: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let discard: usize = crate::whole_opt("discard", discard, "a count ≥ 0")?.unwrap_or(1);
    use crate::compute::values;
    let (t, q_m, q) = (values(&t), values(&q_m), values(&q));
    let v = py
        .detach(|| -> Res<serde_json::Value> {
            let record = Record::new(t, q_m, q).context("record")?;
            let samples_per_period = period.map(|p| record.samples_per_period(p)).transpose()?;
            let frf = estimate_frf(
                &record,
                &FrfSettings {
                    samples_per_period,
                    discard_periods: discard,
                    band_hz: band.map(|(a, b)| [a, b]),
                    zero_order_hold: hold,
                    ..FrfSettings::default()
                },
            )?;
            let fit = fit_second_order(
                &frf,
                &FitSettings {
                    family: if zero {
                        ModelFamily::LeftHalfPlaneZero
                    } else {
                        ModelFamily::NoZero
                    },
                    ..FitSettings::default()
                },
            )?;
            Ok(serde_json::to_value(FitRecord::new(&fit, &frf))?)
        })
        .or_py()?;
    json_to_py(py, &v)
}

/// The motor command of a bounded-snap rest-to-rest move of `duration` s over `distance` rad
/// from `start` (limit shape `eta`, the case study's η₀ by default), at `rate` Hz: the
/// inverse-model command for the plant (the paper's G(s) by default), or the naive q_m = q_d
/// with `naive=True`. `hold` is the instant each held sample stands for: "start", "midpoint"
/// or "midpoint-corrected". Returns (t, q_d, q_m): the sample instants, the reference and the
/// command.
#[pyfunction]
#[pyo3(signature = (duration, distance, rate=20.0, start=0.0, eta=None, omega_n=None, zeta=None, zero=0.0, naive=false, hold="midpoint-corrected", settle=0.0))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn invert<'py>(
    py: Python<'py>,
    duration: f64,
    distance: f64,
    rate: f64,
    start: f64,
    eta: Option<Vec<f64>>,
    omega_n: Option<f64>,
    zeta: Option<f64>,
    zero: f64,
    naive: bool,
    hold: &str,
    settle: f64,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let hold = match hold {
        "start" => HoldSample::Start,
        "midpoint" => HoldSample::Midpoint,
        "midpoint-corrected" => HoldSample::MidpointCorrected,
        other => {
            return Err(crate::FlextrajError::new_err(format!(
                "hold '{other}': expected start, midpoint or midpoint-corrected"
            )))
        }
    };
    let (t, qd, u) = py
        .detach(|| -> Res<(Vec<f64>, Vec<f64>, Vec<f64>)> {
            let shape = eta_of(&eta.unwrap_or_else(|| vec![0.04, 0.05, 0.02, 0.3]))?;
            if !(settle.is_finite() && settle >= 0.0) {
                bail!("settle = {settle} s, expected a finite time ≥ 0");
            }
            if !(rate.is_finite() && rate > 0.0) {
                bail!("rate = {rate} Hz, expected a finite rate > 0");
            }
            let mv = BoundedSnapMove::with_duration(shape, duration, start, distance)?;
            let samples = ((mv.duration() + settle) * rate).ceil() as usize + 1;
            let grid = CommandGrid {
                rate_hz: rate,
                samples,
                hold,
            };
            let mut u = Vec::new();
            if naive {
                naive_command_into(&mv, &grid, &mut u)?;
            } else {
                inverse_command_into(&plant(omega_n, zeta, zero)?, &mv, &grid, &mut u)?;
            }
            use flextraj::testbed::inversion::Reference;
            let t: Vec<f64> = (0..samples).map(|k| k as f64 / rate).collect();
            let qd = t.iter().map(|&tk| mv.eval(tk)[0]).collect();
            Ok((t, qd, u))
        })
        .or_py()?;
    Ok((
        PyArray1::from_vec(py, t),
        PyArray1::from_vec(py, qd),
        PyArray1::from_vec(py, u),
    ))
}

/// The virtual testbed of `flextraj testbed`: the scenario file (TOML, the format of
/// scenarios/testbed.toml; the paper's experiment when omitted) run as the command line runs it.
/// Returns the report (the `summary.json` record: plant, moves, Table 3 cases); with
/// `mismatch_grid=True` also its "mismatch_grid" rows over `omega_factors` × `zeta_factors`.
/// With `out`, writes the command line's folder (table3.csv, moves.csv, spectrum.csv,
/// spectrum.png, trace_<T>s.csv, summary.json, and mismatch_grid.csv/.png), byte for byte.
#[pyfunction]
#[pyo3(signature = (scenario=None, out=None, mismatch_grid=false, omega_factors=None, zeta_factors=None))]
fn testbed<'py>(
    py: Python<'py>,
    scenario: Option<PathBuf>,
    out: Option<PathBuf>,
    mismatch_grid: bool,
    omega_factors: Option<Vec<f64>>,
    zeta_factors: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyAny>> {
    let grid_requested = mismatch_grid;
    let v = py
        .detach(|| -> Res<serde_json::Value> {
            if !grid_requested && (omega_factors.is_some() || zeta_factors.is_some()) {
                bail!("omega_factors and zeta_factors need mismatch_grid=True");
            }
            let s = match &scenario {
                Some(path) => flextraj::io::testbed::read_scenario(path)?,
                None => Scenario::default(),
            };
            let report = run_testbed(&s)?;
            let grid = if grid_requested {
                let default = MismatchGrid::default();
                let grid = MismatchGrid {
                    natural_frequency_factors: omega_factors
                        .unwrap_or(default.natural_frequency_factors),
                    damping_ratio_factors: zeta_factors.unwrap_or(default.damping_ratio_factors),
                };
                Some(self::mismatch_grid(&s, &grid)?)
            } else {
                None
            };
            if let Some(dir) = &out {
                let inputs: Vec<&std::path::Path> = scenario.as_deref().into_iter().collect();
                flextraj::io::testbed::write_testbed_folder(
                    dir,
                    &report,
                    grid.as_deref(),
                    &inputs,
                )?;
            }
            let mut v = serde_json::to_value(&report)?;
            if let (Some(points), Some(map)) = (&grid, v.as_object_mut()) {
                map.insert("mismatch_grid".to_owned(), serde_json::to_value(points)?);
            }
            Ok(v)
        })
        .or_py()?;
    json_to_py(py, &v)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(multisine, m)?)?;
    m.add_function(wrap_pyfunction!(measure, m)?)?;
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add_function(wrap_pyfunction!(invert, m)?)?;
    m.add_function(wrap_pyfunction!(testbed, m)?)?;
    Ok(())
}
