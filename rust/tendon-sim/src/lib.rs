//! # tendon-sim
//!
//! The tendon-driven index finger of the DLR David hand as a rapier multibody with real contacts
//! (fingertip pad, thumb pad, a free object on a withdrawable support), driven through simulated
//! motors and series-elastic tendons by tendon-core's decoupled controllers at 1 kHz.
#![warn(missing_docs)]
#![allow(rustdoc::broken_intra_doc_links)]

pub mod bodies;
pub mod convert;
pub mod episode_scene;
pub mod flat;
pub mod params;
pub mod rapier_plant;
pub mod render;
pub mod scene;
pub mod sensing;
pub mod sim;
pub mod snapshot;

pub use episode_scene::{EpisodeScene, PadPose, PlantError};
pub use params::{FailureParams, ObjectParams, ObjectShape, SceneParams, SimParams, TimingParams};
pub use rapier_plant::RapierPlant;
pub use sim::{AnyPlant, PlantKind, Readouts, Sim, Snapshot, StepOutput, TickTrace};
