//! Named readouts from the rapier world: joint state, fingertip pose, contact force with
//! friction, object state.

use nalgebra::Vector3;
use rapier3d_f64::prelude::*;
use rapier3d_f64::utils::OrthonormalBasis;

use crate::convert::to_na;
use crate::scene::{Handles, World};

/// The fingertip's contact with everything it touches.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ContactReading {
    /// Force the fingertip exerts on its environment, in the palm frame, normal and friction
    /// parts [N] — the f of (8), so that τ = Jᵀf at rest.
    pub force_n: Vector3<f64>,
    /// Impulse-weighted contact point in the palm frame [m] (zero without contact).
    pub point_m: Vector3<f64>,
    /// Whether any solver contact carried an impulse this step.
    pub in_contact: bool,
}

/// Sums the solver impulses (normal along the manifold normal, friction along the solver's
/// tangent basis t₁ = d.orthonormal_vector(), t₂ = d × t₁ with d = −n, as rapier 0.36 builds
/// it) of every pair involving the fingertip collider, divided by the step.
///
/// rapier applies the stored impulses to the pair's first collider along d; the force on the
/// fingertip therefore flips sign when it is the second, and the force it *exerts* is the
/// negative of the force it receives.
pub fn tip_contact(world: &World, handles: &Handles) -> ContactReading {
    let dt = world.params.dt;
    let tip = handles.tip_collider;
    let mut received = Vector::ZERO;
    let mut point = Vector::ZERO;
    let mut weight = 0.0;
    let tip_pose = world.colliders.get(tip).map(|c| *c.position());
    for pair in world.narrow_phase.contact_pairs_with(tip) {
        let tip_is_first = pair.collider1 == tip;
        let sign = if tip_is_first { 1.0 } else { -1.0 };
        for m in pair.solver_manifolds() {
            let d = -m.data.normal;
            let t1 = d.orthonormal_vector();
            let t2 = d.cross(t1);
            for sc in &m.data.solver_contacts {
                let Some(&id) = sc.contact_indices().first() else { continue };
                let Some(p) = m.points.get(id as usize) else { continue };
                let data = &p.data;
                let impulse = d * data.impulse + t1 * data.tangent_impulse.x + t2 * data.tangent_impulse.y;
                received += impulse * (sign / dt);
                let w = data.impulse.abs();
                let local = if tip_is_first { p.local_p1 } else { p.local_p2 };
                if let Some(pose) = tip_pose {
                    point += pose.transform_point(local) * w;
                    weight += w;
                }
            }
        }
    }
    let in_contact = weight > 0.0;
    ContactReading {
        force_n: -to_na(received),
        point_m: if in_contact { to_na(point / weight) } else { Vector3::zeros() },
        in_contact,
    }
}

/// Joint angles and velocities of the multibody [rad], [rad/s].
pub fn joint_state(world: &World, handles: &Handles) -> ([f64; 4], [f64; 4]) {
    let mut q = [0.0; 4];
    let mut qd = [0.0; 4];
    for i in 0..4 {
        if let Some((mb, link_id)) = world.multibody_joints.get(handles.joints[i]) {
            if let Some(link) = mb.link(link_id) {
                // A revolute joint's free DoF is its angular x coordinate (index 3).
                q[i] = link.joint.coords()[3];
                qd[i] = mb.joint_velocity(link).iter().next().copied().unwrap_or(f64::NAN);
            }
        }
    }
    (q, qd)
}

/// Fingertip pad centre (the endpoint x) and its velocity, in the palm frame [m], [m/s].
pub fn tip_state(world: &World, handles: &Handles, distal_length_m: f64) -> (Vector3<f64>, Vector3<f64>) {
    let rb = &world.bodies[handles.links[3]];
    let p = rb.position().transform_point(Vector::new(distal_length_m, 0.0, 0.0));
    (to_na(p), to_na(rb.velocity_at_point(p)))
}

/// World axis of joint i (child rotation × local axis).
pub fn joint_axis(world: &World, handles: &Handles, i: usize) -> Vector {
    world.bodies[handles.links[i]].position().rotation * handles.axes_local[i]
}

/// Joint torques produced by a force `f` [N] acting on the distal link at `p` [m]:
/// Q_k = a_k·((p − o_k) × f), i.e. Jᵀ(p)f with J the point Jacobian (for the static check).
pub fn joint_torques_of_tip_force(world: &World, handles: &Handles, p: &Vector3<f64>, f: &Vector3<f64>) -> [f64; 4] {
    let (p, f) = (Vector::new(p.x, p.y, p.z), Vector::new(f.x, f.y, f.z));
    let mut tau = [0.0; 4];
    for (k, t) in tau.iter_mut().enumerate() {
        let o = world.bodies[handles.links[k]].position().translation;
        *t = joint_axis(world, handles, k).dot((p - o).cross(f));
    }
    tau
}

/// Kinetic energy of the finger's links [J].
pub fn links_kinetic_energy(world: &World, handles: &Handles) -> f64 {
    handles.links.iter().map(|h| world.bodies[*h].kinetic_energy()).sum()
}
