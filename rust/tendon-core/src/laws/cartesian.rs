//! Endpoint (Cartesian) laws, Sect. IV.

use nalgebra::{DVector, Matrix3, Matrix3xX, MatrixXx3, Vector3};
use serde::{Deserialize, Serialize};

use super::named_enum;
use crate::routing::Routing;

named_enum!(
    /// The Cartesian laws by name.
    CartesianLaw, "Cartesian law", {
        /// `transpose`: (9) with τ_c = Jᵀ(f_d + f_dx), the "force control" baseline of Fig. 7.
        Transpose => "transpose",
        /// `generic`: (9) with (31), τ_c = Jᵀf_d + α_cRᵀRJ⁺f_dx.
        Generic => "generic",
        /// `generic_tendon`: (24) with (28), f_td = (J⁺ᵀRᵀ)⁺f_c + f_t0.
        GenericTendon => "generic_tendon",
        /// `generic_30`: (9) with (30), τ_c = Rᵀ(J⁺ᵀRᵀ)⁺ f_c.
        Generic30 => "generic_30",
        /// `generic_nullspace`: (9) with (32), τ_c = Jᵀf_d + α_cRᵀR(J⁺f_dx + β(q_d − q)).
        GenericNullspace => "generic_nullspace",
        /// `position_contact`: the comparison law of Fig. 8,
        /// τ_c = τ + α_cRᵀRJ⁺(f_d − f) + α_cRᵀRJ⁺f_dx with measured τ and f.
        PositionContact => "position_contact",
    }
);

named_enum!(
    /// Where the posture q_d of (32) comes from.
    NullspaceReference, "null-space reference", {
        /// A configured posture ([`CartesianGains::nullspace_posture_rad`]).
        Posture => "posture",
        /// q_d = J⁺x_d, literally as the paper writes below (32).
        PseudoInverse => "pseudo_inverse",
    }
);

/// Cartesian gains, Sect. V defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CartesianGains {
    /// α_c of (25)–(32) [dimensionless as printed; α_cRᵀRJ⁺f is a torque]. Paper: 15.
    pub alpha_c: f64,
    /// K_CP = k·I of (27) [N/m]. Paper: 1333.
    pub kcp_n_per_m: f64,
    /// K_CD = k·I of (27) [N·s/m]. Paper: 1.
    pub kcd_ns_per_m: f64,
    /// β of (32) [the paper prints N/m; acts on a joint-angle error]. Paper: 100.
    pub beta: f64,
    /// Time constant of the first-order filter on f_dx [s]. Paper: 0.020.
    pub filter_time_constant_s: f64,
    /// Source of q_d in (32).
    pub nullspace_reference: NullspaceReference,
    /// Posture q_d of (32) when `nullspace_reference = "posture"` [rad]. Assumption: a
    /// pinch-ready posture.
    pub nullspace_posture_rad: [f64; 4],
}

impl Default for CartesianGains {
    fn default() -> Self {
        Self {
            alpha_c: 15.0,
            kcp_n_per_m: 1333.0,
            kcd_ns_per_m: 1.0,
            beta: 100.0,
            filter_time_constant_s: 0.020,
            nullspace_reference: NullspaceReference::Posture,
            nullspace_posture_rad: [0.0, 0.5, 0.7, 0.5],
        }
    }
}

/// The state-dependent inputs of a Cartesian law.
#[derive(Debug, Clone, Copy)]
pub struct CartesianTerms<'a> {
    /// J(q) [m/rad].
    pub j: &'a Matrix3xX<f64>,
    /// J⁺(q) (46) [rad/m].
    pub j_pinv: &'a MatrixXx3<f64>,
    /// Desired endpoint force f_d [N].
    pub f_d: &'a Vector3<f64>,
    /// Filtered PD force f_dx (27) [N].
    pub f_dx: &'a Vector3<f64>,
    /// Measured endpoint force f [N] (`position_contact` only).
    pub f: &'a Vector3<f64>,
    /// Measured joint torque τ = Rᵀf_t [N·m] (`position_contact` only).
    pub tau: &'a DVector<f64>,
    /// Joint angles q [rad] (`generic_nullspace` only).
    pub q: &'a DVector<f64>,
    /// Posture q_d of (32) [rad] (`generic_nullspace` only).
    pub q_d: &'a DVector<f64>,
}

/// What a Cartesian law produces.
#[derive(Debug, Clone, PartialEq)]
pub enum CartesianOutput {
    /// A generalised command τ_c for (9) [N·m].
    Torque(DVector<f64>),
    /// A base tendon-force vector (24) [N]; its torque is Rᵀ of it.
    TendonForces(DVector<f64>),
}

/// A = J⁺ᵀRᵀ ∈ ℝ^{3×m}, the map from tendon forces to endpoint force, (23).
fn force_map(routing: &Routing, j_pinv: &MatrixXx3<f64>) -> Matrix3xX<f64> {
    j_pinv.transpose() * routing.transpose()
}

/// A⁺ = Aᵀ(AAᵀ)⁻¹ with AAᵀ = J⁺ᵀRᵀRJ⁺, the right inverse of Appendix B; `None` if singular.
fn force_map_pinv(routing: &Routing, j_pinv: &MatrixXx3<f64>) -> Option<MatrixXx3<f64>> {
    let at: MatrixXx3<f64> = routing.matrix() * j_pinv;
    let aat: Matrix3<f64> = at.transpose() * &at;
    aat.try_inverse().map(|inv| at * inv)
}

/// f_c of (28): f_d + α_cJ⁺ᵀRᵀRJ⁺f_dx [N].
pub fn combined_force(
    routing: &Routing,
    alpha_c: f64,
    j_pinv: &MatrixXx3<f64>,
    f_d: &Vector3<f64>,
    f_dx: &Vector3<f64>,
) -> Vector3<f64> {
    let v = routing.rtr() * (j_pinv * f_dx);
    f_d + j_pinv.transpose() * v * alpha_c
}

/// The Cartesian law `law`. Returns `None` only if J⁺ᵀRᵀ loses rank (it cannot with a
/// full-rank J⁺ and routing, but the caller maps it to an error rather than trusting that).
pub fn cartesian_command(
    law: CartesianLaw,
    routing: &Routing,
    gains: &CartesianGains,
    t: &CartesianTerms<'_>,
) -> Option<CartesianOutput> {
    let rtr = routing.rtr();
    let a_c = gains.alpha_c;
    let out = match law {
        CartesianLaw::Transpose => CartesianOutput::Torque(t.j.transpose() * (t.f_d + t.f_dx)),
        // (31)
        CartesianLaw::Generic => CartesianOutput::Torque(t.j.transpose() * t.f_d + rtr * (t.j_pinv * t.f_dx) * a_c),
        // (24) with (28)
        CartesianLaw::GenericTendon => {
            let f_c = combined_force(routing, a_c, t.j_pinv, t.f_d, t.f_dx);
            CartesianOutput::TendonForces(force_map_pinv(routing, t.j_pinv)? * f_c)
        }
        // (30) = Rᵀ(J⁺ᵀRᵀ)⁺ f_c
        CartesianLaw::Generic30 => {
            let f_c = combined_force(routing, a_c, t.j_pinv, t.f_d, t.f_dx);
            CartesianOutput::Torque(routing.transpose() * (force_map_pinv(routing, t.j_pinv)? * f_c))
        }
        // (32)
        CartesianLaw::GenericNullspace => {
            let inner = t.j_pinv * t.f_dx + (t.q_d - t.q) * gains.beta;
            CartesianOutput::Torque(t.j.transpose() * t.f_d + rtr * inner * a_c)
        }
        CartesianLaw::PositionContact => {
            let inner = t.j_pinv * (t.f_d - t.f + t.f_dx);
            CartesianOutput::Torque(t.tau + rtr * inner * a_c)
        }
    };
    Some(out)
}

/// Endpoint force from joint torque, (53): f = J⁺ᵀτ [N].
pub fn endpoint_force(j_pinv: &MatrixXx3<f64>, tau: &DVector<f64>) -> Vector3<f64> {
    j_pinv.transpose() * tau
}

/// Endpoint force produced by tendon forces, (23): f = J⁺ᵀRᵀf_t [N].
pub fn endpoint_force_from_tendons(routing: &Routing, j_pinv: &MatrixXx3<f64>, f_t: &DVector<f64>) -> Vector3<f64> {
    force_map(routing, j_pinv) * f_t
}
