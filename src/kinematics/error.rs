//! The kinematics error type: only what truly cannot be computed. Unreachable targets,
//! singular configurations and solvers that stop short are typed results, not errors.

/// Something the kinematics module cannot compute at all.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// The closed-form IK needs the UR DH layout (α = π/2, 0, 0, π/2, −π/2, 0;
    /// a1 = a4 = a5 = a6 = 0; d2 = d3 = 0; a2, a3, d6 non-zero).
    #[error(
        "DH row {joint} (1-based) does not have the UR layout: {field} is {value}, the closed-form IK needs {expected}"
    )]
    NotUrLayout {
        /// Joint (1-based) whose row is off.
        joint: usize,
        /// Which DH field (`a_m`, `d_m`, `alpha_rad`).
        field: &'static str,
        /// The value found.
        value: f64,
        /// What the closed form needs, in words.
        expected: &'static str,
    },
    /// clarabel refused to set up the refinement QP.
    #[error("clarabel could not set up the refinement QP: {message}")]
    QpSetup {
        /// clarabel's message.
        message: String,
    },
}
