//! The scene's bodies as readouts, so that a viewer outside the Rust renderer can draw the scene:
//! one named list ([`BODIES`]) — the palm, each finger link, the fingertip pad, the thumb pad, the
//! object and the support — with each one's shape in its own frame ([`bodies`], fixed for an
//! episode) and its pose in the palm frame ([`body_poses`], per step or per control tick).
//!
//! A body's frame is its collider's (for a link: the link's, whose origin is the joint it turns
//! about); the ab/adduction link has no collider and is a bare frame at the MCP.

use rapier3d_f64::prelude::*;

use crate::render::base_colour;
use crate::scene::{Handles, Part, World};

/// The bodies, in layout order. This list is the layout of [`body_poses`].
pub const BODIES: [&str; 9] = [
    "palm",
    "abduction_link",
    "proximal_link",
    "middle_link",
    "distal_link",
    "fingertip_pad",
    "thumb_pad",
    "object",
    "support",
];

/// Values per body pose: position [m] (3), then orientation as a unit quaternion (w, x, y, z),
/// the convention of the object's readout.
pub const POSE_LEN: usize = 7;

/// A body's geometry in its own frame [m].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
pub enum BodyShape {
    /// No geometry: a frame only (the ab/adduction link).
    Frame,
    /// A sphere centred on the frame's origin.
    Ball {
        /// Radius [m].
        radius_m: f64,
    },
    /// A box centred on the frame's origin, along its axes.
    Cuboid {
        /// Half extents along x, y, z [m].
        half_extents_m: [f64; 3],
    },
    /// A capsule around the segment from `a_m` to `b_m`.
    Capsule {
        /// Segment start [m].
        a_m: [f64; 3],
        /// Segment end [m].
        b_m: [f64; 3],
        /// Radius [m].
        radius_m: f64,
    },
    /// A cylinder centred on the frame's origin with its axis along the frame's y (parry's).
    Cylinder {
        /// Half the height along y [m].
        half_height_m: f64,
        /// Radius [m].
        radius_m: f64,
    },
}

/// One body of [`BODIES`] with its geometry and the renderer's colour.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Body {
    /// Its name in [`BODIES`].
    pub name: &'static str,
    /// Geometry in the body's frame.
    #[serde(flatten)]
    pub shape: BodyShape,
    /// The renderer's base colour (RGB), grey for the bare frame.
    pub colour: [u8; 3],
}

/// Where a body's pose is read: a collider (drawn) or a rigid body (a bare frame).
#[derive(Clone, Copy)]
enum Source {
    Collider(ColliderHandle),
    Frame(RigidBodyHandle),
}

/// The source of each of [`BODIES`], in order.
fn sources(h: &Handles) -> [Source; 9] {
    // The link capsules are the `Finger` parts, inserted proximal to distal; the palm is a `Palm`.
    let mut fingers = h.parts.iter().filter(|(_, p)| *p == Part::Finger).map(|(c, _)| *c);
    let mut next = || fingers.next().map_or(Source::Frame(h.links[0]), Source::Collider);
    let links = [next(), next(), next()];
    let palm =
        h.parts.iter().find(|(_, p)| *p == Part::Palm).map_or(Source::Frame(h.palm), |(c, _)| Source::Collider(*c));
    [
        palm,
        Source::Frame(h.links[0]),
        links[0],
        links[1],
        links[2],
        Source::Collider(h.tip_collider),
        Source::Collider(h.thumb_pad_collider),
        Source::Collider(h.object_collider),
        Source::Collider(h.support_collider),
    ]
}

fn shape_of(shape: &dyn Shape) -> BodyShape {
    let a3 = |v: Vector| [v.x, v.y, v.z];
    if let Some(b) = shape.as_ball() {
        BodyShape::Ball { radius_m: b.radius }
    } else if let Some(c) = shape.as_cuboid() {
        BodyShape::Cuboid { half_extents_m: a3(c.half_extents) }
    } else if let Some(c) = shape.as_capsule() {
        BodyShape::Capsule { a_m: a3(c.segment.a), b_m: a3(c.segment.b), radius_m: c.radius }
    } else if let Some(c) = shape.as_cylinder() {
        BodyShape::Cylinder { half_height_m: c.half_height, radius_m: c.radius }
    } else {
        BodyShape::Frame
    }
}

/// The bodies of `world` in [`BODIES`] order, with their geometry and colour.
pub fn bodies(world: &World, handles: &Handles) -> [Body; 9] {
    let srcs = sources(handles);
    std::array::from_fn(|i| {
        let (shape, colour) = match srcs[i] {
            Source::Collider(c) => {
                let part = handles.parts.iter().find(|(h, _)| *h == c).map(|(_, p)| *p);
                (shape_of(world.colliders[c].shape()), part.map_or([128, 128, 128], base_colour))
            }
            Source::Frame(_) => (BodyShape::Frame, [128, 128, 128]),
        };
        Body { name: BODIES[i], shape, colour }
    })
}

/// The pose of every body of `world` in [`BODIES`] order, [`POSE_LEN`] values each, appended to
/// `out`; and whether each body takes part in the simulation (a withdrawn support does not).
pub fn body_poses(world: &World, handles: &Handles, out: &mut Vec<f64>) -> [bool; 9] {
    let mut enabled = [true; 9];
    for (i, s) in sources(handles).into_iter().enumerate() {
        let pose = match s {
            Source::Collider(c) => {
                let co = &world.colliders[c];
                enabled[i] = co.is_enabled();
                // From the parent body: a collider's own pose is synced only by a physics step
                // (stale in a world just built or reset).
                match (co.parent(), co.position_wrt_parent()) {
                    (Some(b), Some(rel)) => *world.bodies[b].position() * *rel,
                    _ => *co.position(),
                }
            }
            Source::Frame(b) => *world.bodies[b].position(),
        };
        let (t, r) = (pose.translation, pose.rotation);
        out.extend_from_slice(&[t.x, t.y, t.z, r.w, r.x, r.y, r.z]);
    }
    enabled
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::params::{SceneParams, TimingParams};
    use tendon_core::FingerGeometry;

    fn world() -> (World, Handles) {
        crate::scene::build(&SceneParams::default(), &FingerGeometry::default(), &TimingParams::default()).unwrap()
    }

    #[test]
    fn bodies_name_every_collider_once_and_the_abduction_frame() {
        let (w, h) = world();
        let b = bodies(&w, &h);
        assert_eq!(b.map(|b| b.name), BODIES);
        assert_eq!(b[1].shape, BodyShape::Frame);
        let drawn = b.iter().filter(|b| b.shape != BodyShape::Frame).count();
        assert_eq!(drawn, h.parts.len(), "every collider is one body");
        assert!(matches!(b[2].shape, BodyShape::Capsule { .. }));
        assert!(
            matches!(b[5].shape, BodyShape::Ball { radius_m } if radius_m == SceneParams::default().tip_pad_radius_m)
        );
        assert_eq!(b[7].colour, base_colour(Part::Object));
    }

    #[test]
    fn body_poses_follow_the_bodies_before_any_step_with_unit_quaternions() {
        let (w, h) = world();
        let mut out = Vec::new();
        let enabled = body_poses(&w, &h, &mut out);
        assert_eq!(out.len(), POSE_LEN * BODIES.len());
        for row in out.chunks(POSE_LEN) {
            let n = row[3..].iter().map(|v| v * v).sum::<f64>();
            assert!((n - 1.0).abs() < 1e-12);
        }
        // Before any step the colliders' own poses are stale: the pad is where its link puts it.
        let tip = (*w.bodies[h.links[3]].position() * *w.colliders[h.tip_collider].position_wrt_parent().unwrap())
            .translation;
        assert_ne!(tip, w.colliders[h.tip_collider].position().translation);
        assert_eq!(&out[5 * POSE_LEN..5 * POSE_LEN + 3], &[tip.x, tip.y, tip.z]);
        let obj = w.bodies[h.object].position();
        assert_eq!(
            &out[7 * POSE_LEN..8 * POSE_LEN],
            &[
                obj.translation.x,
                obj.translation.y,
                obj.translation.z,
                obj.rotation.w,
                obj.rotation.x,
                obj.rotation.y,
                obj.rotation.z
            ]
        );
        assert_eq!(enabled, [true; 9]);
    }
}
