//! One 20 ms policy step (20 ticks at 1 kHz) of the rapier plant holding a pinch with contacts
//! active, and its parts. `cargo bench -p tendon-sim --bench sim`

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use tendon_core::{CartesianLaw, Law, Plant};
use tendon_fixtures::{PinchPhase, ScriptedPinch};
use tendon_sim::{PlantKind, Sim, SimParams};

fn held_pinch() -> (Sim, ScriptedPinch) {
    let mut sim = Sim::new(SimParams::default(), Law::Cartesian(CartesianLaw::Generic), PlantKind::Rapier).unwrap();
    let mut pinch = ScriptedPinch::new(&sim, 3.0);
    pinch.run(&mut sim, 75, 25).unwrap();
    assert_eq!(pinch.phase, PinchPhase::Hold);
    assert!(sim.readouts().in_contact);
    (sim, pinch)
}

fn bench(c: &mut Criterion) {
    let (mut sim, mut pinch) = held_pinch();
    let targets = pinch.update(&sim);
    c.bench_function("policy_step_20_ticks_held_pinch", |b| b.iter(|| sim.step(black_box(&targets)).unwrap()));
    let (sim, _) = held_pinch();
    c.bench_function("readouts", |b| b.iter(|| black_box(sim.readouts())));
    // Parts of one tick in the held pinch: controller + plant (physics, springs, sensing).
    let (sim, mut pinch) = held_pinch();
    let t = pinch.update(&sim);
    let mut controller = sim.controller().clone();
    let mut plant = sim.rapier().unwrap().clone();
    let mut tick = 0;
    c.bench_function("one_tick_held_pinch", |b| {
        b.iter(|| {
            tick += 1;
            let cmd = controller.compute(&plant.measure(), &t, 0.001).unwrap();
            plant.advance(black_box(&cmd.tau_m), 0.001, tick).unwrap()
        })
    });
    assert!(plant.contact().in_contact, "the bench must measure a tick with contacts");
    let (sim, mut pinch) = held_pinch();
    let t = pinch.update(&sim);
    let meas = sim.rapier().unwrap().measure();
    let mut controller = sim.controller().clone();
    c.bench_function("controller_1_tick", |b| {
        b.iter(|| controller.compute(black_box(&meas), black_box(&t), 0.001).unwrap())
    });
    let plant = sim.rapier().unwrap().clone();
    c.bench_function("plant_measure", |b| b.iter(|| black_box(plant.measure())));
}

criterion_group!(benches, bench);
criterion_main!(benches);
