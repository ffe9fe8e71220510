//! The native module of the `flextraj` Python package (`flextraj._native`).
//!
//! Conventions of the bindings:
//!
//! - Large results (trajectories, sampled profiles) are NumPy arrays that take ownership of the
//!   Rust vectors they come from (`PyArray::from_vec`, then a reshape, which is a view): no copy.
//!   Small structured results (summaries, peaks, the inspect output) are Python dicts and lists
//!   built from the same serde values the CLI writes as JSON, so the two cannot drift apart.
//! - Every computation runs with the interpreter detached (`Python::detach`), so Python threads
//!   (and Dask's threaded workers) run alongside it.
//! - Errors are `flextraj.FlextrajError` (a `ValueError`) whose message is the CLI's: the error
//!   and its causes joined by ": ". An optimisation whose limits no time law satisfies raises
//!   `flextraj.InfeasibleError`, a subclass.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

mod compute;
mod plan;
mod scenario;
mod simulate;
mod sweep;
mod testbed;

create_exception!(
    _native,
    FlextrajError,
    PyValueError,
    "An error of flextraj: bad input (naming the item, the value and what was expected) or a \
     computation that cannot be done. The message is the one the command line prints."
);
create_exception!(
    _native,
    InfeasibleError,
    FlextrajError,
    "No time law satisfies the limits: a static term (gravity torque, static base wrench) \
     already exceeds one."
);

/// The message of an error and its causes, as the CLI prints it (`{:#}` of anyhow).
pub(crate) fn message(e: &anyhow::Error) -> String {
    flextraj::limits::error_message(e.chain().map(|c| c.to_string()))
}

/// A whole-number keyword argument `name`, any Python int (or object with `__index__`),
/// converted to `T`: a negative, too large or non-integer value raises `FlextrajError` naming
/// the keyword, never `OverflowError` or `TypeError`.
pub(crate) fn whole<T: TryFrom<i128>>(
    name: &str,
    value: &Bound<'_, PyAny>,
    expected: &str,
) -> PyResult<T> {
    use pyo3::types::{PyBool, PyInt};
    let shown = || {
        let text = value
            .repr()
            .map(|s| s.to_string())
            .unwrap_or_else(|_| "?".into());
        flextraj::limits::abridged(&text, 60)
    };
    let integer = !value.is_instance_of::<PyBool>()
        && (value.is_instance_of::<PyInt>() || value.hasattr("__index__")?);
    if !integer {
        return Err(FlextrajError::new_err(format!(
            "{name} = {}: expected a whole number, {expected}",
            shown()
        )));
    }
    value
        .extract::<i128>()
        .ok()
        .and_then(|n| T::try_from(n).ok())
        .ok_or_else(|| FlextrajError::new_err(format!("{name} = {}: expected {expected}", shown())))
}

/// [`whole`] of an optional keyword argument (`None` stays `None`).
pub(crate) fn whole_opt<T: TryFrom<i128>>(
    name: &str,
    value: Option<&Bound<'_, PyAny>>,
    expected: &str,
) -> PyResult<Option<T>> {
    match value {
        Some(v) if !v.is_none() => whole(name, v, expected).map(Some),
        _ => Ok(None),
    }
}

/// An anyhow error as a Python exception.
pub(crate) fn to_py(e: anyhow::Error) -> PyErr {
    use flextraj::optimize::OptimizeError;
    let infeasible = e.chain().any(|c| {
        let optimize = c
            .downcast_ref::<flextraj::Error>()
            .and_then(flextraj::Error::optimize_error)
            .or_else(|| c.downcast_ref::<OptimizeError>());
        matches!(optimize, Some(OptimizeError::Infeasible { .. }))
    });
    if infeasible {
        InfeasibleError::new_err(message(&e))
    } else {
        FlextrajError::new_err(message(&e))
    }
}

/// `Result` of the bindings' internals.
pub(crate) type Res<T> = anyhow::Result<T>;

/// Extension: turn any error into a Python exception.
pub(crate) trait OrPy<T> {
    fn or_py(self) -> PyResult<T>;
}

impl<T, E: Into<anyhow::Error>> OrPy<T> for Result<T, E> {
    fn or_py(self) -> PyResult<T> {
        self.map_err(|e| to_py(e.into()))
    }
}

/// A serde JSON value as a Python object (dict, list, float, int, str, bool, None).
pub(crate) fn json_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => {
            if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any()
            } else if let Some(u) = n.as_u64() {
                u.into_pyobject(py)?.into_any()
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any()
            }
        }
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let list = PyList::empty(py);
            for x in a {
                list.append(json_to_py(py, x)?)?;
            }
            list.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A Python object (numbers, strings, bools, None, lists/tuples/arrays, dicts) as a serde JSON
/// value; `what` and `at` name it in errors (`scenario field`, `path.waypoints`): a NaN or an infinity is refused
/// there ("NaN is not a finite number"), not turned into `null`.
pub(crate) fn py_to_json(obj: &Bound<'_, PyAny>, what: &str, at: &str) -> PyResult<Value> {
    let finite = |x: f64| -> PyResult<Value> {
        if x.is_finite() {
            Ok(Value::from(x))
        } else {
            Err(FlextrajError::new_err(format!(
                "{what} '{at}': {} is not a finite number, expected a finite number",
                if x.is_nan() { "NaN".to_string() } else { x.to_string() }
            )))
        }
    };
    use pyo3::types::{PyBool, PyFloat, PyInt, PyString, PyTuple};
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
    }
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() {
        let x = obj.extract::<f64>().map_err(|_| {
            FlextrajError::new_err(format!(
                "{what} '{at}': {} is too large for a number, expected a finite number",
                flextraj::limits::abridged(&obj.to_string(), 60)
            ))
        })?;
        return finite(x);
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut m = serde_json::Map::new();
        for (k, v) in d.iter() {
            let key = k.str()?.to_string();
            let sub = if at.is_empty() {
                key.clone()
            } else {
                format!("{at}.{key}")
            };
            let inner = py_to_json(&v, what, &sub)?;
            m.insert(key, inner);
        }
        return Ok(Value::Object(m));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() || obj.hasattr("tolist")? {
        let items = if obj.hasattr("tolist")? && !obj.is_instance_of::<PyList>() {
            obj.call_method0("tolist")?
        } else {
            obj.clone()
        };
        if !(items.is_instance_of::<PyList>() || items.is_instance_of::<PyTuple>()) {
            return py_to_json(&items, what, at);
        }
        let mut out = Vec::new();
        for (i, x) in items.try_iter()?.enumerate() {
            out.push(py_to_json(&x?, what, &format!("{at}[{i}]"))?);
        }
        return Ok(Value::Array(out));
    }
    // NumPy scalars and other numbers.
    if let Ok(x) = obj.extract::<f64>() {
        return finite(x);
    }
    Err(FlextrajError::new_err(format!(
        "{what} '{at}': value of type {} cannot be written into a scenario, expected a \
         number, a string, a bool, a list or a dict",
        obj.get_type().name()?
    )))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("FlextrajError", py.get_type::<FlextrajError>())?;
    m.add("InfeasibleError", py.get_type::<InfeasibleError>())?;
    scenario::register(m)?;
    compute::register(m)?;
    plan::register(m)?;
    simulate::register(m)?;
    testbed::register(m)?;
    sweep::register(m)?;
    Ok(())
}
