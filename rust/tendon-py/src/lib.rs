//! `tendon_env._core`: the Python extension module. It only converts types and errors; all
//! behaviour lives in tendon-core, tendon-sim and tendon-task.
#![allow(missing_docs)] // pyo3 macro-generated items; the user docs are in `_core.pyi`.

mod control;
mod convert;
mod errors;
mod pinch;
mod research;
mod sim;
mod spec;
mod vector;

use pyo3::prelude::*;

/// mimalloc for every Rust allocation of the extension (Python's own stay with Python's
/// allocator). A physics tick allocates and frees ~36 small buffers (nalgebra temporaries in
/// rapier's multibody dynamics and in the controller); glibc malloc spent ~4 % of a step on them
/// (callgrind), mimalloc ~1 %, and its thread-local heaps keep the vector env's threads apart.
/// The allocator cannot change a result: trajectories are bit-identical.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The x86-64 level this extension was compiled for, as a marker in its bytes: the package reads
/// it from the file before loading it (python/tendon_env/_cpu.py), so that a build for a newer CPU
/// becomes an ImportError instead of SIGILL. `tendon_env._core.CPU_LEVEL` is the level.
const CPU_MARKER: &str = if cfg!(all(
    target_feature = "avx512f",
    target_feature = "avx512bw",
    target_feature = "avx512cd",
    target_feature = "avx512dq",
    target_feature = "avx512vl",
    target_feature = "avx2",
    target_feature = "fma",
    target_feature = "bmi2"
)) {
    "tendon-env-cpu-level=x86-64-v4;"
} else if cfg!(all(target_feature = "avx2", target_feature = "fma", target_feature = "bmi2")) {
    "tendon-env-cpu-level=x86-64-v3;"
} else {
    "tendon-env-cpu-level=x86-64;"
};

/// How many rapier worlds this process has built (a diagnostic: importing tendon_env builds none).
#[pyfunction]
fn scene_builds() -> u64 {
    tendon_sim::scene::builds()
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<sim::PySim>()?;
    m.add_class::<sim::PySnapshot>()?;
    m.add_class::<spec::PyPinchSpec>()?;
    m.add_class::<pinch::PyPinch>()?;
    m.add_class::<research::PyResearch>()?;
    m.add_class::<vector::PyPinchVector>()?;
    m.add_function(wrap_pyfunction!(sim::readout_layout, m)?)?;
    m.add_function(wrap_pyfunction!(sim::step_fields, m)?)?;
    m.add_function(wrap_pyfunction!(spec::pinch_tiers, m)?)?;
    m.add_function(wrap_pyfunction!(spec::pinch_tier_overrides, m)?)?;
    m.add_function(wrap_pyfunction!(spec::pinch_without_overrides, m)?)?;
    m.add("BODIES", tendon_sim::bodies::BODIES.to_vec())?;
    m.add("PINCH_GROUPS", tendon_task::tiers::GROUPS.to_vec())?;
    m.add_function(wrap_pyfunction!(scene_builds, m)?)?;
    for f in [
        wrap_pyfunction!(control::routing_matrix, m)?,
        wrap_pyfunction!(control::pretension, m)?,
        wrap_pyfunction!(control::forward_kinematics, m)?,
        wrap_pyfunction!(control::jacobian, m)?,
        wrap_pyfunction!(control::jacobian_pinv, m)?,
        wrap_pyfunction!(control::tendon_forces_9, m)?,
        wrap_pyfunction!(control::distribute, m)?,
        wrap_pyfunction!(control::joint_law, m)?,
        wrap_pyfunction!(control::position_17, m)?,
        wrap_pyfunction!(control::generic_21, m)?,
        wrap_pyfunction!(control::cartesian_law, m)?,
        wrap_pyfunction!(control::combined_force_28, m)?,
    ] {
        m.add_function(f)?;
    }
    m.add("JOINT_LAWS", tendon_core::JointLaw::NAMES.to_vec())?;
    m.add("CARTESIAN_LAWS", tendon_core::CartesianLaw::NAMES.to_vec())?;
    m.add("PLANTS", tendon_sim::PlantKind::NAMES.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    let level = CPU_MARKER.trim_start_matches("tendon-env-cpu-level=").trim_end_matches(';');
    m.add("CPU_LEVEL", level)?;
    Ok(())
}
