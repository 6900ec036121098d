//! The capsule cover of a UR-layout arm (`[robot.links]`, module docs "The capsule
//! cover").

use parry3d_f64::shape::SharedShape;

use crate::math::{Iso3, Point3, point_to_parry};
use crate::model::{RobotModel, Tool};

use super::super::CollisionError;
use super::super::error::positive;
use super::link::{LinkId, LinkPrimitive, RobotLink};
use super::tool::frame_from_z_cylinder;
use super::{BASE_LIFT_M, N_LINKS, TIP_RADIUS_M};

/// The capsule cover of a UR-layout arm, with the gripper and tip capsules.
pub(super) fn capsule_links(
    model: &RobotModel,
    tool: &Tool,
) -> Result<[RobotLink; N_LINKS], CollisionError> {
    let g = &model.links;
    let [d1, a2, a3, d4, d5, d6] = model.lengths_m();
    let r_base = positive("base column", "radius", g.base_radius_m)?;
    let r_sh = positive("shoulder", "radius", g.shoulder_radius_m)?;
    let r_ua = positive("upper arm", "radius", g.upper_arm_radius_m)?;
    let r_fa = positive("forearm", "radius", g.forearm_radius_m)?;
    let r_w = positive("wrist", "radius", g.wrist_radius_m)?;
    let off_s = g.shoulder_offset_m;
    let off_e = g.elbow_offset_m;
    positive("base column", "d1 − 1 mm", d1 - BASE_LIFT_M)?;
    let r_grip = positive("gripper", "body_radius_m", tool.gripper.body_radius_m)?;
    let l_grip = positive("gripper", "body_length_m", tool.gripper.body_length_m)?;
    let tcp = tool.flange_from_tcp.translation.vector;
    if !tcp.iter().all(|v| v.is_finite()) {
        return Err(CollisionError::BadPose {
            body: "tool (flange_from_tcp)".into(),
        });
    }

    let p = Point3::new;
    let cap = |id: LinkId, a: Point3<f64>, b: Point3<f64>, radius_m| RobotLink {
        id,
        name: None,
        frame: id.frame(),
        pieces: Vec::new(),
        primitive: LinkPrimitive::Capsule {
            a_frame: a,
            b_frame: b,
            radius_m,
        },
        shape: SharedShape::capsule(point_to_parry(&a), point_to_parry(&b), radius_m),
        frame_from_shape: Iso3::identity(),
    };
    let cyl = |id: LinkId, z0_m: f64, z1_m: f64, radius_m| RobotLink {
        id,
        name: None,
        frame: id.frame(),
        pieces: Vec::new(),
        primitive: LinkPrimitive::Cylinder {
            z0_m,
            z1_m,
            radius_m,
        },
        shape: SharedShape::cylinder(0.5 * (z1_m - z0_m), radius_m),
        frame_from_shape: frame_from_z_cylinder(z0_m, z1_m),
    };
    // The wrist-3 capsule ends where its cap meets the flange face.
    let w3_end = (d6 - r_w).max(0.0);
    let tip_start = l_grip.min(tcp.z.max(0.0));
    let links = [
        cyl(LinkId::Base, BASE_LIFT_M, d1, r_base),
        cap(LinkId::Shoulder, p(0.0, 0.0, 0.0), p(0.0, 0.0, off_s), r_sh),
        cap(
            LinkId::UpperArm,
            p(-a2, 0.0, off_s),
            p(0.0, 0.0, off_s),
            r_ua,
        ),
        cap(LinkId::Elbow, p(0.0, 0.0, off_e), p(0.0, 0.0, off_s), r_ua),
        cap(
            LinkId::Forearm,
            p(-a3, 0.0, off_e),
            p(0.0, 0.0, off_e),
            r_fa,
        ),
        cap(LinkId::Wrist1, p(0.0, 0.0, off_e), p(0.0, 0.0, d4), r_w),
        cap(LinkId::Wrist2, p(0.0, 0.0, 0.0), p(0.0, 0.0, d5), r_w),
        cap(LinkId::Wrist3, p(0.0, 0.0, 0.0), p(0.0, 0.0, w3_end), r_w),
        cyl(LinkId::Gripper, 0.0, l_grip, r_grip),
        cap(
            LinkId::Tip,
            p(0.0, 0.0, tip_start),
            Point3::from(tcp),
            TIP_RADIUS_M,
        ),
    ];
    Ok(links)
}
