//! Passive settling: with zero targets (the `torque` law with τ_d = 0 and no PD gains, i.e.
//! only pretension and the inner loop), a finger released with joint velocities dissipates
//! its kinetic energy and never gains any over 10 s.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use nalgebra::DVector;
use tendon_core::{JointLaw, JointTargets, Law, Targets};
use tendon_fixtures::limits;
use tendon_sim::{PlantKind, SimParams};

#[test]
fn passive_settling_dissipates_energy() {
    let mut p = SimParams::default();
    p.core.joint.kp_nm_per_rad = 0.0;
    p.core.joint.kd_nms_per_rad = 0.0;
    p.scene.object.offset_m = [0.0, 0.06]; // out of reach
    p.scene.gravity_m_per_s2 = [0.0; 3];
    let mut sim = limits::sim(p.clone(), Law::Joint(JointLaw::Torque), PlantKind::Rapier);
    let t = Targets::Joint(JointTargets::position(DVector::from_column_slice(&p.scene.start_posture_rad)));
    // Excite: a short torque pulse on every joint, then zero targets.
    let mut kick = JointTargets::position(DVector::from_column_slice(&p.scene.start_posture_rad));
    kick.tau_d = DVector::from_vec(vec![0.02, -0.05, 0.03, 0.02]);
    limits::run(&mut sim, &Targets::Joint(kick), 3);
    let energy = |sim: &tendon_sim::Sim| sim.rapier().unwrap().kinetic_energy_j();
    let e0 = energy(&sim);
    assert!(e0 > 1e-6, "excited: {e0}");
    // 10 s in 1 s windows: the peak kinetic energy of each window must not exceed the last.
    let mut window_peaks = Vec::new();
    for _ in 0..10 {
        let mut peak: f64 = 0.0;
        for _ in 0..50 {
            limits::run(&mut sim, &t, 1);
            peak = peak.max(energy(&sim));
        }
        window_peaks.push(peak);
    }
    println!(
        "kinetic energy after the kick {e0:.3e} J; 1 s window peaks {:?}",
        window_peaks.iter().map(|e| format!("{e:.2e}")).collect::<Vec<_>>()
    );
    assert!(window_peaks[0] <= e0 * 1.01);
    for w in window_peaks.windows(2) {
        assert!(w[1] <= w[0] * 1.01 + 1e-12, "energy grew: {:?}", window_peaks);
    }
    assert!(*window_peaks.last().unwrap() < 1e-3 * e0, "not settled: {:?}", window_peaks);
}
