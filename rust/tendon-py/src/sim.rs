//! `tendon_env._core.Sim`: a simulation, stepped with one call per policy step.

use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use tendon_core::{CartesianLaw, CoreError, JointLaw, Law, Targets};
use tendon_sim::bodies::{BODIES, POSE_LEN};
use tendon_sim::flat::{readout_fields, step_summary, write_readouts, STEP_FIELDS};
use tendon_sim::{EpisodeScene, PlantKind, Sim, SimParams, Snapshot, StepOutput};
use tendon_task::ResearchKind;

use crate::errors::{guard, IntoPy};

fn json_err(what: &str, e: serde_json::Error) -> CoreError {
    CoreError::ConfigParse { message: format!("{what}: {e}") }
}

/// Parses a law name of either family: joint laws for `kind = "joint"`, Cartesian otherwise.
pub fn parse_law(kind: &str, name: &str) -> Result<Law, CoreError> {
    match kind.parse::<ResearchKind>()? {
        ResearchKind::Joint => name.parse::<JointLaw>().map(Law::Joint),
        ResearchKind::Cartesian => name.parse::<CartesianLaw>().map(Law::Cartesian),
    }
}

/// A simulated finger with its controller (see `tendon_env/_core.pyi`).
#[pyclass(name = "Sim", module = "tendon_env._core")]
pub struct PySim {
    pub(crate) sim: Sim,
}

#[pyclass(name = "Snapshot", module = "tendon_env._core")]
/// A saved simulation state.
pub struct PySnapshot(Snapshot);

/// The bodies of `sim` (`tendon_sim::bodies::BODIES` order) as a list of dicts: name, shape and
/// its sizes [m], colour (none on the paper plants).
pub fn bodies_list<'py>(py: Python<'py>, sim: &Sim) -> PyResult<Bound<'py, PyAny>> {
    crate::convert::to_py_value(py, &sim.bodies())
}

/// The body poses of `sim`: (poses (n, 7): position [m] then unit quaternion (w, x, y, z), palm
/// frame; enabled (n,) bool), n = 0 on the paper plants.
pub fn body_pose_arrays<'py>(py: Python<'py>, sim: &Sim) -> PyResult<BodyPoses<'py>> {
    let mut flat = Vec::with_capacity(POSE_LEN * BODIES.len());
    let enabled = sim.write_body_poses(&mut flat);
    let n = enabled.len();
    Ok((PyArray1::from_vec(py, flat).reshape([n, POSE_LEN])?, PyArray1::from_vec(py, enabled)))
}

/// What `body_poses()` returns: poses (n, 7) and enabled flags (n,).
pub type BodyPoses<'py> = (Bound<'py, numpy::PyArray2<f64>>, Bound<'py, PyArray1<bool>>);

/// (readouts, summary, trace) of one step.
type StepResult<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Option<Bound<'py, PyDict>>);

/// The tick trace of a step as arrays (None when not recording); `full = false` keeps the five
/// documented in the research envs' info (q, τ, tendon forces, tip position and force).
pub fn trace_dict<'py>(
    py: Python<'py>,
    out: &StepOutput,
    m: usize,
    full: bool,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(t) = &out.trace else { return Ok(None) };
    let d = PyDict::new(py);
    let n = out.ticks;
    let put = |name: &str, data: &[f64], cols: usize| -> PyResult<()> {
        d.set_item(name, PyArray1::from_slice(py, data).reshape([n, cols])?)
    };
    put("tick_q", &t.q, 4)?;
    put("tick_tau", &t.tau, 4)?;
    put("tick_tendon_forces", &t.tendon_forces, m)?;
    put("tick_tip_position", &t.tip_position, 3)?;
    put("tick_tip_force", &t.tip_force, 3)?;
    // T × bodies × 7 (no bodies on the paper plants).
    let bodies = if n == 0 { 0 } else { t.body_poses.len() / (n * POSE_LEN) };
    d.set_item("tick_body_poses", PyArray1::from_slice(py, &t.body_poses).reshape([n, bodies, POSE_LEN])?)?;
    if !full {
        return Ok(Some(d));
    }
    put("tick_motor_torques", &t.motor_torques, m)?;
    d.set_item("tick_tendon_range", PyArray1::from_slice(py, &t.tendon_range))?;
    d.set_item("tick_torque_scaled", PyArray1::from_slice(py, &t.torque_scaled))?;
    Ok(Some(d))
}

#[pymethods]
impl PySim {
    /// Sim(params_json, law_kind, law, plant)
    #[new]
    #[pyo3(signature = (params_json = "{}", law_kind = "cartesian", law = "generic", plant = "rapier"))]
    fn new(params_json: &str, law_kind: &str, law: &str, plant: &str) -> PyResult<Self> {
        guard(|| {
            let params: SimParams = serde_json::from_str(params_json).map_err(|e| json_err("params", e)).py()?;
            let law = parse_law(law_kind, law).py()?;
            let plant: PlantKind = plant.parse().py()?;
            Ok(Self { sim: Sim::new(params, law, plant).py()? })
        })
    }

    /// Number of tendons m.
    #[getter]
    fn tendons(&self) -> usize {
        self.sim.controller().routing().tendons()
    }

    /// Control ticks per `step`.
    #[getter]
    fn ticks_per_step(&self) -> usize {
        self.sim.params().timing.ticks_per_step
    }

    /// Control tick [s].
    #[getter]
    fn control_dt_s(&self) -> f64 {
        self.sim.params().timing.control_dt_s
    }

    /// The current episode's parameters as JSON.
    fn params_json(&self) -> PyResult<String> {
        serde_json::to_string(self.sim.params()).map_err(|e| json_err("params", e)).py()
    }

    /// The current scene as JSON.
    fn scene_json(&self) -> PyResult<String> {
        serde_json::to_string(self.sim.scene()).map_err(|e| json_err("scene", e)).py()
    }

    /// Resets to the nominal scene.
    fn reset(&mut self, py: Python<'_>) -> PyResult<()> {
        guard(|| py.detach(|| self.sim.reset()).py())
    }

    /// Resets to an explicit scene (JSON of `EpisodeScene`).
    fn reset_with(&mut self, py: Python<'_>, scene_json: &str) -> PyResult<()> {
        guard(|| {
            let e: EpisodeScene = serde_json::from_str(scene_json).map_err(|e| json_err("scene", e)).py()?;
            py.detach(|| self.sim.reset_with(e)).py()
        })
    }

    /// Withdraws (False) or restores (True) the support.
    fn set_support(&mut self, enabled: bool) {
        self.sim.set_support(enabled);
    }

    /// One policy step with `targets` held (Cartesian: x_d, ẋ_d, f_d — 9 values; joint: q_d,
    /// q̇_d, τ_d — 12 values). Returns (readouts, summary, trace-or-None).
    #[pyo3(signature = (targets, record = false))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        targets: PyReadonlyArray1<'py, f64>,
        record: bool,
    ) -> PyResult<StepResult<'py>> {
        guard(|| {
            let t = Targets::from_flat(self.sim.law(), targets.as_slice()?).py()?;
            self.sim.set_recording(record);
            let sim = &mut self.sim;
            let (out, flat) = py.detach(|| {
                let out = sim.step(&t);
                let mut flat = Vec::with_capacity(64);
                write_readouts(&sim.readouts(), &mut flat);
                (out, flat)
            });
            let out = out.py()?;
            let m = self.sim.controller().routing().tendons();
            Ok((
                PyArray1::from_vec(py, flat),
                PyArray1::from_slice(py, &step_summary(&out)),
                trace_dict(py, &out, m, true)?,
            ))
        })
    }

    /// The current readouts as a flat array (layout: `readout_layout(tendons)`).
    fn readouts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut flat = Vec::with_capacity(64);
        write_readouts(&self.sim.readouts(), &mut flat);
        PyArray1::from_vec(py, flat)
    }

    /// The scene's bodies: name, shape and sizes [m], colour (none on the paper plants).
    fn bodies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        bodies_list(py, &self.sim)
    }

    /// (poses (n, 7): position [m], quaternion (w, x, y, z); enabled (n,)) of the bodies.
    fn body_poses<'py>(&self, py: Python<'py>) -> PyResult<BodyPoses<'py>> {
        body_pose_arrays(py, &self.sim)
    }

    /// An RGB frame (height, width, 3) uint8 of the rapier scene.
    fn render<'py>(&self, py: Python<'py>, width: usize, height: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        guard(|| {
            let img = py.detach(|| self.sim.render(width, height)).py()?;
            PyArray1::from_vec(py, img.rgb).reshape([img.height, img.width, 3])
        })
    }

    /// Saves the whole state.
    fn snapshot(&self) -> PySnapshot {
        PySnapshot(self.sim.snapshot())
    }

    /// Restores a saved state (continues bit-identically).
    fn restore(&mut self, snapshot: &PySnapshot) {
        self.sim.restore(&snapshot.0);
    }

    /// The whole state as versioned bytes (pickle and copy use them).
    fn snapshot_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.sim.to_snapshot_bytes().py()?))
    }

    /// A sim from `snapshot_bytes()`; it continues bit-identically.
    #[staticmethod]
    fn from_snapshot_bytes(data: &[u8]) -> PyResult<Self> {
        guard(|| Ok(Self { sim: Sim::from_snapshot_bytes(data).py()? }))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let py = slf.py();
        Ok((slf.get_type().getattr("from_snapshot_bytes")?, (slf.borrow().snapshot_bytes(py)?,)))
    }
}

/// Name → (start, stop) of each field of the flat readouts for m tendons.
#[pyfunction]
pub fn readout_layout(py: Python<'_>, tendons: usize) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let mut start = 0;
    for (name, n) in readout_fields(tendons) {
        d.set_item(name, (start, start + n))?;
        start += n;
    }
    Ok(d)
}

/// Names of the step summary entries.
#[pyfunction]
pub fn step_fields() -> Vec<&'static str> {
    STEP_FIELDS.to_vec()
}
