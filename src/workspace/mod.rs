//! Workspace analysis: collision-checked joint sweeps, the reachability map, and the
//! boundary mesh of the reachable set.

mod grid;
mod mesh;
mod reach_map;
mod sweep;

pub use grid::*;
pub use mesh::*;
pub use reach_map::*;
pub use sweep::*;
