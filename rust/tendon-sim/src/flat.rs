//! A flat `f64` layout of [`Readouts`], so that a foreign caller (the Python bindings, a batch)
//! receives one array per step and slices it by name. The layout depends only on the number
//! of tendons m.

use crate::sim::{Readouts, StepOutput};

/// Field names and sizes in layout order (m = tendons).
pub fn readout_fields(m: usize) -> Vec<(&'static str, usize)> {
    vec![
        ("q", 4),
        ("qdot", 4),
        ("tendon_forces", m),
        ("joint_torques", 4),
        ("tip_position", 3),
        ("tip_velocity", 3),
        ("tip_force", 3),
        ("tip_contact_point", 3),
        ("object_position", 3),
        ("object_orientation", 4),
        ("object_linear_velocity", 3),
        ("object_angular_velocity", 3),
        ("motor_angles", m),
        ("motor_velocities", m),
        ("time_s", 1),
        ("in_contact", 1),
        ("support_enabled", 1),
        ("tension_saturated", 1),
        ("torque_scaled", 1),
    ]
}

/// Total length of the flat readouts.
pub fn readout_len(m: usize) -> usize {
    readout_fields(m).iter().map(|(_, n)| n).sum()
}

/// Calls `f` with every value of `r` in layout order (flags as 0/1).
pub fn for_each_readout(r: &Readouts, mut f: impl FnMut(f64)) {
    let b = |v: bool| if v { 1.0 } else { 0.0 };
    let parts: [&[f64]; 14] = [
        &r.q,
        &r.qdot,
        &r.tendon_forces,
        &r.joint_torques,
        &r.tip_position,
        &r.tip_velocity,
        &r.tip_force,
        &r.tip_contact_point,
        &r.object_position,
        &r.object_orientation,
        &r.object_linear_velocity,
        &r.object_angular_velocity,
        &r.motor_angles,
        &r.motor_velocities,
    ];
    for part in parts {
        part.iter().for_each(|v| f(*v));
    }
    for v in [r.time_s, b(r.in_contact), b(r.support_enabled), b(r.tension_saturated), b(r.torque_scaled)] {
        f(v);
    }
}

/// Appends `r` in layout order.
pub fn write_readouts(r: &Readouts, out: &mut Vec<f64>) {
    for_each_readout(r, |v| out.push(v));
}

/// Writes `r` into `out` (of length [`readout_len`]) in layout order.
pub fn write_readouts_into(r: &Readouts, out: &mut [f64]) {
    let mut it = out.iter_mut();
    for_each_readout(r, |v| {
        if let Some(slot) = it.next() {
            *slot = v;
        }
    });
}

/// Names of the step summary entries, in order.
pub const STEP_FIELDS: [&str; 5] = ["ticks", "tension_saturated_ticks", "tendon_range_ticks", "torque_scaled_ticks", "peak_tendon_force_n"];

/// The step summary in [`STEP_FIELDS`] order.
pub fn step_summary(s: &StepOutput) -> [f64; 5] {
    [s.ticks as f64, s.tension_saturated_ticks as f64, s.tendon_range_ticks as f64, s.torque_scaled_ticks as f64, s.peak_tendon_force_n]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_length_matches_what_is_written() {
        let sim = crate::Sim::new(Default::default(), Default::default(), tendon_core::Law::Joint(tendon_core::JointLaw::Generic), crate::PlantKind::Rapier).unwrap();
        let mut v = Vec::new();
        write_readouts(&sim.readouts(), &mut v);
        assert_eq!(v.len(), readout_len(8));
        assert_eq!(&v[..4], &sim.readouts().q);
    }
}
