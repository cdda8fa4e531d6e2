//! The tendon routing matrix R ∈ ℝ^{m×n} and everything derived from it once:
//! eqs. (1), (2), (10)–(13), (37).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{check_input, CoreError, Result};
use crate::linalg;
use crate::lp::{self, LpOutcome};

/// Pulley radii R₁…R₅ of the David index finger routing (3), in metres.
///
/// The paper gives the structure of (3) but no numbers. All five values are **assumptions**,
/// sized like the pulleys of a human-scale finger (the David index finger is ~1.1× human size):
/// R₁ at the MCP (both DoFs), R₂ at the PIP, R₃ at PIP and DIP for tendons 7/8, and the small
/// R₄, R₅ with which tendons 5–8 cross the MCP ab/adduction axis ("In order to reduce the
/// couplings, R₄ and R₅ are smaller than the other radii").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DavidRadii {
    /// R₁, MCP pulleys of tendons 1–4 (both MCP DoFs) [m]. Assumption: 8 mm.
    pub r1_m: f64,
    /// R₂, PIP pulley of tendons 5–6 [m]. Assumption: 7 mm.
    pub r2_m: f64,
    /// R₃, PIP and DIP pulleys of tendons 7–8 [m]. Assumption: 6.5 mm.
    pub r3_m: f64,
    /// R₄, MCP ab/adduction lever of tendons 5–6 [m]. Assumption: 6 mm (smaller than R₁–R₃,
    /// as the paper says, yet large enough that the (RᵀR)⁻¹ coupling of joint 1 is visible:
    /// −0.26 of joint 3's acceleration under the `torque` law).
    pub r4_m: f64,
    /// R₅, MCP ab/adduction lever of tendons 7–8 [m]. Assumption: 5 mm (smaller, as the paper says).
    pub r5_m: f64,
}

impl Default for DavidRadii {
    fn default() -> Self {
        Self { r1_m: 0.008, r2_m: 0.007, r3_m: 0.0065, r4_m: 0.006, r5_m: 0.005 }
    }
}

impl DavidRadii {
    /// The 8×4 routing matrix of eq. (3), row i = tendon i, column j = joint j
    /// (MCP ab/adduction, MCP flexion, PIP, DIP).
    pub fn matrix8(&self) -> DMatrix<f64> {
        let Self { r1_m: r1, r2_m: r2, r3_m: r3, r4_m: r4, r5_m: r5 } = *self;
        #[rustfmt::skip]
        let m = DMatrix::from_row_slice(8, 4, &[
             r1,  r1, 0.0, 0.0,
            -r1,  r1, 0.0, 0.0,
             r1, -r1, 0.0, 0.0,
            -r1, -r1, 0.0, 0.0,
             r4, 0.0,  r2, 0.0,
            -r4, 0.0, -r2, 0.0,
             r5, 0.0,  r3,  r3,
            -r5, 0.0, -r3, -r3,
        ]);
        m
    }

    /// A 6-tendon routing of the same four joints ("4 joints actuated by 6 or 8 tendons"),
    /// e.g. for the thumb. **Assumption**: the paper does not print the thumb's matrix; this is
    /// an illustrative 6×4 routing with rank 4 and the uniform vector 1 in the null space of Rᵀ,
    /// built from the same radii (tendons 1–4 span the MCP like (3) and also reach PIP/DIP).
    pub fn matrix6(&self) -> DMatrix<f64> {
        let Self { r1_m: r1, r2_m: r2, r3_m: r3, r4_m: r4, .. } = *self;
        #[rustfmt::skip]
        let m = DMatrix::from_row_slice(6, 4, &[
             r1,  r1,  r2,  r3,
            -r1,  r1,  r2, 0.0,
             r1, -r1, 0.0, 0.0,
            -r1, -r1, -r2, -r3,
             r4, 0.0, -r2,  r3,
            -r4, 0.0, 0.0, -r3,
        ]);
        m
    }
}

/// A validated routing matrix with its derived quantities, computed once at construction.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Routing {
    r: DMatrix<f64>,
    rt: DMatrix<f64>,
    rtr: DMatrix<f64>,
    rtr_inv: DMatrix<f64>,
    pinv: DMatrix<f64>,
    pinv_t: DMatrix<f64>,
    projector: DMatrix<f64>,
    basis: DMatrix<f64>,
    positive: DVector<f64>,
}

impl Routing {
    /// Validates R and precomputes R⁺ (37), I − RR⁺ (12), an orthonormal R₁ (13) and the most
    /// uniform strictly positive null-space vector (10)–(11).
    ///
    /// Errors: [`CoreError::TooFewTendons`] if m ≤ n, [`CoreError::RankDeficient`] if
    /// rank R < n, [`CoreError::NoPositiveNullVector`] if no f > 0 has Rᵀf = 0,
    /// [`CoreError::NonFinite`] for NaN/inf entries.
    pub fn new(r: DMatrix<f64>) -> Result<Self> {
        let (m, n) = r.shape();
        if m <= n || n == 0 {
            return Err(CoreError::TooFewTendons { tendons: m, joints: n });
        }
        check_input("routing", m * n, r.as_slice())?;
        let rank = linalg::rank(&r);
        if rank < n {
            return Err(CoreError::RankDeficient { rank, joints: n });
        }
        let rt = r.transpose();
        let rtr = &rt * &r;
        let rtr_inv = rtr.clone().try_inverse().ok_or(CoreError::RankDeficient { rank, joints: n })?;
        let pinv = &rtr_inv * &rt;
        let pinv_t = pinv.transpose();
        let projector = DMatrix::identity(m, m) - &r * &pinv;
        let basis = null_basis(&r);
        let positive = most_uniform_positive(&basis)?;
        Ok(Self { r, rt, rtr, rtr_inv, pinv, pinv_t, projector, basis, positive })
    }

    /// The David index finger, eq. (3).
    pub fn david_index(radii: &DavidRadii) -> Result<Self> {
        Self::new(radii.matrix8())
    }

    /// The 6-tendon variant (see [`DavidRadii::matrix6`]).
    pub fn six_tendon(radii: &DavidRadii) -> Result<Self> {
        Self::new(radii.matrix6())
    }

    /// Number of tendons m.
    pub fn tendons(&self) -> usize {
        self.r.nrows()
    }

    /// Number of joints n.
    pub fn joints(&self) -> usize {
        self.r.ncols()
    }

    /// R [m].
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.r
    }

    /// Rᵀ [m].
    pub fn transpose(&self) -> &DMatrix<f64> {
        &self.rt
    }

    /// RᵀR [m²].
    pub fn rtr(&self) -> &DMatrix<f64> {
        &self.rtr
    }

    /// (RᵀR)⁻¹ [1/m²]; its columns are the free-space couplings of (16).
    pub fn rtr_inv(&self) -> &DMatrix<f64> {
        &self.rtr_inv
    }

    /// Left pseudo-inverse R⁺ = (RᵀR)⁻¹Rᵀ, eq. (37) [1/m].
    pub fn pinv(&self) -> &DMatrix<f64> {
        &self.pinv
    }

    /// R⁺ᵀ, used by (9) [1/m].
    pub fn pinv_t(&self) -> &DMatrix<f64> {
        &self.pinv_t
    }

    /// Null-space projector I_m − RR⁺, eq. (12).
    pub fn projector(&self) -> &DMatrix<f64> {
        &self.projector
    }

    /// Orthonormal null-space basis R₁ ∈ ℝ^{m×(m−n)} with R₁ᵀR₁ = I and RᵀR₁ = 0, as in (13).
    pub fn null_basis(&self) -> &DMatrix<f64> {
        &self.basis
    }

    /// The most uniform strictly positive null-space vector p (Rᵀp = 0, min pᵢ = 1),
    /// the direction of pretension f_t0 = f₀·p (10)–(11) and of the null-space shift.
    pub fn positive_null_vector(&self) -> &DVector<f64> {
        &self.positive
    }

    /// Joint-side tendon positions x_t = Rq, eq. (1) [m].
    pub fn tendon_positions(&self, q: &DVector<f64>) -> Result<DVector<f64>> {
        check_input("q", self.joints(), q.as_slice())?;
        Ok(&self.r * q)
    }

    /// Joint torques τ = Rᵀf_t, eq. (2) [N·m].
    pub fn joint_torques(&self, f_t: &DVector<f64>) -> Result<DVector<f64>> {
        check_input("tendon_forces", self.tendons(), f_t.as_slice())?;
        Ok(&self.rt * f_t)
    }

    /// Tendon forces of eq. (13): [R R₁]⁻ᵀ [τ_d; f_t1] = R⁺ᵀτ_d + R₁f_t1 [N].
    pub fn tendon_space(&self, tau_d: &DVector<f64>, f_t1: &DVector<f64>) -> Result<DVector<f64>> {
        check_input("tau_d", self.joints(), tau_d.as_slice())?;
        check_input("f_t1", self.tendons() - self.joints(), f_t1.as_slice())?;
        Ok(&self.pinv_t * tau_d + &self.basis * f_t1)
    }
}

/// Orthonormal basis of the null space of Rᵀ: the last m − n columns of the (full) Householder
/// QR factor of [R I_m], whose first n columns span range(R). Backward stable, so RᵀR₁ is at
/// rounding level even for badly scaled radii.
fn null_basis(r: &DMatrix<f64>) -> DMatrix<f64> {
    let (m, n) = r.shape();
    let mut aug = DMatrix::zeros(m, n + m);
    aug.view_mut((0, 0), (m, n)).copy_from(r);
    aug.view_mut((0, n), (m, m)).fill_with_identity();
    let q = aug.qr().q();
    q.columns(n, m - n).into_owned()
}

/// max t s.t. t ≤ (R₁y)ᵢ ≤ 1: the null-space vector with the largest min/max ratio.
/// Normalised to min pᵢ = 1. Standard form over [y⁺, y⁻, t, s_lo, s_hi] ≥ 0.
fn most_uniform_positive(basis: &DMatrix<f64>) -> Result<DVector<f64>> {
    let (m, k) = basis.shape();
    let nv = 2 * k + 1 + 2 * m;
    let mut a = DMatrix::zeros(2 * m, nv);
    let mut b = vec![0.0; 2 * m];
    for i in 0..m {
        for j in 0..k {
            a[(i, j)] = basis[(i, j)];
            a[(i, k + j)] = -basis[(i, j)];
            a[(m + i, j)] = basis[(i, j)];
            a[(m + i, k + j)] = -basis[(i, j)];
        }
        a[(i, 2 * k)] = -1.0; // (R₁y)ᵢ − t − s_lo = 0
        a[(i, 2 * k + 1 + i)] = -1.0;
        a[(m + i, 2 * k + 1 + m + i)] = 1.0; // (R₁y)ᵢ + s_hi = 1
        b[m + i] = 1.0;
    }
    let mut c = vec![0.0; nv];
    c[2 * k] = -1.0;
    let best = match lp::minimize(&a, &b, &c) {
        LpOutcome::Optimal { x, .. } => x,
        _ => return Err(CoreError::NoPositiveNullVector { best_margin: 0.0 }),
    };
    let t = best[2 * k];
    if t < 1e-6 {
        return Err(CoreError::NoPositiveNullVector { best_margin: t });
    }
    let y = DVector::from_iterator(k, (0..k).map(|j| best[j] - best[k + j]));
    let p = basis * y;
    let min = p.min();
    Ok(p / min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn david_uses_uniform_pretension() {
        let r = Routing::david_index(&DavidRadii::default()).unwrap();
        let p = r.positive_null_vector();
        assert!(p.iter().all(|v| (v - 1.0).abs() < 1e-9), "{p}");
        assert!((r.transpose() * p).norm() < 1e-12);
    }

    #[test]
    fn six_tendon_variant_is_controllable() {
        let r = Routing::six_tendon(&DavidRadii::default()).unwrap();
        assert_eq!((r.tendons(), r.joints()), (6, 4));
        assert!(r.positive_null_vector().min() >= 1.0 - 1e-12);
        assert!((r.transpose() * r.positive_null_vector()).norm() < 1e-12);
    }
}
