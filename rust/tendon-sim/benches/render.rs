//! Times one 256×256 frame of the default view of a stepped default scene.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use rapier3d_f64::prelude::PhysicsPipeline;
use tendon_core::FingerGeometry;
use tendon_sim::params::{SceneParams, TimingParams};
use tendon_sim::render::{render, Camera};
use tendon_sim::scene::build;

fn bench_render(c: &mut Criterion) {
    let (mut world, handles) =
        build(&SceneParams::default(), &FingerGeometry::default(), &TimingParams::default()).unwrap();
    world.step(&mut PhysicsPipeline::new());
    let camera = Camera::default();
    c.bench_function("render_256x256", |b| {
        b.iter(|| render(std::hint::black_box(&world), &handles, &camera, 256, 256).unwrap())
    });
}

criterion_group!(benches, bench_render);
criterion_main!(benches);
