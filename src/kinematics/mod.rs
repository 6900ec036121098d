//! UR kinematics: forward kinematics, Jacobian and singularities, analytic IK (every
//! branch), numeric IK (BFGS as the seed did it, damped least squares) and QP
//! refinement with clarabel.

mod error;
mod fk;
mod ik_analytic;
mod ik_numeric;
mod ik_refine;
mod jacobian;

pub use error::*;
pub use fk::*;
pub use ik_analytic::*;
pub use ik_numeric::*;
pub use ik_refine::*;
pub use jacobian::*;
