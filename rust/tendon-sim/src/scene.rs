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

/// Extent of the object along palm z (the pinch axis) [m].
pub fn object_half_height(shape: ObjectShape, size_m: f64) -> f64 {
    match shape {
        ObjectShape::Sphere | ObjectShape::Box | ObjectShape::Cylinder => size_m,
    }
}

fn unwrap_joint(h: Option<MultibodyJointHandle>) -> Result<MultibodyJointHandle, CoreError> {
    h.ok_or_else(|| CoreError::InvalidParameter { field: "scene".into(), value: "multibody".into(), reason: "rapier rejected the finger's joint topology".into() })
}

/// Builds the world at the start posture.
pub fn build(scene: &SceneParams, geometry: &FingerGeometry, timing: &TimingParams) -> Result<(World, Handles), CoreError> {
    let mut params = IntegrationParameters {
        dt: timing.control_dt_s / timing.physics_substeps as f64,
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
    params.static_contact_softness = SpringCoefficients { natural_frequency: timing.static_contact_hz, damping_ratio: timing.contact_damping_ratio };
    params.contact_softness = SpringCoefficients { natural_frequency: timing.contact_hz, damping_ratio: timing.contact_damping_ratio };
    let mut w = World {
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
    };
    let mut parts = Vec::new();
    let finger_groups = InteractionGroups::new(FINGER, WORLD, InteractionTestMode::And);
    let world_groups = InteractionGroups::new(WORLD, FINGER | WORLD, InteractionTestMode::And);

    let palm = w.bodies.insert(RigidBodyBuilder::fixed());
    let c = w.colliders.insert_with_parent(
        ColliderBuilder::cuboid(0.025, 0.03, 0.012).translation(Vector::new(-0.03, 0.0, 0.0)).collision_groups(InteractionGroups::new(PALM, Group::NONE, InteractionTestMode::And)),
        palm,
        &mut w.bodies,
    );
    parts.push((c, Part::Palm));

    // Links. Their initial poses are irrelevant: multibody forward kinematics sets them.
    let [l1, l2, l3] = geometry.link_lengths_m;
    let r = scene.link_radius_m;
    let ab = w.bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false).additional_mass_properties(MassProperties::new(Vector::ZERO, scene.link_masses_kg[0], Vector::splat(1e-8))));
    let mut links = vec![ab];
    let mut tip_collider = ColliderHandle::invalid();
    for (k, len) in [l1, l2, l3].into_iter().enumerate() {
        let b = w.bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false));
        let is_distal = k == 2;
        // The distal capsule stops short so that the fingertip pad is the tip.
        let end = if is_distal { (len - scene.tip_pad_radius_m).max(0.2 * len) } else { len };
        let mass = scene.link_masses_kg[k + 1];
        let capsule_mass = if is_distal { 0.7 * mass } else { mass };
        let c = w.colliders.insert_with_parent(
            ColliderBuilder::capsule_from_endpoints(Vector::ZERO, Vector::new(end, 0.0, 0.0), r).mass(capsule_mass).friction(scene.finger_friction).collision_groups(finger_groups),
            b,
            &mut w.bodies,
        );
        parts.push((c, Part::Finger));
        if is_distal {
            tip_collider = w.colliders.insert_with_parent(
                ColliderBuilder::ball(scene.tip_pad_radius_m).translation(Vector::new(len, 0.0, 0.0)).mass(mass - capsule_mass).friction(scene.finger_friction).collision_groups(finger_groups),
                b,
                &mut w.bodies,
            );
            parts.push((tip_collider, Part::FingerTip));
        }
        links.push(b);
    }
    let links: [RigidBodyHandle; 4] = [links[0], links[1], links[2], links[3]];

    // Joint 1 about z (ab/adduction), joints 2–4 about y (flexion), as in tendon-core's
    // kinematics; joints 1 and 2 co-located at the MCP.
    let axes_local = [Vector::Z, Vector::Y, Vector::Y, Vector::Y];
    let anchors = [Vector::ZERO, Vector::ZERO, Vector::new(l1, 0.0, 0.0), Vector::new(l2, 0.0, 0.0)];
    let parents = [palm, links[0], links[1], links[2]];
    let mut joints = Vec::with_capacity(4);
    for i in 0..4 {
        let [lo, hi] = geometry.joint_limits_rad[i];
        let j = RevoluteJointBuilder::new(axes_local[i]).local_anchor1(anchors[i]).local_anchor2(Vector::ZERO).limits([lo, hi]);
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

    // Thumb pad: fixed box whose top face is at `thumb_pad_top_m`.
    let he = scene.thumb_pad_half_extents_m;
    let top = arr(scene.thumb_pad_top_m);
    let pad_body = w.bodies.insert(RigidBodyBuilder::fixed());
    let thumb_pad_collider = w.colliders.insert_with_parent(
        ColliderBuilder::cuboid(he[0], he[1], he[2]).translation(top - Vector::Z * he[2]).friction(scene.thumb_pad_friction).collision_groups(world_groups),
        pad_body,
        &mut w.bodies,
    );
    parts.push((thumb_pad_collider, Part::ThumbPad));

    // Object resting on the thumb pad.
    let o = &scene.object;
    let hz = object_half_height(o.shape, o.size_m);
    let object_start = top + Vector::new(o.offset_m[0], o.offset_m[1], hz);
    let object = w.bodies.insert(RigidBodyBuilder::dynamic().translation(object_start).can_sleep(false).ccd_enabled(false));
    let shape = match o.shape {
        ObjectShape::Sphere => ColliderBuilder::ball(o.size_m),
        ObjectShape::Box => ColliderBuilder::cuboid(o.size_m, o.size_m, o.size_m),
        ObjectShape::Cylinder => ColliderBuilder::cylinder(o.size_m, o.size_m), // axis along y
    };
    let object_collider = w.colliders.insert_with_parent(shape.mass(o.mass_kg).friction(o.friction).collision_groups(world_groups), object, &mut w.bodies);
    parts.push((object_collider, Part::Object));

    // Support: a plate under the object along gravity (none without gravity).
    let g = arr(scene.gravity_m_per_s2);
    let down = if g.length() > 0.0 { g / g.length() } else { -Vector::Y };
    let t = scene.support_half_thickness_m;
    let extent_down = match o.shape {
        ObjectShape::Sphere | ObjectShape::Cylinder => o.size_m,
        ObjectShape::Box => o.size_m * (down.x.abs() + down.y.abs() + down.z.abs()),
    };
    let rot = Rotation::from_rotation_arc(Vector::Y, -down);
    let support_body = w.bodies.insert(RigidBodyBuilder::fixed());
    let support_collider = w.colliders.insert_with_parent(
        ColliderBuilder::cuboid(o.size_m * 1.5, t, o.size_m * 1.5)
            .position(Pose::from_parts(object_start + down * (extent_down + t), rot))
            .friction(o.friction)
            .collision_groups(world_groups)
            .enabled(g.length() > 0.0),
        support_body,
        &mut w.bodies,
    );
    parts.push((support_collider, Part::Support));

    let handles = Handles { palm, links, joints, axes_local, tip_collider, thumb_pad_collider, object, object_collider, support_collider, parts, object_start };
    Ok((w, handles))
}
