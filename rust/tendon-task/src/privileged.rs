//! The privileged block: what a simulation knows and a deployed policy does not — the true
//! (noise- and latency-free) observation, the object's true state relative to the pads, the true
//! contact, the episode's drawn parameters, the disturbance acting now and the target force
//! ahead. It is for critics, teachers and oracles (asymmetric actor–critic, distillation), never
//! for a deployable policy. One list ([`PRIVILEGED`]) gives its layout (in the spec) and what
//! [`write`] puts in it.

use std::f64::consts::PI;

use tendon_sim::params::ObjectShape;
use tendon_sim::Readouts;

use crate::episode::PinchEpisode;
use crate::layout::{Field, ObsSink};
use crate::spec::PinchSpec;

/// How far ahead the target force profile is given [s].
pub const TARGET_AHEAD_S: f64 = 1.0;

/// The shapes in the order of the `object_shape` one-hot.
pub const SHAPES: [ObjectShape; 4] =
    [ObjectShape::Sphere, ObjectShape::Box, ObjectShape::Cylinder, ObjectShape::Capsule];

/// One field of the privileged block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Privileged {
    /// The object's position relative to this episode's thumb pad top centre (its drawn offset
    /// applied).
    ObjectRelThumbPad,
    /// The object's position relative to the fingertip.
    ObjectRelTip,
    /// The object's velocity relative to the fingertip's.
    ObjectVelocityRelTip,
    /// The object's angular velocity.
    ObjectAngularVelocity,
    /// Whether the fingertip touches anything.
    Contact,
    /// The contact point relative to the fingertip (zeros without contact).
    ContactPointRelTip,
    /// The object's shape, one-hot in the order of [`SHAPES`].
    ObjectShape,
    /// Object size, mass, friction and yaw.
    ObjectParams,
    /// The thumb pad's drawn offset, tilt and friction.
    ThumbPad,
    /// The tendon stiffness scale of the episode (controller and plant).
    TendonStiffnessScale,
    /// The plant's model error: routing radii scales, stiffness scale, pretension scale.
    PlantError,
    /// Noise scale, observation latency and action latency.
    Sensing,
    /// The impulse applied at the start of the coming step.
    Impulse,
    /// The pull acting over the coming step.
    Pull,
    /// The target grip force at each of the next policy steps.
    TargetForceAhead,
}

impl Privileged {
    /// Number of entries with `ahead` steps of target force.
    pub fn len(self, ahead: usize) -> usize {
        match self {
            Self::ObjectRelThumbPad
            | Self::ObjectRelTip
            | Self::ObjectVelocityRelTip
            | Self::ObjectAngularVelocity
            | Self::ContactPointRelTip
            | Self::Sensing
            | Self::Impulse
            | Self::Pull => 3,
            Self::Contact | Self::TendonStiffnessScale => 1,
            Self::ObjectShape | Self::ObjectParams => 4,
            Self::ThumbPad => 6,
            Self::PlantError => 7,
            Self::TargetForceAhead => ahead,
        }
    }
}

const fn f(name: &'static str, low: f64, high: f64, unit: &'static str, doc: &'static str) -> Field {
    Field { name, low, high, unit, doc }
}

/// The privileged block after the true observation (which comes first, in the observation's
/// layout), in order.
pub const PRIVILEGED: [(Privileged, Field); 15] = [
    (
        Privileged::ObjectRelThumbPad,
        f("object_rel_thumb_pad", -0.5, 0.5, "m", "true object position − this episode's thumb pad top centre"),
    ),
    (Privileged::ObjectRelTip, f("object_rel_tip", -0.5, 0.5, "m", "true object position − fingertip position")),
    (
        Privileged::ObjectVelocityRelTip,
        f("object_velocity_rel_tip", -10.0, 10.0, "m/s", "true object velocity − fingertip velocity"),
    ),
    (
        Privileged::ObjectAngularVelocity,
        f("object_angular_velocity", -100.0, 100.0, "rad/s", "true object angular velocity"),
    ),
    (Privileged::Contact, f("contact", 0.0, 1.0, "1", "the fingertip touches something (1) or not (0)")),
    (
        Privileged::ContactPointRelTip,
        f(
            "contact_point_rel_tip",
            -0.05,
            0.05,
            "m",
            "fingertip contact point − fingertip position (zeros without contact)",
        ),
    ),
    (Privileged::ObjectShape, f("object_shape", 0.0, 1.0, "1", "object shape one-hot: sphere, box, cylinder, capsule")),
    (
        Privileged::ObjectParams,
        f("object_params", -PI, PI, "m, kg, 1, rad", "object size (radius or half-extent), mass, friction, start yaw"),
    ),
    (
        Privileged::ThumbPad,
        f("thumb_pad", -PI, PI, "m, rad, 1", "thumb pad offset (x, y, z), tilt (about x, about y), friction"),
    ),
    (
        Privileged::TendonStiffnessScale,
        f("tendon_stiffness_scale", 0.0, 10.0, "1", "the episode's tendon stiffness scale (model and plant)"),
    ),
    (
        Privileged::PlantError,
        f(
            "plant_error",
            0.0,
            10.0,
            "1",
            "the plant's routing radii scales R₁…R₅, tendon stiffness scale, pretension scale",
        ),
    ),
    (
        Privileged::Sensing,
        f("sensing", 0.0, 100.0, "1, steps, steps", "sensor noise scale, observation latency, action latency"),
    ),
    (
        Privileged::Impulse,
        f("impulse", -10.0, 10.0, "N·s", "impulse on the object at the start of the coming step (palm frame)"),
    ),
    (Privileged::Pull, f("pull", -100.0, 100.0, "N", "pull on the object over the coming step (palm frame)")),
    (
        Privileged::TargetForceAhead,
        f("target_force_ahead", 0.0, 10.0, "N", "the target grip force 1, 2, … policy steps ahead (the next second)"),
    ),
];

/// Policy steps of target force in the block (the next [`TARGET_AHEAD_S`]).
pub fn ahead_steps(dt_s: f64) -> usize {
    (TARGET_AHEAD_S / dt_s).round().max(1.0) as usize
}

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|k| a[k] - b[k])
}

/// Writes the fields of [`PRIVILEGED`] for `episode` after `steps` policy steps, from the true
/// readouts `r`.
pub fn write(spec: &PinchSpec, episode: &PinchEpisode, steps: u64, r: &Readouts, s: &mut dyn ObsSink) {
    let (scene, c) = (&episode.scene, &episode.conditions);
    let dt = spec.dt_s();
    let (t0, t1) = (steps as f64 * dt, (steps + 1) as f64 * dt);
    let pad_top: [f64; 3] = std::array::from_fn(|k| spec.pad_top_m()[k] + scene.pad.offset_m[k]);
    for (p, field) in &PRIVILEGED {
        match p {
            Privileged::ObjectRelThumbPad => s.field(field, &sub(&r.object_position, &pad_top)),
            Privileged::ObjectRelTip => s.field(field, &sub(&r.object_position, &r.tip_position)),
            Privileged::ObjectVelocityRelTip => s.field(field, &sub(&r.object_linear_velocity, &r.tip_velocity)),
            Privileged::ObjectAngularVelocity => s.field(field, &r.object_angular_velocity),
            Privileged::Contact => s.field(field, &[f64::from(u8::from(r.in_contact))]),
            Privileged::ContactPointRelTip => {
                let rel = if r.in_contact { sub(&r.tip_contact_point, &r.tip_position) } else { [0.0; 3] };
                s.field(field, &rel)
            }
            Privileged::ObjectShape => s.field(field, &SHAPES.map(|k| f64::from(u8::from(k == scene.object.shape)))),
            Privileged::ObjectParams => {
                let o = &scene.object;
                s.field(field, &[o.size_m, o.mass_kg, o.friction, o.yaw_rad])
            }
            Privileged::ThumbPad => {
                let (d, t) = (scene.pad.offset_m, scene.pad.tilt_rad);
                s.field(field, &[d[0], d[1], d[2], t[0], t[1], scene.pad.friction])
            }
            Privileged::TendonStiffnessScale => s.field(field, &[scene.tendon_stiffness_scale]),
            Privileged::PlantError => {
                let (k, e) = (scene.plant.routing_radii_scale, &scene.plant);
                s.field(field, &[k[0], k[1], k[2], k[3], k[4], e.tendon_stiffness_scale, e.pretension_scale])
            }
            Privileged::Sensing => {
                s.field(field, &[c.noise_scale, f64::from(c.obs_latency_steps), f64::from(c.action_latency_steps)])
            }
            // The same rules the step applies (`Pinch::disturb`) over the coming step [t0, t1).
            Privileged::Impulse => s.field(field, &c.impulse_in(t0, t1).unwrap_or([0.0; 3])),
            Privileged::Pull => s.field(field, &c.pull_in(t0, t1)),
            Privileged::TargetForceAhead => {
                let ahead: Vec<f64> =
                    (1..=ahead_steps(dt) as u64).map(|k| episode.target_after(steps + k, dt)).collect();
                s.field(field, &ahead)
            }
        }
    }
}
