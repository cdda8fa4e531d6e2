//! The body poses readouts: what a viewer outside the renderer draws agrees with the physics
//! readouts, per step and per control tick.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use tendon_core::{CartesianLaw, JointLaw, Law};
use tendon_fixtures::ScriptedPinch;
use tendon_sim::bodies::{BodyShape, BODIES, POSE_LEN};
use tendon_sim::{PlantKind, Sim, SimParams};

fn pose(sim: &Sim, name: &str) -> ([f64; 3], [f64; 4], bool) {
    let mut out = Vec::new();
    let enabled = sim.write_body_poses(&mut out);
    let i = BODIES.iter().position(|b| *b == name).unwrap();
    let r = &out[i * POSE_LEN..(i + 1) * POSE_LEN];
    ([r[0], r[1], r[2]], [r[3], r[4], r[5], r[6]], enabled[i])
}

fn cartesian() -> Sim {
    Sim::new(SimParams::default(), Law::Cartesian(CartesianLaw::Generic), PlantKind::Rapier).unwrap()
}

#[test]
fn poses_agree_with_the_readouts_through_a_scripted_pinch() {
    let mut sim = cartesian();
    let mut pinch = ScriptedPinch::new(&sim, 3.0);
    let start = pose(&sim, "distal_link").0;
    for s in 0..120 {
        if s == 40 {
            sim.set_support(false);
        }
        let t = pinch.update(&sim);
        sim.step(&t).unwrap();
        let r = sim.readouts();
        let (tip, _, _) = pose(&sim, "fingertip_pad");
        assert_eq!(tip, r.tip_position, "the pad's pose is the fingertip readout (step {s})");
        let (p, q, _) = pose(&sim, "object");
        assert_eq!((p, q), (r.object_position, r.object_orientation), "step {s}");
        assert_eq!(pose(&sim, "support").2, r.support_enabled, "a withdrawn support is not enabled");
    }
    assert_ne!(pose(&sim, "distal_link").0, start, "the finger moved");
    // Fixed bodies stay where they were built.
    assert_eq!(
        pose(&sim, "palm"),
        pose(&Sim::new(SimParams::default(), Law::Joint(JointLaw::Generic), PlantKind::Rapier).unwrap(), "palm")
    );
}

#[test]
fn tick_trace_rows_are_the_poses_each_tick_starts_from() {
    let mut sim = cartesian();
    let t = ScriptedPinch::new(&sim, 3.0).update(&sim);
    let mut first = Vec::new();
    sim.write_body_poses(&mut first);
    sim.set_recording(true);
    let out = sim.step(&t).unwrap();
    let trace = out.trace.unwrap();
    let row = BODIES.len() * POSE_LEN;
    assert_eq!(trace.body_poses.len(), out.ticks * row);
    assert_eq!(&trace.body_poses[..row], &first[..], "row 0 is the state before the step");
    // Row k's fingertip pad is the tick trace's tip position of row k.
    for k in 0..out.ticks {
        let pad = &trace.body_poses[k * row + 5 * POSE_LEN..k * row + 5 * POSE_LEN + 3];
        assert_eq!(pad, &trace.tip_position[3 * k..3 * k + 3], "tick {k}");
    }
}

#[test]
fn the_bodies_describe_the_episode_and_the_paper_plants_have_none() {
    let sim = Sim::new(SimParams::default(), Law::Joint(JointLaw::Generic), PlantKind::Rapier).unwrap();
    let b = sim.bodies();
    assert_eq!(b.iter().map(|b| b.name).collect::<Vec<_>>(), BODIES);
    let o = SimParams::default().scene.object;
    let expect_object = match o.shape {
        tendon_sim::ObjectShape::Box => BodyShape::Cuboid { half_extents_m: [o.size_m; 3] },
        tendon_sim::ObjectShape::Sphere => BodyShape::Ball { radius_m: o.size_m },
        _ => b[7].shape,
    };
    assert_eq!(b[7].shape, expect_object);
    for plant in [PlantKind::PaperFree, PlantKind::PaperClamped] {
        let mut sim = Sim::new(SimParams::default(), Law::Joint(JointLaw::Generic), plant).unwrap();
        assert!(sim.bodies().is_empty());
        let mut out = Vec::new();
        assert!(sim.write_body_poses(&mut out).is_empty() && out.is_empty());
        sim.set_recording(true);
        let t = tendon_core::Targets::Joint(tendon_core::JointTargets::position(nalgebra::DVector::zeros(4)));
        let _ = sim.step(&t).map(|o| assert!(o.trace.unwrap().body_poses.is_empty()));
    }
}
