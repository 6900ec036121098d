//! The per-joint limits a move is timed under ([`MotionLimits`]) and which of them
//! sets its duration ([`LimitKind`]).

use serde::{Deserialize, Serialize};

use crate::math::Joints;
use crate::model::{Cell, JointLimits};

use super::ProfileError;

/// Per-joint kinematic limits for timing a move (symmetric: `|qd| ≤ V`, `|qdd| ≤ A`,
/// `|qddd| ≤ J`). Every value must be positive and finite ([`MotionLimits::validate`]);
/// `jerk_rad_s3 = None` means acceleration-limited profiles (infinite jerk).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionLimits {
    /// Speed limit per joint (rad/s).
    pub speed_rad_s: Joints,
    /// Acceleration limit per joint (rad/s²).
    pub accel_rad_s2: Joints,
    /// Jerk limit per joint (rad/s³), or none.
    pub jerk_rad_s3: Option<Joints>,
}

impl MotionLimits {
    /// The speed and acceleration limits of a (validated) robot model, plus an optional
    /// jerk limit.
    pub fn from_joint_limits(limits: &JointLimits, jerk_rad_s3: Option<Joints>) -> Self {
        Self {
            speed_rad_s: limits.speed_rad_s,
            accel_rad_s2: limits.accel_rad_s2,
            jerk_rad_s3,
        }
    }

    /// The cell's limits: the robot's speed and acceleration limits and the
    /// `[robot] max_jerk` limits when given.
    pub fn of_cell(cell: &Cell) -> Self {
        Self::from_joint_limits(&cell.robot.limits, cell.motion.jerk_rad_s3)
    }

    /// Checks that every limit is positive and finite.
    pub fn validate(&self) -> Result<(), ProfileError> {
        let check = |quantity: &'static str, v: &Joints| {
            for (joint, &value) in v.iter().enumerate() {
                if !(value.is_finite() && value > 0.0) {
                    return Err(ProfileError::BadLimit {
                        joint,
                        quantity,
                        value,
                    });
                }
            }
            Ok(())
        };
        check("speed", &self.speed_rad_s)?;
        check("acceleration", &self.accel_rad_s2)?;
        if let Some(j) = &self.jerk_rad_s3 {
            check("jerk", j)?;
        }
        Ok(())
    }
}

/// Which limit of the slowest joint sets a move's duration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LimitKind {
    /// The joint cruises at its speed limit.
    Speed,
    /// The joint reaches its acceleration limit (and never its speed limit).
    Acceleration,
    /// The joint reaches neither: its jerk limit sets the time.
    Jerk,
}

impl LimitKind {
    /// "speed", "acceleration" or "jerk".
    pub fn name(self) -> &'static str {
        match self {
            Self::Speed => "speed",
            Self::Acceleration => "acceleration",
            Self::Jerk => "jerk",
        }
    }
}

impl std::fmt::Display for LimitKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
