//! A URDF arm's links: its bodies' `<collision>` elements as convex pieces.

use crate::math::{Iso3, Point3, Vector3, vec_to_parry};
use crate::model::{RobotModel, UrdfArm};

use super::super::CollisionError;
use super::link::{LinkId, LinkPiece, RobotLink};
use super::pairs::{URDF_BODY, link_body};
use super::published::{clip_below, pieces_link};
use super::tool::{boxed, gripper_body, piece};
use super::{BASE_LIFT_M, N_LINKS};

/// Radius of the point that stands for a URDF body without collision geometry (m).
pub const EMPTY_BODY_RADIUS_M: f64 = 0.001;

/// A URDF arm's links: each body's convex pieces ([`crate::model::UrdfArm::pieces`],
/// in the body's frame of `link_frames`), under their bounding capsule. Body 2 is two
/// links, the upper arm and the elbow: the elbow takes its last piece when it has more
/// than one; otherwise (and for any body without geometry) the link is a
/// [`EMPTY_BODY_RADIUS_M`] sphere inside the body's first piece, or at its frame's
/// origin when the body has none.
pub(super) fn urdf_links(
    model: &RobotModel,
    arm: &UrdfArm,
    r_grip: f64,
    l_grip: f64,
) -> Result<[RobotLink; N_LINKS], CollisionError> {
    let mut per_body: [Vec<(LinkPiece, &str)>; 7] = Default::default();
    for p in &arm.pieces {
        let mut v: Vec<Vector3<f64>> = p.vertices_m.iter().map(|v| Vector3::from(*v)).collect();
        if p.body == 0 {
            v = clip_below_in_base(model, &v);
        }
        per_body[p.body.min(6)].push((hull_piece(&p.name, v)?, p.link.as_str()));
    }
    let elbow = if per_body[2].len() > 1 {
        per_body[2].pop()
    } else {
        None
    };
    let mut slots: [Option<Vec<(LinkPiece, &str)>>; 8] = Default::default();
    slots[LinkId::Elbow.index()] = elbow.map(|p| vec![p]);
    for (k, id) in LinkId::ALL[..8].iter().enumerate() {
        if *id == LinkId::Elbow {
            continue;
        }
        let b = URDF_BODY[k];
        slots[k] = Some(std::mem::take(&mut per_body[b])).filter(|v| !v.is_empty());
    }
    let gripper = gripper_body(r_grip, l_grip)?;
    let mut out: Vec<RobotLink> = Vec::with_capacity(N_LINKS);
    for (k, id) in LinkId::ALL.iter().enumerate() {
        let link = if k >= 8 {
            gripper.clone()
        } else {
            let (pieces, name) = match slots[k].take() {
                Some(p) => {
                    let name = p[0].1.to_string();
                    (p.into_iter().map(|(piece, _)| piece).collect(), name)
                }
                None => {
                    let centre = match out.iter().find(|l| link_body(l.id) == URDF_BODY[k]) {
                        Some(l) => l.pieces.first().map_or(Vector3::zeros(), |p| {
                            p.vertices_m.iter().sum::<Vector3<f64>>() / p.vertices_m.len() as f64
                        }),
                        None => Vector3::zeros(),
                    };
                    let r = EMPTY_BODY_RADIUS_M;
                    let point = piece(
                        &format!("{id} (no collision geometry)"),
                        boxed(
                            &Iso3::translation(centre.x, centre.y, centre.z),
                            Vector3::repeat(-r),
                            Vector3::repeat(r),
                        ),
                    )?;
                    (vec![point], arm.body_names[URDF_BODY[k]].clone())
                }
            };
            let mut l = pieces_link(*id, pieces);
            l.frame = URDF_BODY[k];
            l.name = Some(name);
            l
        };
        out.push(link);
    }
    out.try_into().map_err(|_| CollisionError::BadMesh {
        id: "robot".into(),
        reason: "link count".into(),
    })
}

/// [`super::published::clip_below`] at [`super::BASE_LIFT_M`] in the robot's base frame, for vertices given in
/// frame 0 of `link_frames` (DH frame 0, which the base frame may be turned from).
pub(super) fn clip_below_in_base(model: &RobotModel, v: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    match &model.base_from_dh0 {
        None => clip_below(v, BASE_LIFT_M),
        Some(b) => {
            let in_base: Vec<Vector3<f64>> =
                v.iter().map(|p| (b * Point3::from(*p)).coords).collect();
            let inv = b.inverse();
            clip_below(&in_base, BASE_LIFT_M)
                .iter()
                .map(|p| (inv * Point3::from(*p)).coords)
                .collect()
        }
    }
}

/// A convex piece of an arm link from any points whose hull it is: the hull's
/// vertices on the picometre grid, deduplicated and sorted, so that the same hull given
/// as a table or as a mesh is the same piece to the last bit.
pub(super) fn hull_piece(
    what: &str,
    points_m: Vec<Vector3<f64>>,
) -> Result<LinkPiece, CollisionError> {
    let g = crate::kinematics::LENGTH_GRID_PER_M;
    let pts: Vec<_> = points_m
        .iter()
        .map(|p| vec_to_parry(&p.map(|v| (v * g).round() / g + 0.0)))
        .collect();
    let hull = parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&pts).ok_or_else(|| {
        CollisionError::BadMesh {
            id: what.to_string(),
            reason: "its vertices span no volume".into(),
        }
    })?;
    let mut v: Vec<Vector3<f64>> = hull
        .points()
        .iter()
        .map(|p| Vector3::new(p.x, p.y, p.z))
        .collect();
    v.sort_by(|a, b| {
        a.x.total_cmp(&b.x)
            .then(a.y.total_cmp(&b.y))
            .then(a.z.total_cmp(&b.z))
    });
    v.dedup();
    piece(what, v)
}
