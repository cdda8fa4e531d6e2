//! `tendon_env._core.PinchVector`: N pinch envs stepped by one call on a thread pool (the GIL
//! released), writing into caller-owned numpy buffers.

use numpy::{PyArray1, PyArray3, PyReadonlyArray1, PyReadwriteArray1, PyReadwriteArray2};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use tendon_core::CoreError;
use tendon_sim::flat::write_readouts;
use tendon_sim::render::check_render_size;
use tendon_task::{AutoresetMode, Pinch, PinchOptions, StepBuffers, VecEnv};

use crate::convert::{check_rank, frame, from_py, real_array, reset_info, task_of, Reduced};
use crate::errors::{guard, to_py, IntoPy};
use crate::spec::PyPinchSpec;

/// N pinch envs (see `tendon_env/_core.pyi`).
#[pyclass(name = "PinchVector", module = "tendon_env._core")]
pub struct PyPinchVector {
    venv: VecEnv<Pinch>,
    render_size: (usize, usize),
}

/// `reset` options: None (none), one mapping for every env, or a list of N (None entries: none).
fn options_of(options: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<PinchOptions>> {
    match options {
        Some(o) if o.is_instance_of::<PyList>() || o.is_instance_of::<pyo3::types::PyTuple>() => {
            o.try_iter()?.enumerate().map(|(i, x)| from_py(Some(&x?), &format!("options[{i}]"))).collect()
        }
        other => Ok(vec![from_py(other, "options")?]),
    }
}

#[pymethods]
impl PyPinchVector {
    #[new]
    #[pyo3(signature = (num_envs, num_threads = 0, autoreset_mode = "next_step", max_episode_steps = None, config = None, sim_params = None, render_width = 256, render_height = 256, privileged = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        num_threads: usize,
        autoreset_mode: &str,
        max_episode_steps: Option<u64>,
        config: Option<&Bound<'_, PyAny>>,
        sim_params: Option<&Bound<'_, PyAny>>,
        render_width: usize,
        render_height: usize,
        privileged: bool,
    ) -> PyResult<Self> {
        guard(|| {
            let mode: AutoresetMode = autoreset_mode.parse().py()?;
            check_render_size(render_width, render_height).py()?;
            let task = task_of(config, sim_params)?.with_privileged(privileged);
            let limit = max_episode_steps.unwrap_or_else(|| task.spec().max_episode_steps());
            let venv = VecEnv::new(task, num_envs, num_threads, mode, limit).py()?;
            Ok(Self { venv, render_size: (render_width, render_height) })
        })
    }

    /// The task's spec (every env shares it).
    fn spec(&self) -> PyResult<PyPinchSpec> {
        Ok(PyPinchSpec { spec: self.venv.task(0).py()?.spec().clone() })
    }

    /// Whether each row is the observation followed by the privileged block.
    #[getter]
    fn privileged(&self) -> PyResult<bool> {
        Ok(self.venv.task(0).py()?.observes_privileged())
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

    /// Resets every env (in parallel) with `seeds[i]` and `options` (None, one mapping for
    /// all, or a list of N), writing the observations into `obs` (N × obs_len float32).
    #[pyo3(signature = (seeds, options, obs))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
        options: Option<&Bound<'py, PyAny>>,
        mut obs: PyReadwriteArray2<'py, f32>,
    ) -> PyResult<()> {
        guard(|| {
            let opts = options_of(options)?;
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
            let opt: PinchOptions = from_py(options, "options")?;
            let o = obs.as_slice_mut()?;
            let venv = &mut self.venv;
            py.detach(|| venv.reset_env(i, seed, &opt, o)).py()
        })
    }

    /// Steps all envs (or those where `active`, N bools, is true) with `actions` (N ×
    /// action_len, any real dtype), autoresetting as the mode says, writing the caller-owned
    /// buffers in place. Returns [(i, exception)] of envs that diverged.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (actions, obs, rewards, terminated, truncated, infos, stepped, reset, final_obs, active = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        mut obs: PyReadwriteArray2<'py, f32>,
        mut rewards: PyReadwriteArray1<'py, f64>,
        mut terminated: PyReadwriteArray1<'py, bool>,
        mut truncated: PyReadwriteArray1<'py, bool>,
        mut infos: PyReadwriteArray2<'py, f64>,
        mut stepped: PyReadwriteArray1<'py, bool>,
        mut reset: PyReadwriteArray1<'py, bool>,
        mut final_obs: PyReadwriteArray2<'py, f32>,
        active: Option<PyReadonlyArray1<'py, bool>>,
    ) -> PyResult<Vec<(usize, Py<PyAny>)>> {
        guard(|| {
            let (shape, a) = real_array(actions, "actions")?;
            check_rank("actions", &shape, &[self.venv.len(), self.venv.action_len()])?;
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
            let active = active.as_ref().map(|m| m.as_slice()).transpose()?;
            let venv = &mut self.venv;
            let errors = py.detach(|| venv.step_masked(&a, active, out)).py()?;
            Ok(errors.into_iter().map(|(i, e): (usize, CoreError)| (i, to_py(e).into_value(py).into_any())).collect())
        })
    }

    /// Every env and the settings as versioned bytes.
    fn snapshot_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.venv.to_snapshot_bytes().py()?))
    }

    /// A vector env from `snapshot_bytes()`; it continues bit-identically.
    #[staticmethod]
    #[pyo3(signature = (data, render_width = 256, render_height = 256))]
    fn from_snapshot_bytes(data: &[u8], render_width: usize, render_height: usize) -> PyResult<Self> {
        guard(|| Ok(Self { venv: VecEnv::from_snapshot_bytes(data).py()?, render_size: (render_width, render_height) }))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py>> {
        let py = slf.py();
        let (w, h) = slf.borrow().render_size;
        Ok((slf.get_type().getattr("from_snapshot_bytes")?, (slf.borrow().snapshot_bytes(py)?, w, h)))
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

    /// An RGB frame (height, width, 3) uint8 of env i (size: the render size, or the one given).
    #[pyo3(signature = (i, width = None, height = None))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        i: usize,
        width: Option<usize>,
        height: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        guard(|| {
            let (w, h) = (width.unwrap_or(self.render_size.0), height.unwrap_or(self.render_size.1));
            frame(py, self.venv.task(i).py()?, w, h)
        })
    }
}
