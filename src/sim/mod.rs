//! The pick-and-place simulation: a rapier world of the cell (conveyor, producer,
//! sensors, bins, UR arm under joint servos, vacuum or RG2 gripper), the seed's main
//! loop as a controller, and the sorting metrics.
//!
//! Entry points: [`simulate`] (default perception and IK) and [`simulate_with`] (plug in
//! a [`Perception`]). `verify`'s simulation stage judges one run against the cell's
//! thresholds. [`RunsSummary`] sums up several runs.

mod accounting;
mod controller;
mod events;
mod observer;
mod options;
mod perception;
mod producer;
mod report;
mod run;
mod summary;
mod topview;
mod trajectory;
mod watch;
mod world;

pub use controller::{BinFilled, drop_offset_m, drop_pattern_len, release_cells};
pub use observer::MAX_CONTACT_EVENTS;
pub use options::*;
pub use perception::*;
pub use producer::*;
pub use report::*;
pub use run::*;
pub use summary::*;
pub use topview::render_top_view;
pub use trajectory::*;
pub use watch::{CubeStatus, CubeView, SimFrame, Watch};
pub use world::*;

use crate::model::Cell;

/// The perception the simulation uses by default: the camera pipeline.
pub fn default_perception(cell: &Cell) -> Result<Box<dyn Perception>, SimError> {
    Ok(Box::new(CameraPerception::new(cell)?))
}
