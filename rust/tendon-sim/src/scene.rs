//! The rapier world: fixed palm, the finger as a 4-joint multibody (reduced coordinates), the
//! fingertip pad, a fixed thumb pad, a free object and a withdrawable support.

use rapier3d_f64::prelude::*;
use tendon_core::{CoreError, FingerGeometry};

use crate::convert::arr;
use crate::params::{ObjectShape, SceneParams, TimingParams};

/// Collision groups: the finger never collides with the palm (overlapping at the MCP).
const FINGER: Group = Group::GROUP_1;
const PALM: Group = Group::GROUP_2;
const WORLD: Group = Group::GROUP_3;

/// Everything rapier steps, bundled so that a snapshot is one `clone()` (or one serde value).
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct World {
    /// Gravity [m/s²].
    pub gravity: Vector,
    /// Integration parameters.
    pub params: IntegrationParameters,
    /// Islands.
    pub islands: IslandManager,
    /// Broad phase (also the ray-cast BVH).
    pub broad_phase: DefaultBroadPhase,
    /// Narrow phase (contacts).
    pub narrow_phase: NarrowPhase,
    /// Bodies.
    pub bodies: RigidBodySet,
    /// Colliders.
    pub colliders: ColliderSet,
    /// Impulse joints (unused; required by the pipeline).
    pub impulse_joints: ImpulseJointSet,
    /// The finger's multibody joints.
    pub multibody_joints: MultibodyJointSet,
    /// Soft bodies (unused; required by the pipeline).
    pub soft_bodies: SoftBodySet,
    /// CCD solver.
    pub ccd_solver: CCDSolver,
}

impl World {
    /// One physics step.
    pub fn step(&mut self, pipeline: &mut PhysicsPipeline) {
        pipeline.step(
            self.gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd_solver,
            &(),
            &(),
        );
    }
}

/// What a collider is, for sensing and rendering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Part {
    /// Palm.
    Palm,
    /// A phalanx capsule.
    Finger,
    /// The fingertip pad.
    FingerTip,
    /// The thumb pad.
    ThumbPad,
    /// The grasped object.
    Object,
    /// The support.
    Support,
}

/// Handles into the world.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Handles {
    /// Palm body (fixed).
    pub palm: RigidBodyHandle,
    /// Link bodies: ab/adduction link, proximal, middle, distal.
    pub links: [RigidBodyHandle; 4],
    /// Joint handles (each belongs to the child link).
    pub joints: [MultibodyJointHandle; 4],
    /// Joint axes in the child's local frame.
    pub axes_local: [Vector; 4],
    /// Fingertip pad collider.
    pub tip_collider: ColliderHandle,
    /// Thumb pad collider.
    pub thumb_pad_collider: ColliderHandle,
    /// Object body and collider.
    pub object: RigidBodyHandle,
    /// Object collider.
    pub object_collider: ColliderHandle,
    /// Support collider.
    pub support_collider: ColliderHandle,
    /// Every collider with its part, for sensing and rendering.
    pub parts: Vec<(ColliderHandle, Part)>,
    /// Object start position [m].
    pub object_start: Vector,
}

/// Extent of the unrotated object along palm z (the pinch axis) from its centre [m]; also its
/// extent along the pad normal at any yaw (a rotation about that normal).
pub fn object_half_height(shape: ObjectShape, size_m: f64) -> f64 {
    match shape {
        ObjectShape::Sphere | ObjectShape::Box | ObjectShape::Cylinder | ObjectShape::Capsule => size_m,
    }
}

/// The object's collision shape in its own frame (cylinder axis along y, capsule axis along x).
pub fn object_shape(shape: ObjectShape, size_m: f64) -> SharedShape {
    match shape {
        ObjectShape::Sphere => SharedShape::ball(size_m),
        ObjectShape::Box => SharedShape::cuboid(size_m, size_m, size_m),
        ObjectShape::Cylinder => SharedShape::cylinder(size_m, size_m),
        // Lying across gravity on the support: a capsule standing on its round end topples.
        ObjectShape::Capsule => SharedShape::capsule_x(size_m, size_m),
    }
}

/// Rotation of the thumb pad: about palm x by `tilt_rad[0]`, then about palm y by `tilt_rad[1]`
/// (extrinsic, so R = R_y · R_x). Zero tilts give the exact identity.
pub fn thumb_pad_rotation(tilt_rad: [f64; 2]) -> Rotation {
    Rotation::from_rotation_y(tilt_rad[1]) * Rotation::from_rotation_x(tilt_rad[0])
}

/// The object's start rotation: the pad's rotation, then `yaw_rad` about the pad normal.
pub fn object_start_rotation(tilt_rad: [f64; 2], yaw_rad: f64) -> Rotation {
    thumb_pad_rotation(tilt_rad) * Rotation::from_rotation_z(yaw_rad)
}

/// How far a convex `shape` rotated by `rotation` reaches from its centre along the unit
/// direction `dir`: max p·dir over its points p [m], from parry's support map. `None` for a
/// shape without one (every object shape has one).
pub fn extent_along(shape: &SharedShape, rotation: Rotation, dir: Vector) -> Option<f64> {
    // In the shape's frame, so that the support point is the unrotated shape's.
    let local = rotation.inverse() * dir;
    shape.as_support_map().map(|s| s.local_support_point(local).dot(local))
}

fn unwrap_joint(h: Option<MultibodyJointHandle>) -> Result<MultibodyJointHandle, CoreError> {
    h.ok_or_else(|| CoreError::InvalidParameter {
        field: "scene".into(),
        value: "multibody".into(),
        reason: "rapier rejected the finger's joint topology".into(),
    })
}

/// Worlds built by this process (see [`builds`]).
static BUILDS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// How many worlds [`build`] has built in this process: a diagnostic of what costs time (a
/// task's spec builds none; an env builds one per reset).
pub fn builds() -> u64 {
    BUILDS.load(std::sync::atomic::Ordering::Relaxed)
}

/// Builds the world at the start posture. Bodies, colliders and joints are inserted in one fixed
/// order (palm, links, joints, thumb pad, object, support): rapier's handles and its solver order
/// follow it, and so do trajectories.
pub fn build(
    scene: &SceneParams,
    geometry: &FingerGeometry,
    timing: &TimingParams,
) -> Result<(World, Handles), CoreError> {
    BUILDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let mut w = empty_world(scene, timing);
    let mut parts = Vec::new();
    let palm = insert_palm(&mut w, &mut parts);
    let (links, tip_collider) = insert_links(&mut w, scene, geometry, &mut parts);
    let (joints, axes_local) = insert_joints(&mut w, scene, geometry, palm, links)?;
    let top = arr(scene.thumb_pad_top_m);
    let pad_rot = thumb_pad_rotation(scene.thumb_pad_tilt_rad);
    let thumb_pad_collider = insert_thumb_pad(&mut w, scene, top, pad_rot, &mut parts);
    let (object, object_collider, object_start) = insert_object(&mut w, scene, top, pad_rot, &mut parts)?;
    let support_collider = insert_support(&mut w, scene, object_start, &mut parts)?;
    let handles = Handles {
        palm,
        links,
        joints,
        axes_local,
        tip_collider,
        thumb_pad_collider,
        object,
        object_collider,
        support_collider,
        parts,
        object_start,
    };
    Ok((w, handles))
}

/// A world without bodies, with the integration parameters of `timing`.
fn empty_world(scene: &SceneParams, timing: &TimingParams) -> World {
    let mut params = IntegrationParameters {
        dt: timing.control_dt_s * timing.ticks_per_physics_step as f64 / timing.physics_substeps as f64,
        num_solver_iterations: timing.solver_iterations,
        num_internal_pgs_iterations: timing.solver_pgs_iterations,
        friction_in_bias_pass: timing.friction_in_bias_pass,
        ..Default::default()
    };
    // Finger-scale tolerances (defaults are tuned for metre-sized bodies): 0.2 mm penetration
    // slop and 2 mm speculative margin, no contact recycling (a recycled contact stays stale
    // until bodies move 5 cm, far more than a fingertip's workspace).
    params.normalized_allowed_linear_error = 0.0002;
    params.normalized_prediction_distance = 0.002;
    params.contact_recycling = false;
    // No CCD: the object has it off and the finger links move < 1 mm per 1 ms step; rapier's
    // automatic fast-body CCD pass still cost ~1.5 % of a step (callgrind) for nothing.
    params.max_ccd_substeps = 0;
    params.static_contact_softness =
        SpringCoefficients { natural_frequency: timing.static_contact_hz, damping_ratio: timing.contact_damping_ratio };
    params.contact_softness =
        SpringCoefficients { natural_frequency: timing.contact_hz, damping_ratio: timing.contact_damping_ratio };
    World {
        gravity: arr(scene.gravity_m_per_s2),
        params,
        islands: IslandManager::new(),
        broad_phase: DefaultBroadPhase::default(),
        narrow_phase: NarrowPhase::new(),
        bodies: RigidBodySet::new(),
        colliders: ColliderSet::new(),
        impulse_joints: ImpulseJointSet::new(),
        multibody_joints: MultibodyJointSet::new(),
        soft_bodies: SoftBodySet::new(),
        ccd_solver: CCDSolver::new(),
    }
}

/// The finger's collision groups: finger against world, world against finger and world.
fn groups() -> (InteractionGroups, InteractionGroups) {
    (
        InteractionGroups::new(FINGER, WORLD, InteractionTestMode::And),
        InteractionGroups::new(WORLD, FINGER | WORLD, InteractionTestMode::And),
    )
}

/// The fixed palm (it collides with nothing).
fn insert_palm(w: &mut World, parts: &mut Vec<(ColliderHandle, Part)>) -> RigidBodyHandle {
    let palm = w.bodies.insert(RigidBodyBuilder::fixed());
    let c = w.colliders.insert_with_parent(
        ColliderBuilder::cuboid(0.025, 0.03, 0.012)
            .translation(Vector::new(-0.03, 0.0, 0.0))
            .collision_groups(InteractionGroups::new(PALM, Group::NONE, InteractionTestMode::And)),
        palm,
        &mut w.bodies,
    );
    parts.push((c, Part::Palm));
    palm
}

/// The four link bodies (ab/adduction, proximal, middle, distal with the fingertip pad).
/// Their initial poses are irrelevant: multibody forward kinematics sets them.
fn insert_links(
    w: &mut World,
    scene: &SceneParams,
    geometry: &FingerGeometry,
    parts: &mut Vec<(ColliderHandle, Part)>,
) -> ([RigidBodyHandle; 4], ColliderHandle) {
    let (finger_groups, _) = groups();
    let r = scene.link_radius_m;
    let ab =
        w.bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false).additional_mass_properties(MassProperties::new(
            Vector::ZERO,
            scene.link_masses_kg[0],
            Vector::splat(1e-8),
        )));
    let mut links = vec![ab];
    let mut tip_collider = ColliderHandle::invalid();
    for (k, len) in geometry.link_lengths_m.into_iter().enumerate() {
        let b = w.bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false));
        let is_distal = k == 2;
        // The distal capsule stops short so that the fingertip pad is the tip.
        let end = if is_distal { (len - scene.tip_pad_radius_m).max(0.2 * len) } else { len };
        let mass = scene.link_masses_kg[k + 1];
        let capsule_mass = if is_distal { 0.7 * mass } else { mass };
        let c = w.colliders.insert_with_parent(
            ColliderBuilder::capsule_from_endpoints(Vector::ZERO, Vector::new(end, 0.0, 0.0), r)
                .mass(capsule_mass)
                .friction(scene.finger_friction)
                .collision_groups(finger_groups),
            b,
            &mut w.bodies,
        );
        parts.push((c, Part::Finger));
        if is_distal {
            tip_collider = w.colliders.insert_with_parent(
                ColliderBuilder::ball(scene.tip_pad_radius_m)
                    .translation(Vector::new(len, 0.0, 0.0))
                    .mass(mass - capsule_mass)
                    .friction(scene.finger_friction)
                    .collision_groups(finger_groups),
                b,
                &mut w.bodies,
            );
            parts.push((tip_collider, Part::FingerTip));
        }
        links.push(b);
    }
    ([links[0], links[1], links[2], links[3]], tip_collider)
}

/// The four revolute joints, with limits and damping, at the start posture. Joint 1 about z
/// (ab/adduction), joints 2–4 about y (flexion), as in tendon-core's kinematics; joints 1 and 2
/// co-located at the MCP.
fn insert_joints(
    w: &mut World,
    scene: &SceneParams,
    geometry: &FingerGeometry,
    palm: RigidBodyHandle,
    links: [RigidBodyHandle; 4],
) -> Result<([MultibodyJointHandle; 4], [Vector; 4]), CoreError> {
    let [l1, l2, _] = geometry.link_lengths_m;
    let axes_local = [Vector::Z, Vector::Y, Vector::Y, Vector::Y];
    let anchors = [Vector::ZERO, Vector::ZERO, Vector::new(l1, 0.0, 0.0), Vector::new(l2, 0.0, 0.0)];
    let parents = [palm, links[0], links[1], links[2]];
    let mut joints = Vec::with_capacity(4);
    for i in 0..4 {
        let [lo, hi] = geometry.joint_limits_rad[i];
        let j = RevoluteJointBuilder::new(axes_local[i])
            .local_anchor1(anchors[i])
            .local_anchor2(Vector::ZERO)
            .limits([lo, hi]);
        joints.push(unwrap_joint(w.multibody_joints.insert(parents[i], links[i], j, true))?);
    }
    let joints = [joints[0], joints[1], joints[2], joints[3]];
    if let Some((mb, _)) = w.multibody_joints.get_mut(joints[0]) {
        // Collapse the free root now so that DoF i is joint i from the start.
        mb.forward_kinematics(&w.bodies, false);
        mb.damping_mut().copy_from_slice(&scene.joint_damping_nms_per_rad);
        mb.apply_displacements(&scene.start_posture_rad);
        mb.forward_kinematics(&w.bodies, false);
        mb.update_rigid_bodies(&mut w.bodies, true);
    }
    Ok((joints, axes_local))
}

/// The thumb pad: a fixed box whose top face is centred at `top`, tilted by `pad_rot` about it.
fn insert_thumb_pad(
    w: &mut World,
    scene: &SceneParams,
    top: Vector,
    pad_rot: Rotation,
    parts: &mut Vec<(ColliderHandle, Part)>,
) -> ColliderHandle {
    let he = scene.thumb_pad_half_extents_m;
    let pad_body = w.bodies.insert(RigidBodyBuilder::fixed());
    let c = w.colliders.insert_with_parent(
        ColliderBuilder::cuboid(he[0], he[1], he[2])
            .position(Pose::from_parts(top + pad_rot * (-Vector::Z * he[2]), pad_rot))
            .friction(scene.thumb_pad_friction)
            .collision_groups(groups().1),
        pad_body,
        &mut w.bodies,
    );
    parts.push((c, Part::ThumbPad));
    c
}

/// The object flush on the thumb pad: at (offset, half-height) in the pad frame, rotated with
/// the pad and then yawed about its normal (which leaves the extent along the normal unchanged).
/// Returns its body, collider and start position [m].
fn insert_object(
    w: &mut World,
    scene: &SceneParams,
    top: Vector,
    pad_rot: Rotation,
    parts: &mut Vec<(ColliderHandle, Part)>,
) -> Result<(RigidBodyHandle, ColliderHandle, Vector), CoreError> {
    let o = &scene.object;
    let hz = object_half_height(o.shape, o.size_m);
    let object_start = top + pad_rot * Vector::new(o.offset_m[0], o.offset_m[1], hz);
    let object_rot = object_start_rotation(scene.thumb_pad_tilt_rad, o.yaw_rad);
    let object = w.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(Pose::from_parts(object_start, object_rot))
            .can_sleep(false)
            .ccd_enabled(false),
    );
    let c = w.colliders.insert_with_parent(
        ColliderBuilder::new(object_shape(o.shape, o.size_m))
            .mass(o.mass_kg)
            .friction(o.friction)
            .collision_groups(groups().1),
        object,
        &mut w.bodies,
    );
    parts.push((c, Part::Object));
    Ok((object, c, object_start))
}

/// The support: a plate under the object along gravity (disabled without gravity), touching
/// the rotated object's lowest point along gravity.
fn insert_support(
    w: &mut World,
    scene: &SceneParams,
    object_start: Vector,
    parts: &mut Vec<(ColliderHandle, Part)>,
) -> Result<ColliderHandle, CoreError> {
    let o = &scene.object;
    let g = arr(scene.gravity_m_per_s2);
    let down = if g.length() > 0.0 { g / g.length() } else { -Vector::Y };
    let object_rot = object_start_rotation(scene.thumb_pad_tilt_rad, o.yaw_rad);
    let extent_down = extent_along(&object_shape(o.shape, o.size_m), object_rot, down).ok_or_else(|| {
        CoreError::InvalidParameter {
            field: "scene.object.shape".into(),
            value: format!("{:?}", o.shape),
            reason: "the shape has no support map".into(),
        }
    })?;
    let t = scene.support_half_thickness_m;
    let rot = Rotation::from_rotation_arc(Vector::Y, -down);
    let support_body = w.bodies.insert(RigidBodyBuilder::fixed());
    let c = w.colliders.insert_with_parent(
        ColliderBuilder::cuboid(o.size_m * 1.5, t, o.size_m * 1.5)
            .position(Pose::from_parts(object_start + down * (extent_down + t), rot))
            .friction(o.friction)
            .collision_groups(groups().1)
            .enabled(g.length() > 0.0),
        support_body,
        &mut w.bodies,
    );
    parts.push((c, Part::Support));
    Ok(c)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use rapier3d_f64::parry::query;

    const SHAPES: [ObjectShape; 4] =
        [ObjectShape::Sphere, ObjectShape::Box, ObjectShape::Cylinder, ObjectShape::Capsule];

    fn scene_with(shape: ObjectShape, tilt_rad: [f64; 2], yaw_rad: f64) -> SceneParams {
        let mut s = SceneParams::default();
        s.object.shape = shape;
        s.object.yaw_rad = yaw_rad;
        s.object.offset_m = [0.002, -0.001];
        s.thumb_pad_tilt_rad = tilt_rad;
        s
    }

    fn world_of(scene: &SceneParams) -> (World, Handles) {
        build(scene, &FingerGeometry::default(), &TimingParams::default()).unwrap()
    }

    fn angle(a: Rotation, b: Rotation) -> f64 {
        a.angle_between(b)
    }

    /// Signed distance between two colliders (< 0: penetration) [m].
    fn gap(w: &World, a: ColliderHandle, b: ColliderHandle) -> f64 {
        let (ca, cb) = (&w.colliders[a], &w.colliders[b]);
        query::contact(ca.position(), ca.shape(), cb.position(), cb.shape(), 0.01).unwrap().expect("within 1 cm").dist
    }

    #[test]
    fn scene_object_collider_has_the_configured_shape() {
        let s = 0.012;
        for shape in SHAPES {
            let (w, h) = world_of(&scene_with(shape, [0.0; 2], 0.0));
            let c = w.colliders[h.object_collider].shape();
            match shape {
                ObjectShape::Sphere => assert_eq!(c.as_ball().unwrap().radius, s),
                ObjectShape::Box => assert_eq!(c.as_cuboid().unwrap().half_extents, Vector::splat(s)),
                ObjectShape::Cylinder => {
                    let cy = c.as_cylinder().unwrap();
                    assert_eq!((cy.radius, cy.half_height), (s, s));
                }
                ObjectShape::Capsule => {
                    // Axis along local x, which is palm x in the unrotated start pose.
                    let cap = c.as_capsule().unwrap();
                    assert_eq!((cap.radius, cap.half_height()), (s, s));
                    assert_eq!((cap.segment.a, cap.segment.b), (Vector::new(-s, 0.0, 0.0), Vector::new(s, 0.0, 0.0)));
                }
            }
            assert_eq!(*w.bodies[h.object].rotation(), Rotation::IDENTITY);
            assert_eq!(w.bodies[h.object].mass(), 0.03);
        }
    }

    #[test]
    fn scene_object_half_height_is_the_support_map_extent_along_the_pad_normal() {
        for shape in SHAPES {
            let sh = object_shape(shape, 0.01);
            for yaw in [0.0, 0.3, -1.2, 2.5] {
                let e = extent_along(&sh, Rotation::from_rotation_z(yaw), Vector::Z).unwrap();
                assert!((e - object_half_height(shape, 0.01)).abs() < 1e-15, "{shape:?} yaw {yaw}: {e}");
            }
            // Down along palm −y every shape reaches `size`; along x the capsule reaches its
            // half-length plus radius.
            let down = extent_along(&sh, Rotation::IDENTITY, -Vector::Y).unwrap();
            assert!((down - 0.01).abs() < 1e-15, "{shape:?}: {down}");
            let along = extent_along(&sh, Rotation::IDENTITY, Vector::X).unwrap();
            assert!(
                (along - if shape == ObjectShape::Capsule { 0.02 } else { 0.01 }).abs() < 1e-15,
                "{shape:?}: {along}"
            );
        }
        // A box rotated 45° about z reaches its half-diagonal along x.
        let e = extent_along(
            &object_shape(ObjectShape::Box, 0.01),
            Rotation::from_rotation_z(std::f64::consts::FRAC_PI_4),
            Vector::X,
        )
        .unwrap();
        assert!((e - 0.01 * 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn scene_object_yaw_is_its_start_rotation_about_the_pinch_axis() {
        let (w0, h0) = world_of(&scene_with(ObjectShape::Box, [0.0; 2], 0.0));
        let (w, h) = world_of(&scene_with(ObjectShape::Box, [0.0; 2], 0.4));
        let b = &w.bodies[h.object];
        assert!(angle(*b.rotation(), Rotation::from_rotation_z(0.4)) < 1e-12);
        assert_eq!(
            b.translation(),
            w0.bodies[h0.object].translation(),
            "yaw about the normal leaves the start position"
        );
        assert_eq!(h.object_start, b.translation());
    }

    #[test]
    fn scene_pad_is_tilted_about_its_top_face_centre() {
        let tilt = [0.2, -0.15];
        let scene = scene_with(ObjectShape::Box, tilt, 0.0);
        let (w, h) = world_of(&scene);
        let pose = w.colliders[h.thumb_pad_collider].position();
        let expect = Rotation::from_rotation_y(-0.15) * Rotation::from_rotation_x(0.2);
        assert!(angle(pose.rotation, expect) < 1e-15);
        // The top-face centre stays at `thumb_pad_top_m`.
        let top_centre = pose.translation + pose.rotation * Vector::new(0.0, 0.0, scene.thumb_pad_half_extents_m[2]);
        assert!((top_centre - arr(scene.thumb_pad_top_m)).length() < 1e-15);
        // Untilted: the exact identity, as before the tilt existed.
        let (w, h) = world_of(&SceneParams::default());
        assert_eq!(w.colliders[h.thumb_pad_collider].position().rotation, Rotation::IDENTITY);
    }

    #[test]
    fn scene_object_starts_flush_on_the_tilted_pad_and_on_the_support() {
        let tilt = [0.15, -0.1];
        for shape in SHAPES {
            // A yawed capsule rests on a round end and rolls down to lie on its side: unyawed
            // here, as every shape must rest still.
            let yaw = if shape == ObjectShape::Capsule { 0.0 } else { 0.3 };
            let scene = scene_with(shape, tilt, yaw);
            let (mut w, h) = world_of(&scene);
            let pad_rot = thumb_pad_rotation(tilt);
            let b = &w.bodies[h.object];
            let expect = arr(scene.thumb_pad_top_m) + pad_rot * Vector::new(0.002, -0.001, 0.012);
            assert!((b.translation() - expect).length() < 1e-15, "{shape:?}");
            assert!(angle(*b.rotation(), pad_rot * Rotation::from_rotation_z(yaw)) < 1e-12);
            // Neither penetrating nor separated, from the pad nor from the support.
            for other in [h.thumb_pad_collider, h.support_collider] {
                let d = gap(&w, h.object_collider, other);
                assert!(d.abs() < 1e-9, "{shape:?}: gap {d}");
            }
            // Resting: a few physics steps barely move it.
            let start = w.bodies[h.object].translation();
            let mut pipeline = PhysicsPipeline::new();
            for _ in 0..20 {
                w.step(&mut pipeline);
            }
            let moved = (w.bodies[h.object].translation() - start).length();
            assert!(moved < 5e-4, "{shape:?} moved {moved} m");
        }
    }

    #[test]
    fn scene_default_object_holds_on_the_support_of_a_tilted_pad() {
        let scene = SceneParams { thumb_pad_tilt_rad: [0.2, 0.2], ..Default::default() };
        let (mut w, h) = world_of(&scene);
        let start = w.bodies[h.object].translation();
        let mut pipeline = PhysicsPipeline::new();
        for _ in 0..200 {
            w.step(&mut pipeline);
        }
        let moved = (w.bodies[h.object].translation() - start).length();
        assert!(moved < 5e-4, "moved {moved} m in 0.2 s");
        assert!(w.bodies[h.object].linvel().length() < 1e-3);
    }

    #[test]
    fn scene_support_touches_the_lowest_point_under_any_gravity() {
        // Gravity off the palm axes and a yawed, tilted box: the support map, not a per-shape rule.
        let mut scene = scene_with(ObjectShape::Box, [0.1, 0.05], 0.5);
        scene.gravity_m_per_s2 = [0.0, -8.0, -5.0];
        let (w, h) = world_of(&scene);
        let d = gap(&w, h.object_collider, h.support_collider);
        assert!(d.abs() < 1e-9, "gap {d}");
        // Without gravity there is no support.
        scene.gravity_m_per_s2 = [0.0; 3];
        let (w, h) = world_of(&scene);
        assert!(!w.colliders[h.support_collider].is_enabled());
    }
}
