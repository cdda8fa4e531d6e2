//! # tendon-fixtures
//!
//! What the tests and benchmarks of the workspace share and the libraries do not ship (this
//! crate is not published): a scripted pinch on the raw simulation and the checks of the
//! actuation limits (motor torques in [−3, 3] N·m, tendon forces in [12, 100] N) on every tick.
// Fixtures fail loudly: a panic here is a failed test.
#![allow(clippy::expect_used, clippy::panic)]

pub mod limits;
pub mod scripted;

pub use scripted::{PinchPhase, ScriptedPinch};
