//! The parameter tree: `Default` = the paper's values and our documented assumptions, loadable
//! from TOML (unknown keys rejected), validated once with errors naming field and value.
//! `config/default.toml` ships the same values (a test keeps them equal).

use std::path::Path;

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::actuation::ActuationParams;
use crate::error::{CoreError, Result};
use crate::kinematics::FingerGeometry;
use crate::laws::{named_enum, CartesianGains, JointGains};
use crate::routing::{DavidRadii, Routing};
use crate::tension::TensionParams;

named_enum!(
    /// Which routing matrix to build.
    RoutingPreset, "routing preset", {
        /// The David index finger, eq. (3), 8 tendons.
        DavidIndex => "david_index",
        /// The 6-tendon variant ([`DavidRadii::matrix6`]).
        SixTendon => "six_tendon",
        /// `custom_matrix_m`, row per tendon.
        Custom => "custom",
    }
);

/// Routing selection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RoutingParams {
    /// Preset.
    pub preset: RoutingPreset,
    /// Radii for the presets [m].
    pub radii: DavidRadii,
    /// Rows of R for `preset = "custom"` [m]; ignored otherwise.
    pub custom_matrix_m: Vec<Vec<f64>>,
}

impl Default for RoutingParams {
    fn default() -> Self {
        Self { preset: RoutingPreset::DavidIndex, radii: DavidRadii::default(), custom_matrix_m: Vec::new() }
    }
}

/// Every parameter of the finger and its controller.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// Tendon routing.
    pub routing: RoutingParams,
    /// Link lengths, joint limits.
    pub geometry: FingerGeometry,
    /// Motors, springs, inner loop.
    pub actuation: ActuationParams,
    /// Tendon-force range, pretension, distribution.
    pub tension: TensionParams,
    /// Joint-space gains.
    pub joint: JointGains,
    /// Cartesian gains.
    pub cartesian: CartesianGains,
}

/// The shipped parameter file (identical to `Params::default()`).
pub const DEFAULT_TOML: &str = include_str!("../config/default.toml");

struct Check<'a>(&'a mut Vec<CoreError>);

impl Check<'_> {
    fn test(&mut self, field: &str, value: f64, ok: bool, reason: &str) {
        if !value.is_finite() || !ok {
            self.0.push(crate::check::invalid(field, value, reason));
        }
    }
    fn positive(&mut self, field: &str, v: f64) {
        self.0.extend(crate::check::check_positive(field, v).err());
    }
    fn non_negative(&mut self, field: &str, v: f64) {
        self.0.extend(crate::check::check_non_negative(field, v).err());
    }
}

impl Params {
    /// Parses TOML; missing keys take their defaults, unknown keys are errors.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let p: Self = toml::from_str(text).map_err(|e| CoreError::ConfigParse { message: e.to_string() })?;
        p.validate()?;
        Ok(p)
    }

    /// Reads and parses a TOML file.
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self> {
        let text = std::fs::read_to_string(path.as_ref())
            .map_err(|e| CoreError::ConfigParse { message: format!("{}: {e}", path.as_ref().display()) })?;
        Self::from_toml_str(&text)
    }

    /// Serialises to TOML.
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| CoreError::ConfigParse { message: e.to_string() })
    }

    /// Checks every field; returns the first problem (all are collected, the first reported).
    pub fn validate(&self) -> Result<()> {
        let mut errors = Vec::new();
        let mut c = Check(&mut errors);
        let r = &self.routing.radii;
        for (name, v) in [("r1_m", r.r1_m), ("r2_m", r.r2_m), ("r3_m", r.r3_m), ("r4_m", r.r4_m), ("r5_m", r.r5_m)] {
            c.positive(&format!("routing.radii.{name}"), v);
        }
        let g = &self.geometry;
        for (k, l) in g.link_lengths_m.iter().enumerate() {
            c.positive(&format!("geometry.link_lengths_m[{k}]"), *l);
        }
        for (k, [lo, hi]) in g.joint_limits_rad.iter().enumerate() {
            c.test(
                &format!("geometry.joint_limits_rad[{k}][0]"),
                *lo,
                lo < hi,
                "lower limit must be below the upper limit",
            );
            c.test(&format!("geometry.joint_limits_rad[{k}][1]"), *hi, hi.abs() < 4.0, "must be within ±4 rad");
        }
        c.non_negative("geometry.jacobian_sigma_min_m", g.jacobian_sigma_min_m);
        let a = &self.actuation;
        c.positive("actuation.motor.pulley_radius_m", a.motor.pulley_radius_m);
        c.positive("actuation.motor.inertia_kgm2", a.motor.inertia_kgm2);
        c.positive("actuation.motor.torque_limit_nm", a.motor.torque_limit_nm);
        c.positive("actuation.spring.stiffness_n_per_m", a.spring.stiffness_n_per_m);
        c.non_negative("actuation.spring.progressive_n_per_m2", a.spring.progressive_n_per_m2);
        c.non_negative("actuation.impedance.force_gain", a.impedance.force_gain);
        c.non_negative("actuation.impedance.damping_nms_per_rad", a.impedance.damping_nms_per_rad);
        let t = &self.tension;
        c.non_negative("tension.f_min_n", t.f_min_n);
        c.test("tension.f_max_n", t.f_max_n, t.f_max_n > t.f_min_n, "must exceed tension.f_min_n");
        c.test(
            "tension.pretension_n",
            t.pretension_n,
            t.pretension_n >= t.f_min_n && t.pretension_n <= t.f_max_n,
            "must lie in [f_min_n, f_max_n]",
        );
        let j = &self.joint;
        c.positive("joint.alpha_per_m2", j.alpha_per_m2);
        c.non_negative("joint.kp_nm_per_rad", j.kp_nm_per_rad);
        c.non_negative("joint.kd_nms_per_rad", j.kd_nms_per_rad);
        c.non_negative("joint.filter_time_constant_s", j.filter_time_constant_s);
        let k = &self.cartesian;
        c.positive("cartesian.alpha_c", k.alpha_c);
        c.non_negative("cartesian.kcp_n_per_m", k.kcp_n_per_m);
        c.non_negative("cartesian.kcd_ns_per_m", k.kcd_ns_per_m);
        c.non_negative("cartesian.beta", k.beta);
        c.non_negative("cartesian.filter_time_constant_s", k.filter_time_constant_s);
        for (i, v) in k.nullspace_posture_rad.iter().enumerate() {
            c.test(&format!("cartesian.nullspace_posture_rad[{i}]"), *v, v.abs() < 4.0, "must be within ±4 rad");
        }
        if let Some(first) = errors.into_iter().next() {
            return Err(first);
        }
        self.routing().map(|_| ())
    }

    /// Builds (and validates) the routing.
    pub fn routing(&self) -> Result<Routing> {
        let r = match self.routing.preset {
            RoutingPreset::DavidIndex => self.routing.radii.matrix8(),
            RoutingPreset::SixTendon => self.routing.radii.matrix6(),
            RoutingPreset::Custom => {
                let rows = &self.routing.custom_matrix_m;
                let cols = rows.first().map_or(0, Vec::len);
                if let Some(bad) = rows.iter().position(|r| r.len() != cols) {
                    return Err(CoreError::InvalidParameter {
                        field: format!("routing.custom_matrix_m[{bad}]"),
                        value: format!("{} entries", rows[bad].len()),
                        reason: format!("every row must have {cols} entries like row 0"),
                    });
                }
                DMatrix::from_row_iterator(rows.len(), cols, rows.iter().flatten().copied())
            }
        };
        if r.ncols() != crate::kinematics::JOINTS {
            return Err(CoreError::InvalidParameter {
                field: "routing.custom_matrix_m".into(),
                value: format!("{} columns", r.ncols()),
                reason: format!("the finger has {} joints", crate::kinematics::JOINTS),
            });
        }
        Routing::new(r)
    }
}
