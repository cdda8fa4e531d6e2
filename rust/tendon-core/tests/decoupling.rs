//! The paper's decoupling results on the paper plant (Sect. V): Appendix C, (15), (18), (19),
//! (29) and Fig. 9. Figures are printed (`cargo test -- --nocapture`) for the closing note.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use nalgebra::DVector;
use tendon_core::experiments::{
    cartesian_step, joint_step, max_joint_excursion, max_tip_excursion, nullspace_drift, TICK_S,
};
use tendon_core::{CartesianLaw, JointLaw, Law, PaperPlantKind, Params, TickRecord};

const PIP: usize = 2; // joint 3 of the paper
const EARLY_TICK: usize = 5; // 5 ms after the step: "initial" acceleration

fn free_joint_step(law: JointLaw, seconds: f64) -> Vec<TickRecord> {
    joint_step(&Params::default(), Law::Joint(law), PaperPlantKind::Free, PIP, 0.05, seconds).unwrap()
}

/// Mean acceleration over the first ticks: q̇ after EARLY_TICK ticks / elapsed time.
fn initial_acceleration(recs: &[TickRecord]) -> DVector<f64> {
    &recs[EARLY_TICK].measurement.qdot / (EARLY_TICK as f64 * TICK_S)
}

#[test]
fn appendix_c_torque_law_couples_by_column_3_of_rtr_inverse() {
    let recs = free_joint_step(JointLaw::Torque, 0.05);
    let acc = initial_acceleration(&recs);
    let routing = Params::default().routing().unwrap();
    let col = routing.rtr_inv().column(PIP).into_owned();
    for k in [0usize, 3] {
        let expected = col[k] / col[PIP];
        let got = acc[k] / acc[PIP];
        println!(
            "torque: joint {} / joint 3 initial acceleration = {got:.5} (column 3 of (RᵀR)⁻¹: {expected:.5})",
            k + 1
        );
        assert!((got - expected).abs() <= 0.01 * expected.abs(), "joint {}: {got} vs {expected}", k + 1);
        assert!(expected.abs() > 0.05, "the coupling is real, not a rounding effect");
    }
    // Joint 2 is not coupled to joint 3 by (RᵀR)⁻¹ for (3).
    assert!(col[1].abs() < 1e-9 * col[PIP].abs());
}

#[test]
fn position_and_generic_laws_do_not_couple_joints_18() {
    for law in [JointLaw::Position, JointLaw::Generic] {
        let recs = free_joint_step(law, 0.6);
        let moved = max_joint_excursion(&recs, PIP);
        assert!(moved > 0.045, "{law}: joint 3 reached {moved}");
        for k in [0usize, 1, 3] {
            let other = max_joint_excursion(&recs, k);
            println!("{law}: joint {} moved {:.3e} of joint 3's {moved:.4} rad", k + 1, other / moved);
            assert!(other < 0.01 * moved, "{law}: joint {} moved {other}", k + 1);
        }
    }
}

#[test]
fn torque_law_reaches_tau_d_in_contact_15_and_position_law_does_not_19() {
    let p = Params::default();
    let routing = p.routing().unwrap();
    let tau_d = 0.02;
    let settled = |law| {
        let recs = joint_step(&p, Law::Joint(law), PaperPlantKind::Clamped, PIP, tau_d, 1.5).unwrap();
        let last = recs.last().unwrap();
        let tau = routing.transpose() * &last.measurement.tendon_forces;
        (tau, last.command.tension_saturated)
    };
    let mut target = DVector::zeros(4);
    target[PIP] = tau_d;
    for law in [JointLaw::Torque, JointLaw::Generic] {
        let (tau, sat) = settled(law);
        assert!(!sat);
        println!("{law}: reached τ = {:.5?}", tau.as_slice());
        assert!((&tau - &target).amax() < 1e-3 * tau_d, "{law}: {tau}");
    }
    let (tau, sat) = settled(JointLaw::Position);
    assert!(!sat);
    let expected = routing.rtr() * &target * p.joint.alpha_per_m2; // (19)
    println!("position: reached τ = {:.5?}, αRᵀRτ_d = {:.5?}", tau.as_slice(), expected.as_slice());
    assert!((&tau - &expected).amax() < 1e-3 * expected.amax());
    assert!((&tau - &target).amax() > 0.5 * tau_d, "not τ_d");
}

#[test]
fn cartesian_generic_decouples_endpoint_acceleration_29() {
    let p = Params::default();
    let mut ratios = Vec::new();
    for law in [CartesianLaw::Generic, CartesianLaw::Transpose] {
        let mut worst: f64 = 0.0;
        for axis in 0..3 {
            let recs = cartesian_step(&p, Law::Cartesian(law), PaperPlantKind::Free, axis, 0.002, 0.02).unwrap();
            let v = recs[EARLY_TICK].command.tip_velocity; // ∝ initial acceleration
            let off = (0..3).filter(|&k| k != axis).map(|k| v[k].abs()).fold(0.0, f64::max);
            let ratio = off / v[axis].abs();
            println!("{law}: step along axis {axis}: off-axis / on-axis initial acceleration = {ratio:.4e}");
            worst = worst.max(ratio);
        }
        ratios.push(worst);
    }
    assert!(ratios[0] < 0.01, "generic: {}", ratios[0]);
    assert!(ratios[1] > 0.2, "transpose: {}", ratios[1]);
}

#[test]
fn cartesian_equivalent_laws_give_identical_responses() {
    // (30) is derived from (24) with (28): both paths must agree; so must (31) with respect to f_dx.
    let p = Params::default();
    let run = |law| cartesian_step(&p, Law::Cartesian(law), PaperPlantKind::Free, 2, 0.003, 0.3).unwrap();
    let (a, b, c) = (run(CartesianLaw::GenericTendon), run(CartesianLaw::Generic30), run(CartesianLaw::Generic));
    for ((ra, rb), rc) in a.iter().zip(&b).zip(&c) {
        assert!((&ra.command.f_td - &rb.command.f_td).amax() < 1e-9);
        assert!((&ra.command.f_td - &rc.command.f_td).amax() < 1e-9);
    }
}

#[test]
fn generic_nullspace_suppresses_the_drift_of_fig_9() {
    let p = Params::default();
    let drift = |law| {
        let recs = cartesian_step(&p, Law::Cartesian(law), PaperPlantKind::Free, 2, 0.005, 3.0).unwrap();
        let on_axis = max_tip_excursion(&recs, 2);
        assert!(on_axis > 0.004, "{law} moved the endpoint {on_axis}");
        nullspace_drift(&p, &recs).unwrap()
    };
    let (generic, nullspace, transpose) =
        (drift(CartesianLaw::Generic), drift(CartesianLaw::GenericNullspace), drift(CartesianLaw::Transpose));
    println!("null-space drift after 3 s: generic {generic:.3e} rad, generic_nullspace {nullspace:.3e} rad, transpose {transpose:.3e} rad");
    assert!(nullspace < 0.1 * generic);
    assert!(generic < 0.1 * transpose);
}
