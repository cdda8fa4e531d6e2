//! Tension management: from τ_c to desired tendon forces inside [f_min, f_max] (9)–(11), and
//! the equal scaling of motor torques into [−τ_max, τ_max] (Sect. V).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{check_input, Result};
use crate::laws::named_enum;
use crate::lp::{self, LpOutcome};
use crate::routing::Routing;

named_enum!(
    /// How the null-space component of the tendon forces is chosen.
    TensionMode, "tension mode", {
        /// The paper's null-space shift: f = R⁺ᵀτ_c + λp along the positive null-space vector
        /// p, λ = the pretension unless that leaves [f_min, f_max], then the nearest feasible λ.
        Shift => "shift",
        /// Least total tension over the whole null space (a linear programme, as in the paper's
        /// reference [14]): min Σf s.t. Rᵀf = τ_c, f_min ≤ f ≤ f_max.
        Optimal => "optimal",
    }
);

/// Tendon-force range and pretension, Sect. V defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TensionParams {
    /// Lowest allowed tendon force [N]. Paper: 12.
    pub f_min_n: f64,
    /// Highest allowed tendon force [N]. Paper: 100.
    pub f_max_n: f64,
    /// Pretension f₀: f_t0 = f₀·p, so the least-loaded tendon carries f₀ at τ_c = 0 [N].
    /// Assumption: 25 N, inside the range with room for torque in both directions.
    pub pretension_n: f64,
    /// Null-space distribution.
    pub mode: TensionMode,
}

impl Default for TensionParams {
    fn default() -> Self {
        Self { f_min_n: 12.0, f_max_n: 100.0, pretension_n: 25.0, mode: TensionMode::Shift }
    }
}

/// Desired tendon forces and whether they had to be compromised.
#[derive(Debug, Clone, PartialEq)]
pub struct TensionResult {
    /// f_td [N], always inside [f_min, f_max].
    pub forces: DVector<f64>,
    /// True when no f with Rᵀf = τ_c was found inside the range (by the chosen mode): the
    /// forces are then the best compromise, clipped to the range, and Rᵀf ≠ τ_c.
    pub saturated: bool,
}

/// Tension distribution for one routing, with buffers computed once.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct TensionManager {
    params: TensionParams,
    pinv_t: DMatrix<f64>,
    rt: DMatrix<f64>,
    positive: DVector<f64>,
}

impl TensionManager {
    /// A manager for `routing` with (validated) `params`.
    pub fn new(routing: &Routing, params: TensionParams) -> Self {
        Self {
            params,
            pinv_t: routing.pinv_t().clone(),
            rt: routing.transpose().clone(),
            positive: routing.positive_null_vector().clone(),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &TensionParams {
        &self.params
    }

    /// The pretension vector f_t0 = f₀p (10)–(11) [N].
    pub fn pretension(&self) -> DVector<f64> {
        &self.positive * self.params.pretension_n
    }

    /// f_td for the command τ_c, eq. (9) with tension management.
    ///
    /// Errors on a τ_c of the wrong length or with NaN/inf entries.
    pub fn distribute(&self, tau_c: &DVector<f64>) -> Result<TensionResult> {
        check_input("tau_c", self.rt.nrows(), tau_c.as_slice())?;
        let base = &self.pinv_t * tau_c;
        Ok(self.distribute_checked(&base, tau_c))
    }

    /// f_td from a base vector g with Rᵀg = τ_c (for (24), which yields g directly).
    pub fn distribute_base(&self, base: &DVector<f64>, tau_c: &DVector<f64>) -> Result<TensionResult> {
        check_input("tau_c", self.rt.nrows(), tau_c.as_slice())?;
        check_input("base_forces", self.rt.ncols(), base.as_slice())?;
        Ok(self.distribute_checked(base, tau_c))
    }

    fn distribute_checked(&self, base: &DVector<f64>, tau_c: &DVector<f64>) -> TensionResult {
        match self.params.mode {
            TensionMode::Shift => self.shift(base),
            TensionMode::Optimal => self.optimal(tau_c).unwrap_or_else(|| self.shift(base)),
        }
    }

    /// The interval [λ_lo, λ_hi] of shifts λ with f_min ≤ g + λp ≤ f_max (empty if lo > hi).
    pub fn shift_interval(&self, base: &DVector<f64>) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for (g, p) in base.iter().zip(self.positive.iter()) {
            lo = lo.max((self.params.f_min_n - g) / p);
            hi = hi.min((self.params.f_max_n - g) / p);
        }
        (lo, hi)
    }

    fn shift(&self, base: &DVector<f64>) -> TensionResult {
        let (lo, hi) = self.shift_interval(base);
        let (lambda, saturated) = if lo <= hi {
            (self.params.pretension_n.clamp(lo, hi), false)
        } else {
            // Infeasible along p: the midpoint minimises the largest violation (in λ units).
            (0.5 * (lo + hi), true)
        };
        let mut forces = base + &self.positive * lambda;
        // When feasible this only removes rounding at an active bound.
        forces.apply(|f| *f = f.clamp(self.params.f_min_n, self.params.f_max_n));
        TensionResult { forces, saturated }
    }

    /// min 1ᵀf s.t. Rᵀf = τ_c, f_min ≤ f ≤ f_max, in standard form over s = f − f_min and the
    /// upper slacks w: [Rᵀ 0; I I][s; w] = [τ_c − Rᵀ1f_min; (f_max − f_min)1]. `None` if infeasible.
    fn optimal(&self, tau_c: &DVector<f64>) -> Option<TensionResult> {
        let (n, m) = self.rt.shape();
        let (lo, hi) = (self.params.f_min_n, self.params.f_max_n);
        let mut a = DMatrix::zeros(n + m, 2 * m);
        let mut b = vec![0.0; n + m];
        for i in 0..n {
            let mut row_sum = 0.0;
            for j in 0..m {
                a[(i, j)] = self.rt[(i, j)];
                row_sum += self.rt[(i, j)];
            }
            b[i] = tau_c[i] - row_sum * lo;
        }
        for j in 0..m {
            a[(n + j, j)] = 1.0;
            a[(n + j, m + j)] = 1.0;
            b[n + j] = hi - lo;
        }
        let mut c = vec![0.0; 2 * m];
        c[..m].fill(1.0);
        match lp::minimize(&a, &b, &c) {
            LpOutcome::Optimal { x, .. } => {
                let forces = DVector::from_iterator(m, x[..m].iter().map(|s| (s + lo).clamp(lo, hi)));
                Some(TensionResult { forces, saturated: false })
            }
            _ => None,
        }
    }
}

/// Scales all motor torques by one common factor so that max |τ_m,i| ≤ `tau_max` (keeping the
/// direction of τ_m, as the paper's software does). Returns true if scaling happened.
pub fn scale_motor_torques(tau_m: &mut DVector<f64>, tau_max: f64) -> bool {
    let peak = tau_m.amax();
    if peak > tau_max {
        *tau_m *= tau_max / peak;
        true
    } else {
        false
    }
}
