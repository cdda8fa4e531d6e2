//! One control tick: PD + filter → law → tension management (9) → inner impedance loop →
//! equal motor-torque scaling. Stateful only in the two filters.

use nalgebra::{DVector, Vector3};

use crate::actuation::ActuationParams;
use crate::error::{check_finite, check_input, CoreError, Result};
use crate::filter::LowPass;
use crate::kinematics::{Kinematics, JOINTS};
use crate::laws::cartesian::{cartesian_command, CartesianOutput, CartesianTerms};
use crate::laws::{
    cartesian_pd, joint_command, joint_pd, CartesianGains, CartesianLaw, JointGains, JointLaw, NullspaceReference,
};
use crate::params::Params;
use crate::routing::Routing;
use crate::tension::{scale_motor_torques, TensionManager};

/// A law of either family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Law {
    /// Joint space (targets q_d, q̇_d, τ_d).
    Joint(JointLaw),
    /// Endpoint space (targets x_d, ẋ_d, f_d).
    Cartesian(CartesianLaw),
}

/// Joint-space targets.
#[derive(Debug, Clone, PartialEq)]
pub struct JointTargets {
    /// q_d [rad].
    pub q_d: DVector<f64>,
    /// q̇_d [rad/s].
    pub qdot_d: DVector<f64>,
    /// τ_d [N·m].
    pub tau_d: DVector<f64>,
}

impl JointTargets {
    /// Position targets with zero velocity and torque.
    pub fn position(q_d: DVector<f64>) -> Self {
        let n = q_d.len();
        Self { q_d, qdot_d: DVector::zeros(n), tau_d: DVector::zeros(n) }
    }
}

/// Endpoint targets in the palm frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartesianTargets {
    /// x_d [m].
    pub x_d: Vector3<f64>,
    /// ẋ_d [m/s].
    pub xdot_d: Vector3<f64>,
    /// f_d, the force the fingertip exerts on the object [N].
    pub f_d: Vector3<f64>,
}

/// Targets of either family.
#[derive(Debug, Clone, PartialEq)]
pub enum Targets {
    /// For joint laws.
    Joint(JointTargets),
    /// For Cartesian laws.
    Cartesian(CartesianTargets),
}

impl Targets {
    /// Targets of `law`'s family from flat SI values: Cartesian x_d, ẋ_d, f_d (9); joint q_d,
    /// q̇_d, τ_d (12, n = 4).
    pub fn from_flat(law: Law, v: &[f64]) -> Result<Self> {
        match law {
            Law::Cartesian(_) => {
                crate::error::check_len("targets", 9, v.len())?;
                Ok(Self::Cartesian(CartesianTargets {
                    x_d: Vector3::new(v[0], v[1], v[2]),
                    xdot_d: Vector3::new(v[3], v[4], v[5]),
                    f_d: Vector3::new(v[6], v[7], v[8]),
                }))
            }
            Law::Joint(_) => {
                let n = JOINTS;
                crate::error::check_len("targets", 3 * n, v.len())?;
                Ok(Self::Joint(JointTargets {
                    q_d: DVector::from_column_slice(&v[..n]),
                    qdot_d: DVector::from_column_slice(&v[n..2 * n]),
                    tau_d: DVector::from_column_slice(&v[2 * n..]),
                }))
            }
        }
    }
}

/// What the controller reads each tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Joint angles q [rad].
    pub q: DVector<f64>,
    /// Joint velocities q̇ [rad/s].
    pub qdot: DVector<f64>,
    /// Tendon forces f_t [N].
    pub tendon_forces: DVector<f64>,
    /// Motor velocities θ̇ [rad/s].
    pub motor_velocity: DVector<f64>,
    /// Measured endpoint force f (exerted by the fingertip) [N].
    pub tip_force: Vector3<f64>,
}

/// The output of one tick.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Command {
    /// τ_c, the generalised command fed to (9) [N·m].
    pub tau_c: DVector<f64>,
    /// Desired tendon forces f_td [N].
    pub f_td: DVector<f64>,
    /// Motor torques τ_m after scaling [N·m].
    pub tau_m: DVector<f64>,
    /// No in-range f_td realises τ_c (tension management compromised).
    pub tension_saturated: bool,
    /// Motor torques were scaled down into [−τ_max, τ_max].
    pub torque_scaled: bool,
    /// Endpoint position x(q) [m].
    pub tip_position: Vector3<f64>,
    /// Endpoint velocity J q̇ [m/s].
    pub tip_velocity: Vector3<f64>,
}

/// The decoupled controller with its inner loop.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Controller {
    law: Law,
    routing: Routing,
    kinematics: Kinematics,
    tension: TensionManager,
    actuation: ActuationParams,
    joint_gains: JointGains,
    cartesian_gains: CartesianGains,
    joint_filter: LowPass,
    cartesian_filter: LowPass,
}

impl Controller {
    /// Validates `params` and builds the controller for `law`.
    pub fn new(params: &Params, law: Law) -> Result<Self> {
        params.validate()?;
        let routing = params.routing()?;
        Ok(Self::from_parts(routing, params, law))
    }

    /// Builds from an already validated routing and parameters.
    pub fn from_parts(routing: Routing, params: &Params, law: Law) -> Self {
        let n = routing.joints();
        Self {
            law,
            tension: TensionManager::new(&routing, params.tension),
            kinematics: Kinematics::new(params.geometry),
            actuation: params.actuation,
            joint_gains: params.joint,
            cartesian_gains: params.cartesian,
            joint_filter: LowPass::new(n, params.joint.filter_time_constant_s),
            cartesian_filter: LowPass::new(3, params.cartesian.filter_time_constant_s),
            routing,
        }
    }

    /// The law.
    pub fn law(&self) -> Law {
        self.law
    }

    /// Switches the law (filters are kept).
    pub fn set_law(&mut self, law: Law) {
        self.law = law;
    }

    /// Sets the Cartesian stiffness kcp of eq. (27) [N/m] (a variable-impedance action); the
    /// filter state is kept, the other gains are unchanged.
    pub fn set_cartesian_stiffness(&mut self, kcp_n_per_m: f64) -> Result<()> {
        if !(kcp_n_per_m.is_finite() && kcp_n_per_m >= 0.0) {
            return Err(CoreError::InvalidParameter {
                field: "cartesian.kcp_n_per_m".into(),
                value: kcp_n_per_m.to_string(),
                reason: "must be finite and >= 0".into(),
            });
        }
        self.cartesian_gains.kcp_n_per_m = kcp_n_per_m;
        Ok(())
    }

    /// The Cartesian gains in use (eq. 27 and the law's).
    pub fn cartesian_gains(&self) -> &CartesianGains {
        &self.cartesian_gains
    }

    /// The routing.
    pub fn routing(&self) -> &Routing {
        &self.routing
    }

    /// The kinematics.
    pub fn kinematics(&self) -> &Kinematics {
        &self.kinematics
    }

    /// The tension manager.
    pub fn tension(&self) -> &TensionManager {
        &self.tension
    }

    /// Actuation parameters.
    pub fn actuation(&self) -> &ActuationParams {
        &self.actuation
    }

    /// Clears the PD filters.
    pub fn reset(&mut self) {
        self.joint_filter.reset();
        self.cartesian_filter.reset();
    }

    /// Checks a measurement's shape and values.
    pub fn check_measurement(&self, m: &Measurement) -> Result<()> {
        let (n, t) = (self.routing.joints(), self.routing.tendons());
        check_input("q", n, m.q.as_slice())?;
        check_input("qdot", n, m.qdot.as_slice())?;
        check_input("tendon_forces", t, m.tendon_forces.as_slice())?;
        check_input("motor_velocity", t, m.motor_velocity.as_slice())?;
        check_finite("tip_force", m.tip_force.as_slice())
    }

    /// Checks targets against the law's family and their values.
    pub fn check_targets(&self, targets: &Targets) -> Result<()> {
        let n = self.routing.joints();
        match (self.law, targets) {
            (Law::Joint(_), Targets::Joint(t)) => {
                check_input("q_d", n, t.q_d.as_slice())?;
                check_input("qdot_d", n, t.qdot_d.as_slice())?;
                check_input("tau_d", n, t.tau_d.as_slice())
            }
            (Law::Cartesian(_), Targets::Cartesian(t)) => {
                check_finite("x_d", t.x_d.as_slice())?;
                check_finite("xdot_d", t.xdot_d.as_slice())?;
                check_finite("f_d", t.f_d.as_slice())
            }
            (Law::Joint(_), Targets::Cartesian(_)) => {
                Err(CoreError::TargetMismatch { law: "joint", targets: "Cartesian" })
            }
            (Law::Cartesian(_), Targets::Joint(_)) => {
                Err(CoreError::TargetMismatch { law: "Cartesian", targets: "joint" })
            }
        }
    }

    /// One control tick of period `dt_s` [s]: inputs are checked, then the command computed.
    pub fn compute(&mut self, m: &Measurement, targets: &Targets, dt_s: f64) -> Result<Command> {
        self.check_measurement(m)?;
        self.check_targets(targets)?;
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(CoreError::InvalidParameter {
                field: "dt_s".into(),
                value: dt_s.to_string(),
                reason: "must be finite and > 0".into(),
            });
        }
        if self.routing.joints() != JOINTS {
            return Err(CoreError::DimensionMismatch {
                quantity: "routing columns",
                expected: JOINTS,
                got: self.routing.joints(),
            });
        }
        let tau = self.routing.transpose() * &m.tendon_forces;
        let x = self.kinematics.forward_unchecked(&m.q);
        let j = self.kinematics.jacobian_unchecked(&m.q);
        let xdot = &j * &m.qdot;
        let (tau_c, base) = match (self.law, targets) {
            (Law::Joint(law), Targets::Joint(t)) => {
                let g = &self.joint_gains;
                let raw = joint_pd(g.kp_nm_per_rad, g.kd_nms_per_rad, &t.q_d, &m.q, &t.qdot_d, &m.qdot);
                let tau_dq = self.joint_filter.update(&raw, dt_s); // (14), filtered
                (joint_command(law, &self.routing, g.alpha_per_m2, &t.tau_d, tau_dq, &tau), None)
            }
            (Law::Cartesian(law), Targets::Cartesian(t)) => {
                let g = &self.cartesian_gains;
                let raw = cartesian_pd(g.kcp_n_per_m, g.kcd_ns_per_m, &t.x_d, &x, &t.xdot_d, &xdot);
                let f_dx_vec = self.cartesian_filter.update(&DVector::from_column_slice(raw.as_slice()), dt_s);
                let f_dx = Vector3::new(f_dx_vec[0], f_dx_vec[1], f_dx_vec[2]); // (27), filtered
                let j_pinv = self.kinematics.jacobian_pinv(&j)?;
                let q_d = match g.nullspace_reference {
                    NullspaceReference::Posture => DVector::from_column_slice(&g.nullspace_posture_rad),
                    NullspaceReference::PseudoInverse => &j_pinv * t.x_d,
                };
                let terms = CartesianTerms {
                    j: &j,
                    j_pinv: &j_pinv,
                    f_d: &t.f_d,
                    f_dx: &f_dx,
                    f: &m.tip_force,
                    tau: &tau,
                    q: &m.q,
                    q_d: &q_d,
                };
                match cartesian_command(law, &self.routing, g, &terms) {
                    Some(CartesianOutput::Torque(tc)) => (tc, None),
                    Some(CartesianOutput::TendonForces(f)) => (self.routing.transpose() * &f, Some(f)),
                    None => return Err(CoreError::NonFinite { quantity: "force_map_pinv", index: 0, value: f64::NAN }),
                }
            }
            _ => unreachable_mismatch()?,
        };
        let tension = match &base {
            None => self.tension.distribute(&tau_c)?,
            Some(g) => self.tension.distribute_base(g, &tau_c)?,
        };
        let mut tau_m = self.actuation.motor_torques(&tension.forces, &m.tendon_forces, &m.motor_velocity);
        let torque_scaled = scale_motor_torques(&mut tau_m, self.actuation.motor.torque_limit_nm);
        check_finite("tau_m", tau_m.as_slice())?;
        Ok(Command {
            tau_c,
            f_td: tension.forces,
            tau_m,
            tension_saturated: tension.saturated,
            torque_scaled,
            tip_position: x,
            tip_velocity: xdot,
        })
    }
}

/// `check_targets` rejects mismatches first; this keeps the match total without a panic.
fn unreachable_mismatch() -> Result<(DVector<f64>, Option<DVector<f64>>)> {
    Err(CoreError::TargetMismatch { law: "either", targets: "mismatched" })
}
