//! The rapier plant: motors (33) pulling series-elastic tendons (6) that act on the multibody
//! finger through τ = Rᵀf_t (2), applied as equal-and-opposite torque pairs on each joint's
//! child and parent link.

use nalgebra::{DMatrix, DVector, Vector3};
use rapier3d_f64::prelude::*;
use tendon_core::{ActuationParams, CoreError, Measurement, Plant, Routing};

use crate::params::{FailureParams, SimParams};
use crate::scene::{self, Handles, World};
use crate::sensing::{self, ContactReading};

/// The rapier-backed finger.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct RapierPlant {
    world: World,
    handles: Handles,
    /// Scratch memory only: a fresh one continues bit-identically (not saved in snapshots).
    #[serde(skip, default = "PhysicsPipeline::new")]
    pipeline: PhysicsPipeline,
    routing: Routing,
    actuation: ActuationParams,
    failure: FailureParams,
    limits: [[f64; 2]; 4],
    distal_length_m: f64,
    substeps: usize,
    /// Control ticks per physics step (`timing.ticks_per_physics_step`), and how many ticks of
    /// the current physics step have run.
    ticks_per_physics: usize,
    phase: usize,
    /// Σ over the physics step's ticks so far of the joint torques Rᵀ f_pred [N·m].
    tau_sum: [f64; 4],
    /// `timing.implicit_tendon_springs`: the tendons' joint stiffness Rᵀ diag(k) R made
    /// implicit in rapier's multibody step (backward Euler), into the scratch `k_joint` [N·m/rad].
    implicit_springs: bool,
    k_joint: DMatrix<f64>,
    theta: DVector<f64>,
    theta_dot: DVector<f64>,
    /// Spring elongation at θ = 0, q = 0 [m]: δ = R_mθ − Rq + δ₀.
    delta0: DVector<f64>,
    /// Joint angles and velocities of the last physics step [rad], [rad/s].
    q: DVector<f64>,
    qdot: DVector<f64>,
    /// The joint angles now, as the sensors read them: `q` moved on along q̇ between physics
    /// steps (equal to `q` at every physics step) [rad].
    q_meas: DVector<f64>,
    /// Tendon forces at the current (θ, q_meas) [N]: computed once per physics step and read by
    /// `measure`, the motor update and the divergence check.
    f_t: DVector<f64>,
    /// Per-step scratch (reused so that a tick does not allocate): spring forces predicted to
    /// the end of the step [N], tendon stretch rate R q̇ [m/s], joint torques [N·m].
    f_pred: DVector<f64>,
    rq: DVector<f64>,
    tau: DVector<f64>,
    contact: ContactReading,
    time_s: f64,
}

impl Clone for RapierPlant {
    /// The pipeline holds only scratch memory; a fresh one continues bit-identically.
    fn clone(&self) -> Self {
        Self {
            world: self.world.clone(),
            handles: self.handles.clone(),
            pipeline: PhysicsPipeline::new(),
            routing: self.routing.clone(),
            actuation: self.actuation,
            failure: self.failure,
            limits: self.limits,
            distal_length_m: self.distal_length_m,
            substeps: self.substeps,
            ticks_per_physics: self.ticks_per_physics,
            phase: self.phase,
            tau_sum: self.tau_sum,
            implicit_springs: self.implicit_springs,
            k_joint: self.k_joint.clone(),
            theta: self.theta.clone(),
            theta_dot: self.theta_dot.clone(),
            delta0: self.delta0.clone(),
            q: self.q.clone(),
            qdot: self.qdot.clone(),
            q_meas: self.q_meas.clone(),
            f_t: self.f_t.clone(),
            f_pred: self.f_pred.clone(),
            rq: self.rq.clone(),
            tau: self.tau.clone(),
            contact: self.contact,
            time_s: self.time_s,
        }
    }
}

impl RapierPlant {
    /// Builds the scene at the start posture with every tendon at its pretension `f_t0` [N].
    pub fn new(params: &SimParams, routing: Routing, f_t0: &DVector<f64>) -> Result<Self, CoreError> {
        if routing.joints() != 4 {
            return Err(CoreError::DimensionMismatch {
                quantity: "routing columns",
                expected: 4,
                got: routing.joints(),
            });
        }
        let (world, handles) = scene::build(&params.scene, &params.core.geometry, &params.timing)?;
        let q = DVector::from_column_slice(&params.scene.start_posture_rad);
        let spring = params.core.actuation.spring;
        let delta0 = f_t0.map(|f| spring.elongation(f)) + routing.matrix() * &q;
        let m = routing.tendons();
        let mut plant = Self {
            world,
            handles,
            pipeline: PhysicsPipeline::new(),
            routing,
            actuation: params.core.actuation,
            failure: params.failure,
            limits: params.core.geometry.joint_limits_rad,
            distal_length_m: params.core.geometry.link_lengths_m[2],
            substeps: params.timing.physics_substeps,
            ticks_per_physics: params.timing.ticks_per_physics_step,
            phase: 0,
            tau_sum: [0.0; 4],
            implicit_springs: params.timing.implicit_tendon_springs,
            k_joint: DMatrix::zeros(4, 4),
            theta: DVector::zeros(m),
            theta_dot: DVector::zeros(m),
            delta0,
            q: q.clone(),
            qdot: DVector::zeros(4),
            q_meas: q.clone(),
            f_t: DVector::zeros(m),
            f_pred: DVector::zeros(m),
            rq: DVector::zeros(m),
            tau: DVector::zeros(4),
            contact: ContactReading::default(),
            time_s: 0.0,
        };
        plant.read_joints();
        plant.update_tendon_forces();
        Ok(plant)
    }

    /// The rapier world (for rendering and inspection).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Handles into the world.
    pub fn handles(&self) -> &Handles {
        &self.handles
    }

    /// The last fingertip contact reading.
    pub fn contact(&self) -> &ContactReading {
        &self.contact
    }

    /// Motor angles θ [rad].
    pub fn motor_angles(&self) -> &DVector<f64> {
        &self.theta
    }

    /// Simulated time since reset [s].
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Fingertip pad centre and velocity from the rapier bodies [m], [m/s].
    pub fn tip_state(&self) -> (Vector3<f64>, Vector3<f64>) {
        sensing::tip_state(&self.world, &self.handles, self.distal_length_m)
    }

    /// Tendon forces from the spring elongations (6) [N].
    pub fn tendon_forces(&self) -> DVector<f64> {
        self.f_t.clone()
    }

    /// Spring forces at the current θ and the joint angles `q` into `out` [N], without
    /// allocating: δ = r θ − R q + δ₀, f = spring(δ).
    fn forces_into(&self, q: &DVector<f64>, out: &mut DVector<f64>) {
        let spring = &self.actuation.spring;
        let r = self.actuation.motor.pulley_radius_m;
        let rm = self.routing.matrix();
        for i in 0..out.len() {
            let rq: f64 = (0..rm.ncols()).map(|j| rm[(i, j)] * q[j]).sum();
            out[i] = spring.force(self.theta[i] * r - rq + self.delta0[i]);
        }
    }

    fn update_tendon_forces(&mut self) {
        let mut f = std::mem::take(&mut self.f_t);
        self.forces_into(&self.q_meas, &mut f);
        self.f_t = f;
    }

    /// Enables or withdraws the support under the object.
    pub fn set_support(&mut self, enabled: bool) {
        if let Some(c) = self.world.colliders.get_mut(self.handles.support_collider) {
            c.set_enabled(enabled);
        }
        if let Some(b) = self.world.bodies.get_mut(self.handles.object) {
            b.wake_up(true);
        }
    }

    /// Whether the support is in place.
    pub fn support_enabled(&self) -> bool {
        self.world.colliders.get(self.handles.support_collider).is_some_and(|c| c.is_enabled())
    }

    /// The plant's routing R (with any plant model error; the controller has its own).
    pub fn routing(&self) -> &Routing {
        &self.routing
    }

    /// The plant's motor and spring parameters (with any plant model error).
    pub fn actuation(&self) -> &ActuationParams {
        &self.actuation
    }

    /// Applies the linear impulse `impulse_ns` [N·s] at the object's centre of mass now: its
    /// momentum changes by exactly that (its velocity by impulse/m) and it is woken.
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] (field `impulse_ns`) for a non-finite entry.
    pub fn apply_object_impulse(&mut self, impulse_ns: [f64; 3]) -> Result<(), CoreError> {
        check_finite("impulse_ns", impulse_ns)?;
        if let Some(b) = self.world.bodies.get_mut(self.handles.object) {
            b.apply_impulse(Vector::new(impulse_ns[0], impulse_ns[1], impulse_ns[2]), true);
        }
        Ok(())
    }

    /// Sets a sustained external force `force_n` [N] on the object's centre of mass, replacing
    /// the previous one; `[0, 0, 0]` removes it. rapier keeps user forces across physics steps
    /// (they are part of the body, so snapshots keep them too) until reset.
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] (field `force_n`) for a non-finite entry.
    pub fn set_object_force(&mut self, force_n: [f64; 3]) -> Result<(), CoreError> {
        check_finite("force_n", force_n)?;
        if let Some(b) = self.world.bodies.get_mut(self.handles.object) {
            // `add_force` accumulates: clear first so that this replaces the previous force.
            b.reset_forces(true);
            b.add_force(Vector::new(force_n[0], force_n[1], force_n[2]), true);
        }
        Ok(())
    }

    /// The sustained external force on the object [N] (see [`Self::set_object_force`]).
    pub fn object_force(&self) -> [f64; 3] {
        let f = self.world.bodies[self.handles.object].user_force();
        [f.x, f.y, f.z]
    }

    /// Object pose (position [m], unit quaternion w, x, y, z) and velocity ([m/s], [rad/s]).
    pub fn object_state(&self) -> ([f64; 3], [f64; 4], [f64; 3], [f64; 3]) {
        let rb = &self.world.bodies[self.handles.object];
        let p = rb.translation();
        let r = rb.rotation();
        let (v, w) = (rb.linvel(), rb.angvel());
        ([p.x, p.y, p.z], [r.w, r.x, r.y, r.z], [v.x, v.y, v.z], [w.x, w.y, w.z])
    }

    /// Kinetic energy of links and motors [J].
    pub fn kinetic_energy_j(&self) -> f64 {
        sensing::links_kinetic_energy(&self.world, &self.handles)
            + 0.5 * self.actuation.motor.inertia_kgm2 * self.theta_dot.norm_squared()
    }

    /// Joint torques τ = Rᵀf_t (2) acting now [N·m].
    pub fn joint_torques(&self) -> DVector<f64> {
        self.routing.transpose() * self.tendon_forces()
    }

    fn read_joints(&mut self) {
        let (q, qd) = sensing::joint_state(&self.world, &self.handles);
        self.q.copy_from_slice(&q);
        self.qdot.copy_from_slice(&qd);
        self.q_meas.copy_from_slice(&q);
    }

    /// τ on each joint DoF as a torque pair about the joint's world axis: +τa on the child,
    /// −τa on the parent. User torques persist in rapier, so all are reset first.
    fn apply_joint_torques(&mut self, tau: &[f64; 4]) {
        for h in self.handles.links {
            self.world.bodies[h].reset_torques(false);
        }
        let parents = [self.handles.palm, self.handles.links[0], self.handles.links[1], self.handles.links[2]];
        for i in 0..4 {
            let a = sensing::joint_axis(&self.world, &self.handles, i) * tau[i];
            self.world.bodies[self.handles.links[i]].add_torque(a, true);
            if i > 0 {
                self.world.bodies[parents[i]].add_torque(-a, true);
            }
        }
    }

    fn check(&self, tick: u64) -> Result<(), CoreError> {
        let diverged = |quantity, index, value| Err(CoreError::Diverged { quantity, index, value, tick });
        if !self.pipeline.quarantine().is_empty() {
            return diverged("quarantined_bodies", 0, self.pipeline.quarantine().bodies().len() as f64);
        }
        for i in 0..4 {
            let [lo, hi] = self.limits[i];
            let q = self.q[i];
            if !q.is_finite()
                || q < lo - self.failure.joint_limit_excess_rad
                || q > hi + self.failure.joint_limit_excess_rad
            {
                return diverged("q", i, q);
            }
            if !self.qdot[i].is_finite() || self.qdot[i].abs() > self.failure.max_joint_speed_rad_s {
                return diverged("qdot", i, self.qdot[i]);
            }
        }
        if let Some(i) = self.theta.iter().position(|v| !v.is_finite()) {
            return diverged("motor_angles", i, self.theta[i]);
        }
        let f = &self.f_t;
        if let Some(i) = f.iter().position(|v| !v.is_finite() || *v > self.failure.hard_tendon_force_n) {
            return diverged("tendon_forces", i, f[i]);
        }
        let p = self.world.bodies[self.handles.object].translation();
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return diverged("object_position", 0, p.x);
        }
        Ok(())
    }
}

fn check_finite(field: &str, v: [f64; 3]) -> Result<(), CoreError> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(x) => Err(CoreError::InvalidParameter {
            field: field.into(),
            value: x.to_string(),
            reason: "must be finite".into(),
        }),
        None => Ok(()),
    }
}

impl Plant for RapierPlant {
    fn measure(&self) -> Measurement {
        Measurement {
            q: self.q_meas.clone(),
            qdot: self.qdot.clone(),
            tendon_forces: self.f_t.clone(),
            motor_velocity: self.theta_dot.clone(),
            tip_force: self.contact.force_n,
        }
    }

    /// Copies into `out`'s vectors when their lengths match (every tick of a step): no allocation.
    fn measure_into(&self, out: &mut Measurement) {
        let fits = out.q.len() == self.q_meas.len()
            && out.qdot.len() == self.qdot.len()
            && out.tendon_forces.len() == self.f_t.len()
            && out.motor_velocity.len() == self.theta_dot.len();
        if !fits {
            *out = self.measure();
            return;
        }
        out.q.copy_from(&self.q_meas);
        out.qdot.copy_from(&self.qdot);
        out.tendon_forces.copy_from(&self.f_t);
        out.motor_velocity.copy_from(&self.theta_dot);
        out.tip_force = self.contact.force_n;
    }

    fn advance(&mut self, tau_m: &DVector<f64>, dt_s: f64, tick: u64) -> Result<(), CoreError> {
        tendon_core::error::check_input("tau_m", self.routing.tendons(), tau_m.as_slice())?;
        let h = dt_s / self.substeps as f64;
        for _ in 0..self.substeps {
            self.drive_step(tau_m, h);
            self.phase += 1;
            if self.phase == self.ticks_per_physics {
                // The physics step: the spring torques averaged over its drive steps.
                let n = self.phase as f64;
                let tau = self.tau_sum.map(|t| t / n);
                self.apply_joint_torques(&tau);
                if self.implicit_springs {
                    self.set_implicit_stiffness();
                }
                self.world.params.dt = h * n;
                self.world.step(&mut self.pipeline);
                self.read_joints();
                self.contact = sensing::tip_contact(&self.world, &self.handles);
                self.phase = 0;
                self.tau_sum = [0.0; 4];
            } else {
                // Between physics steps the joints move on along q̇ (their velocity is the
                // physics step's), so that the springs see the motion at the drive's rate.
                self.q_meas.axpy(h, &self.qdot, 1.0);
            }
            self.update_tendon_forces();
            self.time_s += h;
            self.check(tick)?;
        }
        Ok(())
    }
}

impl RapierPlant {
    /// One drive step of `h` [s]: the motors (33), then the spring torques into `tau_sum`.
    fn drive_step(&mut self, tau_m: &DVector<f64>, h: f64) {
        // The physics step's length: the spring forces are predicted to its end.
        let h_physics = h * self.ticks_per_physics as f64;
        // Motors (33), semi-implicit Euler, from the forces at the step's start (`f_t`).
        let motor = &self.actuation.motor;
        for i in 0..self.theta.len() {
            let acc = (tau_m[i] - self.f_t[i] * motor.pulley_radius_m) / motor.inertia_kgm2;
            self.theta_dot[i] += acc * h;
            self.theta[i] += self.theta_dot[i] * h;
        }
        // Spring forces with the new θ at the physics step's q, predicted to the end of the
        // physics step along its joint velocity: f + K(−R q̇ h). This semi-implicit spring
        // term keeps the stiff tendon–link mode (~140 Hz) well damped at a 1 ms step.
        let mut f_pred = std::mem::take(&mut self.f_pred);
        self.forces_into(&self.q, &mut f_pred);
        self.rq.gemv(h_physics, self.routing.matrix(), &self.qdot, 0.0);
        for (f, rq) in f_pred.iter_mut().zip(self.rq.iter()) {
            *f = if *f > 0.0 { (*f - self.actuation.spring.stiffness_at_force(*f) * rq).max(0.0) } else { 0.0 };
        }
        self.tau.gemv(1.0, self.routing.transpose(), &f_pred, 0.0); // (2)
        self.f_pred = f_pred;
        for (sum, t) in self.tau_sum.iter_mut().zip(self.tau.iter()) {
            *sum += t;
        }
    }

    /// Hands the tendons' joint stiffness K = Rᵀ diag(k) R at the current forces to the
    /// multibody (slack tendons have none), which makes the `−K R q̇ h` prediction of
    /// `drive_step` implicit: backward Euler for the tendon–link springs.
    fn set_implicit_stiffness(&mut self) {
        let spring = &self.actuation.spring;
        let r = self.routing.matrix();
        self.k_joint.fill(0.0);
        for (i, f) in self.f_t.iter().enumerate() {
            let k = if *f > 0.0 { spring.stiffness_at_force(*f) } else { 0.0 };
            let row = r.row(i);
            self.k_joint.ger(k, &row.transpose(), &row.transpose(), 1.0);
        }
        if let Some((mb, _)) = self.world.multibody_joints.get_mut(self.handles.joints[0]) {
            mb.set_implicit_stiffness(&self.k_joint);
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::episode_scene::PlantError;

    /// A plant whose routing radii differ from the nominal, at pretension.
    fn perturbed() -> (RapierPlant, Routing) {
        let nominal = SimParams::default();
        let p = PlantError { routing_radii_scale: [1.2, 0.8, 1.1, 0.9, 1.3], ..PlantError::default() }.apply(&nominal);
        let routing = p.core.routing().unwrap();
        let f_t0 = routing.positive_null_vector() * p.core.tension.pretension_n;
        (RapierPlant::new(&p, routing, &f_t0).unwrap(), nominal.core.routing().unwrap())
    }

    #[test]
    fn rapier_plant_torques_on_the_links_are_its_own_routing_transposed() {
        let (mut plant, nominal) = perturbed();
        assert_ne!(plant.routing().matrix(), nominal.matrix());
        // Unequal motor torques so that the tendon forces leave the null space.
        let r = plant.actuation.motor.pulley_radius_m;
        let tau_m = DVector::from_fn(plant.routing().tendons(), |i, _| (25.0 + 3.0 * i as f64) * r);
        plant.advance(&tau_m, 0.001, 0).unwrap();
        let tau = plant.routing().transpose() * &plant.f_pred;
        assert!((&plant.tau - &tau).amax() < 1e-12);
        // What rapier holds on the distal link (no child): its joint axis × τ₄.
        let applied = plant.world.bodies[plant.handles.links[3]].user_torque();
        let axis = sensing::joint_axis(&plant.world, &plant.handles, 3);
        // The axis is read after the step, the torque was set before it (~0.2 mrad apart).
        assert!(tau[3].abs() > 1e-6);
        assert!((applied - axis * tau[3]).length() < 1e-3 * tau[3].abs(), "{applied:?} vs {:?}", axis * tau[3]);
        let with_nominal = nominal.transpose() * &plant.f_pred;
        assert!((with_nominal[3] - tau[3]).abs() > 0.05 * tau[3].abs(), "the nominal R would apply another torque");
    }

    #[test]
    fn rapier_plant_object_force_persists_across_steps_and_is_replaced() {
        let (mut plant, _) = perturbed();
        plant.set_object_force([0.0, 0.0, 0.1]).unwrap();
        let tau_m = plant.f_t.map(|f| f * plant.actuation.motor.pulley_radius_m);
        for tick in 0..5 {
            plant.advance(&tau_m, 0.001, tick).unwrap();
            assert_eq!(plant.object_force(), [0.0, 0.0, 0.1], "rapier keeps user forces across steps");
        }
        plant.set_object_force([0.05, 0.0, 0.0]).unwrap();
        assert_eq!(plant.object_force(), [0.05, 0.0, 0.0]);
        plant.set_object_force([0.0; 3]).unwrap();
        assert_eq!(plant.object_force(), [0.0; 3]);
    }
}
