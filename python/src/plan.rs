//! `flextraj.plan` and `flextraj.optimize`: the computations of `flextraj plan` and `flextraj
//! optimize`, with the columns of trajectory.csv as NumPy arrays and the entries of
//! summary.json (peaks, binding constraints, status) as dicts.
//!
//! Both are thin wrappers of `flextraj::study` (`plan`, `optimize`, `optimize_free_law`), the
//! calls the command line makes: the summary is the study's record, serialised as the CLI
//! writes it, so that the peaks, the binding constraints and the status cannot drift apart.

use crate::compute::{matrix, parse_kind};
use crate::scenario::PyScenario;
use crate::{json_to_py, OrPy, Res};
use flextraj::plan::Plan;
use flextraj::profile::Profile;
use flextraj::scenario::BaseMode;
use flextraj::study::{self, OptimizeOptions, PlanOptions, TimeLawFamily};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;

/// A sampled plan: the columns of trajectory.csv as arrays, and its summary.
#[pyclass(module = "flextraj._native", name = "Plan", frozen)]
pub struct PyPlan {
    pub(crate) t: Py<PyArray1<f64>>,
    pub(crate) lambda: Py<PyArray1<f64>>,
    pub(crate) q: Py<PyArray2<f64>>,
    pub(crate) qd: Py<PyArray2<f64>>,
    pub(crate) q_m: Py<PyArray2<f64>>,
    pub(crate) tau_m: Py<PyArray2<f64>>,
    pub(crate) tau_m_discrete: Option<Py<PyArray2<f64>>>,
    pub(crate) q_m_naive: Py<PyArray2<f64>>,
    pub(crate) f_b: Option<Py<PyArray2<f64>>>,
    pub(crate) summary: Py<PyAny>,
    pub(crate) time_law: Py<PyAny>,
}

impl PyPlan {
    /// Moves the plan's vectors into NumPy arrays (no copy).
    fn new(py: Python<'_>, plan: Plan, summary: &Value, law: &Profile) -> PyResult<Self> {
        let record = serde_json::to_value(law.to_record()).or_py()?;
        let (n, k) = (plan.n, plan.t.len());
        let m = |v: Vec<f64>, cols: usize| -> PyResult<Py<PyArray2<f64>>> {
            Ok(matrix(py, v, k, cols)?.unbind())
        };
        let opt = |v: Vec<f64>, cols: usize| -> PyResult<Option<Py<PyArray2<f64>>>> {
            if v.is_empty() {
                Ok(None)
            } else {
                m(v, cols).map(Some)
            }
        };
        Ok(Self {
            t: PyArray1::from_vec(py, plan.t).unbind(),
            lambda: PyArray1::from_vec(py, plan.lambda).unbind(),
            q: m(plan.q, n)?,
            qd: m(plan.qd, n)?,
            q_m: m(plan.q_m, n)?,
            tau_m: m(plan.tau_m, n)?,
            tau_m_discrete: opt(plan.tau_m_discrete, n)?,
            q_m_naive: m(plan.q_m_naive, n)?,
            f_b: opt(plan.f_b, 6)?,
            summary: json_to_py(py, summary)?.unbind(),
            time_law: json_to_py(py, &record)?.unbind(),
        })
    }
}

#[pymethods]
impl PyPlan {
    /// Sample times t_k = k / rate, s.
    #[getter]
    fn t(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.t.clone_ref(py)
    }
    /// λ(t_k).
    #[getter]
    fn lambda_(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.lambda.clone_ref(py)
    }
    /// Desired link angles q_d(t_k), rad: shape (samples, joints).
    #[getter]
    fn q(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.q.clone_ref(py)
    }
    /// Desired link rates q̇_d(t_k), rad/s.
    #[getter]
    fn qd(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.qd.clone_ref(py)
    }
    /// Motor command held over [t_k, t_k + 1/rate), rad (motor side).
    #[getter]
    fn q_m(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.q_m.clone_ref(py)
    }
    /// Motor torque τ_m(t_k), N·m.
    #[getter]
    fn tau_m(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.tau_m.clone_ref(py)
    }
    /// The paper's discrete motor torque per hold, N·m (None without motor inertia).
    #[getter]
    fn tau_m_discrete(&self, py: Python<'_>) -> Option<Py<PyArray2<f64>>> {
        self.tau_m_discrete.as_ref().map(|a| a.clone_ref(py))
    }
    /// The naive command q_m = N q_d at the same instants, rad.
    #[getter]
    fn q_m_naive(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.q_m_naive.clone_ref(py)
    }
    /// Base wrench [n; f] in B about the base COM (controlled base), else None: shape
    /// (samples, 6).
    #[getter]
    fn f_b(&self, py: Python<'_>) -> Option<Py<PyArray2<f64>>> {
        self.f_b.as_ref().map(|a| a.clone_ref(py))
    }
    /// The summary (the entries of summary.json).
    #[getter]
    fn summary(&self, py: Python<'_>) -> Py<PyAny> {
        self.summary.clone_ref(py)
    }
    /// The exact time law of the plan, as timelaw.json records it: `kind`, `distance`,
    /// `duration`, `breakpoints` and, per piece, `start` ([λ, λ̇, λ̈, λ⃛] at its start) and
    /// `snap`. For a free-form optimum, its piecewise-constant snap on the M intervals.
    #[getter]
    fn time_law(&self, py: Python<'_>) -> Py<PyAny> {
        self.time_law.clone_ref(py)
    }
    /// Duration of the motion T_f, s.
    #[getter]
    fn duration(&self, py: Python<'_>) -> PyResult<f64> {
        self.summary.bind(py).get_item("T_f")?.extract()
    }
    /// "within_limits" or "limits_exceeded" (plan); "converged" or "budget_exhausted"
    /// (optimize).
    #[getter]
    fn status(&self, py: Python<'_>) -> PyResult<String> {
        self.summary.bind(py).get_item("status")?.extract()
    }
    /// Continuous-time peaks of |τ_m|, |q̇|, |f_b| with their limits (summary["peaks"]).
    #[getter]
    fn peaks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.summary.bind(py).get_item("peaks")
    }
    /// The binding constraints (summary["binding"]).
    #[getter]
    fn binding<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.summary.bind(py).get_item("binding")
    }

    /// Every column of trajectory.csv by its header name (t, lambda, q_1 … q_n, qd_1 …,
    /// q_m_1 …, tau_m_1 …[, f_b_1 … f_b_6]), as views of the arrays (no copy).
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("t", self.t.bind(py))?;
        d.set_item("lambda", self.lambda.bind(py))?;
        let mut groups = vec![
            ("q", &self.q),
            ("qd", &self.qd),
            ("q_m", &self.q_m),
            ("tau_m", &self.tau_m),
        ];
        if let Some(f) = &self.f_b {
            groups.push(("f_b", f));
        }
        for (name, a) in groups {
            let a = a.bind(py);
            let cols: usize = a.getattr("shape")?.get_item(1)?.extract()?;
            for i in 0..cols {
                let col = a.get_item((pyo3::types::PySlice::full(py), i))?;
                d.set_item(format!("{name}_{}", i + 1), col)?;
            }
        }
        Ok(d)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Plan(T_f={} s, {} samples, {})",
            self.duration(py)?,
            self.t.bind(py).len()?,
            self.status(py)?
        ))
    }
}

/// The base mode named by `base` (`None`: the scenario's).
fn base_opt(base: Option<&str>) -> Res<Option<BaseMode>> {
    Ok(base.map(flextraj::named::parse::<BaseMode>).transpose()?)
}

/// The feedforward of `scenario` at η (the scenario's when omitted), as `flextraj plan`
/// (`flextraj::study::plan`): returns a `Plan` (arrays of trajectory.csv, summary of
/// summary.json).
#[pyfunction]
#[pyo3(signature = (scenario, eta=None, base=None, rate=None, kind=None))]
fn plan(
    py: Python<'_>,
    scenario: PyRef<'_, PyScenario>,
    eta: Option<Vec<f64>>,
    base: Option<String>,
    rate: Option<f64>,
    kind: Option<String>,
) -> PyResult<PyPlan> {
    let sc = &scenario.built;
    let (plan, law, summary) = py
        .detach(|| -> Res<(Plan, Profile, Value)> {
            let options = PlanOptions {
                eta: eta.as_deref().map(study::eta_from_values).transpose()?,
                base: base_opt(base.as_deref())?,
                rate,
                kind: kind.as_deref().map(parse_kind).transpose()?,
            };
            let o = study::plan(sc, &options)?;
            let summary = serde_json::to_value(&o.summary)?;
            Ok((o.plan, o.profile, summary))
        })
        .or_py()?;
    PyPlan::new(py, plan, &summary, &law)
}

/// The shortest time law of `scenario` under its limits, as `flextraj optimize`
/// (`flextraj::study::optimize` or `optimize_free_law`): returns its `Plan`, whose summary is
/// the optimize folder's summary.json. `time_law` "bounded-snap" (paper eq. 19: T_f, η, the
/// initial guess and the gain) or "free" (piecewise-constant snap on `intervals` equal
/// intervals, warm-started from the bounded-snap optimum: T_f, the gain over bounded snap, the
/// bounded-snap summary under "bounded_snap"); both with the peaks, the binding constraints,
/// the status and the iterations. `margin` (percent of every limit kept in reserve) replaces
/// the scenario's. Raises `InfeasibleError` when no time law satisfies the limits.
#[pyfunction]
#[pyo3(signature = (scenario, base=None, rate=None, margin=None, kind=None, starts=None, seed=0, time_law="bounded-snap", intervals=300, min_snap_periods=0.0))]
#[allow(clippy::too_many_arguments)]
fn optimize(
    py: Python<'_>,
    scenario: PyRef<'_, PyScenario>,
    base: Option<String>,
    rate: Option<f64>,
    margin: Option<f64>,
    kind: Option<String>,
    starts: Option<usize>,
    seed: u64,
    time_law: &str,
    intervals: usize,
    min_snap_periods: f64,
) -> PyResult<PyPlan> {
    let sc = &scenario.built;
    let (plan, law, summary) = py
        .detach(|| -> Res<(Plan, Profile, Value)> {
            let family: TimeLawFamily = time_law.parse()?;
            let options = OptimizeOptions {
                base: base_opt(base.as_deref())?,
                rate,
                margin,
                kind: kind.as_deref().map(parse_kind).transpose()?,
                starts,
                seed,
                min_snap_periods,
            };
            Ok(match family {
                TimeLawFamily::BoundedSnap => {
                    let o = study::optimize(sc, &options, &mut |_| {})?;
                    let summary = serde_json::to_value(&o.summary)?;
                    (o.solution.plan, o.solution.profile, summary)
                }
                TimeLawFamily::Free => {
                    let o = study::optimize_free_law(sc, &options, intervals, &mut |_| {})?;
                    let summary = serde_json::to_value(&o.summary)?;
                    (o.solution.plan, o.solution.profile, summary)
                }
            })
        })
        .or_py()?;
    PyPlan::new(py, plan, &summary, &law)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPlan>()?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    Ok(())
}
