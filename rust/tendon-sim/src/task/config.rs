//! `PinchConfig`: every parameter of the pinch task, with its default, unit and valid range, in
//! one place. Python's keyword arguments, the TOML file and `reset` options all go through it.

use serde::{Deserialize, Serialize};
use tendon_core::{CartesianLaw, CoreError};

use crate::params::ObjectShape;

/// A closed range [lo, hi] [unit of the field]; lo = hi fixes the value.
pub type Range = [f64; 2];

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
}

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
            w_approach: 0.5,
            w_force: 1.0,
            w_hold: 1.0,
            w_saturation: 0.5,
            w_excess_force: 0.5,
            w_drop: 10.0,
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
}

/// An invalid value of `field`.
pub fn invalid(field: &str, value: impl ToString, reason: impl Into<String>) -> CoreError {
    CoreError::InvalidParameter { field: field.into(), value: value.to_string(), reason: reason.into() }
}

fn check_in(field: &str, v: f64, [lo, hi]: Range) -> Result<(), CoreError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(invalid(field, v, format!("must be finite and lie in [{lo}, {hi}]")))
    }
}

fn check_range(field: &str, r: Range, within: Range) -> Result<(), CoreError> {
    check_in(field, r[0], within)?;
    check_in(field, r[1], within)?;
    if r[0] > r[1] {
        return Err(invalid(field, format!("{r:?}"), "low exceeds high"));
    }
    Ok(())
}

fn check_positive(field: &str, v: f64) -> Result<(), CoreError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite and > 0"))
    }
}

fn check_weight(field: &str, v: f64) -> Result<(), CoreError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite and ≥ 0"))
    }
}

impl PinchConfig {
    /// Parses TOML (missing keys default, unknown keys rejected) and validates.
    pub fn from_toml_str(text: &str) -> Result<Self, CoreError> {
        let c: Self = deserialize(toml::Deserializer::parse(text).map_err(|e| CoreError::ConfigParse { message: e.to_string() })?)?;
        c.validate()?;
        Ok(c)
    }

    /// The controller law.
    pub fn law(&self) -> Result<CartesianLaw, CoreError> {
        self.controller.parse().map_err(|_| invalid("controller", &self.controller, format!("expected one of {}", CartesianLaw::NAMES.join(", "))))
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
        for (name, v) in [("slip_limit_m", self.slip_limit_m), ("force_tolerance", self.force_tolerance), ("fall_below_pad_m", self.fall_below_pad_m), ("fall_distance_m", self.fall_distance_m), ("approach_scale_m", self.approach_scale_m)] {
            check_positive(name, v)?;
        }
        for k in 0..3 {
            if !self.workspace_center_m[k].is_finite() {
                return Err(invalid(&format!("workspace_center_m[{k}]"), self.workspace_center_m[k], "must be finite"));
            }
            check_positive(&format!("workspace_half_m[{k}]"), self.workspace_half_m[k])?;
            let (lo, hi) = (self.force_low_n[k], self.force_high_n[k]);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(invalid(&format!("force_low_n[{k}]"), lo, format!("must be finite and below force_high_n[{k}] = {hi}")));
            }
        }
        for (name, w) in self.weights() {
            check_weight(&format!("w_{name}"), w)?;
        }
        Ok(())
    }

    /// The reward weights by term name, in the order of the reward terms.
    pub fn weights(&self) -> [(&'static str, f64); 6] {
        [("approach", self.w_approach), ("force", self.w_force), ("hold", self.w_hold), ("saturation", self.w_saturation), ("excess_force", self.w_excess_force), ("drop", self.w_drop)]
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
            assert!(matches!(bad.validate(), Err(CoreError::InvalidParameter { field, .. }) if field.starts_with("options.")));
        }
    }
}
