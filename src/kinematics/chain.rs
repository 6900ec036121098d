//! A general serial chain of six revolute joints and its forward kinematics.
//!
//! The model is what a URDF says about a 6R arm once its fixed joints are folded in:
//! for each joint the pose of its frame at `q = 0` in the previous joint's frame
//! (`parent_from_joint_zero`, the base frame for joint 1) and its unit rotation axis in
//! its own frame, plus the tip's pose in the last joint's frame (`last_from_tip`).
//! Joint `i` at angle `q_i` turns its frame about the axis:
//!
//! `base_from_tip = Π_i (parent_from_joint_zero_i · Rot(axis_i, q_i)) · last_from_tip`.
//!
//! A standard-DH table converts exactly ([`Chain::from_dh`]): joint `i`'s frame is DH
//! frame `i − 1` turned by the row's joint offset, its axis is `z`.
//!
//! FK is a pure function of `(chain, q)` and allocation-free; rotations are composed as
//! 3×3 matrices cached when the chain is built.

use crate::math::{Iso3, Joints, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use crate::model::DhRow;

use super::fk::{alpha_sin_cos, iso_from_rt};

/// Axes whose norm is this far from 1 are rejected by [`Chain::new`] (they are
/// normalised when within it).
pub const AXIS_NORM_TOL: f64 = 1e-6;

/// One revolute joint of a [`Chain`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainJoint {
    /// Pose of the joint's frame at `q = 0` in the previous joint's frame (the chain's
    /// base frame for joint 1), fixed joints before it folded in.
    pub parent_from_joint_zero: Iso3,
    /// Rotation axis in the joint's own frame.
    pub axis: Unit<Vector3<f64>>,
}

/// Why a set of joints cannot form a [`Chain`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ChainError {
    /// A joint's axis is zero, not finite or not of unit length.
    #[error(
        "joint {joint} (1-based): axis ({}, {}, {}) has length {norm}, a unit vector is needed",
        axis[0], axis[1], axis[2]
    )]
    BadAxis {
        /// Joint, 1-based.
        joint: usize,
        /// The axis given.
        axis: [f64; 3],
        /// Its length.
        norm: f64,
    },
    /// A joint origin or the tip has a non-finite number.
    #[error("joint {joint} (1-based, 7 = the tip): its pose has a non-finite number")]
    NotFinite {
        /// Joint, 1-based; 7 for `last_from_tip`.
        joint: usize,
    },
}

/// Six revolute joints from the base frame to the tip frame (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chain {
    joints: [ChainJoint; 6],
    last_from_tip: Iso3,
    /// `R_i` of `parent_from_joint_zero_i`.
    rot: [Matrix3<f64>; 6],
    /// `R_i·[a_i]×`, the sine term of `R_i·Rot(a_i, q)`.
    rot_cross: [Matrix3<f64>; 6],
    /// `R_i·a_i·a_iᵀ`, the `1 − cos` term.
    rot_outer: [Matrix3<f64>; 6],
    /// Translation of `parent_from_joint_zero_i`.
    pos: [Vector3<f64>; 6],
    tip_rot: Matrix3<f64>,
    tip_pos: Vector3<f64>,
}

/// Every joint frame and the tip of a chain at one configuration, base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainFrames {
    /// `base_from_joint[i]`: joint `i + 1`'s frame, after its rotation (the frame its
    /// child link is described in).
    pub base_from_joint: [Iso3; 6],
    /// The tip frame.
    pub base_from_tip: Iso3,
}

fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

fn finite(iso: &Iso3) -> bool {
    iso.translation.vector.iter().all(|v| v.is_finite())
        && iso.rotation.coords.iter().all(|v| v.is_finite())
}

impl Chain {
    /// A chain from its joints and tip; axes within [`AXIS_NORM_TOL`] of unit length are
    /// normalised.
    pub fn new(joints: [ChainJoint; 6], last_from_tip: Iso3) -> Result<Self, ChainError> {
        let mut joints = joints;
        for (i, j) in joints.iter_mut().enumerate() {
            let a = j.axis.into_inner();
            let norm = a.norm();
            if !norm.is_finite() || (norm - 1.0).abs() > AXIS_NORM_TOL {
                return Err(ChainError::BadAxis {
                    joint: i + 1,
                    axis: [a.x, a.y, a.z],
                    norm,
                });
            }
            j.axis = Unit::new_unchecked(a / norm);
            if !finite(&j.parent_from_joint_zero) {
                return Err(ChainError::NotFinite { joint: i + 1 });
            }
        }
        if !finite(&last_from_tip) {
            return Err(ChainError::NotFinite { joint: 7 });
        }
        let mut rot = [Matrix3::identity(); 6];
        let mut rot_cross = [Matrix3::zeros(); 6];
        let mut rot_outer = [Matrix3::zeros(); 6];
        let mut pos = [Vector3::zeros(); 6];
        for i in 0..6 {
            let r = joints[i]
                .parent_from_joint_zero
                .rotation
                .to_rotation_matrix()
                .into_inner();
            let a = joints[i].axis.into_inner();
            rot[i] = r;
            rot_cross[i] = r * skew(&a);
            rot_outer[i] = (r * a) * a.transpose();
            pos[i] = joints[i].parent_from_joint_zero.translation.vector;
        }
        Ok(Self {
            joints,
            last_from_tip,
            rot,
            rot_cross,
            rot_outer,
            pos,
            tip_rot: last_from_tip.rotation.to_rotation_matrix().into_inner(),
            tip_pos: last_from_tip.translation.vector,
        })
    }

    /// The exact chain of a standard-DH table (see the module docs); the tip is the DH
    /// flange frame.
    pub fn from_dh(dh: &[DhRow; 6]) -> Self {
        // `Tz(d)·Tx(a)·Rx(α)` of a row, with the twist's sine and cosine as the DH FK
        // takes them.
        let link = |row: &DhRow| {
            let (sa, ca) = alpha_sin_cos(row.alpha_rad);
            let m = Matrix3::new(1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca);
            iso_from_rt(&m, &Vector3::new(row.a_m, 0.0, row.d_m))
        };
        let turn = |row: &DhRow| {
            Iso3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), row.theta_offset_rad),
            )
        };
        let mut joints = [ChainJoint {
            parent_from_joint_zero: Iso3::identity(),
            axis: Vector3::z_axis(),
        }; 6];
        for i in 0..6 {
            let before = if i == 0 {
                Iso3::identity()
            } else {
                link(&dh[i - 1])
            };
            joints[i].parent_from_joint_zero = before * turn(&dh[i]);
        }
        let last_from_tip = link(&dh[5]);
        let mut chain = Self {
            joints,
            last_from_tip,
            rot: [Matrix3::identity(); 6],
            rot_cross: [Matrix3::zeros(); 6],
            rot_outer: [Matrix3::zeros(); 6],
            pos: [Vector3::zeros(); 6],
            tip_rot: Matrix3::identity(),
            tip_pos: Vector3::zeros(),
        };
        for i in 0..6 {
            // Built from the exact matrices, not through the quaternion, so the chain's
            // FK rounds as the DH product does.
            let prev = if i == 0 {
                (Matrix3::identity(), Vector3::zeros())
            } else {
                let (sa, ca) = alpha_sin_cos(dh[i - 1].alpha_rad);
                (
                    Matrix3::new(1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca),
                    Vector3::new(dh[i - 1].a_m, 0.0, dh[i - 1].d_m),
                )
            };
            let (so, co) = dh[i].theta_offset_rad.sin_cos();
            let rz = Matrix3::new(co, -so, 0.0, so, co, 0.0, 0.0, 0.0, 1.0);
            let r = prev.0 * rz;
            let a = Vector3::z();
            chain.rot[i] = r;
            chain.rot_cross[i] = r * skew(&a);
            chain.rot_outer[i] = (r * a) * a.transpose();
            chain.pos[i] = prev.1;
        }
        let (sa, ca) = alpha_sin_cos(dh[5].alpha_rad);
        chain.tip_rot = Matrix3::new(1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca);
        chain.tip_pos = Vector3::new(dh[5].a_m, 0.0, dh[5].d_m);
        chain
    }

    /// The six joints, base first.
    pub fn joints(&self) -> &[ChainJoint; 6] {
        &self.joints
    }

    /// Pose of the tip frame in the last joint's frame.
    pub fn last_from_tip(&self) -> &Iso3 {
        &self.last_from_tip
    }

    /// The same chain with another tip: `last_from_tip` replaced.
    pub fn with_tip(&self, last_from_tip: Iso3) -> Result<Self, ChainError> {
        Self::new(self.joints, last_from_tip)
    }

    /// `(R, p)` of joint `i`'s frame in its parent's at angle `q_rad`.
    #[inline(always)]
    fn step(&self, i: usize, q_rad: f64) -> Matrix3<f64> {
        let (s, c) = q_rad.sin_cos();
        self.rot[i] * c + self.rot_cross[i] * s + self.rot_outer[i] * (1.0 - c)
    }
}

/// Tip rotation and position in the base frame, the fastest FK form.
#[inline]
pub fn chain_rt(chain: &Chain, q: &Joints) -> (Matrix3<f64>, Vector3<f64>) {
    let mut rot = Matrix3::identity();
    let mut pos = Vector3::zeros();
    for i in 0..6 {
        pos += rot * chain.pos[i];
        rot *= chain.step(i, q[i]);
    }
    pos += rot * chain.tip_pos;
    rot *= chain.tip_rot;
    (rot, pos)
}

/// Tip pose in the base frame, `base_from_tip`.
pub fn chain_base_from_tip(chain: &Chain, q: &Joints) -> Iso3 {
    let (r, p) = chain_rt(chain, q);
    iso_from_rt(&r, &p)
}

/// Every joint frame and the tip in the base frame (allocation-free).
pub fn chain_frames(chain: &Chain, q: &Joints) -> ChainFrames {
    let mut rot = Matrix3::identity();
    let mut pos = Vector3::zeros();
    let mut base_from_joint = [Iso3::identity(); 6];
    for i in 0..6 {
        pos += rot * chain.pos[i];
        rot *= chain.step(i, q[i]);
        base_from_joint[i] = iso_from_rt(&rot, &pos);
    }
    pos += rot * chain.tip_pos;
    rot *= chain.tip_rot;
    ChainFrames {
        base_from_joint,
        base_from_tip: iso_from_rt(&rot, &pos),
    }
}

/// Joint axes as lines in the base frame at configuration `q`: for each joint a point on
/// its axis (its frame's origin) and the unit direction, both in base coordinates.
pub fn chain_axes(chain: &Chain, q: &Joints) -> [(Vector3<f64>, Vector3<f64>); 6] {
    let mut rot = Matrix3::identity();
    let mut pos = Vector3::zeros();
    let mut out = [(Vector3::zeros(), Vector3::z()); 6];
    for i in 0..6 {
        pos += rot * chain.pos[i];
        let r_zero = rot * chain.rot[i];
        // The axis does not move when its own joint turns.
        out[i] = (pos, r_zero * chain.joints[i].axis.into_inner());
        rot *= chain.step(i, q[i]);
    }
    out
}

/// The geometric Jacobian of the tip (base frame; rows `[v; ω]`, column per joint) and
/// the tip rotation and position, at `q`.
pub fn chain_jacobian(
    chain: &Chain,
    q: &Joints,
) -> (crate::math::Matrix6<f64>, Matrix3<f64>, Vector3<f64>) {
    let mut rot = Matrix3::identity();
    let mut pos = Vector3::zeros();
    let mut axes = [(Vector3::zeros(), Vector3::z()); 6];
    for i in 0..6 {
        pos += rot * chain.pos[i];
        let r_zero = rot * chain.rot[i];
        axes[i] = (pos, r_zero * chain.joints[i].axis.into_inner());
        rot *= chain.step(i, q[i]);
    }
    pos += rot * chain.tip_pos;
    rot *= chain.tip_rot;
    let mut j = crate::math::Matrix6::zeros();
    for i in 0..6 {
        let (p, w) = axes[i];
        let v = w.cross(&(pos - p));
        for k in 0..3 {
            j[(k, i)] = v[k];
            j[(k + 3, i)] = w[k];
        }
    }
    (j, rot, pos)
}

/// A rotation matrix from roll, pitch, yaw (rad), `Rz(yaw)·Ry(pitch)·Rx(roll)`, the URDF
/// `rpy` convention.
pub fn rotation_from_rpy(rpy_rad: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = rpy_rad[0].sin_cos();
    let (sp, cp) = rpy_rad[1].sin_cos();
    let (sy, cy) = rpy_rad[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Pose from a URDF `<origin xyz rpy>`: translation (m) and [`rotation_from_rpy`].
pub fn iso_from_urdf_origin(xyz_m: [f64; 3], rpy_rad: [f64; 3]) -> Iso3 {
    Iso3::from_parts(
        Translation3::new(xyz_m[0], xyz_m[1], xyz_m[2]),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rotation_from_rpy(
            rpy_rad,
        ))),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{base_from_flange, flange_rt, jacobian_flange};
    use crate::model::RobotModel;
    use rand::{Rng, SeedableRng};

    #[test]
    fn dh_chain_matches_dh_fk_on_random_q() {
        let m = RobotModel::ur10();
        let chain = Chain::from_dh(&m.dh);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let mut worst: f64 = 0.0;
        for _ in 0..1000 {
            let q: Joints = std::array::from_fn(|_| rng.random_range(-6.3..6.3));
            let (r0, p0) = flange_rt(&m, &q);
            let (r1, p1) = chain_rt(&chain, &q);
            worst = worst.max((r0 - r1).amax()).max((p0 - p1).amax());
        }
        assert!(worst < 1e-14, "worst {worst}");
    }

    #[test]
    fn frames_end_at_the_tip_and_the_jacobian_matches_dh() {
        let m = RobotModel::ur10();
        let chain = Chain::from_dh(&m.dh);
        let q = [0.3, -1.2, 0.9, 2.0, -0.4, 1.1];
        let frames = chain_frames(&chain, &q);
        let (p, _) = crate::math::pose_error(&frames.base_from_tip, &base_from_flange(&m, &q));
        assert!(p < 1e-14);
        let (j, _, _) = chain_jacobian(&chain, &q);
        assert!((j - jacobian_flange(&m, &q)).amax() < 1e-13);
    }

    #[test]
    fn rpy_is_z_y_x() {
        let rpy = [0.3, -0.7, 1.9];
        let expect = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        let got = rotation_from_rpy(rpy);
        assert!((got - expect.to_rotation_matrix().into_inner()).amax() < 1e-15);
    }

    #[test]
    fn a_non_unit_axis_is_an_error() {
        let j = ChainJoint {
            parent_from_joint_zero: Iso3::identity(),
            axis: Unit::new_unchecked(Vector3::new(0.0, 0.0, 2.0)),
        };
        let err = Chain::new([j; 6], Iso3::identity()).unwrap_err();
        assert!(matches!(err, ChainError::BadAxis { joint: 1, .. }), "{err}");
    }
}
