//! # tendon-core
//!
//! The mechanism and controllers of *Decoupled Control of Position and/or Force of Tendon
//! Driven Fingers* (Lange, Quere, Raffin) as a pure Rust crate: the routing matrix and its
//! pseudo-inverse identities, the finger's endpoint kinematics, every joint-space and
//! Cartesian law of the paper, tension management into [f_min, f_max], the motor/spring
//! actuation with an inner impedance loop, and the paper's own simulated plant.
//! Equation numbers in the docs refer to the paper.
//!
//! ```
//! use tendon_core::{Params, Routing};
//! let routing = Params::default().routing().unwrap();
//! // (38): R⁺R = I.
//! let eye = routing.pinv() * routing.matrix();
//! assert!((eye - nalgebra::DMatrix::<f64>::identity(4, 4)).amax() < 1e-12);
//! ```
#![warn(missing_docs)]
// Units are written in brackets ([m], [N·m]); they are not intra-doc links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod actuation;
pub mod check;
pub mod controller;
pub mod error;
pub mod experiments;
pub mod filter;
pub mod kinematics;
pub mod laws;
pub mod linalg;
pub mod lp;
pub mod params;
pub mod plant;
pub mod routing;
pub mod runner;
pub mod tension;

pub use actuation::{ActuationParams, ImpedanceParams, MotorParams, SpringModel, SpringParams};
pub use controller::{CartesianTargets, Command, Controller, JointTargets, Law, Measurement, Targets};
pub use error::{CoreError, Result};
pub use kinematics::{FingerGeometry, Kinematics, JOINTS};
pub use laws::{CartesianGains, CartesianLaw, JointGains, JointLaw, NullspaceReference};
pub use params::{Params, RoutingParams, RoutingPreset, DEFAULT_TOML};
pub use plant::{PaperPlant, PaperPlantKind, Plant};
pub use routing::{DavidRadii, Routing};
pub use runner::{Runner, TickRecord};
pub use tension::{TensionManager, TensionMode, TensionParams, TensionResult};
