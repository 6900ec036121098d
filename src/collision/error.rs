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

/// `value_m` when it is positive and finite, else [`CollisionError::BadLength`] naming
/// the body and the dimension.
pub(crate) fn positive(
    body: &str,
    what: &'static str,
    value_m: f64,
) -> Result<f64, CollisionError> {
    if value_m.is_finite() && value_m > 0.0 {
        Ok(value_m)
    } else {
        Err(CollisionError::BadLength {
            body: body.to_string(),
            what,
            value_m,
        })
    }
}
