//! Motors, series-elastic tendons and the inner tendon-force impedance loop:
//! eqs. (4)–(6), (33), (36).
//!
//! Inner loop (the paper names it but does not print it; this form is ours):
//!
//! τ_m = R_m [ f_td + k_f (f_td − f_t) ] − d_m θ̇
//!
//! a feed-forward of the desired force through the pulley, a proportional force-error gain
//! k_f and motor damping d_m. With equal motors it keeps Appendix C's structure
//! M_m θ̈ = R_m(1 + k_f)(f_td − f_t) − d_m θ̇, so the decoupling results carry over.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use crate::laws::named_enum;

named_enum!(
    /// Force–elongation characteristic of the series-elastic element.
    SpringModel, "spring model", {
        /// f = k₀δ.
        Linear => "linear",
        /// f = k₀δ + k₁δ², stiffening like the DLR FAS element [24].
        Progressive => "progressive",
    }
);

/// Series-elastic tendon element (6)/(36).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpringParams {
    /// Characteristic.
    pub model: SpringModel,
    /// k₀ [N/m]. Assumption: 20 kN/m (100 N at 5 mm), FAS-like.
    pub stiffness_n_per_m: f64,
    /// k₁ of the progressive model [N/m²]. Assumption: 2·10⁶ (doubles k at 5 mm).
    pub progressive_n_per_m2: f64,
}

impl Default for SpringParams {
    fn default() -> Self {
        Self { model: SpringModel::Linear, stiffness_n_per_m: 20_000.0, progressive_n_per_m2: 2.0e6 }
    }
}

impl SpringParams {
    /// Tendon force for elongation δ = u_t − x_t + δ₀ [m] → [N]; a slack tendon (δ ≤ 0) carries 0.
    pub fn force(&self, elongation_m: f64) -> f64 {
        if elongation_m <= 0.0 {
            return 0.0;
        }
        match self.model {
            SpringModel::Linear => self.stiffness_n_per_m * elongation_m,
            SpringModel::Progressive => {
                (self.stiffness_n_per_m + self.progressive_n_per_m2 * elongation_m) * elongation_m
            }
        }
    }

    /// Local stiffness k_t = df/dδ at force f [N/m] (the K_t of (6), "may depend on f_t").
    pub fn stiffness_at_force(&self, force_n: f64) -> f64 {
        match self.model {
            SpringModel::Linear => self.stiffness_n_per_m,
            SpringModel::Progressive => {
                self.stiffness_n_per_m + 2.0 * self.progressive_n_per_m2 * self.elongation(force_n)
            }
        }
    }

    /// Elongation that carries force f ≥ 0 [m] (inverse of [`Self::force`]).
    pub fn elongation(&self, force_n: f64) -> f64 {
        let f = force_n.max(0.0);
        match self.model {
            SpringModel::Linear => f / self.stiffness_n_per_m,
            SpringModel::Progressive => {
                let (k0, k1) = (self.stiffness_n_per_m, self.progressive_n_per_m2);
                if k1 == 0.0 {
                    f / k0
                } else {
                    // Stable root of k₁δ² + k₀δ − f = 0.
                    2.0 * f / (k0 + (k0 * k0 + 4.0 * k1 * f).sqrt())
                }
            }
        }
    }
}

/// Motors and pulleys (4), (5), (33); all motors equal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotorParams {
    /// Motor pulley radius r_m, the diagonal of R_m [m]. Assumption: 10 mm.
    pub pulley_radius_m: f64,
    /// Motor-side inertia m_m at the pulley, incl. the gear (the diagonal of M_m) [kg·m²].
    /// Assumption: 3·10⁻³ (a 3·10⁻⁷ kg·m² rotor behind a 100:1 gear), i.e. 30 kg on the
    /// tendon: "the motor inertia is dominant because it is multiplied by the square of the
    /// gear ratio" (App. C).
    pub inertia_kgm2: f64,
    /// Motor torque limit τ_max [N·m]. Paper: 3.
    pub torque_limit_nm: f64,
}

impl Default for MotorParams {
    fn default() -> Self {
        Self { pulley_radius_m: 0.010, inertia_kgm2: 3.0e-3, torque_limit_nm: 3.0 }
    }
}

/// Gains of the inner impedance loop (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImpedanceParams {
    /// k_f, proportional gain on the tendon-force error [1]. Assumption: 2.
    pub force_gain: f64,
    /// d_m, motor damping [N·m·s/rad]. Assumption: 0.19, which with the defaults gives the
    /// motor–spring mode (ω = r_m√(k₀(1+k_f)/m_m) ≈ 45 rad/s) a damping ratio ≈ 0.7.
    pub damping_nms_per_rad: f64,
}

impl Default for ImpedanceParams {
    fn default() -> Self {
        Self { force_gain: 2.0, damping_nms_per_rad: 0.19 }
    }
}

/// All actuation parameters.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuationParams {
    /// Motors.
    pub motor: MotorParams,
    /// Series-elastic tendons.
    pub spring: SpringParams,
    /// Inner loop.
    pub impedance: ImpedanceParams,
}

impl ActuationParams {
    /// Inner impedance law: motor torques τ_m from desired f_td, measured f_t and θ̇ [N·m].
    pub fn motor_torques(&self, f_td: &DVector<f64>, f_t: &DVector<f64>, theta_dot: &DVector<f64>) -> DVector<f64> {
        let r_m = self.motor.pulley_radius_m;
        let k_f = self.impedance.force_gain;
        (f_td + (f_td - f_t) * k_f) * r_m - theta_dot * self.impedance.damping_nms_per_rad
    }

    /// Motor acceleration (33): θ̈ = M_m⁻¹(τ_m − R_m f_t) [rad/s²].
    pub fn motor_acceleration(&self, tau_m: &DVector<f64>, f_t: &DVector<f64>) -> DVector<f64> {
        (tau_m - f_t * self.motor.pulley_radius_m) / self.motor.inertia_kgm2
    }
}
