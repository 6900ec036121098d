//! Which closed form a 6R chain has: read from its joint axes at `q = 0`.
//!
//! - **OPW** (ortho-parallel basis, spherical wrist; see [`super::OpwIk`]): axis 1 ⟂
//!   axis 2, axis 2 ∥ axis 3, axis 4 ⟂ axis 3, axes 4, 5, 6 through one point with 4 ⟂ 5
//!   and 5 ⟂ 6. KUKA, ABB, Fanuc, Stäubli, Yaskawa arms. The parameters are extracted
//!   and the fit is checked: the OPW model's FK against the chain's at seeded joint
//!   values (two serial chains with the same axis lines and the same tip at `q = 0` have
//!   the same FK everywhere, so a fit error above rounding means the tolerances let a
//!   near-OPW arm through; callers then refine numerically).
//! - **UR type**: axis 1 ⟂ axis 2 and intersecting it, axes 2, 3, 4 parallel, axis 5 ⟂
//!   and meeting axis 4, axis 6 ⟂ and meeting axis 5 (the layout of
//!   [`super::UrIk`]).
//! - **General**: anything else; only the numeric IK applies, and its solution set may
//!   be incomplete.
//!
//! ## How the OPW frame is chosen
//! The OPW frame's origin is the point of axis 1 nearest the base origin; its z axis is
//! ±axis 1, the sign making the shoulder height `c1` ≥ 0; its y axis is ±axis 2, the
//! sign making `a1` ≥ 0. Axis 4's OPW sense makes `c3` ≥ 0; axis 5's makes |offset 4| ≤
//! π/2, axis 6's |offset 5| ≤ π/2, and offset 6 aligns the OPW flange with the tip when
//! the tip's z axis is axis 6. The signs are then the chain axes' senses against these.

use crate::math::{Joints, Matrix3, Vector3};

use super::{Chain, OpwIk, OpwParameters, chain_axes, chain_rt, iso_from_rt, opw_fk_internal};

/// Tolerances of the classification.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClassifyTolerances {
    /// Axes closer than this to the condition count as parallel, perpendicular (|sin| or
    /// |cos| of the angle between them).
    pub angle_tol: f64,
    /// Lines closer than this (m) count as intersecting.
    pub length_tol_m: f64,
}

impl Default for ClassifyTolerances {
    /// 1e-6 and 1e-6 m: URDF files give angles to 6 or more digits (`1.570796`).
    fn default() -> Self {
        Self {
            angle_tol: 1e-6,
            length_tol_m: 1e-6,
        }
    }
}

/// A geometric condition a class needs, by joint numbers (1-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AxisCondition {
    /// The two axes are perpendicular.
    Perpendicular(usize, usize),
    /// The two axes are parallel.
    Parallel(usize, usize),
    /// The two axis lines meet.
    Intersect(usize, usize),
    /// Axes 4, 5, 6 meet in one point.
    WristPoint,
    /// The upper arm (axis 2 to axis 3) has a length.
    UpperArm,
    /// The OPW model reproduces the chain's FK (within 1e-6 m and rad).
    OpwFit,
}

impl std::fmt::Display for AxisCondition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Perpendicular(a, b) => write!(f, "axes {a} and {b} perpendicular"),
            Self::Parallel(a, b) => write!(f, "axes {a} and {b} parallel"),
            Self::Intersect(a, b) => write!(f, "axes {a} and {b} intersecting"),
            Self::WristPoint => f.write_str("axes 4, 5 and 6 through one point"),
            Self::UpperArm => f.write_str("axes 2 and 3 apart"),
            Self::OpwFit => f.write_str("the OPW model matching the chain's FK"),
        }
    }
}

/// The first condition of a class that a chain fails, and by how much.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mismatch {
    /// What is needed.
    pub condition: AxisCondition,
    /// The measured value (|cos|, |sin| or metres, as the condition is stated).
    pub value: f64,
    /// The tolerance it was held to.
    pub tol: f64,
}

impl std::fmt::Display for Mismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "needs {}: off by {:.3e} (tolerance {:.0e})",
            self.condition, self.value, self.tol
        )
    }
}

/// An OPW chain's solver and how well the OPW model fits the chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpwFit {
    /// The solver, in the chain's base and tip frames.
    pub ik: OpwIk,
    /// Worst tip position difference (m) between the OPW model and the chain over the
    /// seeded check configurations.
    pub max_pos_err_m: f64,
    /// Worst tip rotation difference (rad) likewise.
    pub max_rot_err_rad: f64,
}

/// What kind of closed form a chain has.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ChainClass {
    /// Ortho-parallel with a spherical wrist: [`OpwIk`] solves it, all 8 branches.
    Opw(OpwFit),
    /// Three parallel axes, the UR layout.
    UrType,
    /// No closed form known here; `opw` and `ur` say why each class does not apply.
    General {
        /// The OPW condition that fails.
        opw: Mismatch,
        /// The UR condition that fails.
        ur: Mismatch,
    },
}

impl ChainClass {
    /// Stable name: `opw`, `ur`, `general`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Opw(_) => "opw",
            Self::UrType => "ur",
            Self::General { .. } => "general",
        }
    }
}

type Line = (Vector3<f64>, Vector3<f64>);

/// Closest points `(on a, on b)` of two lines, `None` when parallel.
fn closest_points(a: &Line, b: &Line) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let w = a.0 - b.0;
    let cb = a.1.dot(&b.1);
    let denom = 1.0 - cb * cb;
    if denom < 1e-12 {
        return None;
    }
    let d = a.1.dot(&w);
    let e = b.1.dot(&w);
    let ta = (cb * e - d) / denom;
    let tb = (e - cb * d) / denom;
    Some((a.0 + a.1 * ta, b.0 + b.1 * tb))
}

fn line_distance_m(a: &Line, b: &Line) -> f64 {
    match closest_points(a, b) {
        Some((pa, pb)) => (pa - pb).norm(),
        None => (a.0 - b.0).cross(&a.1).norm(),
    }
}

struct Checks<'a> {
    axes: &'a [Line; 6],
    tol: ClassifyTolerances,
}

impl Checks<'_> {
    fn perpendicular(&self, a: usize, b: usize) -> Result<(), Mismatch> {
        let v = self.axes[a - 1].1.dot(&self.axes[b - 1].1).abs();
        self.hold(AxisCondition::Perpendicular(a, b), v, self.tol.angle_tol)
    }

    fn parallel(&self, a: usize, b: usize) -> Result<(), Mismatch> {
        let v = self.axes[a - 1].1.cross(&self.axes[b - 1].1).norm();
        self.hold(AxisCondition::Parallel(a, b), v, self.tol.angle_tol)
    }

    fn intersect(&self, a: usize, b: usize) -> Result<(), Mismatch> {
        let v = line_distance_m(&self.axes[a - 1], &self.axes[b - 1]);
        self.hold(AxisCondition::Intersect(a, b), v, self.tol.length_tol_m)
    }

    fn hold(&self, condition: AxisCondition, value: f64, tol: f64) -> Result<(), Mismatch> {
        if value <= tol {
            Ok(())
        } else {
            Err(Mismatch {
                condition,
                value,
                tol,
            })
        }
    }
}

fn sign_or_plus(v: f64, tol: f64) -> f64 {
    if v < -tol { -1.0 } else { 1.0 }
}

fn ry(a_rad: f64) -> Matrix3<f64> {
    let (s, c) = a_rad.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

fn rz(a_rad: f64) -> Matrix3<f64> {
    let (s, c) = a_rad.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The OPW parameters and frames of a chain that passed the OPW axis conditions.
fn extract_opw(
    chain: &Chain,
    axes: &[Line; 6],
    tol: &ClassifyTolerances,
) -> Result<OpwIk, Mismatch> {
    let lt = tol.length_tol_m;
    let (p1, a1) = axes[0];
    let origin = p1 - a1 * p1.dot(&a1);
    let on2 = closest_points(&axes[0], &axes[1]).map_or(axes[1].0, |(_, on2)| on2);
    let e1 = sign_or_plus((on2 - origin).dot(&a1), lt);
    let z = a1 * e1;
    let a2_perp = (axes[1].1 - z * axes[1].1.dot(&z)).normalize();
    let e2 = sign_or_plus((on2 - origin).dot(&a2_perp.cross(&z)), lt);
    let y = a2_perp * e2;
    let x = y.cross(&z);
    let rot = Matrix3::from_columns(&[x, y, z]);
    let to_opw = |v: &Vector3<f64>| rot.transpose() * (v - origin);
    let dir_opw = |v: &Vector3<f64>| rot.transpose() * v;
    let j2 = to_opw(&on2);
    let (a1_m, c1_m) = (j2.x, j2.z);
    let j3 = to_opw(&axes[2].0);
    let (dx, dz) = (j3.x - a1_m, j3.z - c1_m);
    let c2_m = dx.hypot(dz);
    if c2_m <= lt {
        return Err(Mismatch {
            condition: AxisCondition::UpperArm,
            value: c2_m,
            tol: lt,
        });
    }
    let theta2_0 = dx.atan2(dz);
    let s3 = sign_or_plus(dir_opw(&axes[2].1).y, 0.0);
    let wrist = closest_points(&axes[3], &axes[4]).map_or(axes[4].0, |(_, on5)| on5);
    let c = to_opw(&wrist);
    let b_m = c.y;
    let (wx, wz) = (c.x - j3.x, c.z - j3.z);
    let a4 = dir_opw(&axes[3].1);
    let e4 = sign_or_plus(wx * a4.x + wz * a4.z, lt);
    let z4 = a4 * e4;
    let phi0 = z4.x.atan2(z4.z);
    let theta3_0 = phi0 - theta2_0;
    let (sp, cp) = phi0.sin_cos();
    let a2_m = wx * cp - wz * sp;
    let c3_m = wx * sp + wz * cp;
    let rc0 = ry(phi0);
    let a5 = rc0.transpose() * dir_opw(&axes[4].1);
    let e5 = sign_or_plus(a5.y, tol.angle_tol);
    let theta4_0 = (-e5 * a5.x).atan2(e5 * a5.y);
    let rw0 = rc0 * rz(theta4_0);
    let a6 = rw0.transpose() * dir_opw(&axes[5].1);
    let e6 = sign_or_plus(a6.z, tol.angle_tol);
    let theta5_0 = (e6 * a6.x).atan2(e6 * a6.z);
    let r6 = rw0 * ry(theta5_0);
    let z6 = r6.column(2).into_owned();
    let (rt_base, pt_base) = chain_rt(chain, &[0.0; 6]);
    let rt = rot.transpose() * rt_base;
    let pt = to_opw(&pt_base);
    let c4_m = (pt - c).dot(&z6);
    let m = r6.transpose() * rt;
    let theta6_0 = if m[(2, 2)] > 1.0 - tol.angle_tol {
        m[(1, 0)].atan2(m[(0, 0)])
    } else {
        0.0
    };
    let re0 = r6 * rz(theta6_0);
    let pe0 = c + z6 * c4_m;
    let flange_from_tip = iso_from_rt(&(re0.transpose() * rt), &(re0.transpose() * (pt - pe0)));
    let params = OpwParameters {
        a1_m,
        a2_m,
        b_m,
        c1_m,
        c2_m,
        c3_m,
        c4_m,
        offsets_rad: [0.0, -theta2_0, -theta3_0, -theta4_0, -theta5_0, -theta6_0],
        signs: [e1, e2, s3, e4, e5, e6],
    };
    Ok(OpwIk::new(
        params,
        iso_from_rt(&rot, &origin),
        flange_from_tip,
    ))
}

/// The worst position (m) and rotation (rad) difference between the OPW model and the
/// chain over 32 fixed pseudo-random configurations in (−π, π).
fn opw_fit_error(chain: &Chain, ik: &OpwIk) -> (f64, f64) {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 * std::f64::consts::PI
            - std::f64::consts::PI
    };
    let (mut ep, mut er) = (0.0_f64, 0.0_f64);
    let opw_from_base = ik.base_from_opw().inverse();
    for _ in 0..32 {
        let q: Joints = std::array::from_fn(|_| next());
        let (r, p) = chain_rt(chain, &q);
        let want = opw_from_base * iso_from_rt(&r, &p) * ik.flange_from_tip().inverse();
        let (ro, po) = opw_fk_internal(ik.params(), &ik.internal(&q));
        let (dp, dr) = crate::math::pose_error_rt(
            &ro,
            &po,
            &want.rotation.to_rotation_matrix().into_inner(),
            &want.translation.vector,
        );
        ep = ep.max(dp);
        er = er.max(dr);
    }
    (ep, er)
}

fn opw_conditions(c: &Checks) -> Result<(), Mismatch> {
    c.perpendicular(1, 2)?;
    c.parallel(2, 3)?;
    c.perpendicular(3, 4)?;
    c.perpendicular(4, 5)?;
    c.perpendicular(5, 6)?;
    c.intersect(4, 5)?;
    c.intersect(5, 6)?;
    let p45 = closest_points(&c.axes[3], &c.axes[4]).map(|(_, on5)| on5);
    let p56 = closest_points(&c.axes[4], &c.axes[5]).map(|(on5, _)| on5);
    if let (Some(a), Some(b)) = (p45, p56) {
        c.hold(
            AxisCondition::WristPoint,
            (a - b).norm(),
            c.tol.length_tol_m,
        )?;
    }
    Ok(())
}

fn ur_conditions(c: &Checks) -> Result<(), Mismatch> {
    c.perpendicular(1, 2)?;
    c.intersect(1, 2)?;
    c.parallel(2, 3)?;
    c.parallel(3, 4)?;
    c.perpendicular(4, 5)?;
    c.intersect(4, 5)?;
    c.perpendicular(5, 6)?;
    c.intersect(5, 6)?;
    Ok(())
}

/// Classifies a chain (see the module docs).
pub fn classify_chain(chain: &Chain, tol: &ClassifyTolerances) -> ChainClass {
    let axes = chain_axes(chain, &[0.0; 6]);
    let checks = Checks {
        axes: &axes,
        tol: *tol,
    };
    let opw = opw_conditions(&checks).and_then(|()| {
        let ik = extract_opw(chain, &axes, tol)?;
        let (max_pos_err_m, max_rot_err_rad) = opw_fit_error(chain, &ik);
        let worst = max_pos_err_m.max(max_rot_err_rad);
        checks.hold(AxisCondition::OpwFit, worst, 1e-6)?;
        Ok(OpwFit {
            ik,
            max_pos_err_m,
            max_rot_err_rad,
        })
    });
    let opw = match opw {
        Ok(fit) => return ChainClass::Opw(fit),
        Err(m) => m,
    };
    match ur_conditions(&checks) {
        Ok(()) => ChainClass::UrType,
        Err(ur) => ChainClass::General { opw, ur },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{ChainJoint, opw_kuka_kr6_r700_sixx};
    use crate::math::{Iso3, Translation3, Unit, UnitQuaternion};
    use crate::model::RobotModel;

    /// The canonical OPW chain of `p` (all link frames aligned at internal zero) with
    /// its offsets and signs folded into the joint origins and axes.
    fn chain_of(p: &OpwParameters) -> Chain {
        let t = |x: f64, y: f64, z: f64| Translation3::new(x, y, z);
        let origins = [
            t(0.0, 0.0, 0.0),
            t(p.a1_m, p.b_m, p.c1_m),
            t(0.0, 0.0, p.c2_m),
            t(p.a2_m, 0.0, p.c3_m),
            t(0.0, 0.0, 0.0),
            t(0.0, 0.0, 0.0),
        ];
        let axes = [
            Vector3::z(),
            Vector3::y(),
            Vector3::y(),
            Vector3::z(),
            Vector3::y(),
            Vector3::z(),
        ];
        let joints = std::array::from_fn(|i| {
            let turn =
                UnitQuaternion::from_axis_angle(&Unit::new_normalize(axes[i]), -p.offsets_rad[i]);
            ChainJoint {
                parent_from_joint_zero: Iso3::from_parts(origins[i], turn),
                axis: Unit::new_normalize(axes[i] * p.signs[i]),
            }
        });
        Chain::new(
            joints,
            Iso3::from_parts(t(0.0, 0.0, p.c4_m), UnitQuaternion::identity()),
        )
        .unwrap()
    }

    #[test]
    fn the_canonical_kr6_chain_gives_back_its_parameters() {
        let p = opw_kuka_kr6_r700_sixx();
        let class = classify_chain(&chain_of(&p), &ClassifyTolerances::default());
        let ChainClass::Opw(fit) = class else {
            panic!("{class:?}");
        };
        let got = fit.ik.params();
        for (a, b) in [
            (got.a1_m, p.a1_m),
            (got.a2_m, p.a2_m),
            (got.b_m, p.b_m),
            (got.c1_m, p.c1_m),
            (got.c2_m, p.c2_m),
            (got.c3_m, p.c3_m),
            (got.c4_m, p.c4_m),
        ] {
            assert!((a - b).abs() < 1e-12, "{got:?}");
        }
        assert_eq!(got.signs, p.signs);
        for i in 0..6 {
            assert!(
                (got.offsets_rad[i] - p.offsets_rad[i]).abs() < 1e-12,
                "{got:?}"
            );
        }
        assert!(
            fit.max_pos_err_m < 1e-12 && fit.max_rot_err_rad < 1e-12,
            "{fit:?}"
        );
    }

    #[test]
    fn ur10_is_ur_type_not_opw() {
        let chain = Chain::from_dh(&RobotModel::ur10().dh);
        let class = classify_chain(&chain, &ClassifyTolerances::default());
        assert_eq!(class, ChainClass::UrType);
    }
}
