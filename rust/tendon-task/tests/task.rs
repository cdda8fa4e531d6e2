//! The pinch task through its envs: a single env equals row i of a vector env bit for bit on
//! any thread count and in both autoreset modes; autoreset equals a manual reset; time limit,
//! options, termination on a drop, and divergence isolated to one env.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::needless_range_loop, missing_docs)]

use tendon_sim::SimParams;
use tendon_task::layout::{Float32Writer, InfoRecord};
use tendon_task::{AutoresetMode, Episodic, Pinch, PinchConfig, PinchOptions, StepBuffers, Task, VecEnv};

fn task() -> Pinch {
    Pinch::new(PinchConfig::default(), SimParams::default()).unwrap()
}

fn action(i: usize, k: usize) -> [f64; 6] {
    let s = (i as f64 * 0.37 + k as f64 * 0.11).sin();
    [0.3 * s, 0.2 * s, -0.9 + 0.2 * s.abs(), 0.1 * s, 0.0, -0.6 * s.abs()]
}

fn obs_of<T: Task>(t: &T) -> Vec<f32> {
    let mut o = vec![0.0; t.layout().len()];
    t.observe(&mut Float32Writer::new(&mut o));
    o
}

struct Buffers {
    obs: Vec<f32>,
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    infos: Vec<f64>,
    stepped: Vec<bool>,
    reset: Vec<bool>,
    final_obs: Vec<f32>,
}

impl Buffers {
    fn new(v: &VecEnv<Pinch>) -> Self {
        let (n, d, k) = (v.len(), v.obs_len(), v.info_len());
        Self {
            obs: vec![0.0; n * d],
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            infos: vec![0.0; n * k],
            stepped: vec![false; n],
            reset: vec![false; n],
            final_obs: vec![0.0; n * d],
        }
    }
    fn step(&mut self, v: &mut VecEnv<Pinch>, actions: &[f64]) -> Vec<usize> {
        self.step_masked(v, actions, None).unwrap().into_iter().map(|(i, _)| i).collect()
    }
    fn step_masked(
        &mut self,
        v: &mut VecEnv<Pinch>,
        actions: &[f64],
        active: Option<&[bool]>,
    ) -> Result<Vec<(usize, tendon_core::CoreError)>, tendon_core::CoreError> {
        let out = StepBuffers {
            obs: &mut self.obs,
            rewards: &mut self.rewards,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            infos: &mut self.infos,
            stepped: &mut self.stepped,
            reset: &mut self.reset,
            final_obs: &mut self.final_obs,
        };
        v.step_masked(actions, active, out)
    }
}

/// One row of a vector env's step, as a single env gives it.
#[derive(Debug, PartialEq)]
struct Row {
    obs: Vec<f32>,
    reward: f64,
    terminated: bool,
    truncated: bool,
    info: Vec<f64>,
    final_obs: Option<Vec<f32>>,
}

/// A single env driven by hand with the vector env's time limit and autoreset rules.
fn single_rows(i: usize, seed: u64, steps: usize, max: u64, mode: AutoresetMode) -> (Vec<f32>, Vec<Row>) {
    let mut env = Episodic::new(task());
    env.reset(Some(seed), &PinchOptions::default()).unwrap();
    let first = obs_of(&env.task);
    let (mut rows, mut t, mut pending) = (Vec::new(), 0, false);
    for k in 0..steps {
        if pending {
            env.reset(None, &PinchOptions::default()).unwrap();
            t = 0;
            pending = false;
            rows.push(Row {
                obs: obs_of(&env.task),
                reward: 0.0,
                terminated: false,
                truncated: false,
                info: vec![],
                final_obs: None,
            });
            continue;
        }
        let tr = env.task.step(&action(i, k));
        t += 1;
        let truncated = t >= max || tr.error.is_some();
        let mut info = vec![0.0; tendon_task::PinchInfo::fields().len()];
        tr.info.write_f64(&mut info);
        let mut row = Row {
            obs: obs_of(&env.task),
            reward: tr.reward,
            terminated: tr.terminated,
            truncated,
            info,
            final_obs: None,
        };
        if tr.terminated || truncated {
            match mode {
                AutoresetMode::NextStep => pending = true,
                AutoresetMode::SameStep => {
                    env.reset(None, &PinchOptions::default()).unwrap();
                    t = 0;
                    row.final_obs = Some(std::mem::replace(&mut row.obs, obs_of(&env.task)));
                }
            }
        }
        rows.push(row);
    }
    (first, rows)
}

#[test]
fn vector_rows_equal_single_envs_on_any_thread_count_in_both_modes() {
    let (n, steps, max) = (3, 70, 30);
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep] {
        let reference: Vec<_> = (0..n).map(|i| single_rows(i, 40 + i as u64, steps, max, mode)).collect();
        for threads in [1, 2, 4] {
            let mut v = VecEnv::new(task(), n, threads, mode, max).unwrap();
            let mut b = Buffers::new(&v);
            let (d, k) = (v.obs_len(), v.info_len());
            v.reset(&[Some(40), Some(41), Some(42)], &[PinchOptions::default()], &mut b.obs).unwrap();
            for i in 0..n {
                assert_eq!(b.obs[i * d..(i + 1) * d], reference[i].0[..], "reset obs of env {i}");
            }
            let mut resets = 0;
            for s in 0..steps {
                let actions: Vec<f64> = (0..n).flat_map(|i| action(i, s)).collect();
                assert!(b.step(&mut v, &actions).is_empty());
                for i in 0..n {
                    let want = &reference[i].1[s];
                    assert_eq!(
                        b.obs[i * d..(i + 1) * d],
                        want.obs[..],
                        "{mode:?} {threads} threads, env {i}, step {s}"
                    );
                    assert_eq!(
                        (b.rewards[i], b.terminated[i], b.truncated[i]),
                        (want.reward, want.terminated, want.truncated)
                    );
                    if b.stepped[i] {
                        assert_eq!(b.infos[i * k..(i + 1) * k], want.info[..]);
                    } else {
                        assert!(want.info.is_empty() && b.reset[i], "next-step mode resets instead of stepping");
                    }
                    if let Some(f) = &want.final_obs {
                        assert!(b.reset[i]);
                        assert_eq!(b.final_obs[i * d..(i + 1) * d], f[..]);
                    }
                    resets += usize::from(b.reset[i]);
                }
            }
            assert!(resets >= 2 * n, "the time limit forced autoresets ({resets})");
        }
    }
}

#[test]
fn masked_steps_leave_inactive_envs_untouched_and_step_the_others_as_alone() {
    let (n, steps, max) = (3, 60, 20);
    let d = task().layout().len();
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep] {
        let reference: Vec<_> = (0..n).map(|i| single_rows(i, 40 + i as u64, steps, max, mode)).collect();
        let mut v = VecEnv::new(task(), n, 2, mode, max).unwrap();
        let mut b = Buffers::new(&v);
        v.reset(&[Some(40), Some(41), Some(42)], &[PinchOptions::default()], &mut b.obs).unwrap();
        let mut taken = [0usize; 3]; // steps each env has taken
        for s in 0..steps {
            let active: Vec<bool> = (0..n).map(|i| (s + i) % 3 != 0).collect();
            // An inactive env's action row is not read: NaN there is accepted.
            let actions: Vec<f64> =
                (0..n).flat_map(|i| if active[i] { action(i, taken[i]) } else { [f64::NAN; 6] }).collect();
            let before = b.obs.clone();
            assert!(b.step_masked(&mut v, &actions, Some(&active)).unwrap().is_empty());
            for i in 0..n {
                let row = &b.obs[i * d..(i + 1) * d];
                if !active[i] {
                    assert_eq!(row, &before[i * d..(i + 1) * d], "{mode:?} step {s}: idle env {i} moved");
                    assert_eq!(
                        (b.rewards[i], b.terminated[i], b.truncated[i], b.stepped[i], b.reset[i]),
                        (0.0, false, false, false, false)
                    );
                    continue;
                }
                let want = &reference[i].1[taken[i]];
                assert_eq!(row, &want.obs[..], "{mode:?} step {s}, env {i}");
                assert_eq!(
                    (b.rewards[i], b.terminated[i], b.truncated[i]),
                    (want.reward, want.terminated, want.truncated)
                );
                taken[i] += 1;
            }
        }
        assert!(taken.iter().all(|&t| t == 40), "{taken:?}");
        let e = b.step_masked(&mut v, &vec![0.0; n * 6], Some(&[true; 2])).unwrap_err();
        assert!(e.to_string().contains("active"), "{e}");
    }
}

#[test]
fn the_time_limit_truncates_and_options_fix_the_episode() {
    let mut v = VecEnv::new(task(), 2, 1, AutoresetMode::NextStep, 5).unwrap();
    let mut b = Buffers::new(&v);
    let opts = PinchOptions {
        object_size_m: Some(0.011),
        target_force_n: Some(3.5),
        object_offset_m: Some([0.001, -0.002]),
        ..Default::default()
    };
    v.reset(&[Some(1), Some(2)], &[opts], &mut b.obs).unwrap();
    for i in 0..2 {
        let ep = v.task(i).unwrap().episode();
        assert_eq!(
            (ep.scene.object.size_m, ep.target_force_n, ep.scene.object.offset_m),
            (0.011, 3.5, [0.001, -0.002])
        );
    }
    assert_ne!(
        v.task(0).unwrap().episode().scene.object.mass_kg,
        v.task(1).unwrap().episode().scene.object.mass_kg,
        "other values are still drawn"
    );
    for s in 0..5 {
        b.step(&mut v, &[0.0; 12]);
        assert_eq!(b.truncated, vec![s == 4; 2]);
    }
    assert!(v
        .reset(&[Some(1), Some(2)], &[PinchOptions { object_friction: Some(-1.0), ..Default::default() }], &mut b.obs)
        .is_err());
}

#[test]
fn a_reset_with_the_same_seed_gives_the_same_episode_and_other_seeds_differ() {
    let mut env = Episodic::new(task());
    assert!(env.reset(None, &PinchOptions::default()).is_err(), "the first reset needs a seed");
    env.reset(Some(9), &PinchOptions::default()).unwrap();
    let a = env.task.episode().clone();
    env.reset(None, &PinchOptions::default()).unwrap();
    let b = env.task.episode().clone();
    env.reset(Some(9), &PinchOptions::default()).unwrap();
    assert_eq!(*env.task.episode(), a);
    assert_ne!(a, b);
    let c = PinchConfig::default();
    for e in [a, b] {
        assert!(e.target_force_n >= c.target_force_range_n[0] && e.target_force_n <= c.target_force_range_n[1]);
        assert!(e.scene.object.size_m >= c.object_size_range_m[0] && e.scene.object.size_m <= c.object_size_range_m[1]);
    }
}

#[test]
fn an_open_hand_drops_the_object_and_the_episode_terminates() {
    let mut env = Episodic::new(task());
    env.reset(Some(3), &PinchOptions::default()).unwrap();
    // x_d far above the object and no force: the object rests on its support until it withdraws.
    let open = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    let withdraw = (PinchConfig::default().support_withdraw_time_s / env.task.dt_s()).round() as usize;
    for k in 0..withdraw + 50 {
        let t = env.task.step(&open);
        assert!(t.error.is_none());
        if t.terminated {
            assert!(k >= withdraw && t.info.object_fell && t.info.reward_terms[5] < 0.0);
            return;
        }
    }
    panic!("the object never fell");
}

#[test]
fn a_diverging_env_is_reported_and_leaves_the_others_unchanged() {
    let mut stiff = SimParams::default();
    stiff.core.actuation.spring.stiffness_n_per_m *= 1e5;
    let bad = Pinch::new(PinchConfig::default(), stiff).unwrap();
    let mut clean = VecEnv::new(task(), 3, 2, AutoresetMode::SameStep, 250).unwrap();
    let mut mixed = VecEnv::from_tasks(vec![task(), bad, task()], 2, AutoresetMode::SameStep, 250).unwrap();
    let (mut bc, mut bm) = (Buffers::new(&clean), Buffers::new(&mixed));
    let seeds = [Some(5), Some(6), Some(7)];
    clean.reset(&seeds, &[PinchOptions::default()], &mut bc.obs).unwrap();
    mixed.reset(&seeds, &[PinchOptions::default()], &mut bm.obs).unwrap();
    let d = clean.obs_len();
    let mut failed = Vec::new();
    for _ in 0..10 {
        bc.step(&mut clean, &[0.3; 18]);
        failed.extend(bm.step(&mut mixed, &[0.3; 18]));
        for i in [0, 2] {
            assert_eq!(bm.obs[i * d..(i + 1) * d], bc.obs[i * d..(i + 1) * d], "env {i} is not disturbed");
        }
        assert!(bm.obs.iter().all(|v| v.is_finite()), "no NaN observation");
    }
    assert!(!failed.is_empty() && failed.iter().all(|&i| i == 1), "env 1 diverged and was reported: {failed:?}");
}

#[test]
fn snapshot_bytes_continue_bit_identically() {
    let mut env = Episodic::new(task());
    env.reset(Some(11), &PinchOptions::default()).unwrap();
    for k in 0..30 {
        env.task.step(&action(0, k));
    }
    let bytes = env.to_snapshot_bytes().unwrap();
    let mut twin: Episodic<Pinch> = Episodic::from_snapshot_bytes(&bytes).unwrap();
    for k in 30..130 {
        let (a, b) = (env.task.step(&action(0, k)), twin.task.step(&action(0, k)));
        assert_eq!((a.reward.to_bits(), a.terminated, a.info), (b.reward.to_bits(), b.terminated, b.info));
        assert_eq!(obs_of(&env.task), obs_of(&twin.task));
        if a.terminated {
            env.reset(None, &PinchOptions::default()).unwrap();
            twin.reset(None, &PinchOptions::default()).unwrap();
            assert_eq!(env.task.episode(), twin.task.episode(), "the seed stream is saved too");
        }
    }
    let mut v = VecEnv::new(task(), 2, 2, AutoresetMode::NextStep, 15).unwrap();
    let mut b1 = Buffers::new(&v);
    v.reset(&[Some(1), Some(2)], &[PinchOptions::default()], &mut b1.obs).unwrap();
    b1.step(&mut v, &[0.1; 12]);
    let mut w = VecEnv::<Pinch>::from_snapshot_bytes(&v.to_snapshot_bytes().unwrap()).unwrap();
    let mut b2 = Buffers::new(&w);
    for s in 0..40 {
        let actions: Vec<f64> = (0..2).flat_map(|i| action(i, s)).collect();
        b1.step(&mut v, &actions);
        b2.step(&mut w, &actions);
        assert_eq!((&b1.obs, &b1.rewards, &b1.truncated, &b1.reset), (&b2.obs, &b2.rewards, &b2.truncated, &b2.reset));
    }
}
