//! Workspace analysis: collision-checked joint sweeps, the reachability map, the
//! boundary mesh of the reachable set, and the comparison of two maps.

mod compare;
mod grid;
mod mesh;
mod reach_map;
mod sweep;

pub use compare::*;
pub use grid::*;
pub use mesh::*;
pub use reach_map::*;
pub use sweep::*;
