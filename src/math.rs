//! The one place that names the geometry types and converts between them.
//!
//! Kinematics works in nalgebra (`f64`). parry3d-f64 and rapier3d-f64 0.31/0.36 use
//! glam-based types (`glamx::DPose3`, `glamx::DVec3`); every conversion between the two
//! worlds goes through the functions here, so no other module has to know both.

pub use nalgebra::{
    Isometry3, Matrix3, Matrix6, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
    Vector6,
};

/// A rigid transform `a_from_b`: maps b-coordinates into a.
pub type Iso3 = Isometry3<f64>;

/// Six joint values in radians, joint 1 (base) first.
pub type Joints = [f64; 6];

/// The parry/rapier pose type.
pub type PPose = parry3d_f64::math::Pose3;
/// The parry/rapier vector type.
pub type PVec = parry3d_f64::math::Vector;

/// nalgebra isometry → parry pose.
#[inline]
pub fn to_parry(iso: &Iso3) -> PPose {
    PPose::from(*iso)
}

/// parry pose → nalgebra isometry.
#[inline]
pub fn from_parry(pose: &PPose) -> Iso3 {
    Iso3::from(*pose)
}

/// nalgebra vector → parry vector.
#[inline]
pub fn vec_to_parry(v: &Vector3<f64>) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

/// nalgebra point → parry vector (parry 0.31 uses vectors for points).
#[inline]
pub fn point_to_parry(p: &Point3<f64>) -> PVec {
    PVec::new(p.x, p.y, p.z)
}

/// parry vector → nalgebra vector.
#[inline]
pub fn vec_from_parry(v: PVec) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// Rotation matrix (orthonormal up to rounding) and translation → parry pose, without
/// going through an nalgebra quaternion. Used by the collision hot path.
#[inline]
pub fn pose_to_parry_from_rt(rot: &Matrix3<f64>, pos: &Vector3<f64>) -> PPose {
    let col = |j: usize| PVec::new(rot[(0, j)], rot[(1, j)], rot[(2, j)]);
    let m = parry3d_f64::math::Mat3::from_cols(col(0), col(1), col(2));
    PPose::from_parts(vec_to_parry(pos), parry3d_f64::math::Rot3::from_mat3(&m))
}

/// Pose from a translation (m) and roll-pitch-yaw angles (rad), `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
pub fn iso_from_xyz_rpy(xyz_m: [f64; 3], rpy_rad: [f64; 3]) -> Iso3 {
    Iso3::from_parts(
        Translation3::new(xyz_m[0], xyz_m[1], xyz_m[2]),
        UnitQuaternion::from_euler_angles(rpy_rad[0], rpy_rad[1], rpy_rad[2]),
    )
}

/// Wraps an angle into (−π, π].
#[inline]
pub fn wrap_pi(a_rad: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut a = a_rad % two_pi;
    if a <= -std::f64::consts::PI {
        a += two_pi;
    } else if a > std::f64::consts::PI {
        a -= two_pi;
    }
    a
}

/// Position error (m) and rotation error (rad, angle of the relative rotation) between two poses.
pub fn pose_error(a: &Iso3, b: &Iso3) -> (f64, f64) {
    let pos_err_m = (a.translation.vector - b.translation.vector).norm();
    let rot_err_rad = a.rotation.angle_to(&b.rotation);
    (pos_err_m, rot_err_rad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parry_round_trip_keeps_the_pose() {
        let iso = iso_from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.5, 0.6]);
        let back = from_parry(&to_parry(&iso));
        let (p, r) = pose_error(&iso, &back);
        assert!(p < 1e-15 && r < 1e-7, "p={p} r={r}");
        let v = Vector3::new(1.0, 2.0, 3.0);
        let moved = to_parry(&iso) * vec_to_parry(&v);
        let expect = iso * Point3::from(v);
        assert!((vec_from_parry(moved) - expect.coords).norm() < 1e-14);
    }

    #[test]
    fn wrap_pi_lands_in_range() {
        for k in -5..=5 {
            let a = 0.3 + k as f64 * std::f64::consts::TAU;
            assert!((wrap_pi(a) - 0.3).abs() < 1e-12);
        }
        assert!((wrap_pi(-std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-15);
    }
}
