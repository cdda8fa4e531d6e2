//! `PinchConfig`: every parameter of the pinch task, with its default, unit and valid range, in
//! one place. Python's keyword arguments, the TOML file and `reset` options all go through it.

use serde::{Deserialize, Serialize};
pub use tendon_core::check::Range;
use tendon_core::check::{check_count, check_in, check_non_negative, check_positive, check_range, invalid};
use tendon_core::{CartesianLaw, CoreError};
use tendon_sim::params::ObjectShape;

use crate::spec::REWARD_TERMS;

/// Limits that every drawn episode value (its range in the config, or a `reset` option) must
/// lie in: the scene's physically sensible envelope.
pub mod limits {
    use super::Range;
    /// Object radius / half-extent [m].
    pub const OBJECT_SIZE_M: Range = [0.003, 0.02];
    /// Object mass [kg].
    pub const OBJECT_MASS_KG: Range = [1e-4, 1.0];
    /// Object friction coefficient [1].
    pub const OBJECT_FRICTION: Range = [0.01, 3.0];
    /// Object start offset on the pad, each of x and y [m].
    pub const OBJECT_OFFSET_M: Range = [-0.01, 0.01];
    /// Target grip force [N] (inside the action's force box, whose −z end is 8 N).
    pub const TARGET_FORCE_N: Range = [0.1, 8.0];
    /// Scale of the tendon stiffness [1].
    pub const TENDON_STIFFNESS_SCALE: Range = [0.1, 10.0];
    /// Object yaw about the pinch axis (palm z) [rad].
    pub const OBJECT_YAW_RAD: Range = [-std::f64::consts::PI, std::f64::consts::PI];
    /// Thumb pad position jitter, each of x, y, z [m].
    pub const PAD_OFFSET_M: Range = [-0.005, 0.005];
    /// Thumb pad tilt about palm x and about palm y [rad].
    pub const PAD_TILT_RAD: Range = [-0.3, 0.3];
    /// Thumb pad friction coefficient [1].
    pub const PAD_FRICTION: Range = [0.01, 3.0];
    /// Target changes of a force profile [1].
    pub const FORCE_CHANGES: [u32; 2] = [0, 10];
    /// Times of the profile's changes and of disturbances [s].
    pub const EPISODE_TIME_S: Range = [0.0, 1e4];
    /// Ramp duration of a profile change [s].
    pub const RAMP_S: Range = [0.0, 5.0];
    /// Mean rate of random events (impulses, pulls) [1/s].
    pub const EVENT_RATE_HZ: Range = [0.0, 50.0];
    /// Impulse magnitude [N·s] (0.1 N·s gives a 30 g object 3.3 m/s).
    pub const IMPULSE_NS: Range = [0.0, 0.1];
    /// Sustained pull magnitude [N].
    pub const PULL_N: Range = [0.0, 20.0];
    /// Sustained pull duration [s].
    pub const PULL_S: Range = [0.0, 5.0];
    /// Scale of the sensor noise standard deviations [1].
    pub const NOISE_SCALE: Range = [0.0, 10.0];
    /// A base sensor noise standard deviation [unit of the sensor].
    pub const NOISE_STD: Range = [0.0, 10.0];
    /// Observation and action latency [policy steps].
    pub const LATENCY_STEPS: [u32; 2] = [0, 10];
    /// Episode length [policy steps].
    pub const EPISODE_STEPS: u64 = 1_000_000;
    /// Scale of a plant parameter against the controller's nominal model [1].
    pub const PLANT_SCALE: Range = [0.5, 1.5];
    /// The Cartesian stiffness kcp of eq. (27) an action may set [N/m] (the paper's: 1333).
    pub const CARTESIAN_STIFFNESS_N_PER_M: Range = [10.0, 20_000.0];
}

/// The object shapes a task can draw.
pub const ALL_SHAPES: [ObjectShape; 4] =
    [ObjectShape::Box, ObjectShape::Cylinder, ObjectShape::Sphere, ObjectShape::Capsule];

/// Every parameter of the pinch task. Missing keys take their defaults; unknown keys are
/// rejected. The names are the keyword arguments of `tendon_env/Pinch-v1`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PinchConfig {
    /// The Cartesian law turning x_d, f_d into joint torques (a name of `CartesianLaw::NAMES`).
    pub controller: String,
    /// Shape of the object.
    pub object_shape: ObjectShape,
    /// Object radius / half-extent drawn per episode [m].
    pub object_size_range_m: Range,
    /// Object mass drawn per episode [kg].
    pub object_mass_range_kg: Range,
    /// Object friction coefficient drawn per episode [1].
    pub object_friction_range: Range,
    /// Object start offset on the pad, each of x and y drawn per episode [m].
    pub object_offset_range_m: Range,
    /// Target grip force drawn per episode [N].
    pub target_force_range_n: Range,
    /// Scale of the tendon stiffness drawn per episode [1].
    pub tendon_stiffness_scale_range: Range,
    /// Episode length: an episode is cut (truncated) after this many policy steps, as
    /// Gymnasium's TimeLimit (whose `max_episode_steps` overrides it) [policy steps].
    pub max_episode_steps: u64,
    /// When the support under the object withdraws [s].
    pub support_withdraw_time_s: f64,
    /// How long the grip must hold for success [s].
    pub success_window_s: f64,
    /// Largest object displacement from where it was at the withdrawal that still counts as
    /// held [m].
    pub slip_limit_m: f64,
    /// Relative grip-force error that still counts as on target [1].
    pub force_tolerance: f64,
    /// The object has fallen when it is this far below the thumb pad's top [m] ...
    pub fall_below_pad_m: f64,
    /// ... or this far from its start position [m].
    pub fall_distance_m: f64,
    /// Distance to the grasp point at which the approach penalty saturates [m].
    pub approach_scale_m: f64,
    /// Centre of the x_d workspace box, palm frame [m].
    pub workspace_center_m: [f64; 3],
    /// Half-widths of the x_d workspace box [m].
    pub workspace_half_m: [f64; 3],
    /// Low corner of the f_d box (−z presses into the thumb pad) [N].
    pub force_low_n: [f64; 3],
    /// High corner of the f_d box [N].
    pub force_high_n: [f64; 3],
    /// Range of the Cartesian stiffness kcp of eq. (27) that a seventh action component sets
    /// each policy step, log-uniformly over it (a variable-impedance action); None: six
    /// components, and kcp is the sim parameters' `core.cartesian.kcp_n_per_m` [N/m].
    pub stiffness_range_n_per_m: Option<Range>,
    /// Weight of the approach term [1/step].
    pub w_approach: f64,
    /// Weight of the force-tracking term.
    pub w_force: f64,
    /// Weight of the hold term.
    pub w_hold: f64,
    /// Weight of the saturation penalty.
    pub w_saturation: f64,
    /// Weight of the excessive-force penalty.
    pub w_excess_force: f64,
    /// Penalty for dropping the object (once).
    pub w_drop: f64,
    /// Bonus per step in the success band: held, in contact and the grip within
    /// `force_tolerance` of the target (0: off, the default reward).
    pub w_in_band: f64,

    // ---- Benchmark conditions: each is off at its default. ----
    /// Shapes drawn uniformly per episode; empty: always `object_shape`.
    pub object_shapes: Vec<ObjectShape>,
    /// Object yaw about the pinch axis (palm z) at the start [rad].
    pub object_yaw_range_rad: Range,
    /// Thumb pad position jitter, each of x, y, z drawn per episode [m].
    pub pad_offset_range_m: Range,
    /// Thumb pad tilt about palm x and about palm y, each drawn per episode [rad].
    pub pad_tilt_range_rad: Range,
    /// Thumb pad friction coefficient drawn per episode (overrides `scene.thumb_pad_friction`) [1].
    pub pad_friction_range: Range,
    /// Number of target-force changes during the hold, drawn per episode [1].
    pub force_profile_changes: [u32; 2],
    /// Window in which the changes start (uniform, sorted) [s].
    pub force_profile_window_s: Range,
    /// Duration of each change's linear ramp to its new target, drawn per change (0: a step) [s];
    /// the new targets are drawn from `target_force_range_n`.
    pub force_profile_ramp_range_s: Range,
    /// Window in which disturbances act on the object [s] (the hold: after the support withdraws).
    pub disturbance_window_s: Range,
    /// Mean rate of random impulses on the object (a Poisson process) [1/s].
    pub impulse_rate_hz: f64,
    /// Magnitude of the impulses, drawn per episode; directions uniform on the sphere [N·s].
    pub impulse_range_ns: Range,
    /// Mean rate at which sustained pulls start (a Poisson process) [1/s].
    pub pull_rate_hz: f64,
    /// Magnitude of the pulls, drawn per episode; directions uniform on the sphere [N].
    pub pull_range_n: Range,
    /// Duration of each pull [s].
    pub pull_duration_range_s: Range,
    /// Scale of the sensor noise, drawn per episode: Gaussian noise of `noise_scale · noise_std_*`
    /// on each sensed value [1].
    pub noise_scale_range: Range,
    /// Noise standard deviation of the joint angles at scale 1 [rad].
    pub noise_std_q_rad: f64,
    /// ... of the joint velocities [rad/s].
    pub noise_std_qdot_rad_per_s: f64,
    /// ... of the tendon forces [N].
    pub noise_std_tendon_force_n: f64,
    /// ... of each component of the fingertip force [N].
    pub noise_std_tip_force_n: f64,
    /// ... of each component of the object position [m].
    pub noise_std_object_position_m: f64,
    /// ... of each component of the object orientation quaternion (renormalised) [1].
    pub noise_std_object_orientation: f64,
    /// Observation latency drawn per episode: an observation shows the sensors k steps ago [policy steps].
    pub obs_latency_steps: [u32; 2],
    /// Action latency drawn per episode: an action acts k steps after it is sent [policy steps].
    pub action_latency_steps: [u32; 2],
    /// The plant's routing radii R₁…R₅, each scaled by a draw from this range; the controller
    /// keeps the nominal R [1].
    pub plant_routing_radii_scale_range: Range,
    /// Scale of the plant's tendon stiffness against the controller's model [1].
    pub plant_tendon_stiffness_scale_range: Range,
    /// Scale of the plant's tendon pretension at reset against the controller's f₀ [1].
    pub plant_pretension_scale_range: Range,
}

impl Default for PinchConfig {
    fn default() -> Self {
        Self {
            controller: "generic".into(),
            object_shape: ObjectShape::Box,
            object_size_range_m: [0.009, 0.014],
            object_mass_range_kg: [0.01, 0.05],
            object_friction_range: [0.6, 1.0],
            object_offset_range_m: [-0.003, 0.003],
            target_force_range_n: [2.0, 5.0],
            tendon_stiffness_scale_range: [0.8, 1.2],
            max_episode_steps: 250,
            support_withdraw_time_s: 1.0,
            success_window_s: 1.0,
            slip_limit_m: 0.005,
            force_tolerance: 0.2,
            fall_below_pad_m: 0.01,
            fall_distance_m: 0.03,
            approach_scale_m: 0.02,
            workspace_center_m: [0.047, 0.0, -0.080],
            workspace_half_m: [0.015, 0.015, 0.015],
            force_low_n: [-2.0, -2.0, -8.0],
            force_high_n: [2.0, 2.0, 2.0],
            stiffness_range_n_per_m: None,
            w_approach: 0.5,
            w_force: 1.0,
            w_hold: 1.0,
            w_saturation: 0.5,
            w_excess_force: 0.5,
            w_drop: 10.0,
            w_in_band: 0.0,
            object_shapes: Vec::new(),
            object_yaw_range_rad: [0.0, 0.0],
            pad_offset_range_m: [0.0, 0.0],
            pad_tilt_range_rad: [0.0, 0.0],
            pad_friction_range: [1.0, 1.0],
            force_profile_changes: [0, 0],
            force_profile_window_s: [1.5, 3.5],
            force_profile_ramp_range_s: [0.0, 0.0],
            disturbance_window_s: [1.2, 5.0],
            impulse_rate_hz: 0.0,
            impulse_range_ns: [0.0, 0.0],
            pull_rate_hz: 0.0,
            pull_range_n: [0.0, 0.0],
            pull_duration_range_s: [0.2, 0.5],
            noise_scale_range: [0.0, 0.0],
            noise_std_q_rad: 0.005,
            noise_std_qdot_rad_per_s: 0.05,
            noise_std_tendon_force_n: 0.5,
            noise_std_tip_force_n: 0.2,
            noise_std_object_position_m: 0.001,
            noise_std_object_orientation: 0.01,
            obs_latency_steps: [0, 0],
            action_latency_steps: [0, 0],
            plant_routing_radii_scale_range: [1.0, 1.0],
            plant_tendon_stiffness_scale_range: [1.0, 1.0],
            plant_pretension_scale_range: [1.0, 1.0],
        }
    }
}

/// `reset` options: each fixes one value of the episode instead of drawing it.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PinchOptions {
    /// Object radius / half-extent [m].
    pub object_size_m: Option<f64>,
    /// Object mass [kg].
    pub object_mass_kg: Option<f64>,
    /// Object friction coefficient [1].
    pub object_friction: Option<f64>,
    /// Object start offset (x, y) [m].
    pub object_offset_m: Option<[f64; 2]>,
    /// Target grip force [N].
    pub target_force_n: Option<f64>,
    /// Scale of the tendon stiffness [1].
    pub tendon_stiffness_scale: Option<f64>,
    /// Object shape.
    pub object_shape: Option<ObjectShape>,
    /// Object yaw about the pinch axis [rad].
    pub object_yaw_rad: Option<f64>,
}

impl PinchConfig {
    /// Parses TOML (missing keys default, unknown keys rejected) and validates.
    /// A `tier = "..."` key starts from that tier ([`super::tiers`]).
    pub fn from_toml_str(text: &str) -> Result<Self, CoreError> {
        let table: toml::Table =
            text.parse().map_err(|e: toml::de::Error| CoreError::ConfigParse { message: e.to_string() })?;
        crate::tiers::from_table(table, &tendon_sim::params::ObjectParams::default())
    }

    /// The controller law.
    pub fn law(&self) -> Result<CartesianLaw, CoreError> {
        self.controller.parse().map_err(|_| {
            invalid("controller", &self.controller, format!("expected one of {}", CartesianLaw::NAMES.join(", ")))
        })
    }

    /// Whether every episode's sensing is ideal (no noise, no observation latency): the
    /// observation is then the true one, bit for bit (the privileged block's first part).
    pub fn sensing_is_ideal(&self) -> bool {
        self.noise_scale_range[1] == 0.0 && self.obs_latency_steps[1] == 0
    }

    /// Validates every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), CoreError> {
        self.law()?;
        check_range("object_size_range_m", self.object_size_range_m, limits::OBJECT_SIZE_M)?;
        check_range("object_mass_range_kg", self.object_mass_range_kg, limits::OBJECT_MASS_KG)?;
        check_range("object_friction_range", self.object_friction_range, limits::OBJECT_FRICTION)?;
        check_range("object_offset_range_m", self.object_offset_range_m, limits::OBJECT_OFFSET_M)?;
        check_range("target_force_range_n", self.target_force_range_n, limits::TARGET_FORCE_N)?;
        check_range("tendon_stiffness_scale_range", self.tendon_stiffness_scale_range, limits::TENDON_STIFFNESS_SCALE)?;
        check_in("support_withdraw_time_s", self.support_withdraw_time_s, [0.0, 1e4])?;
        check_in("success_window_s", self.success_window_s, [0.0, 1e4])?;
        if !(1..=limits::EPISODE_STEPS).contains(&self.max_episode_steps) {
            return Err(invalid(
                "max_episode_steps",
                self.max_episode_steps,
                format!("must lie in [1, {}]", limits::EPISODE_STEPS),
            ));
        }
        for (name, v) in [
            ("slip_limit_m", self.slip_limit_m),
            ("force_tolerance", self.force_tolerance),
            ("fall_below_pad_m", self.fall_below_pad_m),
            ("fall_distance_m", self.fall_distance_m),
            ("approach_scale_m", self.approach_scale_m),
        ] {
            check_positive(name, v)?;
        }
        for k in 0..3 {
            if !self.workspace_center_m[k].is_finite() {
                return Err(invalid(&format!("workspace_center_m[{k}]"), self.workspace_center_m[k], "must be finite"));
            }
            check_positive(&format!("workspace_half_m[{k}]"), self.workspace_half_m[k])?;
            let (lo, hi) = (self.force_low_n[k], self.force_high_n[k]);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(invalid(
                    &format!("force_low_n[{k}]"),
                    lo,
                    format!("must be finite and below force_high_n[{k}] = {hi}"),
                ));
            }
        }
        if let Some(r) = self.stiffness_range_n_per_m {
            check_range("stiffness_range_n_per_m", r, limits::CARTESIAN_STIFFNESS_N_PER_M)?;
        }
        for (term, w) in REWARD_TERMS.iter().zip(self.weights()) {
            check_non_negative(term.weight, w)?;
        }
        self.validate_conditions()
    }

    /// Validates the benchmark conditions.
    fn validate_conditions(&self) -> Result<(), CoreError> {
        use limits::*;
        check_range("object_yaw_range_rad", self.object_yaw_range_rad, OBJECT_YAW_RAD)?;
        check_range("pad_offset_range_m", self.pad_offset_range_m, PAD_OFFSET_M)?;
        check_range("pad_tilt_range_rad", self.pad_tilt_range_rad, PAD_TILT_RAD)?;
        check_range("pad_friction_range", self.pad_friction_range, PAD_FRICTION)?;
        check_count("force_profile_changes", self.force_profile_changes, FORCE_CHANGES)?;
        check_range("force_profile_window_s", self.force_profile_window_s, EPISODE_TIME_S)?;
        check_range("force_profile_ramp_range_s", self.force_profile_ramp_range_s, RAMP_S)?;
        check_range("disturbance_window_s", self.disturbance_window_s, EPISODE_TIME_S)?;
        check_in("impulse_rate_hz", self.impulse_rate_hz, EVENT_RATE_HZ)?;
        check_range("impulse_range_ns", self.impulse_range_ns, IMPULSE_NS)?;
        check_in("pull_rate_hz", self.pull_rate_hz, EVENT_RATE_HZ)?;
        check_range("pull_range_n", self.pull_range_n, PULL_N)?;
        check_range("pull_duration_range_s", self.pull_duration_range_s, PULL_S)?;
        check_range("noise_scale_range", self.noise_scale_range, NOISE_SCALE)?;
        for (name, v) in self.noise_stds() {
            check_in(name, v, NOISE_STD)?;
        }
        check_count("obs_latency_steps", self.obs_latency_steps, LATENCY_STEPS)?;
        check_count("action_latency_steps", self.action_latency_steps, LATENCY_STEPS)?;
        check_range("plant_routing_radii_scale_range", self.plant_routing_radii_scale_range, PLANT_SCALE)?;
        check_range("plant_tendon_stiffness_scale_range", self.plant_tendon_stiffness_scale_range, PLANT_SCALE)?;
        check_range("plant_pretension_scale_range", self.plant_pretension_scale_range, PLANT_SCALE)?;
        let mut seen = Vec::new();
        for s in &self.object_shapes {
            if seen.contains(s) {
                return Err(invalid("object_shapes", format!("{s:?}").to_lowercase(), "lists a shape twice"));
            }
            seen.push(*s);
        }
        Ok(())
    }

    /// The base noise standard deviations by field name.
    pub fn noise_stds(&self) -> [(&'static str, f64); 6] {
        [
            ("noise_std_q_rad", self.noise_std_q_rad),
            ("noise_std_qdot_rad_per_s", self.noise_std_qdot_rad_per_s),
            ("noise_std_tendon_force_n", self.noise_std_tendon_force_n),
            ("noise_std_tip_force_n", self.noise_std_tip_force_n),
            ("noise_std_object_position_m", self.noise_std_object_position_m),
            ("noise_std_object_orientation", self.noise_std_object_orientation),
        ]
    }

    /// The reward weights, in the order of [`REWARD_TERMS`] (whose `weight` names the field).
    pub fn weights(&self) -> [f64; 7] {
        [
            self.w_approach,
            self.w_force,
            self.w_hold,
            self.w_saturation,
            self.w_excess_force,
            self.w_drop,
            self.w_in_band,
        ]
    }
}

impl PinchOptions {
    /// Checks every given value against [`limits`].
    pub fn validate(&self) -> Result<(), CoreError> {
        let scalar = [
            ("object_size_m", self.object_size_m, limits::OBJECT_SIZE_M),
            ("object_mass_kg", self.object_mass_kg, limits::OBJECT_MASS_KG),
            ("object_friction", self.object_friction, limits::OBJECT_FRICTION),
            ("target_force_n", self.target_force_n, limits::TARGET_FORCE_N),
            ("tendon_stiffness_scale", self.tendon_stiffness_scale, limits::TENDON_STIFFNESS_SCALE),
            ("object_yaw_rad", self.object_yaw_rad, limits::OBJECT_YAW_RAD),
        ];
        for (name, v, within) in scalar {
            if let Some(v) = v {
                check_in(&format!("options.{name}"), v, within)?;
            }
        }
        if let Some(o) = self.object_offset_m {
            for v in o {
                check_in("options.object_offset_m", v, limits::OBJECT_OFFSET_M)?;
            }
        }
        Ok(())
    }
}

/// Deserializes `T` from any serde format, naming the offending field in the error (the
/// bindings use it with Python objects, the TOML loader with TOML).
pub fn deserialize<'de, T: Deserialize<'de>, D: serde::Deserializer<'de>>(d: D) -> Result<T, CoreError>
where
    D::Error: std::fmt::Display,
{
    serde_path_to_error::deserialize(d).map_err(|e| {
        let path = e.path().to_string();
        let message = e.inner().to_string();
        // serde names an unknown field in its message and not in the path (the path is its parent).
        let field = match message.strip_prefix("unknown field `").and_then(|m| m.split('`').next()) {
            Some(name) if path == "." || path.is_empty() => name.to_string(),
            // Some deserializers (a TOML value) already put the unknown key in the path.
            Some(name) if path == name || path.ends_with(&format!(".{name}")) => path,
            Some(name) => format!("{path}.{name}"),
            None => path,
        };
        invalid(&field, "?", message)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_round_trip_through_toml() {
        let c = PinchConfig::default();
        c.validate().unwrap();
        let text = toml::to_string(&c).unwrap();
        assert_eq!(PinchConfig::from_toml_str(&text).unwrap(), c);
        assert_eq!(PinchConfig::from_toml_str("").unwrap(), c);
    }

    #[test]
    fn invalid_fields_are_named() {
        let field = |text: &str| match PinchConfig::from_toml_str(text) {
            Err(CoreError::InvalidParameter { field, .. }) => field,
            other => panic!("{text}: {other:?}"),
        };
        assert_eq!(field("bogus = 1"), "bogus");
        assert_eq!(field("w_force = -1.0"), "w_force");
        assert_eq!(field("target_force_range_n = [5.0, 2.0]"), "target_force_range_n");
        assert_eq!(field("object_size_range_m = [0.001, 0.01]"), "object_size_range_m");
        assert_eq!(field("controller = \"pid\""), "controller");
        assert_eq!(field("object_shape = \"torus\""), "object_shape");
        assert_eq!(field("w_drop = \"a lot\""), "w_drop");
        assert_eq!(field("force_low_n = [3.0, -2.0, -8.0]"), "force_low_n[0]");
    }

    #[test]
    fn options_are_checked_against_the_limits() {
        assert!(PinchOptions { object_size_m: Some(0.011), ..Default::default() }.validate().is_ok());
        for bad in [
            PinchOptions { object_size_m: Some(-1.0), ..Default::default() },
            PinchOptions { target_force_n: Some(f64::NAN), ..Default::default() },
            PinchOptions { object_offset_m: Some([0.0, 0.5]), ..Default::default() },
        ] {
            assert!(
                matches!(bad.validate(), Err(CoreError::InvalidParameter { field, .. }) if field.starts_with("options."))
            );
        }
    }
}
