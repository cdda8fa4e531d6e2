//! The parameter tree: shipped TOML = Default, unknown keys rejected, errors name the field.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use tendon_core::{CoreError, Params, RoutingPreset, DEFAULT_TOML};

#[test]
fn shipped_toml_equals_default() {
    assert_eq!(Params::from_toml_str(DEFAULT_TOML).unwrap(), Params::default());
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/config/default.toml");
    assert_eq!(Params::from_toml_file(path).unwrap(), Params::default());
}

#[test]
fn defaults_are_the_papers() {
    let p = Params::default();
    assert_eq!((p.joint.alpha_per_m2, p.joint.kp_nm_per_rad, p.joint.kd_nms_per_rad), (10_000.0, 2.0, 0.0015));
    assert_eq!(
        (p.cartesian.alpha_c, p.cartesian.kcp_n_per_m, p.cartesian.kcd_ns_per_m, p.cartesian.beta),
        (15.0, 1333.0, 1.0, 100.0)
    );
    assert_eq!((p.joint.filter_time_constant_s, p.cartesian.filter_time_constant_s), (0.02, 0.02));
    assert_eq!((p.tension.f_min_n, p.tension.f_max_n, p.actuation.motor.torque_limit_nm), (12.0, 100.0, 3.0));
}

#[test]
fn round_trips_through_toml() {
    let mut p = Params::default();
    p.routing.preset = RoutingPreset::SixTendon;
    p.tension.pretension_n = 30.0;
    assert_eq!(Params::from_toml_str(&p.to_toml().unwrap()).unwrap(), p);
}

#[test]
fn partial_files_take_defaults() {
    let p = Params::from_toml_str("[tension]\npretension_n = 40.0\n").unwrap();
    assert_eq!(p.tension.pretension_n, 40.0);
    assert_eq!(p.joint, Params::default().joint);
}

#[test]
fn unknown_keys_are_rejected_by_name() {
    let err = Params::from_toml_str("[tension]\npretention_n = 40.0\n").unwrap_err();
    let CoreError::ConfigParse { message } = err else { unreachable!("{err}") };
    assert!(message.contains("pretention_n"), "{message}");
    assert!(Params::from_toml_str("[tensions]\n").is_err());
}

#[test]
fn invalid_values_name_field_and_value() {
    let err = Params::from_toml_str("[tension]\nf_min_n = 50.0\nf_max_n = 40.0\n").unwrap_err();
    assert!(matches!(&err, CoreError::InvalidParameter { field, .. } if field == "tension.f_max_n"), "{err}");
    let err = Params::from_toml_str("[routing.radii]\nr4_m = -0.001\n").unwrap_err();
    assert_eq!(err.to_string(), "invalid parameter `routing.radii.r4_m` = -0.001: must be finite and > 0");
    let err = Params::from_toml_str("[routing]\npreset = \"thumb\"\n").unwrap_err();
    assert!(err.to_string().contains("thumb"), "{err}");
}

#[test]
fn custom_routing_is_validated() {
    let ok = Params::from_toml_str(
        "[routing]\npreset = \"custom\"\ncustom_matrix_m = [[0.008,0.008,0,0],[-0.008,0.008,0,0],[0.008,-0.008,0,0],[-0.008,-0.008,0,0],[0.006,0,0.007,0],[-0.006,0,-0.007,0],[0.005,0,0.0065,0.0065],[-0.005,0,-0.0065,-0.0065]]\n",
    )
    .unwrap();
    assert_eq!(ok.routing().unwrap().matrix(), Params::default().routing().unwrap().matrix());
    let ragged =
        Params::from_toml_str("[routing]\npreset = \"custom\"\ncustom_matrix_m = [[1,0,0,0],[0,1,0]]\n").unwrap_err();
    assert!(ragged.to_string().contains("custom_matrix_m[1]"), "{ragged}");
    let no_positive = Params::from_toml_str(
        "[routing]\npreset = \"custom\"\ncustom_matrix_m = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1],[1,1,1,1]]\n",
    )
    .unwrap_err();
    assert!(matches!(no_positive, CoreError::NoPositiveNullVector { .. }));
}
