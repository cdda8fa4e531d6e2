//! Decoupling in free space on the rapier plant (App. C, (18), (29)): the paper's analysis
//! neglects gravity ("Gravity can be neglected, too"), so these runs switch it off and move the
//! object out of reach. Figures print with `--nocapture`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use nalgebra::{DVector, Vector3};
use tendon_core::{CartesianLaw, CartesianTargets, JointLaw, JointTargets, Law, Targets};
use tendon_fixtures::limits;
use tendon_sim::{PlantKind, SimParams};

fn free_params() -> SimParams {
    let mut p = SimParams::default();
    p.scene.gravity_m_per_s2 = [0.0; 3];
    p.scene.object.offset_m = [0.0, 0.06];
    p
}

/// Peak |Δq_k| over a 0.6 s response to a 0.05 rad step of joint 3, relative to joint 3's.
fn joint_coupling(law: JointLaw) -> [f64; 4] {
    let p = free_params();
    let mut sim = limits::sim(p.clone(), Law::Joint(law), PlantKind::Rapier);
    let q0 = DVector::from_column_slice(&p.scene.start_posture_rad);
    let mut t = JointTargets::position(q0.clone());
    t.q_d[2] += 0.05;
    let mut peak = [0.0f64; 4];
    for out in limits::run(&mut sim, &Targets::Joint(t), 30) {
        let tr = out.trace.unwrap();
        for k in 0..out.ticks {
            for j in 0..4 {
                peak[j] = peak[j].max((tr.q[4 * k + j] - q0[j]).abs());
            }
        }
    }
    assert!(!sim.readouts().in_contact);
    let q3 = peak[2];
    assert!(q3 > 0.045, "{law}: joint 3 moved {q3}");
    peak.map(|v| v / q3)
}

#[test]
fn generic_joint_law_decouples_and_torque_law_couples() {
    let g = joint_coupling(JointLaw::Generic);
    let t = joint_coupling(JointLaw::Torque);
    println!("rapier, q_d step of joint 3: peak |Δq_j| / |Δq_3|  generic: j1 {:.4} j2 {:.4} j4 {:.4}   torque: j1 {:.4} j2 {:.4} j4 {:.4}", g[0], g[1], g[3], t[0], t[1], t[3]);
    for j in [0, 1, 3] {
        assert!(g[j] < 0.05, "generic: joint {} moved {:.3} of joint 3", j + 1, g[j]);
    }
    assert!(t[0] > 0.2 && t[3] > 0.2, "torque: joints 1/4 coupled by {:.3}/{:.3}", t[0], t[3]);
}

/// Peak off-axis / on-axis endpoint excursion after a 3 mm x_d step along `axis`.
fn cartesian_coupling(law: CartesianLaw, axis: usize) -> f64 {
    let p = free_params();
    let mut sim = limits::sim(p, Law::Cartesian(law), PlantKind::Rapier);
    let x0 = Vector3::from(sim.readouts().tip_position);
    let mut x_d = x0;
    x_d[axis] += if axis == 2 { 0.003 } else { -0.003 };
    let t = Targets::Cartesian(CartesianTargets { x_d, xdot_d: Vector3::zeros(), f_d: Vector3::zeros() });
    let mut peak = [0.0f64; 3];
    for out in limits::run(&mut sim, &t, 30) {
        let tr = out.trace.unwrap();
        for k in 0..out.ticks {
            for j in 0..3 {
                peak[j] = peak[j].max((tr.tip_position[3 * k + j] - x0[j]).abs());
            }
        }
    }
    assert!(peak[axis] > 0.0025, "{law}: moved {} along {axis}", peak[axis]);
    (0..3).filter(|&j| j != axis).map(|j| peak[j]).fold(0.0, f64::max) / peak[axis]
}

#[test]
fn generic_cartesian_law_moves_the_tip_along_the_commanded_axis() {
    let mut worst_generic: f64 = 0.0;
    let mut worst_transpose: f64 = 0.0;
    for axis in 0..3 {
        let g = cartesian_coupling(CartesianLaw::Generic, axis);
        let t = cartesian_coupling(CartesianLaw::Transpose, axis);
        println!("rapier, x_d step along axis {axis}: off-axis / on-axis tip motion  generic {g:.4}  transpose {t:.4}");
        worst_generic = worst_generic.max(g);
        worst_transpose = worst_transpose.max(t);
    }
    assert!(worst_generic < 0.10, "generic: {worst_generic}");
    assert!(worst_transpose > 2.0 * worst_generic, "transpose {worst_transpose} vs generic {worst_generic}");
}
