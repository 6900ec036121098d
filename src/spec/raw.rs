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
    pub tolerance: RawTolerance,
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
    pub urdf: Option<String>,
    pub package_dirs: Option<Vec<String>>,
    pub base_link: Option<String>,
    pub tip_link: Option<String>,
    pub rated_payload: Option<f64>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub rated_torque: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub position: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub rpy: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub rpy_deg: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub lower: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub lower_deg: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub upper: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub upper_deg: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub max_speed: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub max_speed_deg_s: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub max_accel: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub max_accel_deg_s2: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub max_jerk: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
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
    #[serde(default, deserialize_with = "exact::opt")]
    pub tcp_offset: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub tcp_rpy: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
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
    #[serde(default, deserialize_with = "exact::opt")]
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
    #[serde(default, deserialize_with = "exact::opt")]
    pub position: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub look_at: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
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
    #[serde(default, deserialize_with = "exact::opt")]
    pub position: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub size: Option<[f64; 3]>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBin {
    pub id: Option<String>,
    pub color: Option<String>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub position: Option<[f64; 3]>,
    pub yaw: Option<f64>,
    pub yaw_deg: Option<f64>,
    #[serde(default, deserialize_with = "exact::opt")]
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
    #[serde(default, deserialize_with = "exact::opt")]
    pub position: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub rpy: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub rpy_deg: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub size: Option<[f64; 3]>,
    pub radius: Option<f64>,
    pub height: Option<f64>,
    pub path: Option<String>,
    pub scale: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTargets {
    #[serde(default, deserialize_with = "exact::opt")]
    pub home: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub home_deg: Option<[f64; 6]>,
    pub approach_height: Option<f64>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub tool_down_zyx: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub tool_down_zyx_deg: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt_map")]
    pub seeds: Option<BTreeMap<String, [f64; 6]>>,
    #[serde(default, deserialize_with = "exact::opt_map")]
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
    #[serde(default, deserialize_with = "exact::opt")]
    pub h: Option<[i64; 2]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub s: Option<[i64; 2]>,
    #[serde(default, deserialize_with = "exact::opt")]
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
    pub pass_probability_min: Option<f64>,
    pub hold_safety_factor: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSim {
    pub time_step: Option<f64>,
    pub solver_iterations: Option<i64>,
    pub duration: Option<f64>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub kp: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub kd: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "exact::opt")]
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
    #[serde(default, deserialize_with = "exact::opt")]
    pub camera_position_error: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub camera_rotation_error: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact::opt")]
    pub camera_rotation_error_deg: Option<[f64; 3]>,
    pub perception_latency: Option<f64>,
    pub controller_latency: Option<f64>,
    pub rg2_yaw_error: Option<f64>,
    pub rg2_yaw_error_deg: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTolerance {
    pub robot: Option<RawSigma>,
    pub tcp: Option<RawSigma>,
    pub conveyor: Option<RawSigma>,
    pub camera: Option<RawSigma>,
    pub bins: Option<BTreeMap<String, RawSigma>>,
    pub obstacles: Option<BTreeMap<String, RawSigma>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSigma {
    pub position: Option<f64>,
    pub angle: Option<f64>,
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
