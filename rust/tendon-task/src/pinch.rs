//! The pinch task: close the fingertip on an object resting on the thumb pad, press it with a
//! target grip force and keep holding it after its support withdraws. The agent sets Cartesian
//! targets x_d, f_d (a normalised 6-vector) once per policy step; the Cartesian law (31) with
//! tension management (9) runs at 1 kHz below it in [`Sim`].

use std::f64::consts::PI;

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use tendon_core::{CartesianTargets, CoreError, Law, Targets};

use crate::conditions::{draw_shape_index, ActionLine, EpisodeConditions, Sensors};
use crate::config::{PinchConfig, PinchOptions};
use crate::layout::{Field, InfoRecord, InfoValue, InfoVisitor, Layout, ObsSink};
use crate::task::{Task, Transition};
use tendon_sim::params::SimParams;
use tendon_sim::randomize::{draw_range, EpisodeConfig, RandomizationParams};
use tendon_sim::sim::{PlantKind, Readouts, Sim, StepOutput};

/// Names of the reward terms, in the order they are summed.
pub const REWARD_TERMS: [&str; 7] = ["approach", "force", "hold", "saturation", "excess_force", "drop", "in_band"];

/// What is drawn for one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PinchEpisode {
    /// The simulated scene's episode (object, thumb pad, tendon stiffness, plant error, ...).
    pub sim: EpisodeConfig,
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

/// The per-step info of the pinch task.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PinchInfo {
    /// Reward terms in [`REWARD_TERMS`] order; they sum to the reward.
    pub reward_terms: [f64; 7],
    /// Held within the force band for the whole success window.
    pub is_success: bool,
    /// Grip normal force f_n = −f_z [N].
    pub grip_force_n: f64,
    /// Target grip force [N].
    pub target_force_n: f64,
    /// Object displacement since the support withdrew [m] (0 before).
    pub slip_m: f64,
    /// The fingertip touches something.
    pub in_contact: bool,
    /// The object fell (the episode terminates).
    pub object_fell: bool,
    /// Ticks of the step with tension management saturated.
    pub tension_saturated_ticks: i64,
    /// Ticks with the tendon-range flag.
    pub tendon_range_ticks: i64,
    /// Ticks with motor-torque scaling.
    pub torque_scaled_ticks: i64,
    /// Largest tendon force of the step [N].
    pub peak_tendon_force_n: f64,
    /// Magnitude of the impulse applied to the object at the start of the step [N·s].
    pub impulse_ns: f64,
    /// Magnitude of the sustained pull on the object during the step [N].
    pub pull_force_n: f64,
}

const REWARD_KEYS: [&str; 7] = [
    "reward_approach",
    "reward_force",
    "reward_hold",
    "reward_saturation",
    "reward_excess_force",
    "reward_drop",
    "reward_in_band",
];

impl InfoRecord for PinchInfo {
    fn visit(&self, v: &mut dyn InfoVisitor) {
        for (name, value) in REWARD_KEYS.iter().zip(self.reward_terms) {
            v.entry(name, InfoValue::F64(value));
        }
        v.entry("is_success", InfoValue::Bool(self.is_success));
        v.entry("grip_force_n", InfoValue::F64(self.grip_force_n));
        v.entry("target_force_n", InfoValue::F64(self.target_force_n));
        v.entry("slip_m", InfoValue::F64(self.slip_m));
        v.entry("in_contact", InfoValue::Bool(self.in_contact));
        v.entry("object_fell", InfoValue::Bool(self.object_fell));
        v.entry("tension_saturated_ticks", InfoValue::Int(self.tension_saturated_ticks));
        v.entry("tendon_range_ticks", InfoValue::Int(self.tendon_range_ticks));
        v.entry("torque_scaled_ticks", InfoValue::Int(self.torque_scaled_ticks));
        v.entry("peak_tendon_force_n", InfoValue::F64(self.peak_tendon_force_n));
        v.entry("impulse_ns", InfoValue::F64(self.impulse_ns));
        v.entry("pull_force_n", InfoValue::F64(self.pull_force_n));
    }
}

/// Per-episode state of the rules and of the conditions.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
struct State {
    steps: u64,
    /// The last action the agent sent (it may act later: action latency).
    prev_action: [f64; 6],
    /// The actions in flight.
    actions: ActionLine,
    /// Noisy, delayed sensors (None: ideal ones, the observation shows the readouts).
    sensors: Option<Sensors>,
    /// The sustained force on the object now [N].
    pull_n: [f64; 3],
    start_object: [f64; 3],
    /// Where the object was when the support withdrew.
    pinched_at: Option<[f64; 3]>,
    /// Consecutive steps held within the force band.
    streak: u64,
}

/// What a snapshot of a pinch env holds (the layout and derived constants are rebuilt).
#[derive(Serialize, Deserialize)]
struct PinchSnapshot {
    config: PinchConfig,
    sim: Sim,
    episode: PinchEpisode,
    state: State,
    last: Readouts,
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
    seeds: Option<&'a ChaCha8Rng>,
}

/// The pinch task on one rapier finger.
#[derive(Clone)]
pub struct Pinch {
    config: PinchConfig,
    sim: Sim,
    randomization: RandomizationParams,
    layout: Layout,
    pad_top_m: [f64; 3],
    tip_radius_m: f64,
    withdraw_step: u64,
    hold_window: u64,
    episode: PinchEpisode,
    state: State,
    last: Readouts,
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    let (x, y, z) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    (x * x + y * y + z * z).sqrt()
}

impl Pinch {
    /// Validates `config` and `params` and builds the finger at the nominal episode (reset it
    /// before stepping).
    pub fn new(config: PinchConfig, params: SimParams) -> Result<Self, CoreError> {
        config.validate()?;
        let law = Law::Cartesian(config.law()?);
        let sim = Sim::new(params, RandomizationParams::default(), law, PlantKind::Rapier)?;
        let p = sim.params();
        let dt = p.timing.control_dt_s * p.timing.ticks_per_step as f64;
        let randomization = RandomizationParams {
            object_shapes: vec![config.object_shape],
            object_size_m: Some(config.object_size_range_m),
            object_mass_kg: Some(config.object_mass_range_kg),
            object_friction: Some(config.object_friction_range),
            object_offset_m: Some(config.object_offset_range_m),
            tendon_stiffness_scale: Some(config.tendon_stiffness_scale_range),
            object_yaw_rad: Some(config.object_yaw_range_rad),
            thumb_pad_offset_m: Some(config.pad_offset_range_m),
            thumb_pad_tilt_rad: Some(config.pad_tilt_range_rad),
            thumb_pad_friction: Some(config.pad_friction_range),
            plant_routing_radii_scale: Some(config.plant_routing_radii_scale_range),
            plant_tendon_stiffness_scale: Some(config.plant_tendon_stiffness_scale_range),
            plant_pretension_scale: Some(config.plant_pretension_scale_range),
            ..Default::default()
        };
        let mut episode = PinchEpisode {
            sim: EpisodeConfig::nominal(p),
            target_force_n: config.target_force_range_n[0],
            conditions: EpisodeConditions::default(),
        };
        episode.sim.object.shape = config.object_shape;
        let mut task = Self {
            pad_top_m: p.scene.thumb_pad_top_m,
            tip_radius_m: p.scene.tip_pad_radius_m,
            withdraw_step: (config.support_withdraw_time_s / dt).round() as u64,
            hold_window: (config.success_window_s / dt).round() as u64,
            last: sim.readouts(),
            config,
            sim,
            randomization,
            layout: Layout::default(),
            episode: episode.clone(),
            state: State::default(),
        };
        task.reset_to(episode)?;
        let mut layout = Layout::default();
        task.observe(&mut layout);
        task.layout = layout;
        Ok(task)
    }

    /// The whole state as versioned bytes (see [`crate::snapshot`]); with `seeds`, the
    /// episode stream of an [`Episodic`] env. A diverged sim refuses (reset it first).
    pub fn to_snapshot_bytes(&self, seeds: Option<&ChaCha8Rng>) -> Result<Vec<u8>, CoreError> {
        self.sim.check_saveable()?;
        // Borrowed, so that saving copies nothing before serialising.
        let snap = PinchSnapshotRef {
            config: &self.config,
            sim: &self.sim,
            episode: &self.episode,
            state: &self.state,
            last: &self.last,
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
        Ok((task, s.seeds))
    }

    /// The configuration.
    pub fn config(&self) -> &PinchConfig {
        &self.config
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
        let t = &self.sim.params().timing;
        t.control_dt_s * t.ticks_per_step as f64
    }

    /// Steps since reset.
    pub fn steps(&self) -> u64 {
        self.state.steps
    }

    /// The episode drawn from `seed`, with `options` fixing single values.
    pub fn draw(&self, seed: u64, options: &PinchOptions) -> Result<PinchEpisode, CoreError> {
        options.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut sim = self.randomization.sample_with(self.sim.base_params(), &mut rng);
        let mut target = draw_range(&mut rng, self.config.target_force_range_n);
        // The conditions after Pinch-v1's draws, each from its own stream of the seed.
        self.randomization.sample_conditions(&mut sim, seed);
        let shapes = &self.config.object_shapes;
        if !shapes.is_empty() {
            sim.object.shape = shapes[draw_shape_index(seed, shapes.len())];
        }
        let o = &mut sim.object;
        o.shape = options.object_shape.unwrap_or(o.shape);
        o.yaw_rad = options.object_yaw_rad.unwrap_or(o.yaw_rad);
        o.size_m = options.object_size_m.unwrap_or(o.size_m);
        o.mass_kg = options.object_mass_kg.unwrap_or(o.mass_kg);
        o.friction = options.object_friction.unwrap_or(o.friction);
        o.offset_m = options.object_offset_m.unwrap_or(o.offset_m);
        sim.tendon_stiffness_scale = options.tendon_stiffness_scale.unwrap_or(sim.tendon_stiffness_scale);
        target = options.target_force_n.unwrap_or(target);
        Ok(PinchEpisode { sim, target_force_n: target, conditions: EpisodeConditions::draw(&self.config, seed) })
    }

    /// Starts `episode`.
    pub fn reset_to(&mut self, episode: PinchEpisode) -> Result<(), CoreError> {
        self.sim.reset_with(episode.sim)?;
        self.last = self.sim.readouts();
        let e = &episode.conditions;
        self.state = State {
            start_object: self.last.object_position,
            actions: ActionLine::new(e.action_latency_steps),
            sensors: (!e.ideal_sensing()).then(|| Sensors::new(&self.config, e, &self.last)),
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

    /// The Cartesian targets of an action (clipped into [−1, 1]): x_d = c + a·h in the workspace
    /// box, f_d affine from [−1, 1] onto [f_low, f_high], ẋ_d = 0 [m], [N].
    pub fn targets_of(&self, action: &[f64; 6]) -> CartesianTargets {
        let c = &self.config;
        let a = action.map(|v| v.clamp(-1.0, 1.0));
        let x = |k: usize| c.workspace_center_m[k] + a[k] * c.workspace_half_m[k];
        let f = |k: usize| c.force_low_n[k] + (a[3 + k] + 1.0) * 0.5 * (c.force_high_n[k] - c.force_low_n[k]);
        CartesianTargets {
            x_d: Vector3::new(x(0), x(1), x(2)),
            xdot_d: Vector3::zeros(),
            f_d: Vector3::new(f(0), f(1), f(2)),
        }
    }

    /// The action whose targets are `x_d` [m], `f_d` [N] (the inverse of [`Self::targets_of`],
    /// clipped into [−1, 1]).
    pub fn action_of(&self, x_d: [f64; 3], f_d: [f64; 3]) -> [f64; 6] {
        let c = &self.config;
        let mut a = [0.0; 6];
        for k in 0..3 {
            a[k] = (x_d[k] - c.workspace_center_m[k]) / c.workspace_half_m[k];
            a[3 + k] = 2.0 * (f_d[k] - c.force_low_n[k]) / (c.force_high_n[k] - c.force_low_n[k]) - 1.0;
        }
        a.map(|v| v.clamp(-1.0, 1.0))
    }

    /// The rules after a step: reward terms, success, termination.
    fn rules(&mut self, out: &StepOutput) -> (f64, bool, PinchInfo) {
        let fixed = Fixed {
            pad_top_m: self.pad_top_m,
            tip_radius_m: self.tip_radius_m,
            hold_window: self.hold_window,
            dt_s: self.dt_s(),
        };
        rules(&self.config, &fixed, &self.episode, &mut self.state, &self.last, out)
    }
}

/// What the rules need of the scene and the clocks.
struct Fixed {
    pad_top_m: [f64; 3],
    tip_radius_m: f64,
    hold_window: u64,
    /// Policy period [s].
    dt_s: f64,
}

/// The pinch rules after a step (a pure function of the readouts and the rule state).
fn rules(
    c: &PinchConfig,
    fixed: &Fixed,
    episode: &PinchEpisode,
    s: &mut State,
    r: &Readouts,
    out: &StepOutput,
) -> (f64, bool, PinchInfo) {
    let obj = r.object_position;
    if s.pinched_at.is_none() && !r.support_enabled {
        s.pinched_at = Some(obj);
    }
    let f_n = -r.tip_force[2];
    let f_star = episode.target_after(s.steps, fixed.dt_s);
    // Grasp point: the centre of the object's top face lifted by the pad radius.
    let grasp = [obj[0], obj[1], obj[2] + (episode.sim.object.size_m + fixed.tip_radius_m)];
    let d_start = dist(obj, s.start_object);
    let d_tip = dist(r.tip_position, grasp);
    let fell = obj[2] < fixed.pad_top_m[2] - c.fall_below_pad_m || d_start > c.fall_distance_m;
    let slip = s.pinched_at.map_or(0.0, |p| dist(obj, p));
    let held = s.pinched_at.is_some() && !fell && slip < c.slip_limit_m;
    let err = (f_n - f_star).abs() / f_star;
    // In the band that success counts (held, in contact, grip within the tolerance).
    let in_band = held && r.in_contact && err <= c.force_tolerance;
    s.streak = if in_band { s.streak + 1 } else { 0 };
    let ticks = out.ticks.max(1) as f64;
    let terms = [
        -c.w_approach * (d_tip / c.approach_scale_m).min(1.0),
        if r.in_contact { c.w_force * (1.0 - err.min(1.0)) } else { 0.0 },
        // Proportional to the margin left to the slip limit: holding still pays most.
        if held { c.w_hold * (1.0 - slip / c.slip_limit_m) } else { 0.0 },
        -c.w_saturation * 0.5 * (out.tendon_range_ticks as f64 + out.torque_scaled_ticks as f64) / ticks,
        -c.w_excess_force * (f_n - 2.0 * f_star).max(0.0) / f_star,
        if fell { -c.w_drop } else { 0.0 },
        if in_band { c.w_in_band } else { 0.0 },
    ];
    let reward = terms[0] + terms[1] + terms[2] + terms[3] + terms[4] + terms[5] + terms[6];
    let info = PinchInfo {
        reward_terms: terms,
        is_success: s.pinched_at.is_some() && s.streak >= fixed.hold_window,
        grip_force_n: f_n,
        target_force_n: f_star,
        slip_m: slip,
        in_contact: r.in_contact,
        object_fell: fell,
        tension_saturated_ticks: out.tension_saturated_ticks as i64,
        tendon_range_ticks: out.tendon_range_ticks as i64,
        torque_scaled_ticks: out.torque_scaled_ticks as i64,
        peak_tendon_force_n: out.peak_tendon_force_n,
        impulse_ns: 0.0,
        pull_force_n: 0.0,
    };
    (reward, fell, info)
}

impl Task for Pinch {
    type Options = PinchOptions;
    type Info = PinchInfo;

    fn action_len(&self) -> usize {
        6
    }

    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn check_options(&self, options: &PinchOptions) -> Result<(), CoreError> {
        options.validate()
    }

    fn reset(&mut self, episode_seed: u64, options: &PinchOptions) -> Result<(), CoreError> {
        let episode = self.draw(episode_seed, options)?;
        self.reset_to(episode)
    }

    fn step(&mut self, action: &[f64]) -> Transition<PinchInfo> {
        let mut a = [0.0; 6];
        for (slot, v) in a.iter_mut().zip(action) {
            *slot = v.clamp(-1.0, 1.0);
        }
        if self.state.steps == self.withdraw_step {
            self.sim.set_support(false);
        }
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
        let acting = self.state.actions.send(a);
        let targets = Targets::Cartesian(self.targets_of(&acting));
        let (out, error) = match disturbed.and_then(|_| self.sim.step(&targets)) {
            Ok(out) => (out, None),
            // The readouts show the last valid state; no tick of the step counts.
            Err(e) => (
                StepOutput {
                    ticks: 0,
                    tension_saturated_ticks: 0,
                    tendon_range_ticks: 0,
                    torque_scaled_ticks: 0,
                    peak_tendon_force_n: 0.0,
                    trace: None,
                },
                Some(e),
            ),
        };
        self.last = self.sim.readouts();
        if let Some(s) = self.state.sensors.as_mut() {
            s.push(&self.last);
        }
        self.state.steps += 1;
        self.state.prev_action = a;
        let (reward, terminated, mut info) = self.rules(&out);
        let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        info.impulse_ns = impulse.map_or(0.0, norm);
        info.pull_force_n = norm(pull);
        Transition { reward, terminated, info, error }
    }

    fn observe(&self, s: &mut dyn ObsSink) {
        let r = self.sensed();
        let p = self.pad_top_m;
        let rel = [r.object_position[0] - p[0], r.object_position[1] - p[1], r.object_position[2] - p[2]];
        s.field(
            &Field { name: "q", low: -PI, high: PI, unit: "rad", doc: "joint angles (MCP ab/ad, MCP, PIP, DIP)" },
            &r.q,
        );
        s.field(&Field { name: "qdot", low: -100.0, high: 100.0, unit: "rad/s", doc: "joint velocities" }, &r.qdot);
        s.field(
            &Field { name: "tendon_forces", low: 0.0, high: 1000.0, unit: "N", doc: "tendon forces f_t" },
            &r.tendon_forces,
        );
        s.field(
            &Field {
                name: "tip_position",
                low: -0.25,
                high: 0.25,
                unit: "m",
                doc: "fingertip position x (palm frame)",
            },
            &r.tip_position,
        );
        s.field(
            &Field { name: "tip_velocity", low: -10.0, high: 10.0, unit: "m/s", doc: "fingertip velocity ẋ" },
            &r.tip_velocity,
        );
        s.field(
            &Field {
                name: "tip_force",
                low: -200.0,
                high: 200.0,
                unit: "N",
                doc: "measured fingertip contact force (normal + friction, exerted)",
            },
            &r.tip_force,
        );
        s.field(
            &Field {
                name: "object_rel_pad",
                low: -0.5,
                high: 0.5,
                unit: "m",
                doc: "object position relative to the thumb pad's nominal top centre",
            },
            &rel,
        );
        s.field(
            &Field { name: "object_velocity", low: -10.0, high: 10.0, unit: "m/s", doc: "object linear velocity" },
            &r.object_linear_velocity,
        );
        s.field(
            &Field {
                name: "object_orientation",
                low: -1.0,
                high: 1.0,
                unit: "1",
                doc: "object orientation (unit quaternion w, x, y, z)",
            },
            &r.object_orientation,
        );
        s.field(
            &Field {
                name: "target_force",
                low: 0.0,
                high: 10.0,
                unit: "N",
                doc: "the target grip force now (the episode's force profile)",
            },
            &[self.target_force_n()],
        );
        s.field(
            &Field { name: "support", low: 0.0, high: 1.0, unit: "1", doc: "support in place (1) or withdrawn (0)" },
            &[if r.support_enabled { 1.0 } else { 0.0 }],
        );
        s.field(
            &Field { name: "previous_action", low: -1.0, high: 1.0, unit: "1", doc: "previous action" },
            &self.state.prev_action,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn readouts() -> Readouts {
        let mut r = tendon_sim::Sim::new(
            SimParams::default(),
            RandomizationParams::default(),
            Law::Cartesian(tendon_core::CartesianLaw::Generic),
            PlantKind::Rapier,
        )
        .unwrap()
        .readouts();
        r.object_position = [0.047, 0.0, -0.100];
        r.support_enabled = false;
        r.in_contact = true;
        r
    }

    fn step_output(ticks: usize, range: usize, scaled: usize) -> StepOutput {
        StepOutput {
            ticks,
            tension_saturated_ticks: 0,
            tendon_range_ticks: range,
            torque_scaled_ticks: scaled,
            peak_tendon_force_n: 42.0,
            trace: None,
        }
    }

    #[test]
    fn a_hand_computed_step_of_the_rules() {
        let c = PinchConfig::default();
        let fixed = Fixed { pad_top_m: [0.047, 0.0, -0.112], tip_radius_m: 0.009, hold_window: 2, dt_s: 0.02 };
        let mut episode = PinchEpisode {
            sim: EpisodeConfig::nominal(&SimParams::default()),
            target_force_n: 4.0,
            conditions: EpisodeConditions::default(),
        };
        episode.sim.object.size_m = 0.012;
        // Pinched 1 mm higher than the object is now; the fingertip 1 cm from the grasp point
        // (object top + pad radius = −0.079), pressing 5 N (25 % above the 4 N target).
        let mut s = State {
            steps: 60,
            start_object: [0.047, 0.0, -0.099],
            pinched_at: Some([0.047, 0.0, -0.099]),
            ..State::default()
        };
        let mut r = readouts();
        r.tip_position = [0.047, 0.01, -0.079];
        r.tip_force = [0.3, 0.0, -5.0];
        let (reward, fell, info) = rules(&c, &fixed, &episode, &mut s, &r, &step_output(20, 4, 2));
        let expected =
            [-0.5 * 0.5, 1.0 * (1.0 - 0.25), 1.0 * (1.0 - 0.001 / 0.005), -0.5 * 0.5 * 6.0 / 20.0, 0.0, 0.0, 0.0];
        for (k, (got, want)) in info.reward_terms.iter().zip(expected).enumerate() {
            assert!((got - want).abs() < 1e-12, "term {} = {got}, expected {want}", REWARD_TERMS[k]);
        }
        assert!((reward - expected.iter().sum::<f64>()).abs() < 1e-12);
        assert!(!fell && !info.object_fell && !info.is_success);
        assert_eq!(
            (info.grip_force_n, info.target_force_n, info.tendon_range_ticks, info.peak_tendon_force_n),
            (5.0, 4.0, 4, 42.0)
        );
        assert!((info.slip_m - 0.001).abs() < 1e-12);
        assert_eq!(s.streak, 0, "25 % off the target is outside the ±20 % band");
        // Within the band for hold_window steps: success; the excess-force term stays 0 below 2f*.
        r.tip_force = [0.0, 0.0, -4.5];
        rules(&c, &fixed, &episode, &mut s, &r, &step_output(20, 0, 0));
        let (_, _, info) = rules(&c, &fixed, &episode, &mut s, &r, &step_output(20, 0, 0));
        assert!(info.is_success && s.streak == 2);
        assert_eq!(info.reward_terms[6], 0.0, "the in-band bonus is off by default");
        // With an in-band bonus of 2: paid in the band (4.5 N), not outside it (5 N).
        let bonus = PinchConfig { w_in_band: 2.0, ..c.clone() };
        let (reward, _, info) = rules(&bonus, &fixed, &episode, &mut s, &r, &step_output(20, 0, 0));
        assert_eq!(info.reward_terms[6], 2.0);
        assert!((reward - info.reward_terms.iter().sum::<f64>()).abs() < 1e-12);
        r.tip_force = [0.0, 0.0, -5.0];
        let (_, _, info) = rules(&bonus, &fixed, &episode, &mut s, &r, &step_output(20, 0, 0));
        assert_eq!((info.reward_terms[6], s.streak), (0.0, 0));
        // Pressing 10 N: excess force −0.5·(10 − 8)/4.
        r.tip_force = [0.0, 0.0, -10.0];
        let (_, _, info) = rules(&c, &fixed, &episode, &mut s, &r, &step_output(20, 0, 0));
        assert!((info.reward_terms[4] + 0.5 * 2.0 / 4.0).abs() < 1e-12 && !info.is_success);
    }

    #[test]
    fn a_fallen_object_terminates_with_the_drop_penalty() {
        let c = PinchConfig::default();
        let fixed = Fixed { pad_top_m: [0.047, 0.0, -0.112], tip_radius_m: 0.009, hold_window: 50, dt_s: 0.02 };
        let episode = PinchEpisode {
            sim: EpisodeConfig::nominal(&SimParams::default()),
            target_force_n: 3.0,
            conditions: EpisodeConditions::default(),
        };
        let mut s =
            State { start_object: [0.047, 0.0, -0.100], pinched_at: Some([0.047, 0.0, -0.100]), ..State::default() };
        let mut r = readouts();
        r.object_position = [0.047, -0.031, -0.100]; // 3.1 cm down along gravity
        r.in_contact = false;
        let (reward, fell, info) = rules(&c, &fixed, &episode, &mut s, &r, &step_output(20, 0, 0));
        assert!(fell && info.object_fell);
        assert_eq!(info.reward_terms[5], -10.0);
        assert_eq!(info.reward_terms[2], 0.0, "a fallen object is not held");
        assert!(reward <= -10.0);
    }

    #[test]
    fn the_action_map_and_its_inverse_agree() {
        let task = Pinch::new(PinchConfig::default(), SimParams::default()).unwrap();
        let a = [0.3, -0.7, 1.0, -1.0, 0.25, 0.9];
        let t = task.targets_of(&a);
        let back = task.action_of([t.x_d.x, t.x_d.y, t.x_d.z], [t.f_d.x, t.f_d.y, t.f_d.z]);
        for (x, y) in a.iter().zip(back) {
            assert!((x - y).abs() < 1e-12);
        }
        assert_eq!(task.targets_of(&[-5.0; 6]).f_d, Vector3::new(-2.0, -2.0, -8.0), "actions are clipped into [-1, 1]");
        assert_eq!(task.layout().len(), 35 + 8);
    }
}
