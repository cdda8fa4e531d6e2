//! The sensors between the simulation and the observation (noise, then a delay line) and the
//! actions in flight (action latency): the conditions of an episode that keep state while it runs.

use std::collections::VecDeque;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use tendon_sim::Readouts;

use crate::config::PinchConfig;
use crate::episode::EpisodeConditions;
use crate::spec::MAX_ACTION_LEN;

/// The sensors between the simulation and the observation: noise on each reading, then a
/// delay line of `obs_latency_steps` readings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sensors {
    stds: [f64; 6],
    rng: ChaCha8Rng,
    /// The last `latency + 1` sensed readouts, oldest first.
    line: VecDeque<Readouts>,
}

fn add_noise(rng: &mut ChaCha8Rng, values: &mut [f64], std: f64) {
    if std > 0.0 {
        for v in values {
            let z: f64 = StandardNormal.sample(rng);
            *v += std * z;
        }
    }
}

impl Sensors {
    /// Sensors of an episode, starting with the reset readouts `first` (the delay line is full
    /// of them: before k steps have passed, the observation shows the reset state).
    pub fn new(c: &PinchConfig, e: &EpisodeConditions, first: &Readouts) -> Self {
        let stds = c.noise_stds().map(|(_, s)| s * e.noise_scale);
        let mut s = Self {
            stds,
            rng: ChaCha8Rng::seed_from_u64(e.noise_seed),
            line: VecDeque::with_capacity(e.obs_latency_steps as usize + 1),
        };
        let sensed = s.sense(first);
        for _ in 0..=e.obs_latency_steps {
            s.line.push_back(sensed.clone());
        }
        s
    }

    /// A noisy copy of the true readouts `r` (joint angles and velocities, tendon forces,
    /// fingertip force, object position and orientation).
    fn sense(&mut self, r: &Readouts) -> Readouts {
        let mut s = r.clone();
        let [q, qd, ft, tip, pos, rot] = self.stds;
        add_noise(&mut self.rng, &mut s.q, q);
        add_noise(&mut self.rng, &mut s.qdot, qd);
        add_noise(&mut self.rng, &mut s.tendon_forces, ft);
        add_noise(&mut self.rng, &mut s.tip_force, tip);
        add_noise(&mut self.rng, &mut s.object_position, pos);
        if rot > 0.0 {
            add_noise(&mut self.rng, &mut s.object_orientation, rot);
            let n = s.object_orientation.iter().map(|v| v * v).sum::<f64>().sqrt();
            if n > 0.0 {
                s.object_orientation = s.object_orientation.map(|v| v / n);
            }
        }
        s
    }

    /// Senses the readouts after a step and returns what the observation shows now.
    pub fn push(&mut self, r: &Readouts) -> &Readouts {
        let sensed = self.sense(r);
        self.line.push_back(sensed);
        self.line.pop_front();
        self.observed()
    }

    /// What the observation shows: the sensed readouts `latency` steps ago.
    pub fn observed(&self) -> &Readouts {
        &self.line[0]
    }
}

/// The actions in flight: an action sent now acts `latency` steps later (the first `latency`
/// steps of an episode apply the zero action).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ActionLine {
    line: VecDeque<[f64; MAX_ACTION_LEN]>,
}

impl ActionLine {
    /// A line of `latency` zero actions.
    pub fn new(latency: u32) -> Self {
        Self { line: std::iter::repeat_n([0.0; MAX_ACTION_LEN], latency as usize).collect() }
    }

    /// Sends `action`; returns the one that acts now.
    pub fn send(&mut self, action: [f64; MAX_ACTION_LEN]) -> [f64; MAX_ACTION_LEN] {
        if self.line.is_empty() {
            return action;
        }
        self.line.push_back(action);
        self.line.pop_front().unwrap_or(action)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_action_line_delays_by_its_latency() {
        let mut line = ActionLine::new(2);
        let a = |v: f64| [v; MAX_ACTION_LEN];
        assert_eq!(line.send(a(1.0)), a(0.0));
        assert_eq!(line.send(a(2.0)), a(0.0));
        assert_eq!(line.send(a(3.0)), a(1.0));
        assert_eq!(ActionLine::new(0).send(a(5.0)), a(5.0));
    }
}
