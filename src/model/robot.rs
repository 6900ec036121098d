//! The robot model: a fixed description (DH table, limits, link geometry, masses).
//!
//! Computed results (link frames, Jacobians) live in [`crate::kinematics`]; the model
//! never changes after it is built (pinocchio's model/data split).
//!
//! ## Sources of the numbers
//! DH parameters are Universal Robots' published values, "DH parameters for
//! calculations of kinematics and dynamics" (universal-robots.com, support article
//! "Parameters for calculations of kinematics and dynamics"), standard DH with UR's
//! sign convention: `a2`, `a3` negative. The UR10 (CB3) row matches Robotics Toolbox for
//! Python's `models.DH.UR10()`, which the test suite checks against.
//! Link masses are from the same UR article. Joint speed limits are from the UR10 /
//! UR5 / UR3 / UR10e technical specifications ("joint ranges and speeds").
//! Acceleration limits are not published per joint by UR; the default
//! [`DEFAULT_ACCEL_RAD_S2`] is a conservative choice for planning, set per cell.

use std::f64::consts::FRAC_PI_2;
use std::path::PathBuf;
use std::sync::Arc;

use crate::math::Iso3;

/// Default planning acceleration limit for every joint (rad/s²). Not a UR figure: UR
/// publishes speeds, not per-joint accelerations; cells override it.
pub const DEFAULT_ACCEL_RAD_S2: f64 = 4.0;

/// A robot model preset from Universal Robots' published tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RobotPreset {
    /// UR3 (CB3).
    Ur3,
    /// UR5 (CB3).
    Ur5,
    /// UR10 (CB3), the seed's robot.
    Ur10,
    /// UR10e (e-Series).
    Ur10e,
}

impl RobotPreset {
    /// Every preset, in the order the CLI lists them.
    pub const ALL: [RobotPreset; 4] = [Self::Ur3, Self::Ur5, Self::Ur10, Self::Ur10e];

    /// The name used in cell files (`ur10`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::Ur3 => "ur3",
            Self::Ur5 => "ur5",
            Self::Ur10 => "ur10",
            Self::Ur10e => "ur10e",
        }
    }

    /// Parses a cell-file name.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == s)
    }

    /// Rated (peak) torque per joint (N·m): Universal Robots support article "Max. joint
    /// torques", by joint size (size 0: 12 N·m, 1: 28, 2: 56, 3: 150, 4: 330); UR3 sizes
    /// 2, 2, 1, 0, 0, 0; UR5 3, 3, 3, 1, 1, 1; UR10 and UR10e 4, 4, 3, 2, 2, 2 (UR10 user
    /// manual, technical specifications). What the torque check and the simulation's
    /// servo caps hold the arm to.
    pub fn rated_torque_nm(self) -> [f64; 6] {
        const JOINT_SIZE_NM: [f64; 5] = [12.0, 28.0, 56.0, 150.0, 330.0];
        let sizes: [usize; 6] = match self {
            Self::Ur3 => [2, 2, 1, 0, 0, 0],
            Self::Ur5 => [3, 3, 3, 1, 1, 1],
            Self::Ur10 | Self::Ur10e => [4, 4, 3, 2, 2, 2],
        };
        sizes.map(|k| JOINT_SIZE_NM[k])
    }

    /// Rated payload, tool included (kg): the technical specifications.
    pub fn rated_payload_kg(self) -> f64 {
        match self {
            Self::Ur3 => 3.0,
            Self::Ur5 => 5.0,
            Self::Ur10 => 10.0,
            Self::Ur10e => 12.5,
        }
    }

    /// `(d1, a2, a3, d4, d5, d6)` in metres, UR's published standard-DH values.
    pub fn dh_lengths_m(self) -> [f64; 6] {
        match self {
            Self::Ur3 => [0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819],
            Self::Ur5 => [0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823],
            Self::Ur10 => [0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922],
            Self::Ur10e => [0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655],
        }
    }

    /// Link masses (kg), links 1–6, from UR's dynamics parameters.
    pub fn link_masses_kg(self) -> [f64; 6] {
        match self {
            Self::Ur3 => [2.0, 3.42, 1.26, 0.8, 0.8, 0.35],
            Self::Ur5 => [3.7, 8.393, 2.33, 1.219, 1.219, 0.1879],
            Self::Ur10 => [7.1, 12.7, 4.27, 2.0, 2.0, 0.365],
            Self::Ur10e => [7.369, 13.051, 3.989, 2.1, 1.98, 0.615],
        }
    }

    /// Maximum joint speeds (rad/s) from the technical specifications.
    pub fn max_speed_rad_s(self) -> [f64; 6] {
        let d = |deg: f64| deg.to_radians();
        match self {
            Self::Ur3 => [d(180.0), d(180.0), d(180.0), d(360.0), d(360.0), d(360.0)],
            Self::Ur5 => [d(180.0); 6],
            Self::Ur10 | Self::Ur10e => {
                [d(120.0), d(120.0), d(180.0), d(180.0), d(180.0), d(180.0)]
            }
        }
    }

    /// Collision geometry defaults for this preset, see [`LinkGeometry`].
    pub fn link_geometry(self) -> LinkGeometry {
        // Offsets along the joint axes between the DH frames and the link tubes, from
        // UR's ur_description URDFs (shoulder_offset, elbow_offset); radii are the
        // outer radii of the joint housings from UR's technical drawings, rounded up.
        match self {
            Self::Ur10 => LinkGeometry {
                base_radius_m: 0.095,
                shoulder_radius_m: 0.075,
                upper_arm_radius_m: 0.060,
                forearm_radius_m: 0.045,
                wrist_radius_m: 0.046,
                shoulder_offset_m: 0.220941,
                elbow_offset_m: 0.049041,
            },
            Self::Ur10e => LinkGeometry {
                base_radius_m: 0.095,
                shoulder_radius_m: 0.075,
                upper_arm_radius_m: 0.060,
                forearm_radius_m: 0.045,
                wrist_radius_m: 0.046,
                shoulder_offset_m: 0.176,
                elbow_offset_m: 0.0393,
            },
            Self::Ur5 => LinkGeometry {
                base_radius_m: 0.075,
                shoulder_radius_m: 0.060,
                upper_arm_radius_m: 0.054,
                forearm_radius_m: 0.040,
                wrist_radius_m: 0.040,
                shoulder_offset_m: 0.13585,
                elbow_offset_m: 0.01615,
            },
            Self::Ur3 => LinkGeometry {
                base_radius_m: 0.064,
                shoulder_radius_m: 0.045,
                upper_arm_radius_m: 0.045,
                forearm_radius_m: 0.035,
                wrist_radius_m: 0.032,
                shoulder_offset_m: 0.1198,
                elbow_offset_m: 0.0273,
            },
        }
    }
}

/// One standard-DH row: `T = Rz(θ) · Tz(d) · Tx(a) · Rx(α)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DhRow {
    /// Link length `a` (m).
    pub a_m: f64,
    /// Link offset `d` (m).
    pub d_m: f64,
    /// Link twist `α` (rad).
    pub alpha_rad: f64,
    /// Joint offset added to the joint value (rad); zero for UR arms.
    pub theta_offset_rad: f64,
}

/// Joint position, speed and acceleration limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit per joint (rad).
    pub lower_rad: [f64; 6],
    /// Upper position limit per joint (rad).
    pub upper_rad: [f64; 6],
    /// Speed limit per joint (rad/s).
    pub speed_rad_s: [f64; 6],
    /// Acceleration limit per joint (rad/s²).
    pub accel_rad_s2: [f64; 6],
}

impl JointLimits {
    /// `true` when every joint is within its position limits (inclusive).
    pub fn contains(&self, q: &[f64; 6]) -> bool {
        (0..6).all(|i| q[i] >= self.lower_rad[i] && q[i] <= self.upper_rad[i])
    }

    /// Smallest distance to a position limit (rad) and which joint (0-based) binds.
    /// Negative when outside.
    pub fn slack_rad(&self, q: &[f64; 6]) -> (f64, usize) {
        let mut best = (f64::INFINITY, 0);
        for i in 0..6 {
            let s = (q[i] - self.lower_rad[i]).min(self.upper_rad[i] - q[i]);
            if s < best.0 {
                best = (s, i);
            }
        }
        best
    }
}

/// Sizes of the capsules that model the links for collision (m).
///
/// The capsules run between points of the DH frames, shifted along the joint axes by
/// the offsets below so they lie where UR's link tubes are (see
/// [`crate::collision`] for how each capsule is placed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkGeometry {
    /// Radius of the base column (base frame, z = 0 … d1).
    pub base_radius_m: f64,
    /// Radius of the shoulder housing (joint 2 axis).
    pub shoulder_radius_m: f64,
    /// Radius of the upper-arm tube.
    pub upper_arm_radius_m: f64,
    /// Radius of the forearm tube.
    pub forearm_radius_m: f64,
    /// Radius of the wrist housings (joints 4–6).
    pub wrist_radius_m: f64,
    /// Offset of the upper-arm tube along the joint-2 axis from the DH origin.
    pub shoulder_offset_m: f64,
    /// Offset of the forearm tube along the joint-3 axis from the DH origin.
    pub elbow_offset_m: f64,
}

/// What the links' collision geometry is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LinkShapes {
    /// Convex pieces that contain the manufacturer's published collision meshes
    /// (`collision::robot_links`, derived by `scripts/ur_hulls.py`).
    Published,
    /// The capsules of [`LinkGeometry`]: a custom cover, given by `[robot.links]`.
    Capsules,
}

/// Where a robot's description came from.
#[derive(Clone, Debug, PartialEq)]
pub enum RobotSource {
    /// A built-in preset (`model = "ur10"`).
    Preset(RobotPreset),
    /// A URDF (`urdf = "…"`), read and checked by [`crate::robot_desc`].
    Urdf(Arc<UrdfArm>),
}

/// A URDF arm's description beyond its DH table: names, collision pieces, inertials
/// and ratings, all in the DH frames of [`RobotModel`].
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfArm {
    /// The URDF file.
    pub file: PathBuf,
    /// `<robot name>`.
    pub robot_name: String,
    /// The chain's base link.
    pub base_link: String,
    /// The chain's tip link (the flange the tool is mounted on).
    pub tip_link: String,
    /// The six moving joints' names, base first.
    pub joint_names: [String; 6],
    /// The link that names each body: 0 the base, `i` the child link of joint `i`.
    pub body_names: [String; 7],
    /// Collision geometry as convex pieces, vertices in the body's frame of
    /// [`crate::kinematics::link_frames`] (m).
    pub pieces: Vec<BodyPiece>,
    /// Inertials of bodies 1–6 in those frames; `None` when the URDF lacks any.
    pub inertias: Option<[BodyInertia; 6]>,
    /// `<limit effort>` per joint (N·m); `None` when any is 0 or missing.
    pub effort_nm: Option<[f64; 6]>,
    /// What the reader noted: continuous joints given ±2π, links left out.
    pub notes: Vec<String>,
    /// The `<visual>` elements, drawn by the 3D scene only: nothing is checked
    /// against them.
    pub visuals: Vec<BodyVisual>,
}

/// One `<visual>` element of a URDF body, placed in the body's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyVisual {
    /// The body, 0 (base) … 6 (flange).
    pub body: usize,
    /// The URDF link whose `<visual>` it is.
    pub link: String,
    /// The element's `name` attribute, if any.
    pub name: Option<String>,
    /// Pose of the shape in the body's frame of [`crate::kinematics::link_frames`].
    pub frame_from_visual: Iso3,
    /// The shape, or why it is not drawn.
    pub shape: VisualShape,
}

/// What a `<visual>` element draws, in its own frame (metres).
#[derive(Clone, Debug, PartialEq)]
pub enum VisualShape {
    /// `<box size>`: full edge lengths, centred.
    Box {
        /// Edge lengths along x, y, z.
        size_m: [f64; 3],
    },
    /// `<cylinder radius length>`: along z, centred.
    Cylinder {
        /// Radius.
        radius_m: f64,
        /// Length along z.
        length_m: f64,
    },
    /// `<sphere radius>`, centred.
    Sphere {
        /// Radius.
        radius_m: f64,
    },
    /// `<mesh filename scale>` naming an STL file, read when the scene is drawn.
    Mesh {
        /// The file the filename resolved to.
        path: PathBuf,
        /// The `scale` attribute (default 1 1 1).
        scale: [f64; 3],
    },
    /// Not drawn: a mesh in another format, a file no package directory has, or a
    /// malformed element (visuals are decoration, so none of these is an error).
    Skipped {
        /// Why, for the user.
        reason: String,
    },
}

/// One convex collision piece of a URDF body.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyPiece {
    /// The body, 0 (base) … 6 (flange).
    pub body: usize,
    /// The URDF link whose `<collision>` it is.
    pub link: String,
    /// What it is, e.g. `forearm_link collision 1 (mesh forearm.stl)`.
    pub name: String,
    /// Vertices of the piece in the body's frame (m).
    pub vertices_m: Vec<[f64; 3]>,
}

/// Mass, centre of mass and inertia tensor (about the centre of mass) of one body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyInertia {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Centre of mass in the body's frame (m).
    pub com_m: [f64; 3],
    /// Inertia about the centre of mass, axes of the body's frame (kg·m²), row-major.
    pub inertia_kg_m2: [[f64; 3]; 3],
}

/// The validated robot: kinematic table, limits, placement, geometry and masses.
///
/// Frames: the robot's base frame (`world_from_base`) is the preset's DH frame 0 or the
/// URDF's base link; the flange is DH frame 6 or the URDF's tip link.
/// [`RobotModel::base_from_dh0`] and [`RobotModel::dh6_from_flange`] carry the fixed
/// transforms between the DH table and those frames (`None`: identity, every preset).
#[derive(Clone, Debug, PartialEq)]
pub struct RobotModel {
    /// Where the description came from.
    pub source: RobotSource,
    /// The six DH rows.
    pub dh: [DhRow; 6],
    /// DH frame 0 in the base frame; `None` when they coincide.
    pub base_from_dh0: Option<Iso3>,
    /// The flange in DH frame 6; `None` when they coincide.
    pub dh6_from_flange: Option<Iso3>,
    /// Joint limits.
    pub limits: JointLimits,
    /// Pose of the robot base in the cell's world frame.
    pub world_from_base: Iso3,
    /// Collision capsule sizes (the cover when `link_shapes` is
    /// [`LinkShapes::Capsules`]).
    pub links: LinkGeometry,
    /// Which collision geometry the links have.
    pub link_shapes: LinkShapes,
    /// Link masses (kg), links 1–6.
    pub link_masses_kg: [f64; 6],
    /// Rated (peak) torque per joint (N·m), `None` when unknown (a URDF without
    /// efforts).
    pub rated_torque_nm: Option<[f64; 6]>,
    /// Rated payload, tool included (kg), `None` when unknown.
    pub rated_payload_kg: Option<f64>,
}

impl RobotModel {
    /// A preset with its default limits (±360° everywhere, published speeds,
    /// [`DEFAULT_ACCEL_RAD_S2`]) at the world origin.
    pub fn from_preset(preset: RobotPreset) -> Self {
        let [d1, a2, a3, d4, d5, d6] = preset.dh_lengths_m();
        let row = |a_m, d_m, alpha_rad| DhRow {
            a_m,
            d_m,
            alpha_rad,
            theta_offset_rad: 0.0,
        };
        let two_pi = std::f64::consts::TAU;
        Self {
            source: RobotSource::Preset(preset),
            dh: [
                row(0.0, d1, FRAC_PI_2),
                row(a2, 0.0, 0.0),
                row(a3, 0.0, 0.0),
                row(0.0, d4, FRAC_PI_2),
                row(0.0, d5, -FRAC_PI_2),
                row(0.0, d6, 0.0),
            ],
            limits: JointLimits {
                lower_rad: [-two_pi; 6],
                upper_rad: [two_pi; 6],
                speed_rad_s: preset.max_speed_rad_s(),
                accel_rad_s2: [DEFAULT_ACCEL_RAD_S2; 6],
            },
            world_from_base: Iso3::identity(),
            links: preset.link_geometry(),
            link_shapes: LinkShapes::Published,
            link_masses_kg: preset.link_masses_kg(),
            base_from_dh0: None,
            dh6_from_flange: None,
            rated_torque_nm: Some(preset.rated_torque_nm()),
            rated_payload_kg: Some(preset.rated_payload_kg()),
        }
    }

    /// The preset the model is, `None` for a URDF arm.
    pub fn preset(&self) -> Option<RobotPreset> {
        match &self.source {
            RobotSource::Preset(p) => Some(*p),
            RobotSource::Urdf(_) => None,
        }
    }

    /// The URDF arm's description, `None` for a preset.
    pub fn urdf(&self) -> Option<&UrdfArm> {
        match &self.source {
            RobotSource::Preset(_) => None,
            RobotSource::Urdf(a) => Some(a),
        }
    }

    /// The name a sentence uses: `UR10` for a preset, the URDF's robot name.
    pub fn display_name(&self) -> String {
        match &self.source {
            RobotSource::Preset(p) => p.name().to_uppercase(),
            RobotSource::Urdf(a) => a.robot_name.clone(),
        }
    }

    /// Joint `j`'s name (0-based): the URDF's, or `base`, `shoulder`, `elbow`,
    /// `wrist 1` … for the presets.
    pub fn joint_name(&self, j: usize) -> &str {
        const UR: [&str; 6] = ["base", "shoulder", "elbow", "wrist 1", "wrist 2", "wrist 3"];
        match &self.source {
            RobotSource::Preset(_) => UR[j],
            RobotSource::Urdf(a) => &a.joint_names[j],
        }
    }

    /// A short name for reports: the preset's (`ur10`) or the URDF's robot name.
    pub fn name(&self) -> &str {
        match &self.source {
            RobotSource::Preset(p) => p.name(),
            RobotSource::Urdf(a) => &a.robot_name,
        }
    }

    /// The UR10 with default limits at the origin.
    pub fn ur10() -> Self {
        Self::from_preset(RobotPreset::Ur10)
    }

    /// `(d1, a2, a3, d4, d5, d6)` from the DH table (m).
    pub fn lengths_m(&self) -> [f64; 6] {
        [
            self.dh[0].d_m,
            self.dh[1].a_m,
            self.dh[2].a_m,
            self.dh[3].d_m,
            self.dh[4].d_m,
            self.dh[5].d_m,
        ]
    }

    /// `true` when the table has UR's layout: twists `(π/2, 0, 0, π/2, −π/2, 0)`,
    /// `a1 = d2 = d3 = a4 = a5 = a6 = 0`, no joint offsets, base and flange on DH frames 0
    /// and 6. The UR-specific shortcuts (capsule cover, reach formulas) need it.
    pub fn is_ur_layout(&self) -> bool {
        let alphas = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
        self.base_from_dh0.is_none()
            && self.dh6_from_flange.is_none()
            && self
                .dh
                .iter()
                .zip(alphas)
                .all(|(r, a)| r.alpha_rad == a && r.theta_offset_rad == 0.0)
            && [
                self.dh[0].a_m,
                self.dh[1].d_m,
                self.dh[2].d_m,
                self.dh[3].a_m,
                self.dh[4].a_m,
                self.dh[5].a_m,
            ]
            .iter()
            .all(|v| *v == 0.0)
    }

    /// The shoulder point in the base frame: on the joint-1 axis, `d1` from DH frame 0
    /// (for UR arms the joint-2 axis crosses the joint-1 axis there).
    pub fn shoulder_base_m(&self) -> [f64; 3] {
        let p = crate::math::Point3::new(0.0, 0.0, self.dh[0].d_m);
        match &self.base_from_dh0 {
            None => [p.x, p.y, p.z],
            Some(b) => {
                let q = b * p;
                [q.x, q.y, q.z]
            }
        }
    }

    /// Length of each DH row's step (m), `sqrt(a² + d²)`; the last row's includes the
    /// flange offset from DH frame 6.
    pub fn row_steps_m(&self) -> [f64; 6] {
        let mut s = self.dh.map(|r| r.a_m.hypot(r.d_m));
        if let Some(f) = &self.dh6_from_flange {
            s[5] += f.translation.vector.norm();
        }
        s
    }

    /// Upper bound on the distance from the shoulder point ([`Self::shoulder_base_m`])
    /// to the origin of each frame of [`crate::kinematics::link_frames`] (m); frame 0 is
    /// `d1` away.
    pub fn frame_reach_from_shoulder_m(&self) -> [f64; 7] {
        let steps = self.row_steps_m();
        let mut out = [0.0; 7];
        out[0] = self.dh[0].d_m.abs();
        out[1] = self.dh[0].a_m.abs();
        for k in 2..7 {
            out[k] = out[k - 1] + steps[k - 1];
        }
        out
    }

    /// Upper bound on the distance from the shoulder to the wrist centre (m): |a2| + |a3|
    /// for UR arms, the rows' steps from the shoulder to frame 4 otherwise.
    pub fn arm_reach_m(&self) -> f64 {
        if self.is_ur_layout() {
            self.dh[1].a_m.abs() + self.dh[2].a_m.abs()
        } else {
            self.frame_reach_from_shoulder_m()[4]
        }
    }

    /// Farthest the TCP can be from the shoulder (m): every link length plus the tool
    /// (`flange_from_tcp`, the TCP in the flange frame).
    pub fn max_reach_m(&self, flange_from_tcp: &Iso3) -> f64 {
        let tool_m = flange_from_tcp.translation.vector.norm();
        if !self.is_ur_layout() {
            return self.frame_reach_from_shoulder_m()[6] + tool_m;
        }
        let [_, a2, a3, d4, d5, d6] = self.lengths_m();
        a2.abs() + a3.abs() + (d4 * d4 + (d5.abs() + d6.abs() + tool_m).powi(2)).sqrt()
    }
}

/// What a cell asks of a URDF (`[robot] urdf`, `package_dirs`, `base_link`,
/// `tip_link`), paths resolved against the cell file's directory.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfRequest {
    /// The URDF file.
    pub file: PathBuf,
    /// Directories holding `package://` packages, first match wins.
    pub package_dirs: Vec<PathBuf>,
    /// The chain's root link (`None`: the URDF's root).
    pub base_link: Option<String>,
    /// The chain's tip link (`None`: `tool0` if below the base, else the single leaf).
    pub tip_link: Option<String>,
}

/// A URDF arm as the cell loader needs it: the DH form of its chain, its limits and its
/// description. Made by [`crate::robot_desc::urdf_robot`].
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfRobot {
    /// The six DH rows.
    pub dh: [DhRow; 6],
    /// DH frame 0 in the base link's frame (`None`: identity).
    pub base_from_dh0: Option<Iso3>,
    /// The tip link in DH frame 6 (`None`: identity).
    pub dh6_from_flange: Option<Iso3>,
    /// Lower position limits (rad).
    pub lower_rad: [f64; 6],
    /// Upper position limits (rad).
    pub upper_rad: [f64; 6],
    /// `<limit velocity>` (rad/s); `None` for a joint without one (or 0).
    pub speed_rad_s: [Option<f64>; 6],
    /// Names, collision pieces, inertials.
    pub arm: UrdfArm,
}

/// Reads a URDF for the cell loader: the message names the URDF file, the element
/// and what is allowed.
pub type UrdfLoader<'a> = &'a dyn Fn(&UrdfRequest) -> Result<UrdfRobot, String>;
