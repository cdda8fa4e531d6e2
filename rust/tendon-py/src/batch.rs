//! `tendon_env._core.Batch`: N independent simulations stepped in one call on a rayon pool,
//! GIL released, reading and writing caller-owned numpy buffers.

use numpy::{PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadwriteArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use tendon_core::{CoreError, Law, Targets};
use tendon_sim::batch::{Batch, SUMMARY_LEN};
use tendon_sim::{EpisodeConfig, PlantKind, RandomizationParams, SimParams};

use crate::errors::{guard, to_py, IntoPy};
use crate::sim::{parse_law, targets_of};

/// N simulations of one configuration (see `tendon_env/_core.pyi`).
#[pyclass(name = "Batch", module = "tendon_env._core")]
pub struct PyBatch {
    batch: Batch,
    law: Law,
}

fn json<T: serde::de::DeserializeOwned>(what: &str, s: &str) -> Result<T, CoreError> {
    serde_json::from_str(s).map_err(|e| CoreError::ConfigParse { message: format!("{what}: {e}") })
}

#[pymethods]
impl PyBatch {
    #[new]
    #[pyo3(signature = (num_envs, num_threads = 0, params_json = "{}", randomization_json = "{}", law_kind = "cartesian", law = "generic", plant = "rapier"))]
    fn new(num_envs: usize, num_threads: usize, params_json: &str, randomization_json: &str, law_kind: &str, law: &str, plant: &str) -> PyResult<Self> {
        guard(|| {
            let params: SimParams = json("params", params_json).py()?;
            let rand: RandomizationParams = json("randomization", randomization_json).py()?;
            let law = parse_law(law_kind, law).py()?;
            let plant: PlantKind = plant.parse().py()?;
            Ok(Self { batch: Batch::new(params, rand, law, plant, num_envs, num_threads).py()?, law })
        })
    }

    /// Number of envs.
    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.len()
    }

    /// Threads of the pool.
    #[getter]
    fn num_threads(&self) -> usize {
        self.batch.threads()
    }

    /// Tendons per finger.
    #[getter]
    fn tendons(&self) -> usize {
        self.batch.tendons()
    }

    /// Length of one env's flat readouts.
    #[getter]
    fn readout_len(&self) -> usize {
        self.batch.readout_len()
    }

    /// Resets env `i` to an episode (JSON of `EpisodeConfig`).
    fn reset_with(&mut self, py: Python<'_>, i: usize, episode_json: &str) -> PyResult<()> {
        guard(|| {
            let e: EpisodeConfig = json("episode", episode_json).py()?;
            py.detach(|| self.batch.reset_with(i, e)).py()
        })
    }

    /// Withdraws (False) or restores (True) env i's support.
    fn set_support(&mut self, i: usize, enabled: bool) -> PyResult<()> {
        let n = self.batch.len();
        let sim = self.batch.sim_mut(i).ok_or(CoreError::DimensionMismatch { quantity: "env index", expected: n, got: i }).py()?;
        sim.set_support(enabled);
        Ok(())
    }

    /// Steps the envs with `active[i]`, targets row i; fills rows of `readouts` (N × L) and
    /// `summaries` (N × 5) in place. Returns [(i, exception)] for envs whose step failed.
    fn step<'py>(&mut self, py: Python<'py>, targets: PyReadonlyArray2<'py, f64>, active: PyReadonlyArray1<'py, bool>, mut readouts: PyReadwriteArray2<'py, f64>, mut summaries: PyReadwriteArray2<'py, f64>) -> PyResult<Vec<(usize, Py<PyAny>)>> {
        guard(|| {
            let n = self.batch.len();
            let shape = targets.shape();
            let width = shape[1];
            tendon_core::error::check_len("targets rows", n, shape[0]).py()?;
            let flat = targets.as_slice()?;
            let t: Vec<Targets> = (0..n).map(|i| targets_of(self.law, &flat[i * width..(i + 1) * width])).collect::<Result<_, _>>().py()?;
            let active = active.as_slice()?.to_vec();
            tendon_core::error::check_len("summary columns", SUMMARY_LEN, summaries.shape()[1]).py()?;
            let ro = readouts.as_slice_mut()?;
            let su = summaries.as_slice_mut()?;
            let batch = &mut self.batch;
            let errors = py.detach(|| batch.step(&t, &active, ro, su)).py()?;
            Ok(errors.into_iter().enumerate().filter_map(|(i, e)| e.map(|e| (i, to_py(e).into_value(py).into_any()))).collect())
        })
    }

    /// Fills `readouts` (N × L) with every env's current readouts.
    fn readouts_into(&self, mut readouts: PyReadwriteArray2<'_, f64>) -> PyResult<()> {
        self.batch.readouts_into(readouts.as_slice_mut()?).py()
    }

    /// An RGB frame (height, width, 3) of env i.
    fn render<'py>(&self, py: Python<'py>, i: usize, width: usize, height: usize) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
        guard(|| {
            let n = self.batch.len();
            let sim = self.batch.sim(i).ok_or(CoreError::DimensionMismatch { quantity: "env index", expected: n, got: i }).py()?;
            let img = py.detach(|| sim.render(width, height)).py()?;
            numpy::PyArray1::from_vec(py, img.rgb).reshape([img.height, img.width, 3])
        })
    }
}
