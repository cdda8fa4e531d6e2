//! A scripted pinch on the Cartesian interface: close onto the object, then hold x_d at the
//! contact and press with f_d along the pad normal (the paper's use of (31): "x_d is set to x
//! as soon as a stiff contact with friction is realized"), reading the simulation's true state. The
//! task's deployable scripted grasp is Python's `tendon_env.scripted.ScriptedPinch`, which reads
//! only the observation.

use nalgebra::Vector3;
use tendon_core::{CartesianTargets, CoreError, Targets};

use tendon_sim::Sim;

/// Phase of the scripted pinch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PinchPhase {
    /// Moving towards a point just inside the object's top face.
    Approach,
    /// In contact: x_d frozen at the contact, f_d applied.
    Hold,
}

/// State of the scripted pinch.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptedPinch {
    /// Grip force along −z (into the thumb pad) [N].
    pub grip_force_n: f64,
    /// Current targets.
    pub targets: CartesianTargets,
    /// Phase.
    pub phase: PinchPhase,
}

impl ScriptedPinch {
    /// Starts above the object of `sim`'s current episode.
    pub fn new(sim: &Sim, grip_force_n: f64) -> Self {
        let r = sim.readouts();
        let p = sim.params();
        let top =
            r.object_position[2] + tendon_sim::scene::object_half_height(p.scene.object.shape, p.scene.object.size_m);
        let x_d = Vector3::new(r.object_position[0], r.object_position[1], top + p.scene.tip_pad_radius_m - 0.002);
        Self {
            grip_force_n,
            targets: CartesianTargets { x_d, xdot_d: Vector3::zeros(), f_d: Vector3::zeros() },
            phase: PinchPhase::Approach,
        }
    }

    /// Updates the targets from the readouts; returns them.
    pub fn update(&mut self, sim: &Sim) -> Targets {
        let r = sim.readouts();
        if self.phase == PinchPhase::Approach && r.in_contact && r.tip_force[2] < -0.3 {
            self.phase = PinchPhase::Hold;
            self.targets.x_d = Vector3::from(r.tip_position);
            self.targets.f_d = Vector3::new(0.0, 0.0, -self.grip_force_n);
        }
        Targets::Cartesian(self.targets)
    }

    /// Runs `steps` policy steps, withdrawing the support at step `withdraw_at`.
    pub fn run(&mut self, sim: &mut Sim, steps: usize, withdraw_at: usize) -> Result<(), CoreError> {
        for s in 0..steps {
            if s == withdraw_at {
                sim.set_support(false);
            }
            let t = self.update(sim);
            sim.step(&t)?;
        }
        Ok(())
    }
}
