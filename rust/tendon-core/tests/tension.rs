//! Tension management on 10⁴ random commands, checked against an independent LP feasibility
//! test (microlp): in range whenever possible, flagged otherwise, never silently wrong.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use microlp::{ComparisonOp, OptimizationDirection, Problem};
use nalgebra::DVector;
use tendon_core::tension::scale_motor_torques;
use tendon_core::{Params, Routing, TensionManager, TensionMode, TensionParams};

/// Is there f with Rᵀf = τ and lo ≤ f ≤ hi? Decided by microlp.
fn feasible(routing: &Routing, tau: &DVector<f64>, lo: f64, hi: f64) -> bool {
    let mut lp = Problem::new(OptimizationDirection::Minimize);
    let vars: Vec<_> = (0..routing.tendons()).map(|_| lp.add_var(1.0, (lo, hi))).collect();
    for j in 0..routing.joints() {
        let expr: Vec<_> = vars.iter().enumerate().map(|(i, v)| (*v, routing.matrix()[(i, j)])).collect();
        lp.add_constraint(expr, ComparisonOp::Eq, tau[j]);
    }
    matches!(lp.solve(), Ok(microlp::SolveOutcome::Solution(_)))
}

/// A small deterministic generator (SplitMix64) so the 10⁴ cases are reproducible.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn check_routing(routing: &Routing, label: &str) {
    let limits = TensionParams::default();
    let (lo, hi) = (limits.f_min_n, limits.f_max_n);
    let shift = TensionManager::new(routing, TensionParams { mode: TensionMode::Shift, ..limits });
    let optimal = TensionManager::new(routing, TensionParams { mode: TensionMode::Optimal, ..limits });
    let mut rng = Rng(7);
    let (mut n_feasible, mut n_infeasible, mut n_shift_ok, mut n_boundary) = (0, 0, 0, 0);
    for _ in 0..10_000 {
        // Torques from 0 to ~2× what the range allows, in random directions.
        let scale = 1.2 * rng.uniform();
        let tau = DVector::from_fn(routing.joints(), |_, _| scale * (2.0 * rng.uniform() - 1.0));
        let margin = 1e-6;
        let surely_feasible = feasible(routing, &tau, lo + margin, hi - margin);
        let surely_infeasible = !feasible(routing, &tau, lo - margin, hi + margin);
        if !surely_feasible && !surely_infeasible {
            n_boundary += 1;
            continue;
        }
        for (mgr, name) in [(&shift, "shift"), (&optimal, "optimal")] {
            let res = mgr.distribute(&tau).unwrap();
            assert!(res.forces.iter().all(|f| (lo..=hi).contains(f)), "{label}/{name}: out of range {}", res.forces);
            if !res.saturated {
                // Never silently wrong: an unflagged result realises τ_c exactly.
                let err = (routing.transpose() * &res.forces - &tau).amax();
                assert!(err <= 1e-9 * (1.0 + tau.amax()), "{label}/{name}: Rᵀf − τ = {err}");
            }
        }
        let opt = optimal.distribute(&tau).unwrap();
        if surely_feasible {
            n_feasible += 1;
            assert!(!opt.saturated, "{label}: optimal failed on a feasible τ_c = {tau}");
        } else {
            n_infeasible += 1;
            assert!(opt.saturated, "{label}: infeasible τ_c not flagged");
            assert!(shift.distribute(&tau).unwrap().saturated);
        }
        let base = routing.pinv_t() * &tau;
        let (l, h) = shift.shift_interval(&base);
        let sh = shift.distribute(&tau).unwrap();
        if l <= h {
            n_shift_ok += 1;
            assert!(!sh.saturated, "{label}: shift flagged although its condition holds");
        } else {
            assert!(sh.saturated, "{label}: shift condition fails but not flagged");
        }
    }
    println!("{label}: 10⁴ τ_c: {n_feasible} feasible, {n_infeasible} infeasible, {n_boundary} within 1e-6 N of the boundary (skipped); shift feasible on {n_shift_ok}");
    assert!(n_feasible > 1000 && n_infeasible > 1000, "the sample must cover both cases");
    assert!(n_boundary < 100);
}

#[test]
fn david_index_tension_management() {
    check_routing(&Params::default().routing().unwrap(), "david_index");
}

#[test]
fn six_tendon_tension_management() {
    check_routing(&Routing::six_tendon(&Default::default()).unwrap(), "six_tendon");
}

#[test]
fn pretension_is_used_when_it_fits_9() {
    let routing = Params::default().routing().unwrap();
    let mgr = TensionManager::new(&routing, TensionParams::default());
    let tau = DVector::from_vec(vec![0.01, -0.02, 0.015, 0.005]);
    let res = mgr.distribute(&tau).unwrap();
    let expected = routing.pinv_t() * &tau + mgr.pretension(); // (9) with f_t0 of (10)
    assert!((res.forces - expected).amax() < 1e-12);
    assert!((routing.transpose() * mgr.pretension()).amax() < 1e-12);
}

#[test]
fn optimal_uses_least_total_tension() {
    let routing = Params::default().routing().unwrap();
    let lim = TensionParams::default();
    let opt = TensionManager::new(&routing, TensionParams { mode: TensionMode::Optimal, ..lim });
    let sh =
        TensionManager::new(&routing, TensionParams { mode: TensionMode::Shift, pretension_n: lim.f_min_n, ..lim });
    let tau = DVector::from_vec(vec![0.05, 0.2, -0.1, 0.05]);
    let (o, s) = (opt.distribute(&tau).unwrap(), sh.distribute(&tau).unwrap());
    assert!(!o.saturated && !s.saturated);
    assert!(o.forces.sum() <= s.forces.sum() + 1e-9, "{} > {}", o.forces.sum(), s.forces.sum());
    assert!(o.forces.min() < lim.f_min_n + 1e-9, "some tendon at the minimum");
}

#[test]
fn motor_torque_scaling_keeps_direction() {
    let mut rng = Rng(11);
    for _ in 0..1000 {
        let orig = DVector::from_fn(8, |_, _| 10.0 * (2.0 * rng.uniform() - 1.0));
        let mut tau = orig.clone();
        let scaled = scale_motor_torques(&mut tau, 3.0);
        assert_eq!(scaled, orig.amax() > 3.0);
        assert!(tau.amax() <= 3.0 + 1e-12);
        let s = tau.dot(&orig) / orig.norm_squared();
        assert!(s > 0.0 && s <= 1.0 + 1e-12);
        assert!((&orig * s - &tau).amax() < 1e-12, "parallel to the original");
    }
}
