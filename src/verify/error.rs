//! What `verify` cannot compute at all. A failing check is a finding, never an error.

use crate::collision::CollisionError;
use crate::kinematics::KinematicsError;

/// Why a cell cannot be verified (as opposed to: verified and found wanting).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VerifyError {
    /// The cell cannot be turned into collision geometry.
    #[error("the cell cannot be turned into collision geometry: {0}")]
    Collision(#[from] CollisionError),
    /// The robot's DH table is not one the closed-form IK handles.
    #[error("the robot cannot be verified: {0}")]
    Kinematics(#[from] KinematicsError),
}

impl From<crate::motion::MotionError> for VerifyError {
    fn from(e: crate::motion::MotionError) -> Self {
        match e {
            crate::motion::MotionError::Collision(c) => Self::Collision(c),
            crate::motion::MotionError::Kinematics(k) => Self::Kinematics(k),
        }
    }
}
