//! The control laws of the paper as pure functions from (parameters, state, targets) to the
//! generalised command τ_c that (9) turns into tendon forces — or, for (24), directly to a base
//! tendon-force vector. Laws are selected by name ([`JointLaw`], [`CartesianLaw`] implement
//! `FromStr`).

pub mod cartesian;
pub mod joint;

pub use cartesian::{CartesianGains, CartesianLaw, CartesianTerms, NullspaceReference};
pub use joint::{joint_command, JointGains, JointLaw};

use nalgebra::{DVector, Vector3};

/// PD law (14): τ_dq = K_P(q_d − q) + K_D(q̇_d − q̇) with scalar gains K = k·I [N·m].
pub fn joint_pd(
    kp: f64,
    kd: f64,
    q_d: &DVector<f64>,
    q: &DVector<f64>,
    qdot_d: &DVector<f64>,
    qdot: &DVector<f64>,
) -> DVector<f64> {
    (q_d - q) * kp + (qdot_d - qdot) * kd
}

/// Cartesian PD law (27): f_dx = K_CP(x_d − x) + K_CD(ẋ_d − ẋ) [N].
pub fn cartesian_pd(
    kcp: f64,
    kcd: f64,
    x_d: &Vector3<f64>,
    x: &Vector3<f64>,
    xdot_d: &Vector3<f64>,
    xdot: &Vector3<f64>,
) -> Vector3<f64> {
    (x_d - x) * kcp + (xdot_d - xdot) * kcd
}

/// Defines a name enum with `FromStr`, `as_str` and the list of names.
macro_rules! named_enum {
    ($(#[$meta:meta])* $name:ident, $kind:literal, { $($(#[$vmeta:meta])* $variant:ident => $text:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum $name { $($(#[$vmeta])* $variant),+ }

        impl $name {
            /// Every accepted name, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$($text),+];
            /// Every variant, in declaration order.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];
            /// The name of this variant.
            pub fn as_str(self) -> &'static str {
                match self { $($name::$variant => $text),+ }
            }
        }

        impl std::str::FromStr for $name {
            type Err = $crate::error::CoreError;
            fn from_str(s: &str) -> ::std::result::Result<Self, Self::Err> {
                match s {
                    $($text => Ok($name::$variant),)+
                    _ => Err($crate::error::CoreError::UnknownName { kind: $kind, name: s.to_string(), expected: Self::NAMES }),
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result { f.write_str(self.as_str()) }
        }
    };
}
pub(crate) use named_enum;
