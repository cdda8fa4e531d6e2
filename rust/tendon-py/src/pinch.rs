//! `tendon_env._core.Pinch`: one pinch env. One call per step; the simulation runs with the GIL
//! released.

use numpy::{PyArray1, PyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use tendon_sim::flat::write_readouts;
use tendon_sim::render::check_render_size;
use tendon_task::layout::Float32Writer;
use tendon_task::{Episodic, Pinch, PinchOptions, Task};

use crate::convert::{check_rank, frame, from_py, info_dict, real_array, reset_info, task_of, to_py_value, Reduced};
use crate::errors::{guard, to_py, IntoPy};
use crate::spec::PyPinchSpec;

/// The observation of `task` as a fresh float32 array.
fn observation<'py>(py: Python<'py>, task: &Pinch) -> Bound<'py, PyArray1<f32>> {
    let mut obs = vec![0.0f32; task.layout().len()];
    task.observe(&mut Float32Writer::new(&mut obs));
    PyArray1::from_vec(py, obs)
}

/// One pinch env (see `tendon_env/_core.pyi`).
#[pyclass(name = "Pinch", module = "tendon_env._core")]
pub struct PyPinch {
    env: Episodic<Pinch>,
    render_size: (usize, usize),
}

/// A step's result: (observation, reward, terminated, truncated, info).
type StepResult<'py> = (Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>);

#[pymethods]
impl PyPinch {
    #[new]
    #[pyo3(signature = (config = None, sim_params = None, render_width = 256, render_height = 256, privileged = false))]
    fn new(
        config: Option<&Bound<'_, PyAny>>,
        sim_params: Option<&Bound<'_, PyAny>>,
        render_width: usize,
        render_height: usize,
        privileged: bool,
    ) -> PyResult<Self> {
        guard(|| {
            check_render_size(render_width, render_height).py()?;
            let task = task_of(config, sim_params)?.with_privileged(privileged);
            Ok(Self { env: Episodic::new(task), render_size: (render_width, render_height) })
        })
    }

    /// Whether each observation is followed by the privileged block.
    #[getter]
    fn privileged(&self) -> bool {
        self.env.task.observes_privileged()
    }

    /// The task's spec.
    fn spec(&self) -> PyPinchSpec {
        PyPinchSpec { spec: self.env.task.spec().clone() }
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
            let options: PinchOptions = from_py(options, "options")?;
            let env = &mut self.env;
            py.detach(|| env.reset(seed, &options)).py()?;
            Ok((observation(py, &self.env.task), reset_info(py, &self.env.task)?))
        })
    }

    /// One step: (observation, reward, terminated, truncated, info). Raises SimulationError if
    /// the simulation diverged (reset to continue).
    fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<StepResult<'py>> {
        guard(|| {
            if !self.env.is_seeded() {
                return Err(pyo3::exceptions::PyRuntimeError::new_err("call reset() before step()"));
            }
            let (shape, a) = real_array(action, "action")?;
            let task = &mut self.env.task;
            check_rank("action", &shape, &[task.action_len()])?;
            task.check_action(&a).py()?;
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

    /// The scene's bodies: name, shape and sizes [m], colour.
    fn bodies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::sim::bodies_list(py, self.env.task.sim())
    }

    /// (poses (n, 7): position [m], quaternion (w, x, y, z); enabled (n,)) of the bodies.
    fn body_poses<'py>(&self, py: Python<'py>) -> PyResult<crate::sim::BodyPoses<'py>> {
        crate::sim::body_pose_arrays(py, self.env.task.sim())
    }

    /// The current episode as a dict.
    fn episode<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_value(py, self.env.task.episode())
    }

    /// The whole state (simulation, rules, seed stream) as versioned bytes.
    fn snapshot_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.env.to_snapshot_bytes().py()?))
    }

    /// An env from `snapshot_bytes()`; it continues bit-identically.
    #[staticmethod]
    #[pyo3(signature = (data, render_width = 256, render_height = 256))]
    fn from_snapshot_bytes(data: &[u8], render_width: usize, render_height: usize) -> PyResult<Self> {
        guard(|| {
            Ok(Self { env: Episodic::from_snapshot_bytes(data).py()?, render_size: (render_width, render_height) })
        })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py>> {
        let py = slf.py();
        let (w, h) = slf.borrow().render_size;
        Ok((slf.get_type().getattr("from_snapshot_bytes")?, (slf.borrow().snapshot_bytes(py)?, w, h)))
    }

    /// An RGB frame (render_height, render_width, 3) uint8 of the scene.
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        guard(|| frame(py, &self.env.task, self.render_size.0, self.render_size.1))
    }
}
