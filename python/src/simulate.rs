//! `flextraj.simulate`: the forward simulation of a plan's command on the elastic system, as
//! `flextraj simulate` runs it, with the columns of simulation.csv as arrays and the entries of
//! its summary.json (settings, status, metrics, health) as a dict.
//!
//! The calls are the library's (`sim::Simulator::run`, `sim::evaluate`) with the CLI's choices
//! of command, initial state and settings; they become a wrapper of the library's typed
//! simulation outcome (`flextraj::study`) when it is available.

use crate::plan::PyPlan;
use crate::scenario::PyScenario;
use crate::{json_to_py, OrPy, Res};
use anyhow::bail;
use flextraj::scenario::BaseMode;
use flextraj::sim::{
    evaluate, Command, Hold, Plan, Sampled, Settings, Signal, SignalPoint, SimError, Simulator,
    State, Status, Substeps,
};
use nalgebra::DMatrix;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::{json, Value};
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

/// A plan from a Python `Plan` (no file) or a folder written by `flextraj plan`/`optimize`.
fn plan_of(py: Python<'_>, plan: &Bound<'_, PyAny>) -> PyResult<Plan> {
    if let Ok(p) = plan.cast::<PyPlan>() {
        return p.get().to_sim_plan(py);
    }
    let dir: PathBuf = plan.extract().map_err(|_| {
        crate::FlextrajError::new_err(
            "plan: expected a flextraj.Plan or the folder of a plan (trajectory.csv, summary.json)",
        )
    })?;
    py.detach(|| Plan::read(&dir)).or_py()
}

fn hold_of(s: &str) -> Res<Hold> {
    Ok(match s {
        "zoh" => Hold::Zoh,
        "linear" => Hold::Linear,
        "cubic" => Hold::Cubic,
        _ => bail!("hold '{s}': expected zoh, linear or cubic"),
    })
}

/// Simulates the command of `plan` (a `Plan` or a plan folder) on the elastic system of
/// `scenario`, as `flextraj simulate`: `command` "feedforward" (the plan's q_m), "naive"
/// (q_m = N q_d) or "fixed-base" (a fixed-base plan flown on a free base); `drive` "position"
/// or "torque"; `hold` "zoh", "linear" or "cubic"; `settle` seconds simulated after T_f.
#[pyfunction]
#[pyo3(signature = (scenario, plan, command="feedforward", drive="position", hold="zoh", settle=30.0, base=None, substeps=None))]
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
    substeps: Option<usize>,
) -> PyResult<PySimulation> {
    let plan = plan_of(py, plan)?;
    let sc = &scenario.built;
    type Out = (Vec<(String, Vec<f64>)>, Value);
    let (cols, summary) = py
        .detach(|| -> Res<Out> {
            let model = &sc.model;
            let n = model.dof();
            if plan.joints() != n {
                return Err(SimError::PlanMismatch {
                    dir: plan.dir.clone(),
                    message: format!(
                        "{} joints in {}, but scenario '{}' has {n}",
                        plan.joints(),
                        flextraj::sim::TRAJECTORY_FILE,
                        sc.name
                    ),
                }
                .into());
            }
            let base_arg = match base.as_deref() {
                None => None,
                Some("fixed") => Some(BaseMode::Fixed),
                Some("controlled") => Some(BaseMode::Controlled),
                Some("free") => Some(BaseMode::Free),
                Some(o) => bail!("base '{o}': expected fixed, controlled or free"),
            };
            let (fixed_base, naive) = match command {
                "feedforward" => (false, false),
                "naive" => (false, true),
                "fixed-base" => (true, false),
                o => bail!("command '{o}': expected feedforward, naive or fixed-base"),
            };
            let torque = match drive {
                "position" => false,
                "torque" => true,
                o => bail!("drive '{o}': expected position or torque"),
            };
            let base = match (fixed_base, base_arg) {
                (true, _) if plan.base_mode != BaseMode::Fixed => {
                    return Err(SimError::PlanMismatch {
                        dir: plan.dir.clone(),
                        message: format!(
                            "--command fixed-base expects a plan made with --base fixed, this one is for a {} base",
                            plan.base_mode
                        ),
                    }
                    .into())
                }
                (_, Some(b)) => b,
                (true, None) => BaseMode::Free,
                (_, None) => plan.base_mode,
            };
            let hold = hold_of(hold)?;
            let gear: Vec<f64> = model.drives().iter().map(|d| d.gear_ratio).collect();
            let signal: Sampled = match (naive, torque) {
                (true, true) => bail!(
                    "--command naive is a motor position (q_m = N q_d); --drive torque needs the plan's τ_m \
                     (--command feedforward or fixed-base)"
                ),
                (true, false) => plan.naive_command(&gear, hold)?,
                (false, false) => plan.motor_position_command(hold)?,
                (false, true) => plan.motor_torque_command(hold)?,
            };
            let q0 = plan.q.column(0).clone_owned();
            let q_m0 = if torque {
                plan.q_m.column(0).clone_owned()
            } else {
                let mut p = SignalPoint::zeros(n);
                signal.eval(0, 0.0, &mut p);
                p.value
            };
            let initial = State::at_rest(q0, q_m0);
            let settings = Settings {
                base,
                motion_end: plan.motion_end,
                settle,
                substeps: substeps.map_or(Substeps::default(), Substeps::Fixed),
            };
            let cmd = if torque {
                Command::MotorTorque(&signal)
            } else {
                Command::MotorPosition(&signal)
            };
            let mut sim = Simulator::new(model);
            let run = sim.run(cmd, &initial, &settings, &mut |_| {})?;
            let desired = plan.desired()?;
            let ev = evaluate(model, sim.workspace(), &run, &desired, plan.motion_end, base)?;
            if let Status::Diverged { t, reason } = &run.status {
                bail!("the simulation diverged at t = {t} s ({reason}); the outputs stop there");
            }
            let rec = &run.record;
            let rows = |m: &DMatrix<f64>, name: &str, cols: &mut Vec<(String, Vec<f64>)>| {
                for i in 0..m.nrows() {
                    cols.push((format!("{name}_{}", i + 1), m.row(i).iter().copied().collect()));
                }
            };
            let mut cols = vec![("t".to_string(), rec.t.clone())];
            rows(&rec.q, "q", &mut cols);
            rows(&rec.qd, "qd", &mut cols);
            if base == BaseMode::Free {
                let names = ["base_x", "base_y", "base_z", "base_qw", "base_qx", "base_qy", "base_qz"];
                let mut v: Vec<Vec<f64>> = (0..7).map(|_| Vec::with_capacity(rec.len())).collect();
                for g in &rec.base_pose {
                    let q = g.attitude.quaternion();
                    for (k, x) in [g.position[0], g.position[1], g.position[2], q.w, q.i, q.j, q.k]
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
            let h = &run.health;
            let simulated = rec.t.last().copied().unwrap_or(0.0);
            let summary = json!({
                "scenario": sc.name,
                "plan_scenario": plan.scenario,
                "plan_base_mode": plan.base_mode,
                "joints": sc.joint_names,
                "settings": {
                    "command": command,
                    "drive": drive,
                    "hold": hold,
                    "base_mode": base,
                    "rate": plan.rate,
                    "T_f": plan.motion_end,
                    "settle": settle,
                    "t_end": simulated,
                    "substeps": run.substeps,
                    "step": run.step(),
                },
                "status": "completed",
                "metrics": ev.metrics,
                "health": {
                    "energy_residual_j": h.energy_residual,
                    "energy_scale_j": h.energy_scale,
                    "energy_residual_relative": h.relative_energy_residual(),
                    "momentum_drift": h.momentum_drift.map(|d| json!({ "angular_n_m_s": d[0], "linear_n_s": d[1] })),
                    "momentum_scale": h.momentum_scale.map(|d| json!({ "angular_n_m_s": d[0], "linear_n_s": d[1] })),
                    "momentum_drift_relative": h.relative_momentum_drift(),
                },
            });
            Ok((cols, summary))
        })
        .or_py()?;
    let d = PyDict::new(py);
    for (name, v) in cols {
        d.set_item(name, PyArray1::from_vec(py, v))?;
    }
    Ok(PySimulation {
        columns: d.unbind(),
        summary: json_to_py(py, &summary)?.unbind(),
    })
}

impl PyPlan {
    /// The plan as the simulator reads it (joints × samples matrices).
    pub(crate) fn to_sim_plan(&self, py: Python<'_>) -> PyResult<Plan> {
        use numpy::PyArrayMethods;
        let s = crate::py_to_json(self.summary.bind(py))?;
        let get = |k: &str| s.get(k).cloned().unwrap_or(Value::Null);
        let base_mode: BaseMode = serde_json::from_value(get("base_mode"))
            .map_err(|e| crate::FlextrajError::new_err(format!("plan base_mode: {e}")))?;
        let mat = |a: &Py<PyArray2<f64>>| -> PyResult<DMatrix<f64>> {
            let a = a.bind(py).readonly();
            let shape = a.as_array().shape().to_vec();
            let data = a.as_slice()?;
            // (samples, joints) row-major is (joints, samples) column-major.
            Ok(DMatrix::from_column_slice(shape[1], shape[0], data))
        };
        Ok(Plan {
            dir: PathBuf::from("(flextraj.Plan)"),
            scenario: get("scenario").as_str().unwrap_or_default().to_owned(),
            base_mode,
            rate: get("rate").as_f64().unwrap_or(f64::NAN),
            motion_end: get("T_f").as_f64().unwrap_or(f64::NAN),
            t: self.t.bind(py).readonly().as_slice()?.to_vec(),
            q: mat(&self.q)?,
            qd: mat(&self.qd)?,
            q_m: mat(&self.q_m)?,
            tau_m: mat(&self.tau_m)?,
        })
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulation>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    Ok(())
}
