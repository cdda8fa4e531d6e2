//! Appendix A and B identities on random full-rank matrices, and the routing's derived
//! quantities (10)–(13).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use tendon_core::linalg::{left_pinv, rank, right_pinv};
use tendon_core::{DavidRadii, Routing};

fn close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) -> bool {
    (a - b).amax() <= tol * (1.0 + b.amax())
}

/// A random m×n matrix with entries in [−1, 1], kept only if well conditioned.
fn matrix(rows: std::ops::Range<usize>, cols: std::ops::Range<usize>) -> impl Strategy<Value = DMatrix<f64>> {
    (rows, cols)
        .prop_flat_map(|(m, n)| {
            proptest::collection::vec(-1.0f64..1.0, m * n).prop_map(move |v| DMatrix::from_row_slice(m, n, &v))
        })
        .prop_filter("well conditioned", |a| {
            let sv = a.singular_values();
            sv.min() > 1e-2 * sv.max()
        })
}

fn tall() -> impl Strategy<Value = DMatrix<f64>> {
    (2usize..6).prop_flat_map(|n| matrix(n + 1..n + 6, n..n + 1))
}

fn wide() -> impl Strategy<Value = DMatrix<f64>> {
    matrix(3..4, 4..8)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn left_inverse_identities_38_to_43(r in tall()) {
        let (m, n) = r.shape();
        let rp = left_pinv(&r).unwrap();
        let (i_n, i_m) = (DMatrix::identity(n, n), DMatrix::identity(m, m));
        prop_assert!(close(&(&rp * &r), &i_n, 1e-9));                                   // (38)
        let rrp = &r * &rp;
        prop_assert!(!close(&rrp, &i_m, 1e-3));                                          // (39) ≠ I
        prop_assert_eq!(rank(&rrp), n);                                                  //      a rank-n projector
        prop_assert!(close(&(&rrp * &rrp), &rrp, 1e-9));
        prop_assert!(close(&(r.transpose() * rp.transpose()), &i_n, 1e-9));              // (40)
        prop_assert!(!close(&(rp.transpose() * r.transpose()), &i_m, 1e-3));             // (41) ≠ I
        prop_assert!(close(&(&rp * rp.transpose() * r.transpose() * &r), &i_n, 1e-9));   // (42)
        prop_assert!(close(&(rp.transpose() * r.transpose() * &r), &r, 1e-9));           // (43)
    }

    #[test]
    fn right_inverse_identities_47_to_52(j in wide()) {
        let n = j.ncols();
        let jp = right_pinv(&j).unwrap();
        let (i_n, i_3) = (DMatrix::identity(n, n), DMatrix::identity(3, 3));
        prop_assert!(!close(&(&jp * &j), &i_n, 1e-3));                                   // (47) ≠ I
        prop_assert!(close(&(&j * &jp), &i_3, 1e-9));                                    // (48)
        // (49), (50) as printed are garbled; their right-hand sides (J⁺J)ᵀ and (JJ⁺)ᵀ read
        // JᵀJ⁺ᵀ ≠ I_n and J⁺ᵀJᵀ = I_3.
        prop_assert!(!close(&(j.transpose() * jp.transpose()), &i_n, 1e-3));            // (49)
        prop_assert!(close(&(jp.transpose() * j.transpose()), &i_3, 1e-9));             // (50)
        prop_assert!(close(&(jp.transpose() * &jp * &j * j.transpose()), &i_3, 1e-9));  // (51)
        prop_assert!(close(&(&jp * &j * j.transpose()), &j.transpose(), 1e-9));          // (52)
    }

    #[test]
    fn routing_derivatives_10_to_13(radii in (0.002f64..0.02, 0.002f64..0.02, 0.002f64..0.02, 0.0005f64..0.01, 0.0005f64..0.01)) {
        let radii = DavidRadii { r1_m: radii.0, r2_m: radii.1, r3_m: radii.2, r4_m: radii.3, r5_m: radii.4 };
        for routing in [Routing::david_index(&radii).unwrap(), Routing::six_tendon(&radii).unwrap()] {
            let (m, n) = (routing.tendons(), routing.joints());
            let r = routing.matrix();
            let p = routing.projector();
            // (12): RᵀP = 0 to rounding. P = I − R(RᵀR)⁻¹Rᵀ goes through the normal equations,
            // whose error grows as ε·κ(R)²·‖R‖: the six-tendon routing with a 0.5 mm r₅ has
            // κ ≈ 7e4 and a residual of 1.4e-9 (a fixed 1e-9 failed there).
            let sv = r.singular_values();
            let kappa = sv.max() / sv.min();
            let bound = 8.0 * f64::EPSILON * kappa * kappa * r.amax();
            prop_assert!((r.transpose() * p).amax() <= bound.max(1e-15), "RᵀP = {:e} > {:e} (κ = {:e})", (r.transpose() * p).amax(), bound, kappa);
            let b = routing.null_basis();
            prop_assert_eq!(b.shape(), (m, m - n));
            prop_assert!(close(&(b.transpose() * b), &DMatrix::identity(m - n, m - n), 1e-9)); // R₁ᵀR₁ = I
            prop_assert!((r.transpose() * b).amax() < 1e-10 * r.amax());
            let rr1 = DMatrix::from_columns(&r.column_iter().chain(b.column_iter()).collect::<Vec<_>>());
            prop_assert_eq!(rank(&rr1), m);                                               // [R R₁] invertible
            let pos = routing.positive_null_vector();
            prop_assert!(pos.min() >= 1.0 - 1e-12);                                       // strictly positive
            prop_assert!((r.transpose() * pos).amax() < 1e-10 * r.amax());                        // (10)
        }
    }

    #[test]
    fn tendon_space_13_equals_9_plus_11(tau in proptest::collection::vec(-1.0f64..1.0, 4), f1 in proptest::collection::vec(-50.0f64..50.0, 4)) {
        let routing = Routing::david_index(&DavidRadii::default()).unwrap();
        let (tau, f1) = (DVector::from_vec(tau), DVector::from_vec(f1));
        let f = routing.tendon_space(&tau, &f1).unwrap();
        // (13) → Rᵀf = τ_d exactly, and the null-space part is R₁f_t1.
        prop_assert!((routing.transpose() * &f - &tau).amax() < 1e-9);
        prop_assert!((routing.null_basis().transpose() * &f - &f1).amax() < 1e-9);
        // The inverse of [R R₁]ᵀ applied to [τ; f_t1] is the same vector.
        let rr1 = DMatrix::from_columns(&routing.matrix().column_iter().chain(routing.null_basis().column_iter()).collect::<Vec<_>>());
        let stacked = DVector::from_iterator(8, tau.iter().chain(f1.iter()).copied());
        let direct = rr1.transpose().lu().solve(&stacked).unwrap();
        prop_assert!((direct - f).amax() < 1e-6);
    }
}

#[test]
fn david_routing_has_the_structure_of_eq_3() {
    let r = DavidRadii::default();
    let m = r.matrix8();
    // Tendons 5–8 are routed through the axis of joint 2; tendons 1–6 end before joint 4.
    assert!((4..8).all(|i| m[(i, 1)] == 0.0));
    assert!((0..6).all(|i| m[(i, 3)] == 0.0));
    assert!(r.r4_m < r.r1_m.min(r.r2_m).min(r.r3_m) && r.r5_m < r.r1_m.min(r.r2_m).min(r.r3_m));
    assert_eq!(m[(6, 2)], m[(6, 3)]);
}
