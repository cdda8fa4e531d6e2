//! Determinism, snapshot/restore, seeded randomisation, divergence, and every law on every plant.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use nalgebra::{DVector, Vector3};
use tendon_core::{CartesianLaw, CartesianTargets, CoreError, JointLaw, JointTargets, Law, Targets};
use tendon_fixtures::limits;
use tendon_fixtures::ScriptedPinch;
use tendon_sim::{EpisodeScene, ObjectShape, PlantKind, Readouts, Sim, SimParams};

/// A scene away from the nominal one in every field an episode varies.
fn scene(size_m: f64, shape: ObjectShape) -> EpisodeScene {
    let mut e = EpisodeScene::nominal(&SimParams::default());
    e.object.shape = shape;
    e.object.size_m = size_m;
    e.object.mass_kg = 0.02;
    e.object.friction = 0.7;
    e.object.offset_m = [0.002, -0.001];
    e.tendon_stiffness_scale = 1.1;
    e.pretension_n = 27.0;
    e.routing_radii_scale = 1.02;
    e
}

/// 150 policy steps of a scripted pinch (support withdrawn at step 40), readouts after each.
fn rollout(sim: &mut Sim) -> Vec<Readouts> {
    let mut pinch = ScriptedPinch::new(sim, 3.0);
    (0..150)
        .map(|s| {
            if s == 40 {
                sim.set_support(false);
            }
            let t = pinch.update(sim);
            sim.step(&t).unwrap();
            sim.readouts()
        })
        .collect()
}

#[test]
fn same_scene_same_trajectory_bit_for_bit() {
    let make = || Sim::new(SimParams::default(), Law::Cartesian(CartesianLaw::Generic), PlantKind::Rapier).unwrap();
    let (mut a, mut b) = (make(), make());
    a.reset_with(scene(0.012, ObjectShape::Box)).unwrap();
    b.reset_with(scene(0.012, ObjectShape::Box)).unwrap();
    let (ra, rb) = (rollout(&mut a), rollout(&mut b));
    assert_eq!(ra, rb, "readouts differ");
    let mut c = make();
    c.reset_with(scene(0.011, ObjectShape::Cylinder)).unwrap();
    assert_ne!(rollout(&mut c)[0], ra[0], "another scene steps otherwise");
}

#[test]
fn snapshot_restore_continues_bit_identically() {
    let mut sim = Sim::new(SimParams::default(), Law::Cartesian(CartesianLaw::Generic), PlantKind::Rapier).unwrap();
    let mut pinch = ScriptedPinch::new(&sim, 3.0);
    pinch.run(&mut sim, 60, 30).unwrap(); // in contact, support withdrawn
    let snap = sim.snapshot();
    let saved_pinch = pinch.clone();
    let first: Vec<Readouts> = (0..50)
        .map(|_| {
            let t = pinch.update(&sim);
            sim.step(&t).unwrap();
            sim.readouts()
        })
        .collect();
    sim.restore(&snap);
    let mut pinch = saved_pinch;
    let second: Vec<Readouts> = (0..50)
        .map(|_| {
            let t = pinch.update(&sim);
            sim.step(&t).unwrap();
            sim.readouts()
        })
        .collect();
    assert!(first[0].in_contact);
    assert_eq!(first, second);
}

#[test]
fn reset_with_applies_the_scene_and_rejects_an_invalid_one() {
    let mut sim = Sim::new(SimParams::default(), Law::Cartesian(CartesianLaw::Generic), PlantKind::Rapier).unwrap();
    for (size, shape) in [(0.009, ObjectShape::Box), (0.014, ObjectShape::Cylinder), (0.011, ObjectShape::Sphere)] {
        let e = scene(size, shape);
        sim.reset_with(e).unwrap();
        assert_eq!(sim.scene(), &e);
        // Applied: the tendons start at the scene's pretension, the object at its place.
        let ro = sim.readouts();
        assert!(ro.tendon_forces.iter().all(|f| (f - e.pretension_n).abs() < 1e-9));
        let top = sim.params().scene.thumb_pad_top_m;
        assert!((ro.object_position[0] - top[0] - e.object.offset_m[0]).abs() < 1e-12);
        assert_eq!(sim.params().scene.object, e.object);
    }
    let mut bad = scene(0.012, ObjectShape::Box);
    bad.object.mass_kg = -0.01;
    let err = sim.reset_with(bad).err().unwrap();
    assert!(matches!(&err, CoreError::InvalidParameter { field, .. } if field == "scene.object.mass_kg"), "{err}");
}

#[test]
fn a_diverging_simulation_is_a_typed_error_not_nan() {
    // Springs 10⁵ times too stiff for a 1 ms step: the explicit tendon–link coupling explodes.
    let mut p = SimParams::default();
    p.core.actuation.spring.stiffness_n_per_m = 2e9;
    p.scene.link_masses_kg = [0.0005, 0.001, 0.001, 0.001];
    let mut sim = Sim::new(p, Law::Joint(JointLaw::Torque), PlantKind::Rapier).unwrap();
    let mut t = JointTargets::position(DVector::from_column_slice(&[0.0, 0.6, 0.8, 0.6]));
    t.tau_d[2] = 0.05;
    let before = sim.readouts();
    let mut poses_before = Vec::new();
    sim.write_body_poses(&mut poses_before);
    let mut err = None;
    for _ in 0..50 {
        match sim.step(&Targets::Joint(t.clone())) {
            Ok(_) => assert!(sim.readouts().q.iter().all(|v| v.is_finite())),
            Err(e) => {
                err = Some(e);
                break;
            }
        }
    }
    let err = err.expect("the unstable parameter set must diverge");
    println!("divergence reported as: {err}");
    let CoreError::Diverged { tick, value, .. } = &err else { panic!("{err:?}") };
    assert!(*tick < 1000 && (!value.is_finite() || value.abs() > 0.0));
    let r = sim.readouts();
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    assert!(
        finite(&r.q) && finite(&r.tendon_forces) && finite(&r.tip_force) && finite(&r.object_position),
        "readouts stay finite"
    );
    assert_eq!(r, before, "readouts show the last valid state (the failing step was the first)");
    let mut poses = Vec::new();
    sim.write_body_poses(&mut poses);
    assert_eq!(poses, poses_before, "so do the body poses");
    // Further steps are refused until reset; reset recovers.
    assert_eq!(sim.step(&Targets::Joint(t.clone())).unwrap_err(), err);
    sim.reset().unwrap();
    assert_eq!(sim.readouts().q, before.q);
}

#[test]
fn every_law_runs_on_every_plant() {
    for plant in [PlantKind::Rapier, PlantKind::PaperFree, PlantKind::PaperClamped] {
        for law in JointLaw::ALL {
            let mut sim = limits::sim(SimParams::default(), Law::Joint(*law), plant);
            let mut t = JointTargets::position(DVector::from_column_slice(&sim.params().scene.start_posture_rad));
            t.q_d[2] += 0.05;
            t.tau_d[2] = if plant == PlantKind::PaperClamped { 0.01 } else { 0.0 };
            let q_before = sim.readouts().q;
            limits::run(&mut sim, &Targets::Joint(t), 10);
            let moved = (sim.readouts().q[2] - q_before[2]).abs();
            assert!(
                if plant == PlantKind::PaperClamped { moved == 0.0 } else { moved > 0.01 },
                "{law} on {}: moved {moved}",
                plant.as_str()
            );
        }
        for law in CartesianLaw::ALL {
            let mut sim = limits::sim(SimParams::default(), Law::Cartesian(*law), plant);
            let x0 = Vector3::from(sim.readouts().tip_position);
            let t = CartesianTargets {
                x_d: x0 + Vector3::new(0.0, 0.0, 0.002),
                xdot_d: Vector3::zeros(),
                f_d: Vector3::zeros(),
            };
            limits::run(&mut sim, &Targets::Cartesian(t), 10);
            let r = sim.readouts();
            assert!(r.tip_position.iter().all(|v| v.is_finite()), "{law} on {}", plant.as_str());
        }
    }
    assert!("mujoco".parse::<PlantKind>().is_err());
}
