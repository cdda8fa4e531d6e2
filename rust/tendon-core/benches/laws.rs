//! Cost of one control tick (law + J, J⁺ + tension management + inner loop).
//! `cargo bench -p tendon-core --bench laws`

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DVector, Vector3};
use tendon_core::{
    CartesianLaw, CartesianTargets, Controller, JointLaw, JointTargets, Law, Measurement, Params, Targets, TensionMode,
};

fn measurement() -> Measurement {
    Measurement {
        q: DVector::from_vec(vec![0.02, 0.5, 0.7, 0.5]),
        qdot: DVector::from_vec(vec![0.01, -0.2, 0.1, 0.3]),
        tendon_forces: DVector::from_vec(vec![25.0, 30.0, 22.0, 27.0, 40.0, 18.0, 33.0, 21.0]),
        motor_velocity: DVector::from_element(8, 0.1),
        tip_force: Vector3::new(0.0, 0.0, 1.0),
    }
}

fn bench(c: &mut Criterion) {
    let m = measurement();
    let cart = Targets::Cartesian(CartesianTargets {
        x_d: Vector3::new(0.075, 0.002, -0.07),
        xdot_d: Vector3::zeros(),
        f_d: Vector3::new(0.0, 0.0, -3.0),
    });
    let joint = Targets::Joint(JointTargets::position(DVector::from_vec(vec![0.0, 0.6, 0.7, 0.5])));
    let mut p = Params::default();
    let mut generic = Controller::new(&p, Law::Cartesian(CartesianLaw::Generic)).unwrap();
    c.bench_function("cartesian_generic_tick", |b| {
        b.iter(|| generic.compute(black_box(&m), black_box(&cart), 0.001).unwrap())
    });
    let mut nullspace = Controller::new(&p, Law::Cartesian(CartesianLaw::GenericNullspace)).unwrap();
    c.bench_function("cartesian_generic_nullspace_tick", |b| {
        b.iter(|| nullspace.compute(black_box(&m), black_box(&cart), 0.001).unwrap())
    });
    let mut joint_generic = Controller::new(&p, Law::Joint(JointLaw::Generic)).unwrap();
    c.bench_function("joint_generic_tick", |b| {
        b.iter(|| joint_generic.compute(black_box(&m), black_box(&joint), 0.001).unwrap())
    });
    p.tension.mode = TensionMode::Optimal;
    let mut optimal = Controller::new(&p, Law::Cartesian(CartesianLaw::Generic)).unwrap();
    c.bench_function("cartesian_generic_tick_optimal_tension", |b| {
        b.iter(|| optimal.compute(black_box(&m), black_box(&cart), 0.001).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
