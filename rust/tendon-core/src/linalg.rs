//! The two pseudo-inverses of the paper's appendix, on nalgebra matrices.

use nalgebra::{DMatrix, Matrix3, Matrix3xX, MatrixXx3};

/// Left pseudo-inverse R⁺ = (RᵀR)⁻¹Rᵀ of a tall matrix with full column rank, eq. (37).
///
/// Returns `None` when RᵀR is singular.
pub fn left_pinv(r: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let rt = r.transpose();
    let rtr = &rt * r;
    rtr.try_inverse().map(|inv| inv * rt)
}

/// Right pseudo-inverse J⁺ = Jᵀ(JJᵀ)⁻¹ of a wide matrix with full row rank, eq. (46).
///
/// Returns `None` when JJᵀ is singular.
pub fn right_pinv(j: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let jt = j.transpose();
    let jjt = j * &jt;
    jjt.try_inverse().map(|inv| jt * inv)
}

/// Eq. (46) for a 3×n endpoint Jacobian, made singularity-robust.
///
/// Far from singularities (smallest singular value σ_min ≥ `sigma0`) this is exactly
/// J⁺ = Jᵀ(JJᵀ)⁻¹. Below that, the classic damped least-squares inverse
/// Jᵀ(JJᵀ + λ²I)⁻¹ with λ² = σ0² − σ_min² keeps J⁺ bounded (|J⁺| ≤ 1/σ0-ish) instead of
/// blowing up when the finger is stretched. `sigma0` is in metres (J maps rad → m);
/// `sigma0 = 0` gives the plain (46), which fails (`None`) only at an exact singularity.
pub fn endpoint_pinv(j: &Matrix3xX<f64>, sigma0: f64) -> Option<MatrixXx3<f64>> {
    let jt = j.transpose();
    let jjt: Matrix3<f64> = j * &jt;
    let mut m = jjt;
    let s0 = sigma0 * sigma0;
    if sigma0 > 0.0 && !smallest_eigenvalue_exceeds(&jjt, s0) {
        let lambda_min = jjt.symmetric_eigenvalues().min().max(0.0);
        if lambda_min < s0 {
            m += Matrix3::identity() * (s0 - lambda_min);
        }
    }
    m.try_inverse().map(|inv| jt * inv)
}

/// Whether the smallest eigenvalue of the symmetric positive semi-definite `m` is certainly
/// ≥ `bound`, without an eigen decomposition (one per control tick otherwise): λ₁ ≥ det / c₂,
/// where c₂ (the sum of the principal 2×2 minors) = λ₁λ₂ + λ₁λ₃ + λ₂λ₃ ≥ λ₂λ₃, and
/// det / c₂ ≥ λ₁ / 3. The margin (10⁻⁸ of the trace) lies far above the rounding of either this
/// or the eigen solver, so `endpoint_pinv` damps exactly when it did with the solver alone.
fn smallest_eigenvalue_exceeds(m: &Matrix3<f64>, bound: f64) -> bool {
    let c2 = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)] + m[(0, 0)] * m[(2, 2)] - m[(0, 2)] * m[(2, 0)]
        + m[(1, 1)] * m[(2, 2)]
        - m[(1, 2)] * m[(2, 1)];
    let det = m.determinant();
    c2 > 0.0 && det > 0.0 && det / c2 >= bound + 1e-8 * m.trace()
}

/// Numerical rank from the singular values (relative tolerance as in NumPy's `matrix_rank`).
pub fn rank(a: &DMatrix<f64>) -> usize {
    let sv = a.singular_values();
    let max = sv.iter().copied().fold(0.0_f64, f64::max);
    let tol = max * (a.nrows().max(a.ncols()) as f64) * f64::EPSILON;
    sv.iter().filter(|s| **s > tol).count()
}
