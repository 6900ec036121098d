//! Output writers: STL meshes, CSV tables, plots.

mod plots;
mod stl;

pub use plots::*;
pub use stl::*;
