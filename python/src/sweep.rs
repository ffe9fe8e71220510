//! `flextraj.Sweep`: the design sweeps of `flextraj sweep`, run locally (rayon, all cores) or
//! point by point, so that an external scheduler (Dask, Ray, a process pool) can spread them.

use crate::scenario::PyScenario;
use crate::{json_to_py, py_to_json, OrPy, Res};
use anyhow::Context;
use flextraj::sweep::{Row, RunOptions, Sweep, SweepFile};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::path::PathBuf;

/// A design sweep: a base scenario, the swept fields and every point's inputs.
///
/// `Sweep.load("SWEEP.toml")` reads a sweep file (the format of `flextraj sweep`);
/// `Sweep(scenario, spec)` builds one from a `Scenario` and a dict with the keys of that file
/// (`field` a list of dicts with `path`, `from`/`to`/`steps` or `values`, `scale`; `sample`,
/// `points`, `seed`, `run`, `optimize` with `starts`, `seed`, `time_law` ("bounded-snap" or
/// "free") and `intervals`). `run()` runs the points on all cores and returns the
/// table; `run_points(ids)` runs some points and returns their rows, the unit of work for a
/// distributed scheduler. Sweeps pickle (as their scenario's TOML and their spec).
#[pyclass(module = "flextraj._native", name = "Sweep", frozen)]
pub struct PySweep {
    sweep: Sweep,
    spec: SweepFile,
    scenario: PyScenario,
}

fn row_dict<'py>(py: Python<'py>, sweep: &Sweep, r: &Row) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("point", r.point)?;
    for (name, v) in sweep.fields().iter().zip(&r.inputs) {
        d.set_item(name, v)?;
    }
    d.set_item("status", r.status.key())?;
    let nan = f64::NAN;
    d.set_item("T_f", r.duration.unwrap_or(nan))?;
    if sweep.free_form() {
        d.set_item("T_f_bounded_snap", r.bounded_snap_duration.unwrap_or(nan))?;
    }
    let eta = r.eta.unwrap_or([nan; 4]);
    for (k, name) in ["eta_v", "eta_a", "eta_j", "eta_s"].iter().enumerate() {
        d.set_item(*name, eta[k])?;
    }
    d.set_item("worst_ratio", r.worst_ratio.unwrap_or(nan))?;
    d.set_item("binding", &r.binding)?;
    d.set_item("wall_time_s", r.wall_time)?;
    d.set_item("reason", &r.reason)?;
    Ok(d)
}

impl PySweep {
    fn make(scenario: PyScenario, spec: SweepFile) -> Res<Self> {
        let sweep = Sweep::new(scenario.file.clone(), scenario.origin.clone(), &spec)?;
        Ok(Self {
            sweep,
            spec,
            scenario,
        })
    }
}

#[pymethods]
impl PySweep {
    #[new]
    fn new(
        py: Python<'_>,
        scenario: PyRef<'_, PyScenario>,
        spec: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let mut v = py_to_json(spec)?;
        if let Some(m) = v.as_object_mut() {
            m.entry("scenario")
                .or_insert_with(|| "(Scenario object)".into());
        }
        let spec: SweepFile = serde_json::from_value(v)
            .map_err(|e| anyhow::anyhow!("sweep spec is not valid: {e}"))
            .or_py()?;
        let sc = scenario.clone();
        py.detach(|| Self::make(sc, spec)).or_py()
    }

    /// Reads a sweep file (TOML); its `scenario` is relative to the file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        py.detach(|| -> Res<Self> {
            // Loaded through the library so that errors and path resolution are the CLI's.
            let sweep = Sweep::load(&path)?;
            let spec = sweep.spec().clone();
            let scenario = PyScenario::build(sweep.base().clone(), sweep.origin().clone())?;
            Ok(Self {
                sweep,
                spec,
                scenario,
            })
        })
        .or_py()
    }

    /// The swept fields' dotted paths, in order.
    #[getter]
    fn fields(&self) -> Vec<String> {
        self.sweep.fields()
    }

    /// The base scenario.
    #[getter]
    fn scenario(&self) -> PyScenario {
        self.scenario.clone()
    }

    /// Every point's inputs: an array of shape (points, fields); row i is point i.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = self.sweep.points();
        let m = self.sweep.fields().len();
        crate::compute::matrix(py, p.iter().flatten().copied().collect(), p.len(), m)
    }

    /// The columns of the table, in order.
    #[getter]
    fn header(&self) -> Vec<String> {
        self.sweep.header()
    }

    fn __len__(&self) -> usize {
        self.sweep.points().len()
    }

    /// Runs every point not yet in `table` (a CSV file, if given: rows are appended as points
    /// finish and an interrupted run resumes from them) on `threads` threads (all cores when
    /// omitted); `limit` stops after that many new points. Returns the rows in point order as
    /// a list of dicts (the Python wrapper `flextraj.Sweep.run` makes columns of them).
    #[pyo3(signature = (table=None, threads=None, limit=None))]
    fn _run<'py>(
        &self,
        py: Python<'py>,
        table: Option<PathBuf>,
        threads: Option<usize>,
        limit: Option<usize>,
    ) -> PyResult<(Vec<Bound<'py, PyDict>>, usize, bool)> {
        let t = py
            .detach(|| {
                self.sweep
                    .run(table.as_deref(), &RunOptions { threads, limit }, &|_| {})
            })
            .or_py()?;
        let rows = t
            .rows
            .iter()
            .map(|r| row_dict(py, &self.sweep, r))
            .collect::<PyResult<Vec<_>>>()?;
        Ok((rows, t.resumed, t.complete))
    }

    /// Runs the points `ids` one after the other (no file, no thread pool: the caller
    /// distributes) and returns their rows as dicts.
    fn run_points<'py>(
        &self,
        py: Python<'py>,
        ids: Vec<usize>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let rows = py
            .detach(|| {
                ids.iter()
                    .map(|&i| self.sweep.run_point(i))
                    .collect::<Result<Vec<_>, _>>()
            })
            .or_py()?;
        rows.iter().map(|r| row_dict(py, &self.sweep, r)).collect()
    }

    /// The scenario of point `id`.
    fn scenario_of(&self, py: Python<'_>, id: usize) -> PyResult<PyScenario> {
        py.detach(|| -> Res<PyScenario> {
            let f = self.sweep.scenario_of(id)?;
            PyScenario::build(f, self.scenario.origin.clone())
        })
        .or_py()
    }

    /// The sweep spec as a dict (the keys of a sweep file).
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(&self.spec)
            .context("sweep spec")
            .or_py()?;
        json_to_py(py, &v)
    }

    fn __repr__(&self) -> String {
        format!(
            "Sweep({} points over {}, {:?})",
            self.sweep.points().len(),
            self.sweep.fields().join(", "),
            self.sweep.run_kind()
        )
    }

    /// Pickling: the base scenario and the spec.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let scenario = Py::new(py, this.scenario.clone())?;
        let spec = this.spec(py)?;
        let cls = py.import("flextraj._native")?.getattr("Sweep")?;
        (cls, (scenario, spec)).into_pyobject(py)
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySweep>()?;
    Ok(())
}
