//! The pick-and-place simulation: a rapier world of the cell (conveyor, producer,
//! sensors, bins, UR arm under joint servos, vacuum or RG2 gripper), the seed's main
//! loop as a controller, and the sorting metrics.

mod trajectory;
mod world;

pub use trajectory::*;
pub use world::*;
