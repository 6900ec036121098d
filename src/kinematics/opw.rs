//! Closed-form IK of ortho-parallel arms with a spherical wrist (OPW), every branch.
//!
//! Method: M. Brandstötter, A. Angerer, M. Hofbaur, "An Analytical Solution of the
//! Inverse Kinematics Problem of Industrial Serial Manipulators with an Ortho-parallel
//! Basis and a Spherical Wrist", Austrian Robotics Workshop 2014; parameter and sign
//! conventions as in ROS-Industrial's `opw_kinematics` (J. Meyer), whose example
//! parameter sets (KUKA KR6 R700 sixx, ABB IRB 2400) the tests use.
//!
//! ## The model
//! Seven lengths: `c1` shoulder height, `a1` shoulder forward offset, `b` lateral offset,
//! `c2` upper arm, `c3` forearm along axis 4, `a2` elbow offset across it, `c4` wrist
//! centre to flange. In the OPW frame (z up along axis 1), at the internal angles θ:
//! the wrist centre is `Rz(θ1)·(a1 + c2·sin θ2 + k·sin(θ2+θ3+ψ3), b, c1 + c2·cos θ2 +
//! k·cos(θ2+θ3+ψ3))` with `k = √(a2² + c3²)`, `ψ3 = atan2(a2, c3)`; the flange rotation
//! is `Rz(θ1)·Ry(θ2+θ3)·Rz(θ4)·Ry(θ5)·Rz(θ6)` and the flange origin lies `c4` along its
//! z axis from the wrist centre. A robot's joint values are `q = (θ + offset)·sign`,
//! `θ = sign·q − offset` per joint.
//!
//! ## The solution
//! 1. **θ1**: the wrist centre `C = p − c4·z_flange` seen from above; two shoulder
//!    branches, facing it (`Front`) and reaching back over the base axis (`Back`).
//! 2. **θ3, θ2**: a planar two-link problem from the shoulder to `C`; the law of cosines
//!    gives θ3 (elbow up/down); θ2 follows by `atan2` from θ3 without a second `acos`.
//! 3. **θ4, θ5, θ6**: `Rz(θ4)·Ry(θ5)·Rz(θ6) = (Rz(θ1)·Ry(θ2+θ3))ᵀ·R`; θ5 =
//!    `atan2(±√(m02² + m12²), m22)` (wrist no-flip/flip), θ4 = `atan2(m12, m02)`, then θ6
//!    from the remaining rotation, so the flange rotation is reproduced whatever θ4 is.
//!
//! ## Degenerate cases (flagged, never NaN)
//! - **Wrist singular** (`|sin θ5| <` [`WRIST_SINGULAR_TOL`]): only θ4 ± θ6 is determined;
//!   θ6 is the caller's `q6_hint_rad` and θ4 takes the rest; both wrist branches coincide.
//! - **Shoulder**: the wrist centre on axis 1 (with `b = 0`) leaves θ1 free; the
//!   direction of the flange's x axis is used, flagged. Inside the cylinder of radius
//!   `|b|` about axis 1 the target is unreachable.
//! - **Elbow** (`|sin(θ3 + ψ3)| <` [`ELBOW_SINGULAR_TOL`]): stretched or folded, both
//!   elbow branches coincide; flagged.
//! - `acos` arguments up to [`CLAMP_TOL`] beyond ±1 are clamped; beyond, the branch is
//!   unreachable, reported with the distance as [`Unreachable`].

use std::f64::consts::PI;

use crate::math::{Iso3, Joints, Matrix3, Vector3};

use super::{
    CLAMP_TOL, Degeneracy, ELBOW_SINGULAR_TOL, Elbow, Unreachable, UnreachableCause,
    WRIST_SINGULAR_TOL, Wrist, ik_analytic::wrap_pi_fast, iso_from_rt,
};

/// The OPW parameters of an arm (see the module docs), lengths in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpwParameters {
    /// Shoulder (axis 2) offset from axis 1, along the arm.
    pub a1_m: f64,
    /// Elbow offset, across axis 4.
    pub a2_m: f64,
    /// Lateral offset of the wrist centre, along axis 2.
    pub b_m: f64,
    /// Shoulder height along axis 1.
    pub c1_m: f64,
    /// Upper arm, axis 2 to axis 3.
    pub c2_m: f64,
    /// Forearm, axis 3 to the wrist centre along axis 4.
    pub c3_m: f64,
    /// Wrist centre to flange along axis 6.
    pub c4_m: f64,
    /// Joint offsets (rad): `θ = sign·q − offset`.
    pub offsets_rad: [f64; 6],
    /// Joint senses, each `1.0` or `-1.0`.
    pub signs: [f64; 6],
}

/// Shoulder branch of an OPW solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OpwShoulder {
    /// The arm faces the wrist centre.
    Front,
    /// The arm reaches back over axis 1 (θ1 turned by π).
    Back,
}

/// One of the eight OPW branches: index `4·shoulder + 2·elbow + wrist` (Front, Up,
/// NoFlip = 0). `Up` puts the elbow above the shoulder–wrist line (towards +z of the OPW
/// frame when the arm reaches forward); `NoFlip` is internal θ5 ≥ 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct OpwBranch {
    /// Front or back.
    pub shoulder: OpwShoulder,
    /// Elbow up or down.
    pub elbow: Elbow,
    /// Wrist flip or not.
    pub wrist: Wrist,
}

const OPW_LABELS: [&str; 8] = [
    "F-U-N", "F-U-F", "F-D-N", "F-D-F", "B-U-N", "B-U-F", "B-D-N", "B-D-F",
];

impl OpwBranch {
    /// The branch index `0..8`.
    pub fn index(self) -> usize {
        let s = usize::from(self.shoulder == OpwShoulder::Back);
        let e = usize::from(self.elbow == Elbow::Down);
        let w = usize::from(self.wrist == Wrist::Flip);
        4 * s + 2 * e + w
    }

    /// Short stable label: shoulder `F`/`B`, elbow `U`/`D`, wrist `N`/`F` (`"F-U-N"`).
    pub fn label(self) -> &'static str {
        OPW_LABELS[self.index()]
    }
}

/// One OPW solution: joint values in (−π, π], branch and flags.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpwSolution {
    /// Joint values (rad), the robot's own (offsets and signs applied), in (−π, π].
    pub q: Joints,
    /// Which branch.
    pub branch: OpwBranch,
    /// Degenerate cases it sits on.
    pub degeneracy: Degeneracy,
}

/// Up to eight OPW solutions, fixed capacity, in branch-index order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpwSolutions {
    solutions: [OpwSolution; 8],
    len: usize,
    /// `Some` when no branch reaches the target (then there are no solutions).
    pub unreachable: Option<Unreachable>,
}

impl OpwSolutions {
    fn empty() -> Self {
        Self {
            solutions: [OpwSolution {
                q: [0.0; 6],
                branch: OpwBranch {
                    shoulder: OpwShoulder::Front,
                    elbow: Elbow::Up,
                    wrist: Wrist::NoFlip,
                },
                degeneracy: Degeneracy::default(),
            }; 8],
            len: 0,
            unreachable: None,
        }
    }

    /// The solutions found.
    pub fn as_slice(&self) -> &[OpwSolution] {
        &self.solutions[..self.len]
    }

    /// Number of solutions (0..=8).
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` when no branch reaches the target.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// The OPW solver of one arm: its parameters plus where the OPW frames sit in the
/// chain's base and tip frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpwIk {
    params: OpwParameters,
    base_from_opw: Iso3,
    flange_from_tip: Iso3,
    opw_from_base_rot: Matrix3<f64>,
    opw_from_base_pos: Vector3<f64>,
    tip_from_flange_rot: Matrix3<f64>,
    tip_from_flange_pos: Vector3<f64>,
    /// `√(a2² + c3²)`, the shoulder-side length of the forearm.
    k_m: f64,
    /// `a2² + c3²`.
    k2_m2: f64,
    /// `atan2(a2, c3)`.
    psi3_rad: f64,
}

/// Flange rotation and position in the OPW frame at internal angles `theta` (rad).
pub fn opw_fk_internal(p: &OpwParameters, theta: &Joints) -> (Matrix3<f64>, Vector3<f64>) {
    let [s1, s2, s3, s4, s5, s6] = theta.map(f64::sin);
    let [c1, c2, c3, c4, c5, c6] = theta.map(f64::cos);
    let psi3 = p.a2_m.atan2(p.c3_m);
    let k = p.a2_m.hypot(p.c3_m);
    let (s23p, c23p) = (theta[1] + theta[2] + psi3).sin_cos();
    let cx1 = p.c2_m * s2 + k * s23p + p.a1_m;
    let cz1 = p.c2_m * c2 + k * c23p;
    let cx0 = cx1 * c1 - p.b_m * s1;
    let cy0 = cx1 * s1 + p.b_m * c1;
    let cz0 = cz1 + p.c1_m;
    let (s23, c23) = (s2 * c3 + c2 * s3, c2 * c3 - s2 * s3);
    let r0c = Matrix3::new(
        c1 * c23,
        -s1,
        c1 * s23,
        s1 * c23,
        c1,
        s1 * s23,
        -s23,
        0.0,
        c23,
    );
    let rce = Matrix3::new(
        c4 * c5 * c6 - s4 * s6,
        -c4 * c5 * s6 - s4 * c6,
        c4 * s5,
        s4 * c5 * c6 + c4 * s6,
        -s4 * c5 * s6 + c4 * c6,
        s4 * s5,
        -s5 * c6,
        s5 * s6,
        c5,
    );
    let r = r0c * rce;
    let pos = Vector3::new(cx0, cy0, cz0) + r.column(2) * p.c4_m;
    (r, pos)
}

/// The planar shoulder-to-wrist problem for one shoulder branch, solved once for both
/// elbows: `θ2 = dir ∓ β`, `θ3 = ±γ − ψ3`.
#[derive(Clone, Copy)]
struct Planar {
    dir_rad: f64,
    beta_rad: f64,
    gamma_rad: f64,
    elbow_singular: bool,
}

impl OpwIk {
    /// [`Planar`] for the wrist centre at `(x, z)` from the shoulder, or the distance (m)
    /// by which it is out of reach and why.
    #[inline]
    fn planar(&self, x_m: f64, z_m: f64) -> Result<Planar, Unreachable> {
        let p = &self.params;
        let s2 = x_m * x_m + z_m * z_m;
        let cos_g = (s2 - p.c2_m * p.c2_m - self.k2_m2) / (2.0 * p.c2_m * self.k_m);
        if cos_g.abs() > 1.0 + CLAMP_TOL {
            let s = s2.sqrt();
            return Err(if cos_g > 0.0 {
                Unreachable {
                    by_m: s - (p.c2_m + self.k_m),
                    cause: UnreachableCause::BeyondArmReach,
                }
            } else {
                Unreachable {
                    by_m: (p.c2_m - self.k_m).abs() - s,
                    cause: UnreachableCause::InsideArmReach,
                }
            });
        }
        let cos_g = cos_g.clamp(-1.0, 1.0);
        let sin_g = (1.0 - cos_g * cos_g).sqrt();
        Ok(Planar {
            dir_rad: x_m.atan2(z_m),
            beta_rad: (self.k_m * sin_g).atan2(p.c2_m + self.k_m * cos_g),
            gamma_rad: sin_g.atan2(cos_g),
            elbow_singular: sin_g < ELBOW_SINGULAR_TOL,
        })
    }

    /// A solver for `params`, with the OPW frame at `base_from_opw` in the chain's base
    /// frame and the chain's tip at `flange_from_tip` in the OPW flange frame.
    pub fn new(params: OpwParameters, base_from_opw: Iso3, flange_from_tip: Iso3) -> Self {
        let opw_from_base = base_from_opw.inverse();
        let tip_from_flange = flange_from_tip.inverse();
        let k2_m2 = params.a2_m * params.a2_m + params.c3_m * params.c3_m;
        Self {
            params,
            base_from_opw,
            flange_from_tip,
            opw_from_base_rot: opw_from_base.rotation.to_rotation_matrix().into_inner(),
            opw_from_base_pos: opw_from_base.translation.vector,
            tip_from_flange_rot: tip_from_flange.rotation.to_rotation_matrix().into_inner(),
            tip_from_flange_pos: tip_from_flange.translation.vector,
            k_m: k2_m2.sqrt(),
            k2_m2,
            psi3_rad: params.a2_m.atan2(params.c3_m),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &OpwParameters {
        &self.params
    }

    /// Pose of the OPW frame (origin on axis 1, z along it) in the chain's base frame.
    pub fn base_from_opw(&self) -> &Iso3 {
        &self.base_from_opw
    }

    /// Pose of the chain's tip in the OPW flange frame.
    pub fn flange_from_tip(&self) -> &Iso3 {
        &self.flange_from_tip
    }

    /// The internal angles θ of joint values `q` (`θ = sign·q − offset`).
    pub fn internal(&self, q: &Joints) -> Joints {
        std::array::from_fn(|i| self.params.signs[i] * q[i] - self.params.offsets_rad[i])
    }

    /// FK through the OPW model: `base_from_tip` at joint values `q`.
    pub fn base_from_tip(&self, q: &Joints) -> Iso3 {
        let (r, p) = opw_fk_internal(&self.params, &self.internal(q));
        let opw_from_flange = iso_from_rt(&r, &p);
        self.base_from_opw * opw_from_flange * self.flange_from_tip
    }

    /// Every branch for the tip target `base_from_tip` (chain base frame). At a wrist
    /// singularity q6 is `q6_hint_rad` (pass the current q6, or 0).
    pub fn solve(&self, base_from_tip: &Iso3, q6_hint_rad: f64) -> OpwSolutions {
        let rt = base_from_tip.rotation.to_rotation_matrix().into_inner();
        self.solve_rt(&rt, &base_from_tip.translation.vector, q6_hint_rad)
    }

    /// [`OpwIk::solve`] for a target given as rotation matrix and position (base frame).
    pub fn solve_rt(
        &self,
        rot_base_tip: &Matrix3<f64>,
        pos_base_tip: &Vector3<f64>,
        q6_hint_rad: f64,
    ) -> OpwSolutions {
        let p = &self.params;
        // opw_from_flange = opw_from_base · base_from_tip · tip_from_flange.
        let rot_bf = rot_base_tip * self.tip_from_flange_rot;
        let pos_bf = rot_base_tip * self.tip_from_flange_pos + pos_base_tip;
        let r = self.opw_from_base_rot * rot_bf;
        let pos = self.opw_from_base_rot * pos_bf + self.opw_from_base_pos;
        let c = pos - r.column(2) * p.c4_m;
        let mut out = OpwSolutions::empty();
        let r_xy2 = c.x * c.x + c.y * c.y;
        let rho2 = r_xy2 - p.b_m * p.b_m;
        if rho2 < -CLAMP_TOL {
            out.unreachable = Some(Unreachable {
                by_m: p.b_m.abs() - r_xy2.sqrt(),
                cause: UnreachableCause::InsideShoulderCylinder,
            });
            return out;
        }
        let rho = rho2.max(0.0).sqrt();
        let shoulder_singular = rho < super::SHOULDER_SINGULAR_TOL_M && p.b_m.abs() < 1e-12;
        let base_dir = if shoulder_singular {
            // θ1 is free: face the flange's x axis so the result is well defined.
            r[(1, 0)].atan2(r[(0, 0)])
        } else {
            c.y.atan2(c.x)
        };
        let tilt = p.b_m.atan2(rho);
        let theta1 = [base_dir - tilt, base_dir + tilt - PI];
        let xs = [rho - p.a1_m, -(rho + p.a1_m)];
        let z = c.z - p.c1_m;
        let mut closest: Option<Unreachable> = None;
        for sh in 0..2 {
            let pl = match self.planar(xs[sh], z) {
                Ok(v) => v,
                Err(u) => {
                    if closest.is_none_or(|c| u.by_m < c.by_m) {
                        closest = Some(u);
                    }
                    continue;
                }
            };
            // sin/cos of θ1 = base_dir ∓ tilt (− π behind) from the wrist centre's
            // coordinates, without the trigonometric calls.
            let (s1, c1) = if r_xy2 > 1e-18 && !shoulder_singular {
                let (x, y, b) = (c.x / r_xy2, c.y / r_xy2, p.b_m);
                if sh == 0 {
                    (y * rho - x * b, x * rho + y * b)
                } else {
                    (-(y * rho + x * b), -(x * rho - y * b))
                }
            } else {
                theta1[sh].sin_cos()
            };
            // In front the `+` law-of-cosines sign is elbow up, behind it is down: visit
            // them so the solutions come out in branch-index order.
            let elbows = if sh == 0 { [1.0, -1.0] } else { [-1.0, 1.0] };
            for sg in elbows {
                let theta2 = pl.dir_rad - sg * pl.beta_rad;
                let theta3 = sg * pl.gamma_rad - self.psi3_rad;
                let ([theta4, theta5, theta6], wrist_singular) =
                    wrist(p, &r, s1, c1, theta2 + theta3, q6_hint_rad);
                let up = (sg > 0.0) == (sh == 0);
                let shoulder = if sh == 0 {
                    OpwShoulder::Front
                } else {
                    OpwShoulder::Back
                };
                let elbow = if up { Elbow::Up } else { Elbow::Down };
                let degeneracy = Degeneracy {
                    wrist: wrist_singular,
                    elbow: pl.elbow_singular,
                    shoulder: shoulder_singular,
                };
                // The flipped wrist: Rz(θ4 + π)·Ry(−θ5)·Rz(θ6 + π) is the same rotation
                // (a wrist-singular solution keeps θ6 at the hint instead).
                let flipped = if wrist_singular {
                    (theta4, -theta5, theta6)
                } else {
                    (theta4 + PI, -theta5, theta6 + PI)
                };
                for (wrist, (t4, t5, t6)) in [
                    (Wrist::NoFlip, (theta4, theta5, theta6)),
                    (Wrist::Flip, flipped),
                ] {
                    let theta = [theta1[sh], theta2, theta3, t4, t5, t6];
                    let q = std::array::from_fn(|i| {
                        wrap_pi_fast((theta[i] + p.offsets_rad[i]) * p.signs[i])
                    });
                    out.solutions[out.len] = OpwSolution {
                        q,
                        branch: OpwBranch {
                            shoulder,
                            elbow,
                            wrist,
                        },
                        degeneracy,
                    };
                    out.len += 1;
                }
            }
        }
        if out.len == 0 {
            out.unreachable = closest;
        }
        out
    }
}

/// The wrist angles θ4, θ5, θ6 for the flange rotation `r` (OPW frame), with θ1 given
/// by its sine and cosine and `theta23_rad` = θ2 + θ3, and whether the wrist is
/// singular (then θ6 is the one of `q6_hint_rad`).
#[inline(always)]
fn wrist(
    p: &OpwParameters,
    r: &Matrix3<f64>,
    s1: f64,
    c1: f64,
    theta23_rad: f64,
    q6_hint_rad: f64,
) -> ([f64; 3], bool) {
    let (s23, c23) = theta23_rad.sin_cos();
    // m = R_0cᵀ·R with R_0c = Rz(θ1)·Ry(θ2+θ3); columns 0 and 2 suffice.
    let row0 = Vector3::new(c1 * c23, s1 * c23, -s23);
    let row1 = Vector3::new(-s1, c1, 0.0);
    let row2 = Vector3::new(c1 * s23, s1 * s23, c23);
    let (r0, r2) = (r.column(0), r.column(2));
    let m0 = Vector3::new(row0.dot(&r0), row1.dot(&r0), row2.dot(&r0));
    let m2 = Vector3::new(row0.dot(&r2), row1.dot(&r2), row2.dot(&r2));
    let s5 = (m2.x * m2.x + m2.y * m2.y).sqrt();
    if s5 < WRIST_SINGULAR_TOL {
        let theta6 = p.signs[5] * q6_hint_rad - p.offsets_rad[5];
        // Rz(θ4)·Ry(θ5) = m·Rz(θ6)ᵀ, whose second column is (−s4, c4, 0).
        let r1 = r.column(1);
        let m1 = Vector3::new(row0.dot(&r1), row1.dot(&r1), row2.dot(&r1));
        let (sn6, cs6) = theta6.sin_cos();
        let n01 = m0.x * sn6 + m1.x * cs6;
        let n11 = m0.y * sn6 + m1.y * cs6;
        ([(-n01).atan2(n11), s5.atan2(m2.z), theta6], true)
    } else {
        // cos/sin of θ4 = atan2(m12, m02) and θ5 = atan2(s5, m22), then
        // Rz(θ6) = (Rz(θ4)·Ry(θ5))ᵀ·m, whose first column is (c6, s6, 0).
        let (cs4, sn4) = (m2.x / s5, m2.y / s5);
        let n5 = (s5 * s5 + m2.z * m2.z).sqrt();
        let (sn5, cs5) = (s5 / n5, m2.z / n5);
        let u = cs4 * m0.x + sn4 * m0.y;
        let c6 = cs5 * u - sn5 * m0.z;
        let s6 = -sn4 * m0.x + cs4 * m0.y;
        ([m2.y.atan2(m2.x), s5.atan2(m2.z), s6.atan2(c6)], false)
    }
}

/// ROS-Industrial `opw_kinematics`' parameters of the KUKA KR6 R700 sixx
/// (`makeKukaKR6_R700_sixx`): the published example the tests build a URDF from.
pub fn opw_kuka_kr6_r700_sixx() -> OpwParameters {
    OpwParameters {
        a1_m: 0.025,
        a2_m: -0.035,
        b_m: 0.0,
        c1_m: 0.400,
        c2_m: 0.315,
        c3_m: 0.365,
        c4_m: 0.080,
        offsets_rad: [0.0, -std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
        signs: [-1.0, 1.0, 1.0, -1.0, 1.0, -1.0],
    }
}

#[cfg(test)]
#[path = "opw_tests.rs"]
mod tests;
