//! The multi-rate loop: one `step` = N control ticks (1 kHz) of sense → law → tension
//! management → inner loop → plant, with targets held over the policy step.

use std::str::FromStr;

use nalgebra::{DVector, Vector3};
use tendon_core::{Command, Controller, CoreError, Law, Measurement, PaperPlant, PaperPlantKind, Plant, Targets};

use crate::episode_scene::{EpisodeScene, PlantError};
use crate::params::SimParams;
use crate::rapier_plant::RapierPlant;

/// Which plant the loop drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum PlantKind {
    /// The rapier multibody finger with contacts.
    Rapier,
    /// The paper's free-space plant (34).
    PaperFree,
    /// The paper's clamped plant (35).
    PaperClamped,
}

impl PlantKind {
    /// Accepted names.
    pub const NAMES: &'static [&'static str] = &["rapier", "paper_free", "paper_clamped"];

    /// The name.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Rapier => "rapier",
            Self::PaperFree => "paper_free",
            Self::PaperClamped => "paper_clamped",
        }
    }
}

impl FromStr for PlantKind {
    type Err = CoreError;
    fn from_str(s: &str) -> Result<Self, CoreError> {
        match s {
            "rapier" => Ok(Self::Rapier),
            "paper_free" => Ok(Self::PaperFree),
            "paper_clamped" => Ok(Self::PaperClamped),
            _ => Err(CoreError::UnknownName { kind: "plant", name: s.into(), expected: Self::NAMES }),
        }
    }
}

/// One of the plants, behind the same loop.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub enum AnyPlant {
    /// rapier.
    Rapier(Box<RapierPlant>),
    /// A paper plant.
    Paper(Box<PaperPlant>),
}

impl Plant for AnyPlant {
    fn measure(&self) -> Measurement {
        match self {
            Self::Rapier(p) => p.measure(),
            Self::Paper(p) => p.measure(),
        }
    }
    fn measure_into(&self, out: &mut Measurement) {
        match self {
            Self::Rapier(p) => p.measure_into(out),
            Self::Paper(p) => p.measure_into(out),
        }
    }
    fn advance(&mut self, tau_m: &DVector<f64>, dt_s: f64, tick: u64) -> Result<(), CoreError> {
        match self {
            Self::Rapier(p) => p.advance(tau_m, dt_s, tick),
            Self::Paper(p) => p.advance(tau_m, dt_s, tick),
        }
    }
}

/// Every tick of one step, row-major (T rows).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TickTrace {
    /// Joint angles, T×4 [rad].
    pub q: Vec<f64>,
    /// Joint torques Rᵀf_t, T×4 [N·m].
    pub tau: Vec<f64>,
    /// Tendon forces, T×m [N].
    pub tendon_forces: Vec<f64>,
    /// Fingertip position, T×3 [m].
    pub tip_position: Vec<f64>,
    /// Fingertip contact force (exerted), T×3 [N].
    pub tip_force: Vec<f64>,
    /// Motor torques after scaling, T×m [N·m].
    pub motor_torques: Vec<f64>,
    /// Per tick: tension management saturated.
    pub tension_saturated: Vec<bool>,
    /// Per tick: the tendon-range flag — tension management saturated, or a measured tendon
    /// force outside [f_min, f_max] (the inner loop tracks f_td with a finite bandwidth, so
    /// measured forces can dip below f_min while f_td sits on it).
    pub tendon_range: Vec<bool>,
    /// Per tick: motor torques were scaled.
    pub torque_scaled: Vec<bool>,
    /// Body poses, T×9×7 ([`crate::bodies::BODIES`] order, [`crate::bodies::POSE_LEN`] values
    /// each; empty on the paper plants, which have no scene).
    pub body_poses: Vec<f64>,
}

/// Summary of one policy step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepOutput {
    /// Control ticks run.
    pub ticks: usize,
    /// Ticks on which tension management could not realise τ_c within [f_min, f_max].
    pub tension_saturated_ticks: usize,
    /// Ticks with the tendon-range flag (see [`TickTrace::tendon_range`]).
    pub tendon_range_ticks: usize,
    /// Ticks on which the motor torques were scaled into [−τ_max, τ_max].
    pub torque_scaled_ticks: usize,
    /// Largest tendon force over the step [N].
    pub peak_tendon_force_n: f64,
    /// Per-tick trace, when recording is on.
    pub trace: Option<TickTrace>,
}

impl StepOutput {
    /// A step with no tick counted yet (a step's start; a step that diverged counts none).
    pub const NO_TICKS: Self = Self {
        ticks: 0,
        tension_saturated_ticks: 0,
        tendon_range_ticks: 0,
        torque_scaled_ticks: 0,
        peak_tendon_force_n: 0.0,
        trace: None,
    };
}

/// Named readouts of the current state (palm frame, SI units).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Readouts {
    /// Simulated time since reset [s].
    pub time_s: f64,
    /// Joint angles q [rad].
    pub q: [f64; 4],
    /// Joint velocities q̇ [rad/s].
    pub qdot: [f64; 4],
    /// Motor angles θ [rad] (m entries; paper plants included).
    pub motor_angles: Vec<f64>,
    /// Motor velocities θ̇ [rad/s].
    pub motor_velocities: Vec<f64>,
    /// Tendon forces f_t [N].
    pub tendon_forces: Vec<f64>,
    /// Joint torques τ = Rᵀf_t [N·m] with the controller's (nominal) R: what the controller
    /// sees; with a plant model error the plant applies its own R_plantᵀf_t
    /// ([`RapierPlant::joint_torques`]).
    pub joint_torques: [f64; 4],
    /// Fingertip position x [m] (rapier: the pad centre's pose; paper plants: x(q)).
    pub tip_position: [f64; 3],
    /// Fingertip velocity ẋ [m/s].
    pub tip_velocity: [f64; 3],
    /// Force the fingertip exerts, normal and friction [N].
    pub tip_force: [f64; 3],
    /// Contact point [m] (zeros without contact).
    pub tip_contact_point: [f64; 3],
    /// Whether the fingertip touches anything.
    pub in_contact: bool,
    /// Object position [m] (zeros on paper plants).
    pub object_position: [f64; 3],
    /// Object orientation as a unit quaternion (w, x, y, z).
    pub object_orientation: [f64; 4],
    /// Object linear velocity [m/s].
    pub object_linear_velocity: [f64; 3],
    /// Object angular velocity [rad/s].
    pub object_angular_velocity: [f64; 3],
    /// Whether the support is in place.
    pub support_enabled: bool,
    /// Tension management saturated on the last tick.
    pub tension_saturated: bool,
    /// Motor torques were scaled on the last tick.
    pub torque_scaled: bool,
}

/// A saved state; `Sim::restore` continues bit-identically.
#[derive(Clone)]
pub struct Snapshot(Box<Sim>);

/// A finger, its controller and its plant, with the clocks.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Sim {
    base: SimParams,
    params: SimParams,
    law: Law,
    kind: PlantKind,
    controller: Controller,
    plant: AnyPlant,
    scene: EpisodeScene,
    tick: u64,
    last: Option<Command>,
    record: bool,
    /// A diverged sim is not saved (see [`Sim::to_snapshot_bytes`]), so these never are.
    #[serde(skip)]
    failed: Option<CoreError>,
    #[serde(skip)]
    frozen: Option<Readouts>,
    /// The body poses and flags of the last valid state, after a divergence.
    #[serde(skip)]
    frozen_poses: Option<(Vec<f64>, Vec<bool>)>,
}

/// The controller from `params` (its nominal model) and the plant from `params` with
/// `plant_error` applied: its own routing, spring and pretension. Without an error both models
/// are computed the same way and are bit-identical.
fn build(
    params: &SimParams,
    plant_error: &PlantError,
    law: Law,
    kind: PlantKind,
) -> Result<(Controller, AnyPlant), CoreError> {
    params.validate()?;
    plant_error.validate()?;
    let controller = Controller::new(&params.core, law)?;
    let plant_params = plant_error.apply(params);
    // As `Controller::new` and its tension manager build R and f_t0 = f₀p, from the plant's
    // parameters: the start posture is torque-free in the plant (Rᵀp = 0 for its own R).
    let routing = plant_params.core.routing()?;
    let f_t0 = routing.positive_null_vector() * plant_params.core.tension.pretension_n;
    let plant = match kind {
        PlantKind::Rapier => AnyPlant::Rapier(Box::new(RapierPlant::new(&plant_params, routing, &f_t0)?)),
        PlantKind::PaperFree | PlantKind::PaperClamped => {
            let k = if kind == PlantKind::PaperFree { PaperPlantKind::Free } else { PaperPlantKind::Clamped };
            let q0 = DVector::from_column_slice(&plant_params.scene.start_posture_rad);
            AnyPlant::Paper(Box::new(PaperPlant::new(
                k,
                routing,
                *controller.kinematics(),
                plant_params.core.actuation,
                q0,
                f_t0,
            )?))
        }
    };
    Ok((controller, plant))
}

impl Sim {
    /// Validates everything and builds the nominal scene.
    pub fn new(params: SimParams, law: Law, kind: PlantKind) -> Result<Self, CoreError> {
        let (controller, plant) = build(&params, &PlantError::default(), law, kind)?;
        let scene = EpisodeScene::nominal(&params);
        Ok(Self {
            params: params.clone(),
            base: params,
            law,
            kind,
            controller,
            plant,
            scene,
            tick: 0,
            last: None,
            record: false,
            failed: None,
            frozen: None,
            frozen_poses: None,
        })
    }

    /// Resets to the nominal scene.
    pub fn reset(&mut self) -> Result<(), CoreError> {
        self.reset_with(EpisodeScene::nominal(&self.base))
    }

    /// Resets to `scene` (what an episode varies; validated here).
    pub fn reset_with(&mut self, scene: EpisodeScene) -> Result<(), CoreError> {
        let params = scene.apply(&self.base);
        let (controller, plant) = build(&params, &scene.plant, self.law, self.kind)?;
        self.params = params;
        self.controller = controller;
        self.plant = plant;
        self.scene = scene;
        self.tick = 0;
        self.last = None;
        self.failed = None;
        self.frozen = None;
        self.frozen_poses = None;
        Ok(())
    }

    /// Records per-tick traces in `StepOutput::trace` (off by default: it allocates).
    pub fn set_recording(&mut self, on: bool) {
        self.record = on;
    }

    /// The parameters every episode starts from (before its scene is applied).
    pub fn base_params(&self) -> &SimParams {
        &self.base
    }

    /// The parameters of the current scene.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// The current scene.
    pub fn scene(&self) -> &EpisodeScene {
        &self.scene
    }

    /// The law.
    pub fn law(&self) -> Law {
        self.law
    }

    /// The plant kind.
    pub fn plant_kind(&self) -> PlantKind {
        self.kind
    }

    /// The controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// The rapier plant, if that is the plant.
    pub fn rapier(&self) -> Option<&RapierPlant> {
        match &self.plant {
            AnyPlant::Rapier(p) => Some(p),
            AnyPlant::Paper(_) => None,
        }
    }

    /// Ticks since reset.
    pub fn ticks(&self) -> u64 {
        self.tick
    }

    /// Withdraws (false) or restores (true) the support; no-op on paper plants.
    pub fn set_support(&mut self, enabled: bool) {
        if let AnyPlant::Rapier(p) = &mut self.plant {
            p.set_support(enabled);
        }
    }

    /// Applies the linear impulse `impulse_ns` [N·s] to the object now (a disturbance): its
    /// momentum changes by exactly that.
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] for a non-finite entry (field `impulse_ns`), or on a
    /// paper plant, which has no object (field `plant`): a disturbance is never silently lost.
    pub fn apply_object_impulse(&mut self, impulse_ns: [f64; 3]) -> Result<(), CoreError> {
        self.rapier_mut()?.apply_object_impulse(impulse_ns)
    }

    /// Sets a sustained external force `force_n` [N] on the object's centre of mass, acting on
    /// every physics step (and kept by snapshots) until changed; `[0, 0, 0]` removes it. A reset
    /// removes it too (the world is rebuilt).
    ///
    /// # Errors
    /// As [`Self::apply_object_impulse`] (field `force_n` for a non-finite entry).
    pub fn set_object_force(&mut self, force_n: [f64; 3]) -> Result<(), CoreError> {
        self.rapier_mut()?.set_object_force(force_n)
    }

    /// Sets the controller's Cartesian stiffness kcp of eq. (27) [N/m] until changed or reset
    /// (a reset rebuilds the controller from the parameters); kept by snapshots.
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] (field `cartesian.kcp_n_per_m`) unless finite and ≥ 0.
    pub fn set_cartesian_stiffness(&mut self, kcp_n_per_m: f64) -> Result<(), CoreError> {
        self.controller.set_cartesian_stiffness(kcp_n_per_m)
    }

    fn rapier_mut(&mut self) -> Result<&mut RapierPlant, CoreError> {
        match &mut self.plant {
            AnyPlant::Rapier(p) => Ok(p),
            AnyPlant::Paper(_) => Err(CoreError::InvalidParameter {
                field: "plant".into(),
                value: self.kind.as_str().into(),
                reason: "only the rapier plant has an object to disturb".into(),
            }),
        }
    }

    /// One policy step: `timing.ticks_per_step` control ticks with `targets` held.
    ///
    /// A divergence stops the step with `CoreError::Diverged` (tick and quantity) and the sim
    /// refuses further steps until `reset`: readouts never show the invalid state.
    pub fn step(&mut self, targets: &Targets) -> Result<StepOutput, CoreError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        self.controller.check_targets(targets)?;
        let dt = self.params.timing.control_dt_s;
        let (f_lo, f_hi) = (self.params.core.tension.f_min_n, self.params.core.tension.f_max_n);
        let n = self.params.timing.ticks_per_step;
        let m = self.controller.routing().tendons();
        let mut out = StepOutput::NO_TICKS;
        let mut trace = self.record.then(|| TickTrace {
            q: Vec::with_capacity(4 * n),
            tau: Vec::with_capacity(4 * n),
            tendon_forces: Vec::with_capacity(m * n),
            tip_position: Vec::with_capacity(3 * n),
            tip_force: Vec::with_capacity(3 * n),
            motor_torques: Vec::with_capacity(m * n),
            tension_saturated: Vec::with_capacity(n),
            tendon_range: Vec::with_capacity(n),
            torque_scaled: Vec::with_capacity(n),
            body_poses: Vec::new(),
        });
        // Readouts of the last valid state, shown if this step diverges.
        let before = self.readouts();
        let mut before_poses = Vec::with_capacity(crate::bodies::POSE_LEN * crate::bodies::BODIES.len());
        let before_enabled = self.write_body_poses(&mut before_poses);
        // One measurement buffer for the whole step, refilled each tick without allocating.
        let mut meas = self.plant.measure();
        for k in 0..n {
            if k > 0 {
                self.plant.measure_into(&mut meas);
            }
            // Trace rows are the state each tick starts from, with the command issued on it.
            let tip = if trace.is_some() { Some(self.tip_state().0) } else { None };
            if let Some(t) = trace.as_mut() {
                self.write_body_poses(&mut t.body_poses);
            }
            let result = self
                .controller
                .compute(&meas, targets, dt)
                .and_then(|cmd| self.plant.advance(&cmd.tau_m, dt, self.tick).map(|_| cmd));
            let cmd = match result {
                Ok(cmd) => cmd,
                Err(e) => {
                    // The plant state is invalid now: show the state before this step and
                    // refuse to continue until reset.
                    self.failed = Some(e.clone());
                    self.frozen = Some(before);
                    self.frozen_poses = Some((before_poses, before_enabled));
                    return Err(e);
                }
            };
            self.tick += 1;
            out.ticks += 1;
            out.tension_saturated_ticks += usize::from(cmd.tension_saturated);
            let range = cmd.tension_saturated || meas.tendon_forces.iter().any(|f| *f < f_lo || *f > f_hi);
            out.tendon_range_ticks += usize::from(range);
            out.torque_scaled_ticks += usize::from(cmd.torque_scaled);
            out.peak_tendon_force_n = out.peak_tendon_force_n.max(meas.tendon_forces.max());
            if let (Some(t), Some(x)) = (trace.as_mut(), tip) {
                t.q.extend(meas.q.iter());
                t.tau.extend((self.controller.routing().transpose() * &meas.tendon_forces).iter());
                t.tendon_forces.extend(meas.tendon_forces.iter());
                t.tip_position.extend(x.iter());
                t.tip_force.extend(meas.tip_force.iter());
                t.motor_torques.extend(cmd.tau_m.iter());
                t.tension_saturated.push(cmd.tension_saturated);
                t.tendon_range.push(range);
                t.torque_scaled.push(cmd.torque_scaled);
            }
            self.last = Some(cmd);
        }
        out.trace = trace;
        Ok(out)
    }

    fn tip_state(&self) -> (Vector3<f64>, Vector3<f64>) {
        match &self.plant {
            AnyPlant::Rapier(p) => p.tip_state(),
            AnyPlant::Paper(p) => {
                let m = p.measure();
                let kin = self.controller.kinematics();
                let x = kin.forward(&m.q).unwrap_or_else(|_| Vector3::zeros());
                let v = kin.jacobian(&m.q).map(|j| j * &m.qdot).unwrap_or_else(|_| Vector3::zeros());
                (x, v)
            }
        }
    }

    /// The error that stopped the last step, until the next reset.
    pub fn failure(&self) -> Option<&CoreError> {
        self.failed.as_ref()
    }

    /// The named readouts (after a divergence: those of the last valid state).
    pub fn readouts(&self) -> Readouts {
        if let Some(r) = &self.frozen {
            return r.clone();
        }
        let m = self.plant.measure();
        let (x, v) = self.tip_state();
        let tau = self.controller.routing().transpose() * &m.tendon_forces;
        let a4 = |v: &DVector<f64>| [v[0], v[1], v[2], v[3]];
        let a3 = |v: &Vector3<f64>| [v.x, v.y, v.z];
        let (theta, contact_point, in_contact, object, support) = match &self.plant {
            AnyPlant::Rapier(p) => (
                p.motor_angles().as_slice().to_vec(),
                a3(&p.contact().point_m),
                p.contact().in_contact,
                p.object_state(),
                p.support_enabled(),
            ),
            AnyPlant::Paper(p) => (
                p.motor_angles().as_slice().to_vec(),
                [0.0; 3],
                false,
                ([0.0; 3], [1.0, 0.0, 0.0, 0.0], [0.0; 3], [0.0; 3]),
                false,
            ),
        };
        Readouts {
            time_s: self.tick as f64 * self.params.timing.control_dt_s,
            q: a4(&m.q),
            qdot: a4(&m.qdot),
            motor_angles: theta,
            motor_velocities: m.motor_velocity.as_slice().to_vec(),
            tendon_forces: m.tendon_forces.as_slice().to_vec(),
            joint_torques: a4(&tau),
            tip_position: a3(&x),
            tip_velocity: a3(&v),
            tip_force: a3(&m.tip_force),
            tip_contact_point: contact_point,
            in_contact,
            object_position: object.0,
            object_orientation: object.1,
            object_linear_velocity: object.2,
            object_angular_velocity: object.3,
            support_enabled: support,
            tension_saturated: self.last.as_ref().is_some_and(|c| c.tension_saturated),
            torque_scaled: self.last.as_ref().is_some_and(|c| c.torque_scaled),
        }
    }

    /// The scene's bodies in [`crate::bodies::BODIES`] order, with their geometry (none on the
    /// paper plants, which have no scene).
    pub fn bodies(&self) -> Vec<crate::bodies::Body> {
        match &self.plant {
            AnyPlant::Rapier(p) => crate::bodies::bodies(p.world(), p.handles()).to_vec(),
            AnyPlant::Paper(_) => Vec::new(),
        }
    }

    /// Appends the bodies' poses (palm frame; [`crate::bodies::POSE_LEN`] values each, in
    /// [`crate::bodies::BODIES`] order; none on the paper plants) and returns whether each
    /// takes part in the simulation.
    pub fn write_body_poses(&self, out: &mut Vec<f64>) -> Vec<bool> {
        if let Some((poses, enabled)) = &self.frozen_poses {
            out.extend_from_slice(poses);
            return enabled.clone();
        }
        match &self.plant {
            AnyPlant::Rapier(p) => crate::bodies::body_poses(p.world(), p.handles(), out).to_vec(),
            AnyPlant::Paper(_) => Vec::new(),
        }
    }

    /// Renders the scene (rapier plant only) with the default camera.
    pub fn render(&self, width: usize, height: usize) -> Result<crate::render::Image, CoreError> {
        match &self.plant {
            AnyPlant::Rapier(p) => {
                crate::render::render(p.world(), p.handles(), &crate::render::Camera::default(), width, height)
            }
            AnyPlant::Paper(_) => Err(CoreError::InvalidParameter {
                field: "plant".into(),
                value: self.kind.as_str().into(),
                reason: "only the rapier plant has a scene to render".into(),
            }),
        }
    }

    /// Saves the whole state.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot(Box::new(self.clone()))
    }

    /// Restores a saved state.
    pub fn restore(&mut self, snapshot: &Snapshot) {
        *self = (*snapshot.0).clone();
    }

    /// The whole state as versioned bytes ([`crate::snapshot`]); a diverged sim refuses (it
    /// must be reset first).
    pub fn to_snapshot_bytes(&self) -> Result<Vec<u8>, CoreError> {
        self.check_saveable()?;
        crate::snapshot::to_bytes("Sim", self)
    }

    /// Refuses to save a diverged sim: its state is invalid until a reset.
    pub fn check_saveable(&self) -> Result<(), CoreError> {
        match &self.failed {
            Some(e) => Err(CoreError::InvalidParameter {
                field: "snapshot".into(),
                value: e.to_string(),
                reason: "a diverged simulation cannot be saved; reset it first".into(),
            }),
            None => Ok(()),
        }
    }

    /// A sim from [`Self::to_snapshot_bytes`]; it continues bit-identically.
    pub fn from_snapshot_bytes(bytes: &[u8]) -> Result<Self, CoreError> {
        crate::snapshot::from_bytes("Sim", bytes)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod tests {
    use super::*;
    use crate::params::ObjectShape;
    use tendon_core::{DavidRadii, JointLaw, JointTargets};

    const ERROR: PlantError = PlantError {
        routing_radii_scale: [1.1, 0.9, 1.05, 0.95, 1.2],
        tendon_stiffness_scale: 0.8,
        pretension_scale: 0.9,
    };

    fn sim_with(params: SimParams, kind: PlantKind) -> Sim {
        Sim::new(params, Law::Joint(JointLaw::Torque), kind).unwrap()
    }

    /// Joint targets holding the start posture.
    fn hold(sim: &Sim) -> Targets {
        Targets::Joint(JointTargets::position(DVector::from_column_slice(&sim.params().scene.start_posture_rad)))
    }

    fn with_error(sim: &mut Sim, error: PlantError) {
        let mut e = EpisodeScene::nominal(sim.base_params());
        e.plant = error;
        sim.reset_with(e).unwrap();
    }

    fn no_gravity() -> SimParams {
        let mut p = SimParams::default();
        p.scene.gravity_m_per_s2 = [0.0; 3];
        p
    }

    fn object_momentum(sim: &Sim) -> [f64; 3] {
        let p = sim.rapier().unwrap();
        let m = p.world().bodies[p.handles().object].mass();
        sim.readouts().object_linear_velocity.map(|v| m * v)
    }

    fn field_of(e: CoreError) -> String {
        match e {
            CoreError::InvalidParameter { field, .. } => field,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn sim_plant_error_perturbs_the_plant_and_not_the_controller() {
        let p = SimParams::default();
        let mut sim = sim_with(p.clone(), PlantKind::Rapier);
        with_error(&mut sim, ERROR);
        let nominal = p.core.routing().unwrap();
        assert_eq!(sim.controller().routing().matrix(), nominal.matrix(), "the controller keeps its nominal R exactly");
        let plant = sim.rapier().unwrap();
        let r0 = p.core.routing.radii;
        let [k1, k2, k3, k4, k5] = ERROR.routing_radii_scale;
        let scaled = DavidRadii {
            r1_m: r0.r1_m * k1,
            r2_m: r0.r2_m * k2,
            r3_m: r0.r3_m * k3,
            r4_m: r0.r4_m * k4,
            r5_m: r0.r5_m * k5,
        };
        assert_eq!(*plant.routing().matrix(), scaled.matrix8(), "each radius scaled by its own factor");
        assert_ne!(plant.routing().matrix(), nominal.matrix());
        // Springs: the plant's scaled, the controller's (the episode's params) nominal.
        assert_eq!(plant.actuation().spring.stiffness_n_per_m, p.core.actuation.spring.stiffness_n_per_m * 0.8);
        assert_eq!(plant.actuation().spring.progressive_n_per_m2, p.core.actuation.spring.progressive_n_per_m2 * 0.8);
        assert_eq!(sim.params().core.actuation, p.core.actuation);
        // Pretension: the plant's tendons start at 0.9 f₀ along its own null vector.
        let f0 = p.core.tension.pretension_n;
        let expect = plant.routing().positive_null_vector() * (f0 * 0.9);
        assert!((plant.tendon_forces() - &expect).amax() < 1e-9, "{} vs {expect}", plant.tendon_forces());
        assert!(plant.joint_torques().amax() < 1e-9, "the start is torque-free in the plant");
        assert_eq!(sim.controller().tension().pretension(), nominal.positive_null_vector() * f0);
    }

    #[test]
    fn sim_plant_applies_its_own_routing_while_the_readouts_show_the_controllers() {
        let mut sim = sim_with(SimParams::default(), PlantKind::Rapier);
        with_error(&mut sim, ERROR);
        let t = hold(&sim);
        for _ in 0..3 {
            sim.step(&t).unwrap();
        }
        let plant = sim.rapier().unwrap();
        let f = plant.tendon_forces();
        assert_eq!(plant.joint_torques(), plant.routing().transpose() * &f);
        let nominal = sim.controller().routing().transpose() * &f;
        let readout = sim.readouts().joint_torques;
        assert!((0..4).all(|i| (readout[i] - nominal[i]).abs() < 1e-15));
        assert!((plant.joint_torques() - nominal).amax() > 1e-4, "the model error shows in the torques");
    }

    #[test]
    fn sim_without_plant_error_both_models_are_identical() {
        for kind in [PlantKind::Rapier, PlantKind::PaperFree] {
            let mut sim = sim_with(SimParams::default(), kind);
            with_error(&mut sim, PlantError::default());
            if let Some(plant) = sim.rapier() {
                assert_eq!(plant.routing(), sim.controller().routing());
                assert_eq!(*plant.actuation(), sim.params().core.actuation);
            }
            // (The spring's δ(f) → f(δ) round trip rounds.)
            let m = sim.plant.measure();
            assert!((m.tendon_forces - sim.controller().tension().pretension()).amax() < 1e-12);
        }
        // An invalid plant error is a typed error naming the field, not a panic.
        let mut sim = sim_with(SimParams::default(), PlantKind::Rapier);
        let mut e = EpisodeScene::nominal(sim.base_params());
        e.plant.tendon_stiffness_scale = 0.0;
        assert_eq!(field_of(sim.reset_with(e).unwrap_err()), "scene.plant.tendon_stiffness_scale");
    }

    #[test]
    fn sim_paper_plant_gets_the_plant_error_too() {
        let mut sim = sim_with(SimParams::default(), PlantKind::PaperFree);
        with_error(&mut sim, PlantError { pretension_scale: 0.5, ..PlantError::default() });
        let f = sim.plant.measure().tendon_forces;
        assert!((f - sim.controller().tension().pretension() * 0.5).amax() < 1e-12);
    }

    #[test]
    fn sim_object_impulse_changes_the_momentum_by_exactly_the_impulse() {
        let mut sim = sim_with(no_gravity(), PlantKind::Rapier);
        // Away from the pad (+z) and along it.
        let impulse = [0.0004, -0.0003, 0.001];
        let before = object_momentum(&sim);
        sim.apply_object_impulse(impulse).unwrap();
        let after = object_momentum(&sim);
        for i in 0..3 {
            assert!(
                (after[i] - before[i] - impulse[i]).abs() <= 1e-15,
                "axis {i}: {} vs {}",
                after[i] - before[i],
                impulse[i]
            );
        }
        // Free flight afterwards: nothing else acts on it (no gravity, no contact).
        let t = hold(&sim);
        sim.step(&t).unwrap();
        let later = object_momentum(&sim);
        assert!((0..3).all(|i| (later[i] - after[i]).abs() < 1e-15), "{later:?} vs {after:?}");
    }

    #[test]
    fn sim_object_force_changes_the_momentum_by_force_times_time() {
        let mut sim = sim_with(no_gravity(), PlantKind::Rapier);
        let force = [0.01, -0.02, 0.05];
        let t = hold(&sim);
        let before = object_momentum(&sim);
        sim.set_object_force(force).unwrap();
        sim.step(&t).unwrap();
        let dt = sim.params().timing.control_dt_s * sim.params().timing.ticks_per_step as f64;
        assert!((dt - 0.02).abs() < 1e-15);
        let after = object_momentum(&sim);
        for i in 0..3 {
            let (got, want) = (after[i] - before[i], force[i] * dt);
            assert!((got - want).abs() <= 1e-9 * want.abs(), "axis {i}: {got} vs {want}");
        }
        assert_eq!(sim.rapier().unwrap().object_force(), force, "persists across steps");
        // Removed: the velocity stays constant.
        sim.set_object_force([0.0; 3]).unwrap();
        let v = sim.readouts().object_linear_velocity;
        sim.step(&t).unwrap();
        let w = sim.readouts().object_linear_velocity;
        assert!((0..3).all(|i| (w[i] - v[i]).abs() <= 1e-12 * v[i].abs()), "{w:?} vs {v:?}");
        assert_eq!(sim.rapier().unwrap().object_force(), [0.0; 3]);
        // Setting replaces (does not accumulate).
        sim.set_object_force([0.1, 0.0, 0.0]).unwrap();
        sim.set_object_force([0.0, 0.0, 0.2]).unwrap();
        assert_eq!(sim.rapier().unwrap().object_force(), [0.0, 0.0, 0.2]);
        // A reset rebuilds the world without it.
        sim.reset().unwrap();
        assert_eq!(sim.rapier().unwrap().object_force(), [0.0; 3]);
    }

    #[test]
    fn sim_object_force_survives_snapshots_bit_identically() {
        let mut sim = sim_with(SimParams::default(), PlantKind::Rapier);
        let t = hold(&sim);
        sim.set_object_force([0.02, 0.15, -0.05]).unwrap();
        sim.apply_object_impulse([0.0, 0.0, 0.0002]).unwrap();
        for _ in 0..3 {
            sim.step(&t).unwrap();
        }
        let mut from_bytes = Sim::from_snapshot_bytes(&sim.to_snapshot_bytes().unwrap()).unwrap();
        let snap = sim.snapshot();
        let mut restored = sim_with(SimParams::default(), PlantKind::Rapier);
        restored.restore(&snap);
        let run = |s: &mut Sim| {
            (0..5)
                .map(|_| {
                    s.step(&t).unwrap();
                    s.readouts()
                })
                .collect::<Vec<_>>()
        };
        let reference = run(&mut sim);
        assert_eq!(from_bytes.rapier().unwrap().object_force(), [0.02, 0.15, -0.05]);
        assert_eq!(run(&mut from_bytes), reference);
        assert_eq!(run(&mut restored), reference);
        // And the force acts: without it the object stays on its support.
        let mut plain = sim_with(SimParams::default(), PlantKind::Rapier);
        let r = (0..8)
            .map(|_| {
                plain.step(&t).unwrap();
                plain.readouts()
            })
            .last()
            .unwrap();
        assert_ne!(r.object_position, reference[4].object_position);
    }

    #[test]
    fn sim_disturbances_are_typed_errors_on_paper_plants_and_for_bad_input() {
        let mut paper = sim_with(SimParams::default(), PlantKind::PaperClamped);
        assert_eq!(field_of(paper.apply_object_impulse([0.0, 0.0, 1.0]).unwrap_err()), "plant");
        assert_eq!(field_of(paper.set_object_force([0.0; 3]).unwrap_err()), "plant");
        let mut sim = sim_with(SimParams::default(), PlantKind::Rapier);
        assert_eq!(field_of(sim.apply_object_impulse([f64::NAN, 0.0, 0.0]).unwrap_err()), "impulse_ns");
        assert_eq!(field_of(sim.set_object_force([0.0, f64::INFINITY, 0.0]).unwrap_err()), "force_n");
        assert_eq!(sim.rapier().unwrap().object_force(), [0.0; 3]);
    }

    #[test]
    fn sim_reset_with_builds_the_scene_and_reset_returns_to_the_nominal_one() {
        let mut e = EpisodeScene::nominal(&SimParams::default());
        e.object.shape = ObjectShape::Capsule;
        e.object.yaw_rad = 0.3;
        e.pad = crate::PadPose { offset_m: [0.001, -0.0015, 0.0005], tilt_rad: [0.08, -0.05], friction: 0.7 };
        e.plant = PlantError {
            routing_radii_scale: [0.95, 1.05, 1.0, 0.9, 1.1],
            tendon_stiffness_scale: 1.15,
            pretension_scale: 0.9,
        };
        let make = || Sim::new(SimParams::default(), Law::Joint(JointLaw::Torque), PlantKind::Rapier).unwrap();
        let (mut a, mut b) = (make(), make());
        a.reset_with(e).unwrap();
        b.reset_with(e).unwrap();
        assert_eq!(a.scene(), &e);
        let scene = &a.params().scene;
        assert_eq!(
            (scene.thumb_pad_tilt_rad, scene.thumb_pad_friction, scene.object.yaw_rad),
            (e.pad.tilt_rad, e.pad.friction, e.object.yaw_rad)
        );
        let plant = a.rapier().unwrap();
        let pad = &plant.world().colliders[plant.handles().thumb_pad_collider];
        assert_eq!(pad.friction(), e.pad.friction);
        // (angle_between is an acos: resolves ~1e-8 rad.)
        assert!(pad.position().rotation.angle_between(crate::scene::thumb_pad_rotation(e.pad.tilt_rad)) < 1e-7);
        let obj = &plant.world().bodies[plant.handles().object];
        assert!(
            obj.rotation().angle_between(crate::scene::object_start_rotation(e.pad.tilt_rad, e.object.yaw_rad)) < 1e-7
        );
        assert_eq!(
            plant.actuation().spring.stiffness_n_per_m,
            SimParams::default().core.actuation.spring.stiffness_n_per_m * e.plant.tendon_stiffness_scale
        );
        assert_eq!(a.controller().routing().matrix(), SimParams::default().core.routing().unwrap().matrix());
        let t = hold(&a);
        for _ in 0..5 {
            a.step(&t).unwrap();
            b.step(&t).unwrap();
        }
        assert_eq!(a.readouts(), b.readouts(), "the same scene steps alike");
        b.reset().unwrap();
        assert_eq!(b.scene(), &EpisodeScene::nominal(&SimParams::default()));
        assert_eq!(b.params(), &SimParams::default());
    }
}
