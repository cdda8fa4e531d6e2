//! Guards of the rapier patch set (patches/rapier/): where a patch's fast path must not apply,
//! the patched rapier does what the published one does.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use rapier3d_f64::prelude::*;
use tendon_sim::scene::{self, World};
use tendon_sim::SimParams;

fn world() -> (World, scene::Handles) {
    let p = SimParams::default();
    scene::build(&p.scene, &p.core.geometry, &p.timing).unwrap()
}

/// The nominal world after `steps` physics steps.
fn stepped(steps: usize) -> (World, scene::Handles) {
    let (mut w, h) = world();
    let mut pipeline = PhysicsPipeline::new();
    for _ in 0..steps {
        w.step(&mut pipeline);
    }
    (w, h)
}

/// Every link body's pose and velocity, bit for bit.
fn state(w: &World, h: &scene::Handles) -> Vec<u64> {
    let mut out = Vec::new();
    for b in h.links.iter().chain([&h.object]) {
        let rb = &w.bodies[*b];
        let p = rb.position();
        for v in [p.translation.to_array(), rb.linvel().to_array(), rb.angvel().to_array()] {
            out.extend(v.iter().map(|x| x.to_bits()));
        }
        out.extend(p.rotation.to_array().iter().map(|x| x.to_bits()));
    }
    out
}

/// Patch 0001 skips the start-of-step forward kinematics when nothing changed. Joint coordinates
/// changed between steps (here: a displacement of every joint) must still reach the step: it
/// must equal the step of a world whose forward kinematics was run by hand after the same change.
#[test]
fn joint_coordinates_changed_between_steps_reach_the_next_step() {
    let (mut a, h) = stepped(20);
    let mut b = a.clone();
    let disp = [0.05, -0.1, 0.2, 0.15];
    let (mb, _) = a.multibody_joints.get_mut(h.joints[0]).unwrap();
    mb.apply_displacements(&disp);
    let (mb, _) = b.multibody_joints.get_mut(h.joints[0]).unwrap();
    mb.apply_displacements(&disp);
    mb.forward_kinematics(&b.bodies, true);
    mb.update_rigid_bodies(&mut b.bodies, true);
    let before = state(&a, &h);
    let (mut pa, mut pb) = (PhysicsPipeline::new(), PhysicsPipeline::new());
    for _ in 0..5 {
        a.step(&mut pa);
        b.step(&mut pb);
        assert_eq!(state(&a, &h), state(&b, &h));
    }
    assert_ne!(state(&a, &h), before, "the displaced joints moved the links");
}

/// A link body's pose set by the user between steps is overwritten by forward kinematics in
/// rapier (the multibody's joint coordinates are the state): so it is with the patch.
#[test]
fn a_link_pose_set_by_the_user_is_overridden_by_the_joint_coordinates() {
    let (mut a, h) = stepped(20);
    let mut b = a.clone();
    let (mut pa, mut pb) = (PhysicsPipeline::new(), PhysicsPipeline::new());
    let moved = *a.bodies[h.links[2]].position() * Pose::translation(0.01, 0.0, 0.0);
    a.bodies[h.links[2]].set_position(moved, true);
    a.step(&mut pa);
    b.step(&mut pb);
    assert_eq!(state(&a, &h), state(&b, &h));
}

/// Patch 0002 builds the mass matrix from each link's leading jacobian columns. It must still be
/// M = Σᵢ Jᵢᵀ Mᵢ Jᵢ + armature over the links with the full jacobians: compared through rapier's
/// diag(M⁻¹) (`dof_inverse_inertia`) in a flexed, moving posture.
#[test]
fn the_mass_matrix_is_the_sum_over_the_links_of_jt_m_j() {
    let (mut w, h) = world();
    let (mb, _) = w.multibody_joints.get_mut(h.joints[0]).unwrap();
    mb.apply_displacements(&[0.1, 0.4, 0.6, 0.3]);
    let mut pipeline = PhysicsPipeline::new();
    for _ in 0..30 {
        w.step(&mut pipeline);
    }
    let (mb, _) = w.multibody_joints.get_mut(h.joints[0]).unwrap();
    let got = mb.dof_inverse_inertia(&w.bodies);
    let n = got.len();
    assert_eq!(n, 4);
    let mut m = nalgebra::DMatrix::<f64>::zeros(n, n);
    for (i, link) in mb.links().enumerate() {
        let mp = w.bodies[link.rigid_body_handle()].mass_properties();
        let (mass, ii) = (mp.effective_mass(), mp.effective_angular_inertia());
        let inertia = [[ii.m11, ii.m12, ii.m13], [ii.m12, ii.m22, ii.m23], [ii.m13, ii.m23, ii.m33]];
        let mut mi = nalgebra::Matrix6::<f64>::zeros();
        for r in 0..3 {
            mi[(r, r)] = mass[r];
            for c in 0..3 {
                mi[(3 + r, 3 + c)] = inertia[r][c];
            }
        }
        let j = mb.body_jacobian(i);
        m += j.transpose() * mi * j;
    }
    for k in 0..n {
        m[(k, k)] += mb.armature()[k];
    }
    let want = m.try_inverse().unwrap().diagonal();
    for k in 0..n {
        assert!((got[k] - want[k]).abs() <= 1e-9 * want[k].abs(), "dof {k}: {} vs {}", got[k], want[k]);
    }
}

/// Patch 0003 adds `dt²·K` of a joint-space stiffness set by the user to the mass matrix the step
/// solves with, and nothing else: the step's augmented mass differs from a step without it by
/// exactly that, and an empty `K` steps bit for bit as the published rapier.
#[test]
fn an_implicit_stiffness_adds_dt2_k_to_the_mass_matrix_and_an_empty_one_nothing() {
    let (a, h) = stepped(20);
    let (mut b, mut c) = (a.clone(), a.clone());
    let mut a = a;
    let k = nalgebra::DMatrix::<f64>::from_fn(4, 4, |i, j| if i == j { 2.0 } else { 0.3 + 0.1 * (i + j) as f64 });
    b.multibody_joints.get_mut(h.joints[0]).unwrap().0.set_implicit_stiffness(&k);
    let (mb, _) = c.multibody_joints.get_mut(h.joints[0]).unwrap();
    mb.set_implicit_stiffness(&k);
    mb.set_implicit_stiffness(&nalgebra::DMatrix::zeros(0, 0));
    assert_eq!(mb.implicit_stiffness().len(), 0);
    let (mut pa, mut pb, mut pc) = (PhysicsPipeline::new(), PhysicsPipeline::new(), PhysicsPipeline::new());
    a.step(&mut pa);
    b.step(&mut pb);
    c.step(&mut pc);
    assert_eq!(state(&a, &h), state(&c, &h), "an empty K is the published step");
    assert_ne!(state(&a, &h), state(&b, &h), "K changes the step");
    let mass = |w: &World| {
        let (mb, _) = w.multibody_joints.get(h.joints[0]).unwrap();
        // The LU is of the augmented mass: its inverse is M⁻¹, whose inverse is M.
        mb.inv_augmented_mass().try_inverse().unwrap().try_inverse().unwrap()
    };
    // Both worlds' last mass matrices were built at the same start-of-step state.
    let dt = a.params.dt;
    let diff = mass(&b) - mass(&a);
    for i in 0..4 {
        for j in 0..4 {
            let want = dt * dt * k[(i, j)];
            assert!((diff[(i, j)] - want).abs() <= 1e-9 * want.abs() + 1e-15, "({i}, {j}): {} vs {want}", diff[(i, j)]);
        }
    }
}

/// Patch 0006 keeps the energy guard's vectors (it runs when dt·max|q̇| ≥ 1e-3) across steps
/// instead of allocating them in every step. What a step leaves in them must not reach the next
/// one: a world restored from bytes (the vectors are not serialized, so they start empty and are
/// allocated on use) steps bit for bit as the world it was taken from, whose vectors are warm.
#[test]
fn the_energy_guard_vectors_carry_nothing_from_one_step_to_the_next() {
    let (mut a, h) = stepped(20);
    let (mb, _) = a.multibody_joints.get_mut(h.joints[0]).unwrap();
    // [rad/s]: dt·max|q̇| = 6e-3 at dt = 1 ms, so the guard runs.
    mb.generalized_velocity_mut().copy_from_slice(&[3.0, -4.0, 5.0, -6.0]);
    a.step(&mut PhysicsPipeline::new()); // the guard's vectors now hold this step's values
    let mut b: World = postcard::from_bytes(&postcard::to_allocvec(&a).unwrap()).unwrap();
    let (mut pa, mut pb) = (PhysicsPipeline::new(), PhysicsPipeline::new());
    let before = state(&a, &h);
    for _ in 0..10 {
        a.step(&mut pa);
        b.step(&mut pb);
        assert_eq!(state(&a, &h), state(&b, &h));
    }
    let (mb, _) = a.multibody_joints.get(h.joints[0]).unwrap();
    assert!(1e-3 * mb.generalized_velocity().amax() >= 1e-3, "the guard still runs after the last step");
    assert_ne!(state(&a, &h), before);
}

/// Patch 0007 replaces a joint-limit constraint by an empty one while its joint is within its
/// limits. Past a limit the constraint must still act: the three flexion joints driven into
/// their lower limits (extension, away from the object) are held at them.
#[test]
fn a_joint_driven_past_its_limit_is_still_held_by_it() {
    let limits = SimParams::default().core.geometry.joint_limits_rad;
    let (mut w, h) = stepped(20);
    let mut pipeline = PhysicsPipeline::new();
    let mut worst = [f64::NEG_INFINITY; 4]; // the deepest excursion past each limit [rad]
    for _ in 0..400 {
        // [rad/s], set before every step: 0.4 s of it would carry the joints 3.2 rad.
        let (mb, _) = w.multibody_joints.get_mut(h.joints[0]).unwrap();
        mb.generalized_velocity_mut().copy_from_slice(&[0.0, -8.0, -8.0, -8.0]);
        w.step(&mut pipeline);
        let (q, _) = tendon_sim::sensing::joint_state(&w, &h);
        for i in 0..4 {
            worst[i] = worst[i].max(limits[i][0] - q[i]).max(q[i] - limits[i][1]);
        }
    }
    let (q, _) = tendon_sim::sensing::joint_state(&w, &h);
    for (i, bound) in [(1, limits[1][0]), (2, limits[2][0]), (3, limits[3][0])] {
        assert!(worst[i] > 0.0 && worst[i] < 0.02, "joint {i}: {} rad past its limit at most", worst[i]);
        assert!((q[i] - bound).abs() < 0.02, "joint {i} held at {bound} rad: {}", q[i]);
    }
}
