//! Serde structs that mirror the cell TOML exactly (the "LowArgs" of ripgrep's
//! layering). Nothing here is validated; [`super::load`] turns it into a
//! [`crate::model::Cell`].
//!
//! Angles: a key without suffix is in radians; the same key with `_deg` is in degrees
//! (give one or the other). Speeds `_deg_s`, accelerations `_deg_s2`. Everything else
//! is SI: metres, seconds, kilograms, m/s, newtons.

use std::collections::BTreeMap;

use serde::Deserialize;

/// The whole file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCell {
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
    #[serde(default)]
    pub bins: Vec<RawBin>,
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
    pub faults: RawFaults,
    #[serde(default)]
    pub motion: RawMotion,
}

/// `[motion]`: how the arm's moves are chosen and timed.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMotion {
    pub profile: Option<String>,
    pub plan_budget_ms: Option<i64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRobot {
    pub model: Option<String>,
    pub position: Option<[f64; 3]>,
    pub rpy: Option<[f64; 3]>,
    pub rpy_deg: Option<[f64; 3]>,
    pub lower: Option<[f64; 6]>,
    pub lower_deg: Option<[f64; 6]>,
    pub upper: Option<[f64; 6]>,
    pub upper_deg: Option<[f64; 6]>,
    pub max_speed: Option<[f64; 6]>,
    pub max_speed_deg_s: Option<[f64; 6]>,
    pub max_accel: Option<[f64; 6]>,
    pub max_accel_deg_s2: Option<[f64; 6]>,
    pub max_jerk: Option<[f64; 6]>,
    pub max_jerk_deg_s3: Option<[f64; 6]>,
    #[serde(default)]
    pub links: RawLinks,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLinks {
    pub base_radius: Option<f64>,
    pub shoulder_radius: Option<f64>,
    pub upper_arm_radius: Option<f64>,
    pub forearm_radius: Option<f64>,
    pub wrist_radius: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTool {
    pub gripper: Option<String>,
    pub tcp_offset: Option<[f64; 3]>,
    pub tcp_rpy: Option<[f64; 3]>,
    pub tcp_rpy_deg: Option<[f64; 3]>,
    pub body_radius: Option<f64>,
    pub body_length: Option<f64>,
    pub cup_tolerance: Option<f64>,
    pub stroke: Option<f64>,
    pub force: Option<f64>,
    pub actuation_time: Option<f64>,
    pub cup_diameter: Option<f64>,
    pub vacuum_kpa: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFloor {
    pub enabled: Option<bool>,
    pub z: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawConveyor {
    pub start: Option<[f64; 2]>,
    pub yaw: Option<f64>,
    pub yaw_deg: Option<f64>,
    pub length: Option<f64>,
    pub width: Option<f64>,
    pub belt_height: Option<f64>,
    pub speed: Option<f64>,
    pub stop_at: Option<f64>,
    pub rail_height: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawProducer {
    pub interval: Option<f64>,
    pub colors: Option<Vec<String>>,
    pub max_same_in_row: Option<i64>,
    pub drop_at: Option<f64>,
    pub drop_height: Option<f64>,
    pub lateral_spread: Option<f64>,
    pub yaw_spread: Option<f64>,
    pub yaw_spread_deg: Option<f64>,
    pub cube_size: Option<f64>,
    pub cube_mass: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCamera {
    pub position: Option<[f64; 3]>,
    pub look_at: Option<[f64; 3]>,
    pub image_right: Option<[f64; 3]>,
    pub width: Option<i64>,
    pub height: Option<i64>,
    pub hfov: Option<f64>,
    pub hfov_deg: Option<f64>,
    pub mount: Option<RawBox>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBox {
    pub position: Option<[f64; 3]>,
    pub size: Option<[f64; 3]>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBin {
    pub id: Option<String>,
    pub color: Option<String>,
    pub position: Option<[f64; 3]>,
    pub yaw: Option<f64>,
    pub yaw_deg: Option<f64>,
    pub inner_size: Option<[f64; 2]>,
    pub wall_height: Option<f64>,
    pub wall_thickness: Option<f64>,
    pub drop_height: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawObstacle {
    pub id: Option<String>,
    pub shape: Option<String>,
    pub position: Option<[f64; 3]>,
    pub rpy: Option<[f64; 3]>,
    pub rpy_deg: Option<[f64; 3]>,
    pub size: Option<[f64; 3]>,
    pub radius: Option<f64>,
    pub height: Option<f64>,
    pub path: Option<String>,
    pub scale: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTargets {
    pub home: Option<[f64; 6]>,
    pub home_deg: Option<[f64; 6]>,
    pub approach_height: Option<f64>,
    pub tool_down_zyx: Option<[f64; 3]>,
    pub tool_down_zyx_deg: Option<[f64; 3]>,
    pub seeds: Option<BTreeMap<String, [f64; 6]>>,
    pub seeds_deg: Option<BTreeMap<String, [f64; 6]>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawVision {
    pub bright_threshold: Option<i64>,
    pub min_area_fraction: Option<f64>,
    pub hsv: Option<BTreeMap<String, RawHsv>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawHsv {
    pub h: Option<[i64; 2]>,
    pub s: Option<[i64; 2]>,
    pub v: Option<[i64; 2]>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawThresholds {
    pub reach_slack: Option<f64>,
    pub joint_slack: Option<f64>,
    pub joint_slack_deg: Option<f64>,
    pub clearance: Option<f64>,
    pub self_clearance: Option<f64>,
    pub manipulability_min: Option<f64>,
    pub singularity_min: Option<f64>,
    pub path_check_step: Option<f64>,
    pub throughput_min: Option<f64>,
    pub accuracy_min: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSim {
    pub time_step: Option<f64>,
    pub solver_iterations: Option<i64>,
    pub duration: Option<f64>,
    pub kp: Option<[f64; 6]>,
    pub kd: Option<[f64; 6]>,
    pub max_torque: Option<[f64; 6]>,
    pub retries: Option<i64>,
    pub settle_time: Option<f64>,
    pub belt_friction: Option<f64>,
    pub finger_friction: Option<f64>,
    pub stall_timeout: Option<f64>,
}

/// `[faults]`: injected sensor and controller faults for the simulation, all off by
/// default.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFaults {
    pub pixel_noise: Option<f64>,
    pub exposure: Option<f64>,
    pub camera_position_error: Option<[f64; 3]>,
    pub camera_rotation_error: Option<[f64; 3]>,
    pub camera_rotation_error_deg: Option<[f64; 3]>,
    pub perception_latency: Option<f64>,
    pub controller_latency: Option<f64>,
    pub rg2_yaw_error: Option<f64>,
    pub rg2_yaw_error_deg: Option<f64>,
}
