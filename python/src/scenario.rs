//! `flextraj.Scenario`: a scenario file, editable field by field, with its built model.

use crate::{json_to_py, py_to_json, OrPy, Res};
use anyhow::Context;
use flextraj::scenario::{Origin, Scenario as Built, ScenarioFile};
use flextraj::sweep::{get_field, set_field};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::path::PathBuf;

/// A scenario: the robot, its drives, the base, the payload, the path, the time-law limits η,
/// the control rate and the limits of the plan (the TOML format of `flextraj`).
///
/// Load one with `Scenario.load(path)` (or `Scenario.load()` / `Scenario.builtin()` for the
/// built-in case study), read a field with `scenario["payload.body.cylinder.mass"]`, change one
/// with `scenario.set(path, value)` (in place) or `scenario.with_field(path, value)` (a copy).
/// Every change is checked at once, as the CLI checks a file: a bad path or value raises
/// `FlextrajError` and leaves the scenario as it was.
#[pyclass(module = "flextraj._native", name = "Scenario")]
#[derive(Clone)]
pub struct PyScenario {
    pub(crate) file: ScenarioFile,
    pub(crate) origin: Origin,
    pub(crate) built: Built,
}

impl PyScenario {
    pub(crate) fn build(file: ScenarioFile, origin: Origin) -> Res<Self> {
        let built = Built::build(file.clone(), origin.clone())?;
        Ok(Self {
            file,
            origin,
            built,
        })
    }

    fn origin_text(&self) -> Option<String> {
        match &self.origin {
            Origin::Builtin => None,
            Origin::File(p) => Some(p.display().to_string()),
        }
    }

    pub(crate) fn from_state(toml_text: &str, origin: Option<&str>) -> Res<Self> {
        let origin = match origin {
            None => Origin::Builtin,
            Some(p) => Origin::File(PathBuf::from(p)),
        };
        let file = ScenarioFile::parse(toml_text, &origin)?;
        Self::build(file, origin)
    }
}

#[pymethods]
impl PyScenario {
    /// Loads a scenario file (TOML); `None`, `"builtin"` or `"baxter-satellite"` give the
    /// built-in case study (Baxter's left arm on a 6600 kg satellite, free base).
    #[staticmethod]
    #[pyo3(signature = (path=None))]
    fn load(py: Python<'_>, path: Option<PathBuf>) -> PyResult<Self> {
        py.detach(|| {
            let (file, origin) = ScenarioFile::load(path.as_deref())?;
            Self::build(file, origin)
        })
        .or_py()
    }

    /// The built-in case study.
    #[staticmethod]
    fn builtin(py: Python<'_>) -> PyResult<Self> {
        Self::load(py, None)
    }

    /// Parses a scenario from TOML text; `path` (optional) is where relative model files are
    /// looked up, as if the text had been read from that file.
    #[staticmethod]
    #[pyo3(signature = (text, path=None))]
    fn from_toml(py: Python<'_>, text: &str, path: Option<&str>) -> PyResult<Self> {
        py.detach(|| Self::from_state(text, path)).or_py()
    }

    /// The scenario file as TOML text.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.file)
            .context("scenario as TOML")
            .or_py()
    }

    /// The scenario file as a dict (the TOML tables as nested dicts).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(&self.file)
            .context("scenario as a dict")
            .or_py()?;
        json_to_py(py, &v)
    }

    /// The value at a dotted path of the file, e.g. `"base.mount.xyz[0]"`,
    /// `"path.waypoints[-1]"`, `"limits"` (numbers, lists and dicts).
    fn __getitem__<'py>(&self, py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyAny>> {
        let v = get_field(&self.file, path).or_py()?;
        json_to_py(py, &v)
    }

    /// Sets the value at a dotted path (in place) and rebuilds the scenario; a path that does
    /// not exist, a value of the wrong type or out of range raises `FlextrajError` and leaves
    /// the scenario unchanged.
    fn set(&mut self, py: Python<'_>, path: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = py_to_json(value, "scenario field", path)?;
        let origin = self.origin.clone();
        let file = &self.file;
        let new = py
            .detach(|| {
                let f = set_field(file, path, v)?;
                Self::build(f, origin)
            })
            .or_py()?;
        *self = new;
        Ok(())
    }

    /// A copy with the value at a dotted path replaced (see `set`).
    fn with_field(&self, py: Python<'_>, path: &str, value: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mut copy = self.clone();
        copy.set(py, path, value)?;
        Ok(copy)
    }

    fn __setitem__(
        &mut self,
        py: Python<'_>,
        path: &str,
        value: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        self.set(py, path, value)
    }

    /// Short name.
    #[getter]
    fn name(&self) -> String {
        self.built.name.clone()
    }

    /// One line of description.
    #[getter]
    fn description(&self) -> String {
        self.built.description.clone()
    }

    /// The file it was read from (`None` for the built-in one).
    #[getter]
    fn origin(&self) -> Option<String> {
        self.origin_text()
    }

    /// Joint names, root to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.built.joint_names.clone()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.built.joint_names.len()
    }

    /// Base mode: "fixed", "controlled" or "free".
    #[getter]
    fn base_mode(&self) -> String {
        self.built.base_mode.to_string()
    }

    /// Time-law limits η = (v, a, j, s).
    #[getter]
    fn eta(&self) -> (f64, f64, f64, f64) {
        let e = self.built.eta;
        (e.v, e.a, e.j, e.s)
    }

    /// Profile family: "recursive" or "optimal".
    #[getter]
    fn profile_kind(&self) -> String {
        self.built.profile_kind.as_str().to_string()
    }

    /// Motor control rate, Hz.
    #[getter]
    fn rate(&self) -> f64 {
        self.built.rate
    }

    /// The plan limits, per joint, with the margin applied (as in summary.json).
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(&self.built.limits)
            .context("limits")
            .or_py()?;
        json_to_py(py, &v)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario('{}', {} joints, {} base, origin {})",
            self.built.name,
            self.built.joint_names.len(),
            self.built.base_mode,
            self.origin
        )
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Pickling (for process pools and Dask): the TOML text and the origin.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        let text = this.to_toml()?;
        let restore = py
            .import("flextraj._native")?
            .getattr("_restore_scenario")?;
        (restore, (text, this.origin_text())).into_pyobject(py)
    }
}

/// Rebuilds a pickled scenario.
#[pyfunction]
#[pyo3(signature = (text, origin=None))]
fn _restore_scenario(py: Python<'_>, text: &str, origin: Option<&str>) -> PyResult<PyScenario> {
    py.detach(|| PyScenario::from_state(text, origin)).or_py()
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_function(wrap_pyfunction!(_restore_scenario, m)?)?;
    Ok(())
}
