//! The pinch rules: after each step, the reward terms, success and termination, from the
//! readouts and a small per-episode state — a pure function, tested by hand below. Every
//! per-step quantity a report counts (in band, held, time since the withdrawal, ticks) is an
//! entry of the step's [`PinchInfo`], so that nothing downstream re-derives a rule.

use serde::{Deserialize, Serialize};
use tendon_sim::{Readouts, StepOutput};

use crate::config::PinchConfig;
use crate::episode::PinchEpisode;
use crate::layout::{InfoRecord, InfoValue, InfoVisitor};
use crate::sensors::{ActionLine, Sensors};
use crate::spec::{PinchSpec, MAX_ACTION_LEN, REWARD_TERMS};

/// The per-step info of the pinch task.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PinchInfo {
    /// Reward terms in [`REWARD_TERMS`] order; they sum to the reward.
    pub reward_terms: [f64; 7],
    /// Held within the force band for the whole success window.
    pub is_success: bool,
    /// Grip normal force f_n = −f_z [N].
    pub grip_force_n: f64,
    /// Target grip force [N].
    pub target_force_n: f64,
    /// Object displacement since the support withdrew [m] (0 before).
    pub slip_m: f64,
    /// The fingertip touches something.
    pub in_contact: bool,
    /// The object fell (the episode terminates).
    pub object_fell: bool,
    /// Ticks of the step with tension management saturated.
    pub tension_saturated_ticks: i64,
    /// Ticks with the tendon-range flag.
    pub tendon_range_ticks: i64,
    /// Ticks with motor-torque scaling.
    pub torque_scaled_ticks: i64,
    /// Largest tendon force of the step [N].
    pub peak_tendon_force_n: f64,
    /// Magnitude of the impulse applied to the object at the start of the step [N·s].
    pub impulse_ns: f64,
    /// Magnitude of the sustained pull on the object during the step [N].
    pub pull_force_n: f64,
    /// The support is withdrawn and the object held: not fallen, slip below the limit.
    pub held: bool,
    /// In the band that success counts: held, in contact, the grip within the tolerance.
    pub in_band: bool,
    /// Time since the support withdrew, at the end of the step (negative before) [s].
    pub time_since_withdraw_s: f64,
    /// Control ticks the step ran (0 if the simulation diverged).
    pub ticks: i64,
}

impl InfoRecord for PinchInfo {
    fn visit(&self, v: &mut dyn InfoVisitor) {
        for (term, value) in REWARD_TERMS.iter().zip(self.reward_terms) {
            v.entry(term.info, InfoValue::F64(value));
        }
        v.entry("is_success", InfoValue::Bool(self.is_success));
        v.entry("grip_force_n", InfoValue::F64(self.grip_force_n));
        v.entry("target_force_n", InfoValue::F64(self.target_force_n));
        v.entry("slip_m", InfoValue::F64(self.slip_m));
        v.entry("in_contact", InfoValue::Bool(self.in_contact));
        v.entry("object_fell", InfoValue::Bool(self.object_fell));
        v.entry("tension_saturated_ticks", InfoValue::Int(self.tension_saturated_ticks));
        v.entry("tendon_range_ticks", InfoValue::Int(self.tendon_range_ticks));
        v.entry("torque_scaled_ticks", InfoValue::Int(self.torque_scaled_ticks));
        v.entry("peak_tendon_force_n", InfoValue::F64(self.peak_tendon_force_n));
        v.entry("impulse_ns", InfoValue::F64(self.impulse_ns));
        v.entry("pull_force_n", InfoValue::F64(self.pull_force_n));
        v.entry("held", InfoValue::Bool(self.held));
        v.entry("in_band", InfoValue::Bool(self.in_band));
        v.entry("time_since_withdraw_s", InfoValue::F64(self.time_since_withdraw_s));
        v.entry("ticks", InfoValue::Int(self.ticks));
    }
}

/// Per-episode state of the rules and of the conditions.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct State {
    /// Policy steps since reset.
    pub steps: u64,
    /// The last action the agent sent (it may act later: action latency), zero beyond the
    /// task's action length.
    pub prev_action: [f64; MAX_ACTION_LEN],
    /// The actions in flight.
    pub actions: ActionLine,
    /// Noisy, delayed sensors (None: ideal ones, the observation shows the readouts).
    pub sensors: Option<Sensors>,
    /// The sustained force on the object now [N].
    pub pull_n: [f64; 3],
    /// Where the object started [m].
    pub start_object: [f64; 3],
    /// Where the object was when the support withdrew [m].
    pub pinched_at: Option<[f64; 3]>,
    /// Consecutive steps held within the force band.
    pub streak: u64,
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    let (x, y, z) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    (x * x + y * y + z * z).sqrt()
}

/// The rules after a step (`s.steps` already counts it): reward, termination and info.
pub fn rules(
    spec: &PinchSpec,
    episode: &PinchEpisode,
    s: &mut State,
    r: &Readouts,
    out: &StepOutput,
) -> (f64, bool, PinchInfo) {
    let c: &PinchConfig = spec.config();
    let obj = r.object_position;
    if s.pinched_at.is_none() && !r.support_enabled {
        s.pinched_at = Some(obj);
    }
    let f_n = -r.tip_force[2];
    let f_star = episode.target_after(s.steps, spec.dt_s());
    // Grasp point: the centre of the object's top face lifted by the pad radius.
    let grasp = [obj[0], obj[1], obj[2] + (episode.scene.object.size_m + spec.tip_radius_m())];
    let d_start = dist(obj, s.start_object);
    let d_tip = dist(r.tip_position, grasp);
    let fell = obj[2] < spec.pad_top_m()[2] - c.fall_below_pad_m || d_start > c.fall_distance_m;
    let slip = s.pinched_at.map_or(0.0, |p| dist(obj, p));
    let held = s.pinched_at.is_some() && !fell && slip < c.slip_limit_m;
    let err = (f_n - f_star).abs() / f_star;
    let in_band = held && r.in_contact && err <= c.force_tolerance;
    s.streak = if in_band { s.streak + 1 } else { 0 };
    let ticks = out.ticks.max(1) as f64;
    let w = c.weights();
    let terms = [
        -w[0] * (d_tip / c.approach_scale_m).min(1.0),
        if r.in_contact { w[1] * (1.0 - err.min(1.0)) } else { 0.0 },
        // Proportional to the margin left to the slip limit: holding still pays most.
        if held { w[2] * (1.0 - slip / c.slip_limit_m) } else { 0.0 },
        -w[3] * 0.5 * (out.tendon_range_ticks as f64 + out.torque_scaled_ticks as f64) / ticks,
        -w[4] * (f_n - 2.0 * f_star).max(0.0) / f_star,
        if fell { -w[5] } else { 0.0 },
        if in_band { w[6] } else { 0.0 },
    ];
    let reward = terms[0] + terms[1] + terms[2] + terms[3] + terms[4] + terms[5] + terms[6];
    let info = PinchInfo {
        reward_terms: terms,
        is_success: s.pinched_at.is_some() && s.streak >= spec.hold_window(),
        grip_force_n: f_n,
        target_force_n: f_star,
        slip_m: slip,
        in_contact: r.in_contact,
        object_fell: fell,
        tension_saturated_ticks: out.tension_saturated_ticks as i64,
        tendon_range_ticks: out.tendon_range_ticks as i64,
        torque_scaled_ticks: out.torque_scaled_ticks as i64,
        peak_tendon_force_n: out.peak_tendon_force_n,
        impulse_ns: 0.0,
        pull_force_n: 0.0,
        held,
        in_band,
        time_since_withdraw_s: (s.steps as f64 - spec.withdraw_step() as f64) * spec.dt_s(),
        ticks: out.ticks as i64,
    };
    (reward, fell, info)
}

#[cfg(test)]
mod tests {
    use tendon_core::Law;
    use tendon_sim::{EpisodeScene, PlantKind, Sim, SimParams};

    use super::*;
    use crate::episode::EpisodeConditions;

    fn readouts() -> Readouts {
        let mut r =
            Sim::new(SimParams::default(), Law::Cartesian(tendon_core::CartesianLaw::Generic), PlantKind::Rapier)
                .unwrap()
                .readouts();
        r.object_position = [0.047, 0.0, -0.100];
        r.support_enabled = false;
        r.in_contact = true;
        r
    }

    fn step_output(ticks: usize, range: usize, scaled: usize) -> StepOutput {
        StepOutput {
            ticks,
            tension_saturated_ticks: 0,
            tendon_range_ticks: range,
            torque_scaled_ticks: scaled,
            peak_tendon_force_n: 42.0,
            trace: None,
        }
    }

    /// The default spec with a success window of `window` steps (the pad top at −0.112 m and
    /// a 9 mm fingertip pad, as the default scene).
    fn spec(window: u64, w_in_band: f64) -> PinchSpec {
        let c = PinchConfig { success_window_s: window as f64 * 0.02, w_in_band, ..PinchConfig::default() };
        let s = PinchSpec::new(c, &SimParams::default()).unwrap();
        assert_eq!((s.pad_top_m()[2], s.tip_radius_m(), s.dt_s(), s.hold_window()), (-0.112, 0.009, 0.02, window));
        s
    }

    fn episode(target_n: f64) -> PinchEpisode {
        let mut scene = EpisodeScene::nominal(&SimParams::default());
        scene.object.size_m = 0.012;
        PinchEpisode { scene, target_force_n: target_n, conditions: EpisodeConditions::default() }
    }

    #[test]
    fn a_hand_computed_step_of_the_rules() {
        let (spec2, episode) = (spec(2, 0.0), episode(4.0));
        // Pinched 1 mm higher than the object is now; the fingertip 1 cm from the grasp point
        // (object top + pad radius = −0.079), pressing 5 N (25 % above the 4 N target).
        let mut s = State {
            steps: 60,
            start_object: [0.047, 0.0, -0.099],
            pinched_at: Some([0.047, 0.0, -0.099]),
            ..State::default()
        };
        let mut r = readouts();
        r.tip_position = [0.047, 0.01, -0.079];
        r.tip_force = [0.3, 0.0, -5.0];
        let (reward, fell, info) = rules(&spec2, &episode, &mut s, &r, &step_output(20, 4, 2));
        let expected =
            [-0.5 * 0.5, 1.0 * (1.0 - 0.25), 1.0 * (1.0 - 0.001 / 0.005), -0.5 * 0.5 * 6.0 / 20.0, 0.0, 0.0, 0.0];
        for (k, (got, want)) in info.reward_terms.iter().zip(expected).enumerate() {
            assert!((got - want).abs() < 1e-12, "term {} = {got}, expected {want}", REWARD_TERMS[k].name);
        }
        assert!((reward - expected.iter().sum::<f64>()).abs() < 1e-12);
        assert!(!fell && !info.object_fell && !info.is_success);
        assert_eq!(
            (info.grip_force_n, info.target_force_n, info.tendon_range_ticks, info.peak_tendon_force_n),
            (5.0, 4.0, 4, 42.0)
        );
        assert!((info.slip_m - 0.001).abs() < 1e-12);
        assert!(info.held && !info.in_band, "25 % off the target is outside the ±20 % band");
        assert_eq!((s.streak, info.ticks), (0, 20));
        assert!((info.time_since_withdraw_s - (60.0 - 50.0) * 0.02).abs() < 1e-12, "the support withdraws at step 50");
        // Within the band for hold_window steps: success; the excess-force term stays 0 below 2f*.
        r.tip_force = [0.0, 0.0, -4.5];
        rules(&spec2, &episode, &mut s, &r, &step_output(20, 0, 0));
        let (_, _, info) = rules(&spec2, &episode, &mut s, &r, &step_output(20, 0, 0));
        assert!(info.is_success && info.in_band && s.streak == 2);
        assert_eq!(info.reward_terms[6], 0.0, "the in-band bonus is off by default");
        // With an in-band bonus of 2: paid in the band (4.5 N), not outside it (5 N).
        let bonus = spec(2, 2.0);
        let (reward, _, info) = rules(&bonus, &episode, &mut s, &r, &step_output(20, 0, 0));
        assert_eq!(info.reward_terms[6], 2.0);
        assert!((reward - info.reward_terms.iter().sum::<f64>()).abs() < 1e-12);
        r.tip_force = [0.0, 0.0, -5.0];
        let (_, _, info) = rules(&bonus, &episode, &mut s, &r, &step_output(20, 0, 0));
        assert_eq!((info.reward_terms[6], s.streak, info.in_band), (0.0, 0, false));
        // Pressing 10 N: excess force −0.5·(10 − 8)/4.
        r.tip_force = [0.0, 0.0, -10.0];
        let (_, _, info) = rules(&spec2, &episode, &mut s, &r, &step_output(20, 0, 0));
        assert!((info.reward_terms[4] + 0.5 * 2.0 / 4.0).abs() < 1e-12 && !info.is_success);
    }

    #[test]
    fn a_fallen_object_terminates_with_the_drop_penalty() {
        let (spec50, episode) = (spec(50, 0.0), episode(3.0));
        let mut s =
            State { start_object: [0.047, 0.0, -0.100], pinched_at: Some([0.047, 0.0, -0.100]), ..State::default() };
        let mut r = readouts();
        r.object_position = [0.047, -0.031, -0.100]; // 3.1 cm down along gravity
        r.in_contact = false;
        let (reward, fell, info) = rules(&spec50, &episode, &mut s, &r, &step_output(20, 0, 0));
        assert!(fell && info.object_fell && !info.held && !info.in_band);
        assert_eq!(info.reward_terms[5], -10.0);
        assert_eq!(info.reward_terms[2], 0.0, "a fallen object is not held");
        assert!(reward <= -10.0);
    }

    #[test]
    fn before_the_withdrawal_nothing_is_held() {
        let (spec2, episode) = (spec(2, 0.0), episode(4.0));
        let mut s = State { steps: 10, start_object: [0.047, 0.0, -0.100], ..State::default() };
        let mut r = readouts();
        r.support_enabled = true;
        r.tip_force = [0.0, 0.0, -4.0];
        let (_, _, info) = rules(&spec2, &episode, &mut s, &r, &step_output(20, 0, 0));
        assert!(!info.held && !info.in_band && info.in_contact && info.slip_m == 0.0);
        assert!((info.time_since_withdraw_s + 40.0 * 0.02).abs() < 1e-12);
    }
}
