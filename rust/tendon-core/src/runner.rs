//! The control loop over any [`Plant`]: measure → controller → motor torques → advance.

use crate::controller::{Command, Controller, Measurement, Targets};
use crate::error::Result;
use crate::plant::Plant;

/// One tick's readouts and command.
#[derive(Debug, Clone, PartialEq)]
pub struct TickRecord {
    /// Tick index (0-based) of this record.
    pub tick: u64,
    /// Time at the start of the tick [s].
    pub time_s: f64,
    /// Readouts the controller used.
    pub measurement: Measurement,
    /// What it commanded.
    pub command: Command,
}

/// A controller driving a plant at a fixed tick period.
#[derive(Debug, Clone)]
pub struct Runner<P: Plant> {
    /// The controller.
    pub controller: Controller,
    /// The plant.
    pub plant: P,
    dt_s: f64,
    tick: u64,
}

impl<P: Plant> Runner<P> {
    /// A runner with tick period `dt_s` [s].
    pub fn new(controller: Controller, plant: P, dt_s: f64) -> Self {
        Self { controller, plant, dt_s, tick: 0 }
    }

    /// Tick period [s].
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Ticks done.
    pub fn ticks(&self) -> u64 {
        self.tick
    }

    /// One tick with `targets` held.
    pub fn tick(&mut self, targets: &Targets) -> Result<TickRecord> {
        let measurement = self.plant.measure();
        let command = self.controller.compute(&measurement, targets, self.dt_s)?;
        self.plant.advance(&command.tau_m, self.dt_s, self.tick)?;
        let rec = TickRecord { tick: self.tick, time_s: self.tick as f64 * self.dt_s, measurement, command };
        self.tick += 1;
        Ok(rec)
    }

    /// `count` ticks with `targets` held; returns every record.
    pub fn run(&mut self, targets: &Targets, count: usize) -> Result<Vec<TickRecord>> {
        (0..count).map(|_| self.tick(targets)).collect()
    }
}
