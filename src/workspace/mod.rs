//! Workspace analysis: collision-checked joint sweeps, the reachability map, and the
//! boundary mesh of the reachable set.

mod grid;
mod mesh;

pub use grid::*;
pub use mesh::*;
