//! The part in the certificate: can the gripper take it, hold it through the certified
//! motion, and let it go into its bin; and can the arm carry it (joint torques along
//! every certified trajectory, the rated payload). `verify` checks these rules before
//! the simulation, and the simulation's seal and grip apply the same ones.

mod grasp;
mod pattern;
mod release;
mod torque;

pub use crate::kinematics::G_M_S2;
pub use grasp::*;
pub use pattern::*;
pub use release::*;
pub use torque::*;
