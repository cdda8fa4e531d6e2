//! The physics rate (`timing.ticks_per_physics_step`): rapier at 500 Hz with the motors, springs
//! and inner loop at 1 kHz, and the implicit tendon springs (rapier patch 0003) that keep it stable.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use nalgebra::Vector3;
use tendon_core::{CartesianLaw, CartesianTargets, CoreError, Law, Targets};
use tendon_fixtures::ScriptedPinch;
use tendon_sim::{PlantKind, Readouts, Sim, SimParams};

fn params(ticks_per_physics_step: usize, implicit: bool) -> SimParams {
    let mut p = SimParams::default();
    p.timing.ticks_per_physics_step = ticks_per_physics_step;
    p.timing.implicit_tendon_springs = implicit;
    p
}

fn sim(p: SimParams) -> Sim {
    Sim::new(p, Law::Cartesian(CartesianLaw::Generic), PlantKind::Rapier).unwrap()
}

/// 150 policy steps (3 s) of the scripted pinch, support withdrawn at step 40: readouts after each.
fn pinch(p: SimParams) -> Vec<Readouts> {
    let mut s = sim(p);
    let mut script = ScriptedPinch::new(&s, 3.0);
    (0..150)
        .map(|k| {
            if k == 40 {
                s.set_support(false);
            }
            let t = script.update(&s);
            s.step(&t).unwrap();
            s.readouts()
        })
        .collect()
}

fn field_of(e: CoreError) -> String {
    match e {
        CoreError::InvalidParameter { field, .. } => field,
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

#[test]
fn ticks_per_physics_step_must_divide_the_policy_step_and_exclude_substeps() {
    for bad in [0, 3, 1001] {
        let e = params(bad, true).validate().unwrap_err();
        assert_eq!(field_of(e), "timing.ticks_per_physics_step", "{bad}");
    }
    let mut p = params(2, true);
    p.timing.physics_substeps = 2;
    assert_eq!(field_of(p.validate().unwrap_err()), "timing.ticks_per_physics_step");
    params(4, true).validate().unwrap();
}

/// The scripted pinch at 500 Hz physics (implicit springs) holds the object as at 1 kHz:
/// in contact through the hold, the object not dropped, the fingertip within 1 mm of the 1 kHz run's.
/// (With 2 PGS sweeps per physics step its grip force is not the 1 kHz one: see below.)
#[test]
fn the_pinch_at_500_hz_physics_holds_the_object_as_at_1_khz() {
    let fast = pinch(params(2, true));
    let base = pinch(SimParams::default());
    let (a, b) = (fast.last().unwrap(), base.last().unwrap());
    assert!(fast[45..].iter().all(|r| r.in_contact) && b.in_contact);
    for i in 0..3 {
        let d = a.tip_position[i] - b.tip_position[i];
        assert!(d.abs() < 1e-3, "tip axis {i}: {} vs {}", a.tip_position[i], b.tip_position[i]);
    }
    let drop = |r: &[Readouts]| r[40].object_position[1] - r[149].object_position[1];
    assert!(drop(&fast).abs() < 2e-3 && drop(&base).abs() < 2e-3, "{} {}", drop(&fast), drop(&base));
}

/// The open-loop pinch's grip force over the last second (f_d 3 N, x_d frozen at the contact) [N].
fn held_force(p: SimParams) -> f64 {
    let r = pinch(p);
    let last = &r[r.len() - 50..];
    last.iter().map(|r| -r.tip_force[2]).sum::<f64>() / last.len() as f64
}

/// rapier's contact solve converges over steps (warm-started PGS): at 500 Hz with the 1 kHz
/// setting's 2 sweeps per step it is left unconverged and the same f_d presses over 1 N harder;
/// with 8 sweeps per step the 500 Hz pinch presses as the 1 kHz one (within `tests/pinch.rs`'s
/// 0.3 N tolerance).
#[test]
fn the_500_hz_pinch_force_needs_more_contact_solver_sweeps() {
    let base = held_force(SimParams::default());
    let two = held_force(params(2, true));
    let mut p = params(2, true);
    p.timing.solver_pgs_iterations = 8;
    let eight = held_force(p);
    println!("open-loop pinch, 3 N: 1 kHz {base:.3} N; 500 Hz, 2 sweeps {two:.3} N, 8 sweeps {eight:.3} N");
    assert!((eight - base).abs() < 0.3, "8 sweeps: {eight} N vs {base} N at 1 kHz");
    assert!((two - base).abs() > 1.0, "2 sweeps: {two} N vs {base} N at 1 kHz");
}

/// Between physics steps the drive still runs: the tendon forces (measured from the motors and
/// the joints moving on along q̇) change at every 1 kHz tick, not only at every physics step.
#[test]
fn the_drive_runs_every_tick_between_physics_steps() {
    let mut p = params(2, true);
    p.timing.ticks_per_step = 2;
    let mut s = sim(p);
    s.set_recording(true);
    let mut script = ScriptedPinch::new(&s, 3.0);
    let mut forces = Vec::new();
    for _ in 0..20 {
        let t = script.update(&s);
        let out = s.step(&t).unwrap();
        forces.extend(out.trace.unwrap().tendon_forces);
    }
    let m = 8;
    let changed = forces.chunks(m).zip(forces.chunks(m).skip(1)).filter(|(a, b)| a != b).count();
    assert_eq!(changed, forces.len() / m - 1, "every tick moves the tendon forces");
}

/// Random Cartesian targets (the task's action box) for `steps` policy steps of `seeds` episodes:
/// how many episodes diverged.
fn diverged_episodes(p: SimParams, seeds: u64, steps: usize) -> usize {
    let mut diverged = 0;
    for seed in 0..seeds {
        let mut s = sim(p.clone());
        let mut x = 0x9e37_79b9_7f4a_7c15_u64 ^ seed;
        let mut u = |lo: f64, hi: f64| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            lo + (hi - lo) * (x >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..steps {
            let x_d = Vector3::new(u(0.032, 0.062), u(-0.015, 0.015), u(-0.095, -0.065));
            let f_d = Vector3::new(u(-2.0, 2.0), u(-2.0, 2.0), u(-8.0, 2.0));
            let t = Targets::Cartesian(CartesianTargets { x_d, xdot_d: Vector3::zeros(), f_d });
            if s.step(&t).is_err() {
                diverged += 1;
                break;
            }
        }
    }
    diverged
}

/// Without the implicit springs the stiff tendon–link mode is unstable at a 2 ms physics step
/// (ω²h² ≈ 3, beyond the explicit prediction's bound 1.6): why the option exists. With them,
/// random targets diverge no more often than at 1 kHz.
#[test]
fn implicit_tendon_springs_keep_500_hz_physics_stable_under_random_targets() {
    let base = diverged_episodes(SimParams::default(), 8, 60);
    let implicit = diverged_episodes(params(2, true), 8, 60);
    let explicit = diverged_episodes(params(2, false), 8, 60);
    assert!(implicit <= base, "{implicit} vs {base} at 1 kHz");
    assert!(explicit > base, "{explicit} vs {base} at 1 kHz");
}
