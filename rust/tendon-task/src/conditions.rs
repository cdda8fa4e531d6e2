//! The pinch task's benchmark conditions that act during an episode: the target force profile,
//! disturbances on the object, and the sensors (noise and latency) between the simulation and
//! the observation. Everything random is drawn at reset from the episode seed, each condition
//! from its own ChaCha stream, so that turning one condition on never changes another's draws
//! (or the draws of Pinch-v1's default randomisation).

use std::collections::VecDeque;

use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Exp, StandardNormal, UnitSphere};
use serde::{Deserialize, Serialize};

use crate::config::{PinchConfig, Range};
use tendon_sim::randomize::draw_range;
use tendon_sim::sim::Readouts;

/// Stream numbers of the episode seed (stream 0 is the randomiser's, 1… the scene conditions').
mod stream {
    pub const SHAPE: u64 = 100;
    pub const FORCE_PROFILE: u64 = 101;
    pub const IMPULSES: u64 = 102;
    pub const PULLS: u64 = 103;
    pub const SENSING: u64 = 104;
}

/// The ChaCha stream `k` of an episode seed.
pub fn stream_rng(seed: u64, k: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(k);
    rng
}

/// Index of the shape drawn from `n` shapes for the episode of `seed`.
pub fn draw_shape_index(seed: u64, n: usize) -> usize {
    stream_rng(seed, stream::SHAPE).random_range(0..n)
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

fn draw_count(rng: &mut ChaCha8Rng, [lo, hi]: [u32; 2]) -> u32 {
    if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

/// Event times of a Poisson process of `rate_hz` in `[t0, t1]` [s].
fn poisson_times(rng: &mut ChaCha8Rng, rate_hz: f64, [t0, t1]: Range) -> Vec<f64> {
    let mut times = Vec::new();
    if rate_hz <= 0.0 {
        return times;
    }
    let Ok(gap) = Exp::new(rate_hz) else { return times };
    let mut t = t0;
    loop {
        t += gap.sample(rng);
        if t > t1 {
            return times;
        }
        times.push(t);
    }
}

fn direction(rng: &mut ChaCha8Rng) -> [f64; 3] {
    UnitSphere.sample(rng)
}

impl EpisodeConditions {
    /// Draws the conditions of the episode of `seed`; `target_n` is its first target [N].
    pub fn draw(c: &PinchConfig, seed: u64) -> Self {
        let mut rng = stream_rng(seed, stream::FORCE_PROFILE);
        let n = draw_count(&mut rng, c.force_profile_changes);
        let mut starts: Vec<f64> = (0..n).map(|_| draw_range(&mut rng, c.force_profile_window_s)).collect();
        starts.sort_by(f64::total_cmp);
        let force_profile = starts
            .into_iter()
            .map(|start_s| ForceChange {
                start_s,
                ramp_s: draw_range(&mut rng, c.force_profile_ramp_range_s),
                target_n: draw_range(&mut rng, c.target_force_range_n),
            })
            .collect();

        let mut rng = stream_rng(seed, stream::IMPULSES);
        let impulse_ns = draw_range(&mut rng, c.impulse_range_ns);
        let times = if impulse_ns > 0.0 {
            poisson_times(&mut rng, c.impulse_rate_hz, c.disturbance_window_s)
        } else {
            Vec::new()
        };
        let impulses = times
            .into_iter()
            .map(|time_s| Impulse { time_s, impulse_ns: direction(&mut rng).map(|u| u * impulse_ns) })
            .collect();

        let mut rng = stream_rng(seed, stream::PULLS);
        let pull_n = draw_range(&mut rng, c.pull_range_n);
        let times =
            if pull_n > 0.0 { poisson_times(&mut rng, c.pull_rate_hz, c.disturbance_window_s) } else { Vec::new() };
        let pulls = times
            .into_iter()
            .map(|start_s| Pull {
                start_s,
                duration_s: draw_range(&mut rng, c.pull_duration_range_s),
                force_n: direction(&mut rng).map(|u| u * pull_n),
            })
            .collect();

        let mut rng = stream_rng(seed, stream::SENSING);
        let noise_scale = draw_range(&mut rng, c.noise_scale_range);
        let obs_latency_steps = draw_count(&mut rng, c.obs_latency_steps);
        let action_latency_steps = draw_count(&mut rng, c.action_latency_steps);
        // 53 bits: exact as a float and an int64 in every Python info container.
        let noise_seed = rng.next_u64() >> 11;
        Self {
            force_profile,
            impulse_ns,
            impulses,
            pull_n,
            pulls,
            noise_scale,
            obs_latency_steps,
            action_latency_steps,
            noise_seed,
        }
    }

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
    line: VecDeque<[f64; 6]>,
}

impl ActionLine {
    /// A line of `latency` zero actions.
    pub fn new(latency: u32) -> Self {
        Self { line: std::iter::repeat_n([0.0; 6], latency as usize).collect() }
    }

    /// Sends `action`; returns the one that acts now.
    pub fn send(&mut self, action: [f64; 6]) -> [f64; 6] {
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
    fn draws_are_reproducible_and_independent_per_condition() {
        let mut c =
            PinchConfig { force_profile_changes: [1, 3], force_profile_ramp_range_s: [0.0, 0.5], ..Default::default() };
        let a = EpisodeConditions::draw(&c, 7);
        assert_eq!(a, EpisodeConditions::draw(&c, 7));
        assert_ne!(a.force_profile, EpisodeConditions::draw(&c, 8).force_profile);
        assert!((1..=3).contains(&a.force_profile.len()));
        assert!(a.force_profile.windows(2).all(|w| w[0].start_s <= w[1].start_s));
        assert!(a
            .force_profile
            .iter()
            .all(|f| (1.5..=3.5).contains(&f.start_s) && (2.0..=5.0).contains(&f.target_n) && f.ramp_s <= 0.5));
        // Turning disturbances and noise on leaves the force profile as it was.
        c.impulse_rate_hz = 2.0;
        c.impulse_range_ns = [0.01, 0.02];
        c.noise_scale_range = [0.5, 1.0];
        c.obs_latency_steps = [1, 3];
        let b = EpisodeConditions::draw(&c, 7);
        assert_eq!(a.force_profile, b.force_profile);
        assert!(!b.impulses.is_empty() || b.impulse_ns > 0.0);
        for i in &b.impulses {
            let norm = i.impulse_ns.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((norm - b.impulse_ns).abs() < 1e-12 && (1.2..=5.0).contains(&i.time_s));
        }
        assert!((0.5..=1.0).contains(&b.noise_scale) && (1..=3).contains(&b.obs_latency_steps));
        // Defaults: nothing happens.
        let d = EpisodeConditions::draw(&PinchConfig::default(), 7);
        assert!(
            d.force_profile.is_empty()
                && d.impulses.is_empty()
                && d.pulls.is_empty()
                && d.ideal_sensing()
                && d.action_latency_steps == 0
        );
    }

    #[test]
    fn impulses_arrive_at_their_rate() {
        let c = PinchConfig {
            impulse_rate_hz: 4.0,
            impulse_range_ns: [0.01, 0.01],
            disturbance_window_s: [0.0, 100.0],
            ..Default::default()
        };
        let n: usize = (0..50).map(|s| EpisodeConditions::draw(&c, s).impulses.len()).sum();
        // 50 episodes × 100 s × 4 /s = 20 000 expected; Poisson sd ≈ 141.
        assert!((n as f64 - 20_000.0).abs() < 600.0, "{n}");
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

    #[test]
    fn an_action_line_delays_by_its_latency() {
        let mut line = ActionLine::new(2);
        let a = |v: f64| [v; 6];
        assert_eq!(line.send(a(1.0)), a(0.0));
        assert_eq!(line.send(a(2.0)), a(0.0));
        assert_eq!(line.send(a(3.0)), a(1.0));
        assert_eq!(ActionLine::new(0).send(a(5.0)), a(5.0));
    }
}
