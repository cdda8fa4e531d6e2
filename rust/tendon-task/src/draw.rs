//! Draws the episode of a seed: [`PinchEpisode`] from a [`PinchSpec`], a seed and the reset
//! options, each random quantity from its own [`Stream`] of the seed.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Exp, UnitSphere};
use tendon_core::check::Range;
use tendon_sim::EpisodeScene;

use crate::config::{PinchConfig, PinchOptions};
use crate::episode::{EpisodeConditions, ForceChange, Impulse, PinchEpisode, Pull};
use crate::streams::{draw_count, draw_range, Stream};

/// The episode of `seed` on the nominal scene `nominal`, with `options` fixing single values.
pub fn episode(c: &PinchConfig, nominal: &EpisodeScene, seed: u64, options: &PinchOptions) -> PinchEpisode {
    let (mut scene, target) = scene(c, nominal, seed);
    let o = &mut scene.object;
    o.shape = options.object_shape.unwrap_or(o.shape);
    o.yaw_rad = options.object_yaw_rad.unwrap_or(o.yaw_rad);
    o.size_m = options.object_size_m.unwrap_or(o.size_m);
    o.mass_kg = options.object_mass_kg.unwrap_or(o.mass_kg);
    o.friction = options.object_friction.unwrap_or(o.friction);
    o.offset_m = options.object_offset_m.unwrap_or(o.offset_m);
    scene.tendon_stiffness_scale = options.tendon_stiffness_scale.unwrap_or(scene.tendon_stiffness_scale);
    PinchEpisode { scene, target_force_n: options.target_force_n.unwrap_or(target), conditions: conditions(c, seed) }
}

/// The scene of `seed` and its first target force [N].
fn scene(c: &PinchConfig, nominal: &EpisodeScene, seed: u64) -> (EpisodeScene, f64) {
    let mut s = *nominal;
    let mut rng = Stream::Scene.of(seed);
    let o = &mut s.object;
    o.shape = c.object_shape;
    o.size_m = draw_range(&mut rng, c.object_size_range_m);
    o.mass_kg = draw_range(&mut rng, c.object_mass_range_kg);
    o.friction = draw_range(&mut rng, c.object_friction_range);
    o.offset_m = [draw_range(&mut rng, c.object_offset_range_m), draw_range(&mut rng, c.object_offset_range_m)];
    s.tendon_stiffness_scale = draw_range(&mut rng, c.tendon_stiffness_scale_range);
    // Pinch-v1 spends one draw here (its shape index from a list of one, a leftover of an old
    // randomiser): spent for nothing, and kept so that every seed keeps its episode until the
    // next version of the task.
    let _spare: usize = rng.random_range(0..1);
    let target = draw_range(&mut rng, c.target_force_range_n);
    o.yaw_rad = draw_range(&mut Stream::ObjectYaw.of(seed), c.object_yaw_range_rad);
    s.pad.offset_m = draws(Stream::PadOffset.of(seed), c.pad_offset_range_m);
    s.pad.tilt_rad = draws(Stream::PadTilt.of(seed), c.pad_tilt_range_rad);
    s.pad.friction = draw_range(&mut Stream::PadFriction.of(seed), c.pad_friction_range);
    s.plant.routing_radii_scale = draws(Stream::PlantRouting.of(seed), c.plant_routing_radii_scale_range);
    s.plant.tendon_stiffness_scale =
        draw_range(&mut Stream::PlantStiffness.of(seed), c.plant_tendon_stiffness_scale_range);
    s.plant.pretension_scale = draw_range(&mut Stream::PlantPretension.of(seed), c.plant_pretension_scale_range);
    if !c.object_shapes.is_empty() {
        o.shape = c.object_shapes[Stream::Shape.of(seed).random_range(0..c.object_shapes.len())];
    }
    (s, target)
}

/// `N` draws in a row from `r`.
fn draws<const N: usize>(mut rng: ChaCha8Rng, r: Range) -> [f64; N] {
    std::array::from_fn(|_| draw_range(&mut rng, r))
}

/// What acts during the episode of `seed`: force profile, disturbances, sensing.
pub fn conditions(c: &PinchConfig, seed: u64) -> EpisodeConditions {
    let mut rng = Stream::ForceProfile.of(seed);
    let n = draw_count(&mut rng, c.force_profile_changes);
    let mut starts: Vec<f64> = (0..n).map(|_| draw_range(&mut rng, c.force_profile_window_s)).collect();
    starts.sort_by(f64::total_cmp);
    let force_profile = starts
        .into_iter()
        .map(|start_s| ForceChange {
            start_s,
            ramp_s: draw_range(&mut rng, c.force_profile_ramp_range_s),
            target_n: draw_range(&mut rng, c.target_force_range_n),
        })
        .collect();

    let mut rng = Stream::Impulses.of(seed);
    let impulse_ns = draw_range(&mut rng, c.impulse_range_ns);
    let times =
        if impulse_ns > 0.0 { poisson_times(&mut rng, c.impulse_rate_hz, c.disturbance_window_s) } else { Vec::new() };
    let impulses = times
        .into_iter()
        .map(|time_s| Impulse { time_s, impulse_ns: direction(&mut rng).map(|u| u * impulse_ns) })
        .collect();

    let mut rng = Stream::Pulls.of(seed);
    let pull_n = draw_range(&mut rng, c.pull_range_n);
    let times = if pull_n > 0.0 { poisson_times(&mut rng, c.pull_rate_hz, c.disturbance_window_s) } else { Vec::new() };
    let pulls = times
        .into_iter()
        .map(|start_s| Pull {
            start_s,
            duration_s: draw_range(&mut rng, c.pull_duration_range_s),
            force_n: direction(&mut rng).map(|u| u * pull_n),
        })
        .collect();

    let mut rng = Stream::Sensing.of(seed);
    let noise_scale = draw_range(&mut rng, c.noise_scale_range);
    let obs_latency_steps = draw_count(&mut rng, c.obs_latency_steps);
    let action_latency_steps = draw_count(&mut rng, c.action_latency_steps);
    // 53 bits: exact as a float and an int64 in every Python info container.
    let noise_seed = rand::Rng::next_u64(&mut rng) >> 11;
    EpisodeConditions {
        force_profile,
        impulse_ns,
        impulses,
        pull_n,
        pulls,
        noise_scale,
        obs_latency_steps,
        action_latency_steps,
        noise_seed,
    }
}

/// Event times of a Poisson process of `rate_hz` in `[t0, t1]` [s].
fn poisson_times(rng: &mut ChaCha8Rng, rate_hz: f64, [t0, t1]: Range) -> Vec<f64> {
    let mut times = Vec::new();
    if rate_hz <= 0.0 {
        return times;
    }
    let Ok(gap) = Exp::new(rate_hz) else { return times };
    let mut t = t0;
    loop {
        t += gap.sample(rng);
        if t > t1 {
            return times;
        }
        times.push(t);
    }
}

fn direction(rng: &mut ChaCha8Rng) -> [f64; 3] {
    UnitSphere.sample(rng)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_reproducible_and_independent_per_condition() {
        let mut c =
            PinchConfig { force_profile_changes: [1, 3], force_profile_ramp_range_s: [0.0, 0.5], ..Default::default() };
        let a = conditions(&c, 7);
        assert_eq!(a, conditions(&c, 7));
        assert_ne!(a.force_profile, conditions(&c, 8).force_profile);
        assert!((1..=3).contains(&a.force_profile.len()));
        assert!(a.force_profile.windows(2).all(|w| w[0].start_s <= w[1].start_s));
        assert!(a
            .force_profile
            .iter()
            .all(|f| (1.5..=3.5).contains(&f.start_s) && (2.0..=5.0).contains(&f.target_n) && f.ramp_s <= 0.5));
        // Turning disturbances and noise on leaves the force profile as it was.
        c.impulse_rate_hz = 2.0;
        c.impulse_range_ns = [0.01, 0.02];
        c.noise_scale_range = [0.5, 1.0];
        c.obs_latency_steps = [1, 3];
        let b = conditions(&c, 7);
        assert_eq!(a.force_profile, b.force_profile);
        assert!(!b.impulses.is_empty() || b.impulse_ns > 0.0);
        for i in &b.impulses {
            let norm = i.impulse_ns.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((norm - b.impulse_ns).abs() < 1e-12 && (1.2..=5.0).contains(&i.time_s));
        }
        assert!((0.5..=1.0).contains(&b.noise_scale) && (1..=3).contains(&b.obs_latency_steps));
        // Defaults: nothing happens.
        let d = conditions(&PinchConfig::default(), 7);
        assert!(
            d.force_profile.is_empty()
                && d.impulses.is_empty()
                && d.pulls.is_empty()
                && d.ideal_sensing()
                && d.action_latency_steps == 0
        );
    }

    #[test]
    fn impulses_arrive_at_their_rate() {
        let c = PinchConfig {
            impulse_rate_hz: 4.0,
            impulse_range_ns: [0.01, 0.01],
            disturbance_window_s: [0.0, 100.0],
            ..Default::default()
        };
        let n: usize = (0..50).map(|s| conditions(&c, s).impulses.len()).sum();
        // 50 episodes × 100 s × 4 /s = 20 000 expected; Poisson sd ≈ 141.
        assert!((n as f64 - 20_000.0).abs() < 600.0, "{n}");
    }

    #[test]
    fn each_scene_condition_draws_alone_what_it_draws_with_every_other_on() {
        use tendon_sim::SimParams;
        let nominal = EpisodeScene::nominal(&SimParams::default());
        let all = PinchConfig {
            object_yaw_range_rad: [-0.5, 0.5],
            pad_offset_range_m: [-0.002, 0.002],
            pad_tilt_range_rad: [-0.1, 0.1],
            pad_friction_range: [0.6, 1.2],
            plant_routing_radii_scale_range: [0.85, 1.15],
            plant_tendon_stiffness_scale_range: [0.7, 1.3],
            plant_pretension_scale_range: [0.7, 1.3],
            object_shapes: crate::config::ALL_SHAPES.to_vec(),
            ..PinchConfig::default()
        };
        let o = PinchOptions::default();
        for seed in 0..30 {
            let base = episode(&PinchConfig::default(), &nominal, seed, &o);
            let every = episode(&all, &nominal, seed, &o);
            assert_eq!(episode(&PinchConfig::default(), &nominal, seed, &o), base, "the same seed, the same episode");
            // The default draws (stream 0) do not move when the conditions turn on.
            let (b, e) = (base.scene.object, every.scene.object);
            assert_eq!((b.size_m, b.mass_kg, b.friction, b.offset_m), (e.size_m, e.mass_kg, e.friction, e.offset_m));
            assert_eq!(
                (base.target_force_n, base.scene.tendon_stiffness_scale),
                (every.target_force_n, every.scene.tendon_stiffness_scale)
            );
            // Each condition alone draws what it draws with all of them on.
            let yaw = PinchConfig { object_yaw_range_rad: all.object_yaw_range_rad, ..PinchConfig::default() };
            assert_eq!(episode(&yaw, &nominal, seed, &o).scene.object.yaw_rad, e.yaw_rad);
            let pad = PinchConfig { pad_tilt_range_rad: all.pad_tilt_range_rad, ..PinchConfig::default() };
            assert_eq!(episode(&pad, &nominal, seed, &o).scene.pad.tilt_rad, every.scene.pad.tilt_rad);
            let stiff = PinchConfig { plant_tendon_stiffness_scale_range: [0.7, 1.3], ..PinchConfig::default() };
            let s = episode(&stiff, &nominal, seed, &o).scene.plant.tendon_stiffness_scale;
            assert_eq!(s, every.scene.plant.tendon_stiffness_scale);
            assert!(e.yaw_rad.abs() <= 0.5 && every.scene.pad.offset_m.iter().all(|v| v.abs() <= 0.002));
            assert!(every.scene.plant.routing_radii_scale.iter().all(|v| (0.85..=1.15).contains(v)));
        }
        // Options fix single values and nothing else.
        let fixed = PinchOptions { object_size_m: Some(0.011), target_force_n: Some(3.5), ..o };
        let (a, b) = (episode(&all, &nominal, 7, &o), episode(&all, &nominal, 7, &fixed));
        assert_eq!((b.scene.object.size_m, b.target_force_n), (0.011, 3.5));
        assert_eq!(
            (a.scene.object.mass_kg, a.scene.pad, a.conditions),
            (b.scene.object.mass_kg, b.scene.pad, b.conditions)
        );
    }
}
