//! The validated cell. Every length is in metres, every angle in radians, every pose an
//! isometry named `a_from_b`. Built once from the TOML spec and never mutated.

use std::path::PathBuf;

use crate::math::{Iso3, Joints, Point3, UnitQuaternion, Vector3};
use crate::model::RobotModel;

/// A part colour. The producer, the bins and the detector's HSV ranges all use these.
/// In reports: `"red"`, `"green"`, `"blue"` ([`PartColor::name`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PartColor {
    /// Red (its hue range wraps around 0).
    Red,
    /// Green.
    Green,
    /// Blue.
    Blue,
}

impl PartColor {
    /// Every colour.
    pub const ALL: [PartColor; 3] = [Self::Red, Self::Green, Self::Blue];

    /// The cell-file name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Red => "red",
            Self::Green => "green",
            Self::Blue => "blue",
        }
    }

    /// Parses a cell-file name.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == s)
    }

    /// The surface colour used when rendering cubes and bins (sRGB, 0–255).
    pub fn rgb(self) -> [u8; 3] {
        match self {
            Self::Red => [200, 30, 30],
            Self::Green => [30, 170, 50],
            Self::Blue => [30, 60, 200],
        }
    }
}

/// Gripper type. In reports: `"vacuum"`, `"rg2"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GripperKind {
    /// Suction cup: the part's yaw does not matter.
    Vacuum,
    /// OnRobot RG2 two-finger gripper: fingers close on two opposite faces.
    Rg2,
}

impl GripperKind {
    /// Where the TCP sits below the part's top face at the grasp, along the tool axis
    /// (m): the vacuum cup on the face (0); the RG2's fingertips 2 cm above the part's
    /// bottom, so the pads cover its sides (`side − 0.02`).
    pub fn tcp_below_top_m(self, side_m: f64) -> f64 {
        match self {
            Self::Vacuum => 0.0,
            Self::Rg2 => (side_m - 0.02).max(0.0),
        }
    }

    /// The cell-file name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Vacuum => "vacuum",
            Self::Rg2 => "rg2",
        }
    }

    /// The geometry and timing a cell gets for this gripper when its `[tool]` table
    /// does not give them: what the loader fills in, and what the simulation uses when
    /// it switches a cell to the other gripper.
    pub fn defaults(self) -> GripperDefaults {
        match self {
            // A vacuum cup on a short stem.
            Self::Vacuum => GripperDefaults {
                body_length_m: 0.09,
                body_radius_m: 0.03,
                tcp_z_m: 0.10,
                actuation_time_s: 0.2,
            },
            // The RG2 body (OnRobot data sheet: 213 mm long with fingers, ~80 mm wide).
            Self::Rg2 => GripperDefaults {
                body_length_m: 0.18,
                body_radius_m: 0.045,
                tcp_z_m: 0.20,
                actuation_time_s: 0.5,
            },
        }
    }
}

/// A gripper's default geometry and timing ([`GripperKind::defaults`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GripperDefaults {
    /// `tool.body_length`: the gripper body's length from the flange (m).
    pub body_length_m: f64,
    /// `tool.body_radius`: the radius of the body's collision cylinder (m).
    pub body_radius_m: f64,
    /// `tool.tcp_offset`: the TCP's distance from the flange along the tool axis (m).
    pub tcp_z_m: f64,
    /// `tool.actuation_time`: time to close or open (s).
    pub actuation_time_s: f64,
}

/// The gripper's geometry and behaviour.
#[derive(Clone, Debug, PartialEq)]
pub struct Gripper {
    /// Which gripper.
    pub kind: GripperKind,
    /// Radius of the cylinder that models the gripper body for collision (m).
    pub body_radius_m: f64,
    /// Length of the gripper body from the flange along the tool axis (m).
    pub body_length_m: f64,
    /// Vacuum: accepted offset of the cup from the top-face centre (m).
    pub cup_tolerance_m: f64,
    /// RG2: maximum finger opening (m).
    pub stroke_m: f64,
    /// RG2: maximum grip force (N).
    pub force_n: f64,
    /// Time to close or open (vacuum build-up / finger travel) (s).
    pub actuation_time_s: f64,
    /// Vacuum: diameter of the suction cup's sealing lip (m).
    pub cup_diameter_m: f64,
    /// Vacuum: the vacuum level, gauge pressure below ambient (Pa, negative).
    pub vacuum_pa: f64,
}

impl Gripper {
    /// Vacuum: height of the suction cup along the tool axis; its face is the TCP (m).
    /// A flat bellows-less cup of a Schmalz SPB1/Piab F-series size.
    pub const CUP_HEIGHT_M: f64 = 0.01;
    /// Vacuum: radial width of the cup's lip beyond `cup_diameter_m / 2` (m): the rim
    /// that stands out of the sealing diameter.
    pub const CUP_LIP_WIDTH_M: f64 = 0.003;
    /// RG2: thickness of a finger pad along the closing direction (m).
    pub const FINGER_THICKNESS_M: f64 = 0.008;
    /// RG2: width of a finger pad across the closing direction (m).
    pub const FINGER_WIDTH_M: f64 = 0.02;
    /// RG2: length of a pad along the tool axis (m); it ends at the TCP.
    pub const FINGER_LENGTH_M: f64 = 0.05;

    /// Vacuum: the cup's outer radius, lip included (m).
    pub fn cup_outer_radius_m(&self) -> f64 {
        0.5 * self.cup_diameter_m + Self::CUP_LIP_WIDTH_M
    }

    /// Vacuum: the largest pull the cup holds, `|Δp|·A` (N).
    pub fn vacuum_hold_force_n(&self) -> f64 {
        let r = 0.5 * self.cup_diameter_m;
        self.vacuum_pa.abs() * std::f64::consts::PI * r * r
    }
}

/// The tool: where the TCP is and which gripper.
#[derive(Clone, Debug, PartialEq)]
pub struct Tool {
    /// TCP pose in the flange frame.
    pub flange_from_tcp: Iso3,
    /// Gripper description.
    pub gripper: Gripper,
}

/// The conveyor. Its frame: origin on the belt's top surface at the producer end, on the
/// centre line; x along the direction of travel, z up.
#[derive(Clone, Debug, PartialEq)]
pub struct Conveyor {
    /// Conveyor frame in the world.
    pub world_from_conveyor: Iso3,
    /// Belt length along x (m).
    pub length_m: f64,
    /// Belt width (m).
    pub width_m: f64,
    /// Height of the belt's top surface above the floor (m); equals the z of the
    /// conveyor frame's origin.
    pub belt_height_m: f64,
    /// Belt speed (m/s).
    pub speed_m_s: f64,
    /// Position of the stop sensor along the belt, from the producer end (m). A cube
    /// stopped by it rests with its centre here: this is the pick point.
    pub stop_x_m: f64,
    /// Height of the side rails above the belt (m).
    pub rail_height_m: f64,
}

impl Conveyor {
    /// The point on the belt surface (world) where cubes stop, on the centre line.
    pub fn stop_point_world(&self) -> Point3<f64> {
        self.world_from_conveyor * Point3::new(self.stop_x_m, 0.0, 0.0)
    }

    /// Unit vector of travel in the world frame.
    pub fn travel_dir_world(&self) -> Vector3<f64> {
        self.world_from_conveyor * Vector3::x()
    }
}

/// The part producer at the belt's start.
#[derive(Clone, Debug, PartialEq)]
pub struct Producer {
    /// Time between drops (s).
    pub interval_s: f64,
    /// The colours produced.
    pub colors: Vec<PartColor>,
    /// Never more than this many cubes of one colour in a row (the seed: 2).
    pub max_same_in_row: u32,
    /// Where cubes are dropped, along the belt from its start (m).
    pub drop_x_m: f64,
    /// Drop height above the belt (m).
    pub drop_height_m: f64,
    /// Cubes land with their centre within ± this of the belt centre line (m).
    pub lateral_spread_m: f64,
    /// Cubes land with yaw within ± this (rad).
    pub yaw_spread_rad: f64,
    /// Cube edge length (m).
    pub cube_size_m: f64,
    /// Cube mass (kg).
    pub cube_mass_kg: f64,
}

/// Axis-aligned box in its own frame, used for fixtures (camera mount).
#[derive(Clone, Debug, PartialEq)]
pub struct BoxFixture {
    /// Centre pose in the world.
    pub world_from_box: Iso3,
    /// Half extents (m).
    pub half_extents_m: Vector3<f64>,
}

/// The camera: a pinhole looking at the stop point. Its optical frame: z along the view
/// direction, x to the image right, y to the image bottom (OpenCV's convention).
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Optical frame in the world.
    pub world_from_camera: Iso3,
    /// Image width (px).
    pub width_px: u32,
    /// Image height (px).
    pub height_px: u32,
    /// Horizontal field of view (rad); the vertical one follows from square pixels.
    pub hfov_rad: f64,
    /// The mount that holds the camera, an obstacle for the robot.
    pub mount: Option<BoxFixture>,
}

impl Camera {
    /// Focal length in pixels: `fx = fy = (width / 2) / tan(hfov / 2)`; the principal
    /// point is the image centre `(width/2, height/2)` in pixel-edge coordinates.
    pub fn focal_px(&self) -> f64 {
        0.5 * self.width_px as f64 / (0.5 * self.hfov_rad).tan()
    }
}

/// A bin for one colour. Its frame: origin at the centre of the inner floor, z up.
#[derive(Clone, Debug, PartialEq)]
pub struct Bin {
    /// Unique id.
    pub id: String,
    /// Which colour belongs here.
    pub color: PartColor,
    /// Bin frame in the world.
    pub world_from_bin: Iso3,
    /// Inner size x, y (m).
    pub inner_size_m: [f64; 2],
    /// Wall height above the inner floor (m).
    pub wall_height_m: f64,
    /// Wall thickness (m).
    pub wall_thickness_m: f64,
    /// Height of the TCP drop point above the inner floor (m).
    pub drop_height_m: f64,
}

impl Bin {
    /// TCP drop point in the world.
    pub fn drop_point_world(&self) -> Point3<f64> {
        self.world_from_bin * Point3::new(0.0, 0.0, self.drop_height_m)
    }
}

/// Geometry of an extra obstacle.
#[derive(Clone, Debug, PartialEq)]
pub enum ObstacleShape {
    /// A box with the given half extents (m).
    Box {
        /// Half extents (m).
        half_extents_m: Vector3<f64>,
    },
    /// A cylinder along its local z.
    Cylinder {
        /// Radius (m).
        radius_m: f64,
        /// Half height (m).
        half_height_m: f64,
    },
    /// A triangle mesh read from an STL file.
    Mesh {
        /// Where it was read from.
        path: PathBuf,
        /// Vertices in the obstacle frame (m, after the file's scale).
        vertices_m: Vec<Point3<f64>>,
        /// Triangles as vertex indices.
        triangles: Vec<[u32; 3]>,
    },
}

/// An extra obstacle in the cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Unique id.
    pub id: String,
    /// Pose in the world.
    pub world_from_obstacle: Iso3,
    /// Geometry.
    pub shape: ObstacleShape,
}

/// HSV range for one colour in OpenCV units: H 0–180, S and V 0–255. When
/// `h_min > h_max` the range wraps around hue 0 (red).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HsvRange {
    /// Lowest hue.
    pub h_min: u8,
    /// Highest hue.
    pub h_max: u8,
    /// Lowest saturation.
    pub s_min: u8,
    /// Highest saturation.
    pub s_max: u8,
    /// Lowest value.
    pub v_min: u8,
    /// Highest value.
    pub v_max: u8,
}

impl HsvRange {
    /// Whether an OpenCV-scaled HSV triple is inside, honouring hue wrap-around.
    #[inline]
    pub fn contains(&self, h: u8, s: u8, v: u8) -> bool {
        let h_ok = if self.h_min <= self.h_max {
            h >= self.h_min && h <= self.h_max
        } else {
            h >= self.h_min || h <= self.h_max
        };
        h_ok && s >= self.s_min && s <= self.s_max && v >= self.v_min && v <= self.v_max
    }
}

/// Vision parameters (the seed's pipeline).
#[derive(Clone, Debug, PartialEq)]
pub struct VisionParams {
    /// Pixels with grey level above this are masked out first (seed: 230).
    pub bright_threshold: u8,
    /// HSV range per colour.
    pub hsv: Vec<(PartColor, HsvRange)>,
    /// Smallest blob kept, as a fraction of the expected cube top-face area in pixels.
    pub min_area_fraction: f64,
}

impl VisionParams {
    /// The HSV range of a colour, if configured.
    pub fn range(&self, color: PartColor) -> Option<&HsvRange> {
        self.hsv.iter().find(|(c, _)| *c == color).map(|(_, r)| r)
    }
}

/// Named targets and IK seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct Targets {
    /// Home configuration (rad).
    pub home: Joints,
    /// Height of the approach/retreat poses above pick and drop (m).
    pub approach_height_m: f64,
    /// Tool orientation for picking and dropping, `world_from_tcp` rotation.
    pub world_from_tcp_down: UnitQuaternion<f64>,
    /// IK seeds per target name (`pick`, or a bin id), as the seed project needed.
    pub seeds: Vec<(String, Joints)>,
}

/// Thresholds for `verify`'s margins and certification (serialised as they are in
/// `verify`'s JSON report).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Thresholds {
    /// Minimum reach slack (m).
    pub reach_slack_m: f64,
    /// Minimum joint-limit slack (rad).
    pub joint_slack_rad: f64,
    /// Minimum robot-to-cell clearance (m).
    pub clearance_m: f64,
    /// Minimum self-clearance between non-adjacent links (m).
    pub self_clearance_m: f64,
    /// Minimum Yoshikawa manipulability.
    pub manipulability_min: f64,
    /// Minimum distance to a singularity (see the kinematics docs for the measure).
    pub singularity_min: f64,
    /// Largest joint motion between two collision checks along a path (m of link travel).
    pub path_check_step_m: f64,
    /// Certification: minimum throughput (cubes/min).
    pub throughput_min_per_min: f64,
    /// Certification: minimum sort accuracy (0–1).
    pub accuracy_min: f64,
    /// `verify --tolerance`: the smallest acceptable probability (0–1) that every static
    /// check passes under installation errors.
    #[serde(default = "default_pass_probability_min")]
    pub pass_probability_min: f64,
    /// Grasp: the gripper's hold (vacuum `|Δp|·A`, RG2 `2·μ·F`) must exceed the part's
    /// weight plus its peak inertial load along the certified moves times this.
    #[serde(default = "default_hold_safety_factor")]
    pub hold_safety_factor: f64,
}

/// The default of [`Thresholds::hold_safety_factor`]: Schmalz's minimum safety factor
/// for a suction gripper lifting horizontally (1.5; vacuum handbook, "holding force").
pub const DEFAULT_HOLD_SAFETY_FACTOR: f64 = 1.5;

fn default_hold_safety_factor() -> f64 {
    DEFAULT_HOLD_SAFETY_FACTOR
}

/// The default of [`Thresholds::pass_probability_min`].
pub const DEFAULT_PASS_PROBABILITY_MIN: f64 = 0.99;

fn default_pass_probability_min() -> f64 {
    DEFAULT_PASS_PROBABILITY_MIN
}

/// The largest position σ an installation tolerance may have (m): draws are truncated
/// at 3σ, so a part moves at most 3 m, and every displaced cell stays within the
/// loader's ±100 m world.
pub const MAX_POSITION_SIGMA_M: f64 = 1.0;
/// The largest yaw σ an installation tolerance may have (rad): 180°.
pub const MAX_ANGLE_SIGMA_RAD: f64 = std::f64::consts::PI;

/// One fixture's installation tolerance from the cell's `[tolerance]` table; `None`
/// takes the value `verify --tolerance POS_M,ANGLE_DEG` gives every fixture.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FixtureTolerance {
    /// Standard deviation of the planar offset per axis (m); for the TCP, of the offset
    /// per flange axis.
    pub position_m: Option<f64>,
    /// Standard deviation of the yaw about the fixture's vertical axis (rad).
    pub yaw_rad: Option<f64>,
}

/// The cell's `[tolerance]` table: per-fixture installation tolerances for
/// `verify --tolerance`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ToleranceSpec {
    /// The robot base.
    pub robot: FixtureTolerance,
    /// The TCP offset (position only).
    pub tcp: FixtureTolerance,
    /// The conveyor (and with it the pick point).
    pub conveyor: FixtureTolerance,
    /// The camera and its mount.
    pub camera: FixtureTolerance,
    /// Per bin, in [`Cell::bins`] order.
    pub bins: Vec<FixtureTolerance>,
    /// Per obstacle, in [`Cell::obstacles`] order.
    pub obstacles: Vec<FixtureTolerance>,
}

/// Parameters of the physics simulation, the cell file's `[sim]` section.
///
/// The arm's joints are PD position servos: torque
/// `τ = kp·(q_ref − q) + kd·(q̇_ref − q̇)`, clamped to `max_torque_nm`. No gravity or
/// payload feed-forward: a heavier cube sags and lags the arm, as it did for the seed.
#[derive(Clone, Debug, PartialEq)]
pub struct SimParams {
    /// Physics time step (s).
    pub dt_s: f64,
    /// Solver iterations per step: rapier's substeps, each re-solving the arm's
    /// multibody, its joint servos and every contact at `dt_s / solver_iterations`.
    ///
    /// Default 2: a 300 s vacuum run costs ~0.6 of what it costs with four, while the
    /// servos track only a little less stiffly (vacuum TCP tracking error rms 7.5 mm,
    /// against 6.4 mm with four substeps and 5.9 mm with eight) and the outcomes of
    /// seeds 1–5 (both grippers) stay within one cube of four substeps'.
    pub solver_iterations: usize,
    /// Default simulated duration of a run (s).
    pub duration_s: f64,
    /// Proportional gain per joint (N·m/rad).
    pub kp_nm_rad: [f64; 6],
    /// Derivative gain per joint (N·m·s/rad); zeros give the seed's P-only control.
    pub kd_nm_s_rad: [f64; 6],
    /// Torque limit per joint (N·m); by default the arm's rated torques
    /// ([`crate::model::RobotPreset::rated_torque_nm`]).
    pub max_torque_nm: [f64; 6],
    /// How many times a failed detection or grasp is retried before it is reported.
    pub retries: u32,
    /// Time the arm waits at a grasp or release pose before acting (s).
    pub settle_time_s: f64,
    /// Friction coefficient between the belt and the cubes.
    pub belt_friction: f64,
    /// Friction coefficient between the RG2's finger pads and the cubes.
    pub finger_friction: f64,
    /// The watchdog fails a run when nothing progresses (no cube produced, grasped,
    /// landed or rejected) for this long (s).
    pub stall_timeout_s: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            dt_s: 1.0 / 120.0,
            solver_iterations: 2,
            duration_s: 300.0,
            kp_nm_rad: [40_000.0, 40_000.0, 20_000.0, 4_000.0, 4_000.0, 2_000.0],
            kd_nm_s_rad: [800.0, 800.0, 400.0, 80.0, 80.0, 40.0],
            // The UR10's rated torques; the loader uses the cell's arm's.
            max_torque_nm: crate::model::RobotPreset::Ur10.rated_torque_nm(),
            retries: 2,
            settle_time_s: 0.05,
            belt_friction: 0.8,
            finger_friction: 1.0,
            stall_timeout_s: 30.0,
        }
    }
}

/// The validated cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Name from the file.
    pub name: String,
    /// The file it came from; `None` for the built-in default.
    pub source: Option<PathBuf>,
    /// The robot.
    pub robot: RobotModel,
    /// The tool.
    pub tool: Tool,
    /// Height of the floor plane in the world (m); `None` for no floor.
    pub floor_z_m: Option<f64>,
    /// The conveyor.
    pub conveyor: Conveyor,
    /// The part producer.
    pub producer: Producer,
    /// The camera.
    pub camera: Camera,
    /// The bins, one per colour at least.
    pub bins: Vec<Bin>,
    /// Extra obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Targets and seeds.
    pub targets: Targets,
    /// Vision parameters.
    pub vision: VisionParams,
    /// Thresholds for checks.
    pub thresholds: Thresholds,
    /// Physics simulation parameters (`[sim]`).
    pub sim: SimParams,
    /// Installation tolerances (`[tolerance]`).
    pub tolerance: ToleranceSpec,
    /// Injected faults (`[faults]`), all off by default.
    pub faults: Faults,
    /// How the arm's moves are chosen and timed (`[motion]`, `[robot] max_jerk`).
    pub motion: MotionParams,
}

/// Injected sensor and controller faults (`[faults]`): all zero (off) by default.
#[derive(Clone, Debug, PartialEq)]
pub struct Faults {
    /// Standard deviation of Gaussian pixel noise on every channel (grey levels).
    pub pixel_noise_sigma: f64,
    /// Exposure scale of the camera image (1 = nominal).
    pub exposure_scale: f64,
    /// Position error of the camera used to back-project (perception's calibration)
    /// against the camera that renders, in the rendering camera's frame (m).
    pub camera_position_error_m: [f64; 3],
    /// Rotation error (roll, pitch, yaw about the camera's own axes) of the
    /// back-projecting camera (rad).
    pub camera_rotation_error_rad: [f64; 3],
    /// Time from taking the picture to the controller receiving the target (s).
    pub perception_latency_s: f64,
    /// Delay between the controller's joint command and the servos receiving it (s).
    pub controller_latency_s: f64,
    /// Error added to every detected yaw before an RG2 grasp (rad).
    pub rg2_yaw_error_rad: f64,
}

impl Default for Faults {
    fn default() -> Self {
        Self {
            pixel_noise_sigma: 0.0,
            exposure_scale: 1.0,
            camera_position_error_m: [0.0; 3],
            camera_rotation_error_rad: [0.0; 3],
            perception_latency_s: 0.0,
            controller_latency_s: 0.0,
            rg2_yaw_error_rad: 0.0,
        }
    }
}

impl Faults {
    /// The camera's calibration error as a pose: `rendering_camera_from_assumed_camera`.
    pub fn camera_error(&self) -> Iso3 {
        let [x, y, z] = self.camera_position_error_m;
        let [r, p, w] = self.camera_rotation_error_rad;
        Iso3::from_parts(
            crate::math::Translation3::new(x, y, z),
            crate::math::UnitQuaternion::from_euler_angles(r, p, w),
        )
    }
}

/// The time parametrisation of the arm's moves (`[motion] profile`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MotionProfile {
    /// Synchronised time-optimal profiles under the joint speed, acceleration (and
    /// jerk, when given) limits: UR's own controller uses trapezoidal profiles.
    #[default]
    TimeOptimal,
    /// 3-4-5 quintics, the original project's moves (for comparison).
    Quintic,
}

impl MotionProfile {
    /// Every profile, in the order the cell-file reference lists them.
    pub const ALL: [MotionProfile; 2] = [MotionProfile::TimeOptimal, MotionProfile::Quintic];

    /// The cell-file name: `time-optimal`, `quintic`.
    pub fn name(self) -> &'static str {
        match self {
            MotionProfile::TimeOptimal => "time-optimal",
            MotionProfile::Quintic => "quintic",
        }
    }

    /// The profile of a cell-file name.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == s)
    }
}

/// Default planning budget per move (ms).
pub const DEFAULT_PLAN_BUDGET_MS: u64 = 200;

/// `[motion]` and `[robot] max_jerk`: how moves are chosen and timed.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionParams {
    /// The time parametrisation.
    pub profile: MotionProfile,
    /// Time the planner may spend on one blocked move before it gives up (ms).
    pub plan_budget_ms: u64,
    /// Per-joint jerk limits (rad/s³); `None`: acceleration-limited profiles.
    pub jerk_rad_s3: Option<[f64; 6]>,
}

impl Default for MotionParams {
    fn default() -> Self {
        Self {
            profile: MotionProfile::default(),
            plan_budget_ms: DEFAULT_PLAN_BUDGET_MS,
            jerk_rad_s3: None,
        }
    }
}

impl Cell {
    /// The bin for a colour.
    pub fn bin_for(&self, color: PartColor) -> Option<&Bin> {
        self.bins.iter().find(|b| b.color == color)
    }

    /// The centre of the top face of a cube resting at the stop point.
    pub fn cube_top_world(&self) -> Point3<f64> {
        self.conveyor.stop_point_world() + Vector3::z() * self.producer.cube_size_m
    }

    /// The nominal pick pose, `world_from_tcp`, tool pointing down: the TCP where the
    /// gripper holds a cube resting at the stop point (the vacuum cup on its top face,
    /// the RG2's fingertips 2 cm above the belt: [`GripperKind::tcp_below_top_m`]).
    pub fn pick_pose_world(&self) -> Iso3 {
        let s = self.producer.cube_size_m;
        let p = self.cube_top_world() - Vector3::z() * self.tool.gripper.kind.tcp_below_top_m(s);
        Iso3::from_parts(p.coords.into(), self.targets.world_from_tcp_down)
    }

    /// The pick approach, `world_from_tcp`: the pick pose `targets.approach_height`
    /// higher, so the part is lifted by that much whichever gripper holds it.
    pub fn pick_approach_pose_world(&self) -> Iso3 {
        let pick = self.pick_pose_world();
        Iso3::from_parts(
            (pick.translation.vector + Vector3::z() * self.targets.approach_height_m).into(),
            pick.rotation,
        )
    }

    /// The drop pose of a bin, `world_from_tcp`, tool pointing down.
    pub fn drop_pose_world(&self, bin: &Bin) -> Iso3 {
        Iso3::from_parts(
            bin.drop_point_world().coords.into(),
            self.targets.world_from_tcp_down,
        )
    }

    /// The seed configuration given for a target, if any.
    pub fn seed_for(&self, target: &str) -> Option<&Joints> {
        self.targets
            .seeds
            .iter()
            .find(|(n, _)| n == target)
            .map(|(_, q)| q)
    }
}
