//! # tendon-task
//!
//! The tasks above the physics of [`tendon_sim::Sim`]: what an episode is and how it is drawn
//! from a seed, what a policy observes and what the task rewards, when an episode succeeds or
//! ends, and the generic vector env that steps many of them.
//!
//! The boundary: tendon-sim simulates one world — the finger, its tendons and controllers, the
//! object and thumb pad, their contacts, sensing and rendering — for whatever scene it is told
//! to build, and knows nothing of episodes, seeds, rewards or threads. This crate decides the
//! scene of each episode (from a config and a seed), turns the sim's readouts into observations,
//! rewards and infos, and owns everything random and everything parallel (rayon, rand_distr).
//! Python only adapts a task to Gymnasium and SB3 (spaces from its layout, docs from its config).
//!
//! The shape follows envpool: a task ([`Task`]) has a config with every knob and its default, a
//! named observation layout and info record, and `reset`/`step`/`observe`; the generic
//! [`vector::VecEnv`] (threads, seeding, autoreset, time limit) works for any task, and
//! [`Episodic`] gives a single env the same seeding.
#![warn(missing_docs)]
#![allow(rustdoc::broken_intra_doc_links)]

pub mod config;
pub mod draw;
pub mod episode;
pub mod layout;
pub mod pinch;
pub mod privileged;
pub mod research;
pub mod rules;
pub mod sensors;
pub mod spec;
pub mod streams;
pub mod task;
pub mod tiers;
pub mod vector;

pub use config::{PinchConfig, PinchOptions};
pub use episode::{EpisodeConditions, PinchEpisode};
pub use layout::{Field, FieldSpec, InfoRecord, InfoValue, InfoVisitor, Layout, ObsSink};
pub use pinch::Pinch;
pub use research::{ActionScale, ResearchKind, ResearchSpec, ResearchStep};
pub use rules::PinchInfo;
pub use spec::{PinchSpec, MAX_ACTION_LEN, REWARD_TERMS, TARGET_ACTION_LEN};
pub use task::{Episodic, SaveTask, Task, Transition};
pub use vector::{AutoresetMode, StepBuffers, VecEnv};
