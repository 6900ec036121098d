//! Why a collision model cannot be built. Being in collision is a result, never an error.

use thiserror::Error;

/// A cell or tool description the collision model cannot turn into geometry.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CollisionError {
    /// A length that must be positive and finite is not.
    #[error("{body}: {what} must be positive and finite, got {value_m} m")]
    BadLength {
        /// The body or link ("gripper", "bin 'red'", "obstacle 'post'").
        body: String,
        /// Which dimension.
        what: &'static str,
        /// The value given (m).
        value_m: f64,
    },
    /// A pose contains NaN or infinity.
    #[error("{body}: pose is not finite")]
    BadPose {
        /// The body whose pose is bad.
        body: String,
    },
    /// A triangle mesh obstacle could not be built.
    #[error("obstacle '{id}': mesh rejected: {reason}")]
    BadMesh {
        /// Obstacle id.
        id: String,
        /// What parry reported (empty mesh, index out of range, …).
        reason: String,
    },
}
