//! The robot as collision geometry: per link, convex pieces that contain the
//! manufacturer's published collision meshes (the real robot), each link under one
//! bounding capsule; the gripper and its cup or fingers; a custom capsule cover when the
//! cell gives `[robot.links]`.
//!
//! ## The real robot (the default)
//! [`super::ur_hulls`] holds, for the UR3, UR5, UR10 and UR10e, convex pieces derived by
//! `scripts/ur_hulls.py` from ROS-Industrial `universal_robot`'s collision meshes
//! (`ur_description/meshes/<model>/collision/*.stl`, BSD-3-Clause), in the standard-DH
//! frame the link turns with: base in frame 0, shoulder 1, upper arm and its elbow
//! housing 2, forearm 3, wrist 1 in 4, wrist 2 in 5, wrist 3 in the flange frame 6. Each
//! piece is an intersection of supporting planes of the exact hull of its part of the
//! mesh, so it contains the mesh: the script checks every mesh vertex, and
//! `tests/robot_geometry.rs` checks sampled mesh points (and that a cover 2 mm smaller
//! would not hold them). Links with one loose hull are split into up to three pieces (the
//! upper arm: shoulder-side housing, tube, elbow housing). The pieces stand on average
//! 1–2 mm outside the UR10's meshes (at most 15 mm, in the concave corners of a housing);
//! every certified clearance is a distance to them. The base's bottom millimetre is cut
//! ([`BASE_LIFT_M`]) so a pedestal flush with the mounting face is not touched.
//!
//! Each link's bounding capsule ([`bounding_capsule`], which contains its pieces) is the
//! broad phase: a query measures the pieces only when the capsule does not settle it, and
//! the lever-arm bounds of `motion::path` use the capsule's extent.
//!
//! ## The tool
//! The gripper body is a cylinder from the flange (`body_radius_m`, `body_length_m`).
//! Beyond it, the tip link is what the simulation builds (`sim::world`): the vacuum cup
//! as a prism around a cylinder of [`Gripper::cup_outer_radius_m`] (the lip included)
//! and [`Gripper::CUP_HEIGHT_M`], its face at the TCP, on a stem from the body; or the
//! RG2's two finger pads ([`Gripper::FINGER_LENGTH_M`] along the tool axis, ending at
//! the TCP) at the full opening. A carried part adds a prism around it.
//!
//! ## The capsule cover (`[robot.links]`)
//! Frame i is the frame after joint i: frame 1's origin is the shoulder point
//! `(0, 0, d1)`, its z-axis the joint-2 axis; frame 2's origin is the elbow point, frame
//! 3's the wrist-1 point (all three in the "DH plane"), frame 4 is `d4` further along
//! the joint-4 axis (on the joint-5 axis), frame 5 is `d5` along the joint-5 axis (on
//! the joint-6 axis), frame 6 is the flange, `d6` along the joint-6 axis. Because `a2`
//! and `a3` are negative, the previous joint lies at `x = −a` (positive x) of frames 2
//! and 3: the upper arm runs from `(−a2, 0, ·)` to `(0, 0, ·)` in frame 2.
//!
//! The real link tubes are not in the DH plane: UR's `ur_description` URDF for the UR10
//! puts the shoulder-lift joint at `y = 0.220941` m in the shoulder link, the elbow at
//! `y = −0.1719` m in the upper-arm link and wrist 2 at `y = +0.1149` m in the wrist-1
//! link. Measured along the joint-2 axis (DH z1, which is −y of the base at q = 0) the
//! upper-arm tube is at `shoulder_offset_m` = 0.220941, the forearm tube at
//! `elbow_offset_m` = 0.220941 − 0.1719 = 0.049041 and the wrist-2 axis at
//! 0.049041 + 0.1149 = 0.163941 = `d4`, which is why the DH table's d4 has that value.
//!
//! | link | frame | primitive, in that frame | radius |
//! |---|---|---|---|
//! | base column | 0 (base) | cylinder on z, z = 1 mm … d1 | `base_radius_m` |
//! | shoulder | 1 | capsule (0,0,0) → (0,0,shoulder_offset) | `shoulder_radius_m` |
//! | upper arm | 2 | capsule (−a2,0,shoulder_offset) → (0,0,shoulder_offset) | `upper_arm_radius_m` |
//! | elbow | 2 | capsule (0,0,elbow_offset) → (0,0,shoulder_offset) | `upper_arm_radius_m` |
//! | forearm | 3 | capsule (−a3,0,elbow_offset) → (0,0,elbow_offset) | `forearm_radius_m` |
//! | wrist 1 | 3 | capsule (0,0,elbow_offset) → (0,0,d4) | `wrist_radius_m` |
//! | wrist 2 | 4 | capsule (0,0,0) → (0,0,d5) | `wrist_radius_m` |
//! | wrist 3 | 5 | capsule (0,0,0) → (0,0,d6 − r): its cap ends at the flange face | `wrist_radius_m` |
//!
//! The gripper and tool tip are the same as with the real robot (see "The tool").
//! The radii are [`crate::model::LinkGeometry`]'s (UR technical drawings, rounded up;
//! UR10: base Ø190 mm, shoulder Ø150 mm, upper arm Ø120 mm, forearm Ø90 mm, wrists
//! Ø92 mm). The elbow housing, which is not in `LinkGeometry`, uses the upper-arm
//! radius. The base column starts 1 mm above the mounting plane so a pedestal whose top
//! is flush with the base is not touched; the floor is never checked against it.
//!
//! At q = 0 (UR10) this puts the wrist-2 housing 0.0344 m below the mounting plane: the
//! flange axis is 0.0116 m above it and the housing radius is 0.046 m. That is the real
//! robot's geometry (its zero pose is not reachable on a table), not an artefact.

mod capsules;
mod link;
mod pairs;
mod published;
mod tool;
mod urdf;

#[cfg(test)]
mod tests;

use crate::model::{LinkShapes, RobotModel, RobotSource, Tool};

use super::CollisionError;
use super::error::positive;

use capsules::capsule_links;
pub use link::{LinkId, LinkPiece, LinkPrimitive, RobotLink};
pub use pairs::{adjacent, allowed_pairs, link_body};
use published::published_links;
pub use tool::CarriedPart;
pub(crate) use tool::frame_from_z_cylinder;
use tool::{gripper_body, tool_tip};
pub use urdf::EMPTY_BODY_RADIUS_M;
use urdf::urdf_links;

/// Radius of the stem between the gripper body and the suction cup (m).
pub const TIP_RADIUS_M: f64 = 0.008;

/// Height above the mounting plane where the base column starts (m).
pub const BASE_LIFT_M: f64 = 0.001;

/// Number of robot collision links.
pub const N_LINKS: usize = 10;

/// Builds the robot's collision links for a model and tool (see the module docs for
/// every number).
pub fn robot_links(
    model: &RobotModel,
    tool: &Tool,
) -> Result<[RobotLink; N_LINKS], CollisionError> {
    let r_grip = positive("gripper", "body_radius_m", tool.gripper.body_radius_m)?;
    let l_grip = positive("gripper", "body_length_m", tool.gripper.body_length_m)?;
    let mut links = match &model.source {
        RobotSource::Urdf(arm) => urdf_links(model, arm, r_grip, l_grip)?,
        RobotSource::Preset(_) => {
            let links = capsule_links(model, tool)?;
            match model.link_shapes {
                LinkShapes::Capsules => links,
                LinkShapes::Published => published_links(model, links)?,
            }
        }
    };
    links[LinkId::Gripper.index()] = gripper_body(r_grip, l_grip)?;
    links[LinkId::Tip.index()] = tool_tip(tool, None)?;
    Ok(links)
}

/// The links of [`robot_links`] with a carried part: the tool tip gains the part as one
/// more piece, and the RG2's pads close on it.
pub fn robot_links_carrying(
    model: &RobotModel,
    tool: &Tool,
    part: &CarriedPart,
) -> Result<[RobotLink; N_LINKS], CollisionError> {
    let mut links = robot_links(model, tool)?;
    links[LinkId::Tip.index()] = tool_tip(tool, Some(part))?;
    Ok(links)
}
