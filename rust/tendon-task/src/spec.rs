//! The pinch task's spec, from its config and the sim's parameters alone (no world is built):
//! the observation layout, the info record, the action and its map onto x_d / f_d, the clocks,
//! the episode length and the reward terms. Python builds its spaces, docs and constants from it.

use std::f64::consts::PI;

use nalgebra::Vector3;
use tendon_core::{CartesianTargets, CoreError, JOINTS};
use tendon_sim::{EpisodeScene, SimParams};

use crate::config::PinchConfig;
use crate::layout::{Field, Layout};

/// Length of an action's Cartesian part: x_d (3) then f_d (3), each normalised to [−1, 1].
pub const TARGET_ACTION_LEN: usize = 6;

/// Length of the longest action: the Cartesian part, then the stiffness component that a config
/// with a stiffness range adds ([`PinchConfig::stiffness_range_n_per_m`]).
pub const MAX_ACTION_LEN: usize = TARGET_ACTION_LEN + 1;

/// One field of the observation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Obs {
    /// Joint angles.
    Q,
    /// Joint velocities.
    Qdot,
    /// Tendon forces (one per tendon).
    TendonForces,
    /// Fingertip position.
    TipPosition,
    /// Fingertip velocity.
    TipVelocity,
    /// Measured fingertip contact force.
    TipForce,
    /// Object position relative to the thumb pad's nominal top centre.
    ObjectRelPad,
    /// Object linear velocity.
    ObjectVelocity,
    /// Object orientation.
    ObjectOrientation,
    /// The target grip force now.
    TargetForce,
    /// Support in place or withdrawn.
    Support,
    /// The previous action.
    PreviousAction,
}

impl Obs {
    /// Number of entries with `tendons` tendons and actions of `action_len` components.
    pub fn len(self, tendons: usize, action_len: usize) -> usize {
        match self {
            Obs::Q | Obs::Qdot => JOINTS,
            Obs::TendonForces => tendons,
            Obs::TipPosition | Obs::TipVelocity | Obs::TipForce | Obs::ObjectRelPad | Obs::ObjectVelocity => 3,
            Obs::ObjectOrientation => 4,
            Obs::TargetForce | Obs::Support => 1,
            Obs::PreviousAction => action_len,
        }
    }
}

const fn f(name: &'static str, low: f64, high: f64, unit: &'static str, doc: &'static str) -> Field {
    Field { name, low, high, unit, doc }
}

/// The observation, in order: each field and its name, bounds, unit and meaning.
pub const OBSERVATION: [(Obs, Field); 12] = [
    (Obs::Q, f("q", -PI, PI, "rad", "joint angles (MCP ab/ad, MCP, PIP, DIP)")),
    (Obs::Qdot, f("qdot", -100.0, 100.0, "rad/s", "joint velocities")),
    (Obs::TendonForces, f("tendon_forces", 0.0, 1000.0, "N", "tendon forces f_t")),
    (Obs::TipPosition, f("tip_position", -0.25, 0.25, "m", "fingertip position x (palm frame)")),
    (Obs::TipVelocity, f("tip_velocity", -10.0, 10.0, "m/s", "fingertip velocity ẋ")),
    (
        Obs::TipForce,
        f("tip_force", -200.0, 200.0, "N", "measured fingertip contact force (normal + friction, exerted)"),
    ),
    (
        Obs::ObjectRelPad,
        f("object_rel_pad", -0.5, 0.5, "m", "object position relative to the thumb pad's nominal top centre"),
    ),
    (Obs::ObjectVelocity, f("object_velocity", -10.0, 10.0, "m/s", "object linear velocity")),
    (
        Obs::ObjectOrientation,
        f("object_orientation", -1.0, 1.0, "1", "object orientation (unit quaternion w, x, y, z)"),
    ),
    (Obs::TargetForce, f("target_force", 0.0, 10.0, "N", "the target grip force now (the episode's force profile)")),
    (Obs::Support, f("support", 0.0, 1.0, "1", "support in place (1) or withdrawn (0)")),
    (Obs::PreviousAction, f("previous_action", -1.0, 1.0, "1", "previous action")),
];

/// A reward term: its name, the config field of its weight, its info key and what it pays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RewardTerm {
    /// Name.
    pub name: &'static str,
    /// The `PinchConfig` field holding its weight w.
    pub weight: &'static str,
    /// Its key in the step info.
    pub info: &'static str,
    /// Its value per step.
    pub doc: &'static str,
}

const fn term(name: &'static str, weight: &'static str, info: &'static str, doc: &'static str) -> RewardTerm {
    RewardTerm { name, weight, info, doc }
}

/// The reward terms, in the order they are summed (the reward is their sum).
pub const REWARD_TERMS: [RewardTerm; 7] = [
    term("approach", "w_approach", "reward_approach", "−w·min(‖x − grasp point‖ / `approach_scale_m`, 1), grasp point = centre of the object's top face lifted by the pad radius"),
    term("force", "w_force", "reward_force", "w·(1 − min(|f_n − f*| / f*, 1)) while in contact; f_n = −f_z is the grip normal force"),
    term("hold", "w_hold", "reward_hold", "w·(1 − slip / `slip_limit_m`) while the support is withdrawn and the object is held (slip below the limit)"),
    term("saturation", "w_saturation", "reward_saturation", "−w·(fraction of ticks with the tendon-range flag + fraction with motor-torque scaling) / 2"),
    term("excess_force", "w_excess_force", "reward_excess_force", "−w·max(0, f_n − 2f*) / f*"),
    term("drop", "w_drop", "reward_drop", "−w once, when the episode terminates because the object fell"),
    term("in_band", "w_in_band", "reward_in_band", "w while in the success band: held, in contact and |f_n − f*| ≤ `force_tolerance`·f* (w = 0 by default)"),
];

/// The spec of a pinch task (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct PinchSpec {
    config: PinchConfig,
    layout: Layout,
    privileged: Layout,
    combined: Layout,
    tendons: usize,
    control_dt_s: f64,
    ticks_per_step: usize,
    nominal: EpisodeScene,
    pad_top_m: [f64; 3],
    tip_radius_m: f64,
    nominal_stiffness_n_per_m: f64,
}

fn action_len(c: &PinchConfig) -> usize {
    TARGET_ACTION_LEN + usize::from(c.stiffness_range_n_per_m.is_some())
}

impl PinchSpec {
    /// Validates `config` and `params`; builds no world.
    pub fn new(config: PinchConfig, params: &SimParams) -> Result<Self, CoreError> {
        config.validate()?;
        params.validate()?;
        let tendons = params.core.routing()?.tendons();
        let mut layout = Layout::default();
        for (obs, field) in &OBSERVATION {
            layout.push(*field, obs.len(tendons, action_len(&config)));
        }
        let t = &params.timing;
        // The privileged block starts with the true observation, in the observation's layout.
        let mut privileged = layout.clone();
        let ahead = crate::privileged::ahead_steps(t.control_dt_s * t.ticks_per_step as f64);
        for (p, field) in &crate::privileged::PRIVILEGED {
            privileged.push(*field, p.len(ahead));
        }
        let mut combined = layout.clone();
        for f in privileged.fields() {
            combined.push(f.field, f.len);
        }
        Ok(Self {
            config,
            layout,
            privileged,
            combined,
            tendons,
            control_dt_s: t.control_dt_s,
            ticks_per_step: t.ticks_per_step,
            nominal: EpisodeScene::nominal(params),
            pad_top_m: params.scene.thumb_pad_top_m,
            tip_radius_m: params.scene.tip_pad_radius_m,
            nominal_stiffness_n_per_m: params.core.cartesian.kcp_n_per_m,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PinchConfig {
        &self.config
    }

    /// The observation layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The privileged block's layout: the true observation (the observation's fields, noise-
    /// and latency-free), then [`crate::privileged::PRIVILEGED`].
    pub fn privileged_layout(&self) -> &Layout {
        &self.privileged
    }

    /// The observation followed by the privileged block: one row of an env that observes both.
    pub fn combined_layout(&self) -> &Layout {
        &self.combined
    }

    /// Number of tendons m.
    pub fn tendons(&self) -> usize {
        self.tendons
    }

    /// Control ticks per policy step.
    pub fn ticks_per_step(&self) -> usize {
        self.ticks_per_step
    }

    /// Policy period [s].
    pub fn dt_s(&self) -> f64 {
        self.control_dt_s * self.ticks_per_step as f64
    }

    /// Episode length [policy steps] (Gymnasium's TimeLimit).
    pub fn max_episode_steps(&self) -> u64 {
        self.config.max_episode_steps
    }

    /// The step at which the support withdraws.
    pub fn withdraw_step(&self) -> u64 {
        (self.config.support_withdraw_time_s / self.dt_s()).round() as u64
    }

    /// Steps in the success window.
    pub fn hold_window(&self) -> u64 {
        (self.config.success_window_s / self.dt_s()).round() as u64
    }

    /// The scene without randomisation (what the config's ranges vary).
    pub fn nominal_scene(&self) -> &EpisodeScene {
        &self.nominal
    }

    /// The thumb pad's nominal top centre [m], palm frame (the origin of `object_rel_pad`).
    pub fn pad_top_m(&self) -> [f64; 3] {
        self.pad_top_m
    }

    /// Radius of the fingertip pad, a sphere centred on the endpoint x [m].
    pub fn tip_radius_m(&self) -> f64 {
        self.tip_radius_m
    }

    /// Number of action components: 6 (x_d, f_d), or 7 with a stiffness range (then kcp).
    pub fn action_len(&self) -> usize {
        action_len(&self.config)
    }

    /// Bounds of every action component: [−1, 1].
    pub fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![-1.0; self.action_len()], vec![1.0; self.action_len()])
    }

    /// The Cartesian stiffness kcp of eq. (27) without a stiffness action: the sim parameters'
    /// `core.cartesian.kcp_n_per_m` [N/m].
    pub fn nominal_stiffness_n_per_m(&self) -> f64 {
        self.nominal_stiffness_n_per_m
    }

    /// The Cartesian targets of an action's first six components (clipped into [−1, 1]):
    /// x_d = c + a·h in the workspace box, f_d affine from [−1, 1] onto [f_low, f_high], ẋ_d = 0
    /// [m], [N].
    pub fn targets_of(&self, action: &[f64; TARGET_ACTION_LEN]) -> CartesianTargets {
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

    /// The stiffness kcp of eq. (27) that an action's seventh component a sets: log-uniform over
    /// the stiffness range [lo, hi], kcp = lo·(hi/lo)^((a + 1)/2) (a clipped into [−1, 1], so
    /// a = 0 is the geometric mean); None without a stiffness range [N/m].
    pub fn stiffness_of(&self, action: &[f64; MAX_ACTION_LEN]) -> Option<f64> {
        let [lo, hi] = self.config.stiffness_range_n_per_m?;
        let a = action[TARGET_ACTION_LEN].clamp(-1.0, 1.0);
        Some(lo * (hi / lo).powf(0.5 * (a + 1.0)))
    }

    /// The action component that sets the stiffness `kcp_n_per_m` (the inverse of
    /// [`Self::stiffness_of`], clipped into [−1, 1]; 0 for a range of one value); None without a
    /// stiffness range.
    pub fn stiffness_action_of(&self, kcp_n_per_m: f64) -> Option<f64> {
        let [lo, hi] = self.config.stiffness_range_n_per_m?;
        if hi <= lo {
            return Some(0.0);
        }
        Some((2.0 * (kcp_n_per_m / lo).ln() / (hi / lo).ln() - 1.0).clamp(-1.0, 1.0))
    }

    /// The action whose targets are `x_d` [m], `f_d` [N] (the inverse of [`Self::targets_of`],
    /// clipped into [−1, 1]) and, with a stiffness range, whose stiffness is `kcp_n_per_m`
    /// (None: the nominal one) [N/m]; its first [`Self::action_len`] components are the action.
    pub fn action_of(&self, x_d: [f64; 3], f_d: [f64; 3], kcp_n_per_m: Option<f64>) -> [f64; MAX_ACTION_LEN] {
        let c = &self.config;
        let mut a = [0.0; MAX_ACTION_LEN];
        for k in 0..3 {
            a[k] = (x_d[k] - c.workspace_center_m[k]) / c.workspace_half_m[k];
            a[3 + k] = 2.0 * (f_d[k] - c.force_low_n[k]) / (c.force_high_n[k] - c.force_low_n[k]) - 1.0;
        }
        let kcp = kcp_n_per_m.unwrap_or(self.nominal_stiffness_n_per_m);
        a[TARGET_ACTION_LEN] = self.stiffness_action_of(kcp).unwrap_or(0.0);
        a.map(|v| v.clamp(-1.0, 1.0))
    }
}
