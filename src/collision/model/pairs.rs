//! Placing the links at a configuration, and the clearance of one pair: a link and a
//! body, two links, one piece and a body. Every query of the model is built from these.

use crate::math::{Joints, Matrix3, pose_to_parry_from_rt};

use super::super::cell_bodies::CellBody;
use super::super::hull::{AxisMemo, axis_bound_m, gjk_m};
use super::super::narrow::{
    Need, Solid, WorldLink, link_body_m, link_link_m, pieces_body_m, pieces_min_z_m, solids_m,
};
use super::super::robot_links::RobotLink;
use super::along::MEMO_SLACK_M;
use super::{CollisionModel, Scratch};

impl CollisionModel {
    /// Places every link in the world for `q`: DH frames (world), primitive ends,
    /// bounding boxes and, for cylinders, the parry pose.
    pub(super) fn place(&self, q: &Joints, s: &mut Scratch) {
        let wb = &self.robot.world_from_base;
        let mut rot = *wb.rotation.to_rotation_matrix().matrix();
        let mut pos = wb.translation.vector;
        if let Some(b) = &self.robot.base_from_dh0 {
            pos += rot * b.translation.vector;
            rot *= b.rotation.to_rotation_matrix().matrix();
        }
        s.rot[0] = rot;
        s.pos[0] = pos;
        for i in 0..6 {
            crate::kinematics::dh_step(&mut rot, &mut pos, &self.robot.dh[i], q[i]);
            if i == 5 {
                crate::kinematics::dh_finish(&self.robot, &mut rot, &mut pos);
            }
            s.rot[i + 1] = rot;
            s.pos[i + 1] = pos;
        }
        for (k, l) in self.local.iter().enumerate() {
            let r = &s.rot[l.frame];
            let p = &s.pos[l.frame];
            let w = &mut s.links[k];
            w.a = r * l.a + p;
            w.b = r * l.b + p;
            w.radius_m = l.radius_m;
            w.cylinder = l.cylinder;
            if l.cylinder {
                // parry cylinder: local y = frame z; local z = −frame y.
                let shape_rot =
                    Matrix3::from_columns(&[r.column(0).into(), r.column(2).into(), -r.column(1)]);
                w.pose = pose_to_parry_from_rt(&shape_rot, &(0.5 * (w.a + w.b)));
            }
            w.update_aabb();
        }
    }

    /// Clearance (m) between link `k`, placed in `s`, and `body` (floors included): to
    /// the link's pieces, after its bounding primitive (which contains them) has not
    /// settled the question.
    #[inline]
    pub(super) fn link_body(&self, k: usize, s: &Scratch, body: &CellBody, need: Need) -> f64 {
        let link = &self.links[k];
        let l = &s.links[k];
        if link.pieces.is_empty() {
            return link_body_m(l, &*link.shape, body, need.for_primitive());
        }
        let cutoff_m = need.cutoff_m();
        if cutoff_m > f64::NEG_INFINITY {
            let bound = link_body_m(l, &*link.shape, body, Need::Below { margin_m: cutoff_m });
            if bound > cutoff_m {
                return bound;
            }
        }
        let (rot, pos) = (&s.rot[link.frame], &s.pos[link.frame]);
        if let Some(z) = body.floor_z_m {
            return pieces_min_z_m(&link.pieces, rot, pos) - z;
        }
        let frame_pose = pose_to_parry_from_rt(rot, pos);
        pieces_body_m(&link.pieces, &frame_pose, rot, pos, body, need)
    }

    /// Lowest world z (m) of link `k`, placed in `s`.
    #[inline]
    pub(super) fn link_min_z_m(&self, k: usize, s: &Scratch) -> f64 {
        let link = &self.links[k];
        if link.pieces.is_empty() {
            s.links[k].min_z_m()
        } else {
            pieces_min_z_m(&link.pieces, &s.rot[link.frame], &s.pos[link.frame])
        }
    }

    /// Clearance (m) between links `i` and `j`, placed in `s`.
    #[inline]
    pub(super) fn link_link(&self, i: usize, j: usize, s: &Scratch, need: Need) -> f64 {
        let (a, b) = (&self.links[i], &self.links[j]);
        let (l1, l2) = (&s.links[i], &s.links[j]);
        if a.pieces.is_empty() && b.pieces.is_empty() {
            return link_link_m(l1, &*a.shape, l2, &*b.shape, need.for_primitive());
        }
        let cutoff_m = need.cutoff_m();
        if cutoff_m > f64::NEG_INFINITY {
            let bound = link_link_m(
                l1,
                &*a.shape,
                l2,
                &*b.shape,
                Need::Below { margin_m: cutoff_m },
            );
            if bound > cutoff_m {
                return bound;
            }
        }
        solids_m(&solid(a, l1, s), &solid(b, l2, s), need)
    }

    /// [`Self::link_link`] with `Need::ExactBelow { above_m }` for one check of a path,
    /// when both links are convex pieces: each pair of pieces is first bounded by the
    /// gap along its separating axis at the path's last measurement, and measured (GJK
    /// from that axis) only when the bound does not settle it. `None` when a link has
    /// no pieces or two pieces intersect (then measure with [`Self::link_link`], which
    /// gives the depth).
    pub(super) fn link_link_along(
        &self,
        i: usize,
        j: usize,
        s: &Scratch,
        above_m: f64,
        moved_m: f64,
        axes: &mut [AxisMemo],
    ) -> Option<f64> {
        let (a, b) = (&self.links[i], &self.links[j]);
        let usable =
            |l: &RobotLink| !l.pieces.is_empty() && l.pieces.iter().all(|p| !p.hull.is_empty());
        if !usable(a) || !usable(b) {
            return None;
        }
        let bound = link_link_m(
            &s.links[i],
            &*a.shape,
            &s.links[j],
            &*b.shape,
            Need::Below {
                margin_m: above_m.max(0.0),
            },
        );
        if above_m > 0.0 && bound > above_m {
            return Some(bound);
        }
        let pose_a = pose_to_parry_from_rt(&s.rot[a.frame], &s.pos[a.frame]);
        let pose_b = pose_to_parry_from_rt(&s.rot[b.frame], &s.pos[b.frame]);
        let a_from_b = pose_a.inv_mul(&pose_b);
        let mut best = f64::INFINITY;
        for (ka, pa) in a.pieces.iter().enumerate() {
            for (kb, pb) in b.pieces.iter().enumerate() {
                let memo = &mut axes[ka * self.piece_stride + kb];
                let cut_m = above_m.min(best).max(0.0);
                // The pieces' last bound less the motion since, then the gap along the
                // last axis, then GJK.
                let moved_lb = memo.key_m - moved_m - MEMO_SLACK_M;
                if moved_lb > cut_m {
                    best = best.min(moved_lb);
                    continue;
                }
                let lb = axis_bound_m(&pa.hull, &pb.hull, &a_from_b, memo);
                let c = if lb > cut_m {
                    lb
                } else {
                    gjk_m(&pa.hull, &pb.hull, &a_from_b, cut_m, true, memo)?
                };
                memo.key_m = memo.key_m.max(c + moved_m);
                best = best.min(c);
            }
        }
        Some(best)
    }

    /// Whether links `i` and `j` are within `margin_m`, when both are convex pieces: a
    /// pair of pieces clear of the margin along its remembered axis is clear; the rest
    /// are measured by GJK from parry's start direction.
    /// `None` when a link has no pieces.
    pub(super) fn link_link_within(
        &self,
        i: usize,
        j: usize,
        s: &Scratch,
        margin_m: f64,
        axes: &mut [AxisMemo],
    ) -> Option<bool> {
        let (a, b) = (&self.links[i], &self.links[j]);
        let usable =
            |l: &RobotLink| !l.pieces.is_empty() && l.pieces.iter().all(|p| !p.hull.is_empty());
        if !usable(a) || !usable(b) {
            return None;
        }
        let bound = link_link_m(
            &s.links[i],
            &*a.shape,
            &s.links[j],
            &*b.shape,
            Need::Below { margin_m },
        );
        if bound > margin_m {
            return Some(false);
        }
        let pose_a = pose_to_parry_from_rt(&s.rot[a.frame], &s.pos[a.frame]);
        let pose_b = pose_to_parry_from_rt(&s.rot[b.frame], &s.pos[b.frame]);
        let a_from_b = pose_a.inv_mul(&pose_b);
        for (ka, pa) in a.pieces.iter().enumerate() {
            for (kb, pb) in b.pieces.iter().enumerate() {
                let memo = &mut axes[ka * self.piece_stride + kb];
                if axis_bound_m(&pa.hull, &pb.hull, &a_from_b, memo) > margin_m {
                    continue;
                }
                match gjk_m(
                    &pa.hull,
                    &pb.hull,
                    &a_from_b,
                    margin_m.max(0.0),
                    false,
                    memo,
                ) {
                    Some(d) if d > margin_m => {}
                    _ => return Some(true),
                }
            }
        }
        Some(false)
    }

    /// Exact clearance (m) between piece `piece` of link `k`, placed in `s`, and `body`
    /// (the link's primitive when it has no pieces).
    pub(super) fn piece_body(&self, k: usize, piece: usize, s: &Scratch, body: &CellBody) -> f64 {
        let link = &self.links[k];
        let Some(p) = link.pieces.get(piece) else {
            return link_body_m(&s.links[k], &*link.shape, body, Need::Exact);
        };
        let one = std::slice::from_ref(p);
        let (rot, pos) = (&s.rot[link.frame], &s.pos[link.frame]);
        if let Some(z) = body.floor_z_m {
            return pieces_min_z_m(one, rot, pos) - z;
        }
        let frame_pose = pose_to_parry_from_rt(rot, pos);
        pieces_body_m(one, &frame_pose, rot, pos, body, Need::Exact)
    }
}

/// The solid shapes of link `link`, placed as `l` in `s`.
fn solid<'a>(link: &'a RobotLink, l: &WorldLink, s: &Scratch) -> Solid<'a> {
    let frame_pose = pose_to_parry_from_rt(&s.rot[link.frame], &s.pos[link.frame]);
    Solid {
        pieces: &link.pieces,
        frame_pose,
        primitive: &*link.shape,
        primitive_pose: if l.cylinder { l.pose } else { frame_pose },
    }
}
