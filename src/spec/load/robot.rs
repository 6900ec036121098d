//! `[robot]`: the arm's preset or DH table, base pose, joint limits, link housings.

use crate::math::iso_from_xyz_rpy;
use crate::model::*;
use crate::spec::raw::*;

use super::validator::{
    ANGLE_RAD, Bound, JOINT_ACCEL_RAD_S2, JOINT_JERK_RAD_S3, JOINT_SPEED_RAD_S, POSITION_M, R,
    Validator,
};

/// Joint speed limit for a URDF joint without `<limit velocity>` (rad/s): 180°/s.
pub const DEFAULT_URDF_SPEED_RAD_S: f64 = std::f64::consts::PI;

/// Mass the simulation gives each link of a URDF without inertials (kg).
pub const FALLBACK_LINK_MASS_KG: f64 = 5.0;

impl Validator<'_> {
    pub(super) fn jerk(&self, r: &RawRobot) -> R<Option<[f64; 6]>> {
        if r.max_jerk.is_none() && r.max_jerk_deg_s3.is_none() {
            return Ok(None);
        }
        let j = self.angles(
            "robot.",
            "max_jerk",
            "_deg_s3",
            r.max_jerk,
            r.max_jerk_deg_s3,
            [0.0; 6],
            JOINT_JERK_RAD_S3,
        )?;
        Ok(Some(j))
    }

    /// The arm of a `urdf = "…"` cell, read by the loader the cell was parsed with.
    fn urdf_model(&self, r: &RawRobot, rel: &str) -> R<RobotModel> {
        let Some(load) = self.urdf else {
            return self.err(
                "robot.urdf",
                "this entry point reads no URDF",
                "robot_desc::load_cell_file (what the celldesign commands use)",
            );
        };
        let mut package_dirs = Vec::new();
        for (i, d) in r.package_dirs.iter().flatten().enumerate() {
            if d.is_empty() {
                return self.err_at(
                    "robot.package_dirs",
                    Some(i),
                    "an empty path",
                    "a directory",
                );
            }
            package_dirs.push(self.dir.join(d));
        }
        let names = [
            ("robot.base_link", &r.base_link),
            ("robot.tip_link", &r.tip_link),
        ];
        for (key, v) in names {
            if v.as_deref().is_some_and(str::is_empty) {
                return self.err(key, "an empty link name", "a <link name> of the URDF");
            }
        }
        let req = UrdfRequest {
            file: self.dir.join(rel),
            package_dirs,
            base_link: r.base_link.clone(),
            tip_link: r.tip_link.clone(),
        };
        let u = match load(&req) {
            Ok(u) => u,
            Err(message) => return self.err("robot.urdf", message, ""),
        };
        let speed_rad_s = u.speed_rad_s.map(|v| v.unwrap_or(DEFAULT_URDF_SPEED_RAD_S));
        let rated_torque_nm = u.arm.effort_nm;
        let link_masses_kg = u
            .arm
            .inertias
            .map_or([FALLBACK_LINK_MASS_KG; 6], |b| b.map(|x| x.mass_kg));
        Ok(RobotModel {
            source: RobotSource::Urdf(std::sync::Arc::new(u.arm)),
            dh: u.dh,
            base_from_dh0: u.base_from_dh0,
            dh6_from_flange: u.dh6_from_flange,
            limits: JointLimits {
                lower_rad: u.lower_rad,
                upper_rad: u.upper_rad,
                speed_rad_s,
                accel_rad_s2: [DEFAULT_ACCEL_RAD_S2; 6],
            },
            world_from_base: crate::math::Iso3::identity(),
            links: RobotPreset::Ur10.link_geometry(),
            link_shapes: LinkShapes::Published,
            link_masses_kg,
            rated_torque_nm,
            rated_payload_kg: None,
        })
    }

    pub(super) fn robot(&self, r: RawRobot) -> R<RobotModel> {
        let mut m = self.robot_source(&r)?;
        if let Some(kg) = r.rated_payload {
            m.rated_payload_kg =
                Some(self.num("robot.rated_payload", kg, Bound::above(0.0, 10_000.0, "kg"))?);
        }
        if let Some(t) = r.rated_torque {
            m.rated_torque_nm =
                Some(self.num_n("robot.rated_torque", t, Bound::above(0.0, 1e6, "N·m"))?);
        }
        let pos = self.num_n("robot.position", r.position.unwrap_or([0.0; 3]), POSITION_M)?;
        let rpy = self.angles(
            "robot.", "rpy", "_deg", r.rpy, r.rpy_deg, [0.0; 3], ANGLE_RAD,
        )?;
        m.world_from_base = iso_from_xyz_rpy(pos, rpy);
        self.joint_limits(&r, &mut m)?;
        self.link_cover(&r.links, &mut m)?;
        Ok(m)
    }

    /// `[robot]`'s arm: the URDF's, or the preset's (with the URDF-only keys refused).
    fn robot_source(&self, r: &RawRobot) -> R<RobotModel> {
        Ok(match (&r.model, &r.urdf) {
            (Some(_), Some(_)) => {
                return self.err(
                    "robot.urdf",
                    "both `model` and `urdf` are given",
                    "one of them: a built-in preset or a URDF",
                );
            }
            (_, Some(rel)) if rel.is_empty() => {
                return self.err(
                    "robot.urdf",
                    "an empty path",
                    "a URDF file, relative to the cell file",
                );
            }
            (_, Some(rel)) => self.urdf_model(r, rel)?,
            (name, None) => {
                for (key, given) in [
                    ("robot.package_dirs", r.package_dirs.is_some()),
                    ("robot.base_link", r.base_link.is_some()),
                    ("robot.tip_link", r.tip_link.is_some()),
                ] {
                    if given {
                        return self.err(
                            key,
                            "given without `robot.urdf`",
                            "with `urdf = \"…\"` only",
                        );
                    }
                }
                let name = name.as_deref().unwrap_or("ur10");
                let Some(preset) = RobotPreset::from_name(name) else {
                    return self.err(
                        "robot.model",
                        format!("unknown robot model `{name}`"),
                        RobotPreset::ALL.map(RobotPreset::name).join(", "),
                    );
                };
                RobotModel::from_preset(preset)
            }
        })
    }

    /// `[robot]`'s joint limits (position, speed, acceleration) over the arm's own.
    fn joint_limits(&self, r: &RawRobot, m: &mut RobotModel) -> R<()> {
        let lower = self.angles(
            "robot.",
            "lower",
            "_deg",
            r.lower,
            r.lower_deg,
            m.limits.lower_rad,
            ANGLE_RAD,
        )?;
        let upper = self.angles(
            "robot.",
            "upper",
            "_deg",
            r.upper,
            r.upper_deg,
            m.limits.upper_rad,
            ANGLE_RAD,
        )?;
        for i in 0..6 {
            if lower[i] >= upper[i] {
                return self.err(
                    if r.upper_deg.is_some() {
                        "robot.upper_deg"
                    } else {
                        "robot.upper"
                    },
                    format!(
                        "joint {} has lower limit {:.4} rad ≥ upper limit {:.4} rad",
                        i + 1,
                        lower[i],
                        upper[i]
                    ),
                    "lower < upper for every joint",
                );
            }
        }
        m.limits.lower_rad = lower;
        m.limits.upper_rad = upper;
        let speed = self.angles(
            "robot.",
            "max_speed",
            "_deg_s",
            r.max_speed,
            r.max_speed_deg_s,
            m.limits.speed_rad_s,
            JOINT_SPEED_RAD_S,
        )?;
        m.limits.speed_rad_s = speed;
        let accel = self.angles(
            "robot.",
            "max_accel",
            "_deg_s2",
            r.max_accel,
            r.max_accel_deg_s2,
            m.limits.accel_rad_s2,
            JOINT_ACCEL_RAD_S2,
        )?;
        m.limits.accel_rad_s2 = accel;
        Ok(())
    }

    /// `[robot.links]`: a capsule cover instead of the preset's published geometry.
    fn link_cover(&self, links: &RawLinks, m: &mut RobotModel) -> R<()> {
        let is_urdf = m.urdf().is_some();
        let mut capsules = false;
        let l = &mut m.links;
        for (key, val, dst) in [
            (
                "robot.links.base_radius",
                links.base_radius,
                &mut l.base_radius_m,
            ),
            (
                "robot.links.shoulder_radius",
                links.shoulder_radius,
                &mut l.shoulder_radius_m,
            ),
            (
                "robot.links.upper_arm_radius",
                links.upper_arm_radius,
                &mut l.upper_arm_radius_m,
            ),
            (
                "robot.links.forearm_radius",
                links.forearm_radius,
                &mut l.forearm_radius_m,
            ),
            (
                "robot.links.wrist_radius",
                links.wrist_radius,
                &mut l.wrist_radius_m,
            ),
        ] {
            if let Some(v) = val {
                if is_urdf {
                    return self.err(
                        key,
                        "a capsule cover is for the built-in UR presets",
                        "no [robot.links] with `urdf`: the URDF's <collision> elements are the arm's geometry",
                    );
                }
                *dst = self.num(key, v, Bound::above(0.0, 1.0, "m"))?;
                capsules = true;
            }
        }
        if capsules {
            m.link_shapes = LinkShapes::Capsules;
        }
        Ok(())
    }
}
