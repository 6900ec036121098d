//! A sample of a timed move ([`JointSample`]).

use crate::math::Joints;

/// A sample of a move: position, velocity and acceleration per joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSample {
    /// Position (rad).
    pub q: Joints,
    /// Velocity (rad/s).
    pub qd: Joints,
    /// Acceleration (rad/s²).
    pub qdd: Joints,
}

impl JointSample {
    /// At rest at `q`.
    pub fn at_rest(q: Joints) -> Self {
        Self {
            q,
            qd: [0.0; 6],
            qdd: [0.0; 6],
        }
    }
}
