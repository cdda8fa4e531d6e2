//! J(q) against central finite differences of x(q); J⁺ against (46).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use nalgebra::{DVector, Matrix3};
use proptest::prelude::*;
use tendon_core::{FingerGeometry, Kinematics};

proptest! {
    #[test]
    fn jacobian_matches_finite_differences(q in proptest::collection::vec(-1.5f64..1.5, 4)) {
        let kin = Kinematics::new(FingerGeometry::default());
        let q = DVector::from_vec(q);
        let j = kin.jacobian(&q).unwrap();
        let h = 1e-6;
        for k in 0..4 {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += h;
            qm[k] -= h;
            let fd = (kin.forward(&qp).unwrap() - kin.forward(&qm).unwrap()) / (2.0 * h);
            prop_assert!((fd - j.column(k)).amax() < 1e-8, "column {k}: {fd} vs {}", j.column(k));
        }
    }

    #[test]
    fn pinv_is_eq_46_away_from_singularities(q in (-0.3f64..0.3, 0.2f64..1.4, 0.3f64..1.5, 0.2f64..1.2)) {
        let kin = Kinematics::new(FingerGeometry::default());
        let q = DVector::from_vec(vec![q.0, q.1, q.2, q.3]);
        let j = kin.jacobian(&q).unwrap();
        let jp = kin.jacobian_pinv(&j).unwrap();
        let plain = j.transpose() * (&j * j.transpose()).try_inverse().unwrap();
        if (&j * j.transpose()).symmetric_eigenvalues().min() > 0.002f64.powi(2) {
            prop_assert!((jp - plain).amax() < 1e-9);
        }
    }

    /// The skipped eigen solve (a cheap certificate that σ_min ≥ σ0) changes no bit: over the
    /// whole joint range, stretched and singular postures included, J⁺ equals the damped
    /// least-squares law of its doc with the eigenvalues solved every time.
    #[test]
    fn pinv_damps_exactly_as_with_the_eigen_solve_every_time(
        q in (-0.4f64..0.4, -0.05f64..1.6, -0.05f64..1.7, -0.05f64..1.4),
        sigma0 in prop_oneof![Just(0.002), 0.0005f64..0.05],
    ) {
        let q = DVector::from_vec(vec![q.0, q.1, q.2, q.3]);
        let j = Kinematics::new(FingerGeometry::default()).jacobian(&q).unwrap();
        let jjt = &j * j.transpose();
        let lambda_min = jjt.symmetric_eigenvalues().min().max(0.0);
        let mut m = jjt;
        if lambda_min < sigma0 * sigma0 {
            m += Matrix3::identity() * (sigma0 * sigma0 - lambda_min);
        }
        let reference = m.try_inverse().map(|inv| j.transpose() * inv);
        prop_assert_eq!(tendon_core::linalg::endpoint_pinv(&j, sigma0), reference);
    }
}

#[test]
fn stretched_finger_is_singular_but_pinv_stays_bounded() {
    let kin = Kinematics::new(FingerGeometry::default());
    let q = DVector::zeros(4);
    let x = kin.forward(&q).unwrap();
    assert!((x[0] - 0.099).abs() < 1e-12 && x[1].abs() < 1e-12 && x[2].abs() < 1e-12);
    let j = kin.jacobian(&q).unwrap();
    let jp = kin.jacobian_pinv(&j).unwrap();
    assert!(jp.iter().all(|v| v.is_finite()) && jp.amax() < 1.0 / 0.002 + 1.0);
}
