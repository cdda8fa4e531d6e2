//! Joint-space laws, Sect. III.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use super::named_enum;
use crate::routing::Routing;

named_enum!(
    /// The joint-space laws by name.
    JointLaw, "joint law", {
        /// `torque`: (9) with τ_c = τ_d + τ_dq — the classic law; couples joints in free space (16).
        Torque => "torque",
        /// `position`: (17), f_td = αR(τ_d + τ_dq) + f_t0 — decoupled motion (18), coupled torques (19).
        Position => "position",
        /// `generic`: (20)/(21), τ_c = τ_d + αRᵀRτ_dq — decoupled in both cases.
        Generic => "generic",
        /// `position_contact`: the comparison law of Fig. 6, τ_c = τ + αRᵀR(τ_d − τ) + αRᵀRτ_dq
        /// with the measured joint torque τ.
        PositionContact => "position_contact",
    }
);

/// Joint-space gains, Sect. V defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JointGains {
    /// α of (17)/(20) [1/m²]. Paper: 10000.
    pub alpha_per_m2: f64,
    /// K_P = k·I of (14) [N·m/rad]. Paper: 2.
    pub kp_nm_per_rad: f64,
    /// K_D = k·I of (14) [N·m·s/rad]. Paper: 0.0015.
    pub kd_nms_per_rad: f64,
    /// Time constant of the first-order filter on τ_dq [s]. Paper: 0.020.
    pub filter_time_constant_s: f64,
}

impl Default for JointGains {
    fn default() -> Self {
        Self { alpha_per_m2: 10_000.0, kp_nm_per_rad: 2.0, kd_nms_per_rad: 0.0015, filter_time_constant_s: 0.020 }
    }
}

/// τ_c of the joint-space law `law`; the tendon forces follow by (9).
///
/// `tau_dq` is the (filtered) PD torque (14), `tau_d` the desired joint torque and `tau` the
/// measured joint torque Rᵀf_t (used only by `position_contact`), all [N·m].
pub fn joint_command(
    law: JointLaw,
    routing: &Routing,
    alpha: f64,
    tau_d: &DVector<f64>,
    tau_dq: &DVector<f64>,
    tau: &DVector<f64>,
) -> DVector<f64> {
    let rtr = routing.rtr();
    match law {
        JointLaw::Torque => tau_d + tau_dq,
        // (17) written as (9) through (43): αRτ = R⁺ᵀ(αRᵀR)τ.
        JointLaw::Position => rtr * (tau_d + tau_dq) * alpha,
        JointLaw::Generic => tau_d + rtr * tau_dq * alpha,
        JointLaw::PositionContact => tau + rtr * (tau_d - tau + tau_dq) * alpha,
    }
}

/// Tendon forces of (17) in its own form, f = αRτ_dq (without pretension) [N]; equal to
/// R⁺ᵀ(αRᵀRτ_dq) by (43).
pub fn position_tendon_forces(routing: &Routing, alpha: f64, tau_dq: &DVector<f64>) -> DVector<f64> {
    routing.matrix() * tau_dq * alpha
}
