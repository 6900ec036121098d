//! Geometric Jacobian, manipulability and the distances to the three UR singularities.
//!
//! Everything here is allocation-free: fixed-size nalgebra matrices on the stack.

use crate::math::{Iso3, Joints, Matrix3, Matrix6, Vector3};
use crate::model::RobotModel;

/// Joint axes `z_{i−1}` and their origins `o_{i−1}` (base frame) for joints 1–6, plus the
/// flange rotation and position.
struct Axes {
    z: [Vector3<f64>; 6],
    o: [Vector3<f64>; 6],
    rot_flange: Matrix3<f64>,
    p_flange: Vector3<f64>,
}

#[inline]
fn axes(model: &RobotModel, q: &Joints) -> Axes {
    let (mut rot, mut pos) = super::fk::dh_start(model);
    let mut z = [Vector3::zeros(); 6];
    let mut o = [Vector3::zeros(); 6];
    for i in 0..6 {
        z[i] = rot.column(2).into_owned();
        o[i] = pos;
        super::fk::dh_step(&mut rot, &mut pos, &model.dh[i], q[i]);
    }
    super::fk::dh_finish(model, &mut rot, &mut pos);
    Axes {
        z,
        o,
        rot_flange: rot,
        p_flange: pos,
    }
}

#[inline]
fn jacobian_at(ax: &Axes, p_base: &Vector3<f64>) -> Matrix6<f64> {
    let mut j = Matrix6::zeros();
    for i in 0..6 {
        let lin = ax.z[i].cross(&(p_base - ax.o[i]));
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&ax.z[i]);
    }
    j
}

/// Geometric Jacobian of the flange, 6×6, in the **base** frame: rows 0–2 map joint
/// rates (rad/s) to the linear velocity of the flange origin (m/s), rows 3–5 to the
/// angular velocity (rad/s). Column i is `[z_{i−1} × (p − o_{i−1}); z_{i−1}]`.
pub fn jacobian_flange(model: &RobotModel, q: &Joints) -> Matrix6<f64> {
    let ax = axes(model, q);
    jacobian_at(&ax, &ax.p_flange)
}

/// Geometric Jacobian of the TCP given by `flange_from_tcp`, in the **base** frame:
/// linear velocity of the TCP origin (m/s) then angular velocity (rad/s).
pub fn jacobian_tcp(model: &RobotModel, q: &Joints, flange_from_tcp: &Iso3) -> Matrix6<f64> {
    let ax = axes(model, q);
    let p_tcp = ax.p_flange + ax.rot_flange * flange_from_tcp.translation.vector;
    jacobian_at(&ax, &p_tcp)
}

/// Flange Jacobian together with the flange rotation and position (base frame), from one
/// pass over the chain: what the iterative solvers need per step.
pub fn jacobian_flange_with_pose(
    model: &RobotModel,
    q: &Joints,
) -> (Matrix6<f64>, Matrix3<f64>, Vector3<f64>) {
    let ax = axes(model, q);
    (jacobian_at(&ax, &ax.p_flange), ax.rot_flange, ax.p_flange)
}

/// Yoshikawa manipulability `sqrt(det(J·Jᵀ))` of a 6×6 Jacobian.
///
/// For a square J this equals `|det J|`, which is what is computed (same value, no
/// rounding loss from forming J·Jᵀ). J mixes metres and radians, so the value depends
/// on the reference point (flange or TCP) and is meaningful for comparisons along a
/// path, not as an absolute figure. Zero exactly at a singularity.
#[inline]
pub fn manipulability(jacobian: &Matrix6<f64>) -> f64 {
    jacobian.determinant().abs()
}

/// Manipulability of the flange Jacobian at `q`.
pub fn manipulability_flange(model: &RobotModel, q: &Joints) -> f64 {
    manipulability(&jacobian_flange(model, q))
}

/// Distances to the three singularities of a UR arm (all zero exactly at the singularity).
///
/// For a UR-shaped DH table the flange Jacobian factors as
/// `det J = a2·a3·sin q3 · sin q5 · s` (up to sign), with `s` the `shoulder_m` distance
/// below, so the three measures are exactly the three factors that can vanish.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularityDistances {
    /// Wrist singularity: `|sin q5|` (dimensionless). Zero when the joint-4 and joint-6
    /// axes are parallel (q5 = 0 or π); then only q4 + q6 (or q4 − q6) is determined.
    pub wrist: f64,
    /// Elbow singularity: `|sin q3|` (dimensionless). Zero when upper arm and forearm are
    /// aligned (fully stretched, q3 = 0, or folded, q3 = π): the edge of the reach.
    pub elbow: f64,
    /// Shoulder singularity (m): distance of the wrist centre (frame-5 origin, where the
    /// joint-5 and joint-6 axes meet; Hawkins' `p05`) from the vertical plane that
    /// contains the base z axis and is perpendicular to the shoulder (joint-2) axis.
    ///
    /// A UR arm's wrist centre always sits `d4` to the side of that plane, so its
    /// horizontal distance from the base z axis is `sqrt(shoulder_m² + d4²)`
    /// ([`Self::wrist_centre_from_base_axis_m`]), never below `d4`; the singularity —
    /// the two shoulder branches of the IK merging — is at `shoulder_m = 0`, i.e. when
    /// that horizontal distance equals `d4`.
    pub shoulder_m: f64,
    /// Horizontal distance (m) of the wrist centre from the base z axis.
    pub wrist_centre_from_base_axis_m: f64,
}

impl SingularityDistances {
    /// The smallest of the two dimensionless measures and `shoulder_m / reach`, a single
    /// number for "how close to any singularity" (reach = |a2| + |a3|).
    pub fn min_normalised(&self, reach_m: f64) -> f64 {
        self.wrist
            .min(self.elbow)
            .min(self.shoulder_m / reach_m.max(f64::MIN_POSITIVE))
    }
}

/// Distances to the wrist, elbow and shoulder singularities at `q` (see
/// [`SingularityDistances`] for each measure).
pub fn singularity_distances(model: &RobotModel, q: &Joints) -> SingularityDistances {
    let ax = axes(model, q);
    if !model.is_ur_layout() {
        return general_singularity_distances(model, q, &ax);
    }
    // Wrist centre = origin of frame 5 = o[5]; shoulder plane normal = x1, the x axis of
    // frame 1, which is horizontal and perpendicular to the joint-2 axis z1.
    let o5 = ax.o[5];
    let x1 = {
        let theta = q[0] + model.dh[0].theta_offset_rad;
        Vector3::new(theta.cos(), theta.sin(), 0.0)
    };
    let shoulder_m = ((o5 - ax.o[1]).dot(&x1)).abs();
    let wrist_centre_from_base_axis_m = (o5.x * o5.x + o5.y * o5.y).sqrt();
    SingularityDistances {
        wrist: (q[4] + model.dh[4].theta_offset_rad).sin().abs(),
        elbow: (q[2] + model.dh[2].theta_offset_rad).sin().abs(),
        shoulder_m,
        wrist_centre_from_base_axis_m,
    }
}

/// The three measures for any arm with a spherical wrist (the wrist centre is the origin
/// of DH frame 4, where axes 4 and 5 meet): wrist `|sin θ5|`; elbow the sine of the
/// angle at the elbow between the shoulder (frame 1's origin, on axis 2) → elbow
/// (frame 2's, on axis 3) and elbow → wrist centre lines (0 when the arm is stretched or
/// folded); shoulder the wrist centre's distance from axis 1.
fn general_singularity_distances(
    model: &RobotModel,
    q: &Joints,
    ax: &Axes,
) -> SingularityDistances {
    let wc = ax.o[4];
    let upper = ax.o[2] - ax.o[1];
    let fore = wc - ax.o[2];
    let elbow = upper.cross(&fore).norm() / (upper.norm() * fore.norm()).max(f64::MIN_POSITIVE);
    let from_axis_1 = (wc - ax.o[0]).cross(&ax.z[0]).norm();
    SingularityDistances {
        wrist: (q[4] + model.dh[4].theta_offset_rad).sin().abs(),
        elbow,
        shoulder_m: from_axis_1,
        wrist_centre_from_base_axis_m: from_axis_1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::flange_rt;
    use crate::model::RobotPreset;

    #[test]
    fn determinant_factors_into_the_three_singularity_measures() {
        for preset in RobotPreset::ALL {
            let m = RobotModel::from_preset(preset);
            let [_, a2, a3, ..] = m.lengths_m();
            for q in [
                [0.3, -1.2, 0.9, 2.0, -0.4, 1.1],
                [-2.0, 0.4, -2.5, 0.1, 1.9, -3.0],
                [1.0, -0.3, 0.2, -1.0, 0.7, 0.0],
            ] {
                let det = jacobian_flange(&m, &q).determinant().abs();
                let s = singularity_distances(&m, &q);
                let expect = (a2 * a3).abs() * s.elbow * s.wrist * s.shoulder_m;
                assert!(
                    (det - expect).abs() < 1e-12,
                    "{preset:?} det={det} expect={expect}"
                );
                let d4 = m.lengths_m()[3];
                let r = (s.shoulder_m.powi(2) + d4 * d4).sqrt();
                assert!((r - s.wrist_centre_from_base_axis_m).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn tcp_jacobian_linear_part_matches_finite_differences() {
        let m = RobotModel::ur10();
        let flange_from_tcp = crate::math::iso_from_xyz_rpy([0.01, -0.02, 0.15], [0.1, 0.2, 0.3]);
        let q = [0.3, -1.2, 0.9, 2.0, -0.4, 1.1];
        let j = jacobian_tcp(&m, &q, &flange_from_tcp);
        let p = |q: &Joints| {
            let (r, p) = flange_rt(&m, q);
            p + r * flange_from_tcp.translation.vector
        };
        let h = 1e-6;
        for i in 0..6 {
            let mut qp = q;
            let mut qm = q;
            qp[i] += h;
            qm[i] -= h;
            let d = (p(&qp) - p(&qm)) / (2.0 * h);
            let col = j.fixed_view::<3, 1>(0, i);
            assert!((d - col).norm() < 1e-8, "joint {i}");
        }
    }
}
