//! UR kinematics: forward kinematics, Jacobian and singularities, analytic IK (every
//! branch), numeric IK (BFGS as the seed did it, damped least squares) and QP
//! refinement with clarabel. For any 6R arm (a URDF's chain): the general [`Chain`]
//! with its FK, the classification of its geometry ([`classify_chain`]) and the
//! closed-form IK of ortho-parallel arms with a spherical wrist ([`OpwIk`]).
//!
//! Loops run `for i in 0..6` over joints because several same-length arrays (DH rows,
//! limits, joint values, Jacobian columns) are indexed together.

mod arm_ik;
mod chain;
mod chain_dh;
mod chain_ik;
mod classify;
mod dynamics;
mod error;
mod fk;
mod ik_analytic;
mod ik_numeric;
mod ik_refine;
mod jacobian;
mod opw;

pub use arm_ik::*;
pub use chain::*;
pub use chain_dh::*;
pub use chain_ik::*;
pub use classify::*;
pub use dynamics::*;
pub use error::*;
pub use fk::*;
pub use ik_analytic::*;
pub use ik_numeric::*;
pub use ik_refine::*;
pub use jacobian::*;
pub use opw::*;

/// The CSV column names of a joint vector, `q1` … `q6` (rad): the one header every
/// table of joint values uses.
pub const JOINT_COLUMNS: [&str; 6] = ["q1", "q2", "q3", "q4", "q5", "q6"];
