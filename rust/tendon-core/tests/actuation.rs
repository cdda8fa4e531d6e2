//! The actuation model: (33), the spring characteristic (6), the inner loop, the paper plant.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use nalgebra::DVector;
use proptest::prelude::*;
use tendon_core::experiments::{joint_step, paper_runner};
use tendon_core::{
    ActuationParams, JointLaw, JointTargets, Law, PaperPlantKind, Params, Plant, SpringModel, SpringParams, Targets,
};

proptest! {
    #[test]
    fn spring_inverse_and_stiffness(f in 0.0f64..150.0) {
        for model in [SpringModel::Linear, SpringModel::Progressive] {
            let s = SpringParams { model, ..Default::default() };
            let d = s.elongation(f);
            prop_assert!((s.force(d) - f).abs() < 1e-9 * (1.0 + f));
            let h = 1e-7;
            let k_fd = (s.force(d + h) - s.force((d - h).max(0.0))) / (d + h - (d - h).max(0.0));
            prop_assert!((k_fd - s.stiffness_at_force(f)).abs() < 1e-3 * k_fd);
        }
    }
}

#[test]
fn progressive_spring_stiffens_and_slack_tendons_carry_nothing() {
    let s = SpringParams { model: SpringModel::Progressive, ..Default::default() };
    assert!(s.stiffness_at_force(100.0) > 1.5 * s.stiffness_at_force(1.0));
    assert_eq!(s.force(-0.001), 0.0);
}

#[test]
fn motor_dynamics_33() {
    let a = ActuationParams::default();
    let tau_m = DVector::from_element(8, 0.5);
    let f_t = DVector::from_element(8, 20.0);
    let acc = a.motor_acceleration(&tau_m, &f_t);
    let expected = (0.5 - a.motor.pulley_radius_m * 20.0) / a.motor.inertia_kgm2;
    assert!(acc.iter().all(|v| (v - expected).abs() < 1e-9));
    // At rest with f_td = f_t the inner loop holds the motor: τ_m = R_m f_t.
    let hold = a.motor_torques(&f_t, &f_t, &DVector::zeros(8));
    assert!(a.motor_acceleration(&hold, &f_t).amax() < 1e-9);
}

#[test]
fn paper_plant_rests_at_pretension_and_tracks_forces() {
    let p = Params::default();
    let mut runner = paper_runner(&p, Law::Joint(JointLaw::Generic), PaperPlantKind::Free).unwrap();
    let q0 = runner.plant.measure().q;
    let recs = runner.run(&Targets::Joint(JointTargets::position(q0.clone())), 500).unwrap();
    let last = recs.last().unwrap();
    assert!((&last.measurement.q - &q0).amax() < 1e-12, "no motion without a command");
    assert!((&last.measurement.tendon_forces - runner.controller.tension().pretension()).amax() < 1e-9);
    // Clamped: every tendon force converges to its desired value.
    let recs = joint_step(&p, Law::Joint(JointLaw::Torque), PaperPlantKind::Clamped, 1, 0.05, 1.0).unwrap();
    let last = recs.last().unwrap();
    assert!((&last.measurement.tendon_forces - &last.command.f_td).amax() < 1e-3);
    for r in &recs {
        assert!(r.command.f_td.iter().all(|f| (12.0..=100.0).contains(f)));
        assert!(r.command.tau_m.amax() <= 3.0);
    }
}
