//! `tendon_env._core.PinchSpec` (the pinch task's spec, built without a world) and the tiers.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use tendon_task::{InfoRecord, PinchInfo, PinchSpec, MAX_ACTION_LEN, REWARD_TERMS};

use crate::convert::{check_rank, config_of, from_py, layout_list, real_array, to_py_value};
use crate::errors::{guard, IntoPy};

/// The pinch task's spec (see `tendon_env/_core.pyi`).
#[pyclass(name = "PinchSpec", module = "tendon_env._core", frozen)]
pub struct PyPinchSpec {
    pub spec: PinchSpec,
}

/// Number of rows of a batch of `len`-vectors, or None for one vector.
fn rows(shape: &[usize], len: usize, what: &str) -> PyResult<Option<usize>> {
    match shape {
        [_] => check_rank(what, shape, &[len]).map(|_| None),
        [n, _] => check_rank(what, shape, &[*n, len]).map(|_| Some(*n)),
        _ => check_rank(what, shape, &[len]).map(|_| None),
    }
}

#[pymethods]
impl PyPinchSpec {
    #[new]
    #[pyo3(signature = (config = None, sim_params = None))]
    fn new(config: Option<&Bound<'_, PyAny>>, sim_params: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        guard(|| {
            let (config, params) = config_of(config, sim_params)?;
            Ok(Self { spec: PinchSpec::new(config, &params).py()? })
        })
    }

    /// The full configuration (defaults filled in).
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_value(py, self.spec.config())
    }

    /// The observation fields in order: name, start, stop, low, high, unit, doc.
    fn observation_fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        layout_list(py, self.spec.layout())
    }

    /// The privileged block's fields in order (the true observation's, then the rest): name,
    /// start, stop, low, high, unit, doc.
    fn privileged_fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        layout_list(py, self.spec.privileged_layout())
    }

    /// Names and kinds (float, bool, int) of the per-step info entries.
    #[staticmethod]
    fn info_fields() -> Vec<(&'static str, &'static str)> {
        PinchInfo::fields()
    }

    /// The reward terms in the order they are summed: name, weight (its keyword argument),
    /// info (its key in the step info), doc.
    #[staticmethod]
    fn reward_terms(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
        let list = PyList::empty(py);
        for t in &REWARD_TERMS {
            let d = PyDict::new(py);
            d.set_item("name", t.name)?;
            d.set_item("weight", t.weight)?;
            d.set_item("info", t.info)?;
            d.set_item("doc", t.doc)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// Whether every episode's sensing is ideal (no noise, no observation latency): the
    /// observation is then the true one, bit for bit.
    #[getter]
    fn ideal_sensing(&self) -> bool {
        self.spec.config().sensing_is_ideal()
    }

    /// Length of an action: 6 (x_d, f_d), or 7 with a stiffness range (then kcp).
    #[getter]
    fn action_len(&self) -> usize {
        self.spec.action_len()
    }

    /// The range of the Cartesian stiffness kcp (eq. 27) that the seventh action component sets,
    /// log-uniformly [N/m]; None: no such component.
    #[getter]
    fn stiffness_range_n_per_m(&self) -> Option<[f64; 2]> {
        self.spec.config().stiffness_range_n_per_m
    }

    /// The Cartesian stiffness kcp of eq. (27) when no action sets it: the sim parameters'
    /// `core.cartesian.kcp_n_per_m` [N/m].
    #[getter]
    fn nominal_stiffness_n_per_m(&self) -> f64 {
        self.spec.nominal_stiffness_n_per_m()
    }

    /// Lower bounds of the action.
    #[getter]
    fn action_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.spec.action_bounds().0)
    }

    /// Upper bounds of the action.
    #[getter]
    fn action_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.spec.action_bounds().1)
    }

    /// Policy period [s].
    #[getter]
    fn dt_s(&self) -> f64 {
        self.spec.dt_s()
    }

    /// Control ticks per policy step.
    #[getter]
    fn ticks_per_step(&self) -> usize {
        self.spec.ticks_per_step()
    }

    /// Episode length [policy steps].
    #[getter]
    fn max_episode_steps(&self) -> u64 {
        self.spec.max_episode_steps()
    }

    /// Number of tendons m.
    #[getter]
    fn tendons(&self) -> usize {
        self.spec.tendons()
    }

    /// The thumb pad's nominal top centre in the palm frame [m] (the origin of `object_rel_pad`).
    #[getter]
    fn thumb_pad_top_m(&self) -> [f64; 3] {
        self.spec.pad_top_m()
    }

    /// Radius of the fingertip pad, a sphere centred on the endpoint x [m].
    #[getter]
    fn tip_pad_radius_m(&self) -> f64 {
        self.spec.tip_radius_m()
    }

    /// The targets x_d [m], ẋ_d [m/s], f_d [N] (9 values) of an action, or (n, 9) of n actions
    /// (each of `action_len` components).
    fn targets_of<'py>(&self, py: Python<'py>, actions: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let (n, rows_) = self.actions(actions)?;
            let mut out: Vec<f64> = Vec::with_capacity(rows_.len() * 9);
            for a in &rows_ {
                let t = self.spec.targets_of(&std::array::from_fn(|k| a[k]));
                out.extend(t.x_d.iter().chain(t.xdot_d.iter()).chain(t.f_d.iter()));
            }
            let arr = PyArray1::from_vec(py, out);
            Ok(match n {
                Some(n) => arr.reshape([n, 9])?.into_any(),
                None => arr.into_any(),
            })
        })
    }

    /// The Cartesian stiffness kcp of eq. (27) [N/m] that an action sets (a float), or n actions
    /// ((n,)): the seventh component's, or the nominal one without a stiffness range.
    fn stiffness_of<'py>(&self, py: Python<'py>, actions: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let (n, rows_) = self.actions(actions)?;
            let k: Vec<f64> = rows_
                .iter()
                .map(|a| self.spec.stiffness_of(a).unwrap_or(self.spec.nominal_stiffness_n_per_m()))
                .collect();
            Ok(match n {
                Some(_) => PyArray1::from_vec(py, k).into_any(),
                None => k[0].into_pyobject(py)?.into_any(),
            })
        })
    }

    /// The actions whose targets are `x_d` [m] and `f_d` [N] (each (3,) or (n, 3)), clipped
    /// into the action bounds; with a stiffness range, their seventh component sets
    /// `stiffness_n_per_m` [N/m] (None: the nominal stiffness).
    #[pyo3(signature = (x_d, f_d, stiffness_n_per_m=None))]
    fn action_of<'py>(
        &self,
        py: Python<'py>,
        x_d: &Bound<'py, PyAny>,
        f_d: &Bound<'py, PyAny>,
        stiffness_n_per_m: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let (sx, x) = real_array(x_d, "x_d")?;
            let (sf, f) = real_array(f_d, "f_d")?;
            let n = rows(&sx, 3, "x_d")?;
            check_rank("f_d", &sf, &sx)?;
            tendon_core::error::check_finite("x_d", &x).py()?;
            tendon_core::error::check_finite("f_d", &f).py()?;
            if let Some(k) = stiffness_n_per_m {
                if !(k.is_finite() && k > 0.0) {
                    return Err(PyValueError::new_err(format!("stiffness_n_per_m must be finite and > 0, got {k}")));
                }
            }
            let len = self.spec.action_len();
            let mut out: Vec<f64> = Vec::with_capacity(x.len() / 3 * len);
            for (x, f) in x.chunks(3).zip(f.chunks(3)) {
                let a = self.spec.action_of([x[0], x[1], x[2]], [f[0], f[1], f[2]], stiffness_n_per_m);
                out.extend(&a[..len]);
            }
            let arr = PyArray1::from_vec(py, out);
            Ok(match n {
                Some(n) => arr.reshape([n, len])?.into_any(),
                None => arr.into_any(),
            })
        })
    }
}

impl PyPinchSpec {
    /// Actions of `action_len` components, (len,) or (n, len), each checked finite, as rows
    /// padded to the longest action; and n (None for a single action).
    fn actions(&self, actions: &Bound<'_, PyAny>) -> PyResult<(Option<usize>, Vec<[f64; MAX_ACTION_LEN]>)> {
        let len = self.spec.action_len();
        let (shape, v) = real_array(actions, "actions")?;
        let n = rows(&shape, len, "actions")?;
        tendon_core::error::check_finite("actions", &v).py()?;
        let padded = v.chunks(len).map(|a| std::array::from_fn(|k| a.get(k).copied().unwrap_or(0.0))).collect();
        Ok((n, padded))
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
        let params: tendon_sim::SimParams = from_py(sim_params, "sim_params")?;
        let object = &params.scene.object;
        // The values as `config()` gives them (tuples for fixed-size arrays), for the keys that differ.
        let full = to_py_value(py, &tendon_task::tiers::tier(name, object).py()?)?;
        let d = PyDict::new(py);
        for (k, _) in tendon_task::tiers::differences(name, object).py()? {
            d.set_item(&k, full.get_item(&k)?)?;
        }
        Ok(d)
    })
}

/// The keyword arguments that turn `hard` into `hard` without condition group `group` (one of
/// `PINCH_GROUPS`: its fields back at their defaults); `tier="hard"` plus these.
#[pyfunction]
pub fn pinch_without_overrides<'py>(py: Python<'py>, group: &str) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let full = to_py_value(py, &tendon_task::tiers::hard_without(Some(group)).py()?)?;
        let d = PyDict::new(py);
        for (k, _) in tendon_task::tiers::without_overrides(group).py()? {
            d.set_item(&k, full.get_item(&k)?)?;
        }
        Ok(d)
    })
}
