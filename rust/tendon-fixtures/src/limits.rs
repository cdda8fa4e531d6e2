//! A simulation that records every tick, and the checks of the actuation limits on each tick.

use tendon_core::{Law, Targets};
use tendon_sim::{PlantKind, Sim, SimParams, StepOutput};

/// Largest tolerated tracking excursion of a measured tendon force outside [12, 100] N.
pub const MAX_EXCURSION_N: f64 = 2.0;

/// A simulation that records every tick (for [`check_limits`]); panics on invalid parameters.
pub fn sim(params: SimParams, law: Law, plant: PlantKind) -> Sim {
    let mut s = Sim::new(params, law, plant).expect("valid parameters");
    s.set_recording(true);
    s
}

/// Checks every tick of a step: motor torques in [−3, 3] N·m; measured tendon forces in
/// [12, 100] N or else the tendon-range flag raised on that tick, and never more than
/// `MAX_EXCURSION_N` outside. Returns the worst excursion [N].
pub fn check_limits(out: &StepOutput, tendons: usize) -> f64 {
    let t = out.trace.as_ref().expect("recording on");
    let mut worst: f64 = 0.0;
    for k in 0..out.ticks {
        for i in 0..tendons {
            let f = t.tendon_forces[k * tendons + i];
            let tau = t.motor_torques[k * tendons + i];
            assert!(tau.abs() <= 3.0 + 1e-12, "motor torque {tau} on tick {k}");
            if !(12.0..=100.0).contains(&f) {
                worst = worst.max((12.0 - f).max(f - 100.0));
                assert!(t.tendon_range[k], "tendon {i} at {f} N on tick {k} without the tendon-range flag");
                assert!(worst <= MAX_EXCURSION_N, "tendon {i} at {f} N on tick {k}");
            }
        }
    }
    worst
}

/// Steps `n` times with fixed targets, checking limits on every tick.
pub fn run(sim: &mut Sim, targets: &Targets, n: usize) -> Vec<StepOutput> {
    let m = sim.controller().routing().tendons();
    (0..n)
        .map(|_| {
            let out = sim.step(targets).expect("the simulation does not diverge");
            check_limits(&out, m);
            out
        })
        .collect()
}
