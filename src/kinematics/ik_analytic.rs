//! Closed-form inverse kinematics for the UR family, every branch.
//!
//! Method: K. P. Hawkins, "Analytic Inverse Kinematics for the Universal Robots UR-5/UR-10
//! Arms" (Georgia Tech, 2013), re-derived here for standard DH with UR's signs
//! (`a2`, `a3` < 0) and written against the base-frame target directly:
//!
//! 1. **θ1** — the wrist centre `p05 = p − d6·z6` (frame-5 origin) lies `d4` along the
//!    joint-2 axis `z1 = (sin θ1, −cos θ1, 0)`: `p05 · z1 = d4`, so
//!    `θ1 = atan2(p05y, p05x) + π/2 ± acos(d4 / |p05xy|)` (shoulder left: `+`, right: `−`).
//! 2. **θ5** — `z6 · z1 = cos θ5` and `p · z1 = d4 + d6·cos θ5`, so Hawkins has
//!    `θ5 = ±acos((px·sin θ1 − py·cos θ1 − d4) / d6)` (wrist no-flip: `+`, flip: `−`).
//!    Here it is `atan2(±|(x6·z1, y6·z1)|, z6·z1)`, the same angle without acos's loss
//!    of half the digits near θ5 = 0.
//! 3. **θ6** — `z1` seen from the flange is `(sin θ5·cos θ6, −sin θ5·sin θ6, cos θ5)`, so
//!    `θ6 = atan2(−(y6·z1)/sin θ5, (x6·z1)/sin θ5)`.
//! 4. **θ2, θ3, θ4** — with θ5, θ6 known the frame-4 origin and x axis follow from the
//!    target; joints 2–4 form a planar 3R chain in frame 1: law of cosines for θ3 (elbow
//!    `±acos`), then θ2, and θ4 = θ234 − θ2 − θ3.
//!
//! ## Degenerate cases (flagged, never NaN)
//! - **Wrist singular** (`|sin θ5| <` [`WRIST_SINGULAR_TOL`]): only θ4 ± θ6 is determined.
//!   θ6 is set to the caller's `q6_hint_rad` (pass the current q6, or 0) and θ4 absorbs
//!   the rest; the two wrist branches coincide.
//! - **Shoulder axis**: the wrist centre closer than `d4` to the base z axis cannot be
//!   reached by a UR arm (unreachable, with the distance). At exactly `d4` the two
//!   shoulder branches merge (flag `shoulder`). A table with `d4 = 0` would make θ1 free
//!   when the wrist centre is on the base axis: θ1 = 0 is used and flagged.
//! - **Elbow** (`|sin θ3| <` [`ELBOW_SINGULAR_TOL`]): arm stretched or folded, both elbow
//!   branches coincide; flagged.
//! - **Rounding**: `acos`/`asin` arguments up to [`CLAMP_TOL`] beyond ±1 are clamped;
//!   further out the branch is unreachable, and if every branch is the target is
//!   reported unreachable by how many metres (not an error).

use std::f64::consts::{FRAC_PI_2, TAU};

use crate::math::{Iso3, Joints, Matrix3, Vector3, wrap_pi};
use crate::model::{JointLimits, RobotModel};

use super::KinematicsError;

/// `acos`/`asin` arguments within this of ±1 are clamped (rounding), beyond it the branch
/// has no solution. Relative to a 1 m arm this is a ≈1e-9 m position slack.
pub const CLAMP_TOL: f64 = 1e-9;
/// `|sin θ5|` below which the wrist is treated as singular and θ6 taken from the hint
/// (`sin θ5` is computed without cancellation, so this can be tight).
pub const WRIST_SINGULAR_TOL: f64 = 1e-10;
/// `|sin θ3|` below which a solution is flagged elbow-singular. θ3 comes from a law of
/// cosines, so at the singularity it is only known to ≈ √ε ≈ 1.5e-8; the flag threshold
/// sits above that.
pub const ELBOW_SINGULAR_TOL: f64 = 1e-7;
/// Wrist-centre distance from the shoulder plane (m) below which a solution is flagged
/// shoulder-singular. That distance is `sqrt(r² − d4²)`, known only to ≈ √ε·r ≈ 1.5e-8 m
/// at the singularity; the flag threshold sits above that.
pub const SHOULDER_SINGULAR_TOL_M: f64 = 1e-7;

/// Shoulder branch: sign in front of `acos(d4/|p05xy|)` for θ1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Shoulder {
    /// `+acos`: the arm faces the wrist centre (the wrist centre lies on the −x1 side of
    /// the shoulder plane, as in UR's usual home pose `[0, −π/2, π/2, −π/2, −π/2, 0]`).
    Left,
    /// `−acos`: the arm reaches back over the shoulder (wrist centre on the +x1 side).
    Right,
}

/// Elbow branch. `Up` puts the elbow above the shoulder–wrist line on the `Left`
/// shoulder branch, which is θ3 ≥ 0 there; the `Right` branch is the mirror image, so
/// `Up` is θ3 ≤ 0 there. (Exact geometric meaning when the wrist centre is more than d5
/// from the shoulder plane; closer, the name follows the formula branch.)
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Elbow {
    /// Elbow above the shoulder–wrist line.
    Up,
    /// Elbow below the shoulder–wrist line.
    Down,
}

/// Wrist branch: sign of θ5.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wrist {
    /// θ5 ∈ [0, π] (`+acos`).
    NoFlip,
    /// θ5 ∈ (−π, 0) (`−acos`).
    Flip,
}

/// How a robot's branches are named: UR arms `L`/`R` for the shoulder (the UR
/// solver's formula branch), other arms `F`/`B` (front or back: the wrist centre in front
/// of axis 1 or reached over it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BranchStyle {
    /// `L-U-N` … `R-D-F`.
    #[default]
    Ur,
    /// `F-U-N` … `B-D-F`.
    FrontBack,
}

/// One of the eight IK branches, with a stable index `0..8` (`4·shoulder + 2·elbow +
/// wrist`, Left/Up/NoFlip = 0) and a short label like `"L-U-N"` (or `"F-U-N"`, see
/// [`BranchStyle`]). Two branches are equal when their indices are: the style only
/// names them.
#[derive(Clone, Copy, Debug)]
pub struct Branch {
    /// Shoulder left/right (front/back).
    pub shoulder: Shoulder,
    /// Elbow up/down.
    pub elbow: Elbow,
    /// Wrist flip/no-flip.
    pub wrist: Wrist,
    /// How the branch is named.
    pub style: BranchStyle,
}

impl PartialEq for Branch {
    fn eq(&self, other: &Self) -> bool {
        self.index() == other.index()
    }
}

impl Eq for Branch {}

impl std::hash::Hash for Branch {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        self.index().hash(h);
    }
}

const LABELS: [&str; 8] = [
    "L-U-N", "L-U-F", "L-D-N", "L-D-F", "R-U-N", "R-U-F", "R-D-N", "R-D-F",
];

const FRONT_BACK_LABELS: [&str; 8] = [
    "F-U-N", "F-U-F", "F-D-N", "F-D-F", "B-U-N", "B-U-F", "B-D-N", "B-D-F",
];

impl Branch {
    /// All eight branches in index order.
    pub const ALL: [Branch; 8] = [
        Branch::new(Shoulder::Left, Elbow::Up, Wrist::NoFlip),
        Branch::new(Shoulder::Left, Elbow::Up, Wrist::Flip),
        Branch::new(Shoulder::Left, Elbow::Down, Wrist::NoFlip),
        Branch::new(Shoulder::Left, Elbow::Down, Wrist::Flip),
        Branch::new(Shoulder::Right, Elbow::Up, Wrist::NoFlip),
        Branch::new(Shoulder::Right, Elbow::Up, Wrist::Flip),
        Branch::new(Shoulder::Right, Elbow::Down, Wrist::NoFlip),
        Branch::new(Shoulder::Right, Elbow::Down, Wrist::Flip),
    ];

    /// A branch from its three choices.
    pub const fn new(shoulder: Shoulder, elbow: Elbow, wrist: Wrist) -> Self {
        Self {
            shoulder,
            elbow,
            wrist,
            style: BranchStyle::Ur,
        }
    }

    /// The same branch named in `style`.
    pub const fn with_style(self, style: BranchStyle) -> Self {
        Self { style, ..self }
    }

    /// Stable index `0..8`.
    pub const fn index(self) -> usize {
        let s = matches!(self.shoulder, Shoulder::Right) as usize;
        let e = matches!(self.elbow, Elbow::Down) as usize;
        let w = matches!(self.wrist, Wrist::Flip) as usize;
        4 * s + 2 * e + w
    }

    /// The branch with index `i` (`None` unless `i < 8`).
    pub fn from_index(i: usize) -> Option<Self> {
        Self::ALL.get(i).copied()
    }

    /// Short stable label: shoulder `L`/`R` (or `F`/`B`), elbow `U`/`D`, wrist `N`/`F`,
    /// e.g. `"L-U-N"`.
    pub fn label(self) -> &'static str {
        match self.style {
            BranchStyle::Ur => LABELS[self.index()],
            BranchStyle::FrontBack => FRONT_BACK_LABELS[self.index()],
        }
    }
}

impl std::fmt::Display for Branch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

impl std::str::FromStr for Branch {
    type Err = String;

    /// A branch from its label (`"L-U-N"`, or `"F-U-N"` for arms named front/back).
    fn from_str(s: &str) -> Result<Self, String> {
        let styled = |style| Branch::ALL.into_iter().map(move |b| b.with_style(style));
        styled(BranchStyle::Ur)
            .chain(styled(BranchStyle::FrontBack))
            .find(|b| b.label() == s)
            .ok_or_else(|| {
                format!(
                    "`{s}` is not an IK branch (allowed: {}; or {} for arms named front/back)",
                    LABELS.join(", "),
                    FRONT_BACK_LABELS.join(", ")
                )
            })
    }
}

/// In reports a branch is its label, `"L-U-N"`.
impl serde::Serialize for Branch {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.label())
    }
}

impl<'de> serde::Deserialize<'de> for Branch {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = <std::borrow::Cow<'de, str>>::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// Which degenerate cases a solution sits on (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Degeneracy {
    /// `|sin θ5| <` [`WRIST_SINGULAR_TOL`]: θ6 came from the hint.
    pub wrist: bool,
    /// `|sin θ3| <` [`ELBOW_SINGULAR_TOL`]: elbow branches coincide.
    pub elbow: bool,
    /// Wrist centre on the shoulder plane: shoulder branches coincide (or, with `d4 = 0`,
    /// θ1 free and set to 0).
    pub shoulder: bool,
}

impl Degeneracy {
    /// `true` when any flag is set.
    pub fn any(&self) -> bool {
        self.wrist || self.elbow || self.shoulder
    }
}

/// One analytic IK solution: joint values in (−π, π], its branch and its flags.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution {
    /// Joint values (rad), principal values in (−π, π].
    pub q: Joints,
    /// Which branch it is.
    pub branch: Branch,
    /// Degenerate cases it sits on.
    pub degeneracy: Degeneracy,
}

/// Why a target cannot be reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnreachableCause {
    /// The wrist centre is closer than `d4` to the base z axis.
    InsideShoulderCylinder,
    /// The frame-4 origin is farther from the shoulder than `|a2| + |a3|`.
    BeyondArmReach,
    /// The frame-4 origin is closer to the shoulder than `||a2| − |a3||`.
    InsideArmReach,
    /// An arm without a closed form: no seed of the numeric IK converged (the target may
    /// still be reachable).
    NoSeedConverged,
}

impl UnreachableCause {
    /// The stable name used in JSON: `inside_shoulder_cylinder`, `beyond_arm_reach`,
    /// `inside_arm_reach`.
    pub fn name(self) -> &'static str {
        match self {
            Self::InsideShoulderCylinder => "inside_shoulder_cylinder",
            Self::BeyondArmReach => "beyond_arm_reach",
            Self::InsideArmReach => "inside_arm_reach",
            Self::NoSeedConverged => "no_seed_converged",
        }
    }
}

/// Where the wrist is, in words: `beyond the arm's reach`, `too close to the shoulder`,
/// `inside the shoulder cylinder`.
impl std::fmt::Display for UnreachableCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::BeyondArmReach => "beyond the arm's reach",
            Self::InsideArmReach => "too close to the shoulder",
            Self::InsideShoulderCylinder => "inside the shoulder cylinder",
            Self::NoSeedConverged => "not reached from any seed of the numeric IK",
        })
    }
}

/// A target no branch reaches, and by how much.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unreachable {
    /// Smallest distance (m) the limiting point would have to move to make a branch
    /// reachable (over all branches).
    pub by_m: f64,
    /// The failure of the branch that came closest.
    pub cause: UnreachableCause,
}

/// Up to eight analytic solutions, fixed capacity, in branch-index order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolutions {
    solutions: [IkSolution; 8],
    len: usize,
    /// `Some` when the target is unreachable (then there are no solutions).
    pub unreachable: Option<Unreachable>,
}

impl IkSolutions {
    pub(crate) fn empty() -> Self {
        Self {
            solutions: [IkSolution {
                q: [0.0; 6],
                branch: Branch::ALL[0],
                degeneracy: Degeneracy::default(),
            }; 8],
            len: 0,
            unreachable: None,
        }
    }

    pub(crate) fn push(&mut self, s: IkSolution) {
        self.solutions[self.len] = s;
        self.len += 1;
    }

    /// The solutions found.
    pub fn as_slice(&self) -> &[IkSolution] {
        &self.solutions[..self.len]
    }

    /// Iterates over the solutions.
    pub fn iter(&self) -> std::slice::Iter<'_, IkSolution> {
        self.as_slice().iter()
    }

    /// Number of solutions (0..=8).
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` when no branch reaches the target.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The solution on `branch`, if that branch reaches the target.
    pub fn get(&self, branch: Branch) -> Option<&IkSolution> {
        self.iter().find(|s| s.branch == branch)
    }
}

impl<'a> IntoIterator for &'a IkSolutions {
    type Item = &'a IkSolution;
    type IntoIter = std::slice::Iter<'a, IkSolution>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// The closed-form solver for one UR-shaped robot: the DH lengths, checked once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UrIk {
    d1: f64,
    a2: f64,
    a3: f64,
    d4: f64,
    d5: f64,
    d6: f64,
    theta_offset_rad: [f64; 6],
}

/// [`wrap_pi`] without `fmod` for the angles within one turn of (−π, π] that the closed
/// form produces: for |a| ∈ [π, 3π] the single `a ∓ 2π` is exact (Sterbenz), so the
/// result equals `wrap_pi`'s; anything else falls back to `wrap_pi`.
#[inline]
pub(crate) fn wrap_pi_fast(a: f64) -> f64 {
    use std::f64::consts::PI;
    if a > -PI && a <= PI {
        a
    } else if a > PI && a <= 3.0 * PI {
        let b = a - TAU;
        if b > -PI { b } else { wrap_pi(a) }
    } else if a <= -PI && a > -3.0 * PI {
        let b = a + TAU;
        if b <= PI { b } else { wrap_pi(a) }
    } else {
        wrap_pi(a)
    }
}

#[inline]
fn clamp_unit(x: f64) -> Option<f64> {
    if x.abs() <= 1.0 {
        Some(x)
    } else if x.abs() <= 1.0 + CLAMP_TOL {
        Some(x.signum())
    } else {
        None
    }
}

impl UrIk {
    /// Checks that the model's DH table has the UR layout and keeps its lengths.
    pub fn new(model: &RobotModel) -> Result<Self, KinematicsError> {
        const ALPHA: [f64; 6] = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
        const ANGLE_TOL: f64 = 1e-12;
        for (i, row) in model.dh.iter().enumerate() {
            if (row.alpha_rad - ALPHA[i]).abs() > ANGLE_TOL {
                return Err(KinematicsError::NotUrLayout {
                    joint: i + 1,
                    field: "alpha_rad",
                    value: row.alpha_rad,
                    expected: "α = (π/2, 0, 0, π/2, −π/2, 0)",
                });
            }
            let a_must_be_zero = !matches!(i, 1 | 2);
            if a_must_be_zero && row.a_m != 0.0 {
                return Err(KinematicsError::NotUrLayout {
                    joint: i + 1,
                    field: "a_m",
                    value: row.a_m,
                    expected: "a = 0 on joints 1, 4, 5, 6",
                });
            }
            if !a_must_be_zero && row.a_m == 0.0 {
                return Err(KinematicsError::NotUrLayout {
                    joint: i + 1,
                    field: "a_m",
                    value: row.a_m,
                    expected: "a2, a3 non-zero",
                });
            }
            if matches!(i, 1 | 2) && row.d_m != 0.0 {
                return Err(KinematicsError::NotUrLayout {
                    joint: i + 1,
                    field: "d_m",
                    value: row.d_m,
                    expected: "d2 = d3 = 0",
                });
            }
        }
        if model.dh[5].d_m == 0.0 {
            return Err(KinematicsError::NotUrLayout {
                joint: 6,
                field: "d_m",
                value: 0.0,
                expected: "d6 non-zero",
            });
        }
        let [d1, a2, a3, d4, d5, d6] = model.lengths_m();
        let mut theta_offset_rad = [0.0; 6];
        for (o, row) in theta_offset_rad.iter_mut().zip(&model.dh) {
            *o = row.theta_offset_rad;
        }
        Ok(Self {
            d1,
            a2,
            a3,
            d4,
            d5,
            d6,
            theta_offset_rad,
        })
    }

    /// Every solution for a flange target `base_from_flange`. `q6_hint_rad` is used for
    /// θ6 only at a wrist singularity (pass the current q6, or 0).
    pub fn solve(&self, base_from_flange: &Iso3, q6_hint_rad: f64) -> IkSolutions {
        let rot = base_from_flange.rotation.to_rotation_matrix();
        self.solve_rt(
            rot.matrix(),
            &base_from_flange.translation.vector,
            q6_hint_rad,
        )
    }

    /// Every solution for a TCP target: `base_from_flange = base_from_tcp · tcp_from_flange`.
    pub fn solve_tcp(
        &self,
        base_from_tcp: &Iso3,
        flange_from_tcp: &Iso3,
        q6_hint_rad: f64,
    ) -> IkSolutions {
        self.solve(&(base_from_tcp * flange_from_tcp.inverse()), q6_hint_rad)
    }

    /// Every solution for a flange target given as rotation matrix and position (base
    /// frame); the allocation-free core of [`Self::solve`].
    pub fn solve_rt(
        &self,
        rot_base_flange: &Matrix3<f64>,
        p_base_flange: &Vector3<f64>,
        q6_hint_rad: f64,
    ) -> IkSolutions {
        let (d1, a2, a3, d4, d5, d6) = (self.d1, self.a2, self.a3, self.d4, self.d5, self.d6);
        let x6 = rot_base_flange.column(0).into_owned();
        let y6 = rot_base_flange.column(1).into_owned();
        let z6 = rot_base_flange.column(2).into_owned();
        let p = *p_base_flange;
        let mut out = IkSolutions::empty();
        let mut best_miss: Option<Unreachable> = None;
        let mut miss = |by_m: f64, cause: UnreachableCause| {
            if best_miss.is_none_or(|b| by_m < b.by_m) {
                best_miss = Some(Unreachable { by_m, cause });
            }
        };

        let p05 = p - d6 * z6;
        let (theta1, shoulder_flag) = match shoulder(&p05, d4) {
            Ok(v) => v,
            Err(u) => {
                out.unreachable = Some(u);
                return out;
            }
        };

        for (si, &t1) in theta1.iter().enumerate() {
            let (s1, c1) = t1.sin_cos();
            // θ5: z1 seen from the flange is (s5·c6, −s5·s6, c5), z1 = (s1, −c1, 0).
            // atan2 of the exact sine (no acos): accurate to rounding at θ5 → 0, where
            // acos would lose half the digits. (z6·z1 = (p·z1 − d4)/d6 by construction
            // of θ1, Hawkins' formula; the dot product is the better-conditioned form.)
            let x6z1 = x6.x * s1 - x6.y * c1;
            let y6z1 = y6.x * s1 - y6.y * c1;
            let c5 = z6.x * s1 - z6.y * c1;
            let s5_abs = x6z1.hypot(y6z1);
            for wi in 0..2 {
                let s5 = if wi == 0 { s5_abs } else { -s5_abs };
                let t5 = s5.atan2(c5);
                let c5 = t5.cos();
                let mut deg = Degeneracy {
                    shoulder: shoulder_flag,
                    ..Degeneracy::default()
                };
                let t6 = if s5_abs < WRIST_SINGULAR_TOL {
                    deg.wrist = true;
                    q6_hint_rad + self.theta_offset_rad[5]
                } else {
                    (-y6z1 / s5).atan2(x6z1 / s5)
                };
                let (s6, c6) = t6.sin_cos();
                // Frame 4 from the target: x4 = R·(c5c6, −c5s6, −s5), z4 = R·(−s6, −c6, 0).
                let x4 = c5 * c6 * x6 - c5 * s6 * y6 - s5 * z6;
                let z4 = -s6 * x6 - c6 * y6;
                let o4 = p05 - d5 * z4;
                // Planar 3R in frame 1: x1 = (c1, s1, 0), y1 = base z.
                let px = c1 * o4.x + s1 * o4.y;
                let py = o4.z - d1;
                let t234 = x4.z.atan2(c1 * x4.x + s1 * x4.y);
                let l2 = px * px + py * py;
                let c3_raw = (l2 - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
                let Some(c3) = clamp_unit(c3_raw) else {
                    let l = l2.sqrt();
                    let outer = a2.abs() + a3.abs();
                    let inner = (a2.abs() - a3.abs()).abs();
                    if l > outer {
                        miss(l - outer, UnreachableCause::BeyondArmReach);
                    } else {
                        miss(inner - l, UnreachableCause::InsideArmReach);
                    }
                    continue;
                };
                let t3_abs = c3.acos();
                for ei in 0..2 {
                    // Up is +acos on the Left shoulder branch, −acos on the Right one.
                    let plus = (ei == 0) == (si == 0);
                    let t3 = if plus { t3_abs } else { -t3_abs };
                    let s3 = t3.sin();
                    let t2 = py.atan2(px) - (a3 * s3).atan2(a2 + a3 * c3);
                    let t4 = t234 - t2 - t3;
                    let mut d = deg;
                    d.elbow = s3.abs() < ELBOW_SINGULAR_TOL;
                    let theta = [t1, t2, t3, t4, t5, t6];
                    let mut q = [0.0; 6];
                    for j in 0..6 {
                        q[j] = wrap_pi_fast(theta[j] - self.theta_offset_rad[j]);
                    }
                    out.push(IkSolution {
                        q,
                        branch: Branch::ALL[4 * si + 2 * ei + wi],
                        degeneracy: d,
                    });
                }
            }
        }
        // Solutions were produced in (shoulder, wrist, elbow) order; sort by branch index.
        let len = out.len;
        out.solutions[..len].sort_unstable_by_key(|s| s.branch.index());
        if out.len == 0 {
            out.unreachable = best_miss;
        }
        out
    }
}

/// θ1 of both shoulder branches from the wrist centre `p05` (base frame), and whether
/// the shoulder is singular; or how far the wrist centre is inside the shoulder
/// cylinder of radius |d4|.
#[inline(always)]
fn shoulder(p05: &Vector3<f64>, d4: f64) -> Result<([f64; 2], bool), Unreachable> {
    let r_m = p05.x.hypot(p05.y);
    if d4.abs() <= SHOULDER_SINGULAR_TOL_M && r_m <= SHOULDER_SINGULAR_TOL_M {
        // θ1 free (only possible for a table with d4 = 0): choose 0.
        return Ok(([0.0, 0.0], true));
    }
    let Some(ratio) = (if r_m > 0.0 {
        clamp_unit(d4 / r_m)
    } else {
        None
    }) else {
        return Err(Unreachable {
            by_m: d4.abs() - r_m,
            cause: UnreachableCause::InsideShoulderCylinder,
        });
    };
    let phi = p05.y.atan2(p05.x);
    let alpha = ratio.acos();
    let theta1 = [phi + FRAC_PI_2 + alpha, phi + FRAC_PI_2 - alpha];
    let s_m = (r_m * r_m - d4 * d4).max(0.0).sqrt();
    Ok((theta1, s_m < SHOULDER_SINGULAR_TOL_M))
}

/// Every solution for a flange target, see [`UrIk::solve`]. Checks the DH layout on each
/// call; build a [`UrIk`] once for hot loops.
pub fn ik_analytic(
    model: &RobotModel,
    base_from_flange: &Iso3,
    q6_hint_rad: f64,
) -> Result<IkSolutions, KinematicsError> {
    Ok(UrIk::new(model)?.solve(base_from_flange, q6_hint_rad))
}

/// Every solution for a TCP target (`base_from_tcp`, tool `flange_from_tcp`), see
/// [`UrIk::solve_tcp`].
pub fn ik_analytic_tcp(
    model: &RobotModel,
    base_from_tcp: &Iso3,
    flange_from_tcp: &Iso3,
    q6_hint_rad: f64,
) -> Result<IkSolutions, KinematicsError> {
    Ok(UrIk::new(model)?.solve_tcp(base_from_tcp, flange_from_tcp, q6_hint_rad))
}

/// Range of integers `k` with `lower ≤ q + 2πk ≤ upper` (empty when `k_min > k_max`).
#[inline]
fn k_range(q_rad: f64, lower_rad: f64, upper_rad: f64) -> (i64, i64) {
    let k_min = ((lower_rad - q_rad) / TAU).ceil() as i64;
    let k_max = ((upper_rad - q_rad) / TAU).floor() as i64;
    // Guard the float division: make sure the end points really satisfy the limits.
    let k_min = if q_rad + TAU * k_min as f64 >= lower_rad {
        k_min
    } else {
        k_min + 1
    };
    let k_max = if q_rad + TAU * k_max as f64 <= upper_rad {
        k_max
    } else {
        k_max - 1
    };
    (k_min, k_max)
}

/// Iterator over every configuration `q + 2π·k` (per joint, any integers `k`) inside
/// the joint limits (inclusive). A ±360° joint admits two values for most angles, so a
/// single solution can have up to 2⁶ = 64 equivalents. Allocation-free.
#[derive(Clone, Debug)]
pub struct LimitEquivalents {
    q: Joints,
    k_min: [i64; 6],
    k_max: [i64; 6],
    k: [i64; 6],
    done: bool,
}

impl Iterator for LimitEquivalents {
    type Item = Joints;

    fn next(&mut self) -> Option<Joints> {
        if self.done {
            return None;
        }
        let mut out = self.q;
        for j in 0..6 {
            out[j] += TAU * self.k[j] as f64;
        }
        // Odometer step.
        let mut j = 0;
        loop {
            if j == 6 {
                self.done = true;
                break;
            }
            if self.k[j] < self.k_max[j] {
                self.k[j] += 1;
                break;
            }
            self.k[j] = self.k_min[j];
            j += 1;
        }
        Some(out)
    }
}

/// Every 2π-equivalent of `q` that lies within `limits`, see [`LimitEquivalents`].
pub fn limit_equivalents(q: &Joints, limits: &JointLimits) -> LimitEquivalents {
    let mut k_min = [0; 6];
    let mut k_max = [0; 6];
    let mut done = false;
    for j in 0..6 {
        (k_min[j], k_max[j]) = k_range(q[j], limits.lower_rad[j], limits.upper_rad[j]);
        done |= k_min[j] > k_max[j];
    }
    LimitEquivalents {
        q: *q,
        k_min,
        k_max,
        k: k_min,
        done,
    }
}

/// Appends to `out` every limit-respecting 2π-equivalent of every solution, tagged with
/// its branch; returns how many were appended.
pub fn push_limit_equivalents(
    solutions: &IkSolutions,
    limits: &JointLimits,
    out: &mut Vec<(Joints, Branch)>,
) -> usize {
    let before = out.len();
    for s in solutions {
        out.extend(limit_equivalents(&s.q, limits).map(|q| (q, s.branch)));
    }
    out.len() - before
}

/// The 2π-equivalent of `q` inside `limits` nearest to `seed`, joint by joint (the
/// distance separates per joint, so this is exact); `None` when some joint has no
/// equivalent inside its limits.
pub fn nearest_equivalent(q: &Joints, limits: &JointLimits, seed: &Joints) -> Option<Joints> {
    let mut out = *q;
    for j in 0..6 {
        let (k_min, k_max) = k_range(q[j], limits.lower_rad[j], limits.upper_rad[j]);
        if k_min > k_max {
            return None;
        }
        let k = (((seed[j] - q[j]) / TAU).round() as i64).clamp(k_min, k_max);
        out[j] = q[j] + TAU * k as f64;
        // The rounded k can be one off the optimum only through rounding at a tie;
        // check the feasible neighbours.
        for kk in [k - 1, k + 1] {
            if kk >= k_min && kk <= k_max {
                let v = q[j] + TAU * kk as f64;
                if (v - seed[j]).abs() < (out[j] - seed[j]).abs() {
                    out[j] = v;
                }
            }
        }
    }
    Some(out)
}

/// The limit-respecting solution nearest to a seed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NearestSolution {
    /// Joint values (rad), inside the limits; not necessarily principal values.
    pub q: Joints,
    /// Its branch.
    pub branch: Branch,
    /// Its degenerate-case flags.
    pub degeneracy: Degeneracy,
    /// Weighted joint distance to the seed, `sqrt(Σ wᵢ·(qᵢ − seedᵢ)²)` (rad).
    pub distance_rad: f64,
}

/// The solution, over every limit-mapped 2π-equivalent of every branch, nearest to
/// `seed` in weighted joint distance `sqrt(Σ wᵢ·(qᵢ − seedᵢ)²)` (weights ≥ 0,
/// dimensionless). `None` when no solution has an equivalent inside the limits.
///
/// The distance is separable per joint, so each joint's nearest feasible equivalent is
/// picked independently: `k = clamp(round((seed − q)/2π), k_min, k_max)`, exact and
/// without enumerating the up to 64 combinations per branch.
pub fn nearest_solution(
    solutions: &IkSolutions,
    limits: &JointLimits,
    seed: &Joints,
    weights: &[f64; 6],
) -> Option<NearestSolution> {
    let mut best: Option<NearestSolution> = None;
    for s in solutions {
        let Some(q) = nearest_equivalent(&s.q, limits, seed) else {
            continue;
        };
        let d2: f64 = (0..6).map(|j| weights[j] * (q[j] - seed[j]).powi(2)).sum();
        let distance_rad = d2.sqrt();
        if best.is_none_or(|b| distance_rad < b.distance_rad) {
            best = Some(NearestSolution {
                q,
                branch: s.branch,
                degeneracy: s.degeneracy,
                distance_rad,
            });
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::flange_rt;
    use crate::math::pose_error_rt;

    #[test]
    fn branch_labels_and_indices_are_stable() {
        for (i, b) in Branch::ALL.iter().enumerate() {
            assert_eq!(b.index(), i);
            assert_eq!(Branch::from_index(i), Some(*b));
        }
        assert_eq!(Branch::ALL[0].label(), "L-U-N");
        assert_eq!(Branch::ALL[7].label(), "R-D-F");
        assert_eq!(
            Branch::new(Shoulder::Right, Elbow::Up, Wrist::Flip).to_string(),
            "R-U-F"
        );
    }

    #[test]
    fn ur_home_pose_is_left_up_flip_and_round_trips() {
        let m = RobotModel::ur10();
        let ik = UrIk::new(&m).unwrap();
        let q = [0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, 0.0];
        let (r, p) = flange_rt(&m, &q);
        let sols = ik.solve_rt(&r, &p, 0.0);
        assert_eq!(sols.len(), 8);
        let s = sols
            .get(Branch::new(Shoulder::Left, Elbow::Up, Wrist::Flip))
            .unwrap();
        for j in 0..6 {
            assert!((s.q[j] - q[j]).abs() < 1e-12, "joint {j}: {:?}", s.q);
        }
        for s in &sols {
            let (r2, p2) = flange_rt(&m, &s.q);
            let (ep, er) = pose_error_rt(&r, &p, &r2, &p2);
            assert!(ep < 1e-12 && er < 1e-12, "{} {ep} {er}", s.branch);
        }
    }

    #[test]
    fn limit_equivalents_count_for_full_turn_joints() {
        let lim = RobotModel::ur10().limits;
        // 0.5 and −0.5 rad each have two equivalents in ±2π.
        let n = limit_equivalents(&[0.5, -0.5, 0.5, -0.5, 0.5, -0.5], &lim).count();
        assert_eq!(n, 64);
        let mut tight = lim;
        tight.lower_rad[0] = 0.0;
        tight.upper_rad[0] = 1.0;
        let v: Vec<_> = limit_equivalents(&[0.5, -0.5, 0.5, -0.5, 0.5, -0.5], &tight).collect();
        assert_eq!(v.len(), 32);
        assert!(v.iter().all(|q| tight.contains(q)));
        tight.upper_rad[0] = 0.4;
        assert_eq!(limit_equivalents(&[0.5; 6], &tight).count(), 0);
    }
}
