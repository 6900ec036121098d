//! UR kinematics: forward kinematics, Jacobian and singularities, analytic IK (every
//! branch), numeric IK (BFGS as the seed did it, damped least squares) and QP
//! refinement with clarabel.

mod fk;

pub use fk::*;
