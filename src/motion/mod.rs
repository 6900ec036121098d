//! The motion layer: the one place `verify` and `sim` get their moves from.
//!
//! - [`profile`]: time parametrisation (time-optimal synchronised profiles, blended
//!   multi-waypoint paths, and the 3-4-5 quintic kept for comparison).
//! - [`path`]: continuous collision certification of joint-space segments and paths
//!   (the lever-arm step bound).
//! - [`planner`]: collision-free path planning in joint space when the direct move
//!   collides.
//!
//! The cell-aware IK, configuration choice and the cycle plan live beside them.

pub mod path;
pub mod planner;
pub mod profile;

pub use profile::{
    JointSample, LimitKind, MotionLimits, PathTrajectory, ProfileError, ProfileKind, PtpMove,
    QuinticMove, Synchronisation, Trajectory, point_to_point,
};
