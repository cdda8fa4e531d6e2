//! Robustness sweep of the scripted pinch over randomised episodes: withdraw the support at
//! step 50, run 250 policy steps, count the episodes that hold.
//!
//! `cargo run --release -p tendon-sim --example pinch_sweep -- [episodes] [size_lo_m] [size_hi_m] [gentle]`
//!
//! Default: `tendon_sim::pinch::ScriptedPinch` (x_d jumps to 2 mm inside the object's top).
//! `gentle`: the approach of the Python scripted policy (tendon_env.scripted) — x_d above the
//! object descending at 15 mm/s and at most 2 mm ahead of the tip, then the same hold.
//!
//! An episode holds when the object moves < 5 mm from its position at withdrawal (maximum over
//! the rest of the episode) and the mean grip force −f_z over the last 50 steps is within ±20 %
//! of the target; "strict" also requires every one of those 50 readouts within ±20 %.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use nalgebra::Vector3;
use tendon_core::{CartesianLaw, CartesianTargets, Law, Targets};
use tendon_sim::pinch::{PinchPhase, ScriptedPinch};
use tendon_sim::{PlantKind, RandomizationParams, Sim, SimParams};

const STEPS: usize = 250;
const WITHDRAW_AT: usize = 50;
const LAST: usize = 50;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let episodes: usize = args.get(1).map_or(40, |s| s.parse().unwrap());
    let size_lo: f64 = args.get(2).map_or(0.009, |s| s.parse().unwrap());
    let size_hi: f64 = args.get(3).map_or(0.014, |s| s.parse().unwrap());
    let gentle = args.get(4).is_some_and(|s| s == "gentle");
    let randomization = RandomizationParams {
        object_size_m: Some([size_lo, size_hi]),
        object_mass_kg: Some([0.01, 0.05]),
        object_friction: Some([0.6, 1.0]),
        object_offset_m: Some([-0.003, 0.003]),
        tendon_stiffness_scale: Some([0.8, 1.2]),
        ..Default::default()
    };
    let mut sim =
        Sim::new(SimParams::default(), randomization, Law::Cartesian(CartesianLaw::Generic), PlantKind::Rapier)
            .unwrap();
    let (mut held, mut strict, mut failed) = (0, 0, 0);
    let (mut err_sum, mut err_max, mut slip_max_all, mut err_held) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let t0 = std::time::Instant::now();
    for k in 0..episodes {
        let target = 2.0 + 3.0 * (k as f64 / episodes as f64);
        sim.reset(k as u64).unwrap();
        let mut pinch = ScriptedPinch::new(&sim, target);
        let mut at_withdrawal = [0.0; 3];
        let mut slip_max = 0.0_f64;
        let mut grips = Vec::with_capacity(LAST);
        let mut diverged = None;
        for s in 0..STEPS {
            if s == WITHDRAW_AT {
                sim.set_support(false);
                at_withdrawal = sim.readouts().object_position;
            }
            let t = if gentle { gentle_update(&mut pinch, &sim) } else { pinch.update(&sim) };
            if let Err(e) = sim.step(&t) {
                diverged = Some(e);
                break;
            }
            let r = sim.readouts();
            if s >= WITHDRAW_AT {
                let d = (0..3).map(|i| (r.object_position[i] - at_withdrawal[i]).powi(2)).sum::<f64>().sqrt();
                slip_max = slip_max.max(d);
            }
            if s >= STEPS - LAST {
                grips.push(-r.tip_force[2]);
            }
        }
        if let Some(e) = diverged {
            failed += 1;
            println!("ep {k:2} target {target:.2} N: FAILED {e}");
            continue;
        }
        let mean = grips.iter().sum::<f64>() / grips.len() as f64;
        let err = (mean - target).abs() / target;
        let all_in = grips.iter().all(|g| (g - target).abs() <= 0.2 * target);
        let ok = slip_max < 0.005 && err <= 0.2;
        held += usize::from(ok);
        strict += usize::from(ok && all_in);
        err_sum += err;
        err_max = err_max.max(err);
        if ok {
            err_held += err;
        }
        slip_max_all = slip_max_all.max(if ok { slip_max } else { 0.0 });
        let size = sim.params().scene.object.size_m;
        println!(
            "ep {k:2} size {:.1} mm target {target:.2} N: grip {mean:.3} N (err {:.1} %), slip {:.2} mm, {}",
            size * 1e3,
            err * 100.0,
            slip_max * 1e3,
            if ok { "held" } else { "DROPPED" }
        );
    }
    let ok_n = episodes - failed;
    println!(
        "SUMMARY {} sizes [{size_lo}, {size_hi}] m: held {held}/{episodes} (strict {strict}), diverged {failed}, grip err of held {:.2} %, mean grip err {:.2} %, max grip err {:.2} %, max slip of held {:.2} mm, {:.1} s",
        if gentle { "gentle" } else { "scripted" },
        100.0 * err_held / held.max(1) as f64,
        100.0 * err_sum / ok_n.max(1) as f64,
        100.0 * err_max,
        slip_max_all * 1e3,
        t0.elapsed().as_secs_f64()
    );
}

/// The Python scripted policy's approach (see the module doc), on `ScriptedPinch`'s state.
fn gentle_update(pinch: &mut ScriptedPinch, sim: &Sim) -> Targets {
    const STEP_M: f64 = 0.015 * 0.02;
    const LEAD_M: f64 = 0.002;
    let r = sim.readouts();
    let tip = Vector3::from(r.tip_position);
    if pinch.phase == PinchPhase::Approach {
        if r.tip_force[2] < -0.3 {
            pinch.phase = PinchPhase::Hold;
            pinch.targets = CartesianTargets {
                x_d: tip,
                xdot_d: Vector3::zeros(),
                f_d: Vector3::new(0.0, 0.0, -pinch.grip_force_n),
            };
        } else {
            if sim.ticks() == 0 {
                pinch.targets.x_d = tip;
            }
            let z = (pinch.targets.x_d.z - STEP_M).max(tip.z - LEAD_M);
            pinch.targets.x_d = Vector3::new(r.object_position[0], r.object_position[1], z);
        }
    }
    Targets::Cartesian(pinch.targets)
}
