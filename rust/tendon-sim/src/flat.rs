//! A flat `f64` layout of [`Readouts`], so that a foreign caller (the Python bindings, a batch)
//! receives one array per step and slices it by name. The layout is generated from the one
//! list in [`visit_readouts`]: names, sizes and the values written can never disagree.

use crate::sim::{Readouts, StepOutput};

/// Calls `f(name, values)` for every field of `r`, in layout order (flags as 0/1). This list is
/// the layout.
pub fn visit_readouts(r: &Readouts, mut f: impl FnMut(&'static str, &[f64])) {
    let b = |v: bool| [if v { 1.0 } else { 0.0 }];
    f("q", &r.q);
    f("qdot", &r.qdot);
    f("tendon_forces", &r.tendon_forces);
    f("joint_torques", &r.joint_torques);
    f("tip_position", &r.tip_position);
    f("tip_velocity", &r.tip_velocity);
    f("tip_force", &r.tip_force);
    f("tip_contact_point", &r.tip_contact_point);
    f("object_position", &r.object_position);
    f("object_orientation", &r.object_orientation);
    f("object_linear_velocity", &r.object_linear_velocity);
    f("object_angular_velocity", &r.object_angular_velocity);
    f("motor_angles", &r.motor_angles);
    f("motor_velocities", &r.motor_velocities);
    f("time_s", &[r.time_s]);
    f("in_contact", &b(r.in_contact));
    f("support_enabled", &b(r.support_enabled));
    f("tension_saturated", &b(r.tension_saturated));
    f("torque_scaled", &b(r.torque_scaled));
}

/// Readouts of a finger with `m` tendons, all zero (for layouts).
fn zeros(m: usize) -> Readouts {
    Readouts {
        time_s: 0.0,
        q: [0.0; 4],
        qdot: [0.0; 4],
        motor_angles: vec![0.0; m],
        motor_velocities: vec![0.0; m],
        tendon_forces: vec![0.0; m],
        joint_torques: [0.0; 4],
        tip_position: [0.0; 3],
        tip_velocity: [0.0; 3],
        tip_force: [0.0; 3],
        tip_contact_point: [0.0; 3],
        in_contact: false,
        object_position: [0.0; 3],
        object_orientation: [0.0; 4],
        object_linear_velocity: [0.0; 3],
        object_angular_velocity: [0.0; 3],
        support_enabled: false,
        tension_saturated: false,
        torque_scaled: false,
    }
}

/// Field names and sizes in layout order (m = tendons).
pub fn readout_fields(m: usize) -> Vec<(&'static str, usize)> {
    let mut fields = Vec::new();
    visit_readouts(&zeros(m), |name, v| fields.push((name, v.len())));
    fields
}

/// Total length of the flat readouts.
pub fn readout_len(m: usize) -> usize {
    readout_fields(m).iter().map(|(_, n)| n).sum()
}

/// Appends `r` in layout order.
pub fn write_readouts(r: &Readouts, out: &mut Vec<f64>) {
    visit_readouts(r, |_, v| out.extend_from_slice(v));
}

/// Names of the step summary entries, in order.
pub const STEP_FIELDS: [&str; 5] =
    ["ticks", "tension_saturated_ticks", "tendon_range_ticks", "torque_scaled_ticks", "peak_tendon_force_n"];

/// The step summary in [`STEP_FIELDS`] order.
pub fn step_summary(s: &StepOutput) -> [f64; 5] {
    [
        s.ticks as f64,
        s.tension_saturated_ticks as f64,
        s.tendon_range_ticks as f64,
        s.torque_scaled_ticks as f64,
        s.peak_tendon_force_n,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_length_matches_what_is_written() {
        let sim = crate::Sim::new(
            Default::default(),
            tendon_core::Law::Joint(tendon_core::JointLaw::Generic),
            crate::PlantKind::Rapier,
        )
        .unwrap();
        let mut v = Vec::new();
        write_readouts(&sim.readouts(), &mut v);
        assert_eq!(v.len(), readout_len(8));
        assert_eq!(&v[..4], &sim.readouts().q);
        let fields = readout_fields(8);
        assert_eq!(fields.iter().map(|(_, n)| n).sum::<usize>(), v.len());
    }
}
