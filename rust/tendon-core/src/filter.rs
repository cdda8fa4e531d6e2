//! First-order low-pass filter ("In the implementation additional filtering is required",
//! footnote 2; the paper filters τ_dq and f_dx with a time constant of 20 ms).

use nalgebra::DVector;

/// y' = (u − y)/T, discretised exactly for a zero-order-held input:
/// y ← y + (1 − e^{−dt/T})(u − y). Stable for any dt; T = 0 passes the input through.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LowPass {
    time_constant_s: f64,
    state: DVector<f64>,
    primed: bool,
}

impl LowPass {
    /// A filter of `dim` channels with time constant `time_constant_s` [s], state zero.
    pub fn new(dim: usize, time_constant_s: f64) -> Self {
        Self { time_constant_s, state: DVector::zeros(dim), primed: false }
    }

    /// Feeds `input` held over `dt_s` [s] and returns the filtered value.
    pub fn update(&mut self, input: &DVector<f64>, dt_s: f64) -> &DVector<f64> {
        let a = if self.time_constant_s > 0.0 { 1.0 - (-dt_s / self.time_constant_s).exp() } else { 1.0 };
        self.state += (input - &self.state) * a;
        self.primed = true;
        &self.state
    }

    /// The current output.
    pub fn value(&self) -> &DVector<f64> {
        &self.state
    }

    /// Resets the state to zero.
    pub fn reset(&mut self) {
        self.state.fill(0.0);
        self.primed = false;
    }

    /// Whether `update` has been called since the last reset.
    pub fn is_primed(&self) -> bool {
        self.primed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_response_reaches_63_percent_after_one_time_constant() {
        let mut f = LowPass::new(1, 0.02);
        let u = DVector::from_element(1, 1.0);
        for _ in 0..20 {
            f.update(&u, 0.001);
        }
        assert!((f.value()[0] - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
    }
}
