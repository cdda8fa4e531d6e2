//! A small dense two-phase simplex for the crate's two linear programs: the most uniform
//! strictly positive null-space vector (routing validation) and the least-tension distribution
//! of tendon forces (tension management, the paper's reference [14]).
//!
//! The problems have at most a few dozen rows and columns, so a dense tableau with Bland's
//! anti-cycling rule is fast (a few µs) and always terminates. The crate may depend on nalgebra
//! and serde only, hence this is written here rather than taken from an LP crate.

use nalgebra::DMatrix;

/// The result of [`minimize`].
#[derive(Debug, Clone, PartialEq)]
pub enum LpOutcome {
    /// An optimal vertex was found.
    Optimal {
        /// The minimiser x ≥ 0.
        x: Vec<f64>,
        /// cᵀx.
        objective: f64,
    },
    /// No x ≥ 0 satisfies Ax = b; `residual` is the least total (row-normalised) violation.
    Infeasible {
        /// Phase-one optimum: Σ|Ax − b| over rows after row scaling.
        residual: f64,
    },
    /// The objective is unbounded below on the feasible set.
    Unbounded,
}

const EPS: f64 = 1e-10;

struct Tableau {
    rows: usize,
    cols: usize, // variables incl. artificials; RHS is column `cols`
    t: Vec<f64>, // (rows + 1) × (cols + 1), last row = reduced costs
    basis: Vec<usize>,
}

impl Tableau {
    fn at(&self, i: usize, j: usize) -> f64 {
        self.t[i * (self.cols + 1) + j]
    }

    fn pivot(&mut self, pr: usize, pc: usize) {
        let w = self.cols + 1;
        let p = self.t[pr * w + pc];
        for j in 0..w {
            self.t[pr * w + j] /= p;
        }
        for i in 0..=self.rows {
            if i == pr {
                continue;
            }
            let f = self.t[i * w + pc];
            if f != 0.0 {
                for j in 0..w {
                    self.t[i * w + j] -= f * self.t[pr * w + j];
                }
            }
        }
        self.basis[pr] = pc;
    }

    /// Runs simplex iterations with entering columns restricted to `0..allowed`.
    /// Returns false if unbounded.
    fn run(&mut self, allowed: usize) -> bool {
        let max_iter = 50 * (self.rows + self.cols) + 100;
        for _ in 0..max_iter {
            // Bland: the lowest-index column with negative reduced cost enters.
            let Some(pc) = (0..allowed).find(|&j| self.at(self.rows, j) < -EPS) else {
                return true;
            };
            let mut best: Option<(usize, f64)> = None;
            for i in 0..self.rows {
                let a = self.at(i, pc);
                if a > EPS {
                    let ratio = self.at(i, self.cols) / a;
                    best = match best {
                        None => Some((i, ratio)),
                        Some((bi, br)) => {
                            if ratio < br - EPS || (ratio <= br + EPS && self.basis[i] < self.basis[bi]) {
                                Some((i, ratio))
                            } else {
                                Some((bi, br))
                            }
                        }
                    };
                }
            }
            match best {
                None => return false,
                Some((pr, _)) => self.pivot(pr, pc),
            }
        }
        // Bland's rule cannot cycle; reaching here means numerical stalling. The current
        // basis is still feasible, so stop with it.
        true
    }
}

/// Minimises cᵀx subject to Ax = b, x ≥ 0 (standard form), by the two-phase simplex method.
///
/// Each row is scaled by its largest coefficient first so that tolerances are relative.
pub fn minimize(a: &DMatrix<f64>, b: &[f64], c: &[f64]) -> LpOutcome {
    let (rows, n) = a.shape();
    debug_assert_eq!(b.len(), rows);
    debug_assert_eq!(c.len(), n);
    let cols = n + rows;
    let w = cols + 1;
    let mut t = vec![0.0; (rows + 1) * w];
    for i in 0..rows {
        let scale = (0..n).map(|j| a[(i, j)].abs()).fold(b[i].abs(), f64::max).max(f64::MIN_POSITIVE);
        let sign = if b[i] < 0.0 { -1.0 } else { 1.0 };
        for j in 0..n {
            t[i * w + j] = sign * a[(i, j)] / scale;
        }
        t[i * w + n + i] = 1.0;
        t[i * w + cols] = sign * b[i] / scale;
    }
    // Phase one: minimise the sum of artificials; reduced costs = −column sums.
    for j in 0..n {
        t[rows * w + j] = -(0..rows).map(|i| t[i * w + j]).sum::<f64>();
    }
    t[rows * w + cols] = -(0..rows).map(|i| t[i * w + cols]).sum::<f64>();
    let mut tab = Tableau { rows, cols, t, basis: (n..n + rows).collect() };
    tab.run(cols);
    let residual = -tab.at(rows, cols);
    if residual > 1e-8 {
        return LpOutcome::Infeasible { residual };
    }
    // Drive remaining artificials out of the basis where possible (redundant rows keep theirs,
    // at zero, and artificials never re-enter in phase two).
    for i in 0..rows {
        if tab.basis[i] >= n {
            if let Some(j) = (0..n).find(|&j| tab.at(i, j).abs() > 1e-9) {
                tab.pivot(i, j);
            }
        }
    }
    // Phase two: reduced costs of the true objective.
    for j in 0..w {
        let cj = if j < n { c[j] } else { 0.0 };
        let zj: f64 = (0..rows)
            .map(|i| {
                let bj = tab.basis[i];
                let cb = if bj < n { c[bj] } else { 0.0 };
                cb * tab.at(i, j)
            })
            .sum();
        tab.t[rows * w + j] = if j == cols { -zj } else { cj - zj };
    }
    if !tab.run(n) {
        return LpOutcome::Unbounded;
    }
    let mut x = vec![0.0; n];
    for i in 0..rows {
        if tab.basis[i] < n {
            x[tab.basis[i]] = tab.at(i, cols).max(0.0);
        }
    }
    let objective = x.iter().zip(c).map(|(xi, ci)| xi * ci).sum();
    LpOutcome::Optimal { x, objective }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_textbook_problem() {
        // min −x − y  s.t. x + 2y + s1 = 4, 3x + y + s2 = 6  → x = 1.6, y = 1.2.
        let a = DMatrix::from_row_slice(2, 4, &[1.0, 2.0, 1.0, 0.0, 3.0, 1.0, 0.0, 1.0]);
        let LpOutcome::Optimal { x, objective } = minimize(&a, &[4.0, 6.0], &[-1.0, -1.0, 0.0, 0.0]) else {
            unreachable!("feasible and bounded")
        };
        assert!((x[0] - 1.6).abs() < 1e-12 && (x[1] - 1.2).abs() < 1e-12);
        assert!((objective + 2.8).abs() < 1e-12);
    }

    #[test]
    fn detects_infeasibility_and_unboundedness() {
        // x + y = −1 with x, y ≥ 0 is infeasible.
        let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
        assert!(matches!(minimize(&a, &[-1.0], &[1.0, 1.0]), LpOutcome::Infeasible { .. }));
        // min −x s.t. x − y = 0 is unbounded.
        let a = DMatrix::from_row_slice(1, 2, &[1.0, -1.0]);
        assert_eq!(minimize(&a, &[0.0], &[-1.0, 0.0]), LpOutcome::Unbounded);
    }
}
