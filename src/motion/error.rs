//! What the motion layer cannot compute at all. A blocked move or an unreachable
//! target is a result the caller reasons about, never an error.

use crate::collision::CollisionError;
use crate::kinematics::KinematicsError;

/// Why the motion layer cannot be set up for a cell.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// The cell cannot be turned into collision geometry.
    #[error("the cell cannot be turned into collision geometry: {0}")]
    Collision(#[from] CollisionError),
    /// The robot's DH table is not one the closed-form IK handles.
    #[error("the robot has no closed-form IK: {0}")]
    Kinematics(#[from] KinematicsError),
}
