//! Writes one CSV per figure of Sect. V (Figs. 5–9): the paper's single-component steps on the
//! paper plant, generic law vs the paper's comparison law(s), every component over time.
//!
//! `cargo run --release -p tendon-core --example paper_figures -- OUT_DIR`

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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

/// The steps (rad, N·m, m, N) and durations [s] of the figures.
const Q_STEP: f64 = 0.1;
const TAU_STEP: f64 = 0.02;
const X_STEP: f64 = 0.005;
const F_STEP: f64 = 1.0;
const SECS: f64 = 0.6;
const LONG_SECS: f64 = 3.0;

type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;
type Rows = Vec<(&'static str, Vec<TickRecord>)>;

/// The runs of Figs. 5–9: law name and its tick records, per figure.
struct Figures {
    fig5: Rows,
    fig6: Rows,
    fig7: Rows,
    fig8: Rows,
    fig9: Rows,
}

fn run(p: &Params) -> Result<Figures> {
    let (free, clamped) = (PaperPlantKind::Free, PaperPlantKind::Clamped);
    let j = |law, plant, size, secs| joint_step(p, Law::Joint(law), plant, JOINT, size, secs);
    let c = |law, plant, size, secs| cartesian_step(p, Law::Cartesian(law), plant, AXIS, size, secs);
    Ok(Figures {
        fig5: vec![
            ("generic", j(JointLaw::Generic, free, Q_STEP, SECS)?),
            ("torque", j(JointLaw::Torque, free, Q_STEP, SECS)?),
        ],
        fig6: vec![
            ("generic", j(JointLaw::Generic, clamped, TAU_STEP, SECS)?),
            ("position_contact", j(JointLaw::PositionContact, clamped, TAU_STEP, SECS)?),
            ("position", j(JointLaw::Position, clamped, TAU_STEP, SECS)?),
        ],
        fig7: vec![
            ("generic", c(CartesianLaw::Generic, free, X_STEP, SECS)?),
            ("transpose", c(CartesianLaw::Transpose, free, X_STEP, SECS)?),
        ],
        fig8: vec![
            ("generic", c(CartesianLaw::Generic, clamped, F_STEP, SECS)?),
            ("position_contact", c(CartesianLaw::PositionContact, clamped, F_STEP, SECS)?),
        ],
        fig9: vec![
            ("generic", c(CartesianLaw::Generic, free, X_STEP, LONG_SECS)?),
            ("transpose", c(CartesianLaw::Transpose, free, X_STEP, LONG_SECS)?),
            ("generic_nullspace", c(CartesianLaw::GenericNullspace, free, X_STEP, LONG_SECS)?),
        ],
    })
}

/// The joint torques Rᵀ f_t of a record's measured tendon forces [N·m] (eq. 2).
fn joint_torques(p: &Params, r: &TickRecord) -> Vec<f64> {
    p.routing().map(|rt| (rt.transpose() * &r.measurement.tendon_forces).iter().copied().collect()).unwrap_or_default()
}

/// One CSV per figure: the desired components, then the measured ones.
fn write_csvs(out: &Path, p: &Params, f: &Figures) -> Result<()> {
    let q_d = |r: &TickRecord| -> Vec<f64> {
        let mut v: Vec<f64> = tendon_core::experiments::START_POSTURE_RAD.to_vec();
        v[JOINT] += Q_STEP;
        v.extend(r.measurement.q.iter());
        v
    };
    std::fs::write(out.join("fig5_joint_position_free.csv"), table("q_d1,q_d2,q_d3,q_d4,q1,q2,q3,q4", &f.fig5, q_d))?;
    let tau = |r: &TickRecord| -> Vec<f64> {
        let mut v = vec![0.0; 4];
        v[JOINT] = TAU_STEP;
        v.extend(joint_torques(p, r));
        v
    };
    std::fs::write(
        out.join("fig6_joint_torque_contact.csv"),
        table("tau_d1,tau_d2,tau_d3,tau_d4,tau1,tau2,tau3,tau4", &f.fig6, tau),
    )?;
    let x0 = f.fig7[0].1[0].command.tip_position;
    let xs = |r: &TickRecord| -> Vec<f64> {
        let mut xd = x0;
        xd[AXIS] += X_STEP;
        let mut v: Vec<f64> = xd.iter().copied().collect();
        v.extend(r.command.tip_position.iter());
        v
    };
    std::fs::write(out.join("fig7_endpoint_position_free.csv"), table("x_d,y_d,z_d,x,y,z", &f.fig7, xs))?;
    let fs = |r: &TickRecord| -> Vec<f64> {
        let mut v = vec![0.0; 3];
        v[AXIS] = F_STEP;
        v.extend(r.measurement.tip_force.iter());
        v
    };
    std::fs::write(out.join("fig8_endpoint_force_contact.csv"), table("f_dx,f_dy,f_dz,fx,fy,fz", &f.fig8, fs))?;
    let qs = |r: &TickRecord| -> Vec<f64> { r.measurement.q.iter().copied().collect() };
    std::fs::write(out.join("fig9_joint_drift_free.csv"), table("q1,q2,q3,q4", &f.fig9, qs))?;
    Ok(())
}

/// Prints each law's coupling: the other components' largest excursion relative to the stepped
/// one's.
fn report(fig: &str, rows: &Rows, get: &dyn Fn(&TickRecord) -> Vec<f64>, stepped: usize) {
    for (law, recs) in rows {
        let first = get(&recs[0]);
        let peak: Vec<f64> =
            (0..first.len()).map(|k| recs.iter().map(|r| (get(r)[k] - first[k]).abs()).fold(0.0, f64::max)).collect();
        let others: Vec<String> = peak
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != stepped)
            .map(|(k, v)| format!("{}:{:.4}", k + 1, v / peak[stepped]))
            .collect();
        println!("{fig:<7} {law:<20} {}", others.join("  "));
    }
}

fn main() -> Result<()> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "paper_figures".into()));
    std::fs::create_dir_all(&out)?;
    let p = Params::default();
    let f = run(&p)?;
    write_csvs(&out, &p, &f)?;
    println!("figure  law                  coupling (max |other| / max |stepped|)");
    report("fig5", &f.fig5, &|r| r.measurement.q.iter().copied().collect(), JOINT);
    report("fig6", &f.fig6, &|r| joint_torques(&p, r), JOINT);
    report("fig7", &f.fig7, &|r| r.command.tip_position.iter().copied().collect(), AXIS);
    report("fig8", &f.fig8, &|r| r.measurement.tip_force.iter().copied().collect(), AXIS);
    for (law, recs) in &f.fig9 {
        let drift = tendon_core::experiments::nullspace_drift(&p, recs)?;
        println!("fig9    {law:<20} null-space drift {:.4e} rad", drift);
    }
    println!("wrote 5 CSVs to {}", out.display());
    Ok(())
}
