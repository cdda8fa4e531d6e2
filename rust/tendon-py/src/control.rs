//! `tendon_env._core` control functions: the routing, kinematics and laws of tendon-core on
//! numpy arrays (every function takes an optional `params_json` with non-default parameters).

use nalgebra::{DVector, Vector3};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use tendon_core::laws::cartesian::{cartesian_command, combined_force, CartesianOutput, CartesianTerms};
use tendon_core::laws::joint::joint_command;
use tendon_core::{error::check_input, CartesianLaw, CoreError, JointLaw, Kinematics, Params, Routing, TensionManager};

use crate::errors::IntoPy;

struct Ctx {
    params: Params,
    routing: Routing,
    kin: Kinematics,
    tension: TensionManager,
}

fn ctx(params_json: &str) -> PyResult<Ctx> {
    let params: Params = serde_json::from_str(params_json)
        .map_err(|e| CoreError::ConfigParse { message: format!("params: {e}") })
        .py()?;
    params.validate().py()?;
    let routing = params.routing().py()?;
    Ok(Ctx {
        kin: Kinematics::new(params.geometry),
        tension: TensionManager::new(&routing, params.tension),
        routing,
        params,
    })
}

fn vec(name: &'static str, a: &PyReadonlyArray1<'_, f64>, n: usize) -> PyResult<DVector<f64>> {
    let s = a.as_slice()?;
    check_input(name, n, s).py()?;
    Ok(DVector::from_column_slice(s))
}

fn vec3(name: &'static str, a: &PyReadonlyArray1<'_, f64>) -> PyResult<Vector3<f64>> {
    let v = vec(name, a, 3)?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

fn out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

fn mat<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    f: impl Fn(usize, usize) -> f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let data: Vec<f64> = (0..rows).flat_map(|i| (0..cols).map(move |j| (i, j))).map(|(i, j)| f(i, j)).collect();
    PyArray1::from_vec(py, data).reshape([rows, cols])
}

/// R (m×n) [m].
#[pyfunction]
#[pyo3(signature = (params_json = "{}"))]
pub fn routing_matrix<'py>(py: Python<'py>, params_json: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let c = ctx(params_json)?;
    let r = c.routing.matrix();
    mat(py, r.nrows(), r.ncols(), |i, j| r[(i, j)])
}

/// The pretension f_t0 = f₀p of (10)–(11) [N].
#[pyfunction]
#[pyo3(signature = (params_json = "{}"))]
pub fn pretension<'py>(py: Python<'py>, params_json: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
    Ok(out(py, ctx(params_json)?.tension.pretension().as_slice()))
}

/// x(q) [m].
#[pyfunction]
#[pyo3(signature = (q, params_json = "{}"))]
pub fn forward_kinematics<'py>(
    py: Python<'py>,
    q: PyReadonlyArray1<'py, f64>,
    params_json: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let c = ctx(params_json)?;
    Ok(out(py, c.kin.forward(&vec("q", &q, 4)?).py()?.as_slice()))
}

/// J(q) (3×4) [m/rad], eq. (7).
#[pyfunction]
#[pyo3(signature = (q, params_json = "{}"))]
pub fn jacobian<'py>(
    py: Python<'py>,
    q: PyReadonlyArray1<'py, f64>,
    params_json: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let c = ctx(params_json)?;
    let j = c.kin.jacobian(&vec("q", &q, 4)?).py()?;
    mat(py, 3, 4, |i, k| j[(i, k)])
}

/// J⁺(q) (4×3), eq. (46) (damped only near singularities).
#[pyfunction]
#[pyo3(signature = (q, params_json = "{}"))]
pub fn jacobian_pinv<'py>(
    py: Python<'py>,
    q: PyReadonlyArray1<'py, f64>,
    params_json: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let c = ctx(params_json)?;
    let j = c.kin.jacobian(&vec("q", &q, 4)?).py()?;
    let jp = c.kin.jacobian_pinv(&j).py()?;
    mat(py, 4, 3, |i, k| jp[(i, k)])
}

/// Eq. (9) without range management: f_td = R⁺ᵀτ_c + f_t0 [N].
#[pyfunction]
#[pyo3(signature = (tau_c, params_json = "{}"))]
pub fn tendon_forces_9<'py>(
    py: Python<'py>,
    tau_c: PyReadonlyArray1<'py, f64>,
    params_json: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let c = ctx(params_json)?;
    let f = c.routing.pinv_t() * vec("tau_c", &tau_c, 4)? + c.tension.pretension();
    Ok(out(py, f.as_slice()))
}

/// Eq. (9) with tension management: (f_td, saturated).
#[pyfunction]
#[pyo3(signature = (tau_c, params_json = "{}"))]
pub fn distribute<'py>(
    py: Python<'py>,
    tau_c: PyReadonlyArray1<'py, f64>,
    params_json: &str,
) -> PyResult<(Bound<'py, PyArray1<f64>>, bool)> {
    let c = ctx(params_json)?;
    let r = c.tension.distribute(&vec("tau_c", &tau_c, 4)?).py()?;
    Ok((out(py, r.forces.as_slice()), r.saturated))
}

/// τ_c of a joint law ("torque", "position", "generic", "position_contact") [N·m].
#[pyfunction]
#[pyo3(signature = (law, tau_d, tau_dq, tau, params_json = "{}"))]
pub fn joint_law<'py>(
    py: Python<'py>,
    law: &str,
    tau_d: PyReadonlyArray1<'py, f64>,
    tau_dq: PyReadonlyArray1<'py, f64>,
    tau: PyReadonlyArray1<'py, f64>,
    params_json: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let c = ctx(params_json)?;
    let law: JointLaw = law.parse().py()?;
    let tc = joint_command(
        law,
        &c.routing,
        c.params.joint.alpha_per_m2,
        &vec("tau_d", &tau_d, 4)?,
        &vec("tau_dq", &tau_dq, 4)?,
        &vec("tau", &tau, 4)?,
    );
    Ok(out(py, tc.as_slice()))
}

/// Eq. (17) in its own form: f_td = αR(τ_d + τ_dq) + f_t0 [N].
#[pyfunction]
#[pyo3(signature = (tau_d, tau_dq, params_json = "{}"))]
pub fn position_17<'py>(
    py: Python<'py>,
    tau_d: PyReadonlyArray1<'py, f64>,
    tau_dq: PyReadonlyArray1<'py, f64>,
    params_json: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let c = ctx(params_json)?;
    let sum = vec("tau_d", &tau_d, 4)? + vec("tau_dq", &tau_dq, 4)?;
    let f = tendon_core::laws::joint::position_tendon_forces(&c.routing, c.params.joint.alpha_per_m2, &sum)
        + c.tension.pretension();
    Ok(out(py, f.as_slice()))
}

/// Eq. (21): f_td = R⁺ᵀτ_d + αRτ_dq + f_t0 [N].
#[pyfunction]
#[pyo3(signature = (tau_d, tau_dq, params_json = "{}"))]
pub fn generic_21<'py>(
    py: Python<'py>,
    tau_d: PyReadonlyArray1<'py, f64>,
    tau_dq: PyReadonlyArray1<'py, f64>,
    params_json: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let c = ctx(params_json)?;
    let tc = joint_command(
        JointLaw::Generic,
        &c.routing,
        c.params.joint.alpha_per_m2,
        &vec("tau_d", &tau_d, 4)?,
        &vec("tau_dq", &tau_dq, 4)?,
        &DVector::zeros(4),
    );
    Ok(out(py, (c.routing.pinv_t() * tc + c.tension.pretension()).as_slice()))
}

/// The output of a Cartesian law at posture q: τ_c [N·m] (9 applies), or for
/// `generic_tendon` the tendon forces of (24) with f_t0 added [N].
#[pyfunction]
#[pyo3(signature = (law, q, f_d, f_dx, f = None, tau = None, q_d = None, params_json = "{}"))]
#[allow(clippy::too_many_arguments)]
pub fn cartesian_law<'py>(
    py: Python<'py>,
    law: &str,
    q: PyReadonlyArray1<'py, f64>,
    f_d: PyReadonlyArray1<'py, f64>,
    f_dx: PyReadonlyArray1<'py, f64>,
    f: Option<PyReadonlyArray1<'py, f64>>,
    tau: Option<PyReadonlyArray1<'py, f64>>,
    q_d: Option<PyReadonlyArray1<'py, f64>>,
    params_json: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let c = ctx(params_json)?;
    let law: CartesianLaw = law.parse().py()?;
    let q = vec("q", &q, 4)?;
    let j = c.kin.jacobian(&q).py()?;
    let jp = c.kin.jacobian_pinv(&j).py()?;
    let (f_d, f_dx) = (vec3("f_d", &f_d)?, vec3("f_dx", &f_dx)?);
    let f = match &f {
        Some(a) => vec3("f", a)?,
        None => Vector3::zeros(),
    };
    let tau = match &tau {
        Some(a) => vec("tau", a, 4)?,
        None => DVector::zeros(4),
    };
    let q_d = match &q_d {
        Some(a) => vec("q_d", a, 4)?,
        None => DVector::from_column_slice(&c.params.cartesian.nullspace_posture_rad),
    };
    let terms = CartesianTerms { j: &j, j_pinv: &jp, f_d: &f_d, f_dx: &f_dx, f: &f, tau: &tau, q: &q, q_d: &q_d };
    match cartesian_command(law, &c.routing, &c.params.cartesian, &terms) {
        Some(CartesianOutput::Torque(t)) => Ok(out(py, t.as_slice())),
        Some(CartesianOutput::TendonForces(g)) => Ok(out(py, (g + c.tension.pretension()).as_slice())),
        None => Err(CoreError::NonFinite { quantity: "force_map_pinv", index: 0, value: f64::NAN }).py(),
    }
}

/// Eq. (28): f_c = f_d + α_cJ⁺ᵀRᵀRJ⁺f_dx [N].
#[pyfunction]
#[pyo3(signature = (q, f_d, f_dx, params_json = "{}"))]
pub fn combined_force_28<'py>(
    py: Python<'py>,
    q: PyReadonlyArray1<'py, f64>,
    f_d: PyReadonlyArray1<'py, f64>,
    f_dx: PyReadonlyArray1<'py, f64>,
    params_json: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let c = ctx(params_json)?;
    let j = c.kin.jacobian(&vec("q", &q, 4)?).py()?;
    let jp = c.kin.jacobian_pinv(&j).py()?;
    Ok(out(
        py,
        combined_force(&c.routing, c.params.cartesian.alpha_c, &jp, &vec3("f_d", &f_d)?, &vec3("f_dx", &f_dx)?)
            .as_slice(),
    ))
}
