//! The one place where rapier's glam types meet the core's nalgebra types.

use nalgebra::Vector3;
use rapier3d_f64::math::Vector;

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
