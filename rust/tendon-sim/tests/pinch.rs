//! Pinch grasps on the rapier plant: hold, force tracking, force-step decoupling, and the
//! static check τ = Jᵀf against Rᵀf_t (a regression test of rapier's impulse reporting,
//! which changed between releases: the crate pins rapier3d-f64 =0.36.1).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use nalgebra::Vector3;
use tendon_core::{CartesianLaw, CartesianTargets, Law, Targets};
use tendon_fixtures::limits;
use tendon_fixtures::{PinchPhase, ScriptedPinch};
use tendon_sim::sensing::joint_torques_of_tip_force;
use tendon_sim::{PlantKind, SimParams};

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[test]
fn pinch_holds_the_object_and_tracks_the_force() {
    let mut sim = limits::sim(SimParams::default(), Law::Cartesian(CartesianLaw::Generic), PlantKind::Rapier);
    let m = sim.controller().routing().tendons();
    let mut pinch = ScriptedPinch::new(&sim, 3.0);
    // Close and press for 1 s on the support, then withdraw it.
    for _ in 0..50 {
        let t = pinch.update(&sim);
        limits::check_limits(&sim.step(&t).unwrap(), m);
    }
    assert_eq!(pinch.phase, PinchPhase::Hold);
    sim.set_support(false);
    assert!(!sim.readouts().support_enabled);
    let held_at = sim.readouts().object_position;
    // 10 s of holding (500 policy steps at 50 Hz).
    let mut forces = Vec::new();
    for _ in 0..500 {
        let t = pinch.update(&sim);
        limits::check_limits(&sim.step(&t).unwrap(), m);
        forces.push(sim.readouts().tip_force);
    }
    let r = sim.readouts();
    let slip = dist(r.object_position, held_at);
    let settled: Vec<f64> = forces[forces.len() - 100..].iter().map(|f| -f[2]).collect();
    let mean = settled.iter().sum::<f64>() / settled.len() as f64;
    let worst = settled.iter().map(|f| (f - 3.0).abs()).fold(0.0, f64::max);
    println!("pinch 3 N, 10 s without support: slip {:.3} mm, normal force over the last 2 s mean {mean:.3} N, worst error {:.1} %", slip * 1e3, 100.0 * worst / 3.0);
    assert!(slip < 0.002, "slip {slip}");
    assert!(worst < 0.3, "normal force off by {worst} N");

    // A 1 N step of f_d along the normal.
    let before = r.tip_force;
    pinch.grip_force_n = 4.0;
    pinch.targets.f_d = Vector3::new(0.0, 0.0, -4.0);
    for _ in 0..100 {
        let t = pinch.update(&sim);
        limits::check_limits(&sim.step(&t).unwrap(), m);
    }
    let after = sim.readouts().tip_force;
    let d = [after[0] - before[0], after[1] - before[1], after[2] - before[2]];
    let off = d[0].hypot(d[1]) / d[2].abs();
    println!("f_d step 3 → 4 N: Δf = ({:.3}, {:.3}, {:.3}) N, off-axis / on-axis {:.3}", d[0], d[1], d[2], off);
    assert!((d[2] + 1.0).abs() < 0.1, "normal change {}", d[2]);
    assert!(off < 0.1);
    assert!(dist(sim.readouts().object_position, held_at) < 0.002);
}

#[test]
fn static_contact_satisfies_tau_equals_jt_f() {
    // Gravity off, object moved away, thumb pad raised to where the object's top was: the
    // fingertip presses the fixed pad at rest.
    let mut p = SimParams::default();
    p.scene.gravity_m_per_s2 = [0.0; 3];
    p.scene.object.offset_m = [0.0, 0.06];
    p.scene.thumb_pad_top_m[2] += 2.0 * p.scene.object.size_m;
    let mut sim = limits::sim(p.clone(), Law::Cartesian(CartesianLaw::Generic), PlantKind::Rapier);
    let x0 = Vector3::from(sim.readouts().tip_position);
    let pad_z = p.scene.thumb_pad_top_m[2] + p.scene.tip_pad_radius_m;
    // Lower x_d by 0.5 mm per policy step; on contact hold x_d there and press with f_d
    // (x_d inside the surface would leave f_dx ≠ 0, whose null-space torque under (31) makes
    // the finger roll on the pad: the drift of Fig. 9, in contact).
    let mut x_d = x0;
    let mut f_d = Vector3::zeros();
    for _ in 0..150 {
        let r = sim.readouts();
        if f_d.z == 0.0 && r.in_contact && r.tip_force[2] < -0.3 {
            x_d = Vector3::from(r.tip_position);
            f_d = Vector3::new(0.3, 0.2, -2.0);
        } else if f_d.z == 0.0 {
            x_d.z = (x_d.z - 0.0005).max(pad_z - 0.002);
        }
        let t = Targets::Cartesian(CartesianTargets { x_d, xdot_d: Vector3::zeros(), f_d });
        limits::run(&mut sim, &t, 1);
    }
    assert!(f_d.z < 0.0, "never touched the pad");
    let r = sim.readouts();
    assert!(r.in_contact);
    assert!(r.qdot.iter().all(|v| v.abs() < 1e-3), "at rest: {:?}", r.qdot);
    let plant = sim.rapier().unwrap();
    let f = Vector3::from(r.tip_force);
    let jt_f = joint_torques_of_tip_force(plant.world(), plant.handles(), &Vector3::from(r.tip_contact_point), &f);
    let tau = r.joint_torques; // Rᵀf_t
    let err =
        (0..4).map(|k| (jt_f[k] - tau[k]).powi(2)).sum::<f64>().sqrt() / tau.iter().map(|v| v * v).sum::<f64>().sqrt();
    println!(
        "static check: f = {:.4?} N, Jᵀf = {:.5?}, Rᵀf_t = {:.5?}, relative error {:.2e}",
        r.tip_force, jt_f, tau, err
    );
    assert!(f.norm() > 1.0);
    assert!(err < 0.05, "relative error {err}");
}
