//! Output writers: STL meshes, PLY point clouds, CSV tables, plots.

mod plots;
mod ply;
mod stl;

pub use plots::*;
pub use ply::*;
pub use stl::*;
