//! The step experiments of Sect. V (Figs. 5–9) on the paper plant, shared by the
//! `paper_figures` example and the tests.

use nalgebra::{DVector, Vector3};

use crate::controller::{CartesianTargets, Controller, JointTargets, Law, Targets};
use crate::error::Result;
use crate::params::Params;
use crate::plant::{PaperPlant, PaperPlantKind};
use crate::runner::{Runner, TickRecord};

/// Control tick of the experiments [s] (1 kHz).
pub const TICK_S: f64 = 0.001;

/// Initial posture of the experiments [rad]: a flexed, well-conditioned finger.
/// Equal to the default null-space posture of (32), so that law starts at rest too.
pub const START_POSTURE_RAD: [f64; 4] = [0.0, 0.5, 0.7, 0.5];

/// A runner on the paper plant at rest with pretension, at [`START_POSTURE_RAD`].
pub fn paper_runner(params: &Params, law: Law, kind: PaperPlantKind) -> Result<Runner<PaperPlant>> {
    let controller = Controller::new(params, law)?;
    let routing = controller.routing().clone();
    let f_t0 = controller.tension().pretension();
    let q0 = DVector::from_column_slice(&START_POSTURE_RAD);
    let plant = PaperPlant::new(kind, routing, *controller.kinematics(), params.actuation, q0, f_t0)?;
    Ok(Runner::new(controller, plant, TICK_S))
}

/// Fig. 5 / Fig. 6: a step of joint `joint` (0-based). In free space the step is Δq_d [rad]
/// from the start posture; clamped, it is a torque step Δτ_d [N·m] with q_d = q.
pub fn joint_step(
    params: &Params,
    law: Law,
    kind: PaperPlantKind,
    joint: usize,
    step: f64,
    seconds: f64,
) -> Result<Vec<TickRecord>> {
    let mut runner = paper_runner(params, law, kind)?;
    let q0 = DVector::from_column_slice(&START_POSTURE_RAD);
    let mut targets = JointTargets::position(q0);
    match kind {
        PaperPlantKind::Free => targets.q_d[joint] += step,
        PaperPlantKind::Clamped => targets.tau_d[joint] += step,
    }
    runner.run(&Targets::Joint(targets), (seconds / TICK_S).round() as usize)
}

/// Fig. 7 / Fig. 8 / Fig. 9: a step of Cartesian component `axis` (0 = x, 1 = y, 2 = z). In
/// free space a position step Δx_d [m] from the start endpoint; clamped, a force step Δf_d [N]
/// with x_d = x.
pub fn cartesian_step(
    params: &Params,
    law: Law,
    kind: PaperPlantKind,
    axis: usize,
    step: f64,
    seconds: f64,
) -> Result<Vec<TickRecord>> {
    let mut runner = paper_runner(params, law, kind)?;
    let x0 = runner.controller.kinematics().forward(&DVector::from_column_slice(&START_POSTURE_RAD))?;
    let mut t = CartesianTargets { x_d: x0, xdot_d: Vector3::zeros(), f_d: Vector3::zeros() };
    match kind {
        PaperPlantKind::Free => t.x_d[axis] += step,
        PaperPlantKind::Clamped => t.f_d[axis] += step,
    }
    runner.run(&Targets::Cartesian(t), (seconds / TICK_S).round() as usize)
}

/// Largest |value − value at t = 0| of component `k` over a trajectory, for joint angles.
pub fn max_joint_excursion(records: &[TickRecord], k: usize) -> f64 {
    let q0 = records.first().map_or(0.0, |r| r.measurement.q[k]);
    records.iter().map(|r| (r.measurement.q[k] - q0).abs()).fold(0.0, f64::max)
}

/// Largest |x_k − x_k(0)| of the endpoint over a trajectory.
pub fn max_tip_excursion(records: &[TickRecord], k: usize) -> f64 {
    let x0 = records.first().map_or(0.0, |r| r.command.tip_position[k]);
    records.iter().map(|r| (r.command.tip_position[k] - x0).abs()).fold(0.0, f64::max)
}

/// Joint null-space drift of a trajectory (Fig. 9): ‖(I − J⁺J)(q − q₀)‖ [rad] at its end,
/// the part of the joint motion that does not move the endpoint, with J at the final q.
pub fn nullspace_drift(params: &Params, records: &[TickRecord]) -> Result<f64> {
    let kin = crate::kinematics::Kinematics::new(params.geometry);
    let (Some(first), Some(last)) = (records.first(), records.last()) else { return Ok(0.0) };
    let q = &last.measurement.q;
    let j = kin.jacobian(q)?;
    let jp = kin.jacobian_pinv(&j)?;
    let dq = q - &first.measurement.q;
    Ok((&dq - &jp * (&j * &dq)).norm())
}
