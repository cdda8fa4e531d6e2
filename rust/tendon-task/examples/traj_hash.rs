//! A fingerprint of the dynamics: hashes every bit of the readouts, rewards and infos of
//! random-action episodes and of a scripted grasp (a port of `python/tendon_env/scripted.py`,
//! so that contacts, force control and the support withdrawal are exercised). Any change that
//! claims to leave trajectories bit-identical must leave the printed hashes unchanged.
//! `cargo run --release -p tendon-task --example traj_hash -- [EPISODES] [STEPS] [EXCLUDED_INFO_KEY ...]`
//! (info keys given after the numbers are left out of the hash: a change that only adds info
//! entries can be compared with the hashes printed before it).

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

/// The allocator of the Python extension (rust/tendon-py), so that this measures what it runs.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use std::hash::{Hash, Hasher};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tendon_sim::{Readouts, SimParams};
use tendon_task::{Episodic, InfoRecord, InfoValue, InfoVisitor, Pinch, PinchConfig, PinchOptions, Task};

/// FNV-1a over 64-bit words: stable across Rust versions, unlike `DefaultHasher`.
struct Fnv(u64);

impl Hasher for Fnv {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x100_0000_01b3);
        }
    }
}

fn f(h: &mut Fnv, v: f64) {
    v.to_bits().hash(h);
}

fn readouts(h: &mut Fnv, r: &Readouts) {
    for v in [
        &r.q[..],
        &r.qdot,
        &r.motor_angles,
        &r.motor_velocities,
        &r.tendon_forces,
        &r.joint_torques,
        &r.tip_position,
        &r.tip_velocity,
        &r.tip_force,
        &r.tip_contact_point,
        &r.object_position,
        &r.object_orientation,
        &r.object_linear_velocity,
        &r.object_angular_velocity,
    ] {
        for x in v {
            f(h, *x);
        }
    }
    f(h, r.time_s);
    (r.in_contact, r.support_enabled, r.tension_saturated, r.torque_scaled).hash(h);
}

struct InfoHash<'a>(&'a mut Fnv, &'a [String]);

impl InfoVisitor for InfoHash<'_> {
    fn entry(&mut self, name: &'static str, value: InfoValue) {
        if self.1.iter().any(|k| k == name) {
            return;
        }
        name.hash(self.0);
        f(self.0, value.as_f64());
    }
}

fn obs(h: &mut Fnv, task: &Pinch) {
    let mut o = vec![0.0f32; task.layout().len()];
    task.observe(&mut tendon_task::layout::Float32Writer::new(&mut o));
    for x in o {
        x.to_bits().hash(h);
    }
}

/// The scripted grasp's action from the readouts (phase 0 approach, 1 hold).
fn scripted(
    task: &Pinch,
    r: &Readouts,
    phase: &mut u8,
    x_d: &mut Option<[f64; 3]>,
) -> [f64; tendon_task::MAX_ACTION_LEN] {
    let step_m = 0.015 * task.dt_s();
    let tip = r.tip_position;
    if *phase == 0 && r.tip_force[2] < -0.3 {
        *phase = 1;
        *x_d = Some(tip);
    }
    let mut f_d = [0.0; 3];
    if *phase == 0 {
        let prev = x_d.unwrap_or(tip);
        let o = r.object_position;
        *x_d = Some([o[0], o[1], (prev[2] - step_m).max(tip[2] - 0.002)]);
    } else {
        f_d[2] = -task.episode().target_force_n;
    }
    task.spec().action_of(x_d.unwrap(), f_d, None)
}

fn main() {
    let arg = |i: usize, d: usize| std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let (episodes, steps) = (arg(1, 20), arg(2, 250));
    let excluded: Vec<String> = std::env::args().skip(3).collect();
    let mut env = Episodic::new(Pinch::new(PinchConfig::default(), SimParams::default()).unwrap());
    let mut total = Fnv(0xcbf2_9ce4_8422_2325);
    for (name, script) in [("random", false), ("scripted", true)] {
        let mut h = Fnv(0xcbf2_9ce4_8422_2325);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut contacts, mut successes, mut errors) = (0, 0, 0);
        for ep in 0..episodes as u64 {
            env.reset(Some(1000 + ep), &PinchOptions::default()).unwrap();
            readouts(&mut h, env.task.readouts());
            obs(&mut h, &env.task);
            let (mut phase, mut x_d) = (0u8, None);
            for _ in 0..steps {
                let a: Vec<f64> = if script {
                    scripted(&env.task, env.task.readouts(), &mut phase, &mut x_d)[..tendon_task::TARGET_ACTION_LEN]
                        .to_vec()
                } else {
                    (0..6).map(|_| rng.random_range(-1.0..1.0)).collect()
                };
                let t = env.task.step(&a);
                f(&mut h, t.reward);
                t.terminated.hash(&mut h);
                t.info.visit(&mut InfoHash(&mut h, &excluded));
                t.error.is_some().hash(&mut h);
                readouts(&mut h, env.task.readouts());
                obs(&mut h, &env.task);
                contacts += usize::from(env.task.readouts().in_contact);
                successes += usize::from(t.info.is_success);
                errors += usize::from(t.error.is_some());
                if t.terminated || t.error.is_some() {
                    break;
                }
            }
        }
        println!("{name:>8}: {:016x}  ({episodes}×{steps}; contact steps {contacts}, success steps {successes}, errors {errors})", h.finish());
        h.finish().hash(&mut total);
    }
    println!("   total: {:016x}", total.finish());
}
