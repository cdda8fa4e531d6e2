//! `tendon_env._core.Research`: a research env (joint or Cartesian targets under any law) — its
//! spec from `tendon_task::research` and the simulation it steps, one call per step.

use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyType};
use tendon_core::CoreError;
use tendon_sim::render::check_render_size;
use tendon_sim::{PlantKind, Readouts, Sim, SimParams};
use tendon_task::layout::Float32Writer;
use tendon_task::{ActionScale, ResearchKind, ResearchSpec};

use crate::convert::{check_rank, from_py, layout_list, real_array};
use crate::errors::{guard, IntoPy};
use crate::sim::{parse_law, trace_dict, PySim};

/// (kind, action_scale, tau_range_nm, render_width, render_height), as given.
type Args = (String, String, f64, usize, usize);

/// What `__reduce__` gives pickle: `from_sim` and its arguments.
type Reduce<'py> = (Bound<'py, PyAny>, (Py<PySim>, Args));

/// A research env (see `tendon_env/_core.pyi`).
#[pyclass(name = "Research", module = "tendon_env._core")]
pub struct PyResearch {
    spec: ResearchSpec,
    sim: Py<PySim>,
    args: Args,
}

/// A law name that is not of the env's family is a bad `controller`.
fn law_of(kind: &str, law: &str) -> Result<tendon_core::Law, CoreError> {
    parse_law(kind, law).map_err(|e| tendon_core::check::invalid("controller", law, e.to_string()))
}

fn spec_of(args: &Args, params: &SimParams) -> Result<ResearchSpec, CoreError> {
    let (kind, scale, tau, w, h) = args;
    check_render_size(*w, *h)?;
    ResearchSpec::new(kind.parse::<ResearchKind>()?, scale.parse::<ActionScale>()?, *tau, params)
}

fn observation<'py>(py: Python<'py>, spec: &ResearchSpec, r: &Readouts) -> Bound<'py, PyArray1<f32>> {
    let mut obs = vec![0.0f32; spec.layout().len()];
    spec.observe(r, &mut Float32Writer::new(&mut obs));
    PyArray1::from_vec(py, obs)
}

/// q, tip position and measured tip force after a step or reset.
fn state_info<'py>(d: &Bound<'py, PyDict>, r: &Readouts) -> PyResult<()> {
    let py = d.py();
    d.set_item("q", PyArray1::from_slice(py, &r.q))?;
    d.set_item("tip_position", PyArray1::from_slice(py, &r.tip_position))?;
    d.set_item("tip_force", PyArray1::from_slice(py, &r.tip_force))
}

/// (observation, reward, info) of a step.
type StepResult<'py> = (Bound<'py, PyArray1<f32>>, f64, Bound<'py, PyDict>);

#[pymethods]
impl PyResearch {
    #[new]
    #[pyo3(signature = (kind, controller, plant, action_scale, tau_range_nm, sim_params = None, render_width = 256, render_height = 256))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        kind: String,
        controller: &str,
        plant: &str,
        action_scale: String,
        tau_range_nm: f64,
        sim_params: Option<&Bound<'_, PyAny>>,
        render_width: usize,
        render_height: usize,
    ) -> PyResult<Self> {
        guard(|| {
            let law = law_of(&kind, controller).py()?;
            let plant: PlantKind = plant.parse().py()?;
            let params: SimParams = from_py(sim_params, "sim_params")?;
            let args = (kind, action_scale, tau_range_nm, render_width, render_height);
            let spec = spec_of(&args, &params).py()?;
            let sim = Py::new(py, PySim { sim: Sim::new(params, law, plant).py()? })?;
            Ok(Self { spec, sim, args })
        })
    }

    /// The simulation it steps (`tendon_env._core.Sim`).
    #[getter]
    fn sim(&self, py: Python<'_>) -> Py<PySim> {
        self.sim.clone_ref(py)
    }

    /// The observation fields in order: name, start, stop, low, high, unit, doc.
    fn observation_fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        layout_list(py, self.spec.layout())
    }

    /// Lower bounds of the action space.
    #[getter]
    fn action_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.spec.action_bounds().0)
    }

    /// Upper bounds of the action space.
    #[getter]
    fn action_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.spec.action_bounds().1)
    }

    /// Resets to the nominal scene; returns (observation, info with q, tip_position, tip_force).
    fn reset<'py>(&mut self, py: Python<'py>) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        guard(|| {
            let mut cell = self.sim.bind(py).borrow_mut();
            let sim = &mut cell.sim;
            py.detach(|| sim.reset()).py()?;
            let r = sim.readouts();
            let info = PyDict::new(py);
            state_info(&info, &r)?;
            Ok((observation(py, &self.spec, &r), info))
        })
    }

    /// One policy step; the info holds every control tick of it and the state after it.
    fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<StepResult<'py>> {
        guard(|| {
            let (shape, a) = real_array(action, "action")?;
            check_rank("action", &shape, &[self.spec.action_len()])?;
            let mut cell = self.sim.bind(py).borrow_mut();
            let sim = &mut cell.sim;
            sim.set_recording(true);
            let spec = &self.spec;
            let step = py.detach(|| spec.step(sim, &a)).py()?;
            let r = sim.readouts();
            let m = r.tendon_forces.len();
            let info = trace_dict(py, &step.output, m, false)?.unwrap_or_else(|| PyDict::new(py));
            state_info(&info, &r)?;
            info.set_item("tension_saturated_ticks", step.output.tension_saturated_ticks)?;
            info.set_item("torque_scaled_ticks", step.output.torque_scaled_ticks)?;
            Ok((observation(py, spec, &r), step.reward, info))
        })
    }

    /// An RGB frame (height, width, 3) uint8 of the rapier scene at the render size.
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        guard(|| {
            let cell = self.sim.bind(py).borrow();
            let sim = &cell.sim;
            let img = py.detach(|| sim.render(self.args.3, self.args.4)).py()?;
            PyArray1::from_vec(py, img.rgb).reshape([img.height, img.width, 3])
        })
    }

    /// A research env stepping `sim` (pickle and copy use it; the sim continues bit-identically).
    #[classmethod]
    fn from_sim(_cls: &Bound<'_, PyType>, sim: Py<PySim>, args: Args, py: Python<'_>) -> PyResult<Self> {
        guard(|| {
            let spec = spec_of(&args, sim.bind(py).borrow().sim.params()).py()?;
            Ok(Self { spec, sim, args })
        })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduce<'py>> {
        let py = slf.py();
        let me = slf.borrow();
        Ok((slf.get_type().getattr("from_sim")?, (me.sim.clone_ref(py), me.args.clone())))
    }
}
