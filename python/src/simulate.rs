//! `flextraj.simulate`: the forward simulation of a plan's command on the elastic system, as
//! `flextraj simulate` runs it, with the columns of simulation.csv as arrays and the entries of
//! its summary.json (settings, status, metrics, health) as a dict.
//!
//! The simulation is the library's `flextraj::study::simulate`, which the CLI calls too.

use crate::plan::PyPlan;
use crate::scenario::PyScenario;
use crate::{json_to_py, OrPy, Res};
use anyhow::bail;
use flextraj::named::parse;
use flextraj::plan::Plan;
use flextraj::scenario::BaseMode;
use flextraj::sim::{Hold, Integrator};
use flextraj::study::{
    compare as study_compare, simulate as study_simulate, CommandKind, CompareOptions, Drive,
    SimOutcome, SimulateOptions,
};
use nalgebra::DMatrix;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A forward simulation: the arrays of simulation.csv and the summary.
#[pyclass(module = "flextraj._native", name = "Simulation", frozen)]
pub struct PySimulation {
    columns: Py<PyDict>,
    summary: Py<PyAny>,
}

#[pymethods]
impl PySimulation {
    /// Every column of simulation.csv by its header name (t, q_1 …, qd_1 …[, base_x …
    /// base_qz], err_1 …[, f_b_1 … f_b_6]).
    fn columns<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.columns.bind(py).clone()
    }
    /// The summary (settings, status, metrics, health), as in summary.json.
    #[getter]
    fn summary(&self, py: Python<'_>) -> Py<PyAny> {
        self.summary.clone_ref(py)
    }
    /// The error metrics (summary["metrics"]).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.summary.bind(py).get_item("metrics")
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let s = self.summary.bind(py);
        Ok(format!(
            "Simulation(status={}, t_end={} s)",
            s.get_item("status")?.repr()?,
            s.get_item("settings")?.get_item("t_end")?
        ))
    }
}

/// A plan from a Python `Plan` (no file) or a folder written by `flextraj plan`/`optimize`:
/// the plan, where it came from and the scenario it was made for.
fn plan_of(py: Python<'_>, plan: &Bound<'_, PyAny>) -> PyResult<(Plan, PathBuf, String)> {
    if let Ok(p) = plan.cast::<PyPlan>() {
        return p.get().to_lib_plan(py);
    }
    let dir: PathBuf = plan.extract().map_err(|_| {
        crate::FlextrajError::new_err(
            "plan: expected a flextraj.Plan or the folder of a plan (trajectory.csv, summary.json)",
        )
    })?;
    let (header, p) = py.detach(|| flextraj::io::trajectory::read(&dir)).or_py()?;
    Ok((p, dir, header.scenario))
}

/// Simulates the command of `plan` (a `Plan` or a plan folder) on the elastic system of
/// `scenario`, as `flextraj simulate`: `command` "feedforward" (the plan's q_m), "naive"
/// (q_m = N q_d) or "fixed-base" (a fixed-base plan flown on a free base); `drive` "position",
/// "torque", "loop", "state-feedback", "torque-feedback" or "coupled-feedback" (the last three:
/// LQR on the motor and link encoders or the joint-torque sensor per joint, or one centralised
/// law on the motor and link encoders of all joints; the plan's τ_m as feedforward; with "naive"
/// the feedback alone); `hold` "zoh", "linear" or "cubic"; `settle` seconds simulated after T_f;
/// `integrator` "rk6" (sixth order while the command moves, the default), "rk4" or "modal".
#[pyfunction]
#[pyo3(signature = (scenario, plan, command="feedforward", drive="position", hold="zoh", settle=30.0, base=None, substeps=None, integrator="rk6"))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    scenario: PyRef<'_, PyScenario>,
    plan: &Bound<'_, PyAny>,
    command: &str,
    drive: &str,
    hold: &str,
    settle: f64,
    base: Option<String>,
    substeps: Option<&Bound<'_, PyAny>>,
    integrator: &str,
) -> PyResult<PySimulation> {
    let substeps: Option<usize> = crate::whole_opt("substeps", substeps, "a count ≥ 1")?;
    let (plan, source, plan_scenario) = plan_of(py, plan)?;
    let sc = &scenario.built;
    type Out = (Vec<(String, Vec<f64>)>, serde_json::Value);
    let (cols, summary) = py
        .detach(|| -> Res<Out> {
            let base = base.as_deref().map(parse::<BaseMode>).transpose()?;
            let command = parse::<CommandKind>(command)?;
            let drive = parse::<Drive>(drive)?;
            let integrator = parse::<Integrator>(integrator)?;
            let options = SimulateOptions {
                command,
                drive,
                hold: parse::<Hold>(hold)?,
                settle,
                base,
                substeps,
                integrator,
                plan_source: source,
                plan_scenario,
                // the default integrator, and the motor loop with its default gains (10 Hz),
                // exact encoder, one-sample delay
                ..Default::default()
            };
            let out = study_simulate(sc, &plan, &options, &mut |_| {})?;
            if let Some(message) = out.divergence().or_else(|| out.saturation()) {
                bail!("{message}");
            }
            let cols = columns_of(&out);
            Ok((cols, serde_json::to_value(&out.summary)?))
        })
        .or_py()?;
    simulation_of(py, cols, &summary)
}

/// A `Simulation` from its columns and summary.
fn simulation_of(
    py: Python<'_>,
    cols: Vec<(String, Vec<f64>)>,
    summary: &serde_json::Value,
) -> PyResult<PySimulation> {
    let d = PyDict::new(py);
    for (name, v) in cols {
        d.set_item(name, PyArray1::from_vec(py, v))?;
    }
    Ok(PySimulation {
        columns: d.unbind(),
        summary: json_to_py(py, summary)?.unbind(),
    })
}

/// The columns of simulation.csv of a run, by header name.
fn columns_of(out: &SimOutcome) -> Vec<(String, Vec<f64>)> {
    let base = out.base;
    let (rec, ev) = (&out.run.record, &out.evaluation);
    let rows = |m: &DMatrix<f64>, name: &str, cols: &mut Vec<(String, Vec<f64>)>| {
        for i in 0..m.nrows() {
            cols.push((
                format!("{name}_{}", i + 1),
                m.row(i).iter().copied().collect(),
            ));
        }
    };
    let mut cols = vec![("t".to_string(), rec.t.clone())];
    rows(&rec.q, "q", &mut cols);
    rows(&rec.qd, "qd", &mut cols);
    if base == BaseMode::Free {
        let names = [
            "base_x", "base_y", "base_z", "base_qw", "base_qx", "base_qy", "base_qz",
        ];
        let mut v: Vec<Vec<f64>> = (0..7).map(|_| Vec::with_capacity(rec.len())).collect();
        for g in &rec.base_pose {
            let q = g.attitude.quaternion();
            for (k, x) in [
                g.position[0],
                g.position[1],
                g.position[2],
                q.w,
                q.i,
                q.j,
                q.k,
            ]
            .into_iter()
            .enumerate()
            {
                v[k].push(x);
            }
        }
        cols.extend(names.iter().map(|s| s.to_string()).zip(v));
    }
    rows(&ev.link_error, "err", &mut cols);
    if base == BaseMode::Controlled {
        for c in 0..6 {
            cols.push((
                format!("f_b_{}", c + 1),
                rec.hold_wrench.iter().map(|w| w[c]).collect(),
            ));
        }
    }
    cols
}

/// `flextraj compare`: the two comparisons of the paper's section 6.1 at the scenario's η, as
/// the library computes them (`flextraj::study::compare`): the dict of compare.json with each
/// row's simulation under `"simulations"` (by folder name). A row whose run diverged is kept,
/// its status saying so.
#[pyfunction]
#[pyo3(signature = (scenario, settle=30.0))]
fn compare(py: Python<'_>, scenario: PyRef<'_, PyScenario>, settle: f64) -> PyResult<Py<PyAny>> {
    let sc = &scenario.built;
    type Out = (serde_json::Value, Vec<(String, Vec<(String, Vec<f64>)>, serde_json::Value)>);
    let (table, runs) = py
        .detach(|| -> Res<Out> {
            let options = CompareOptions {
                settle,
                ..CompareOptions::default()
            };
            let c = study_compare(sc, &options, &mut |_| {})?;
            let mut runs = Vec::with_capacity(c.rows.len());
            for row in &c.rows {
                runs.push((
                    row.folder.to_string(),
                    columns_of(&row.outcome),
                    serde_json::to_value(&row.outcome.summary)?,
                ));
            }
            Ok((serde_json::to_value(&c.summary)?, runs))
        })
        .or_py()?;
    let out = json_to_py(py, &table)?;
    let sims = PyDict::new(py);
    for (folder, cols, summary) in runs {
        sims.set_item(folder, simulation_of(py, cols, &summary)?)?;
    }
    out.set_item("simulations", sims)?;
    Ok(out.unbind())
}

impl PyPlan {
    /// The library's plan from the arrays (sample-major, as the library stores it).
    pub(crate) fn to_lib_plan(&self, py: Python<'_>) -> PyResult<(Plan, PathBuf, String)> {
        use numpy::PyArrayMethods;
        let s = crate::py_to_json(self.summary.bind(py), "plan summary", "")?;
        let get = |k: &str| s.get(k).cloned().unwrap_or(serde_json::Value::Null);
        let base_mode: BaseMode = serde_json::from_value(get("base_mode"))
            .map_err(|e| crate::FlextrajError::new_err(format!("plan base_mode: {e}")))?;
        let flat = |a: &Py<PyArray2<f64>>| -> PyResult<Vec<f64>> {
            Ok(a.bind(py).readonly().as_slice()?.to_vec())
        };
        let opt = |a: &Option<Py<PyArray2<f64>>>| -> PyResult<Vec<f64>> {
            a.as_ref().map_or(Ok(Vec::new()), flat)
        };
        let one = |a: &Py<PyArray1<f64>>| -> PyResult<Vec<f64>> {
            Ok(a.bind(py).readonly().as_slice()?.to_vec())
        };
        let n = get("joints").as_array().map_or(0, |j| j.len());
        let plan = Plan {
            n,
            rate: get("rate").as_f64().unwrap_or(f64::NAN),
            base_mode,
            duration: get("T_f").as_f64().unwrap_or(f64::NAN),
            t: one(&self.t)?,
            lambda: one(&self.lambda)?,
            q: flat(&self.q)?,
            qd: flat(&self.qd)?,
            q_m: flat(&self.q_m)?,
            tau_m: flat(&self.tau_m)?,
            tau_m_discrete: opt(&self.tau_m_discrete)?,
            f_b: opt(&self.f_b)?,
            q_m_naive: flat(&self.q_m_naive)?,
        };
        let scenario = get("scenario").as_str().unwrap_or_default().to_owned();
        Ok((plan, PathBuf::from("(flextraj.Plan)"), scenario))
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulation>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    Ok(())
}
