//! Forward kinematics and endpoint Jacobian of the 4-joint finger, eqs. (7), (8), (46).
//!
//! Palm frame (the frame of every Cartesian quantity in the project): origin at the MCP joint,
//! x along the stretched finger, z towards the back of the hand, y = z × x. Joint 1 (MCP
//! ab/adduction) turns about z; joints 2–4 (flexion of MCP, PIP, DIP) about the finger's own
//! y axis, positive flexion curling the tip towards −z (the palm). With φ₂ = q₂,
//! φ₃ = q₂ + q₃, φ₄ = q₂ + q₃ + q₄ and ρ = Σ lₖ cos φₖ, h = Σ lₖ sin φₖ:
//! x(q) = (ρ cos q₁, ρ sin q₁, −h).

use nalgebra::{DVector, Matrix3xX, MatrixXx3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{check_input, CoreError, Result};
use crate::linalg::endpoint_pinv;

/// Number of joints of the finger model.
pub const JOINTS: usize = 4;

/// Geometry of the finger, shared by this crate's kinematics and the rapier model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FingerGeometry {
    /// Lengths of proximal, middle and distal link [m]; the distal one is measured to the
    /// centre of the fingertip pad, the endpoint x. Assumption: a human-sized index finger
    /// scaled ~1.1 like the David hand (45, 30, 24 mm).
    pub link_lengths_m: [f64; 3],
    /// Lower/upper joint limits [rad]: ab/adduction ±0.35, MCP −0.2…1.6, PIP 0…1.75,
    /// DIP 0…1.4. Assumption from human ranges; enforced by the rapier model.
    pub joint_limits_rad: [[f64; 2]; JOINTS],
    /// Smallest singular value of J [m] below which J⁺ is damped (see
    /// [`crate::linalg::endpoint_pinv`]); 0 gives the plain (46). Default 2 mm, far below
    /// σ_min ≈ 20 mm of the working postures, so it only acts near a stretched finger.
    pub jacobian_sigma_min_m: f64,
}

impl Default for FingerGeometry {
    fn default() -> Self {
        Self {
            link_lengths_m: [0.045, 0.030, 0.024],
            joint_limits_rad: [[-0.35, 0.35], [-0.2, 1.6], [0.0, 1.75], [0.0, 1.4]],
            jacobian_sigma_min_m: 0.002,
        }
    }
}

/// Endpoint kinematics of the finger.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Kinematics {
    geometry: FingerGeometry,
}

impl Kinematics {
    /// Builds kinematics from (already validated) geometry.
    pub fn new(geometry: FingerGeometry) -> Self {
        Self { geometry }
    }

    /// The geometry.
    pub fn geometry(&self) -> &FingerGeometry {
        &self.geometry
    }

    /// Endpoint position x(q) in the palm frame [m].
    pub fn forward(&self, q: &DVector<f64>) -> Result<Vector3<f64>> {
        check_input("q", JOINTS, q.as_slice())?;
        Ok(self.forward_unchecked(q))
    }

    /// Endpoint Jacobian J(q) = ∂x/∂q ∈ ℝ^{3×4} [m/rad], eq. (7).
    pub fn jacobian(&self, q: &DVector<f64>) -> Result<Matrix3xX<f64>> {
        check_input("q", JOINTS, q.as_slice())?;
        Ok(self.jacobian_unchecked(q))
    }

    /// Right pseudo-inverse J⁺ (46), damped near singularities as documented on
    /// [`FingerGeometry::jacobian_sigma_min_m`].
    pub fn jacobian_pinv(&self, j: &Matrix3xX<f64>) -> Result<MatrixXx3<f64>> {
        endpoint_pinv(j, self.geometry.jacobian_sigma_min_m).ok_or(CoreError::NonFinite {
            quantity: "jacobian_pinv",
            index: 0,
            value: f64::NAN,
        })
    }

    /// x(q) without input checks (the caller has checked).
    pub(crate) fn forward_unchecked(&self, q: &DVector<f64>) -> Vector3<f64> {
        let [l1, l2, l3] = self.geometry.link_lengths_m;
        let (p2, p3, p4) = (q[1], q[1] + q[2], q[1] + q[2] + q[3]);
        let rho = l1 * p2.cos() + l2 * p3.cos() + l3 * p4.cos();
        let h = l1 * p2.sin() + l2 * p3.sin() + l3 * p4.sin();
        Vector3::new(rho * q[0].cos(), rho * q[0].sin(), -h)
    }

    /// J(q) without input checks.
    pub(crate) fn jacobian_unchecked(&self, q: &DVector<f64>) -> Matrix3xX<f64> {
        let [l1, l2, l3] = self.geometry.link_lengths_m;
        let (p2, p3, p4) = (q[1], q[1] + q[2], q[1] + q[2] + q[3]);
        let (c1, s1) = (q[0].cos(), q[0].sin());
        let rho = l1 * p2.cos() + l2 * p3.cos() + l3 * p4.cos();
        // ∂ρ/∂q_k and ∂h/∂q_k for the flexion joints k = 2, 3, 4 (sums over distal links).
        let drho =
            [-(l1 * p2.sin() + l2 * p3.sin() + l3 * p4.sin()), -(l2 * p3.sin() + l3 * p4.sin()), -(l3 * p4.sin())];
        let dh = [l1 * p2.cos() + l2 * p3.cos() + l3 * p4.cos(), l2 * p3.cos() + l3 * p4.cos(), l3 * p4.cos()];
        let mut j = Matrix3xX::zeros(JOINTS);
        j[(0, 0)] = -rho * s1;
        j[(1, 0)] = rho * c1;
        for k in 0..3 {
            j[(0, k + 1)] = drho[k] * c1;
            j[(1, k + 1)] = drho[k] * s1;
            j[(2, k + 1)] = -dh[k];
        }
        j
    }
}
