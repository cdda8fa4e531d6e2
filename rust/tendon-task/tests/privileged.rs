//! The privileged block: its true observation equals the observation where sensing is ideal and
//! differs exactly where noise and latency act; its other fields hold the drawn episode and what
//! acts over the coming step.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::collections::BTreeSet;

use tendon_sim::{ObjectParams, SimParams};
use tendon_task::layout::{Field, Float32Writer, Layout, ObsSink};
use tendon_task::privileged::SHAPES;
use tendon_task::tiers::tier;
use tendon_task::{Pinch, PinchConfig, PinchOptions, Task};

/// Records every field written, by name, unclipped.
#[derive(Default)]
struct Record {
    layout: Layout,
    values: Vec<(&'static str, Vec<f64>)>,
}

impl ObsSink for Record {
    fn field(&mut self, field: &Field, values: &[f64]) {
        self.layout.push(*field, values.len());
        self.values.push((field.name, values.to_vec()));
    }
}

fn task(config: PinchConfig) -> Pinch {
    Pinch::new(config, SimParams::default()).expect("valid config").with_privileged(true)
}

fn action(k: usize) -> [f64; 6] {
    let s = k as f64 * 0.07;
    [s.sin() * 0.5, (1.3 * s).cos() * 0.3, -0.6 + 0.2 * s.sin(), 0.1 * s.cos(), -0.2, -0.4 + 0.3 * (0.7 * s).sin()]
}

/// One row as the vector env writes it, split into (observation, privileged block).
fn row(t: &Pinch) -> (Vec<f32>, Vec<f32>) {
    let mut out = vec![f32::NAN; t.layout().len()];
    t.observe(&mut Float32Writer::new(&mut out));
    let n = t.spec().layout().len();
    (out[..n].to_vec(), out[n..].to_vec())
}

fn hard_with(sensing: impl Fn(&mut PinchConfig)) -> PinchConfig {
    let mut c = tier("hard", &ObjectParams::default()).unwrap();
    sensing(&mut c);
    c
}

#[test]
fn the_combined_layout_is_what_observe_writes_and_the_block_starts_with_the_observations_fields() {
    let t = task(PinchConfig::default());
    let mut rec = Record::default();
    t.observe(&mut rec);
    assert_eq!(&rec.layout, t.spec().combined_layout());
    let (obs, privileged) = (t.spec().layout(), t.spec().privileged_layout());
    assert_eq!(&privileged.fields()[..obs.fields().len()], obs.fields());
    assert_eq!(t.spec().combined_layout().len(), obs.len() + privileged.len());
    assert_eq!(privileged.get("target_force_ahead").unwrap().len, 50, "1 s at 50 Hz");
    let flat = Pinch::new(PinchConfig::default(), SimParams::default()).unwrap();
    assert_eq!(flat.layout(), obs, "the default mode is the observation alone");
}

#[test]
fn with_ideal_sensing_the_true_observation_is_the_observation_bit_for_bit() {
    // Every other condition of `hard` stays on, action latency included (it is not sensing).
    let mut t = task(hard_with(|c| {
        c.noise_scale_range = [0.0, 0.0];
        c.obs_latency_steps = [0, 0];
    }));
    for seed in [3, 4] {
        t.reset(seed, &PinchOptions::default()).unwrap();
        for k in 0..120 {
            let (obs, privileged) = row(&t);
            let same = obs.iter().zip(&privileged).all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "seed {seed}, step {k}");
            t.step(&action(k));
        }
    }
}

/// The observation fields in which the true observation ever differs from the sensed one.
fn differing_fields(config: PinchConfig, steps: usize) -> BTreeSet<&'static str> {
    let mut t = task(config);
    t.reset(7, &PinchOptions::default()).unwrap();
    let mut out = BTreeSet::new();
    for k in 0..steps {
        t.step(&action(k));
        let (obs, privileged) = row(&t);
        for f in t.spec().layout().fields() {
            if obs[f.start..f.start + f.len] != privileged[f.start..f.start + f.len] {
                out.insert(f.field.name);
            }
        }
    }
    out
}

#[test]
fn noise_and_latency_change_exactly_the_fields_they_act_on() {
    let noisy = differing_fields(
        hard_with(|c| {
            c.noise_scale_range = [1.0, 1.0];
            c.obs_latency_steps = [0, 0];
        }),
        40,
    );
    let want: BTreeSet<_> =
        ["q", "qdot", "tendon_forces", "tip_force", "object_rel_pad", "object_orientation"].into_iter().collect();
    assert_eq!(noisy, want, "noise acts on these sensors alone");
    let late = differing_fields(
        hard_with(|c| {
            c.noise_scale_range = [0.0, 0.0];
            c.obs_latency_steps = [2, 2];
        }),
        80,
    );
    // Latency delays every reading of the simulation; the target and the previous action are
    // the task's own and never late. The support flag changes once (at withdrawal, after 1 s).
    let want: BTreeSet<_> = [
        "q",
        "qdot",
        "tendon_forces",
        "tip_position",
        "tip_velocity",
        "tip_force",
        "object_rel_pad",
        "object_velocity",
        "object_orientation",
        "support",
    ]
    .into_iter()
    .collect();
    assert_eq!(late, want);
}

fn field<'a>(rec: &'a Record, name: &str, nth: usize) -> &'a [f64] {
    &rec.values.iter().filter(|(n, _)| *n == name).nth(nth).unwrap_or_else(|| panic!("no field {name}")).1
}

#[test]
fn the_block_holds_the_drawn_episode_and_what_acts_over_the_coming_step() {
    let mut t = task(tier("hard", &ObjectParams::default()).unwrap());
    let mut seen_pull = false;
    for seed in 0..6 {
        t.reset(seed, &PinchOptions::default()).unwrap();
        let e = t.episode().clone();
        for k in 0..250 {
            let mut rec = Record::default();
            t.observe_privileged(&mut rec);
            let shape: Vec<f64> = SHAPES.iter().map(|s| f64::from(u8::from(*s == e.scene.object.shape))).collect();
            assert_eq!(field(&rec, "object_shape", 0), shape.as_slice());
            let o = &e.scene.object;
            assert_eq!(field(&rec, "object_params", 0), &[o.size_m, o.mass_kg, o.friction, o.yaw_rad]);
            assert_eq!(field(&rec, "plant_error", 0)[..5], e.scene.plant.routing_radii_scale);
            let c = &e.conditions;
            let sensing = [c.noise_scale, f64::from(c.obs_latency_steps), f64::from(c.action_latency_steps)];
            assert_eq!(field(&rec, "sensing", 0), &sensing);
            let dt = t.dt_s();
            let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
            assert_eq!(field(&rec, "pull", 0), &c.pull_in(t0, t1));
            seen_pull |= c.pull_in(t0, t1) != [0.0; 3];
            let ahead = field(&rec, "target_force_ahead", 0);
            assert_eq!(ahead[0], e.target_after(k as u64 + 1, dt));
            assert_eq!(ahead[49], e.target_after(k as u64 + 50, dt));
            let r = t.readouts();
            assert_eq!(field(&rec, "contact", 0), &[f64::from(u8::from(r.in_contact))]);
            let rel: Vec<f64> = (0..3).map(|i| r.object_position[i] - r.tip_position[i]).collect();
            assert_eq!(field(&rec, "object_rel_tip", 0), rel.as_slice());
            assert_eq!(field(&rec, "q", 0), &r.q, "the true observation reads the true readouts");
            if t.step(&action(k)).terminated {
                break;
            }
        }
    }
    assert!(seen_pull, "no pull acted in six hard episodes: the check saw nothing");
}

#[test]
fn a_snapshot_keeps_the_observation_mode() {
    let mut t = task(PinchConfig::default());
    t.reset(1, &PinchOptions::default()).unwrap();
    let (back, _) = Pinch::from_snapshot_bytes(&t.to_snapshot_bytes(None).unwrap()).unwrap();
    assert!(back.observes_privileged());
    assert_eq!(row(&back), row(&t));
}
