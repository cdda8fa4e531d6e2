//! Writes one CSV per figure of Sect. V (Figs. 5–9): the paper's single-component steps on the
//! paper plant, generic law vs the paper's comparison law(s), every component over time.
//!
//! `cargo run --release -p tendon-core --example paper_figures -- OUT_DIR`

use std::fmt::Write as _;
use std::path::PathBuf;

use tendon_core::experiments::{cartesian_step, joint_step};
use tendon_core::{CartesianLaw, JointLaw, Law, PaperPlantKind, Params, TickRecord};

/// Joint 3 (PIP), index 2: the paper's steps ("a step of joint 3").
const JOINT: usize = 2;
/// Cartesian axis of the steps: z (flexion direction, towards the palm is −z).
const AXIS: usize = 2;

fn table(header: &str, rows: &[(&str, Vec<TickRecord>)], cols: impl Fn(&TickRecord) -> Vec<f64>) -> String {
    let mut out = format!("law,t_s,{header}\n");
    for (law, recs) in rows {
        for r in recs {
            let vals: Vec<String> = cols(r).iter().map(|v| format!("{v:.9e}")).collect();
            let _ = writeln!(out, "{law},{:.4},{}", r.time_s, vals.join(","));
        }
    }
    out
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "paper_figures".into()));
    std::fs::create_dir_all(&out)?;
    let p = Params::default();
    let (free, clamped) = (PaperPlantKind::Free, PaperPlantKind::Clamped);
    let q_step = 0.1; // rad
    let tau_step = 0.02; // N·m
    let x_step = 0.005; // m
    let f_step = 1.0; // N
    let secs = 0.6;

    let jl = |l| Law::Joint(l);
    let cl = |l| Law::Cartesian(l);
    let fig5 = [
        ("generic", joint_step(&p, jl(JointLaw::Generic), free, JOINT, q_step, secs)?),
        ("torque", joint_step(&p, jl(JointLaw::Torque), free, JOINT, q_step, secs)?),
    ];
    let fig6 = [
        ("generic", joint_step(&p, jl(JointLaw::Generic), clamped, JOINT, tau_step, secs)?),
        ("position_contact", joint_step(&p, jl(JointLaw::PositionContact), clamped, JOINT, tau_step, secs)?),
        ("position", joint_step(&p, jl(JointLaw::Position), clamped, JOINT, tau_step, secs)?),
    ];
    let fig7 = [
        ("generic", cartesian_step(&p, cl(CartesianLaw::Generic), free, AXIS, x_step, secs)?),
        ("transpose", cartesian_step(&p, cl(CartesianLaw::Transpose), free, AXIS, x_step, secs)?),
    ];
    let fig8 = [
        ("generic", cartesian_step(&p, cl(CartesianLaw::Generic), clamped, AXIS, f_step, secs)?),
        ("position_contact", cartesian_step(&p, cl(CartesianLaw::PositionContact), clamped, AXIS, f_step, secs)?),
    ];
    let long = 3.0;
    let fig9 = [
        ("generic", cartesian_step(&p, cl(CartesianLaw::Generic), free, AXIS, x_step, long)?),
        ("transpose", cartesian_step(&p, cl(CartesianLaw::Transpose), free, AXIS, x_step, long)?),
        ("generic_nullspace", cartesian_step(&p, cl(CartesianLaw::GenericNullspace), free, AXIS, x_step, long)?),
    ];

    let q_d = |r: &TickRecord| -> Vec<f64> {
        let mut v: Vec<f64> = tendon_core::experiments::START_POSTURE_RAD.to_vec();
        v[JOINT] += q_step;
        v.extend(r.measurement.q.iter());
        v
    };
    std::fs::write(out.join("fig5_joint_position_free.csv"), table("q_d1,q_d2,q_d3,q_d4,q1,q2,q3,q4", &fig5, q_d))?;
    let tau = |r: &TickRecord| -> Vec<f64> {
        let mut v = vec![0.0; 4];
        v[JOINT] = tau_step;
        let tau_meas = tendon_core::Params::default()
            .routing()
            .map(|rt| rt.transpose() * &r.measurement.tendon_forces)
            .map(|t| t.iter().copied().collect::<Vec<_>>())
            .unwrap_or_default();
        v.extend(tau_meas);
        v
    };
    std::fs::write(
        out.join("fig6_joint_torque_contact.csv"),
        table("tau_d1,tau_d2,tau_d3,tau_d4,tau1,tau2,tau3,tau4", &fig6, tau),
    )?;
    let x0 = fig7[0].1[0].command.tip_position;
    let xs = |r: &TickRecord| -> Vec<f64> {
        let mut xd = x0;
        xd[AXIS] += x_step;
        let mut v: Vec<f64> = xd.iter().copied().collect();
        v.extend(r.command.tip_position.iter());
        v
    };
    std::fs::write(out.join("fig7_endpoint_position_free.csv"), table("x_d,y_d,z_d,x,y,z", &fig7, xs))?;
    let fs = |r: &TickRecord| -> Vec<f64> {
        let mut v = vec![0.0; 3];
        v[AXIS] = f_step;
        v.extend(r.measurement.tip_force.iter());
        v
    };
    std::fs::write(out.join("fig8_endpoint_force_contact.csv"), table("f_dx,f_dy,f_dz,fx,fy,fz", &fig8, fs))?;
    let qs = |r: &TickRecord| -> Vec<f64> { r.measurement.q.iter().copied().collect() };
    std::fs::write(out.join("fig9_joint_drift_free.csv"), table("q1,q2,q3,q4", &fig9, qs))?;

    // Coupling figures: other components' largest excursion relative to the stepped one.
    println!("figure  law                  coupling (max |other| / max |stepped|)");
    let joint_coupling = |recs: &[TickRecord], get: &dyn Fn(&TickRecord) -> Vec<f64>| -> Vec<f64> {
        let first = get(&recs[0]);
        let peak: Vec<f64> =
            (0..first.len()).map(|k| recs.iter().map(|r| (get(r)[k] - first[k]).abs()).fold(0.0, f64::max)).collect();
        peak
    };
    let report =
        |fig: &str, rows: &[(&str, Vec<TickRecord>)], get: &dyn Fn(&TickRecord) -> Vec<f64>, stepped: usize| {
            for (law, recs) in rows {
                let peak = joint_coupling(recs, get);
                let others: Vec<String> = peak
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| *k != stepped)
                    .map(|(k, v)| format!("{}:{:.4}", k + 1, v / peak[stepped]))
                    .collect();
                println!("{fig:<7} {law:<20} {}", others.join("  "));
            }
        };
    let rt = p.routing()?;
    report("fig5", &fig5, &|r| r.measurement.q.iter().copied().collect(), JOINT);
    report("fig6", &fig6, &|r| (rt.transpose() * &r.measurement.tendon_forces).iter().copied().collect(), JOINT);
    report("fig7", &fig7, &|r| r.command.tip_position.iter().copied().collect(), AXIS);
    report("fig8", &fig8, &|r| r.measurement.tip_force.iter().copied().collect(), AXIS);
    for (law, recs) in &fig9 {
        let drift = tendon_core::experiments::nullspace_drift(&p, recs)?;
        println!("fig9    {law:<20} null-space drift {:.4e} rad", drift);
    }
    println!("wrote 5 CSVs to {}", out.display());
    Ok(())
}
