//! Algebraic properties of the laws: (9)/(15), (17) ≡ (9) by (43), (25) ≡ (26) by (52),
//! (31) → f = f_d, and the name parsing.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use nalgebra::{DVector, Vector3};
use proptest::prelude::*;
use tendon_core::laws::cartesian::{combined_force, endpoint_force_from_tendons};
use tendon_core::laws::joint::position_tendon_forces;
use tendon_core::laws::{joint_command, JointLaw};
use tendon_core::{CartesianLaw, Kinematics, Params, TensionManager, TensionParams};

fn vec4() -> impl Strategy<Value = DVector<f64>> {
    proptest::collection::vec(-0.3f64..0.3, 4).prop_map(DVector::from_vec)
}

proptest! {
    #[test]
    fn eq_15_torque_law_reaches_tau_d(tau_d in vec4()) {
        let routing = Params::default().routing().unwrap();
        let tm = TensionManager::new(&routing, TensionParams::default());
        let (lo, hi) = tm.shift_interval(&(routing.pinv_t() * &tau_d));
        prop_assume!(lo <= hi); // inside the feasible set
        let tau_c = joint_command(JointLaw::Torque, &routing, 1e4, &tau_d, &DVector::zeros(4), &DVector::zeros(4));
        let f_td = tm.distribute(&tau_c).unwrap();
        prop_assert!(!f_td.saturated);
        let tau = routing.transpose() * &f_td.forces;
        prop_assert!((&tau - &tau_d).amax() <= 1e-9 * tau_d.amax().max(1e-3), "{tau} vs {tau_d}");
    }

    #[test]
    fn eq_17_both_forms_agree(tau_dq in vec4()) {
        let routing = Params::default().routing().unwrap();
        let alpha = 1e4;
        let direct = position_tendon_forces(&routing, alpha, &tau_dq); // αRτ_dq
        let via_9 = routing.pinv_t() * joint_command(JointLaw::Position, &routing, alpha, &DVector::zeros(4), &tau_dq, &DVector::zeros(4));
        prop_assert!((direct - via_9).amax() < 1e-9);
    }

    #[test]
    fn eq_25_equals_26_and_31_converges_to_f_d(q in (-0.3f64..0.3, 0.2f64..1.2, 0.3f64..1.3, 0.2f64..1.1), f in proptest::collection::vec(-2.0f64..2.0, 6)) {
        let p = Params::default();
        let routing = p.routing().unwrap();
        let kin = Kinematics::new(p.geometry);
        let q = DVector::from_vec(vec![q.0, q.1, q.2, q.3]);
        let j = kin.jacobian(&q).unwrap();
        // Away from singularities, where J⁺ is exactly (46) (not damped).
        prop_assume!((&j * j.transpose()).symmetric_eigenvalues().min() > p.geometry.jacobian_sigma_min_m.powi(2));
        let jp = kin.jacobian_pinv(&j).unwrap();
        let f_dx = Vector3::new(f[0], f[1], f[2]);
        let f_d = Vector3::new(f[3], f[4], f[5]);
        // (25): α_cRJ⁺f_dx; (26): α_c(J⁺ᵀRᵀ)⁺J⁺ᵀRᵀRJ⁺f_dx.
        let a_c = p.cartesian.alpha_c;
        let f25 = routing.matrix() * (&jp * f_dx) * a_c;
        let a = jp.transpose() * routing.transpose();
        let a_pinv = a.transpose() * (&a * a.transpose()).try_inverse().unwrap();
        let f26 = &a_pinv * (&a * routing.matrix() * (&jp * f_dx)) * a_c;
        prop_assert!((&f25 - &f26).amax() < 1e-9 * (1.0 + f25.amax()));
        // (28) with f_dx = 0 is f_d, and (31) with f_dx = 0 through (9) yields endpoint force f_d (23).
        prop_assert!((combined_force(&routing, a_c, &jp, &f_d, &Vector3::zeros()) - f_d).amax() < 1e-12);
        let f_t = routing.pinv_t() * (j.transpose() * f_d);
        prop_assert!((endpoint_force_from_tendons(&routing, &jp, &f_t) - f_d).amax() < 1e-9);
    }
}

#[test]
fn laws_parse_by_name() {
    for law in JointLaw::ALL {
        assert_eq!(law.as_str().parse::<JointLaw>().unwrap(), *law);
    }
    for law in CartesianLaw::ALL {
        assert_eq!(law.to_string().parse::<CartesianLaw>().unwrap(), *law);
    }
    assert_eq!(JointLaw::NAMES, ["torque", "position", "generic", "position_contact"]);
    assert_eq!(
        CartesianLaw::NAMES,
        ["transpose", "generic", "generic_tendon", "generic_30", "generic_nullspace", "position_contact"]
    );
    let err = "force".parse::<JointLaw>().unwrap_err().to_string();
    assert!(err.contains("force") && err.contains("generic"), "{err}");
}
