//! A [`Chain`] written as a standard-DH table between two fixed frames: the bridge from
//! a URDF to every DH-based algorithm (FK, Jacobian, the UR closed form, numeric IK).
//!
//! Any serial chain of revolute joints has a standard-DH description once the base and
//! tip frames are free: frame `i − 1`'s z axis is joint `i`'s axis (same sense), its x
//! axis the common normal to the next axis. Method (J. J. Craig, *Introduction to
//! Robotics*, §3.4; Spong, Hutchinson, Vidyasagar, *Robot Modeling and Control*, §3.2),
//! on the axis lines at `q = 0`:
//!
//! - Frame 0: origin the point of axis 1 nearest the base origin, x along frame 1's x.
//! - Frame `i` (1–5): z along axis `i + 1`; x along `zᵢ₋₁ × zᵢ` (skew or intersecting
//!   axes) or along the perpendicular from frame `i − 1`'s origin (parallel axes; then
//!   `dᵢ = 0`); of the two senses the one nearer `xᵢ₋₁` (smaller joint offset);
//!   origin where the common normal meets axis `i + 1`.
//! - Frame 6: z along axis 6 (`α6 = a6 = 0`), origin the tip's foot on axis 6, x the
//!   tip's x axis made perpendicular (frame 5's x when the tip's x is along axis 6).
//!
//! Angles within [`SNAP_TOL`] of a multiple of π/2 are snapped to it and lengths are
//! rounded to the picometre ([`LENGTH_GRID_PER_M`]), so a table written in DH, or decimal
//! lengths written in a URDF, come back as the same numbers; the FK moves by less than
//! 1e-12 m.

use std::f64::consts::FRAC_PI_2;

use crate::math::{Iso3, Matrix3, Vector3};
use crate::model::DhRow;

use super::{Chain, chain_axes, chain_rt, iso_from_rt};

/// Angles (rad) this close to a multiple of π/2 are snapped to it.
pub const SNAP_TOL: f64 = 1e-12;

/// DH lengths are rounded to multiples of `1 / LENGTH_GRID_PER_M` metres (a picometre).
pub const LENGTH_GRID_PER_M: f64 = 1e12;

/// `base_from_tip = base_from_dh0 · DH(q) · flange_from_tip`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DhForm {
    /// DH frame 0 in the chain's base frame.
    pub base_from_dh0: Iso3,
    /// The six rows (`theta_offset_rad` carries the joint offsets).
    pub dh: [DhRow; 6],
    /// The chain's tip in DH frame 6 (the DH flange).
    pub flange_from_tip: Iso3,
}

fn snap_angle(a: f64) -> f64 {
    let k = (a / FRAC_PI_2).round();
    if (a - k * FRAC_PI_2).abs() < SNAP_TOL {
        // `+ 0.0` turns −0 into 0.
        k * FRAC_PI_2 + 0.0
    } else {
        a
    }
}

fn snap_length(v: f64) -> f64 {
    (v * LENGTH_GRID_PER_M).round() / LENGTH_GRID_PER_M + 0.0
}

/// Any unit vector perpendicular to `z`.
fn perpendicular(z: &Vector3<f64>) -> Vector3<f64> {
    let t = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    z.cross(&t).normalize()
}

/// Signed angle from `a` to `b` about `axis` (all unit, `a`, `b` ⟂ `axis`).
fn angle_about(a: &Vector3<f64>, b: &Vector3<f64>, axis: &Vector3<f64>) -> f64 {
    a.cross(b).dot(axis).atan2(a.dot(b))
}

/// The DH form of a chain (see the module docs).
pub fn dh_from_chain(chain: &Chain) -> DhForm {
    let axes = chain_axes(chain, &[0.0; 6]);
    let (rt, pt) = chain_rt(chain, &[0.0; 6]);
    let z: [Vector3<f64>; 6] = std::array::from_fn(|i| axes[i].1);
    // Origins o[0..=6] and x axes x[0..=6] of the DH frames, base coordinates.
    let mut o = [Vector3::zeros(); 7];
    let mut x = [Vector3::zeros(); 7];
    let mut d = [0.0; 6];
    let mut a = [0.0; 6];
    o[0] = axes[0].0 - z[0] * axes[0].0.dot(&z[0]);
    for i in 1..6 {
        let (zp, zi, pi) = (z[i - 1], z[i], axes[i].0);
        let n = zp.cross(&zi);
        let (foot_prev, foot_next, dir) = if n.norm() > 1e-9 {
            // Closest points of the two axis lines.
            let w = o[i - 1] - pi;
            let cb = zp.dot(&zi);
            let denom = 1.0 - cb * cb;
            let (dd, e) = (zp.dot(&w), zi.dot(&w));
            let tp = (cb * e - dd) / denom;
            let tn = (e - cb * dd) / denom;
            (o[i - 1] + zp * tp, pi + zi * tn, n.normalize())
        } else {
            let foot = pi + zi * (o[i - 1] - pi).dot(&zi);
            let v = foot - o[i - 1];
            let dir = if v.norm() > 1e-12 {
                v.normalize()
            } else if i > 1 {
                x[i - 1]
            } else {
                perpendicular(&zp)
            };
            (o[i - 1], foot, dir)
        };
        let prev_x = if i > 1 { x[i - 1] } else { dir };
        x[i] = if dir.dot(&prev_x) < 0.0 { -dir } else { dir };
        if i == 1 {
            x[0] = x[1];
        }
        o[i] = foot_next;
        d[i - 1] = (foot_prev - o[i - 1]).dot(&zp);
        a[i - 1] = (foot_next - foot_prev).dot(&x[i]);
    }
    // Frame 6: along axis 6 through the tip's foot, x from the tip.
    let z5 = z[5];
    let foot = o[5] + z5 * (pt - o[5]).dot(&z5);
    o[6] = foot;
    d[5] = (foot - o[5]).dot(&z5);
    let tip_x = rt.column(0).into_owned();
    let xt = tip_x - z5 * tip_x.dot(&z5);
    x[6] = if xt.norm() > 1e-9 {
        xt.normalize()
    } else {
        x[5]
    };
    let mut dh = [DhRow {
        a_m: 0.0,
        d_m: 0.0,
        alpha_rad: 0.0,
        theta_offset_rad: 0.0,
    }; 6];
    for i in 0..6 {
        let (zp, zi) = (z[i], if i < 5 { z[i + 1] } else { z5 });
        dh[i] = DhRow {
            a_m: snap_length(a[i]),
            d_m: snap_length(d[i]),
            alpha_rad: snap_angle(angle_about(&zp, &zi, &x[i + 1])),
            theta_offset_rad: snap_angle(angle_about(&x[i], &x[i + 1], &zp)),
        };
    }
    let frame = |k: usize, zk: &Vector3<f64>| {
        let r = Matrix3::from_columns(&[x[k], zk.cross(&x[k]), *zk]);
        iso_from_rt(&r, &o[k])
    };
    let base_from_dh0 = frame(0, &z[0]);
    let base_from_dh6 = frame(6, &z5);
    let base_from_tip = iso_from_rt(&rt, &pt);
    DhForm {
        base_from_dh0,
        dh,
        flange_from_tip: base_from_dh6.inverse() * base_from_tip,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{ChainJoint, base_from_flange, chain_base_from_tip};
    use crate::math::{Joints, Translation3, Unit, UnitQuaternion, pose_error};
    use crate::model::RobotModel;
    use rand::{Rng, SeedableRng};

    fn check_form(chain: &Chain, form: &DhForm, seed: u64) -> f64 {
        let mut model = RobotModel::ur10();
        model.dh = form.dh;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut worst: f64 = 0.0;
        for _ in 0..500 {
            let q: Joints = std::array::from_fn(|_| rng.random_range(-6.3..6.3));
            let via_dh = form.base_from_dh0 * base_from_flange(&model, &q) * form.flange_from_tip;
            let (p, r) = pose_error(&via_dh, &chain_base_from_tip(chain, &q));
            worst = worst.max(p).max(r);
        }
        worst
    }

    #[test]
    fn a_dh_table_comes_back_exactly() {
        let model = RobotModel::ur10();
        let form = dh_from_chain(&Chain::from_dh(&model.dh));
        assert_eq!(form.dh, model.dh);
        let (p, r) = pose_error(&form.base_from_dh0, &Iso3::identity());
        assert!(p < 1e-15 && r < 1e-7);
        let (p, r) = pose_error(&form.flange_from_tip, &Iso3::identity());
        assert!(p < 1e-15 && r < 1e-7, "{:?}", form.flange_from_tip);
    }

    #[test]
    fn random_chains_have_a_dh_form_with_the_same_fk() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for k in 0..20 {
            let mut v = || {
                Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
            };
            let joints = std::array::from_fn(|_| ChainJoint {
                parent_from_joint_zero: Iso3::from_parts(
                    Translation3::from(v() * 0.3),
                    UnitQuaternion::from_scaled_axis(v() * 2.0),
                ),
                axis: Unit::new_normalize(v()),
            });
            let tip = Iso3::from_parts(
                Translation3::from(v() * 0.1),
                UnitQuaternion::from_scaled_axis(v()),
            );
            let chain = Chain::new(joints, tip).unwrap();
            let worst = check_form(&chain, &dh_from_chain(&chain), k);
            assert!(worst < 1e-11, "chain {k}: {worst:e}");
        }
    }
}
