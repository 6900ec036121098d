//! The motion layer: the one place `verify` and `sim` get their moves from.
//!
//! - [`ik`]: the cell-aware IK ([`CellIk`]): every analytic solution of a world pose,
//!   every in-limit 2π-equivalent, the collision filter, the nearest solution on a
//!   branch.
//! - [`config`]: the configuration of every cycle target, chosen jointly for the whole
//!   cycle.
//! - [`moves`]: one move of the cycle ([`CycleMove`]: method, trajectory, certificate)
//!   and the cell's timing ([`Timing`]).
//! - [`blend`]: the blends through the pick approach ([`CycleBlend`]).
//! - [`cycle`]: the certified cycle ([`CyclePlan`]): every move planned, timed and
//!   certified on the path it follows; what `verify` reports.
//! - [`profile`]: time parametrisation (time-optimal synchronised profiles, blended
//!   multi-waypoint paths, and the 3-4-5 quintic kept for comparison).
//! - [`path`]: continuous collision certification of joint-space segments and paths
//!   (the lever-arm step bound).
//! - [`id`]: the ids of the cycle's targets and moves ([`TargetId`], [`MoveId`],
//!   [`BlendId`]), shared with `verify`, the simulation and the reports.
//! - [`planner`]: collision-free path planning in joint space when the direct move
//!   collides.

pub mod blend;
pub mod carry;
pub mod config;
pub mod cycle;
mod error;
pub mod id;
pub mod ik;
pub mod moves;
pub mod path;
pub mod planner;
pub mod profile;

pub use blend::{BlendRejection, CycleBlend, PICK_SIDE_OVERLAP, RejectedBlend};
pub use carry::{Carry, Load, lift_trim_m};
pub use config::{
    CycleConfigs, CycleTargets, MAX_PATH_TRIES, TIE_S, choose_configs, landed_branch, seed_branch,
    seed_pose_world,
};
pub use cycle::{CyclePlan, Leg, PLAN_SEED};
pub use error::MotionError;
pub use id::{BlendId, IdError, MoveId, TargetId};
pub use ik::{CellIk, Config, joint_dist_rad};
pub use moves::{CycleMove, MoveKind, MoveMethod, Timing};
pub use path::{
    CheckSpec, ContactPair, Located, PathAt, SegmentCheck, cartesian_bound_m, certify_polyline,
    certify_polyline_within, certify_segment, certify_timed, joint_length_rad, lever_arms_m,
    segment_free, segment_intervals, segment_sample,
};
pub use planner::{
    CHECKS_PER_MS, EXTEND_M, NoPathReason, PlanBudget, PlanOutcome, PlanRequest, PlanStats,
    SHORTCUT_ATTEMPTS, plan, plan_with_stats,
};
pub use profile::{
    JointSample, LimitKind, MotionLimits, PathTrajectory, ProfileError, PtpMove, QuinticMove,
    Synchronisation, Trajectory, point_to_point,
};
