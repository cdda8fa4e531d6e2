//! The paper's research tasks (`FingerJoint-v0`, `FingerCartesian-v0`): command joint targets
//! q_d, τ_d (Sect. III) or Cartesian targets x_d, f_d (Sect. IV) under any law, with a
//! convenience reward. Like [`crate::PinchSpec`] the spec is built without a world: it holds the
//! action (its targets, bounds and scale), the observation layout and the reward, and steps a
//! plain [`tendon_sim::Sim`] that its caller owns.

use std::str::FromStr;

use tendon_core::check::check_in;
use tendon_core::{CoreError, Targets, JOINTS};
use tendon_sim::{Readouts, Sim, SimParams, StepOutput};

use crate::config::PinchConfig;
use crate::layout::{Field, Layout, ObsSink};
use crate::spec::OBSERVATION;
use crate::task::check_finite_action;

/// Which targets an action commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResearchKind {
    /// q_d (4, rad) then τ_d (4, N·m).
    Joint,
    /// x_d (3, m) then f_d (3, N), palm frame.
    Cartesian,
}

impl FromStr for ResearchKind {
    type Err = CoreError;
    fn from_str(s: &str) -> Result<Self, CoreError> {
        match s {
            "joint" => Ok(Self::Joint),
            "cartesian" => Ok(Self::Cartesian),
            _ => Err(CoreError::UnknownName { kind: "law family", name: s.into(), expected: &["joint", "cartesian"] }),
        }
    }
}

/// How an action maps onto its SI targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActionScale {
    /// `[−1, 1]` per entry, affine onto the bounds (clipped).
    Normalized,
    /// The SI targets themselves.
    Si,
}

impl FromStr for ActionScale {
    type Err = CoreError;
    fn from_str(s: &str) -> Result<Self, CoreError> {
        match s {
            "normalized" => Ok(Self::Normalized),
            "si" => Ok(Self::Si),
            _ => Err(CoreError::UnknownName { kind: "action_scale", name: s.into(), expected: &["normalized", "si"] }),
        }
    }
}

/// Joint torques Rᵀf_t, the one observation field the pinch task does not have.
const JOINT_TORQUES: Field =
    Field { name: "joint_torques", low: -50.0, high: 50.0, unit: "N·m", doc: "joint torques Rᵀf_t (eq. 2)" };

/// The observation, in order (the pinch task's fields where they are the same quantity).
const FIELDS: [&str; 7] = ["q", "qdot", "tendon_forces", "joint_torques", "tip_position", "tip_velocity", "tip_force"];

fn field(name: &str) -> Field {
    OBSERVATION.iter().map(|(_, f)| *f).find(|f| f.name == name).unwrap_or(JOINT_TORQUES)
}

/// The values of observation field `name` in `r`.
fn values<'a>(r: &'a Readouts, name: &str) -> &'a [f64] {
    match name {
        "q" => &r.q,
        "qdot" => &r.qdot,
        "tendon_forces" => &r.tendon_forces,
        "joint_torques" => &r.joint_torques,
        "tip_position" => &r.tip_position,
        "tip_velocity" => &r.tip_velocity,
        _ => &r.tip_force,
    }
}

/// A research task's spec.
#[derive(Debug, Clone, PartialEq)]
pub struct ResearchSpec {
    kind: ResearchKind,
    scale: ActionScale,
    /// SI bounds of the targets the action commands [rad, N·m] or [m, N].
    low: Vec<f64>,
    high: Vec<f64>,
    layout: Layout,
}

/// What a research step gives.
pub struct ResearchStep {
    /// −‖q − q_d‖ [rad] (joint) or −‖x − x_d‖ [m] (Cartesian), after the step.
    pub reward: f64,
    /// The sim's step output (summary and, if recording, the tick trace).
    pub output: StepOutput,
}

impl ResearchSpec {
    /// The spec of `kind` on a finger with `params`; joint torques span ±`tau_range_nm`.
    /// Cartesian bounds are the pinch task's workspace and force boxes.
    pub fn new(
        kind: ResearchKind,
        scale: ActionScale,
        tau_range_nm: f64,
        params: &SimParams,
    ) -> Result<Self, CoreError> {
        let (low, high) = match kind {
            ResearchKind::Joint => {
                check_in("tau_range_nm", tau_range_nm, [1e-6, 10.0])?;
                let limits = params.core.geometry.joint_limits_rad;
                let lo = limits.iter().map(|l| l[0]).chain([-tau_range_nm; JOINTS]);
                let hi = limits.iter().map(|l| l[1]).chain([tau_range_nm; JOINTS]);
                (lo.collect(), hi.collect())
            }
            ResearchKind::Cartesian => {
                let c = PinchConfig::default();
                let x = |s: f64| (0..3).map(move |k| c.workspace_center_m[k] + s * c.workspace_half_m[k]);
                (x(-1.0).chain(c.force_low_n).collect(), x(1.0).chain(c.force_high_n).collect())
            }
        };
        let mut layout = Layout::default();
        let tendons = params.core.routing()?.tendons();
        for name in FIELDS {
            let len = match name {
                "tendon_forces" => tendons,
                "tip_position" | "tip_velocity" | "tip_force" => 3,
                _ => JOINTS,
            };
            layout.push(field(name), len);
        }
        Ok(Self { kind, scale, low, high, layout })
    }

    /// The law family the targets belong to.
    pub fn kind(&self) -> ResearchKind {
        self.kind
    }

    /// The observation layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Length of an action (8 joint, 6 Cartesian).
    pub fn action_len(&self) -> usize {
        self.low.len()
    }

    /// The action space's bounds: ±1 (normalized) or the SI bounds.
    pub fn action_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        match self.scale {
            ActionScale::Normalized => (vec![-1.0; self.action_len()], vec![1.0; self.action_len()]),
            ActionScale::Si => (self.low.clone(), self.high.clone()),
        }
    }

    /// The SI targets of a checked action (normalized: clipped into [−1, 1], then affine).
    fn si(&self, action: &[f64]) -> Vec<f64> {
        match self.scale {
            ActionScale::Si => action.to_vec(),
            ActionScale::Normalized => (0..action.len())
                .map(|k| self.low[k] + (action[k].clamp(-1.0, 1.0) + 1.0) * 0.5 * (self.high[k] - self.low[k]))
                .collect(),
        }
    }

    /// The sim's flat targets of an action (joint: q_d, q̇_d = 0, τ_d; Cartesian: x_d, ẋ_d = 0,
    /// f_d), after checking its length and that every entry is finite.
    pub fn targets_of(&self, action: &[f64]) -> Result<Vec<f64>, CoreError> {
        check_finite_action(self.action_len(), action)?;
        let s = self.si(action);
        let half = s.len() / 2;
        Ok(s[..half].iter().copied().chain(vec![0.0; half]).chain(s[half..].iter().copied()).collect())
    }

    /// Steps `sim` one policy step with `action`; the reward is read after the step.
    pub fn step(&self, sim: &mut Sim, action: &[f64]) -> Result<ResearchStep, CoreError> {
        let targets = self.targets_of(action)?;
        let law = sim.law();
        let output = sim.step(&Targets::from_flat(law, &targets)?)?;
        let half = targets.len() / 3;
        let r = sim.readouts();
        let now: &[f64] = match self.kind {
            ResearchKind::Joint => &r.q,
            ResearchKind::Cartesian => &r.tip_position,
        };
        // Summed with fused multiply-adds, as numpy's `linalg.norm` (OpenBLAS ddot) did when these
        // envs computed the reward in Python: rewards stay bit-identical.
        let err2 = now.iter().zip(&targets[..half]).fold(0.0_f64, |acc, (a, b)| (a - b).mul_add(a - b, acc));
        Ok(ResearchStep { reward: -err2.sqrt(), output })
    }

    /// Writes the observation of `r`.
    pub fn observe(&self, r: &Readouts, sink: &mut dyn ObsSink) {
        for f in self.layout.fields() {
            sink.field(&f.field, values(r, f.field.name));
        }
    }
}
