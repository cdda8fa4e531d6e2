//! Many independent simulations stepped in parallel: one call steps all of them on a rayon pool.
//!
//! The worlds share nothing, so the result of env i does not depend on the number of threads
//! or on the other envs: a batch is bit-identical to the same simulations stepped one by one.

use rayon::prelude::*;
use tendon_core::{CoreError, Law, Targets};

use crate::flat::{readout_len, step_summary, write_readouts_into};
use crate::params::SimParams;
use crate::randomize::{EpisodeConfig, RandomizationParams};
use crate::sim::{PlantKind, Sim};

/// Entries of one env's step summary (see [`crate::flat::STEP_FIELDS`]).
pub const SUMMARY_LEN: usize = 5;

/// N independent simulations and a thread pool.
pub struct Batch {
    sims: Vec<Sim>,
    pool: rayon::ThreadPool,
    tendons: usize,
}

impl Batch {
    /// `n` copies of the nominal simulation, stepped on `threads` threads (0 = all cores).
    pub fn new(params: SimParams, randomization: RandomizationParams, law: Law, plant: PlantKind, n: usize, threads: usize) -> Result<Self, CoreError> {
        if n == 0 {
            return Err(CoreError::InvalidParameter { field: "num_envs".into(), value: "0".into(), reason: "must be ≥ 1".into() });
        }
        let sim = Sim::new(params, randomization, law, plant)?;
        let tendons = sim.controller().routing().tendons();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| CoreError::InvalidParameter { field: "num_threads".into(), value: threads.to_string(), reason: e.to_string() })?;
        Ok(Self { sims: vec![sim; n], pool, tendons })
    }

    /// Number of envs.
    pub fn len(&self) -> usize {
        self.sims.len()
    }

    /// Always false (a batch has at least one env).
    pub fn is_empty(&self) -> bool {
        self.sims.is_empty()
    }

    /// Threads of the pool.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Tendons per finger.
    pub fn tendons(&self) -> usize {
        self.tendons
    }

    /// Length of one env's readouts.
    pub fn readout_len(&self) -> usize {
        readout_len(self.tendons)
    }

    /// Env `i`.
    pub fn sim(&self, i: usize) -> Option<&Sim> {
        self.sims.get(i)
    }

    /// Env `i`, mutably (for resets and the support).
    pub fn sim_mut(&mut self, i: usize) -> Option<&mut Sim> {
        self.sims.get_mut(i)
    }

    /// Resets env `i` to `episode`.
    pub fn reset_with(&mut self, i: usize, episode: EpisodeConfig) -> Result<(), CoreError> {
        let n = self.sims.len();
        let sim = self.sims.get_mut(i).ok_or(CoreError::DimensionMismatch { quantity: "env index", expected: n, got: i })?;
        sim.reset_with(episode)
    }

    /// Steps every env whose `active[i]` is true with `targets(i)`, writing its readouts into
    /// row i of `readouts` (N × `readout_len`) and its summary into row i of `summaries`
    /// (N × [`SUMMARY_LEN`]); inactive rows are left untouched. Returns the errors by env.
    pub fn step(&mut self, targets: &[Targets], active: &[bool], readouts: &mut [f64], summaries: &mut [f64]) -> Result<Vec<Option<CoreError>>, CoreError> {
        let n = self.sims.len();
        let l = self.readout_len();
        tendon_core::error::check_len("targets", n, targets.len())?;
        tendon_core::error::check_len("active", n, active.len())?;
        tendon_core::error::check_len("readouts", n * l, readouts.len())?;
        tendon_core::error::check_len("summaries", n * SUMMARY_LEN, summaries.len())?;
        let errors = self.pool.install(|| {
            self.sims
                .par_iter_mut()
                .zip(readouts.par_chunks_mut(l))
                .zip(summaries.par_chunks_mut(SUMMARY_LEN))
                .zip(targets.par_iter().zip(active.par_iter()))
                .map(|(((sim, ro), su), (t, on))| {
                    if !*on {
                        return None;
                    }
                    let result = sim.step(t);
                    write_readouts_into(&sim.readouts(), ro);
                    match result {
                        Ok(out) => {
                            su.copy_from_slice(&step_summary(&out));
                            None
                        }
                        Err(e) => {
                            su.fill(0.0);
                            Some(e)
                        }
                    }
                })
                .collect()
        });
        Ok(errors)
    }

    /// Writes every env's current readouts into `readouts` (N × `readout_len`).
    pub fn readouts_into(&self, readouts: &mut [f64]) -> Result<(), CoreError> {
        let l = self.readout_len();
        tendon_core::error::check_len("readouts", self.sims.len() * l, readouts.len())?;
        for (sim, ro) in self.sims.iter().zip(readouts.chunks_mut(l)) {
            write_readouts_into(&sim.readouts(), ro);
        }
        Ok(())
    }
}
