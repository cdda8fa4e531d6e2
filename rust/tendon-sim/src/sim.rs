//! The multi-rate loop: one `step` = N control ticks (1 kHz) of sense → law → tension
//! management → inner loop → plant, with targets held over the policy step.

use std::str::FromStr;

use nalgebra::{DVector, Vector3};
use tendon_core::{Command, Controller, CoreError, Law, Measurement, PaperPlant, PaperPlantKind, Plant, Targets};

use crate::params::SimParams;
use crate::randomize::{EpisodeConfig, RandomizationParams};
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
    /// Joint torques τ = Rᵀf_t [N·m].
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
    randomization: RandomizationParams,
    law: Law,
    kind: PlantKind,
    controller: Controller,
    plant: AnyPlant,
    episode: EpisodeConfig,
    tick: u64,
    last: Option<Command>,
    record: bool,
    /// A diverged sim is not saved (see [`Sim::to_snapshot_bytes`]), so these never are.
    #[serde(skip)]
    failed: Option<CoreError>,
    #[serde(skip)]
    frozen: Option<Readouts>,
}

fn build(params: &SimParams, law: Law, kind: PlantKind) -> Result<(Controller, AnyPlant), CoreError> {
    params.validate()?;
    let controller = Controller::new(&params.core, law)?;
    let routing = controller.routing().clone();
    let f_t0 = controller.tension().pretension();
    let plant = match kind {
        PlantKind::Rapier => AnyPlant::Rapier(Box::new(RapierPlant::new(params, routing, &f_t0)?)),
        PlantKind::PaperFree | PlantKind::PaperClamped => {
            let k = if kind == PlantKind::PaperFree { PaperPlantKind::Free } else { PaperPlantKind::Clamped };
            let q0 = DVector::from_column_slice(&params.scene.start_posture_rad);
            AnyPlant::Paper(Box::new(PaperPlant::new(k, routing, *controller.kinematics(), params.core.actuation, q0, f_t0)?))
        }
    };
    Ok((controller, plant))
}

impl Sim {
    /// Validates everything and builds the nominal episode.
    pub fn new(params: SimParams, randomization: RandomizationParams, law: Law, kind: PlantKind) -> Result<Self, CoreError> {
        randomization.validate()?;
        let (controller, plant) = build(&params, law, kind)?;
        let episode = EpisodeConfig::nominal(&params);
        Ok(Self { params: params.clone(), base: params, randomization, law, kind, controller, plant, episode, tick: 0, last: None, record: false, failed: None, frozen: None })
    }

    /// Draws an episode from `seed` and resets to it.
    pub fn reset(&mut self, seed: u64) -> Result<(), CoreError> {
        let cfg = self.randomization.sample(&self.base, seed);
        self.reset_with(cfg)
    }

    /// Resets to a given episode.
    pub fn reset_with(&mut self, episode: EpisodeConfig) -> Result<(), CoreError> {
        let params = episode.apply(&self.base);
        let (controller, plant) = build(&params, self.law, self.kind)?;
        self.params = params;
        self.controller = controller;
        self.plant = plant;
        self.episode = episode;
        self.tick = 0;
        self.last = None;
        self.failed = None;
        self.frozen = None;
        Ok(())
    }

    /// Records per-tick traces in `StepOutput::trace` (off by default: it allocates).
    pub fn set_recording(&mut self, on: bool) {
        self.record = on;
    }

    /// The parameters every episode starts from (before its episode is applied).
    pub fn base_params(&self) -> &SimParams {
        &self.base
    }

    /// The parameters of the current episode.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// The current episode.
    pub fn episode(&self) -> &EpisodeConfig {
        &self.episode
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
        let mut out = StepOutput { ticks: 0, tension_saturated_ticks: 0, tendon_range_ticks: 0, torque_scaled_ticks: 0, peak_tendon_force_n: 0.0, trace: None };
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
        });
        // Readouts of the last valid state, shown if this step diverges.
        let before = self.readouts();
        // One measurement buffer for the whole step, refilled each tick without allocating.
        let mut meas = self.plant.measure();
        for k in 0..n {
            if k > 0 {
                self.plant.measure_into(&mut meas);
            }
            // Trace rows are the state each tick starts from, with the command issued on it.
            let tip = if trace.is_some() { Some(self.tip_state().0) } else { None };
            let result = self.controller.compute(&meas, targets, dt).and_then(|cmd| self.plant.advance(&cmd.tau_m, dt, self.tick).map(|_| cmd));
            let cmd = match result {
                Ok(cmd) => cmd,
                Err(e) => {
                    // The plant state is invalid now: show the state before this step and
                    // refuse to continue until reset.
                    self.failed = Some(e.clone());
                    self.frozen = Some(before);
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
            AnyPlant::Rapier(p) => (p.motor_angles().as_slice().to_vec(), a3(&p.contact().point_m), p.contact().in_contact, p.object_state(), p.support_enabled()),
            AnyPlant::Paper(p) => (p.motor_angles().as_slice().to_vec(), [0.0; 3], false, ([0.0; 3], [1.0, 0.0, 0.0, 0.0], [0.0; 3], [0.0; 3]), false),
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

    /// Renders the scene (rapier plant only) with the default camera.
    pub fn render(&self, width: usize, height: usize) -> Result<crate::render::Image, CoreError> {
        match &self.plant {
            AnyPlant::Rapier(p) => crate::render::render(p.world(), p.handles(), &crate::render::Camera::default(), width, height),
            AnyPlant::Paper(_) => Err(CoreError::InvalidParameter { field: "plant".into(), value: self.kind.as_str().into(), reason: "only the rapier plant has a scene to render".into() }),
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
            Some(e) => Err(CoreError::InvalidParameter { field: "snapshot".into(), value: e.to_string(), reason: "a diverged simulation cannot be saved; reset it first".into() }),
            None => Ok(()),
        }
    }

    /// A sim from [`Self::to_snapshot_bytes`]; it continues bit-identically.
    pub fn from_snapshot_bytes(bytes: &[u8]) -> Result<Self, CoreError> {
        crate::snapshot::from_bytes("Sim", bytes)
    }
}
