//! The 3-4-5 quintic moved to [`crate::motion::profile`]; re-exported here so the
//! simulation's callers keep their paths.

pub use crate::motion::profile::{
    JointSample, PEAK_ACC_FACTOR, PEAK_VEL_FACTOR, QuinticMove, min_duration_s, quintic_345,
};
