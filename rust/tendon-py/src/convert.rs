//! Conversions between Python objects and the task's types: parameters (serde through
//! pythonize, naming the offending field), arrays of actions, layouts and info records.

use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use tendon_core::CoreError;
use tendon_sim::SimParams;
use tendon_task::{InfoRecord, InfoValue, Layout, Pinch, PinchConfig, PinchInfo};

use crate::errors::IntoPy;

/// A serde value from a Python object (None: the default), naming the offending field under
/// `prefix` (empty: the object's own keys).
pub fn from_py<T: serde::de::DeserializeOwned + Default>(obj: Option<&Bound<'_, PyAny>>, prefix: &str) -> PyResult<T> {
    match obj {
        None => Ok(T::default()),
        Some(o) if o.is_none() => Ok(T::default()),
        Some(o) => tendon_task::config::deserialize(&mut pythonize::Depythonizer::from_object(o))
            .map_err(|e| match (e, prefix) {
                (CoreError::InvalidParameter { field, value, reason }, p) if !p.is_empty() => {
                    let field = if field.is_empty() || field == "." { p.to_string() } else { format!("{p}.{field}") };
                    CoreError::InvalidParameter { field, value, reason }
                }
                (e, _) => e,
            })
            .py(),
    }
}

/// The task config of the keyword arguments `config` (a `tier` key picks the tier they
/// override) and the sim parameters `sim_params`.
pub fn config_of(
    config: Option<&Bound<'_, PyAny>>,
    sim_params: Option<&Bound<'_, PyAny>>,
) -> PyResult<(PinchConfig, SimParams)> {
    let table: tendon_task::tiers::Table = from_py(config, "")?;
    let params: SimParams = from_py(sim_params, "sim_params")?;
    let config = tendon_task::tiers::from_table(table, &params.scene.object).py()?;
    Ok((config, params))
}

/// The task of `config_of`.
pub fn task_of(config: Option<&Bound<'_, PyAny>>, sim_params: Option<&Bound<'_, PyAny>>) -> PyResult<Pinch> {
    let (config, params) = config_of(config, sim_params)?;
    Pinch::new(config, params).py()
}

/// A Python value as a real (float or integer) numpy array of float64 and its shape; other
/// dtypes (complex, bool, strings, objects) raise TypeError naming `what`.
pub fn real_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        return Ok((vec![a.len()], a.readonly().as_array().to_vec()));
    }
    if let Ok(a) = obj.cast::<PyArray1<f32>>() {
        return Ok((vec![a.len()], a.readonly().as_array().iter().map(|v| f64::from(*v)).collect()));
    }
    let np = obj.py().import("numpy")?;
    let arr = np.call_method1("asarray", (obj,))?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if kind.is_empty() || !"fiu".contains(kind.as_str()) {
        return Err(PyTypeError::new_err(format!(
            "{what} must be real-valued (float or integer), got dtype {}",
            dtype.str()?
        )));
    }
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let flat = np.call_method1("ascontiguousarray", (arr, "float64"))?.call_method1("reshape", (-1,))?;
    Ok((shape, flat.cast_into::<PyArray1<f64>>()?.readonly().as_array().to_vec()))
}

/// `values` of `shape` as the rank the caller expects (`shape` names it in the error).
pub fn check_rank(what: &str, shape: &[usize], want: &[usize]) -> PyResult<()> {
    if shape == want {
        return Ok(());
    }
    let fmt = |s: &[usize]| {
        if s.len() == 1 {
            format!("({},)", s[0])
        } else {
            format!("{s:?}").replace('[', "(").replace(']', ")")
        }
    };
    Err(PyValueError::new_err(format!("{what} must have shape {}, got {}", fmt(want), fmt(shape))))
}

/// The observation fields of a layout: name, start, stop, low, high, unit, doc.
pub fn layout_list<'py>(py: Python<'py>, layout: &Layout) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for f in layout.fields() {
        let d = PyDict::new(py);
        d.set_item("name", f.field.name)?;
        d.set_item("start", f.start)?;
        d.set_item("stop", f.start + f.len)?;
        d.set_item("low", f.field.low)?;
        d.set_item("high", f.field.high)?;
        d.set_item("unit", f.field.unit)?;
        d.set_item("doc", f.field.doc)?;
        list.append(d)?;
    }
    Ok(list)
}

/// The step info as a dict of Python floats, bools and ints.
pub fn info_dict<'py>(py: Python<'py>, info: &PinchInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let mut result = Ok(());
    info.visit(&mut |name, value| {
        if result.is_ok() {
            result = match value {
                InfoValue::F64(v) => d.set_item(name, v),
                InfoValue::Bool(v) => d.set_item(name, v),
                InfoValue::Int(v) => d.set_item(name, v),
            };
        }
    });
    result.map(|_| d)
}

/// A serde value as a Python object.
pub fn to_py_value<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// What a reset reports: the rest state to command from and the drawn episode.
pub fn reset_info<'py>(py: Python<'py>, task: &Pinch) -> PyResult<Bound<'py, PyDict>> {
    let r = task.readouts();
    let d = PyDict::new(py);
    d.set_item("q", PyArray1::from_slice(py, &r.q))?;
    d.set_item("tip_position", PyArray1::from_slice(py, &r.tip_position))?;
    d.set_item("tip_force", PyArray1::from_slice(py, &r.tip_force))?;
    d.set_item("target_force_n", task.episode().target_force_n)?;
    d.set_item("scene", to_py_value(py, &task.episode().scene)?)?;
    d.set_item("conditions", to_py_value(py, &task.episode().conditions)?)?;
    Ok(d)
}

/// A frame of `task`'s scene as an (height, width, 3) uint8 array.
pub fn frame<'py>(
    py: Python<'py>,
    task: &Pinch,
    width: usize,
    height: usize,
) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
    let sim = task.sim();
    let img = py.detach(|| sim.render(width, height)).py()?;
    PyArray1::from_vec(py, img.rgb).reshape([img.height, img.width, 3])
}

/// What `__reduce__` of an env returns: its `from_snapshot_bytes` and (bytes, render size).
pub type Reduced<'py> = (Bound<'py, PyAny>, (Bound<'py, pyo3::types::PyBytes>, usize, usize));
