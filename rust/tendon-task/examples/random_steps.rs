//! Random actions on the pinch task, resets included (what `bench/pinch_steps.py` measures,
//! without Python): prints µs per env step. `cargo run --release -p tendon-task --example random_steps -- [STEPS]`
//! Also a target for callgrind: `valgrind --tool=callgrind target/release/examples/random_steps 500`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

/// The allocator of the Python extension (rust/tendon-py), so that this measures what it runs.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tendon_sim::SimParams;
use tendon_task::{Episodic, Pinch, PinchConfig, PinchOptions, Task};

fn main() {
    let steps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(2000);
    let mut env = Episodic::new(Pinch::new(PinchConfig::default(), SimParams::default()).unwrap());
    env.reset(Some(0), &PinchOptions::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (mut k, mut resets) = (0, 0);
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        let a: Vec<f64> = (0..6).map(|_| rng.random_range(-1.0..1.0)).collect();
        let t = env.task.step(&a);
        k += 1;
        if t.terminated || k >= 250 || t.error.is_some() {
            env.reset(None, &PinchOptions::default()).unwrap();
            k = 0;
            resets += 1;
        }
    }
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "{steps} random steps, {resets} resets: {:.1} µs/step ({:.0} steps/s)",
        1e6 * dt / steps as f64,
        steps as f64 / dt
    );
}
