//! One move of the cycle and how it is timed: [`CycleMove`] (its method, trajectory and
//! certificate), [`MoveKind`] as the reports carry it, and [`Timing`] (the cell's motion
//! limits and profile). Shared by [`super::cycle`] and [`super::blend`].

use crate::math::Joints;
use crate::model::{Cell, MotionProfile};

use super::id::MoveId;
use super::id::TargetId;
use super::path::SegmentCheck;
use super::planner::NoPathReason;
use super::profile::{
    LimitKind, MotionLimits, PathTrajectory, PtpMove, Synchronisation, Trajectory, point_to_point,
};

/// How a move gets from its start to its goal.
#[derive(Clone, Debug, PartialEq)]
pub enum MoveMethod {
    /// The straight joint-space segment.
    Direct,
    /// A planned path around what blocks the straight segment.
    Planned {
        /// The path, start and goal included.
        waypoints: Vec<Joints>,
        /// Whether it is timed with blends (no stop at the interior waypoints).
        blended: bool,
    },
    /// No collision-free path found within the budget.
    Blocked {
        /// The budget spent (ms).
        budget_ms: f64,
        /// Why.
        reason: NoPathReason,
    },
}

/// What kind of [`MoveMethod`] a move has, without its data: what the reports carry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MoveKind {
    /// The straight joint-space segment.
    Direct,
    /// A planned path around what blocks the straight segment.
    Planned,
    /// No collision-free path found within the budget.
    Blocked,
}

impl MoveKind {
    /// `direct`, `planned` or `blocked`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Direct => "direct",
            Self::Planned => "planned",
            Self::Blocked => "blocked",
        }
    }
}

impl std::fmt::Display for MoveKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl MoveMethod {
    /// Its kind.
    pub fn kind(&self) -> MoveKind {
        match self {
            Self::Direct => MoveKind::Direct,
            Self::Planned { .. } => MoveKind::Planned,
            Self::Blocked { .. } => MoveKind::Blocked,
        }
    }

    /// Interior waypoints of a planned path (0 otherwise).
    pub fn interior_waypoints(&self) -> usize {
        match self {
            Self::Planned { waypoints, .. } => waypoints.len().saturating_sub(2),
            _ => 0,
        }
    }
}

/// One move of the cycle: timed, and certified on the path it actually follows.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleMove {
    /// Start target (`home`, `pick/approach`, `pick`, a bin's drop).
    pub from: TargetId,
    /// Goal target.
    pub to: TargetId,
    /// How.
    pub method: MoveMethod,
    /// The timed trajectory.
    pub trajectory: Trajectory,
    /// The slowest joint (0-based) and the limit that sets its time (for a path: of its
    /// slowest segment).
    pub limiting: (usize, LimitKind),
    /// The certificate of the path the trajectory follows (for a blocked move: of the
    /// direct segment).
    pub cert: SegmentCheck,
    /// Cell bodies (indices into the collision model's bodies) that block the direct
    /// segment: what a planned path avoids, or what blocks a blocked move.
    pub avoided: Vec<usize>,
}

impl CycleMove {
    /// `from -> to`.
    pub fn id(&self) -> MoveId {
        MoveId::new(self.from.clone(), self.to.clone())
    }

    /// Duration (s).
    pub fn duration_s(&self) -> f64 {
        self.trajectory.duration_s()
    }

    /// `true` when the move is certified collision-free with every clearance.
    pub fn certified(&self) -> bool {
        !matches!(self.method, MoveMethod::Blocked { .. }) && self.cert.passes()
    }
}

/// The motion limits and profile of a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Speed, acceleration, jerk.
    pub limits: MotionLimits,
    /// The profile.
    pub kind: MotionProfile,
}

impl Timing {
    /// The cell's (`[robot]` limits, `[motion] profile`).
    pub fn of_cell(cell: &Cell) -> Self {
        Self {
            limits: MotionLimits::of_cell(cell),
            kind: cell.motion.profile,
        }
    }

    /// The point-to-point move `a → b`.
    pub fn ptp(&self, a: &Joints, b: &Joints) -> Trajectory {
        point_to_point(self.kind, *a, *b, &self.limits)
    }

    /// Duration of the point-to-point move `a → b` (s).
    pub fn duration_s(&self, a: &Joints, b: &Joints) -> f64 {
        match self.kind {
            MotionProfile::TimeOptimal => PtpMove::new(*a, *b, &self.limits).duration_s(),
            MotionProfile::Quintic => self.ptp(a, b).duration_s(),
        }
    }

    /// The straight-line variant of a point-to-point move (zero deviation).
    pub fn straight(&self, a: &Joints, b: &Joints) -> Trajectory {
        match self.kind {
            MotionProfile::TimeOptimal => Trajectory::Ptp(PtpMove::with_sync(
                *a,
                *b,
                &self.limits,
                Synchronisation::Straight,
            )),
            MotionProfile::Quintic => self.ptp(a, b),
        }
    }

    /// A path through `waypoints`: blended, or with stops.
    pub fn path(&self, waypoints: &[Joints], blended: bool) -> Trajectory {
        let p = if blended {
            PathTrajectory::new(waypoints, &self.limits)
        } else {
            PathTrajectory::with_stops(waypoints, &self.limits)
        };
        // The limits come from a validated cell and the waypoints are finite joint
        // values, so the profile cannot refuse them; a straight move is the fallback.
        match p {
            Ok(p) => Trajectory::Path(p),
            Err(_) => self.straight(&waypoints[0], &waypoints[waypoints.len() - 1]),
        }
    }

    /// A path through `waypoints` at rest at each, every segment a straight line in
    /// joint space: zero deviation from the polyline.
    pub fn straight_path(&self, waypoints: &[Joints]) -> Trajectory {
        match PathTrajectory::with_straight_stops(waypoints, &self.limits) {
            Ok(p) => Trajectory::Path(p),
            Err(_) => self.straight(&waypoints[0], &waypoints[waypoints.len() - 1]),
        }
    }

    /// The slowest joint and its limit of a trajectory: for a path, of its slowest
    /// segment timed on its own.
    pub fn limiting(&self, t: &Trajectory) -> (usize, LimitKind) {
        if let Some(l) = t.limiting(&self.limits) {
            return l;
        }
        match t {
            Trajectory::Path(p) => p
                .waypoints()
                .windows(2)
                .map(|w| PtpMove::new(w[0], w[1], &self.limits))
                .max_by(|a, b| a.duration_s().total_cmp(&b.duration_s()))
                .map_or((0, LimitKind::Speed), |m| m.limiting()),
            _ => (0, LimitKind::Speed),
        }
    }
}
