//! No input makes a public function panic: NaN/inf give errors, not garbage.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::panic::{catch_unwind, AssertUnwindSafe};

use nalgebra::{DMatrix, DVector, Vector3};
use proptest::prelude::*;
use tendon_core::{
    CartesianLaw, CartesianTargets, Controller, CoreError, JointLaw, JointTargets, Kinematics, Law, Measurement,
    Params, Routing, Targets, TensionManager, TensionMode, TensionParams,
};

/// Any f64, biased towards the awkward ones.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -10.0f64..10.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => any::<f64>(),
    ]
}

fn vecf(n: usize) -> impl Strategy<Value = DVector<f64>> {
    proptest::collection::vec(any_f64(), n).prop_map(DVector::from_vec)
}

fn all_laws() -> Vec<Law> {
    JointLaw::ALL.iter().map(|l| Law::Joint(*l)).chain(CartesianLaw::ALL.iter().map(|l| Law::Cartesian(*l))).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn controller_never_panics(q in vecf(4), qdot in vecf(4), f_t in vecf(8), thd in vecf(8), f in vecf(3), tgt in vecf(9), dt in any_f64(), law_ix in 0usize..10) {
        let law = all_laws()[law_ix];
        let mut c = Controller::new(&Params::default(), law).unwrap();
        let m = Measurement { q: q.clone(), qdot: qdot.clone(), tendon_forces: f_t.clone(), motor_velocity: thd.clone(), tip_force: Vector3::new(f[0], f[1], f[2]) };
        let targets = match law {
            Law::Joint(_) => Targets::Joint(JointTargets { q_d: tgt.rows(0, 4).into(), qdot_d: tgt.rows(4, 4).into(), tau_d: DVector::from_element(4, tgt[8]) }),
            Law::Cartesian(_) => Targets::Cartesian(CartesianTargets { x_d: Vector3::new(tgt[0], tgt[1], tgt[2]), xdot_d: Vector3::new(tgt[3], tgt[4], tgt[5]), f_d: Vector3::new(tgt[6], tgt[7], tgt[8]) }),
        };
        let result = catch_unwind(AssertUnwindSafe(|| c.compute(&m, &targets, dt)));
        prop_assert!(result.is_ok(), "panicked");
        let all_finite = [&q, &qdot, &f_t, &thd, &f, &tgt].iter().all(|v| v.iter().all(|x| x.is_finite())) && dt.is_finite() && dt > 0.0;
        match result.unwrap() {
            Ok(cmd) => {
                prop_assert!(all_finite, "non-finite input accepted");
                prop_assert!(cmd.tau_m.iter().all(|v| v.is_finite()) && cmd.f_td.iter().all(|v| v.is_finite()));
                prop_assert!(cmd.tau_m.amax() <= 3.0 + 1e-12);
            }
            Err(e) => prop_assert!(!all_finite || matches!(e, CoreError::NonFinite { .. }), "finite input rejected: {e}"),
        }
    }

    #[test]
    fn routing_kinematics_tension_never_panic(r in proptest::collection::vec(any_f64(), 32), q in vecf(4), tau in vecf(4)) {
        let res = catch_unwind(|| {
            let _ = Routing::new(DMatrix::from_row_slice(8, 4, &r));
            let kin = Kinematics::new(Default::default());
            let fk = kin.forward(&q);
            let jac = kin.jacobian(&q);
            let routing = Params::default().routing().unwrap();
            let t = TensionManager::new(&routing, TensionParams { mode: TensionMode::Optimal, ..Default::default() }).distribute(&tau);
            let finite = q.iter().all(|v| v.is_finite());
            assert_eq!(fk.is_ok(), finite);
            assert_eq!(jac.is_ok(), finite);
            assert_eq!(t.is_ok(), tau.iter().all(|v| v.is_finite()));
        });
        prop_assert!(res.is_ok());
    }

    #[test]
    fn params_validation_names_the_field(v in any_f64()) {
        let mut p = Params::default();
        p.actuation.motor.inertia_kgm2 = v;
        let res = catch_unwind(|| p.validate());
        prop_assert!(res.is_ok());
        match res.unwrap() {
            Ok(()) => prop_assert!(v.is_finite() && v > 0.0),
            Err(CoreError::InvalidParameter { field, .. }) => prop_assert_eq!(field, "actuation.motor.inertia_kgm2"),
            Err(e) => prop_assert!(false, "unexpected {e}"),
        }
    }
}

#[test]
fn wrong_lengths_and_kinds_are_errors() {
    let mut c = Controller::new(&Params::default(), Law::Cartesian(CartesianLaw::Generic)).unwrap();
    let good = Measurement {
        q: DVector::from_vec(vec![0.0, 0.5, 0.7, 0.5]),
        qdot: DVector::zeros(4),
        tendon_forces: DVector::from_element(8, 25.0),
        motor_velocity: DVector::zeros(8),
        tip_force: Vector3::zeros(),
    };
    let t = Targets::Cartesian(CartesianTargets {
        x_d: Vector3::new(0.07, 0.0, -0.07),
        xdot_d: Vector3::zeros(),
        f_d: Vector3::zeros(),
    });
    assert!(c.compute(&good, &t, 0.001).is_ok());
    let short = Measurement { q: DVector::zeros(3), ..good.clone() };
    assert_eq!(
        c.compute(&short, &t, 0.001).unwrap_err(),
        CoreError::DimensionMismatch { quantity: "q", expected: 4, got: 3 }
    );
    let jt = Targets::Joint(JointTargets::position(DVector::zeros(4)));
    assert!(matches!(c.compute(&good, &jt, 0.001), Err(CoreError::TargetMismatch { .. })));
    assert!(matches!(c.compute(&good, &t, 0.0), Err(CoreError::InvalidParameter { .. })));
}
