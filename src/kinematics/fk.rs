//! Forward kinematics: standard DH, every link frame, flange and TCP.

use crate::math::{Iso3, Joints, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use crate::model::{DhRow, RobotModel};

/// `(sin α, cos α)` of a DH twist, bit-identical to `α.sin_cos()`, without the libm call
/// for the twists of UR tables (0, ±π/2); any other α goes through `sin_cos`.
#[inline]
pub(crate) fn alpha_sin_cos(alpha_rad: f64) -> (f64, f64) {
    /// `FRAC_PI_2.cos()` as libm returns it (checked in the tests).
    const COS_FRAC_PI_2: f64 = 6.123233995736766e-17;
    if alpha_rad == 0.0 {
        (0.0, 1.0)
    } else if alpha_rad == std::f64::consts::FRAC_PI_2 {
        (1.0, COS_FRAC_PI_2)
    } else if alpha_rad == -std::f64::consts::FRAC_PI_2 {
        (-1.0, COS_FRAC_PI_2)
    } else {
        alpha_rad.sin_cos()
    }
}

/// Pose of DH frame i in frame i−1 for joint value `q_rad`:
/// `Rz(θ) · Tz(d) · Tx(a) · Rx(α)`.
#[inline]
pub fn dh_transform(row: &DhRow, q_rad: f64) -> Iso3 {
    let theta = q_rad + row.theta_offset_rad;
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha_sin_cos(row.alpha_rad);
    let m = Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca);
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
    Iso3::from_parts(Translation3::new(row.a_m * ct, row.a_m * st, row.d_m), rot)
}

/// One DH step in place: `(rot, pos) ← (rot, pos) · Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
///
/// Written on the columns of `rot` rather than as a 3×3 product: with
/// `t = −sin θ·r₀ + cos θ·r₁` the new columns are `cos θ·r₀ + sin θ·r₁`,
/// `cos α·t + sin α·r₂` and `−sin α·t + cos α·r₂`, and the position moves by
/// `a·(new r₀) + d·r₂` — 24 multiplications instead of 36.
#[inline(always)]
pub fn dh_step(rot: &mut Matrix3<f64>, pos: &mut Vector3<f64>, row: &DhRow, q_rad: f64) {
    let (st, ct) = (q_rad + row.theta_offset_rad).sin_cos();
    let (sa, ca) = alpha_sin_cos(row.alpha_rad);
    let r0 = rot.column(0).into_owned();
    let r1 = rot.column(1).into_owned();
    let r2 = rot.column(2).into_owned();
    let c0 = r0 * ct + r1 * st;
    let t = r1 * ct - r0 * st;
    *pos += c0 * row.a_m + r2 * row.d_m;
    rot.set_column(0, &c0);
    rot.set_column(1, &(t * ca + r2 * sa));
    rot.set_column(2, &(r2 * ca - t * sa));
}

/// The rotation and position FK starts from: DH frame 0 in the base frame (identity for
/// the presets, whose base is DH frame 0).
#[inline(always)]
pub fn dh_start(model: &RobotModel) -> (Matrix3<f64>, Vector3<f64>) {
    match &model.base_from_dh0 {
        None => (Matrix3::identity(), Vector3::zeros()),
        Some(b) => (
            *b.rotation.to_rotation_matrix().matrix(),
            b.translation.vector,
        ),
    }
}

/// Moves `(rot, pos)` from DH frame 6 to the flange (nothing for the presets, whose
/// flange is DH frame 6).
#[inline(always)]
pub fn dh_finish(model: &RobotModel, rot: &mut Matrix3<f64>, pos: &mut Vector3<f64>) {
    if let Some(f) = &model.dh6_from_flange {
        *pos += *rot * f.translation.vector;
        *rot *= f.rotation.to_rotation_matrix().matrix();
    }
}

/// All link frames in the **base** frame: `frames[0]` is DH frame 0 (the base itself
/// for the presets), `frames[i]` is DH frame i (after joint i), `frames[6]` the flange.
///
/// Allocation-free; rotations are composed as 3×3 matrices for accuracy and speed.
pub fn link_frames(model: &RobotModel, q: &Joints) -> [Iso3; 7] {
    let (mut rot, mut pos) = dh_start(model);
    let mut out = [Iso3::identity(); 7];
    if model.base_from_dh0.is_some() {
        out[0] = iso_from_rt(&rot, &pos);
    }
    for i in 0..6 {
        dh_step(&mut rot, &mut pos, &model.dh[i], q[i]);
        if i == 5 {
            dh_finish(model, &mut rot, &mut pos);
        }
        out[i + 1] = iso_from_rt(&rot, &pos);
    }
    out
}

/// Flange pose in the base frame, `base_from_flange`.
pub fn base_from_flange(model: &RobotModel, q: &Joints) -> Iso3 {
    let (rot, pos) = flange_rt(model, q);
    iso_from_rt(&rot, &pos)
}

/// Flange rotation matrix and position in the base frame, the fastest FK form.
#[inline]
pub fn flange_rt(model: &RobotModel, q: &Joints) -> (Matrix3<f64>, Vector3<f64>) {
    let (mut rot, mut pos) = dh_start(model);
    for i in 0..6 {
        dh_step(&mut rot, &mut pos, &model.dh[i], q[i]);
    }
    dh_finish(model, &mut rot, &mut pos);
    (rot, pos)
}

/// TCP pose in the base frame: `base_from_flange · flange_from_tcp`.
pub fn base_from_tcp(model: &RobotModel, q: &Joints, flange_from_tcp: &Iso3) -> Iso3 {
    base_from_flange(model, q) * flange_from_tcp
}

/// TCP pose in the world frame: `world_from_base · base_from_flange · flange_from_tcp`.
pub fn world_from_tcp(model: &RobotModel, q: &Joints, flange_from_tcp: &Iso3) -> Iso3 {
    model.world_from_base * base_from_flange(model, q) * flange_from_tcp
}

/// Builds an isometry from a rotation matrix that is orthonormal up to rounding.
#[inline]
pub fn iso_from_rt(rot: &Matrix3<f64>, pos: &Vector3<f64>) -> Iso3 {
    Iso3::from_parts(
        Translation3::from(*pos),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*rot)),
    )
}

/// The homogeneous matrix of a pose, top three rows, row-major
/// (`r11 r12 r13 px r21 … pz`): the layout of the reference CSV and `fk --batch`.
pub fn pose_row12(pose: &Iso3) -> [f64; 12] {
    let r = pose.rotation.to_rotation_matrix();
    let m = r.matrix();
    let p = pose.translation.vector;
    [
        m[(0, 0)],
        m[(0, 1)],
        m[(0, 2)],
        p.x,
        m[(1, 0)],
        m[(1, 1)],
        m[(1, 2)],
        p.y,
        m[(2, 0)],
        m[(2, 1)],
        m[(2, 2)],
        p.z,
    ]
}

/// Same as [`pose_row12`] from a rotation matrix and position, without the quaternion
/// round trip (exact to the last bit of the FK product).
pub fn rt_row12(rot: &Matrix3<f64>, pos: &Vector3<f64>) -> [f64; 12] {
    [
        rot[(0, 0)],
        rot[(0, 1)],
        rot[(0, 2)],
        pos.x,
        rot[(1, 0)],
        rot[(1, 1)],
        rot[(1, 2)],
        pos.y,
        rot[(2, 0)],
        rot[(2, 1)],
        rot[(2, 2)],
        pos.z,
    ]
}

/// Pose from the 12 numbers of [`pose_row12`]; the rotation is re-orthonormalised.
pub fn pose_from_row12(v: &[f64; 12]) -> Iso3 {
    let m = Matrix3::new(v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]);
    let rot = Rotation3::from_matrix(&m);
    Iso3::from_parts(
        Translation3::new(v[3], v[7], v[11]),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ur10_home_flange_matches_robotics_toolbox() {
        // docs/seed.md: rtb.models.DH.UR10() at q = 0 puts the flange at
        // (−1.1843, −0.256141, 0.0116) m.
        let m = RobotModel::ur10();
        let p = base_from_flange(&m, &[0.0; 6]).translation.vector;
        assert!(
            (p - Vector3::new(-1.1843, -0.256141, 0.0116)).norm() < 1e-12,
            "{p}"
        );
    }

    #[test]
    fn alpha_shortcut_is_bit_identical_to_sin_cos() {
        for a in [
            0.0,
            std::f64::consts::FRAC_PI_2,
            -std::f64::consts::FRAC_PI_2,
            0.3,
        ] {
            assert_eq!(alpha_sin_cos(a), a.sin_cos(), "{a}");
        }
    }

    #[test]
    fn link_frames_end_at_the_flange() {
        let m = RobotModel::ur10();
        let q = [0.3, -1.2, 0.9, 2.0, -0.4, 1.1];
        let frames = link_frames(&m, &q);
        let f = base_from_flange(&m, &q);
        let (p, r) = crate::math::pose_error(&frames[6], &f);
        assert!(p < 1e-14 && r < 1e-7);
        let mut chain = Iso3::identity();
        for i in 0..6 {
            chain *= dh_transform(&m.dh[i], q[i]);
            let (p, _) = crate::math::pose_error(&frames[i + 1], &chain);
            assert!(p < 1e-14);
        }
    }
}
