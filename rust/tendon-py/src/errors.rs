//! The one place where Rust errors become Python exceptions.
//!
//! Configuration problems → `tendon_env.ConfigError` (also a `ValueError`); bad caller input
//! (shape, non-finite values, wrong target kind) → `ValueError`; a diverged simulation →
//! `tendon_env.SimulationError` (also a `RuntimeError`) carrying tick, quantity, index, value.
//! The exception classes live in `tendon_env/errors.py`, so they can carry attributes and
//! subclass the builtin types.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tendon_core::CoreError;

fn raise(py: Python<'_>, class: &str, message: String, details: &[(&str, Py<PyAny>)]) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let cls = py.import("tendon_env.errors")?.getattr(class)?;
        let kwargs = PyDict::new(py);
        for (k, v) in details {
            kwargs.set_item(*k, v)?;
        }
        Ok(PyErr::from_value(cls.call((message.clone(),), Some(&kwargs))?))
    };
    build().unwrap_or_else(|_| PyRuntimeError::new_err(message))
}

/// Maps a core error to the documented Python exception.
pub fn to_py(e: CoreError) -> PyErr {
    Python::attach(|py| {
        let msg = e.to_string();
        let s = |v: &str| v.into_pyobject(py).map(|o| o.into_any().unbind());
        let f = |v: f64| v.into_pyobject(py).map(|o| o.into_any().unbind());
        let u = |v: u64| v.into_pyobject(py).map(|o| o.into_any().unbind());
        let details: PyResult<Vec<(&str, Py<PyAny>)>> = (|| {
            Ok(match &e {
                CoreError::InvalidParameter { field, value, .. } => vec![("field", s(field)?), ("value", s(value)?)],
                CoreError::UnknownName { kind, name, .. } => vec![("field", s(kind)?), ("value", s(name)?)],
                CoreError::Diverged { quantity, index, value, tick } => vec![
                    ("quantity", s(quantity)?),
                    ("index", u(*index as u64)?),
                    ("value", f(*value)?),
                    ("tick", u(*tick)?),
                ],
                _ => vec![],
            })
        })();
        let details = details.unwrap_or_default();
        match &e {
            CoreError::DimensionMismatch { .. } | CoreError::NonFinite { .. } | CoreError::TargetMismatch { .. } => {
                PyValueError::new_err(msg)
            }
            CoreError::Diverged { .. } => raise(py, "SimulationError", msg, &details),
            CoreError::InvalidParameter { .. }
            | CoreError::ConfigParse { .. }
            | CoreError::UnknownName { .. }
            | CoreError::TooFewTendons { .. }
            | CoreError::RankDeficient { .. }
            | CoreError::NoPositiveNullVector { .. } => raise(py, "ConfigError", msg, &details),
            _ => raise(py, "SimulationError", msg, &details),
        }
    })
}

/// Result alias for binding functions.
pub trait IntoPy<T> {
    /// Converts the error side.
    fn py(self) -> PyResult<T>;
}

impl<T> IntoPy<T> for Result<T, CoreError> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}

/// Runs `f`, turning a Rust panic into a `SimulationError` instead of letting pyo3's
/// `PanicException` (a `BaseException`, which kills SB3 subprocess workers) through.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(Python::attach(|py| {
                raise(py, "SimulationError", format!("internal error (a bug, please report): {what}"), &[])
            }))
        }
    }
}
