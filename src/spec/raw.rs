//! Serde structs that mirror the cell TOML exactly (the "LowArgs" of ripgrep's
//! layering). Nothing here is validated; [`super::load`] turns it into a
//! [`crate::model::Cell`].
//!
//! Angles: a key without suffix is in radians; the same key with `_deg` is in degrees
//! (give one or the other). Speeds `_deg_s`, accelerations `_deg_s2`. Everything else
//! is SI: metres, seconds, kilograms, m/s, newtons.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::Deserialize;

/// A celldesign cell file: one pick-and-place cell. Units are SI (m, s, kg, m/s, N);
/// angles are radians unless the key ends in `_deg` (give one form or the other). The
/// reference is docs/cell-file.md; ranges and cross-key rules are checked by
/// `celldesign check`.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "celldesign cell file")]
pub struct RawCell {
    /// The cell's name, shown in reports (default: "unnamed cell").
    pub name: Option<String>,
    #[serde(default)]
    pub robot: RawRobot,
    #[serde(default)]
    pub tool: RawTool,
    #[serde(default)]
    pub floor: RawFloor,
    #[serde(default)]
    pub conveyor: RawConveyor,
    #[serde(default)]
    pub producer: RawProducer,
    #[serde(default)]
    pub camera: RawCamera,
    /// `[[bins]]`: one bin per produced colour (required).
    #[serde(default)]
    pub bins: Vec<RawBin>,
    /// `[[obstacles]]`: boxes, cylinders and STL meshes the arm must clear.
    #[serde(default)]
    pub obstacles: Vec<RawObstacle>,
    #[serde(default)]
    pub targets: RawTargets,
    #[serde(default)]
    pub vision: RawVision,
    #[serde(default)]
    pub thresholds: RawThresholds,
    #[serde(default)]
    pub sim: RawSim,
    #[serde(default)]
    pub tolerance: RawTolerance,
    #[serde(default)]
    pub faults: RawFaults,
    #[serde(default)]
    pub motion: RawMotion,
}

/// `[motion]`: how the arm's moves are chosen and timed.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawMotion {
    /// Move timing: `time-optimal` (synchronised, speed-, acceleration- and jerk-limited; the default) or `quintic` (3-4-5 polynomial).
    pub profile: Option<String>,
    /// Search time allowed per blocked move before "no collision-free path found", in ms (1 … 60000; default 200).
    pub plan_budget_ms: Option<i64>,
}

/// `[robot]`: the arm (a preset or a URDF), its base pose and its joint limits.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRobot {
    /// Preset arm: `ur3`, `ur5`, `ur10` (the default) or `ur10e`, from UR's published DH tables. Not with `urdf`.
    pub model: Option<String>,
    /// A URDF file of a 6-axis arm, relative to the cell file, instead of a preset.
    pub urdf: Option<String>,
    /// With `urdf`: directories where `package://NAME/rest` mesh paths are looked up as `DIR/NAME/rest`, first match wins.
    pub package_dirs: Option<Vec<String>>,
    /// With `urdf`: the chain's first link (default: the URDF's root).
    pub base_link: Option<String>,
    /// With `urdf`: the chain's last link, where the tool is mounted (default: `tool0` if below the base, else the single leaf).
    pub tip_link: Option<String>,
    /// Rated payload in kg, what the payload check holds tool and part to (default: the preset's; none for a URDF).
    pub rated_payload: Option<f64>,
    /// Rated torque per joint in N·m, for the torque check and the simulation's servo caps (default: the preset's, or the URDF's `<limit effort>`).
    #[serde(default, deserialize_with = "exact::opt")]
    pub rated_torque: Option<[f64; 6]>,
    /// Base position in the world frame (x, y, z), in m.
    #[serde(default, deserialize_with = "exact::opt")]
    pub position: Option<[f64; 3]>,
    /// Base orientation in the world frame as roll, pitch, yaw, in rad.
    #[serde(default, deserialize_with = "exact::opt")]
    pub rpy: Option<[f64; 3]>,
    /// Base orientation in the world frame as roll, pitch, yaw, in degrees.
    #[serde(default, deserialize_with = "exact::opt")]
    pub rpy_deg: Option<[f64; 3]>,
    /// Lower joint position limits, in rad (default: −2π, or the URDF's `<limit>`).
    #[serde(default, deserialize_with = "exact::opt")]
    pub lower: Option<[f64; 6]>,
    /// Lower joint position limits, in degrees.
    #[serde(default, deserialize_with = "exact::opt")]
    pub lower_deg: Option<[f64; 6]>,
    /// Upper joint position limits, in rad (default: +2π, or the URDF's `<limit>`).
    #[serde(default, deserialize_with = "exact::opt")]
    pub upper: Option<[f64; 6]>,
    /// Upper joint position limits, in degrees.
    #[serde(default, deserialize_with = "exact::opt")]
    pub upper_deg: Option<[f64; 6]>,
    /// Joint speed limits, in rad/s (default: the UR data sheet, or the URDF's `<limit velocity>`).
    #[serde(default, deserialize_with = "exact::opt")]
    pub max_speed: Option<[f64; 6]>,
    /// Joint speed limits, in degrees/s.
    #[serde(default, deserialize_with = "exact::opt")]
    pub max_speed_deg_s: Option<[f64; 6]>,
    /// Joint acceleration limits, in rad/s² (default 4.0).
    #[serde(default, deserialize_with = "exact::opt")]
    pub max_accel: Option<[f64; 6]>,
    /// Joint acceleration limits, in degrees/s².
    #[serde(default, deserialize_with = "exact::opt")]
    pub max_accel_deg_s2: Option<[f64; 6]>,
    /// Joint jerk limits, in rad/s³; given, the time-optimal moves are jerk-limited (double-S). Default: none.
    #[serde(default, deserialize_with = "exact::opt")]
    pub max_jerk: Option<[f64; 6]>,
    /// Joint jerk limits, in degrees/s³.
    #[serde(default, deserialize_with = "exact::opt")]
    pub max_jerk_deg_s3: Option<[f64; 6]>,
    #[serde(default)]
    pub links: RawLinks,
}

/// `[robot.links]`: a capsule cover instead of the real links (presets only).
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawLinks {
    /// Base capsule radius, in m.
    pub base_radius: Option<f64>,
    /// Shoulder capsule radius, in m.
    pub shoulder_radius: Option<f64>,
    /// Upper-arm capsule radius, in m.
    pub upper_arm_radius: Option<f64>,
    /// Forearm capsule radius, in m.
    pub forearm_radius: Option<f64>,
    /// Wrist capsules' radius, in m.
    pub wrist_radius: Option<f64>,
}

/// `[tool]`: the gripper and the TCP.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawTool {
    /// `vacuum` (the default) or `rg2`.
    pub gripper: Option<String>,
    /// TCP position in the flange frame (x, y, z), in m: x, y within ±2 m, z 0 … 2 m (default (0, 0, 0.10) vacuum, (0, 0, 0.20) RG2).
    #[serde(default, deserialize_with = "exact::opt")]
    pub tcp_offset: Option<[f64; 3]>,
    /// TCP orientation in the flange frame as roll, pitch, yaw, in rad.
    #[serde(default, deserialize_with = "exact::opt")]
    pub tcp_rpy: Option<[f64; 3]>,
    /// TCP orientation in the flange frame as roll, pitch, yaw, in degrees.
    #[serde(default, deserialize_with = "exact::opt")]
    pub tcp_rpy_deg: Option<[f64; 3]>,
    /// Radius of the gripper's collision cylinder from the flange, in m (default 0.03 vacuum, 0.045 RG2).
    pub body_radius: Option<f64>,
    /// Length of the gripper's collision cylinder from the flange, in m (default 0.09 vacuum, 0.18 RG2).
    pub body_length: Option<f64>,
    /// Vacuum: the cup lip's compliance, in m: a seal forms when a face lies within this (default 0.01).
    pub cup_tolerance: Option<f64>,
    /// RG2 finger opening, in m (default 0.11).
    pub stroke: Option<f64>,
    /// RG2 grip force, in N (default 40).
    pub force: Option<f64>,
    /// Grasp or release time, in s (default 0.2 vacuum, 0.5 RG2).
    pub actuation_time: Option<f64>,
    /// Vacuum cup diameter, in m (default 0.04).
    pub cup_diameter: Option<f64>,
    /// Vacuum gauge pressure, in kPa, negative (default −60).
    pub vacuum_kpa: Option<f64>,
}

/// `[floor]`: the floor plane.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawFloor {
    /// Whether the floor plane is a collision body (default true).
    pub enabled: Option<bool>,
    /// Floor height in the world frame, in m (default 0).
    pub z: Option<f64>,
}

/// `[conveyor]`: the belt; its frame has the belt top at the producer end and x along travel.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawConveyor {
    /// Belt start, centre line (x, y) in the world frame, in m (default (0, −2.6)).
    #[serde(default, deserialize_with = "exact::opt")]
    pub start: Option<[f64; 2]>,
    /// Direction of travel about world z, in rad (default π/2).
    pub yaw: Option<f64>,
    /// Direction of travel about world z, in degrees.
    pub yaw_deg: Option<f64>,
    /// Belt length, in m (default 2.0).
    pub length: Option<f64>,
    /// Belt width, in m (default 0.3).
    pub width: Option<f64>,
    /// Belt top above the floor, in m (default 0.345).
    pub belt_height: Option<f64>,
    /// Belt speed, in m/s (default 0.25).
    pub speed: Option<f64>,
    /// Stop sensor (the pick point) along the belt from its start, in m (default 1.8).
    pub stop_at: Option<f64>,
    /// Side rails above the belt, in m (default 0.03).
    pub rail_height: Option<f64>,
}

/// `[producer]`: how cubes are dropped onto the belt.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawProducer {
    /// Time between drops, in s (0.5 … 3600; default 4.5).
    pub interval: Option<f64>,
    /// Colours produced, each needing a bin (default red, green, blue).
    pub colors: Option<Vec<String>>,
    /// Never more cubes of one colour in a row than this (default 2).
    pub max_same_in_row: Option<i64>,
    /// Where cubes are dropped, along the belt from its start, in m (default 0.15).
    pub drop_at: Option<f64>,
    /// Height above the belt cubes are dropped from, in m (default 0.05).
    pub drop_height: Option<f64>,
    /// ± spread of the landing position across the belt, in m (default 0.05).
    pub lateral_spread: Option<f64>,
    /// ± spread of the landing yaw, in rad (default π/4).
    pub yaw_spread: Option<f64>,
    /// ± spread of the landing yaw, in degrees.
    pub yaw_spread_deg: Option<f64>,
    /// Cube edge length, in m (0.005 … 1; default 0.06).
    pub cube_size: Option<f64>,
    /// Cube mass, in kg (default 0.1).
    pub cube_mass: Option<f64>,
}

/// `[camera]`: the pick camera; optical frame z forward, x image right, y image down.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCamera {
    /// Camera position in the world frame, in m (default: over the stop point at z = 1.2 m).
    #[serde(default, deserialize_with = "exact::opt")]
    pub position: Option<[f64; 3]>,
    /// The world point the optical axis passes through, in m (default: the stop point).
    #[serde(default, deserialize_with = "exact::opt")]
    pub look_at: Option<[f64; 3]>,
    /// World direction of the image x axis, unitless (default: the belt's travel direction).
    #[serde(default, deserialize_with = "exact::opt")]
    pub image_right: Option<[f64; 3]>,
    /// Image width, in px (8 … 8192; default 256).
    pub width: Option<i64>,
    /// Image height, in px (8 … 8192; default 128).
    pub height: Option<i64>,
    /// Horizontal field of view, in rad (default 40°).
    pub hfov: Option<f64>,
    /// Horizontal field of view, in degrees.
    pub hfov_deg: Option<f64>,
    /// `[camera.mount]`: a box holding the camera, an obstacle (default: none).
    pub mount: Option<RawBox>,
}

/// A box: centre and size.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawBox {
    /// Box centre in the world frame, in m (default: at the camera).
    #[serde(default, deserialize_with = "exact::opt")]
    pub position: Option<[f64; 3]>,
    /// Box size (x, y, z), in m (default: a 0.05 m cube).
    #[serde(default, deserialize_with = "exact::opt")]
    pub size: Option<[f64; 3]>,
}

/// One `[[bins]]` entry; its frame is the inner floor centre.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawBin {
    /// Unique bin id (required).
    pub id: Option<String>,
    /// The colour this bin collects (required).
    pub color: Option<String>,
    /// Inner floor centre in the world frame, in m (required).
    #[serde(default, deserialize_with = "exact::opt")]
    pub position: Option<[f64; 3]>,
    /// Bin yaw about world z, in rad (default 0).
    pub yaw: Option<f64>,
    /// Bin yaw about world z, in degrees.
    pub yaw_deg: Option<f64>,
    /// Inner size (x, y), in m (default (0.3, 0.3)).
    #[serde(default, deserialize_with = "exact::opt")]
    pub inner_size: Option<[f64; 2]>,
    /// Wall height above the inner floor, in m (default 0.25).
    pub wall_height: Option<f64>,
    /// Wall thickness, in m (default 0.01).
    pub wall_thickness: Option<f64>,
    /// TCP drop point above the inner floor, in m (default 0.65).
    pub drop_height: Option<f64>,
}

/// One `[[obstacles]]` entry.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawObstacle {
    /// Unique obstacle id (required).
    pub id: Option<String>,
    /// `box`, `cylinder` or `mesh` (required).
    pub shape: Option<String>,
    /// Centre (mesh: origin) in the world frame, in m (required).
    #[serde(default, deserialize_with = "exact::opt")]
    pub position: Option<[f64; 3]>,
    /// Orientation in the world frame as roll, pitch, yaw, in rad.
    #[serde(default, deserialize_with = "exact::opt")]
    pub rpy: Option<[f64; 3]>,
    /// Orientation in the world frame as roll, pitch, yaw, in degrees.
    #[serde(default, deserialize_with = "exact::opt")]
    pub rpy_deg: Option<[f64; 3]>,
    /// Box: size (x, y, z), in m.
    #[serde(default, deserialize_with = "exact::opt")]
    pub size: Option<[f64; 3]>,
    /// Cylinder: radius, in m.
    pub radius: Option<f64>,
    /// Cylinder: height along its local z, in m.
    pub height: Option<f64>,
    /// Mesh: an STL file, relative to the cell file.
    pub path: Option<String>,
    /// Mesh: scale from the file's units to m (default 1).
    pub scale: Option<f64>,
}

/// `[targets]`: home, the approach height, the tool-down orientation and IK seeds.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawTargets {
    /// Home joint position, in rad; must be inside the limits (default (−90, −90, 90, −90, −90, 0)°).
    #[serde(default, deserialize_with = "exact::opt")]
    pub home: Option<[f64; 6]>,
    /// Home joint position, in degrees.
    #[serde(default, deserialize_with = "exact::opt")]
    pub home_deg: Option<[f64; 6]>,
    /// Approach and retreat height above pick and drop, in m (default 0.1).
    pub approach_height: Option<f64>,
    /// Tool-down orientation as ZYX Euler angles, in rad (default (90, 180, 0)°).
    #[serde(default, deserialize_with = "exact::opt")]
    pub tool_down_zyx: Option<[f64; 3]>,
    /// Tool-down orientation as ZYX Euler angles, in degrees.
    #[serde(default, deserialize_with = "exact::opt")]
    pub tool_down_zyx_deg: Option<[f64; 3]>,
    /// IK seed joint positions by target (`pick` or a bin id), in rad.
    #[serde(default, deserialize_with = "exact::opt_map")]
    pub seeds: Option<BTreeMap<String, [f64; 6]>>,
    /// IK seed joint positions by target (`pick` or a bin id), in degrees.
    #[serde(default, deserialize_with = "exact::opt_map")]
    pub seeds_deg: Option<BTreeMap<String, [f64; 6]>>,
}

/// `[vision]`: the detection pipeline.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawVision {
    /// Grey level (0–255) above which pixels are masked out (default 230).
    pub bright_threshold: Option<i64>,
    /// Smallest blob kept, as a fraction of the expected top-face area (default 0.3).
    pub min_area_fraction: Option<f64>,
    /// `[vision.hsv.<colour>]`: HSV ranges by colour.
    pub hsv: Option<BTreeMap<String, RawHsv>>,
}

/// One colour's HSV ranges.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawHsv {
    /// Hue range (low, high) in OpenCV units (0–179); low > high wraps through 0.
    #[serde(default, deserialize_with = "exact::opt")]
    pub h: Option<[i64; 2]>,
    /// Saturation range (low, high), 0–255.
    #[serde(default, deserialize_with = "exact::opt")]
    pub s: Option<[i64; 2]>,
    /// Value range (low, high), 0–255.
    #[serde(default, deserialize_with = "exact::opt")]
    pub v: Option<[i64; 2]>,
}

/// `[thresholds]`: the margins `verify` requires.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawThresholds {
    /// Required margin inside the arm's reach, in m (default 0.02).
    pub reach_slack: Option<f64>,
    /// Required margin from every joint limit, in rad (default 5°).
    pub joint_slack: Option<f64>,
    /// Required margin from every joint limit, in degrees.
    pub joint_slack_deg: Option<f64>,
    /// Required clearance between the robot and the cell, in m (default 0.01).
    pub clearance: Option<f64>,
    /// Required clearance between the robot's own links, in m (default 0.005).
    pub self_clearance: Option<f64>,
    /// Smallest Yoshikawa manipulability |det J| of the TCP Jacobian allowed at a target (default 0.01).
    pub manipulability_min: Option<f64>,
    /// Smallest distance to a singularity allowed at a target: the least of |sin q5|, |sin q3| and the shoulder offset over |a2| + |a3|, unitless (default 0.05).
    pub singularity_min: Option<f64>,
    /// Largest link motion between collision checks along a path, in m (0.0001 … 1; default 0.01).
    pub path_check_step: Option<f64>,
    /// Required throughput, in cubes/min, of the static bound and the simulation (default 10).
    pub throughput_min: Option<f64>,
    /// Required fraction of cubes in the right bin in the simulation, 0–1 (default 1.0).
    pub accuracy_min: Option<f64>,
    /// `verify --tolerance`: smallest acceptable probability that every static check passes, 0–1 (default 0.99).
    pub pass_probability_min: Option<f64>,
    /// Grasp: the gripper's hold must exceed the part's weight plus inertial load times this, 1–100 (default 1.5).
    pub hold_safety_factor: Option<f64>,
}

/// `[sim]`: the physics simulation.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawSim {
    /// Physics time step, in s (0.0001 … 0.02; default 1/120).
    pub time_step: Option<f64>,
    /// Rapier substeps per step (default 2).
    pub solver_iterations: Option<i64>,
    /// Simulated time, in s (at most 86400; default 300).
    pub duration: Option<f64>,
    /// Joint position-motor stiffness per joint, in N·m/rad.
    #[serde(default, deserialize_with = "exact::opt")]
    pub kp: Option<[f64; 6]>,
    /// Joint position-motor damping per joint, in N·m·s/rad (0: P-only control).
    #[serde(default, deserialize_with = "exact::opt")]
    pub kd: Option<[f64; 6]>,
    /// Joint motor torque cap per joint, in N·m.
    #[serde(default, deserialize_with = "exact::opt")]
    pub max_torque: Option<[f64; 6]>,
    /// Failed detections or grasps retried before they are reported (default 2).
    pub retries: Option<i64>,
    /// Time the arm waits at a grasp or release pose before acting, in s (default 0.05).
    pub settle_time: Option<f64>,
    /// Belt friction coefficient, unitless (default 0.8).
    pub belt_friction: Option<f64>,
    /// RG2 finger-pad friction coefficient, unitless (default 1.0).
    pub finger_friction: Option<f64>,
    /// The watchdog fails a run when nothing progresses for this long, in s (default 30).
    pub stall_timeout: Option<f64>,
}

/// `[faults]`: injected sensor and controller faults for the simulation, all off by
/// default.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawFaults {
    /// Gaussian noise σ on every channel of the camera frame, in grey levels (default 0).
    pub pixel_noise: Option<f64>,
    /// Brightness scale of the camera frame, unitless (default 1).
    pub exposure: Option<f64>,
    /// Calibration error of the camera position perception uses, in its own frame, in m (default 0).
    #[serde(default, deserialize_with = "exact::opt")]
    pub camera_position_error: Option<[f64; 3]>,
    /// Calibration error of the camera orientation perception uses as roll, pitch, yaw, in rad (default 0).
    #[serde(default, deserialize_with = "exact::opt")]
    pub camera_rotation_error: Option<[f64; 3]>,
    /// Calibration error of the camera orientation perception uses as roll, pitch, yaw, in degrees.
    #[serde(default, deserialize_with = "exact::opt")]
    pub camera_rotation_error_deg: Option<[f64; 3]>,
    /// Delay from picture to target, in s (default 0).
    pub perception_latency: Option<f64>,
    /// Delay from command to servo, in s (default 0).
    pub controller_latency: Option<f64>,
    /// Added to every detected yaw before an RG2 grasp, in rad (default 0).
    pub rg2_yaw_error: Option<f64>,
    /// Added to every detected yaw before an RG2 grasp, in degrees.
    pub rg2_yaw_error_deg: Option<f64>,
}

/// `[tolerance]`: per-fixture σ for `verify --tolerance` (default: the command line's).
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawTolerance {
    /// σ of the robot base placement.
    pub robot: Option<RawSigma>,
    /// σ of the TCP offset per flange axis (`position` only; default half the position σ).
    pub tcp: Option<RawSigma>,
    /// σ of the conveyor placement.
    pub conveyor: Option<RawSigma>,
    /// σ of the camera placement.
    pub camera: Option<RawSigma>,
    /// σ of each bin's placement, by bin id.
    pub bins: Option<BTreeMap<String, RawSigma>>,
    /// σ of each obstacle's placement, by obstacle id.
    pub obstacles: Option<BTreeMap<String, RawSigma>>,
}

/// One fixture's placement σ.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawSigma {
    /// σ of the planar offset per axis, in m (0 … 1).
    pub position: Option<f64>,
    /// σ of the yaw, in rad (0 … π).
    pub angle: Option<f64>,
    /// σ of the yaw, in degrees (0 … 180).
    pub angle_deg: Option<f64>,
}

/// Fixed-length arrays that refuse any other length. Serde's own `[T; N]` reads the
/// first `N` elements and leaves the rest unread, and the TOML deserializer does not
/// complain, so `tcp_offset = [0, 0, 0.1, 0.5]` would silently lose its last value.
mod exact {
    use std::collections::BTreeMap;
    use std::fmt;
    use std::marker::PhantomData;

    use serde::de::{self, Deserialize, DeserializeSeed, Deserializer, MapAccess, SeqAccess};

    struct ArrayVisitor<T, const N: usize>(PhantomData<T>);

    impl<'de, T: Deserialize<'de>, const N: usize> de::Visitor<'de> for ArrayVisitor<T, N> {
        type Value = [T; N];

        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "an array of exactly {N} numbers")
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
            let mut items = Vec::with_capacity(N);
            while let Some(x) = seq.next_element::<T>()? {
                if items.len() == N {
                    // Count the rest without keeping them, for the message.
                    let mut n = N + 1;
                    while seq.next_element::<de::IgnoredAny>()?.is_some() {
                        n += 1;
                    }
                    return Err(de::Error::invalid_length(n, &self));
                }
                items.push(x);
            }
            let n = items.len();
            items
                .try_into()
                .map_err(|_| de::Error::invalid_length(n, &self))
        }
    }

    /// One exact array (the map values below).
    struct Exact<T, const N: usize>([T; N]);

    impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Exact<T, N> {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            d.deserialize_seq(ArrayVisitor::<T, N>(PhantomData))
                .map(Exact)
        }
    }

    /// `Option<[T; N]>` for a key that may be absent (use with `#[serde(default)]`).
    pub fn opt<'de, D, T, const N: usize>(d: D) -> Result<Option<[T; N]>, D::Error>
    where
        D: Deserializer<'de>,
        T: Deserialize<'de>,
    {
        d.deserialize_seq(ArrayVisitor::<T, N>(PhantomData))
            .map(Some)
    }

    struct MapVisitor<T, const N: usize>(PhantomData<T>);

    impl<'de, T: Deserialize<'de>, const N: usize> de::Visitor<'de> for MapVisitor<T, N> {
        type Value = BTreeMap<String, [T; N]>;

        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "a table of arrays of exactly {N} numbers")
        }

        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some(k) = map.next_key::<String>()? {
                let v = map.next_value_seed(ExactSeed::<T, N>(PhantomData))?;
                out.insert(k, v);
            }
            Ok(out)
        }
    }

    struct ExactSeed<T, const N: usize>(PhantomData<T>);

    impl<'de, T: Deserialize<'de>, const N: usize> DeserializeSeed<'de> for ExactSeed<T, N> {
        type Value = [T; N];

        fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<[T; N], D::Error> {
            Exact::<T, N>::deserialize(d).map(|e| e.0)
        }
    }

    /// `Option<BTreeMap<String, [T; N]>>`: a table whose values are exact arrays.
    pub fn opt_map<'de, D, T, const N: usize>(
        d: D,
    ) -> Result<Option<BTreeMap<String, [T; N]>>, D::Error>
    where
        D: Deserializer<'de>,
        T: Deserialize<'de>,
    {
        d.deserialize_map(MapVisitor::<T, N>(PhantomData)).map(Some)
    }
}

#[cfg(test)]
mod tests {
    /// Every fixed-length array key goes through `exact`: serde's own `[T; N]` would
    /// silently drop extra elements. (A new key added without it fails here.)
    #[test]
    fn every_array_key_refuses_other_lengths() {
        let src = include_str!("raw.rs");
        let lines: Vec<&str> = src.lines().collect();
        let mut keys = 0;
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim_start();
            let is_key = t.starts_with("pub ")
                && (t.contains(": Option<[") || t.contains(": Option<BTreeMap<String, ["));
            if is_key {
                keys += 1;
                assert!(
                    lines[i - 1].contains("deserialize_with = \"exact::"),
                    "line {}: `{t}` needs #[serde(default, deserialize_with = \"exact::opt\")]",
                    i + 1
                );
            }
        }
        assert!(keys >= 40, "{keys} array keys");
    }
}
