//! The generic vector env of the pinch task without Python: µs per env step for N envs on T
//! threads, random actions, same-step autoreset. `cargo run --release -p tendon-task --example vector_steps -- N T STEPS`

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

/// The allocator of the Python extension (rust/tendon-py), so that this measures what it runs.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tendon_sim::SimParams;
use tendon_task::{AutoresetMode, Pinch, PinchConfig, PinchOptions, StepBuffers, VecEnv};

fn main() {
    let arg = |i: usize, d: usize| std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let (n, threads, steps) = (arg(1, 64), arg(2, 1), arg(3, 100));
    let mut v = VecEnv::new(
        Pinch::new(PinchConfig::default(), SimParams::default()).unwrap(),
        n,
        threads,
        AutoresetMode::SameStep,
        250,
    )
    .unwrap();
    let (d, k) = (v.obs_len(), v.info_len());
    let (mut obs, mut fin, mut infos) = (vec![0.0f32; n * d], vec![0.0f32; n * d], vec![0.0; n * k]);
    let (mut rew, mut term, mut trunc, mut stepped, mut reset) =
        (vec![0.0; n], vec![false; n], vec![false; n], vec![false; n], vec![false; n]);
    let seeds: Vec<Option<u64>> = (0..n as u64).map(Some).collect();
    v.reset(&seeds, &[PinchOptions::default()], &mut obs).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        let a: Vec<f64> = (0..n * 6).map(|_| rng.random_range(-1.0..1.0)).collect();
        let out = StepBuffers {
            obs: &mut obs,
            rewards: &mut rew,
            terminated: &mut term,
            truncated: &mut trunc,
            infos: &mut infos,
            stepped: &mut stepped,
            reset: &mut reset,
            final_obs: &mut fin,
        };
        v.step(&a, out).unwrap();
    }
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "N = {n}, {threads} threads: {:.1} µs per env step, {:.0} env steps/s",
        1e6 * dt / (n * steps) as f64,
        (n * steps) as f64 / dt
    );
}
