//! Watching a run: a callback the step loop calls every `every_s` of simulated time
//! with what a viewer needs (time, joints, cube poses and states, counts). Recording a
//! video or a glTF animation uses it; the controller never sees it.

use crate::math::{Iso3, Joints};
use crate::model::PartColor;

pub use super::accounting::CubeStatus;

/// One cube as the watcher sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubeView {
    /// Index in production order.
    pub id: usize,
    /// Its colour.
    pub color: PartColor,
    /// Its pose, `world_from_cube`.
    pub world_from_cube: Iso3,
    /// Its state in the cube books.
    pub status: CubeStatus,
}

/// The simulation at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct SimFrame {
    /// Simulated time (s).
    pub time_s: f64,
    /// Simulated joint positions (rad).
    pub q: Joints,
    /// Every cube produced so far.
    pub cubes: Vec<CubeView>,
    /// Cubes produced so far.
    pub produced: usize,
    /// Cubes in the bin of their colour.
    pub sorted: usize,
    /// Cubes in the gripper.
    pub in_gripper: usize,
}

impl SimFrame {
    /// Counts of a list of cubes by state: `(sorted, in_gripper)`, with `bin_color`
    /// giving each bin's colour. The same rules as the run's report.
    pub fn count(
        cubes: &[CubeView],
        bin_color: impl Fn(usize) -> Option<PartColor>,
    ) -> (usize, usize) {
        let mut sorted = 0;
        let mut held = 0;
        for c in cubes {
            match c.status {
                CubeStatus::InBin(b) if bin_color(b) == Some(c.color) => sorted += 1,
                CubeStatus::Grasped => held += 1,
                _ => {}
            }
        }
        (sorted, held)
    }
}

/// A watcher: called with a [`SimFrame`] after every step whose index is a multiple of
/// `round(every_s / dt)` (at least every step).
pub struct Watch<'a> {
    /// Simulated time between two calls (s).
    pub every_s: f64,
    /// The callback.
    pub on_frame: &'a mut dyn FnMut(&SimFrame),
}
