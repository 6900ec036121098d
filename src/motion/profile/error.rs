//! Why a profile cannot be built ([`ProfileError`]).

/// Why a profile cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// A limit is zero, negative, infinite or NaN.
    #[error("joint {joint}: {quantity} limit {value} is not a positive finite number")]
    BadLimit {
        /// Joint index (0-based).
        joint: usize,
        /// "speed", "acceleration" or "jerk".
        quantity: &'static str,
        /// The value given.
        value: f64,
    },
    /// A path needs a start and a goal.
    #[error("a path needs at least 2 waypoints, got {0}")]
    TooFewWaypoints(usize),
    /// A waypoint has a NaN or infinite joint value.
    #[error("waypoint {waypoint}, joint {joint}: {value} is not a finite angle")]
    BadWaypoint {
        /// Waypoint index.
        waypoint: usize,
        /// Joint index (0-based).
        joint: usize,
        /// The value given.
        value: f64,
    },
}
