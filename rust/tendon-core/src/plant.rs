//! The paper's simulated plant, Sect. V: motors (33), joints following quasi-statically in
//! free space (34) or clamped (35), tendon forces by (36). Also the `Plant` trait that every
//! plant of the project (this one and the rapier finger) implements.

use nalgebra::{DMatrix, DVector};

use crate::actuation::ActuationParams;
use crate::controller::Measurement;
use crate::error::{check_input, CoreError, Result};
use crate::kinematics::Kinematics;
use crate::laws::cartesian::endpoint_force;
use crate::routing::Routing;

/// Something driven by motor torques that can be measured.
pub trait Plant {
    /// The current readouts.
    fn measure(&self) -> Measurement;
    /// The current readouts into `out`, reusing its buffers where the plant can (a control
    /// loop calls this every tick: the default allocates like [`Self::measure`]).
    fn measure_into(&self, out: &mut Measurement) {
        *out = self.measure();
    }
    /// Advances by `dt_s` [s] with motor torques `tau_m` [N·m] held constant; `tick` is used
    /// in divergence errors.
    fn advance(&mut self, tau_m: &DVector<f64>, dt_s: f64, tick: u64) -> Result<()>;
}

/// Free space or all joints clamped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum PaperPlantKind {
    /// (34): τ = Rᵀf_t = 0, joints follow the motors quasi-statically.
    Free,
    /// (35): q = q_d, fixed at the clamp posture.
    Clamped,
}

/// State of the paper plant.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct PaperPlant {
    kind: PaperPlantKind,
    routing: Routing,
    kinematics: Kinematics,
    actuation: ActuationParams,
    q: DVector<f64>,
    qdot: DVector<f64>,
    theta: DVector<f64>,
    theta_dot: DVector<f64>,
    f_t: DVector<f64>,
}

impl PaperPlant {
    /// At rest at posture `q0` [rad] with tendon forces `f_t0` [N] (normally the pretension,
    /// which satisfies Rᵀf_t0 = 0, so the free plant starts torque-free as (34) assumes).
    pub fn new(
        kind: PaperPlantKind,
        routing: Routing,
        kinematics: Kinematics,
        actuation: ActuationParams,
        q0: DVector<f64>,
        f_t0: DVector<f64>,
    ) -> Result<Self> {
        check_input("q0", routing.joints(), q0.as_slice())?;
        check_input("f_t0", routing.tendons(), f_t0.as_slice())?;
        let (n, m) = (routing.joints(), routing.tendons());
        Ok(Self {
            kind,
            routing,
            kinematics,
            actuation,
            q: q0,
            qdot: DVector::zeros(n),
            theta: DVector::zeros(m),
            theta_dot: DVector::zeros(m),
            f_t: f_t0,
        })
    }

    /// Which plant.
    pub fn kind(&self) -> PaperPlantKind {
        self.kind
    }

    /// Joint angles [rad].
    pub fn q(&self) -> &DVector<f64> {
        &self.q
    }

    /// Motor angles θ [rad].
    pub fn motor_angles(&self) -> &DVector<f64> {
        &self.theta
    }

    /// Tendon forces f_t [N].
    pub fn tendon_forces(&self) -> &DVector<f64> {
        &self.f_t
    }

    fn stiffness(&self) -> DVector<f64> {
        self.f_t.map(|f| self.actuation.spring.stiffness_at_force(f))
    }
}

impl Plant for PaperPlant {
    fn measure(&self) -> Measurement {
        let tau = self.routing.transpose() * &self.f_t;
        let j = self.kinematics.jacobian_unchecked(&self.q);
        let tip_force = match self.kinematics.jacobian_pinv(&j) {
            Ok(jp) => endpoint_force(&jp, &tau), // (53)
            Err(_) => nalgebra::Vector3::zeros(),
        };
        Measurement {
            q: self.q.clone(),
            qdot: self.qdot.clone(),
            tendon_forces: self.f_t.clone(),
            motor_velocity: self.theta_dot.clone(),
            tip_force,
        }
    }

    fn advance(&mut self, tau_m: &DVector<f64>, dt_s: f64, tick: u64) -> Result<()> {
        check_input("tau_m", self.routing.tendons(), tau_m.as_slice())?;
        let r_m = self.actuation.motor.pulley_radius_m;
        // (33), semi-implicit Euler.
        let theta_ddot = self.actuation.motor_acceleration(tau_m, &self.f_t);
        self.theta_dot += theta_ddot * dt_s;
        let d_theta = &self.theta_dot * dt_s;
        self.theta += &d_theta;
        let k = self.stiffness();
        let du = &d_theta * r_m;
        let dq = match self.kind {
            // (34): Δq = (RᵀKR)⁻¹RᵀK R_m Δθ.
            PaperPlantKind::Free => {
                let rt_k: DMatrix<f64> = DMatrix::from_fn(self.routing.joints(), self.routing.tendons(), |i, j| {
                    self.routing.transpose()[(i, j)] * k[j]
                });
                let rtkr = &rt_k * self.routing.matrix();
                match rtkr.lu().solve(&(&rt_k * &du)) {
                    Some(dq) => dq,
                    None => return Err(CoreError::Diverged { quantity: "RtKR", index: 0, value: 0.0, tick }),
                }
            }
            // (35): q stays at q_d.
            PaperPlantKind::Clamped => DVector::zeros(self.routing.joints()),
        };
        // (36): Δf_t = K(R_mΔθ − RΔq).
        let dx = self.routing.matrix() * &dq;
        self.f_t += (du - dx).component_mul(&k);
        self.q += &dq;
        self.qdot = dq / dt_s;
        for (quantity, v) in [("q", &self.q), ("motor_angles", &self.theta), ("tendon_forces", &self.f_t)] {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(CoreError::Diverged { quantity, index, value: v[index], tick });
            }
        }
        Ok(())
    }
}
