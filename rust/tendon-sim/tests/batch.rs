//! A batch steps like the same sims one by one, bit for bit, on any number of threads.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::needless_range_loop, missing_docs)]

use nalgebra::Vector3;
use tendon_core::{CartesianLaw, CartesianTargets, Law, Targets};
use tendon_sim::batch::{Batch, SUMMARY_LEN};
use tendon_sim::flat::{step_summary, write_readouts};
use tendon_sim::{PlantKind, RandomizationParams, Sim, SimParams};

fn targets(i: usize, k: usize) -> Targets {
    let s = (i as f64 * 0.37 + k as f64 * 0.11).sin();
    Targets::Cartesian(CartesianTargets { x_d: Vector3::new(0.047 + 0.004 * s, 0.002 * s, -0.080 - 0.004 * s.abs()), xdot_d: Vector3::zeros(), f_d: Vector3::new(0.0, 0.0, -2.0 * s.abs()) })
}

#[test]
fn batch_equals_single_sims_on_any_thread_count() {
    let n = 6;
    let law = Law::Cartesian(CartesianLaw::Generic);
    let mut reference = Vec::new();
    for i in 0..n {
        let mut sim = Sim::new(SimParams::default(), RandomizationParams { object_size_m: Some([0.009, 0.014]), ..Default::default() }, law, PlantKind::Rapier).unwrap();
        sim.reset(100 + i as u64).unwrap();
        let mut rows = Vec::new();
        for k in 0..30 {
            if k == 10 {
                sim.set_support(false);
            }
            let out = sim.step(&targets(i, k)).unwrap();
            let mut v = Vec::new();
            write_readouts(&sim.readouts(), &mut v);
            v.extend(step_summary(&out));
            rows.push(v);
        }
        reference.push(rows);
    }
    for threads in [1, 2, 4] {
        let rand = RandomizationParams { object_size_m: Some([0.009, 0.014]), ..Default::default() };
        let mut batch = Batch::new(SimParams::default(), rand, law, PlantKind::Rapier, n, threads).unwrap();
        for i in 0..n {
            batch.sim_mut(i).unwrap().reset(100 + i as u64).unwrap();
        }
        let l = batch.readout_len();
        let mut ro = vec![0.0; n * l];
        let mut su = vec![0.0; n * SUMMARY_LEN];
        for k in 0..30 {
            if k == 10 {
                for i in 0..n {
                    batch.sim_mut(i).unwrap().set_support(false);
                }
            }
            let t: Vec<Targets> = (0..n).map(|i| targets(i, k)).collect();
            let errors = batch.step(&t, &vec![true; n], &mut ro, &mut su).unwrap();
            assert!(errors.iter().all(Option::is_none));
            for i in 0..n {
                let mut row = ro[i * l..(i + 1) * l].to_vec();
                row.extend_from_slice(&su[i * SUMMARY_LEN..(i + 1) * SUMMARY_LEN]);
                assert_eq!(row, reference[i][k], "env {i}, step {k}, {threads} threads");
            }
        }
    }
}
