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

/// Rotation matrix (orthonormal up to rounding) and translation → parry pose, without
/// going through an nalgebra quaternion. Used by the collision hot path.
#[inline]
pub fn pose_to_parry_from_rt(rot: &Matrix3<f64>, pos: &Vector3<f64>) -> PPose {
    let col = |j: usize| PVec::new(rot[(0, j)], rot[(1, j)], rot[(2, j)]);
    let m = parry3d_f64::math::Mat3::from_cols(col(0), col(1), col(2));
    PPose::from_parts(vec_to_parry(pos), parry3d_f64::math::Rot3::from_mat3(&m))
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

/// Angle (rad) of a rotation given as a matrix, accurate near zero: `atan2(|v|, (tr − 1)/2)`
/// where `v` is the axial vector of the skew part, so `sin θ = |v|`.
///
/// [`UnitQuaternion::angle`] uses `2·acos(w)`, which cannot resolve angles below about
/// 2e-8 rad; this form resolves them to rounding (≈1e-16 rad).
#[inline]
pub fn rotation_angle_rad(r: &Matrix3<f64>) -> f64 {
    let v = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let cos = 0.5 * (r.trace() - 1.0);
    (0.5 * v.norm()).atan2(cos)
}

/// Rotation vector `θ·axis` (rad) of a rotation matrix (the matrix logarithm), accurate
/// for tiny angles (no `acos`) and robust at θ → π (axis from the symmetric part).
#[inline]
pub fn rotation_log_rad(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = 0.5
        * Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
    let sin = v.norm();
    let cos = 0.5 * (r.trace() - 1.0);
    let theta = sin.atan2(cos);
    if cos > -0.99 {
        // θ/sin θ → 1 as θ → 0; below 1e-8 the factor is 1 to rounding.
        let k = if sin < 1e-8 { 1.0 } else { theta / sin };
        v * k
    } else {
        // Near π: R + Rᵀ ≈ 2·(a·aᵀ(1 − cos θ) + I·cos θ); take the largest column.
        let b = (r + r.transpose()) * 0.5 - Matrix3::identity() * cos;
        let mut best = 0;
        for i in 1..3 {
            if b[(i, i)] > b[(best, best)] {
                best = i;
            }
        }
        let mut axis = b.column(best).into_owned();
        let n = axis.norm();
        if n > 0.0 {
            axis /= n;
        }
        if axis.dot(&v) < 0.0 {
            axis = -axis;
        }
        axis * theta
    }
}

/// Position error (m) and rotation error (rad) between two poses given as rotation
/// matrix and position, both resolved to rounding (see [`rotation_angle_rad`]).
#[inline]
pub fn pose_error_rt(
    rot_a: &Matrix3<f64>,
    pos_a: &Vector3<f64>,
    rot_b: &Matrix3<f64>,
    pos_b: &Vector3<f64>,
) -> (f64, f64) {
    let pos_err_m = (pos_a - pos_b).norm();
    let rot_err_rad = rotation_angle_rad(&(rot_a.transpose() * rot_b));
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

    #[test]
    fn rotation_log_matches_axis_angle_over_the_range() {
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        for &a in &[
            0.0,
            1e-13,
            1e-9,
            0.3,
            2.0,
            3.0,
            3.1,
            std::f64::consts::PI - 1e-9,
        ] {
            let r = Rotation3::from_axis_angle(&axis, a);
            let w = rotation_log_rad(r.matrix());
            assert!((w - axis.into_inner() * a).norm() < 1e-12, "a={a} w={w}");
        }
    }

    #[test]
    fn rotation_angle_resolves_tiny_and_large_angles() {
        for &a in &[1e-12, 1e-9, 0.3, 3.0, std::f64::consts::PI] {
            let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
            let r = Rotation3::from_axis_angle(&axis, a);
            let got = rotation_angle_rad(r.matrix());
            assert!((got - a).abs() <= 1e-15 + 1e-12 * a, "a={a} got={got}");
        }
    }
}
