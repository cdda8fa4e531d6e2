//! The pinch task: close the fingertip on an object resting on the thumb pad, press it with a
//! target grip force and keep holding it after its support withdraws. The agent sets Cartesian
//! targets x_d, f_d (a normalised action) once per policy step, and the Cartesian stiffness kcp
//! of eq. (27) too if the config gives a stiffness range; the Cartesian law (31) with tension
//! management (9) runs at 1 kHz below it in [`Sim`].
//!
//! The task is its spec ([`PinchSpec`]), one world, the current [`PinchEpisode`] and the rules'
//! state: `reset` draws the episode ([`crate::draw`]), `step` applies the conditions and the
//! action, steps the world and applies the [`crate::rules`], `observe` writes the observation
//! of [`crate::spec::OBSERVATION`].

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use tendon_core::{CoreError, Law, Targets};
use tendon_sim::{PlantKind, Readouts, Sim, SimParams, StepOutput};

use crate::config::{PinchConfig, PinchOptions};
use crate::episode::{EpisodeConditions, PinchEpisode};
use crate::layout::{Layout, ObsSink};
use crate::rules::{rules, PinchInfo, State};
use crate::sensors::{ActionLine, Sensors};
use crate::spec::{Obs, PinchSpec, MAX_ACTION_LEN, OBSERVATION};
use crate::task::{Task, Transition};

/// What a snapshot of a pinch env holds (the spec is rebuilt from the config).
#[derive(Serialize, Deserialize)]
struct PinchSnapshot {
    config: PinchConfig,
    sim: Sim,
    episode: PinchEpisode,
    state: State,
    last: Readouts,
    privileged: bool,
    seeds: Option<ChaCha8Rng>,
}

/// [`PinchSnapshot`] by reference, for saving (the same serialised shape).
#[derive(Serialize)]
struct PinchSnapshotRef<'a> {
    config: &'a PinchConfig,
    sim: &'a Sim,
    episode: &'a PinchEpisode,
    state: &'a State,
    last: &'a Readouts,
    privileged: bool,
    seeds: Option<&'a ChaCha8Rng>,
}

/// The pinch task on one rapier finger.
#[derive(Clone)]
pub struct Pinch {
    spec: PinchSpec,
    sim: Sim,
    episode: PinchEpisode,
    state: State,
    last: Readouts,
    /// Whether the observation is followed by the privileged block ([`crate::privileged`]).
    privileged: bool,
}

impl Pinch {
    /// Validates `config` and `params` and builds the finger at the nominal episode (reset it
    /// before stepping).
    pub fn new(config: PinchConfig, params: SimParams) -> Result<Self, CoreError> {
        let spec = PinchSpec::new(config, &params)?;
        let law = Law::Cartesian(spec.config().law()?);
        let sim = Sim::new(params, law, PlantKind::Rapier)?;
        let mut scene = *spec.nominal_scene();
        scene.object.shape = spec.config().object_shape;
        let episode = PinchEpisode {
            scene,
            target_force_n: spec.config().target_force_range_n[0],
            conditions: EpisodeConditions::default(),
        };
        let mut task = Self {
            spec,
            last: sim.readouts(),
            sim,
            episode: episode.clone(),
            state: State::default(),
            privileged: false,
        };
        task.reset_to(episode)?;
        Ok(task)
    }

    /// The whole state as versioned bytes (see [`tendon_sim::snapshot`]); with `seeds`, the
    /// episode stream of an [`crate::Episodic`] env. A diverged sim refuses (reset it first).
    pub fn to_snapshot_bytes(&self, seeds: Option<&ChaCha8Rng>) -> Result<Vec<u8>, CoreError> {
        self.sim.check_saveable()?;
        // Borrowed, so that saving copies nothing before serialising.
        let snap = PinchSnapshotRef {
            config: self.spec.config(),
            sim: &self.sim,
            episode: &self.episode,
            state: &self.state,
            last: &self.last,
            privileged: self.privileged,
            seeds,
        };
        tendon_sim::snapshot::to_bytes("Pinch", &snap)
    }

    /// A task (and its seed stream) from [`Self::to_snapshot_bytes`]; it continues bit-identically.
    pub fn from_snapshot_bytes(bytes: &[u8]) -> Result<(Self, Option<ChaCha8Rng>), CoreError> {
        let s: PinchSnapshot = tendon_sim::snapshot::from_bytes("Pinch", bytes)?;
        let mut task = Self::new(s.config, s.sim.base_params().clone())?;
        task.sim = s.sim;
        task.episode = s.episode;
        task.state = s.state;
        task.last = s.last;
        task.privileged = s.privileged;
        Ok((task, s.seeds))
    }

    /// This task observing the privileged block after its observation (`true`: rows of
    /// [`PinchSpec::combined_layout`]) or the observation alone (`false`, the default).
    pub fn with_privileged(mut self, on: bool) -> Self {
        self.privileged = on;
        self
    }

    /// Whether the observation is followed by the privileged block.
    pub fn observes_privileged(&self) -> bool {
        self.privileged
    }

    /// The spec.
    pub fn spec(&self) -> &PinchSpec {
        &self.spec
    }

    /// The configuration.
    pub fn config(&self) -> &PinchConfig {
        self.spec.config()
    }

    /// The simulation (read-only: for readouts, rendering, inspection).
    pub fn sim(&self) -> &Sim {
        &self.sim
    }

    /// The current episode.
    pub fn episode(&self) -> &PinchEpisode {
        &self.episode
    }

    /// The readouts after the last reset or step.
    pub fn readouts(&self) -> &Readouts {
        &self.last
    }

    /// Policy period [s].
    pub fn dt_s(&self) -> f64 {
        self.spec.dt_s()
    }

    /// Steps since reset.
    pub fn steps(&self) -> u64 {
        self.state.steps
    }

    /// The episode drawn from `seed`, with `options` fixing single values.
    pub fn draw(&self, seed: u64, options: &PinchOptions) -> Result<PinchEpisode, CoreError> {
        options.validate()?;
        Ok(crate::draw::episode(self.spec.config(), self.spec.nominal_scene(), seed, options))
    }

    /// Starts `episode`.
    pub fn reset_to(&mut self, episode: PinchEpisode) -> Result<(), CoreError> {
        self.sim.reset_with(episode.scene)?;
        self.last = self.sim.readouts();
        let e = &episode.conditions;
        self.state = State {
            start_object: self.last.object_position,
            actions: ActionLine::new(e.action_latency_steps),
            sensors: (!e.ideal_sensing()).then(|| Sensors::new(self.spec.config(), e, &self.last)),
            ..State::default()
        };
        self.episode = episode;
        Ok(())
    }

    /// The target grip force now (the force profile at the current time) [N].
    pub fn target_force_n(&self) -> f64 {
        self.episode.target_after(self.state.steps, self.dt_s())
    }

    /// What the sensors show now (the readouts themselves with ideal sensors).
    pub fn sensed(&self) -> &Readouts {
        self.state.sensors.as_ref().map_or(&self.last, Sensors::observed)
    }

    /// Writes the observation's fields from the readouts `r` (sensed or true).
    fn write_observation(&self, r: &Readouts, s: &mut dyn ObsSink) {
        let p = self.spec.pad_top_m();
        for (obs, field) in &OBSERVATION {
            match obs {
                Obs::Q => s.field(field, &r.q),
                Obs::Qdot => s.field(field, &r.qdot),
                Obs::TendonForces => s.field(field, &r.tendon_forces),
                Obs::TipPosition => s.field(field, &r.tip_position),
                Obs::TipVelocity => s.field(field, &r.tip_velocity),
                Obs::TipForce => s.field(field, &r.tip_force),
                Obs::ObjectRelPad => s.field(field, &std::array::from_fn::<f64, 3, _>(|k| r.object_position[k] - p[k])),
                Obs::ObjectVelocity => s.field(field, &r.object_linear_velocity),
                Obs::ObjectOrientation => s.field(field, &r.object_orientation),
                Obs::TargetForce => s.field(field, &[self.target_force_n()]),
                Obs::Support => s.field(field, &[if r.support_enabled { 1.0 } else { 0.0 }]),
                Obs::PreviousAction => s.field(field, &self.state.prev_action[..self.spec.action_len()]),
            }
        }
    }

    /// Writes the privileged block: the true observation, then [`crate::privileged::PRIVILEGED`].
    pub fn observe_privileged(&self, s: &mut dyn ObsSink) {
        self.write_observation(&self.last, s);
        crate::privileged::write(&self.spec, &self.episode, self.state.steps, &self.last, s);
    }

    /// Applies the disturbances acting over this step; returns the impulse and the pull.
    fn disturb(&mut self) -> (Option<[f64; 3]>, [f64; 3], Result<(), CoreError>) {
        // Disturbances act over the step [t0, t1).
        let t0 = self.state.steps as f64 * self.dt_s();
        let t1 = t0 + self.dt_s();
        let impulse = self.episode.conditions.impulse_in(t0, t1);
        let mut disturbed = Ok(());
        if let Some(j) = impulse {
            disturbed = self.sim.apply_object_impulse(j);
        }
        let pull = self.episode.conditions.pull_in(t0, t1);
        if pull != self.state.pull_n && disturbed.is_ok() {
            disturbed = self.sim.set_object_force(pull);
            self.state.pull_n = pull;
        }
        (impulse, pull, disturbed)
    }
}

impl Task for Pinch {
    type Options = PinchOptions;
    type Info = PinchInfo;

    fn action_len(&self) -> usize {
        self.spec.action_len()
    }

    fn layout(&self) -> &Layout {
        if self.privileged {
            self.spec.combined_layout()
        } else {
            self.spec.layout()
        }
    }

    fn check_options(&self, options: &PinchOptions) -> Result<(), CoreError> {
        options.validate()
    }

    fn reset(&mut self, episode_seed: u64, options: &PinchOptions) -> Result<(), CoreError> {
        let episode = self.draw(episode_seed, options)?;
        self.reset_to(episode)
    }

    fn step(&mut self, action: &[f64]) -> Transition<PinchInfo> {
        let mut a = [0.0; MAX_ACTION_LEN];
        for (slot, v) in a[..self.spec.action_len()].iter_mut().zip(action) {
            *slot = v.clamp(-1.0, 1.0);
        }
        if self.state.steps == self.spec.withdraw_step() {
            self.sim.set_support(false);
        }
        let (impulse, pull, disturbed) = self.disturb();
        let acting = self.state.actions.send(a);
        let targets = Targets::Cartesian(self.spec.targets_of(&std::array::from_fn(|k| acting[k])));
        let stiffness = self.spec.stiffness_of(&acting);
        let stepped = disturbed
            .and_then(|_| stiffness.map_or(Ok(()), |kcp| self.sim.set_cartesian_stiffness(kcp)))
            .and_then(|_| self.sim.step(&targets));
        let (out, error) = match stepped {
            Ok(out) => (out, None),
            // The readouts show the last valid state; no tick of the step counts.
            Err(e) => (StepOutput::NO_TICKS, Some(e)),
        };
        self.last = self.sim.readouts();
        if let Some(s) = self.state.sensors.as_mut() {
            s.push(&self.last);
        }
        self.state.steps += 1;
        self.state.prev_action = a;
        let (reward, terminated, mut info) = rules(&self.spec, &self.episode, &mut self.state, &self.last, &out);
        let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        info.impulse_ns = impulse.map_or(0.0, norm);
        info.pull_force_n = norm(pull);
        Transition { reward, terminated, info, error }
    }

    fn observe(&self, s: &mut dyn ObsSink) {
        self.write_observation(self.sensed(), s);
        if self.privileged {
            self.observe_privileged(s);
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::spec::TARGET_ACTION_LEN;

    #[test]
    fn the_action_map_and_its_inverse_agree() {
        let task = Pinch::new(PinchConfig::default(), SimParams::default()).unwrap();
        let a = [0.3, -0.7, 1.0, -1.0, 0.25, 0.9];
        let t = task.spec().targets_of(&a);
        let back = task.spec().action_of([t.x_d.x, t.x_d.y, t.x_d.z], [t.f_d.x, t.f_d.y, t.f_d.z], None);
        for (x, y) in a.iter().zip(back) {
            assert!((x - y).abs() < 1e-12);
        }
        assert_eq!(
            task.spec().targets_of(&[-5.0; TARGET_ACTION_LEN]).f_d,
            Vector3::new(-2.0, -2.0, -8.0),
            "actions are clipped into [-1, 1]"
        );
        assert_eq!(task.layout().len(), 35 + 8);
        assert_eq!((task.action_len(), back[TARGET_ACTION_LEN]), (6, 0.0), "no stiffness component by default");
    }

    #[test]
    fn a_stiffness_range_adds_a_seventh_component_mapped_log_uniformly() {
        let config = PinchConfig { stiffness_range_n_per_m: Some([150.0, 3000.0]), ..PinchConfig::default() };
        let task = Pinch::new(config, SimParams::default()).unwrap();
        let spec = task.spec();
        assert_eq!((task.action_len(), task.layout().len()), (7, 35 + 8 + 1));
        let with = |a7: f64| std::array::from_fn(|k| if k == TARGET_ACTION_LEN { a7 } else { 0.0 });
        let kcp = |a7: f64| spec.stiffness_of(&with(a7)).unwrap();
        assert!((kcp(-1.0) - 150.0).abs() < 1e-9 && (kcp(1.0) - 3000.0).abs() < 1e-9);
        assert!((kcp(0.0) - (150.0_f64 * 3000.0).sqrt()).abs() < 1e-9, "a = 0 is the geometric mean");
        assert_eq!(kcp(7.0), kcp(1.0), "clipped into [-1, 1]");
        for k in [150.0, 600.0, 1333.0, 3000.0] {
            let a = spec.action_of([0.047, 0.0, -0.08], [0.0, 0.0, -3.0], Some(k));
            assert!((spec.stiffness_of(&a).unwrap() - k).abs() < 1e-9 * k, "{k} N/m round trip");
        }
        let nominal = spec.action_of([0.047, 0.0, -0.08], [0.0, 0.0, -3.0], None);
        assert!((spec.stiffness_of(&nominal).unwrap() - 1333.0).abs() < 1e-9, "None: the sim's kcp");
    }

    #[test]
    fn the_layout_of_the_spec_is_what_observe_writes() {
        struct Record(Layout);
        impl ObsSink for Record {
            fn field(&mut self, field: &crate::layout::Field, values: &[f64]) {
                self.0.push(*field, values.len());
            }
        }
        let task = Pinch::new(PinchConfig::default(), SimParams::default()).unwrap();
        let mut written = Record(Layout::default());
        task.observe(&mut written);
        assert_eq!(&written.0, task.layout());
    }
}
