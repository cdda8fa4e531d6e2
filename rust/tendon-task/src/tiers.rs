//! The benchmark's named tiers: each a [`PinchConfig`] that turns some of the conditions on.
//! `default` is Pinch-v1's own randomisation; `hard` is every condition at once. A tier is a
//! starting point: keyword arguments (or TOML keys) override single fields of it.
//!
//! The ranges here were set so that the tiers grade: a careful scripted grasp holds nearly
//! every `default` episode and clearly fewer `hard` ones (see the benchmark report).

use tendon_core::CoreError;

use tendon_core::check::invalid;

use crate::config::{PinchConfig, ALL_SHAPES};
use tendon_sim::params::ObjectParams;

/// A table of configuration keys (TOML's, also what Python keyword arguments convert to).
pub use toml::Table;

/// The tiers, easiest first.
pub const TIERS: [&str; 8] =
    ["nominal", "default", "shapes", "force_tracking", "disturbances", "sensing", "model_error", "hard"];

/// The condition groups that `hard` combines (each a tier of its own), in the order they apply.
pub const GROUPS: [&str; 5] = ["shapes", "force_tracking", "disturbances", "sensing", "model_error"];

/// What each tier is for (one line, for tables and docs).
pub fn describe(name: &str) -> &'static str {
    match name {
        "nominal" => "no randomisation: the scene's nominal object, no offset, nominal tendons (the target force is still drawn)",
        "default" => "Pinch-v1's default randomisation of a box",
        "shapes" => "boxes, cylinders, spheres and capsules of a wider range of sizes, masses and friction, offset and yawed",
        "force_tracking" => "the target grip force steps and ramps to new values during the hold",
        "disturbances" => "random impulses and sustained pulls on the object during the hold",
        "sensing" => "Gaussian sensor noise and observation and action latency",
        "model_error" => "the plant's routing radii, tendon stiffness and pretension and the thumb pad's pose and friction differ from the model",
        "hard" => "every condition at once",
        _ => "",
    }
}

fn nominal(c: &mut PinchConfig, object: &ObjectParams) {
    c.object_size_range_m = [object.size_m; 2];
    c.object_mass_range_kg = [object.mass_kg; 2];
    c.object_friction_range = [object.friction; 2];
    c.object_offset_range_m = [0.0, 0.0];
    c.tendon_stiffness_scale_range = [1.0, 1.0];
}

fn shapes(c: &mut PinchConfig) {
    c.object_shapes = ALL_SHAPES.to_vec();
    // Below ~9.5 mm the fingertip cannot reach the object's top (PIP and DIP at their 0 rad
    // limits, 2 mm of pad jitter): an episode nobody can win measures nothing.
    c.object_size_range_m = [0.01, 0.016];
    c.object_mass_range_kg = [0.01, 0.08];
    c.object_friction_range = [0.5, 1.0];
    c.object_offset_range_m = [-0.005, 0.005];
    // Yawed further, cylinders and capsules stand on an edge or a round end and topple off the
    // support before any grasp can close.
    c.object_yaw_range_rad = [-0.5, 0.5];
}

fn force_tracking(c: &mut PinchConfig) {
    c.target_force_range_n = [1.5, 6.0];
    c.force_profile_changes = [1, 3];
    c.force_profile_ramp_range_s = [0.0, 0.5];
}

fn disturbances(c: &mut PinchConfig) {
    c.impulse_rate_hz = 1.0;
    c.impulse_range_ns = [0.0, 0.02];
    c.pull_rate_hz = 0.5;
    c.pull_range_n = [0.0, 2.0];
    c.pull_duration_range_s = [0.2, 0.5];
}

fn sensing(c: &mut PinchConfig) {
    c.noise_scale_range = [0.0, 2.0];
    c.obs_latency_steps = [0, 3];
    c.action_latency_steps = [0, 2];
}

fn model_error(c: &mut PinchConfig) {
    c.plant_routing_radii_scale_range = [0.85, 1.15];
    c.plant_tendon_stiffness_scale_range = [0.7, 1.3];
    c.plant_pretension_scale_range = [0.7, 1.3];
    c.pad_offset_range_m = [-0.002, 0.002];
    c.pad_tilt_range_rad = [-0.1, 0.1];
    c.pad_friction_range = [0.6, 1.2];
}

/// The configuration of tier `name` (`object`: the scene's nominal object, for `nominal`).
pub fn tier(name: &str, object: &ObjectParams) -> Result<PinchConfig, CoreError> {
    let mut c = PinchConfig::default();
    match name {
        "nominal" => nominal(&mut c, object),
        "default" => {}
        "shapes" => shapes(&mut c),
        "force_tracking" => force_tracking(&mut c),
        "disturbances" => disturbances(&mut c),
        "sensing" => sensing(&mut c),
        "model_error" => model_error(&mut c),
        "hard" => c = hard_without(None)?,
        _ => return Err(invalid("tier", name, format!("expected one of {}", TIERS.join(", ")))),
    }
    Ok(c)
}

/// `hard` with one condition group of [`GROUPS`] left out (`None`: `hard` itself): what that
/// group costs is the difference between the two.
pub fn hard_without(group: Option<&str>) -> Result<PinchConfig, CoreError> {
    if let Some(g) = group.filter(|g| !GROUPS.contains(g)) {
        return Err(invalid("group", g, format!("expected one of {}", GROUPS.join(", "))));
    }
    let mut c = PinchConfig::default();
    for g in GROUPS.into_iter().filter(|g| Some(*g) != group) {
        match g {
            "shapes" => shapes(&mut c),
            "force_tracking" => force_tracking(&mut c),
            "disturbances" => disturbances(&mut c),
            "sensing" => sensing(&mut c),
            _ => model_error(&mut c),
        }
    }
    Ok(c)
}

/// The keys that turn `hard` into `hard` without `group` (its fields back at their default
/// values): `tier="hard"` plus these is [`hard_without`].
pub fn without_overrides(group: &str) -> Result<Vec<(String, toml::Value)>, CoreError> {
    let hard = to_table("hard", &hard_without(None)?)?;
    let this = to_table(group, &hard_without(Some(group))?)?;
    Ok(this.into_iter().filter(|(k, v)| hard.get(k) != Some(v)).collect())
}

fn to_table(name: &str, c: &PinchConfig) -> Result<toml::Table, CoreError> {
    match toml::Value::try_from(c) {
        Ok(toml::Value::Table(t)) => Ok(t),
        other => Err(invalid("tier", name, format!("does not serialise to a table: {other:?}"))),
    }
}

/// A configuration from a table of keys: `tier` (default `"default"`) picks the starting
/// point, every other key overrides its field (unknown keys and bad values are named).
pub fn from_table(mut table: toml::Table, object: &ObjectParams) -> Result<PinchConfig, CoreError> {
    let name = match table.remove("tier") {
        None => "default".to_string(),
        Some(toml::Value::String(s)) => s,
        Some(other) => return Err(invalid("tier", other, "must be a tier name (a string)")),
    };
    let mut merged: Table = differences(&name, object)?.into_iter().collect();
    merged.extend(table);
    let c: PinchConfig = crate::config::deserialize(toml::Value::Table(merged))?;
    c.validate()?;
    Ok(c)
}

/// The fields in which tier `name` differs from `default`, with the tier's values, in
/// alphabetical order: the rows of the tier table in the docs, and the keyword arguments
/// that turn the default task into the tier.
pub fn differences(name: &str, object: &ObjectParams) -> Result<Vec<(String, toml::Value)>, CoreError> {
    let base = to_table(name, &PinchConfig::default())?;
    let this = to_table(name, &tier(name, object)?)?;
    Ok(this.into_iter().filter(|(k, v)| base.get(k) != Some(v)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_tier_is_valid_and_hard_has_every_condition() {
        let o = ObjectParams::default();
        for name in TIERS {
            tier(name, &o).unwrap().validate().unwrap();
            assert!(!describe(name).is_empty(), "{name}");
        }
        assert!(differences("default", &o).unwrap().is_empty());
        let hard: Vec<String> = differences("hard", &o).unwrap().into_iter().map(|(k, _)| k).collect();
        for name in GROUPS {
            for (k, _) in differences(name, &o).unwrap() {
                assert!(hard.contains(&k), "hard lacks {k} of {name}");
            }
        }
    }

    #[test]
    fn hard_without_a_group_is_hard_with_that_groups_fields_at_their_defaults() {
        let o = ObjectParams::default();
        let default = to_table("default", &PinchConfig::default()).unwrap();
        for group in GROUPS {
            let keys = without_overrides(group).unwrap();
            let mine: Vec<String> = differences(group, &o).unwrap().into_iter().map(|(k, _)| k).collect();
            let mut got: Vec<String> = keys.iter().map(|(k, _)| k.clone()).collect();
            got.sort();
            assert_eq!(got, mine, "{group}: exactly its own fields change");
            for (k, v) in &keys {
                assert_eq!(default.get(k), Some(v), "{group}: {k} goes back to its default");
            }
            let mut table: Table = keys.into_iter().collect();
            table.insert("tier".into(), "hard".into());
            assert_eq!(from_table(table, &o).unwrap(), hard_without(Some(group)).unwrap());
        }
        assert!(hard_without(Some("hard")).is_err());
    }

    #[test]
    fn tables_pick_a_tier_and_override_its_fields() {
        let o = ObjectParams::default();
        let t = |text: &str| from_table(text.parse::<toml::Table>().unwrap(), &o);
        assert_eq!(t("").unwrap(), PinchConfig::default());
        let c = t("tier = \"disturbances\"\nimpulse_rate_hz = 3").unwrap();
        assert_eq!((c.impulse_rate_hz, c.pull_rate_hz), (3.0, 0.5));
        let field = |text: &str| match t(text) {
            Err(CoreError::InvalidParameter { field, .. }) => field,
            other => panic!("{text}: {other:?}"),
        };
        assert_eq!(field("tier = \"impossible\""), "tier");
        assert_eq!(field("tier = 3"), "tier");
        assert_eq!(field("tier = \"hard\"\nimpulse_rate_hz = -1.0"), "impulse_rate_hz");
        assert_eq!(field("tier = \"hard\"\nbogus = 1"), "bogus");
    }
}
