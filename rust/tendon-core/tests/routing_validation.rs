//! Construction rejects what is not a controllable tendon-driven mechanism, each with its own error.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use nalgebra::DMatrix;
use tendon_core::{CoreError, Routing};

#[test]
fn too_few_tendons() {
    let square = DMatrix::<f64>::identity(4, 4);
    assert_eq!(Routing::new(square).unwrap_err(), CoreError::TooFewTendons { tendons: 4, joints: 4 });
    let wide = DMatrix::<f64>::from_element(3, 4, 0.01);
    assert!(matches!(Routing::new(wide), Err(CoreError::TooFewTendons { tendons: 3, joints: 4 })));
}

#[test]
fn rank_deficiency() {
    // (3) with column 4 := column 3: joints 3 and 4 cannot be told apart.
    let mut r = tendon_core::DavidRadii::default().matrix8();
    let c3 = r.column(2).into_owned();
    r.set_column(3, &c3);
    assert_eq!(Routing::new(r).unwrap_err(), CoreError::RankDeficient { rank: 3, joints: 4 });
}

#[test]
fn no_positive_null_vector() {
    // Rᵀp = 0 only for p ∝ (1, 1, −1): tendon 3 would have to push.
    let r = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    assert!(matches!(Routing::new(r), Err(CoreError::NoPositiveNullVector { .. })));
}

#[test]
fn non_finite_entries() {
    let mut r = tendon_core::DavidRadii::default().matrix8();
    r[(2, 1)] = f64::NAN;
    assert!(matches!(Routing::new(r), Err(CoreError::NonFinite { quantity: "routing", .. })));
}

#[test]
fn errors_say_what_is_wrong() {
    let e = Routing::new(DMatrix::<f64>::identity(4, 4)).unwrap_err().to_string();
    assert!(e.contains("4 tendons for 4 joints"), "{e}");
}
