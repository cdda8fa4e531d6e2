//! The one place where rapier's glam types meet the core's nalgebra types.

use nalgebra::Vector3;
use rapier3d_f64::math::Vector;
use tendon_core::CoreError;

/// glam → nalgebra.
pub fn to_na(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// nalgebra → glam.
pub fn to_glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// `[x, y, z]` → glam.
pub fn arr(v: [f64; 3]) -> Vector {
    Vector::new(v[0], v[1], v[2])
}

/// Positive-and-finite check naming the field.
pub fn check_positive(field: &str, value: f64) -> Result<(), CoreError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(crate::params::invalid(field, value, "must be finite and > 0"))
    }
}
