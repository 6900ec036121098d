//! One type for every timed move verify certifies and sim executes ([`Trajectory`]).

use crate::math::Joints;
use crate::model::MotionProfile;

use super::{
    JointSample, LimitKind, MotionLimits, PEAK_VEL_FACTOR, PathTrajectory, PtpMove, QuinticMove,
};

/// Any timed joint-space move verify certifies and sim executes.
// Unboxed on purpose: a `PtpMove` (664 bytes) is built per move on the hot path, and
// boxing it would allocate there.
#[derive(Clone, Debug, PartialEq)]
pub enum Trajectory {
    /// A time-optimal point-to-point move.
    Ptp(PtpMove),
    /// A 3-4-5 quintic point-to-point move.
    Quintic(QuinticMove),
    /// A timed multi-waypoint path.
    Path(PathTrajectory),
}

impl Trajectory {
    /// Duration (s).
    pub fn duration_s(&self) -> f64 {
        match self {
            Self::Ptp(m) => m.duration_s(),
            Self::Quintic(m) => m.duration_s,
            Self::Path(p) => p.duration_s(),
        }
    }

    /// The state at `t_s` after the start, clamped to the move.
    pub fn sample(&self, t_s: f64) -> JointSample {
        match self {
            Self::Ptp(m) => m.sample(t_s),
            Self::Quintic(m) => m.sample(t_s),
            Self::Path(p) => p.sample(t_s),
        }
    }

    /// Start configuration (rad).
    pub fn start(&self) -> Joints {
        match self {
            Self::Ptp(m) => m.start(),
            Self::Quintic(m) => m.start,
            Self::Path(p) => p.start(),
        }
    }

    /// Goal configuration (rad).
    pub fn goal(&self) -> Joints {
        match self {
            Self::Ptp(m) => m.goal(),
            Self::Quintic(m) => m.goal,
            Self::Path(p) => p.goal(),
        }
    }

    /// Per-joint bound (rad) on the distance from the straight segment / polyline (see
    /// [`PtpMove::max_deviation_rad`], [`PathTrajectory::max_deviation_rad`]); zero for
    /// a quintic (every joint follows the same `s(τ)`).
    pub fn max_deviation_rad(&self) -> Joints {
        match self {
            Self::Ptp(m) => m.max_deviation_rad(),
            Self::Quintic(_) => [0.0; 6],
            Self::Path(p) => p.max_deviation_rad(),
        }
    }

    /// Peak `|qd| / speed limit` and `|qdd| / acceleration limit` over the joints.
    /// `limits` is used for the quintic; the other moves use the limits they were
    /// timed with.
    pub fn peak_ratios(&self, limits: &MotionLimits) -> (f64, f64) {
        match self {
            Self::Ptp(m) => m.peak_ratios(),
            Self::Quintic(m) => m.peak_ratios(&limits.speed_rad_s, &limits.accel_rad_s2),
            Self::Path(p) => p.peak_ratios(),
        }
    }

    /// Per joint, a bound (rad/s) on `|qd|` over the whole trajectory: the closed-form
    /// peak of a point-to-point move (`15/8·|d|/T` for the quintic), the speed limit
    /// for a path.
    pub fn speed_bound_rad_s(&self, limits: &MotionLimits) -> Joints {
        match self {
            Self::Ptp(m) => m.peak_speed_rad_s(),
            Self::Quintic(m) => std::array::from_fn(|i| {
                PEAK_VEL_FACTOR * (m.goal[i] - m.start[i]).abs()
                    / m.duration_s.max(f64::MIN_POSITIVE)
            }),
            Self::Path(_) => limits.speed_rad_s,
        }
    }

    /// The slowest joint and the limit that sets the duration of a point-to-point move;
    /// `None` for a path.
    pub fn limiting(&self, limits: &MotionLimits) -> Option<(usize, LimitKind)> {
        match self {
            Self::Ptp(m) => Some(m.limiting()),
            Self::Quintic(m) => Some(m.limiting(limits)),
            Self::Path(_) => None,
        }
    }
}

/// A point-to-point move from `start` to `goal` with the profile `kind` (the cell's
/// `[motion] profile`: [`PtpMove`] for time-optimal, [`QuinticMove`] for quintic), as
/// fast as `limits` allow.
pub fn point_to_point(
    kind: MotionProfile,
    start: Joints,
    goal: Joints,
    limits: &MotionLimits,
) -> Trajectory {
    match kind {
        MotionProfile::TimeOptimal => Trajectory::Ptp(PtpMove::new(start, goal, limits)),
        MotionProfile::Quintic => Trajectory::Quintic(QuinticMove::within(start, goal, limits)),
    }
}
