//! Parameters of the simulated scene, the multi-rate loop and failure detection. Every field
//! has a unit in its name and a documented source ("assumption" unless stated otherwise).

use serde::{Deserialize, Serialize};
use tendon_core::{CoreError, Params};

use tendon_core::check::{check_non_negative, check_positive, invalid};

/// Shape of the grasped object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectShape {
    /// A ball of radius `size_m`.
    Sphere,
    /// A cube of half-extent `size_m`.
    Box,
    /// A cylinder of radius `size_m` and half-height `size_m`, axis along palm y.
    Cylinder,
    /// A capsule of radius `size_m` whose cylindrical part has half-length `size_m` (2·`size_m`
    /// long, 4·`size_m` end to end), axis along palm x: it lies across gravity on the support
    /// (standing on a round end it topples); its extent along palm z (the pinch axis) is
    /// `size_m` like the other shapes'.
    Capsule,
}

impl ObjectShape {
    /// Accepted names.
    pub const NAMES: &'static [&'static str] = &["sphere", "box", "cylinder", "capsule"];

    /// Parses a name.
    pub fn parse(name: &str) -> Result<Self, CoreError> {
        match name {
            "sphere" => Ok(Self::Sphere),
            "box" => Ok(Self::Box),
            "cylinder" => Ok(Self::Cylinder),
            "capsule" => Ok(Self::Capsule),
            _ => Err(CoreError::UnknownName { kind: "object shape", name: name.into(), expected: Self::NAMES }),
        }
    }
}

/// The grasped object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObjectParams {
    /// Shape. Default: a box, whose flat top face the round fingertip can press; a sphere
    /// pinched between a round fingertip and a flat pad tends to roll out.
    pub shape: ObjectShape,
    /// Radius (sphere, cylinder, capsule) or half-extent (box) [m]. Assumption: 12 mm, a pen-sized pinch.
    pub size_m: f64,
    /// Mass [kg]. Assumption: 30 g.
    pub mass_kg: f64,
    /// Coulomb friction coefficient [1]. Assumption: 0.8 (rubber-like on the silicone pads).
    pub friction: f64,
    /// Offset of the object's start position from its nominal place on the thumb pad, in the
    /// pad plane (x, y) [m].
    pub offset_m: [f64; 2],
    /// Start rotation about the pad normal (palm z, the pinch axis, on an untilted pad) [rad].
    /// Default 0: the object's axes along the palm's.
    pub yaw_rad: f64,
}

impl Default for ObjectParams {
    fn default() -> Self {
        Self {
            shape: ObjectShape::Box,
            size_m: 0.012,
            mass_kg: 0.03,
            friction: 0.8,
            offset_m: [0.0, 0.0],
            yaw_rad: 0.0,
        }
    }
}

/// Static geometry, masses and contact properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SceneParams {
    /// Masses of the four links (ab/adduction link, proximal, middle, distal) [kg].
    /// Assumption: an aluminium/plastic finger of the David's size (the ab link is a small
    /// universal-joint piece between the two MCP axes).
    pub link_masses_kg: [f64; 4],
    /// Capsule radius of the three phalanges [m]. Assumption: 8 mm (a 16 mm thick finger).
    pub link_radius_m: f64,
    /// Radius of the fingertip pad, a sphere centred on the endpoint x [m]. Assumption: 9 mm.
    pub tip_pad_radius_m: f64,
    /// Friction coefficient of the fingertip pad and phalanges [1]. Assumption: 1.0 (silicone).
    pub finger_friction: f64,
    /// Viscous damping of each joint (tendon-sheath friction), replacing rapier's default of
    /// 0.1 N·m·s/rad [N·m·s/rad]. Assumption: gives the link-vs-spring mode a damping ratio
    /// of roughly 0.3–0.5.
    pub joint_damping_nms_per_rad: [f64; 4],
    /// Posture at reset [rad]: pinch-ready, fingertip above the object.
    pub start_posture_rad: [f64; 4],
    /// Centre of the thumb pad's top surface in the palm frame [m]; the pad is a fixed box
    /// below it. Assumption: under the fingertip of the start posture.
    pub thumb_pad_top_m: [f64; 3],
    /// Tilt of the thumb pad about palm x, then about palm y, both about the centre of its top
    /// face (which stays at `thumb_pad_top_m`) [rad]; each within (−π/2, π/2). The object starts
    /// flush on the tilted face. Default [0, 0]: the top face normal along palm +z.
    pub thumb_pad_tilt_rad: [f64; 2],
    /// Half-extents of the thumb pad box [m].
    pub thumb_pad_half_extents_m: [f64; 3],
    /// Friction coefficient of the thumb pad [1].
    pub thumb_pad_friction: f64,
    /// Thickness of the support plate under the object (along gravity) [m]. It is withdrawn
    /// (disabled) when the task says so.
    pub support_half_thickness_m: f64,
    /// Gravity in the palm frame [m/s²]. Default: the hand is held so that the pinch axis (palm
    /// z) is horizontal and gravity pulls along −y, so only friction holds the object.
    pub gravity_m_per_s2: [f64; 3],
    /// The grasped object.
    pub object: ObjectParams,
}

impl Default for SceneParams {
    fn default() -> Self {
        Self {
            link_masses_kg: [0.002, 0.030, 0.020, 0.012],
            link_radius_m: 0.008,
            tip_pad_radius_m: 0.009,
            finger_friction: 1.0,
            joint_damping_nms_per_rad: [0.01, 0.01, 0.004, 0.002],
            start_posture_rad: [0.0, 0.5, 0.7, 0.5],
            thumb_pad_top_m: [0.047, 0.0, -0.112],
            thumb_pad_tilt_rad: [0.0, 0.0],
            thumb_pad_half_extents_m: [0.02, 0.02, 0.005],
            thumb_pad_friction: 1.0,
            support_half_thickness_m: 0.003,
            gravity_m_per_s2: [0.0, -9.81, 0.0],
            object: ObjectParams::default(),
        }
    }
}

/// Clocks and rapier's integration settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimingParams {
    /// Control tick [s]: 1 kHz, the rate of the paper's inner loop.
    pub control_dt_s: f64,
    /// Control ticks per policy step: 20 → a 50 Hz policy.
    pub ticks_per_step: usize,
    /// Physics steps per control tick (the spring torques are recomputed every physics step).
    pub physics_substeps: usize,
    /// Control ticks per physics step: 1 steps rapier every tick (1 kHz); 2 steps it at 500 Hz
    /// while the motors (33), the series-elastic springs (6) and the inner loop still run every
    /// tick, the joints extrapolated along q̇ between physics steps and the spring torques
    /// averaged over each physics step. Must divide `ticks_per_step`; excludes
    /// `physics_substeps` > 1. At 2, use 8 `solver_pgs_iterations`: the warm-started contact
    /// solve converges over steps, and 2 sweeps per 2 ms step leave the grip force off
    /// (`bench/physics_rate.py`, README).
    pub ticks_per_physics_step: usize,
    /// Makes the tendons' joint stiffness Rᵀ diag(k) R implicit in rapier's multibody step
    /// (backward Euler for the tendon–link springs; rapier patch 0003), which keeps the stiff
    /// tendon–link mode stable at physics steps longer than 1 ms. Off: the spring torques are
    /// predicted along the step's start velocity only (semi-implicit), stable at 1 ms.
    pub implicit_tendon_springs: bool,
    /// rapier's `num_solver_iterations` (its internal substeps; each one re-runs the
    /// multibody's forward kinematics and mass matrix). 1 with friction in the bias pass (below)
    /// holds the pinch as well as 2 did without it (scripted sweep 36/40 vs 23/40 held, same
    /// grip-force error) and is ~1.3× faster per policy step (measured 342 → 267 µs, held pinch).
    /// Without friction in the bias pass, 1 lets the fingertip slide off the object.
    pub solver_iterations: usize,
    /// rapier's `num_internal_pgs_iterations`: PGS sweeps per substep (default 1). 2 converges
    /// the fingertip–object friction with one substep at no measurable cost (the solve is
    /// ~10 % of a step; the per-substep multibody update dominates).
    pub solver_pgs_iterations: usize,
    /// rapier's `friction_in_bias_pass`: also solve friction in the biased (penetration
    /// correcting) pass, not only in the relax pass. rapier's default (off) is tuned for tall
    /// stacks; here, with one substep, friction solved once per step lets the pinched object
    /// creep and drop.
    pub friction_in_bias_pass: bool,
    /// Contact softness for contacts with a fixed body (thumb pad, support) [Hz]. rapier's
    /// default 60 Hz lets a 3 N pinch sink ~1 mm into the pads; 300 Hz keeps it at ~0.1 mm.
    /// rapier's soft contacts are implicit, so ω·h ≈ 1.9 at the 1 ms solver step is stable
    /// (pinch, τ = Jᵀf and energy tests hold; 150 Hz dropped more objects in the sweep).
    pub static_contact_hz: f64,
    /// Contact softness between dynamic bodies (fingertip–object) [Hz].
    pub contact_hz: f64,
    /// Damping ratio of both contact softness springs [1].
    pub contact_damping_ratio: f64,
}

impl Default for TimingParams {
    fn default() -> Self {
        Self {
            control_dt_s: 0.001,
            ticks_per_step: 20,
            physics_substeps: 1,
            ticks_per_physics_step: 1,
            implicit_tendon_springs: false,
            solver_iterations: 1,
            solver_pgs_iterations: 2,
            friction_in_bias_pass: true,
            static_contact_hz: 300.0,
            contact_hz: 300.0,
            contact_damping_ratio: 10.0,
        }
    }
}

/// Where a simulation counts as diverged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FailureParams {
    /// Tendon force beyond which the state is invalid [N] (10× the allowed range).
    pub hard_tendon_force_n: f64,
    /// How far a joint may pass its limit before the state is invalid [rad].
    pub joint_limit_excess_rad: f64,
    /// Largest plausible joint speed [rad/s].
    pub max_joint_speed_rad_s: f64,
}

impl Default for FailureParams {
    fn default() -> Self {
        Self { hard_tendon_force_n: 1000.0, joint_limit_excess_rad: 0.3, max_joint_speed_rad_s: 500.0 }
    }
}

/// Every parameter of a simulation.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimParams {
    /// Finger mechanism and controller (tendon-core).
    pub core: Params,
    /// Scene.
    pub scene: SceneParams,
    /// Clocks and solver.
    pub timing: TimingParams,
    /// Divergence limits.
    pub failure: FailureParams,
}

impl SimParams {
    /// Parses TOML (missing keys default, unknown keys rejected) and validates.
    pub fn from_toml_str(text: &str) -> Result<Self, CoreError> {
        let p: Self = toml::from_str(text).map_err(|e| CoreError::ConfigParse { message: e.to_string() })?;
        p.validate()?;
        Ok(p)
    }

    /// Validates every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), CoreError> {
        self.core.validate()?;
        let s = &self.scene;
        for (i, m) in s.link_masses_kg.iter().enumerate() {
            check_positive(&format!("scene.link_masses_kg[{i}]"), *m)?;
        }
        for (i, d) in s.joint_damping_nms_per_rad.iter().enumerate() {
            check_non_negative(&format!("scene.joint_damping_nms_per_rad[{i}]"), *d)?;
        }
        check_positive("scene.link_radius_m", s.link_radius_m)?;
        check_positive("scene.tip_pad_radius_m", s.tip_pad_radius_m)?;
        check_positive("scene.finger_friction", s.finger_friction)?;
        check_positive("scene.thumb_pad_friction", s.thumb_pad_friction)?;
        check_positive("scene.support_half_thickness_m", s.support_half_thickness_m)?;
        for (i, v) in s.thumb_pad_half_extents_m.iter().enumerate() {
            check_positive(&format!("scene.thumb_pad_half_extents_m[{i}]"), *v)?;
        }
        for (i, v) in s.thumb_pad_top_m.iter().chain(s.gravity_m_per_s2.iter()).enumerate() {
            if !v.is_finite() {
                return Err(invalid(
                    if i < 3 { "scene.thumb_pad_top_m" } else { "scene.gravity_m_per_s2" },
                    *v,
                    "must be finite",
                ));
            }
        }
        for (i, v) in s.thumb_pad_tilt_rad.iter().enumerate() {
            // Beyond ±π/2 the "top" face points away from the fingertip.
            if !(v.is_finite() && v.abs() < std::f64::consts::FRAC_PI_2) {
                return Err(invalid(
                    &format!("scene.thumb_pad_tilt_rad[{i}]"),
                    *v,
                    "must be finite and within (−π/2, π/2)",
                ));
            }
        }
        let g = &self.core.geometry;
        for (i, q) in s.start_posture_rad.iter().enumerate() {
            let [lo, hi] = g.joint_limits_rad[i];
            if !(q.is_finite() && *q >= lo && *q <= hi) {
                return Err(invalid(&format!("scene.start_posture_rad[{i}]"), *q, "must lie within the joint limits"));
            }
        }
        let o = &s.object;
        check_positive("scene.object.size_m", o.size_m)?;
        check_positive("scene.object.mass_kg", o.mass_kg)?;
        check_positive("scene.object.friction", o.friction)?;
        for v in o.offset_m {
            if !v.is_finite() {
                return Err(invalid("scene.object.offset_m", v, "must be finite"));
            }
        }
        if !o.yaw_rad.is_finite() {
            return Err(invalid("scene.object.yaw_rad", o.yaw_rad, "must be finite"));
        }
        self.timing.validate()?;
        let f = &self.failure;
        check_positive("failure.hard_tendon_force_n", f.hard_tendon_force_n)?;
        check_positive("failure.joint_limit_excess_rad", f.joint_limit_excess_rad)?;
        check_positive("failure.max_joint_speed_rad_s", f.max_joint_speed_rad_s)?;
        Ok(())
    }
}

impl TimingParams {
    /// Checks the clocks and solver settings; the error names the first invalid field.
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] naming the field (`timing.…`).
    pub fn validate(&self) -> Result<(), CoreError> {
        let t = self;
        check_positive("timing.control_dt_s", t.control_dt_s)?;
        if t.control_dt_s > 0.001 + 1e-12 {
            return Err(invalid("timing.control_dt_s", t.control_dt_s, "control ticks must run at ≥ 1 kHz"));
        }
        for (name, v) in [
            ("timing.ticks_per_step", t.ticks_per_step),
            ("timing.physics_substeps", t.physics_substeps),
            ("timing.ticks_per_physics_step", t.ticks_per_physics_step),
            ("timing.solver_iterations", t.solver_iterations),
            ("timing.solver_pgs_iterations", t.solver_pgs_iterations),
        ] {
            if v == 0 || v > 1000 {
                return Err(invalid(name, v as f64, "must be in 1..=1000"));
            }
        }
        let period = t.ticks_per_physics_step;
        if period > 1 && t.physics_substeps > 1 {
            let why = "physics steps longer than a tick exclude timing.physics_substeps > 1";
            return Err(invalid("timing.ticks_per_physics_step", period as f64, why));
        }
        if t.ticks_per_step % period != 0 {
            let why = format!("must divide timing.ticks_per_step ({})", t.ticks_per_step);
            return Err(invalid("timing.ticks_per_physics_step", period as f64, why));
        }
        check_positive("timing.static_contact_hz", t.static_contact_hz)?;
        check_positive("timing.contact_hz", t.contact_hz)?;
        check_positive("timing.contact_damping_ratio", t.contact_damping_ratio)?;
        Ok(())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod tests {
    use super::*;

    fn field_of(e: CoreError) -> String {
        match e {
            CoreError::InvalidParameter { field, .. } => field,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn params_capsule_is_named_parsed_and_serialised_lowercase() {
        assert!(ObjectShape::NAMES.contains(&"capsule"));
        for name in ObjectShape::NAMES {
            let shape = ObjectShape::parse(name).unwrap();
            let p = SimParams::from_toml_str(&format!("[scene.object]\nshape = \"{name}\"")).unwrap();
            assert_eq!(p.scene.object.shape, shape);
        }
        assert_eq!(ObjectShape::parse("capsule").unwrap(), ObjectShape::Capsule);
        assert!(ObjectShape::parse("Capsule").is_err());
        assert_eq!(
            toml::to_string(&ObjectParams { shape: ObjectShape::Capsule, ..Default::default() })
                .unwrap()
                .lines()
                .next(),
            Some("shape = \"capsule\"")
        );
    }

    #[test]
    fn params_yaw_and_tilt_default_to_zero_and_are_validated() {
        // Old configurations (without the new keys) still parse, to the old behaviour.
        let p = SimParams::from_toml_str("[scene]\nthumb_pad_friction = 0.9\n[scene.object]\nsize_m = 0.01").unwrap();
        assert_eq!((p.scene.object.yaw_rad, p.scene.thumb_pad_tilt_rad), (0.0, [0.0, 0.0]));
        let p = SimParams::from_toml_str("[scene]\nthumb_pad_tilt_rad = [0.1, -0.2]\n[scene.object]\nyaw_rad = 0.7")
            .unwrap();
        assert_eq!((p.scene.object.yaw_rad, p.scene.thumb_pad_tilt_rad), (0.7, [0.1, -0.2]));
        let mut p = SimParams::default();
        p.scene.object.yaw_rad = f64::NAN;
        assert_eq!(field_of(p.validate().unwrap_err()), "scene.object.yaw_rad");
        let mut p = SimParams::default();
        p.scene.thumb_pad_tilt_rad = [0.0, 1.6];
        assert_eq!(field_of(p.validate().unwrap_err()), "scene.thumb_pad_tilt_rad[1]");
        p.scene.thumb_pad_tilt_rad = [f64::INFINITY, 0.0];
        assert_eq!(field_of(p.validate().unwrap_err()), "scene.thumb_pad_tilt_rad[0]");
    }
}
