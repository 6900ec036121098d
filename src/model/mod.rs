//! The validated, immutable cell: robot, tool, conveyor, producer, camera, bins,
//! obstacles and targets. Built from [`crate::spec`] by [`crate::spec::load_cell_file`].

mod cell;
mod robot;

pub use cell::*;
pub use robot::*;
