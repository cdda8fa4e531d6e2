//! The task contract: what a task gives the vector env ([`Task`], [`Transition`]), snapshots
//! ([`SaveTask`]) and a single env's seed stream ([`Episodic`]).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tendon_core::CoreError;

use crate::layout::{InfoRecord, Layout, ObsSink};
use crate::pinch::Pinch;

/// Checks an action's length and that every entry is finite, naming each entry that is not.
pub fn check_finite_action(len: usize, action: &[f64]) -> Result<(), CoreError> {
    tendon_core::error::check_len("action", len, action.len())?;
    let bad: Vec<usize> = action.iter().enumerate().filter(|(_, v)| !v.is_finite()).map(|(i, _)| i).collect();
    if bad.is_empty() {
        return Ok(());
    }
    Err(tendon_core::check::invalid("action", format!("{action:?}"), format!("non-finite entries at {bad:?}")))
}

/// What one step gives besides the observation.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition<I> {
    /// Reward of the step.
    pub reward: f64,
    /// The episode ended by the task's rules (not by a time limit).
    pub terminated: bool,
    /// The per-step info.
    pub info: I,
    /// The simulation diverged during the step (the observation shows the last valid state,
    /// the info and reward were computed from it); only a reset continues.
    pub error: Option<CoreError>,
}

/// An episodic task on one simulated world.
pub trait Task: Clone + Send {
    /// Validated overrides of single episode values at `reset`.
    type Options: Default + Sync;
    /// The per-step info record.
    type Info: InfoRecord + Default + Clone + Send;

    /// Length of an action.
    fn action_len(&self) -> usize;
    /// The observation layout.
    fn layout(&self) -> &Layout;
    /// Checks reset options (before anything is reset).
    fn check_options(&self, options: &Self::Options) -> Result<(), CoreError>;
    /// Starts the episode drawn from `episode_seed`, with `options` fixing single values.
    fn reset(&mut self, episode_seed: u64, options: &Self::Options) -> Result<(), CoreError>;
    /// Checks an action's length and that every entry is finite (naming each one that is not).
    fn check_action(&self, action: &[f64]) -> Result<(), CoreError> {
        check_finite_action(self.action_len(), action)
    }
    /// One step with `action` (already checked).
    fn step(&mut self, action: &[f64]) -> Transition<Self::Info>;
    /// Writes the observation of the current state.
    fn observe(&self, sink: &mut dyn ObsSink);
}

/// A task whose whole state can be saved as bytes and restored to continue bit-identically.
pub trait SaveTask: Task + Sized {
    /// The state (and the env's seed stream) as snapshot bytes.
    fn save(&self, seeds: Option<&ChaCha8Rng>) -> Result<Vec<u8>, CoreError>;
    /// A task and its seed stream from [`SaveTask::save`].
    fn load(bytes: &[u8]) -> Result<(Self, Option<ChaCha8Rng>), CoreError>;
}

impl SaveTask for Pinch {
    fn save(&self, seeds: Option<&ChaCha8Rng>) -> Result<Vec<u8>, CoreError> {
        self.to_snapshot_bytes(seeds)
    }
    fn load(bytes: &[u8]) -> Result<(Self, Option<ChaCha8Rng>), CoreError> {
        Self::from_snapshot_bytes(bytes)
    }
}

impl<T: SaveTask> Episodic<T> {
    /// The env (task and seed stream) as snapshot bytes.
    pub fn to_snapshot_bytes(&self) -> Result<Vec<u8>, CoreError> {
        self.task.save(self.seeds.as_ref())
    }

    /// An env from [`Self::to_snapshot_bytes`].
    pub fn from_snapshot_bytes(bytes: &[u8]) -> Result<Self, CoreError> {
        let (task, seeds) = T::load(bytes)?;
        Ok(Self { task, seeds })
    }
}

/// A task with its own seed stream: `reset(Some(seed))` restarts the stream (Gymnasium's
/// `reset(seed=...)`), `reset(None)` draws the next episode from it. Episode i of a stream
/// seeded s is the same in a single env and in row i of a vector env seeded s.
#[derive(Clone)]
pub struct Episodic<T> {
    /// The task.
    pub task: T,
    seeds: Option<ChaCha8Rng>,
}

impl<T: Task> Episodic<T> {
    /// Wraps `task`; it must be reset with a seed before it steps.
    pub fn new(task: T) -> Self {
        Self { task, seeds: None }
    }

    /// Whether a seed was ever given.
    pub fn is_seeded(&self) -> bool {
        self.seeds.is_some()
    }

    /// The seed stream (None before the first seeded reset).
    pub fn seeds(&self) -> Option<&ChaCha8Rng> {
        self.seeds.as_ref()
    }

    /// Wraps `task` with a given seed stream (as saved in a snapshot).
    pub fn with_seeds(task: T, seeds: Option<ChaCha8Rng>) -> Self {
        Self { task, seeds }
    }

    /// Resets to the next episode of the stream (restarted at `seed` if given).
    pub fn reset(&mut self, seed: Option<u64>, options: &T::Options) -> Result<(), CoreError> {
        self.task.check_options(options)?;
        if let Some(s) = seed {
            self.seeds = Some(ChaCha8Rng::seed_from_u64(s));
        }
        let stream = self.seeds.as_mut().ok_or_else(|| CoreError::InvalidParameter {
            field: "seed".into(),
            value: "None".into(),
            reason: "the first reset needs a seed".into(),
        })?;
        let episode_seed = stream.next_u64();
        self.task.reset(episode_seed, options)
    }
}
