//! N envs of one task stepped by one call on T threads, with seeding, the time limit and
//! autoreset inside (Gymnasium's next-step and same-step modes), writing into caller-owned
//! buffers. The calling thread works too: it and T − 1 pool threads take envs from one queue
//! (a thread that blocks while others work costs a wake-up per call, ~0.2 ms on a VM). The worlds share nothing, so env i's results do not depend on the thread count
//! or on the other envs: row i equals a single [`Episodic`] env seeded like it, bit for bit.

use std::str::FromStr;

use std::sync::Mutex;

use tendon_core::error::check_len;
use tendon_core::CoreError;

use crate::layout::{Float32Writer, InfoRecord};
use crate::task::{Episodic, SaveTask, Task};

/// When a finished env is reset (Gymnasium's `AutoresetMode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum AutoresetMode {
    /// The step after the one that ended an episode resets the env instead of stepping it
    /// (its action is ignored, its reward is 0, its flags are false).
    NextStep,
    /// The step that ends an episode resets the env at once; the final observation is kept in
    /// `final_obs`.
    SameStep,
}

impl AutoresetMode {
    /// Accepted names.
    pub const NAMES: &'static [&'static str] = &["next_step", "same_step"];
}

impl FromStr for AutoresetMode {
    type Err = CoreError;
    fn from_str(s: &str) -> Result<Self, CoreError> {
        match s {
            "next_step" => Ok(Self::NextStep),
            "same_step" => Ok(Self::SameStep),
            _ => Err(CoreError::InvalidParameter {
                field: "autoreset_mode".into(),
                value: s.into(),
                reason: format!("expected one of {}", Self::NAMES.join(", ")),
            }),
        }
    }
}

/// Caller-owned outputs of one [`VecEnv::step`] (N rows each).
pub struct StepBuffers<'a> {
    /// Observations, N × obs_len (after an autoreset: the new episode's first observation).
    pub obs: &'a mut [f32],
    /// Rewards.
    pub rewards: &'a mut [f64],
    /// Ended by the task's rules.
    pub terminated: &'a mut [bool],
    /// Cut by the time limit or by a divergence.
    pub truncated: &'a mut [bool],
    /// Per-step info, N × info_len (rows of envs that did not step are left as they were).
    pub infos: &'a mut [f64],
    /// Which envs stepped (next-step mode: the others were reset).
    pub stepped: &'a mut [bool],
    /// Which envs were reset during the call.
    pub reset: &'a mut [bool],
    /// Same-step mode: the last observation of each env whose episode ended, N × obs_len.
    pub final_obs: &'a mut [f32],
}

struct Slot<T> {
    env: Episodic<T>,
    steps: u64,
    needs_reset: bool,
}

/// One env's part of the buffers.
struct Row<'a> {
    obs: &'a mut [f32],
    info: &'a mut [f64],
    final_obs: &'a mut [f32],
    reward: &'a mut f64,
    terminated: &'a mut bool,
    truncated: &'a mut bool,
    stepped: &'a mut bool,
    reset: &'a mut bool,
}

/// N envs of task `T`.
pub struct VecEnv<T: Task> {
    slots: Vec<Slot<T>>,
    /// T − 1 helper threads (none for T = 1).
    pool: Option<rayon::ThreadPool>,
    threads: usize,
    mode: AutoresetMode,
    max_episode_steps: u64,
    obs_len: usize,
    info_len: usize,
    action_len: usize,
}

/// An env index outside [0, n).
fn bad_index(i: usize, n: usize) -> CoreError {
    tendon_core::check::invalid("i", i, format!("env index must lie in [0, {n})"))
}

fn observe<T: Task>(task: &T, out: &mut [f32]) {
    task.observe(&mut Float32Writer::new(out));
}

impl<T: Task> VecEnv<T> {
    /// `n` copies of `task` on `threads` threads (0: all cores); episodes are cut after
    /// `max_episode_steps` steps.
    pub fn new(
        task: T,
        n: usize,
        threads: usize,
        mode: AutoresetMode,
        max_episode_steps: u64,
    ) -> Result<Self, CoreError> {
        if n == 0 {
            return Err(CoreError::InvalidParameter {
                field: "num_envs".into(),
                value: "0".into(),
                reason: "must be ≥ 1".into(),
            });
        }
        Self::from_tasks(vec![task; n], threads, mode, max_episode_steps)
    }

    /// One env per task (they must share the layout and action length: copies of one task
    /// configuration, as [`Self::new`] makes, or tests that give one env other physics).
    pub fn from_tasks(
        tasks: Vec<T>,
        threads: usize,
        mode: AutoresetMode,
        max_episode_steps: u64,
    ) -> Result<Self, CoreError> {
        let Some(task) = tasks.first() else {
            return Err(CoreError::InvalidParameter {
                field: "num_envs".into(),
                value: "0".into(),
                reason: "must be ≥ 1".into(),
            });
        };
        if let Some(i) = tasks.iter().position(|t| t.layout() != task.layout() || t.action_len() != task.action_len()) {
            return Err(CoreError::InvalidParameter {
                field: format!("tasks[{i}]"),
                value: "?".into(),
                reason: "all tasks of a vector env need the same observation layout and action length".into(),
            });
        }
        if max_episode_steps == 0 {
            return Err(CoreError::InvalidParameter {
                field: "max_episode_steps".into(),
                value: "0".into(),
                reason: "must be ≥ 1".into(),
            });
        }
        let threads = if threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { threads };
        let pool = if threads > 1 {
            let p = rayon::ThreadPoolBuilder::new().num_threads(threads - 1).build().map_err(|e| {
                CoreError::InvalidParameter {
                    field: "num_threads".into(),
                    value: threads.to_string(),
                    reason: e.to_string(),
                }
            })?;
            Some(p)
        } else {
            None
        };
        let (obs_len, action_len) = (task.layout().len(), task.action_len());
        let info_len = T::Info::fields().len();
        let slots = tasks.into_iter().map(|t| Slot { env: Episodic::new(t), steps: 0, needs_reset: false }).collect();
        Ok(Self { slots, pool, threads, mode, max_episode_steps, obs_len, info_len, action_len })
    }

    /// Number of envs.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Always false (there is at least one env).
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Threads stepping the envs (the calling thread and the pool's).
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// The autoreset mode.
    pub fn mode(&self) -> AutoresetMode {
        self.mode
    }

    /// The time limit [steps].
    pub fn max_episode_steps(&self) -> u64 {
        self.max_episode_steps
    }

    /// Length of one observation.
    pub fn obs_len(&self) -> usize {
        self.obs_len
    }

    /// Length of one info row.
    pub fn info_len(&self) -> usize {
        self.info_len
    }

    /// Length of one action.
    pub fn action_len(&self) -> usize {
        self.action_len
    }

    /// Env i's task.
    pub fn task(&self, i: usize) -> Result<&T, CoreError> {
        let n = self.slots.len();
        self.slots.get(i).map(|s| &s.env.task).ok_or_else(|| bad_index(i, n))
    }

    /// Steps taken in env i's current episode.
    pub fn episode_steps(&self, i: usize) -> Result<u64, CoreError> {
        let n = self.slots.len();
        self.slots.get(i).map(|s| s.steps).ok_or_else(|| bad_index(i, n))
    }

    /// Resets every env (in parallel): env i with `seeds[i]` (None: the next episode of its
    /// stream) and `options[i]` (one entry: the same for all). Writes the observations.
    pub fn reset(&mut self, seeds: &[Option<u64>], options: &[T::Options], obs: &mut [f32]) -> Result<(), CoreError> {
        let n = self.slots.len();
        check_len("seeds", n, seeds.len())?;
        if options.len() != 1 {
            check_len("options", n, options.len())?;
        }
        check_len("observations", n * self.obs_len, obs.len())?;
        let task = &self.slots[0].env.task;
        let per_env = options.len() > 1;
        for (i, (o, s)) in options.iter().cycle().zip(&self.slots).enumerate() {
            // One set of options per env: the error names the env whose options are bad.
            task.check_options(o).map_err(|e| match e {
                CoreError::InvalidParameter { field, value, reason } if per_env => CoreError::InvalidParameter {
                    field: field.replacen("options", &format!("options[{i}]"), 1),
                    value,
                    reason,
                },
                other => other,
            })?;
            if seeds[i].is_none() && !s.env.is_seeded() {
                return Err(CoreError::InvalidParameter {
                    field: format!("seed[{i}]"),
                    value: "None".into(),
                    reason: "the first reset needs a seed".into(),
                });
            }
        }
        let d = self.obs_len;
        let work: Vec<_> = self.slots.iter_mut().zip(obs.chunks_mut(d)).zip(seeds).enumerate().collect();
        let results = run_parallel(self.pool.as_ref(), work, |(i, ((slot, o), seed))| {
            let opt = &options[if options.len() == 1 { 0 } else { i }];
            slot.env.reset(*seed, opt)?;
            slot.steps = 0;
            slot.needs_reset = false;
            observe(&slot.env.task, o);
            Ok(())
        });
        results.into_iter().collect()
    }

    /// Resets env `i` alone (seed and options as in [`Self::reset`]); writes its observation.
    pub fn reset_env(
        &mut self,
        i: usize,
        seed: Option<u64>,
        options: &T::Options,
        obs: &mut [f32],
    ) -> Result<(), CoreError> {
        let n = self.slots.len();
        check_len("observation", self.obs_len, obs.len())?;
        let slot = self.slots.get_mut(i).ok_or_else(|| bad_index(i, n))?;
        slot.env.reset(seed, options)?;
        slot.steps = 0;
        slot.needs_reset = false;
        observe(&slot.env.task, obs);
        Ok(())
    }

    /// Steps every env with its row of `actions` (N × action_len), resetting finished envs as
    /// the mode says. Bad actions are rejected before anything steps. Returns the envs whose
    /// simulation diverged (their episode ends truncated; their observation is the last valid
    /// state).
    pub fn step(&mut self, actions: &[f64], out: StepBuffers<'_>) -> Result<Vec<(usize, CoreError)>, CoreError> {
        self.step_masked(actions, None, out)
    }

    /// [`VecEnv::step`] of the envs where `active` (N flags; None: all) is true. The others do
    /// nothing (no step, no autoreset; their action rows are not read, their observation rows
    /// are left as they were, their reward 0 and flags false): a caller that schedules a fixed
    /// list of episodes does not simulate the slots it has no episode for. An env's results do
    /// not depend on which others are active.
    pub fn step_masked(
        &mut self,
        actions: &[f64],
        active: Option<&[bool]>,
        out: StepBuffers<'_>,
    ) -> Result<Vec<(usize, CoreError)>, CoreError> {
        let (n, d, k, a) = (self.slots.len(), self.obs_len, self.info_len, self.action_len);
        check_len("actions", n * a, actions.len())?;
        if let Some(m) = active {
            check_len("active", n, m.len())?;
        }
        let is_active = |i: usize| active.is_none_or(|m| m[i]);
        for (name, len, want) in [
            ("observations", out.obs.len(), n * d),
            ("infos", out.infos.len(), n * k),
            ("final_obs", out.final_obs.len(), n * d),
        ] {
            check_len(name, want, len)?;
        }
        for (name, len) in [
            ("rewards", out.rewards.len()),
            ("terminated", out.terminated.len()),
            ("truncated", out.truncated.len()),
            ("stepped", out.stepped.len()),
            ("reset", out.reset.len()),
        ] {
            check_len(name, n, len)?;
        }
        let task = &self.slots[0].env.task;
        for (i, row) in actions.chunks(a).enumerate().filter(|(i, _)| is_active(*i)) {
            task.check_action(row).map_err(|e| match e {
                CoreError::InvalidParameter { value, reason, .. } => {
                    CoreError::InvalidParameter { field: format!("actions[{i}]"), value, reason }
                }
                other => other,
            })?;
        }
        let rows: Vec<Row<'_>> = out
            .obs
            .chunks_mut(d)
            .zip(out.infos.chunks_mut(k.max(1)))
            .zip(out.final_obs.chunks_mut(d))
            .zip(out.rewards.iter_mut().zip(out.terminated.iter_mut()))
            .zip(out.truncated.iter_mut().zip(out.stepped.iter_mut().zip(out.reset.iter_mut())))
            .map(|((((obs, info), final_obs), (reward, terminated)), (truncated, (stepped, reset)))| Row {
                obs,
                info,
                final_obs,
                reward,
                terminated,
                truncated,
                stepped,
                reset,
            })
            .collect();
        let (mode, max) = (self.mode, self.max_episode_steps);
        let mut work = Vec::with_capacity(n);
        for (i, ((slot, mut row), action)) in self.slots.iter_mut().zip(rows).zip(actions.chunks(a)).enumerate() {
            if is_active(i) {
                work.push((i, slot, row, action));
            } else {
                row.idle();
            }
        }
        let results = run_parallel(self.pool.as_ref(), work, |(i, slot, row, action)| {
            (i, step_one(slot, action, row, mode, max))
        });
        let mut errors = Vec::new();
        for (i, r) in results {
            if let Some(e) = r? {
                errors.push((i, e));
            }
        }
        Ok(errors)
    }
}

/// Runs `f` on every item, on the calling thread and the pool's threads, which take items
/// from one queue in order; returns the results in item order. Which thread runs an item does
/// not change its result: items share nothing.
fn run_parallel<W: Send, R: Send>(pool: Option<&rayon::ThreadPool>, work: Vec<W>, f: impl Fn(W) -> R + Sync) -> Vec<R> {
    let n = work.len();
    let queue = Mutex::new(work.into_iter().enumerate());
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..n).map(|_| None).collect());
    let drain = || loop {
        // The lock is held only to take the next item, never while working.
        let next = queue.lock().map(|mut q| q.next()).unwrap_or(None);
        let Some((i, item)) = next else { break };
        let r = f(item);
        if let Ok(mut out) = results.lock() {
            out[i] = Some(r);
        }
    };
    match pool {
        Some(p) => p.in_place_scope(|s| {
            for _ in 0..p.current_num_threads() {
                s.spawn(|_| drain());
            }
            drain();
        }),
        None => drain(),
    }
    results.into_inner().unwrap_or_default().into_iter().flatten().collect()
}

impl Row<'_> {
    /// The outputs of an env that neither stepped nor reset (its observation row untouched).
    fn idle(&mut self) {
        *self.reward = 0.0;
        *self.terminated = false;
        *self.truncated = false;
        *self.stepped = false;
        *self.reset = false;
    }
}

fn step_one<T: Task>(
    slot: &mut Slot<T>,
    action: &[f64],
    mut row: Row<'_>,
    mode: AutoresetMode,
    max: u64,
) -> Result<Option<CoreError>, CoreError> {
    row.idle();
    if slot.needs_reset {
        slot.env.reset(None, &T::Options::default())?;
        slot.steps = 0;
        slot.needs_reset = false;
        *row.reset = true;
        observe(&slot.env.task, row.obs);
        return Ok(None);
    }
    let t = slot.env.task.step(action);
    slot.steps += 1;
    *row.stepped = true;
    *row.reward = t.reward;
    *row.terminated = t.terminated;
    *row.truncated = slot.steps >= max || t.error.is_some();
    t.info.write_f64(row.info);
    observe(&slot.env.task, row.obs);
    if *row.terminated || *row.truncated {
        match mode {
            AutoresetMode::NextStep => slot.needs_reset = true,
            AutoresetMode::SameStep => {
                row.final_obs.copy_from_slice(row.obs);
                slot.env.reset(None, &T::Options::default())?;
                slot.steps = 0;
                *row.reset = true;
                observe(&slot.env.task, row.obs);
            }
        }
    }
    Ok(t.error)
}

/// What a snapshot of a vector env holds: each env's snapshot with its episode clock.
#[derive(serde::Serialize, serde::Deserialize)]
struct VecSnapshot {
    envs: Vec<(Vec<u8>, u64, bool)>,
    threads: usize,
    mode: AutoresetMode,
    max_episode_steps: u64,
}

impl<T: SaveTask> VecEnv<T> {
    /// Every env (state, seed stream, episode clock) and the settings as snapshot bytes.
    pub fn to_snapshot_bytes(&self) -> Result<Vec<u8>, CoreError> {
        let envs = self
            .slots
            .iter()
            .map(|s| Ok((s.env.to_snapshot_bytes()?, s.steps, s.needs_reset)))
            .collect::<Result<_, CoreError>>()?;
        tendon_sim::snapshot::to_bytes(
            "VecEnv",
            &VecSnapshot { envs, threads: self.threads, mode: self.mode, max_episode_steps: self.max_episode_steps },
        )
    }

    /// A vector env from [`Self::to_snapshot_bytes`]; it continues bit-identically.
    pub fn from_snapshot_bytes(bytes: &[u8]) -> Result<Self, CoreError> {
        let s: VecSnapshot = tendon_sim::snapshot::from_bytes("VecEnv", bytes)?;
        let mut envs = Vec::with_capacity(s.envs.len());
        let mut clocks = Vec::with_capacity(s.envs.len());
        for (b, steps, needs_reset) in &s.envs {
            envs.push(Episodic::<T>::from_snapshot_bytes(b)?);
            clocks.push((*steps, *needs_reset));
        }
        let tasks: Vec<T> = envs.iter().map(|e| e.task.clone()).collect();
        let mut v = Self::from_tasks(tasks, s.threads, s.mode, s.max_episode_steps)?;
        for ((slot, env), (steps, needs_reset)) in v.slots.iter_mut().zip(envs).zip(clocks) {
            slot.env = env;
            slot.steps = steps;
            slot.needs_reset = needs_reset;
        }
        Ok(v)
    }
}
