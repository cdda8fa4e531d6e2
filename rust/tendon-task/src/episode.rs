//! What an episode is: the scene the physics builds ([`EpisodeScene`]: object, thumb pad, tendon
//! stiffness, plant error), the first target grip force, and what acts while it runs
//! ([`EpisodeConditions`]: force profile, disturbances, sensor noise and latency). One
//! [`PinchEpisode`] holds all of it; [`crate::draw`] draws it from a seed, and `reset` options
//! or a saved episode fix it.

use serde::{Deserialize, Serialize};
use tendon_sim::EpisodeScene;

/// Everything one episode is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PinchEpisode {
    /// The scene the sim builds (object, thumb pad, tendon stiffness, plant error).
    pub scene: EpisodeScene,
    /// Target grip force at the start [N] (the force profile changes it during the hold).
    pub target_force_n: f64,
    /// What acts during the episode: force profile, disturbances, sensor noise and latency.
    pub conditions: EpisodeConditions,
}

impl PinchEpisode {
    /// The target grip force after `steps` policy steps of `dt_s` [s]: the force profile [N].
    pub fn target_after(&self, steps: u64, dt_s: f64) -> f64 {
        self.conditions.target_at(self.target_force_n, steps as f64 * dt_s)
    }
}

/// One change of the target grip force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ForceChange {
    /// When the change starts [s since reset].
    pub start_s: f64,
    /// Duration of the linear ramp to the new target (0: a step) [s].
    pub ramp_s: f64,
    /// The new target [N].
    pub target_n: f64,
}

/// An impulse on the object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Impulse {
    /// When it acts [s since reset] (at the start of the policy step containing it).
    pub time_s: f64,
    /// The impulse [N·s], palm frame.
    pub impulse_ns: [f64; 3],
}

/// A sustained pull on the object's centre of mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pull {
    /// When it starts [s since reset].
    pub start_s: f64,
    /// How long it lasts [s].
    pub duration_s: f64,
    /// The force [N], palm frame.
    pub force_n: [f64; 3],
}

/// The conditions of one episode that act while it runs (drawn at reset).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EpisodeConditions {
    /// Target changes in time order.
    pub force_profile: Vec<ForceChange>,
    /// Magnitude of this episode's impulses [N·s].
    pub impulse_ns: f64,
    /// Impulses in time order.
    pub impulses: Vec<Impulse>,
    /// Magnitude of this episode's pulls [N].
    pub pull_n: f64,
    /// Pulls in order of their start.
    pub pulls: Vec<Pull>,
    /// Scale of the sensor noise [1].
    pub noise_scale: f64,
    /// Observation latency [policy steps].
    pub obs_latency_steps: u32,
    /// Action latency [policy steps].
    pub action_latency_steps: u32,
    /// Seed of the sensor-noise samples (< 2⁵³).
    pub noise_seed: u64,
}

impl EpisodeConditions {
    /// The target grip force at time `t_s` [s] of an episode starting at `base_n` [N]: each
    /// change ramps linearly from the profile's value at its start to its target.
    pub fn target_at(&self, base_n: f64, t_s: f64) -> f64 {
        let frac =
            |c: &ForceChange, t: f64| if c.ramp_s > 0.0 { ((t - c.start_s) / c.ramp_s).clamp(0.0, 1.0) } else { 1.0 };
        let (mut from, mut value) = (base_n, base_n);
        let mut prev: Option<&ForceChange> = None;
        for c in &self.force_profile {
            if t_s < c.start_s {
                break;
            }
            if let Some(p) = prev {
                from += frac(p, c.start_s) * (p.target_n - from);
            }
            value = from + frac(c, t_s) * (c.target_n - from);
            prev = Some(c);
        }
        value
    }

    /// The impulse acting at the start of the step over [t0, t1) [N·s] (summed if several).
    pub fn impulse_in(&self, t0: f64, t1: f64) -> Option<[f64; 3]> {
        let mut total: Option<[f64; 3]> = None;
        for i in self.impulses.iter().filter(|i| i.time_s >= t0 && i.time_s < t1) {
            let t = total.get_or_insert([0.0; 3]);
            for (sum, v) in t.iter_mut().zip(i.impulse_ns) {
                *sum += v;
            }
        }
        total
    }

    /// The sustained force over the step [t0, t1) [N]: every pull that overlaps the step acts
    /// on all of it (summed if several).
    pub fn pull_in(&self, t0: f64, t1: f64) -> [f64; 3] {
        let mut f = [0.0; 3];
        for p in self.pulls.iter().filter(|p| p.start_s < t1 && p.start_s + p.duration_s > t0) {
            for (sum, v) in f.iter_mut().zip(p.force_n) {
                *sum += v;
            }
        }
        f
    }

    /// Whether the sensors are ideal (no noise, no latency).
    pub fn ideal_sensing(&self) -> bool {
        self.noise_scale == 0.0 && self.obs_latency_steps == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn conditions(profile: Vec<ForceChange>) -> EpisodeConditions {
        EpisodeConditions { force_profile: profile, ..Default::default() }
    }

    #[test]
    fn a_profile_steps_and_ramps_continuously_to_its_targets() {
        let e = conditions(vec![
            ForceChange { start_s: 2.0, ramp_s: 0.0, target_n: 5.0 },
            ForceChange { start_s: 3.0, ramp_s: 1.0, target_n: 1.0 },
        ]);
        assert_eq!(e.target_at(3.0, 1.99), 3.0);
        assert_eq!(e.target_at(3.0, 2.0), 5.0);
        assert_eq!(e.target_at(3.0, 3.0), 5.0);
        assert!((e.target_at(3.0, 3.5) - 3.0).abs() < 1e-12);
        assert_eq!(e.target_at(3.0, 4.0), 1.0);
        assert_eq!(e.target_at(3.0, 9.0), 1.0);
        // A change that starts while the previous one still ramps ramps from where that one is.
        let e = conditions(vec![
            ForceChange { start_s: 1.0, ramp_s: 1.0, target_n: 5.0 },
            ForceChange { start_s: 1.5, ramp_s: 1.0, target_n: 1.0 },
        ]);
        assert!((e.target_at(3.0, 1.5) - 4.0).abs() < 1e-12);
        assert!((e.target_at(3.0, 2.0) - 2.5).abs() < 1e-12);
        assert_eq!(e.target_at(3.0, 2.5), 1.0);
    }

    #[test]
    fn events_are_assigned_to_the_step_that_contains_them() {
        let e = EpisodeConditions {
            impulses: vec![Impulse { time_s: 1.01, impulse_ns: [0.0, 0.0, 0.01] }],
            pulls: vec![Pull { start_s: 1.0, duration_s: 0.05, force_n: [1.0, 0.0, 0.0] }],
            ..Default::default()
        };
        assert_eq!(e.impulse_in(0.98, 1.0), None);
        assert_eq!(e.impulse_in(1.0, 1.02), Some([0.0, 0.0, 0.01]));
        assert_eq!(e.impulse_in(1.02, 1.04), None);
        assert_eq!(e.pull_in(0.98, 1.0), [0.0; 3]);
        assert_eq!(e.pull_in(1.0, 1.02), [1.0, 0.0, 0.0]);
        assert_eq!(e.pull_in(1.04, 1.06), [1.0, 0.0, 0.0]);
        assert_eq!(e.pull_in(1.06, 1.08), [0.0; 3]);
    }
}
