//! Output writers: STL meshes, PLY point clouds, CSV tables, plots, the simulation
//! video, the HTML verify report.

mod html;
mod plots;
mod ply;
mod stl;
mod video;

pub use html::*;
pub use plots::*;
pub use ply::*;
pub use stl::*;
pub use video::*;
