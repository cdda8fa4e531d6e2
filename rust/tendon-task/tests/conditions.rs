//! The pinch task's benchmark conditions: each one is applied (in the rapier scene, the plant,
//! the observation, the action path) and reproducible per seed; the tiers draw reproducibly.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::needless_range_loop, missing_docs)]

use tendon_sim::{ObjectParams, ObjectShape, Readouts, SimParams};
use tendon_task::tiers::{tier, TIERS};
use tendon_task::{Pinch, PinchConfig, PinchOptions, Task};

fn task(config: PinchConfig) -> Pinch {
    Pinch::new(config, SimParams::default()).expect("valid config")
}

fn reset(t: &mut Pinch, seed: u64) {
    t.reset(seed, &PinchOptions::default()).expect("reset");
}

/// A fixed, varied action sequence (no RNG needed): a slow sweep through the action box.
fn action(k: usize) -> [f64; 6] {
    let s = k as f64 * 0.07;
    [s.sin() * 0.5, (1.3 * s).cos() * 0.3, -0.6 + 0.2 * s.sin(), 0.1 * s.cos(), -0.2, -0.4 + 0.3 * (0.7 * s).sin()]
}

fn weightless() -> SimParams {
    let mut p = SimParams::default();
    p.scene.gravity_m_per_s2 = [0.0; 3];
    p
}

/// Moves the fingertip far above the object (it stays off the object for the whole test).
const AWAY: [f64; 6] = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0];

#[test]
fn every_tier_draws_and_runs_reproducibly_per_seed() {
    for name in TIERS {
        let c = tier(name, &ObjectParams::default()).expect("tier");
        let (mut a, mut b) = (task(c.clone()), task(c));
        reset(&mut a, 11);
        reset(&mut b, 11);
        assert_eq!(a.episode(), b.episode(), "{name}");
        for k in 0..60 {
            let (ta, tb) = (a.step(&action(k)), b.step(&action(k)));
            assert_eq!(ta, tb, "{name}, step {k}");
            assert_eq!(a.sensed(), b.sensed(), "{name}, step {k}");
        }
        reset(&mut b, 12);
        if name != "nominal" {
            assert_ne!(a.episode(), b.episode(), "{name}: seeds 11 and 12 drew the same episode");
        }
    }
}

#[test]
fn turning_a_condition_on_leaves_the_default_draws_as_they_were() {
    let base = task(PinchConfig::default());
    let hard = task(tier("hard", &ObjectParams::default()).expect("hard"));
    let sensing = task(tier("sensing", &ObjectParams::default()).expect("sensing"));
    for seed in 0..20 {
        let (d, s) = (
            base.draw(seed, &PinchOptions::default()).expect("draw"),
            sensing.draw(seed, &PinchOptions::default()).expect("draw"),
        );
        // The sensing tier changes nothing of the scene or the target.
        assert_eq!((d.scene, d.target_force_n), (s.scene, s.target_force_n));
        // The hard tier draws its own values, but from its own streams: the default draws are
        // still independent of which conditions are on.
        let h = hard.draw(seed, &PinchOptions::default()).expect("draw");
        assert_eq!(h.conditions.noise_scale, s.conditions.noise_scale);
        assert_eq!(h.conditions.obs_latency_steps, s.conditions.obs_latency_steps);
    }
}

#[test]
fn shapes_are_drawn_from_the_list_and_built_as_such() {
    let mut t = task(PinchConfig {
        object_shapes: vec![ObjectShape::Sphere, ObjectShape::Capsule],
        object_size_range_m: [0.01, 0.01],
        ..Default::default()
    });
    let mut seen = Vec::new();
    for seed in 0..16 {
        reset(&mut t, seed);
        let shape = t.episode().scene.object.shape;
        let plant = t.sim().rapier().expect("rapier");
        let collider = &plant.world().colliders[plant.handles().object_collider];
        match shape {
            ObjectShape::Sphere => assert_eq!(collider.shape().as_ball().expect("a ball").radius, 0.01),
            ObjectShape::Capsule => {
                let c = collider.shape().as_capsule().expect("a capsule");
                assert_eq!(c.radius, 0.01);
                assert!((c.half_height() - 0.01).abs() < 1e-15);
            }
            other => panic!("drew {other:?}, not in the list"),
        }
        seen.push(shape);
    }
    assert!(seen.contains(&ObjectShape::Sphere) && seen.contains(&ObjectShape::Capsule), "{seen:?}");
    // A reset option fixes the shape.
    t.reset(3, &PinchOptions { object_shape: Some(ObjectShape::Box), ..Default::default() }).expect("reset");
    let plant = t.sim().rapier().expect("rapier");
    assert!(plant.world().colliders[plant.handles().object_collider].shape().as_cuboid().is_some());
}

#[test]
fn the_yaw_turns_the_object_about_the_pinch_axis() {
    let mut t = task(PinchConfig { object_yaw_range_rad: [0.5, 0.5], ..Default::default() });
    reset(&mut t, 1);
    let q = t.readouts().object_orientation;
    let want = [0.25f64.cos(), 0.0, 0.0, 0.25f64.sin()];
    for (a, b) in q.iter().zip(want) {
        assert!((a - b).abs() < 1e-12, "{q:?} vs {want:?}");
    }
}

#[test]
fn the_thumb_pad_pose_and_friction_are_drawn_and_applied() {
    let c = PinchConfig {
        pad_offset_range_m: [-0.003, 0.003],
        pad_tilt_range_rad: [-0.1, 0.1],
        pad_friction_range: [0.5, 0.7],
        ..Default::default()
    };
    let mut t = task(c);
    let nominal = SimParams::default().scene.thumb_pad_top_m;
    for seed in 0..5 {
        reset(&mut t, seed);
        let pad = t.episode().scene.pad;
        assert!(pad.offset_m.iter().all(|v| v.abs() <= 0.003) && pad.offset_m.iter().any(|v| *v != 0.0));
        assert!(pad.tilt_rad.iter().all(|v| v.abs() <= 0.1) && (0.5..=0.7).contains(&pad.friction));
        let plant = t.sim().rapier().expect("rapier");
        let collider = &plant.world().colliders[plant.handles().thumb_pad_collider];
        assert_eq!(collider.friction(), pad.friction);
        // The pad's top-face centre moved by the offset.
        let top = t.sim().params().scene.thumb_pad_top_m;
        for k in 0..3 {
            assert!((top[k] - nominal[k] - pad.offset_m[k]).abs() < 1e-15);
        }
        // The pad's rotation is the tilt: its normal leans by the tilt angles.
        let n = collider.position().rotation * rapier3d_f64::prelude::Vector::Z;
        let lean = (n.x * n.x + n.y * n.y).sqrt().asin();
        let want = (pad.tilt_rad[0].powi(2) + pad.tilt_rad[1].powi(2)).sqrt();
        assert!((lean - want).abs() < 0.01 * want.max(1e-3), "lean {lean} vs tilt {want}");
    }
}

#[test]
fn the_force_profile_drives_the_observed_target_and_the_rules() {
    let c = PinchConfig {
        force_profile_changes: [2, 2],
        force_profile_window_s: [0.2, 0.8],
        force_profile_ramp_range_s: [0.0, 0.3],
        ..Default::default()
    };
    let mut t = task(c);
    reset(&mut t, 4);
    let profile = t.episode().conditions.force_profile.clone();
    assert_eq!(profile.len(), 2);
    let target_field = t.layout().get("target_force").expect("field").start;
    let mut obs = vec![0.0f32; t.layout().len()];
    let mut targets = Vec::new();
    for k in 0..60 {
        let tr = t.step(&action(k));
        let want = t.episode().conditions.target_at(t.episode().target_force_n, (k + 1) as f64 * 0.02);
        assert_eq!(tr.info.target_force_n, want, "step {k}");
        t.observe(&mut tendon_task::layout::Float32Writer::new(&mut obs));
        assert_eq!(obs[target_field], want as f32);
        targets.push(want);
    }
    // It ends on the last change's target and passed through the first's.
    assert_eq!(*targets.last().expect("steps"), profile[1].target_n);
    assert!(
        targets.iter().any(|v| (*v - profile[0].target_n).abs() < 1e-9)
            || profile[1].start_s < profile[0].start_s + profile[0].ramp_s
    );
}

/// Whether the object has no contact pair with anything (within rapier's prediction margin).
fn untouched(t: &Pinch) -> bool {
    let plant = t.sim().rapier().expect("rapier");
    plant
        .world()
        .narrow_phase
        .contact_pairs_with(plant.handles().object_collider)
        .all(|p| p.manifolds().iter().all(|m| m.points.is_empty()))
}

/// Steps until an event of `kind` ("impulse" or "pull") acts with the object in free flight;
/// returns (object mass, momentum change over that step, the acting vector, its magnitude in the info).
fn free_flight_event(
    c: PinchConfig,
    pick: impl Fn(&Pinch, f64, f64) -> Option<[f64; 3]>,
) -> Vec<([f64; 3], [f64; 3], f64)> {
    let mut t = Pinch::new(c, weightless()).expect("valid");
    let mut found = Vec::new();
    for seed in 0..6 {
        reset(&mut t, seed);
        let mass = t.episode().scene.object.mass_kg;
        for k in 0..50 {
            let before: Readouts = t.readouts().clone();
            let free_before = untouched(&t);
            let (t0, t1) = (k as f64 * 0.02, (k + 1) as f64 * 0.02);
            let tr = t.step(&AWAY);
            let after = t.readouts();
            // Only steps in which nothing but the event acts: the object touches nothing (nor
            // comes within the contact margin) before and after the step.
            let clear = free_before && untouched(&t);
            if let (Some(v), true) = (pick(&t, t0, t1), clear) {
                let dp = [0, 1, 2].map(|i| mass * (after.object_linear_velocity[i] - before.object_linear_velocity[i]));
                found.push((dp, v, tr.info.impulse_ns + tr.info.pull_force_n));
            }
        }
    }
    found
}

#[test]
fn an_impulse_changes_the_object_momentum_by_the_drawn_impulse() {
    let c = PinchConfig {
        impulse_rate_hz: 20.0,
        impulse_range_ns: [0.002, 0.004],
        disturbance_window_s: [0.0, 1.0],
        ..Default::default()
    };
    let events = free_flight_event(c, |t, t0, t1| t.episode().conditions.impulse_in(t0, t1));
    assert!(events.len() >= 3, "only {} free-flight impulses", events.len());
    for (dp, j, magnitude) in events {
        let norm = (j[0] * j[0] + j[1] * j[1] + j[2] * j[2]).sqrt();
        assert!((magnitude - norm).abs() < 1e-15);
        for i in 0..3 {
            assert!((dp[i] - j[i]).abs() < 1e-9 * norm.max(1e-3) + 1e-12, "Δp {dp:?} vs J {j:?}");
        }
    }
}

#[test]
fn a_pull_changes_the_object_momentum_by_force_times_time() {
    let c = PinchConfig {
        pull_rate_hz: 10.0,
        pull_range_n: [0.05, 0.1],
        pull_duration_range_s: [0.05, 0.2],
        disturbance_window_s: [0.0, 1.0],
        ..Default::default()
    };
    let events = free_flight_event(c, |t, t0, t1| {
        let f = t.episode().conditions.pull_in(t0, t1);
        (f != [0.0; 3]).then_some(f)
    });
    assert!(events.len() >= 3, "only {} free-flight pull steps", events.len());
    for (dp, f, magnitude) in events {
        let norm = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        assert!((magnitude - norm).abs() < 1e-12);
        for i in 0..3 {
            assert!(
                (dp[i] - f[i] * 0.02).abs() < 1e-6 * norm * 0.02 + 1e-12,
                "Δp {dp:?} vs F·t {:?}",
                f.map(|v| v * 0.02)
            );
        }
    }
}

fn std_of(samples: &[f64]) -> f64 {
    let n = samples.len() as f64;
    let mean = samples.iter().sum::<f64>() / n;
    (samples.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

#[test]
fn sensor_noise_has_the_drawn_standard_deviation() {
    let c = PinchConfig { noise_scale_range: [0.5, 1.5], ..Default::default() };
    let mut t = task(c.clone());
    reset(&mut t, 9);
    let scale = t.episode().conditions.noise_scale;
    assert!((0.5..=1.5).contains(&scale));
    let (mut dq, mut df, mut dpos) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..400 {
        t.step(&action(k));
        let (s, r) = (t.sensed(), t.readouts());
        dq.extend((0..4).map(|i| s.q[i] - r.q[i]));
        df.extend((0..8).map(|i| s.tendon_forces[i] - r.tendon_forces[i]));
        dpos.extend((0..3).map(|i| s.object_position[i] - r.object_position[i]));
        assert_eq!(s.tip_position, r.tip_position, "the fingertip position is not a noisy sensor");
    }
    // 1600 / 3200 / 1200 samples: the sample std is within ~5 % (3σ) of the true one.
    for (name, d, base) in [
        ("q", &dq, c.noise_std_q_rad),
        ("tendon_forces", &df, c.noise_std_tendon_force_n),
        ("object_position", &dpos, c.noise_std_object_position_m),
    ] {
        let ratio = std_of(d) / (scale * base);
        assert!((ratio - 1.0).abs() < 0.07, "{name}: std ratio {ratio}");
    }
}

#[test]
fn an_observation_latency_of_k_delays_the_observation_by_exactly_k_steps() {
    for k in [1u32, 3] {
        let mut t = task(PinchConfig { obs_latency_steps: [k, k], ..Default::default() });
        reset(&mut t, 2);
        let mut truth = vec![t.readouts().clone()];
        for step in 0..30 {
            t.step(&action(step));
            truth.push(t.readouts().clone());
            let shown = truth.len().saturating_sub(1 + k as usize);
            assert_eq!(t.sensed(), &truth[shown], "latency {k}, step {step}");
        }
    }
}

#[test]
fn an_action_latency_of_k_acts_k_steps_later() {
    let k = 2;
    let mut late = task(PinchConfig { action_latency_steps: [k, k], ..Default::default() });
    let mut now = task(PinchConfig::default());
    reset(&mut late, 5);
    reset(&mut now, 5);
    for step in 0..40 {
        late.step(&action(step));
        let delayed = if step < k as usize { [0.0; 6] } else { action(step - k as usize) };
        now.step(&delayed);
        assert_eq!(late.readouts(), now.readouts(), "step {step}");
    }
}

#[test]
fn model_error_changes_the_plant_and_leaves_the_controllers_model_nominal() {
    let nominal = task(PinchConfig::default());
    let r_nominal = nominal.sim().controller().routing().matrix().clone();
    let mut t = task(tier("model_error", &ObjectParams::default()).expect("tier"));
    reset(&mut t, 3);
    let e = t.episode().scene.plant;
    assert!(
        e.routing_radii_scale.iter().all(|s| (0.85..=1.15).contains(s))
            && e.routing_radii_scale.iter().any(|s| *s != 1.0)
    );
    assert!((0.7..=1.3).contains(&e.tendon_stiffness_scale) && (0.7..=1.3).contains(&e.pretension_scale));
    assert_eq!(t.sim().controller().routing().matrix(), &r_nominal, "the controller keeps the nominal R");
    let r_plant = t.sim().rapier().expect("rapier").routing().matrix().clone();
    assert_ne!(r_plant, r_nominal);
    assert_eq!(r_plant.shape(), r_nominal.shape());
    // Without model error both are the same.
    assert_eq!(nominal.sim().rapier().expect("rapier").routing().matrix(), &r_nominal);
}
