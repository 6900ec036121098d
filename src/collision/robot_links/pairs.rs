//! Which link pairs are never checked against each other: the presets' table, and for
//! a URDF arm links on one body or meeting at a joint.

use crate::math::Iso3;
use crate::model::{RobotModel, RobotSource};

use super::N_LINKS;
use super::link::{LinkId, RobotLink};

/// The allowed-pair matrix: pairs never reported as colliding, because they share a
/// joint (their primitives overlap at the joint by construction) or sit on the same
/// rigid body.
///
/// | pair | why |
/// |---|---|
/// | base column – shoulder | joint 1 |
/// | shoulder – upper arm | joint 2 |
/// | upper arm – elbow | same link |
/// | elbow – forearm | joint 3 |
/// | forearm – wrist 1 | joint 4 housing sits on the forearm end |
/// | wrist 1 – wrist 2 | joint 5 |
/// | wrist 2 – wrist 3 | joint 6 |
/// | wrist 3 – gripper, wrist 3 – tip, gripper – tip | rigid on the flange axis |
///
/// Everything else is checked, including pairs that cannot touch for UR proportions
/// (upper arm – forearm are 0.1719 m apart along the joint axis; forearm – wrist 2 at
/// least d4 − elbow offset; wrist 1 – wrist 3 at least d5): they cost an AABB test.
/// Robot-to-cell, only the base column – floor pair is allowed (plus bodies the base
/// stands on, see [`super::super::CollisionModel`]).
pub fn adjacent(a: LinkId, b: LinkId) -> bool {
    use LinkId::*;
    let (a, b) = if a <= b { (a, b) } else { (b, a) };
    matches!(
        (a, b),
        (Base, Shoulder)
            | (Shoulder, UpperArm)
            | (UpperArm, Elbow)
            | (Elbow, Forearm)
            | (Forearm, Wrist1)
            | (Wrist1, Wrist2)
            | (Wrist2, Wrist3)
            | (Wrist3, Gripper)
            | (Wrist3, Tip)
            | (Gripper, Tip)
    ) || a == b
}

/// Which body of a URDF arm each arm link is (module docs, "A URDF arm").
pub(super) const URDF_BODY: [usize; 8] = [0, 1, 2, 2, 3, 4, 5, 6];

/// The body a link moves with: 0 the base, `i` the body after joint `i`, the tool on
/// the flange's body 6.
pub fn link_body(id: LinkId) -> usize {
    match id {
        LinkId::Gripper | LinkId::Tip => 6,
        _ => URDF_BODY[id.index()],
    }
}

/// The pairs of links never checked against each other, `[a][b]`: [`adjacent`] for the
/// presets. For a URDF arm: links on the same body, and links on bodies one joint
/// apart that are within [`JOINT_GAP_M`] of each other at `q = 0` (they meet at their
/// joint, as the presets' table pairs do); links one joint apart with a wider gap (the
/// UR's upper arm and forearm, 31 mm) are checked.
pub fn allowed_pairs(
    model: &RobotModel,
    links: &[RobotLink; N_LINKS],
) -> [[bool; N_LINKS]; N_LINKS] {
    let mut out = [[false; N_LINKS]; N_LINKS];
    let frames = crate::kinematics::link_frames(model, &[0.0; 6]);
    for (i, a) in LinkId::ALL.iter().enumerate() {
        for (j, b) in LinkId::ALL.iter().enumerate() {
            out[i][j] = match model.source {
                RobotSource::Preset(_) => adjacent(*a, *b),
                RobotSource::Urdf(_) => match link_body(*a).abs_diff(link_body(*b)) {
                    0 => true,
                    1 => links_touch(&links[i], &links[j], &frames),
                    _ => false,
                },
            };
        }
    }
    out
}

/// Links one joint apart closer than this at `q = 0` are taken to meet at the joint (m).
pub const JOINT_GAP_M: f64 = 0.01;

/// Whether two links are within [`JOINT_GAP_M`] at the link frames `frames`.
pub(super) fn links_touch(a: &RobotLink, b: &RobotLink, frames: &[Iso3; 7]) -> bool {
    let a_shapes = a.solid_shapes();
    let b_shapes = b.solid_shapes();
    a_shapes.iter().any(|(sa, fa)| {
        b_shapes.iter().any(|(sb, fb)| {
            let pa = crate::math::to_parry(&(frames[a.frame] * fa));
            let pb = crate::math::to_parry(&(frames[b.frame] * fb));
            parry3d_f64::query::distance(&pa, &***sa, &pb, &***sb)
                .is_ok_and(|d| d.distance <= JOINT_GAP_M)
        })
    })
}
