//! What a run is given and what it returns: [`SimOptions`], [`SimRun`] with its
//! [`MotionTrace`] and [`PickFrames`], [`SimError`], and [`cell_with_gripper`]. Shared by
//! the entry points ([`super::run`]) and the controller ([`super::controller`]).

use crate::kinematics::Branch;
use crate::math::{Iso3, Joints};
use crate::model::{Cell, GripperKind};

use super::report::{SimReport, UncertifiedMotion};

/// Why a simulation cannot run.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The robot's DH table is not a UR-type arm the analytic IK handles.
    #[error("the analytic IK does not support this robot's DH table")]
    UnsupportedRobot,
    /// A fixed target of the cycle has no IK solution.
    #[error("the {target} pose is unreachable: no IK solution within the joint limits")]
    Unreachable {
        /// Which target (`wait`, a bin id).
        target: String,
    },
    /// The camera pipeline cannot be set up for the cell.
    #[error("the camera pipeline cannot be set up")]
    Vision(#[from] crate::vision::VisionError),
    /// The cell cannot be turned into collision geometry.
    #[error("the cell's collision model cannot be built")]
    Collision(#[from] crate::collision::CollisionError),
    /// A duration that is not a positive finite number.
    #[error("the simulated duration must be positive and finite, got {duration_s} s")]
    BadDuration {
        /// The value given.
        duration_s: f64,
    },
}

/// The cell with its tool switched to `kind`. The cell's own tool when it already is
/// that gripper; otherwise the loader's defaults for it ([`GripperKind::defaults`]: body,
/// TCP straight along the tool axis, actuation time); the other `[tool]` values (stroke,
/// force, cup) are the cell's.
pub fn cell_with_gripper(cell: &Cell, kind: GripperKind) -> Cell {
    let mut c = cell.clone();
    if c.tool.gripper.kind == kind {
        return c;
    }
    let d = kind.defaults();
    let g = &mut c.tool.gripper;
    g.kind = kind;
    g.body_length_m = d.body_length_m;
    g.body_radius_m = d.body_radius_m;
    g.actuation_time_s = d.actuation_time_s;
    c.tool.flange_from_tcp = Iso3::translation(0.0, 0.0, d.tcp_z_m);
    c
}

/// Options of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Which gripper.
    pub gripper: GripperKind,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// Producer seed.
    pub seed: u64,
    /// Error added to every detected yaw (rad): fault injection for the RG2, on top
    /// of the cell's `[faults] rg2_yaw_error`.
    pub yaw_error_rad: f64,
    /// Keep the camera frame and a top view of the cell at each pick.
    pub keep_frames: bool,
    /// Benchmarks only: leave the arm's housings out of the physics world (cubes pass
    /// through the arm; the observer still runs the collision model), to measure the
    /// colliders' cost (`benches/sim.rs`). Not a user option: a run without them
    /// certifies nothing.
    #[doc(hidden)]
    pub without_arm_colliders: bool,
}

impl SimOptions {
    /// The cell's gripper and duration, seed 0.
    pub fn for_cell(cell: &Cell) -> Self {
        Self {
            gripper: cell.tool.gripper.kind,
            duration_s: cell.sim.duration_s,
            seed: 0,
            yaw_error_rad: 0.0,
            keep_frames: false,
            without_arm_colliders: false,
        }
    }
}

/// Images kept at one pick (`--frames`).
#[derive(Clone, Debug)]
pub struct PickFrames {
    /// Simulated time of the pick (s).
    pub time_s: f64,
    /// The camera frame perception processed, when it renders one.
    pub camera: Option<image::RgbImage>,
    /// A top view of the cell.
    pub top_view: image::RgbImage,
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct SimRun {
    /// The measurements.
    pub report: SimReport,
    /// Images per pick, when asked for.
    pub frames: Vec<PickFrames>,
    /// The motion the controller executed, against the certified cycle.
    pub motion: MotionTrace,
}

/// What the controller commanded, for comparison with the certified cycle
/// ([`crate::motion::CyclePlan`], the plan `verify` certifies).
#[derive(Clone, Debug, PartialEq)]
pub struct MotionTrace {
    /// The certified cycle's branch (`None` when no single branch serves every target).
    pub branch: Option<Branch>,
    /// The certified pick approach (rad).
    pub pick_approach: Joints,
    /// The certified pick (rad).
    pub pick: Joints,
    /// Per pick cycle: the pre-grasp (above the detected cube) and grasp
    /// configurations commanded (rad).
    pub pre_grasp: Vec<(Joints, Joints)>,
    /// Moves executed with the certified trajectory itself (nominal endpoints).
    pub certified_moves: usize,
    /// Moves re-timed for corrected endpoints (the same method, shifted ends).
    pub corrected_moves: usize,
    /// Blends through the pick approach executed (lift into transfer, return into
    /// descent; [`crate::motion::CycleBlend`]).
    pub blended_moves: usize,
    /// Targets and moves executed without a certificate (also in
    /// [`SimReport::uncertified_motion`]).
    pub uncertified: Vec<UncertifiedMotion>,
    /// Per bin id: how many cells of its release pattern the controller uses (their
    /// corrected moves pass the certificate), and the pattern's length.
    pub drop_cells: std::collections::BTreeMap<String, [usize; 2]>,
}
