//! The time law (`flextraj.profile`) and the rigid-body dynamics at one state
//! (`flextraj.inspect`).

use crate::scenario::PyScenario;
use crate::{json_to_py, OrPy, Res};
use anyhow::bail;
use flextraj::inspect::input;
use flextraj::profile::{Kind, Limits, Profile};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use serde_json::{json, Value};

/// A bounded-snap time law λ(t) from 0 to `distance` under limits η = (v, a, j, s).
#[pyclass(module = "flextraj._native", name = "Profile", frozen)]
pub struct PyProfile {
    pub(crate) profile: Profile,
    pub(crate) eta: Limits,
}

pub(crate) fn parse_kind(kind: &str) -> Res<Kind> {
    kind.parse::<Kind>()
        .map_err(|e| anyhow::anyhow!("kind '{kind}': {e}"))
}

/// η from four values, with the command line's message (`study::eta_from_values`).
pub(crate) fn eta_of(eta: &[f64]) -> Res<Limits> {
    Ok(flextraj::study::eta_from_values(eta)?)
}

/// The values of a 1-D array, contiguous or not.
pub(crate) fn values(a: &PyReadonlyArray1<'_, f64>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

/// A vector argument as f64 values: a float, a list or a 1-D array.
pub(crate) fn vector(obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(vec![x]);
    }
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        return Ok(values(&a));
    }
    obj.extract::<Vec<f64>>()
}

/// An (rows, cols) array that owns `data` (row-major); no copy.
pub(crate) fn matrix<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, data).reshape([rows, cols])
}

#[pymethods]
impl PyProfile {
    /// Duration T_f, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.profile.duration()
    }

    /// Profile family: "recursive" or "optimal".
    #[getter]
    fn kind(&self) -> String {
        self.profile.kind().as_str().to_string()
    }

    /// The limits η = (v, a, j, s).
    #[getter]
    fn eta(&self) -> (f64, f64, f64, f64) {
        (self.eta.v, self.eta.a, self.eta.j, self.eta.s)
    }

    /// Distance D covered by λ.
    #[getter]
    fn distance(&self) -> f64 {
        self.profile.distance()
    }

    /// Which of v, a, j the profile reaches: a dict of bools.
    #[getter]
    fn reached(&self) -> (bool, bool, bool) {
        let r = self.profile.reached();
        (r.v, r.a, r.j)
    }

    /// Peaks (|λ̇|, |λ̈|, |λ⃛|, |λ⁗|) over the motion.
    #[getter]
    fn peaks(&self) -> (f64, f64, f64, f64) {
        let [v, a, j, s] = self.profile.peaks();
        (v, a, j, s)
    }

    /// The phases (constant-snap segments) as an array of rows (t0, duration, snap).
    #[getter]
    fn phases<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let segs = self.profile.segments();
        let data: Vec<f64> = segs
            .iter()
            .flat_map(|s| [s.t0, s.duration, s.snap])
            .collect();
        matrix(py, data, segs.len(), 3)
    }

    /// [λ, λ̇, λ̈, λ⃛, λ⁗] at times `t` (a float, a list or an array): an array of shape
    /// (len(t), 5).
    fn eval<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let t = vector(t)?;
        let p = &self.profile;
        let out = py.detach(|| {
            let mut out = Vec::with_capacity(5 * t.len());
            for &ti in &t {
                out.extend_from_slice(&p.eval(ti));
            }
            out
        });
        matrix(py, out, t.len(), 5)
    }

    /// The samples at `rate` Hz, as `flextraj profile --out` writes them: an array of rows
    /// (t, λ, λ̇, λ̈, λ⃛, λ⁗) for t_k = k / rate.
    #[pyo3(signature = (rate=400.0))]
    fn sample<'py>(&self, py: Python<'py>, rate: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = &self.profile;
        let data = py
            .detach(|| -> Res<Vec<f64>> {
                if !(rate.is_finite() && rate > 0.0) {
                    bail!("rate = {rate} Hz, expected a finite value > 0");
                }
                let mut samples = Vec::new();
                p.sample_into(rate, &mut samples);
                if samples.is_empty() {
                    bail!(
                        "rate = {rate} Hz gives too many samples for T_f = {} s",
                        p.duration()
                    );
                }
                Ok(samples
                    .iter()
                    .enumerate()
                    .flat_map(|(k, s)| {
                        let mut row = [0.0; 6];
                        row[0] = k as f64 / rate;
                        row[1..].copy_from_slice(s);
                        row
                    })
                    .collect())
            })
            .or_py()?;
        let rows = data.len() / 6;
        matrix(py, data, rows, 6)
    }

    /// The result as `flextraj profile --json` prints it (without the CSV entry).
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let p = &self.profile;
        let reached = p.reached();
        let [vp, ap, jp, _] = p.peaks();
        let phases: Vec<Value> = p
            .segments()
            .iter()
            .map(|s| json!({ "t0": s.t0, "duration": s.duration, "snap": s.snap }))
            .collect();
        let mut object = json!({
            "kind": p.kind().as_str(),
            "eta": self.eta.to_array(),
            "distance": p.distance(),
            "T_f": p.duration(),
            "reached": { "v": reached.v, "a": reached.a, "j": reached.j },
            "peaks": { "v": vp, "a": ap, "j": jp },
            "phases": phases,
        });
        if p.kind() == Kind::Optimal {
            let r = Profile::recursive(self.eta, p.distance()).or_py()?;
            object["recursive_T_f"] = json!(r.duration());
            object["saving"] = json!(1.0 - p.duration() / r.duration());
        }
        json_to_py(py, &object)
    }

    fn __repr__(&self) -> String {
        format!(
            "Profile({}, eta=[{}, {}, {}, {}], D={}, T_f={} s)",
            self.profile.kind().as_str(),
            self.eta.v,
            self.eta.a,
            self.eta.j,
            self.eta.s,
            self.profile.distance(),
            self.profile.duration()
        )
    }
}

/// The bounded-snap time law for limits `eta` = (v, a, j, s) over `distance` (as
/// `flextraj profile`): `kind` "recursive" (the paper's) or "optimal" (minimum time).
#[pyfunction]
#[pyo3(signature = (eta, distance=1.0, kind="recursive"))]
fn profile(py: Python<'_>, eta: Vec<f64>, distance: f64, kind: &str) -> PyResult<PyProfile> {
    py.detach(|| -> Res<PyProfile> {
        let limits = eta_of(&eta)?;
        let limits = Limits::new(limits.v, limits.a, limits.j, limits.s)?;
        let kind = parse_kind(kind)?;
        Ok(PyProfile {
            profile: Profile::new(kind, limits, distance)?,
            eta: limits,
        })
    })
    .or_py()
}


/// The rigid-body dynamics of the scenario's robot at one state, with the keys and values of
/// `flextraj inspect` (matrices as nested lists; the Python wrapper makes them arrays).
#[pyfunction]
#[pyo3(signature = (scenario, q=None, qd=None, qdd=None, tau=None, base_twist=None))]
fn _inspect<'py>(
    py: Python<'py>,
    scenario: PyRef<'py, PyScenario>,
    q: Option<Vec<f64>>,
    qd: Option<Vec<f64>>,
    qdd: Option<Vec<f64>>,
    tau: Option<Vec<f64>>,
    base_twist: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyAny>> {
    let sc = &scenario.built;
    let out = py
        .detach(|| -> Res<Value> {
            let model = &sc.model;
            let n = model.dof();
            let q = input("q", q, n)?;
            let qd = input("qd", qd, n)?;
            let qdd = input("qdd", qdd, n)?;
            let tau_in = input("tau", tau, n)?;
            let w = input("base_twist", base_twist, 6)?;
            let r = flextraj::inspect::inspect(model, &q, &qd, &qdd, &tau_in, &w)?;
            Ok(flextraj::inspect::to_json(
                sc,
                [&q, &qd, &qdd, &tau_in, &w],
                &r,
            ))
        })
        .or_py()?;
    json_to_py(py, &out)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyProfile>()?;
    m.add_function(wrap_pyfunction!(profile, m)?)?;
    m.add_function(wrap_pyfunction!(_inspect, m)?)?;
    Ok(())
}
