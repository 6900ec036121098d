//! # celldesign
//!
//! Design and certify robotic pick-and-place cells offline: UR kinematics with
//! closed-form IK, collision checking against the cell, workspace analysis, layout
//! verification, a synthetic camera with the seed project's vision pipeline, and a
//! physics simulation of the whole sorting cell.
//!
//! Frames follow the `a_from_b` convention (see [`math`]); units are SI with suffixes
//! on bare scalars (`tol_m`, `speed_rad_s`).
#![warn(missing_docs)]

pub mod cli;
pub mod collision;
pub mod fuzz;
pub mod kinematics;
pub mod math;
pub mod model;
pub mod motion;
pub mod optimize;
pub mod payload;
pub mod report;
pub mod robot_desc;
pub mod scene3d;
pub mod sim;
pub mod spec;
pub mod text;
pub mod tolerance;
pub mod verify;
pub mod vision;
pub mod workspace;
