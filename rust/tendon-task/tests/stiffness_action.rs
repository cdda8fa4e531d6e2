//! The variable-impedance action (`stiffness_range_n_per_m`): its seventh component sets the
//! Cartesian stiffness kcp of eq. (27) when the action acts (after the action latency), a stiffer
//! spring pulls the fingertip harder towards the same x_d, snapshots keep it, and without a range
//! the task is the six-component one.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use tendon_sim::SimParams;
use tendon_task::{Pinch, PinchConfig, PinchOptions, Task};

fn task(range: Option<[f64; 2]>, latency: u32) -> Pinch {
    let config = PinchConfig {
        stiffness_range_n_per_m: range,
        action_latency_steps: [latency, latency],
        ..PinchConfig::default()
    };
    let mut t = Pinch::new(config, SimParams::default()).unwrap();
    t.reset(3, &PinchOptions::default()).unwrap();
    t
}

/// x_d 6 mm above and beside the start (free space, no contact), f_d = 0, stiffness component `a7`.
fn action(t: &Pinch, a7: f64) -> Vec<f64> {
    let x = t.readouts().tip_position;
    let mut a = t.spec().action_of([x[0] + 0.006, x[1], x[2] + 0.006], [0.0; 3], None).to_vec();
    a.truncate(t.action_len());
    if a.len() == 7 {
        a[6] = a7;
    }
    a
}

fn kcp(t: &Pinch) -> f64 {
    t.sim().controller().cartesian_gains().kcp_n_per_m
}

#[test]
fn the_seventh_component_sets_kcp_when_the_action_acts() {
    let range = [150.0, 3000.0];
    let mut t = task(Some(range), 0);
    for (a7, want) in [(-1.0, 150.0), (1.0, 3000.0), (0.0, (150.0_f64 * 3000.0).sqrt())] {
        let a = action(&t, a7);
        assert!(t.step(&a).error.is_none());
        assert!((kcp(&t) - want).abs() < 1e-9 * want, "a7 = {a7}: kcp {} against {want}", kcp(&t));
    }
    // Two steps of latency: the first two steps act the zero action (a7 = 0: the geometric mean).
    let mut late = task(Some(range), 2);
    let mut seen = Vec::new();
    for a7 in [-1.0, 1.0, -1.0] {
        let a = action(&late, a7);
        late.step(&a);
        seen.push(kcp(&late));
    }
    let mean = (150.0_f64 * 3000.0).sqrt();
    assert!(
        (seen[0] - mean).abs() < 1e-9 && (seen[1] - mean).abs() < 1e-9 && (seen[2] - 150.0).abs() < 1e-9,
        "{seen:?}"
    );
}

#[test]
fn a_stiffer_spring_moves_the_fingertip_further_towards_the_same_target() {
    let travel = |a7: f64| {
        let mut t = task(Some([150.0, 3000.0]), 0);
        let start = t.readouts().tip_position;
        for _ in 0..3 {
            let a = action(&t, a7);
            t.step(&a);
        }
        let x = t.readouts().tip_position;
        ((x[0] - start[0]).powi(2) + (x[2] - start[2]).powi(2)).sqrt()
    };
    let (soft, stiff) = (travel(-1.0), travel(1.0));
    assert!(stiff > 1.5 * soft && soft > 0.0, "3000 N/m: {stiff} m, 150 N/m: {soft} m");
}

#[test]
fn a_snapshot_keeps_the_stiffness_and_steps_bit_for_bit() {
    let mut t = task(Some([150.0, 3000.0]), 0);
    for a7 in [0.7, -0.4] {
        let a = action(&t, a7);
        t.step(&a);
    }
    let (mut restored, _) = Pinch::from_snapshot_bytes(&t.to_snapshot_bytes(None).unwrap()).unwrap();
    assert_eq!(kcp(&restored), kcp(&t));
    for a7 in [0.2, -0.9, 1.0] {
        let (a, b) = (action(&t, a7), action(&restored, a7));
        let (x, y) = (t.step(&a), restored.step(&b));
        assert_eq!(x.reward.to_bits(), y.reward.to_bits());
        assert_eq!(t.readouts().tip_position, restored.readouts().tip_position);
    }
}

#[test]
fn without_a_range_the_action_has_six_components_and_kcp_stays_the_paper_s() {
    let mut t = task(None, 0);
    assert_eq!(t.action_len(), 6);
    let a = action(&t, 0.0);
    assert_eq!(a.len(), 6);
    t.step(&a);
    assert_eq!(kcp(&t), SimParams::default().core.cartesian.kcp_n_per_m);
    let bad = PinchConfig { stiffness_range_n_per_m: Some([3000.0, 150.0]), ..PinchConfig::default() };
    let err = Pinch::new(bad, SimParams::default()).err().expect("a reversed range is refused").to_string();
    assert!(err.contains("stiffness_range_n_per_m"), "{err}");
    let zero = PinchConfig { stiffness_range_n_per_m: Some([0.0, 150.0]), ..PinchConfig::default() };
    assert!(Pinch::new(zero, SimParams::default()).is_err(), "kcp 0 N/m is outside the limits");
}
