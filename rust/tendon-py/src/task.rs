//! `tendon_env._core.Pinch` and `tendon_env._core.PinchVector`: the pinch task of tendon-sim as
//! a single env and as N envs, converted to and from Python objects and numpy arrays. One call
//! per step; the simulation runs with the GIL released.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyReadwriteArray1, PyReadwriteArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use tendon_core::CoreError;
use tendon_sim::flat::write_readouts;
use tendon_task::layout::Float32Writer;
use tendon_task::{
    AutoresetMode, Episodic, InfoRecord, InfoValue, Pinch, PinchConfig, PinchInfo, PinchOptions, StepBuffers, Task,
    VecEnv,
};
use tendon_sim::SimParams;

use crate::errors::{guard, to_py, IntoPy};

/// A serde value from a Python object (None: the default), naming the offending field.
fn from_py<T: serde::de::DeserializeOwned + Default>(obj: Option<&Bound<'_, PyAny>>) -> PyResult<T> {
    match obj {
        None => Ok(T::default()),
        Some(o) if o.is_none() => Ok(T::default()),
        Some(o) => tendon_task::config::deserialize(&mut pythonize::Depythonizer::from_object(o)).py(),
    }
}

/// The task of the keyword arguments `config` (a `tier` key picks the tier they override).
fn build(config: Option<&Bound<'_, PyAny>>, sim_params: Option<&Bound<'_, PyAny>>) -> PyResult<Pinch> {
    let table: tendon_task::tiers::Table = from_py(config)?;
    let params: SimParams = from_py(sim_params)?;
    let config: PinchConfig = tendon_task::tiers::from_table(table, &params.scene.object).py()?;
    Pinch::new(config, params).py()
}

/// The observation of `task` as a fresh float32 array.
fn observation<'py>(py: Python<'py>, task: &Pinch) -> Bound<'py, PyArray1<f32>> {
    let mut obs = vec![0.0f32; task.layout().len()];
    task.observe(&mut Float32Writer::new(&mut obs));
    PyArray1::from_vec(py, obs)
}

/// The step info as a dict of Python floats, bools and ints.
fn info_dict<'py>(py: Python<'py>, info: &PinchInfo) -> PyResult<Bound<'py, PyDict>> {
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

/// What a reset reports: the rest state to command from and the drawn episode.
fn reset_info<'py>(py: Python<'py>, task: &Pinch) -> PyResult<Bound<'py, PyDict>> {
    let r = task.readouts();
    let d = PyDict::new(py);
    d.set_item("q", PyArray1::from_slice(py, &r.q))?;
    d.set_item("tip_position", PyArray1::from_slice(py, &r.tip_position))?;
    d.set_item("tip_force", PyArray1::from_slice(py, &r.tip_force))?;
    d.set_item("target_force_n", task.episode().target_force_n)?;
    d.set_item(
        "scene",
        pythonize::pythonize(py, &task.episode().sim).map_err(|e| PyValueError::new_err(e.to_string()))?,
    )?;
    d.set_item(
        "conditions",
        pythonize::pythonize(py, &task.episode().conditions).map_err(|e| PyValueError::new_err(e.to_string()))?,
    )?;
    Ok(d)
}

/// An action as f64 values: float32/float64 arrays directly, anything else through
/// `numpy.asarray`. Non-real dtypes raise TypeError, a wrong shape or NaN/inf ValueError.
fn action_values(obj: &Bound<'_, PyAny>, len: usize) -> PyResult<Vec<f64>> {
    let values: Vec<f64> = if let Ok(a) = obj.cast::<PyArray1<f32>>() {
        a.readonly().as_array().iter().map(|v| f64::from(*v)).collect()
    } else if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        a.readonly().as_array().to_vec()
    } else {
        let np = obj.py().import("numpy")?;
        let arr = np.call_method1("asarray", (obj,))?;
        let dtype = arr.getattr("dtype")?;
        let kind: String = dtype.getattr("kind")?.extract()?;
        if !"fiu".contains(kind.as_str()) || kind.is_empty() {
            return Err(PyTypeError::new_err(format!(
                "action must be real-valued (float or integer), got dtype {}",
                dtype.str()?
            )));
        }
        let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
        if shape != [len] {
            return Err(PyValueError::new_err(format!(
                "action must have shape ({len},), got {}",
                arr.getattr("shape")?.str()?
            )));
        }
        arr.call_method1("astype", ("float64",))?.cast_into::<PyArray1<f64>>()?.readonly().as_array().to_vec()
    };
    if values.len() != len {
        return Err(PyValueError::new_err(format!("action must have shape ({len},), got ({},)", values.len())));
    }
    let bad: Vec<usize> = values.iter().enumerate().filter(|(_, v)| !v.is_finite()).map(|(i, _)| i).collect();
    if !bad.is_empty() {
        let vals: Vec<String> = bad.iter().map(|&i| format!("{}", values[i])).collect();
        return Err(PyValueError::new_err(format!("action has non-finite entries at {bad:?}: [{}]", vals.join(", "))));
    }
    Ok(values)
}

fn layout_dict<'py>(py: Python<'py>, task: &Pinch) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for f in task.layout().fields() {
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

fn info_fields() -> Vec<(&'static str, &'static str)> {
    PinchInfo::fields()
}

/// One pinch env (see `tendon_env/_core.pyi`).
#[pyclass(name = "Pinch", module = "tendon_env._core")]
pub struct PyPinch {
    env: Episodic<Pinch>,
}

#[pymethods]
impl PyPinch {
    #[new]
    #[pyo3(signature = (config = None, sim_params = None))]
    fn new(config: Option<&Bound<'_, PyAny>>, sim_params: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        guard(|| Ok(Self { env: Episodic::new(build(config, sim_params)?) }))
    }

    /// The full configuration (defaults filled in).
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, self.env.task.config()).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The observation fields in order: name, start, stop, low, high, unit, doc.
    fn observation_fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        layout_dict(py, &self.env.task)
    }

    /// Names and kinds (float, bool, int) of the per-step info entries.
    #[staticmethod]
    fn info_fields() -> Vec<(&'static str, &'static str)> {
        info_fields()
    }

    /// Policy period [s].
    #[getter]
    fn dt_s(&self) -> f64 {
        self.env.task.dt_s()
    }

    /// Number of tendons m.
    #[getter]
    fn tendons(&self) -> usize {
        self.env.task.sim().controller().routing().tendons()
    }

    /// Whether a seed was ever given.
    #[getter]
    fn is_seeded(&self) -> bool {
        self.env.is_seeded()
    }

    /// Steps since reset.
    #[getter]
    fn steps(&self) -> u64 {
        self.env.task.steps()
    }

    /// Resets to the next episode of the seed stream (restarted at `seed` if given).
    #[pyo3(signature = (seed = None, options = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        options: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        guard(|| {
            let options: PinchOptions = from_py(options)?;
            let env = &mut self.env;
            py.detach(|| env.reset(seed, &options)).py()?;
            Ok((observation(py, &self.env.task), reset_info(py, &self.env.task)?))
        })
    }

    /// One step: (observation, reward, terminated, truncated, info). Raises SimulationError if
    /// the simulation diverged (reset to continue).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>)> {
        guard(|| {
            if !self.env.is_seeded() {
                return Err(pyo3::exceptions::PyRuntimeError::new_err("call reset() before step()"));
            }
            let a = action_values(action, self.env.task.action_len())?;
            let task = &mut self.env.task;
            let t = py.detach(|| task.step(&a));
            if let Some(e) = t.error {
                return Err(to_py(e));
            }
            Ok((observation(py, &self.env.task), t.reward, t.terminated, false, info_dict(py, &t.info)?))
        })
    }

    /// The current readouts, flat (layout: `readout_layout(tendons)`).
    fn readouts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut flat = Vec::with_capacity(64);
        write_readouts(self.env.task.readouts(), &mut flat);
        PyArray1::from_vec(py, flat)
    }

    /// The targets (x_d [m], ẋ_d [m/s], f_d [N]; 9 values) of an action.
    fn targets_of<'py>(&self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let a = action_values(action, 6)?;
        let t = self.env.task.targets_of(&[a[0], a[1], a[2], a[3], a[4], a[5]]);
        Ok(PyArray1::from_vec(py, t.x_d.iter().chain(t.xdot_d.iter()).chain(t.f_d.iter()).copied().collect()))
    }

    /// The action whose targets are x_d [m] and f_d [N] (clipped into [-1, 1]).
    fn action_of<'py>(&self, py: Python<'py>, x_d: [f64; 3], f_d: [f64; 3]) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.env.task.action_of(x_d, f_d))
    }

    /// The thumb pad's top centre in the palm frame [m] (the origin of `object_rel_pad`).
    #[getter]
    fn thumb_pad_top_m(&self) -> [f64; 3] {
        self.env.task.sim().base_params().scene.thumb_pad_top_m
    }

    /// Radius of the fingertip pad, a sphere centred on the endpoint x [m].
    #[getter]
    fn tip_pad_radius_m(&self) -> f64 {
        self.env.task.sim().base_params().scene.tip_pad_radius_m
    }

    /// The current episode as a dict.
    fn episode<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, self.env.task.episode()).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The whole state (simulation, rules, seed stream) as versioned bytes.
    fn snapshot_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.env.to_snapshot_bytes().py()?))
    }

    /// An env from `snapshot_bytes()`; it continues bit-identically.
    #[staticmethod]
    fn from_snapshot_bytes(data: &[u8]) -> PyResult<Self> {
        guard(|| Ok(Self { env: Episodic::from_snapshot_bytes(data).py()? }))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let py = slf.py();
        Ok((slf.get_type().getattr("from_snapshot_bytes")?, (slf.borrow().snapshot_bytes(py)?,)))
    }

    /// An RGB frame (height, width, 3) uint8 of the scene.
    fn render<'py>(&self, py: Python<'py>, width: usize, height: usize) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
        guard(|| {
            let sim = self.env.task.sim();
            let img = py.detach(|| sim.render(width, height)).py()?;
            PyArray1::from_vec(py, img.rgb).reshape([img.height, img.width, 3])
        })
    }
}

/// N pinch envs (see `tendon_env/_core.pyi`).
#[pyclass(name = "PinchVector", module = "tendon_env._core")]
pub struct PyPinchVector {
    venv: VecEnv<Pinch>,
}

#[pymethods]
impl PyPinchVector {
    #[new]
    #[pyo3(signature = (num_envs, num_threads = 0, autoreset_mode = "next_step", max_episode_steps = 250, config = None, sim_params = None))]
    fn new(
        num_envs: usize,
        num_threads: usize,
        autoreset_mode: &str,
        max_episode_steps: u64,
        config: Option<&Bound<'_, PyAny>>,
        sim_params: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        guard(|| {
            let mode: AutoresetMode = autoreset_mode.parse().py()?;
            let task = build(config, sim_params)?;
            Ok(Self { venv: VecEnv::new(task, num_envs, num_threads, mode, max_episode_steps).py()? })
        })
    }

    /// Number of envs.
    #[getter]
    fn num_envs(&self) -> usize {
        self.venv.len()
    }

    /// Threads of the pool.
    #[getter]
    fn num_threads(&self) -> usize {
        self.venv.threads()
    }

    /// The time limit [steps].
    #[getter]
    fn max_episode_steps(&self) -> u64 {
        self.venv.max_episode_steps()
    }

    /// Number of tendons m.
    #[getter]
    fn tendons(&self) -> PyResult<usize> {
        Ok(self.venv.task(0).py()?.sim().controller().routing().tendons())
    }

    /// Length of one observation.
    #[getter]
    fn obs_len(&self) -> usize {
        self.venv.obs_len()
    }

    /// Length of one info row.
    #[getter]
    fn info_len(&self) -> usize {
        self.venv.info_len()
    }

    /// The full configuration (defaults filled in).
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let task = self.venv.task(0).py()?;
        pythonize::pythonize(py, task.config()).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The observation fields in order (as `Pinch.observation_fields`).
    fn observation_fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        layout_dict(py, self.venv.task(0).py()?)
    }

    /// Names and kinds of the per-step info entries (the columns of `infos`).
    #[staticmethod]
    fn info_fields() -> Vec<(&'static str, &'static str)> {
        info_fields()
    }

    /// Policy period [s].
    #[getter]
    fn dt_s(&self) -> PyResult<f64> {
        Ok(self.venv.task(0).py()?.dt_s())
    }

    /// Resets every env (in parallel) with `seeds[i]` and `options` (one dict for all or a list
    /// of N), writing the observations into `obs` (N × obs_len float32).
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
        options: &Bound<'py, PyAny>,
        mut obs: PyReadwriteArray2<'py, f32>,
    ) -> PyResult<()> {
        guard(|| {
            let opts: Vec<PinchOptions> = if let Ok(list) = options.cast::<PyList>() {
                list.iter().map(|o| from_py(Some(&o))).collect::<PyResult<_>>()?
            } else {
                vec![from_py(Some(options))?]
            };
            let o = obs.as_slice_mut()?;
            let venv = &mut self.venv;
            py.detach(|| venv.reset(&seeds, &opts, o)).py()
        })
    }

    /// Resets env i alone, writing its observation into `obs` (obs_len float32).
    #[pyo3(signature = (i, seed, options, obs))]
    fn reset_env<'py>(
        &mut self,
        py: Python<'py>,
        i: usize,
        seed: Option<u64>,
        options: Option<&Bound<'py, PyAny>>,
        mut obs: PyReadwriteArray1<'py, f32>,
    ) -> PyResult<()> {
        guard(|| {
            let opt: PinchOptions = from_py(options)?;
            let o = obs.as_slice_mut()?;
            let venv = &mut self.venv;
            py.detach(|| venv.reset_env(i, seed, &opt, o)).py()
        })
    }

    /// Steps all envs with `actions` (N × 6 float64), autoresetting as the mode says, writing
    /// the caller-owned buffers in place. Returns [(i, exception)] of envs that diverged.
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
        mut obs: PyReadwriteArray2<'py, f32>,
        mut rewards: PyReadwriteArray1<'py, f64>,
        mut terminated: PyReadwriteArray1<'py, bool>,
        mut truncated: PyReadwriteArray1<'py, bool>,
        mut infos: PyReadwriteArray2<'py, f64>,
        mut stepped: PyReadwriteArray1<'py, bool>,
        mut reset: PyReadwriteArray1<'py, bool>,
        mut final_obs: PyReadwriteArray2<'py, f32>,
    ) -> PyResult<Vec<(usize, Py<PyAny>)>> {
        guard(|| {
            let n = self.venv.len();
            tendon_core::error::check_len("actions rows", n, actions.shape()[0]).py()?;
            let a = actions.as_slice()?;
            let out = StepBuffers {
                obs: obs.as_slice_mut()?,
                rewards: rewards.as_slice_mut()?,
                terminated: terminated.as_slice_mut()?,
                truncated: truncated.as_slice_mut()?,
                infos: infos.as_slice_mut()?,
                stepped: stepped.as_slice_mut()?,
                reset: reset.as_slice_mut()?,
                final_obs: final_obs.as_slice_mut()?,
            };
            let venv = &mut self.venv;
            let errors = py.detach(|| venv.step(a, out)).py()?;
            Ok(errors.into_iter().map(|(i, e): (usize, CoreError)| (i, to_py(e).into_value(py).into_any())).collect())
        })
    }

    /// Every env and the settings as versioned bytes.
    fn snapshot_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.venv.to_snapshot_bytes().py()?))
    }

    /// A vector env from `snapshot_bytes()`; it continues bit-identically.
    #[staticmethod]
    fn from_snapshot_bytes(data: &[u8]) -> PyResult<Self> {
        guard(|| Ok(Self { venv: VecEnv::from_snapshot_bytes(data).py()? }))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let py = slf.py();
        Ok((slf.get_type().getattr("from_snapshot_bytes")?, (slf.borrow().snapshot_bytes(py)?,)))
    }

    /// What a reset of env i reported (its rest state and episode).
    fn reset_info<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        reset_info(py, self.venv.task(i).py()?)
    }

    /// Steps taken in env i's current episode.
    fn episode_steps(&self, i: usize) -> PyResult<u64> {
        self.venv.episode_steps(i).py()
    }

    /// Env i's current readouts, flat (layout: `readout_layout(tendons)`).
    fn readouts<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut flat = Vec::with_capacity(64);
        write_readouts(self.venv.task(i).py()?.readouts(), &mut flat);
        Ok(PyArray1::from_vec(py, flat))
    }

    /// An RGB frame (height, width, 3) uint8 of env i.
    fn render<'py>(
        &self,
        py: Python<'py>,
        i: usize,
        width: usize,
        height: usize,
    ) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
        guard(|| {
            let sim = self.venv.task(i).py()?.sim();
            let img = py.detach(|| sim.render(width, height)).py()?;
            PyArray1::from_vec(py, img.rgb).reshape([img.height, img.width, 3])
        })
    }
}

/// The benchmark tiers of the pinch task: (name, description) pairs, easiest first.
#[pyfunction]
pub fn pinch_tiers() -> Vec<(&'static str, &'static str)> {
    tendon_task::tiers::TIERS.iter().map(|t| (*t, tendon_task::tiers::describe(t))).collect()
}

/// The keyword arguments that turn the default pinch task into tier `name` (the fields in which
/// it differs, alphabetically); `sim_params` gives the nominal object of `nominal`.
#[pyfunction]
#[pyo3(signature = (name, sim_params=None))]
pub fn pinch_tier_overrides<'py>(
    py: Python<'py>,
    name: &str,
    sim_params: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let params: SimParams = from_py(sim_params)?;
        let object = &params.scene.object;
        // The values as `config()` gives them (tuples for fixed-size arrays), for the keys that differ.
        let full = pythonize::pythonize(py, &tendon_task::tiers::tier(name, object).py()?)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let d = PyDict::new(py);
        for (k, _) in tendon_task::tiers::differences(name, object).py()? {
            d.set_item(&k, full.get_item(&k)?)?;
        }
        Ok(d)
    })
}
