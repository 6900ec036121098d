//! The queries: at one configuration, the boolean with early exit (optionally within a
//! margin), the full report with contacts and clearances, the smallest clearance among
//! chosen pairs or pieces; along a path, [`CollisionModel::report_along`] with the
//! [`PathMemo`] it keeps between checks. Below them, placing the links at a
//! configuration and one pair's clearance (a link and a body, two links, one piece and
//! a body). They share one file so the hot loops inline their helpers.

use crate::math::{Joints, Matrix3, pose_to_parry_from_rt};

use super::super::cell_bodies::CellBody;
use super::super::hull::{AxisMemo, axis_bound_m, gjk_m};
use super::super::narrow::{
    Need, Solid, WorldLink, aabb_gap_m, aabb_overlap, link_body_m, link_link_m, pieces_body_m,
    pieces_min_z_m, solids_m,
};
use super::super::report::{CellPair, CollisionReport, LinkPair};
use super::super::robot_links::{LinkId, N_LINKS, RobotLink};
use super::{CANDIDATE_SLACK_M, CollisionModel, Scratch, record};

impl CollisionModel {
    /// `true` when the robot at `q` (rad) touches any cell body or two non-adjacent
    /// links touch (clearance ≤ 0). Allocation-free, exits at the first hit.
    #[inline]
    pub fn in_collision(&self, q: &Joints, scratch: &mut Scratch) -> bool {
        self.in_collision_within(q, 0.0, scratch)
    }

    /// `true` when any checked pair is closer than `margin_m` (clearance ≤ margin).
    /// With `margin_m = 0` this is [`Self::in_collision`].
    pub fn in_collision_within(&self, q: &Joints, margin_m: f64, scratch: &mut Scratch) -> bool {
        if self
            .base_clearance
            .is_some_and(|b| b.clearance_m <= margin_m)
        {
            return true;
        }
        if margin_m > CANDIDATE_SLACK_M {
            return self.report_within(q, margin_m, scratch);
        }
        self.place(q, scratch);
        let links = &scratch.links;
        // Cheapest and most common first: the floor, then the arm folding into itself,
        // then the fixtures.
        for &z in &self.floors_z_m {
            let low = (1..N_LINKS).any(|k| {
                links[k].min_z_m() - z <= margin_m && self.link_min_z_m(k, scratch) - z <= margin_m
            });
            if low {
                return true;
            }
        }
        let slots = self.piece_stride * self.piece_stride;
        let mut axes = std::mem::take(&mut scratch.axes);
        if axes.len() != self.self_pairs.len() * slots {
            axes.clear();
            axes.resize(self.self_pairs.len() * slots, AxisMemo::default());
        }
        let mut hit = false;
        for (p, &(i, j)) in self.self_pairs.iter().enumerate() {
            let links = &scratch.links;
            let (l1, l2) = (&links[i as usize], &links[j as usize]);
            if !aabb_overlap(&l1.lo, &l1.hi, &l2.lo, &l2.hi, margin_m) {
                continue;
            }
            let (i, j) = (i as usize, j as usize);
            let within = self
                .link_link_within(
                    i,
                    j,
                    scratch,
                    margin_m,
                    &mut axes[p * slots..(p + 1) * slots],
                )
                .unwrap_or_else(|| {
                    self.link_link(i, j, scratch, Need::Below { margin_m }) <= margin_m
                });
            if within {
                hit = true;
                break;
            }
        }
        scratch.axes = axes;
        if hit {
            return true;
        }
        let links = &scratch.links;
        for (k, cands) in self.candidates.iter().enumerate() {
            let l = &links[k];
            for &b in cands {
                let bounds = &self.bounds[b as usize];
                if !aabb_overlap(&l.lo, &l.hi, &bounds.lo, &bounds.hi, margin_m) {
                    continue;
                }
                let body = &self.bodies[b as usize];
                if self.link_body(k, scratch, body, Need::Below { margin_m }) <= margin_m {
                    return true;
                }
            }
        }
        false
    }

    fn report_within(&self, q: &Joints, margin_m: f64, scratch: &mut Scratch) -> bool {
        let r = self.report(q, scratch);
        r.in_collision
            || r.min_clearance.is_some_and(|p| p.clearance_m <= margin_m)
            || r.min_self_clearance
                .is_some_and(|p| p.clearance_m <= margin_m)
    }

    /// The full result for `q` (rad): every pair in collision, the smallest robot–cell
    /// clearance and the smallest self-clearance, each with its pair.
    pub fn report(&self, q: &Joints, scratch: &mut Scratch) -> CollisionReport {
        self.place(q, scratch);
        let links = &scratch.links;
        let mut out = CollisionReport {
            cell_contacts: self.base_contacts.clone(),
            ..Default::default()
        };
        for &(i, j) in &self.self_pairs {
            let (l1, l2) = (&links[i as usize], &links[j as usize]);
            let gap_m = aabb_gap_m(&l1.lo, &l1.hi, &l2.lo, &l2.hi);
            if gap_m > 0.0
                && out
                    .min_self_clearance
                    .is_some_and(|p| p.clearance_m <= gap_m)
            {
                continue;
            }
            let above_m = out
                .min_self_clearance
                .map_or(f64::INFINITY, |p| p.clearance_m);
            let c = self.link_link(
                i as usize,
                j as usize,
                scratch,
                Need::ExactBelow { above_m },
            );
            let pair = LinkPair {
                a: LinkId::ALL[i as usize],
                b: LinkId::ALL[j as usize],
                clearance_m: c,
            };
            record(pair, &mut out.self_contacts, &mut out.min_self_clearance);
        }
        // Every body against every moving link: the reach-based candidate lists are only
        // valid for the boolean test, not for the minimum.
        for (k, l) in links.iter().enumerate().skip(1) {
            for (b, body) in self.bodies.iter().enumerate() {
                if body.floor_z_m.is_none() {
                    let bounds = &self.bounds[b];
                    let gap_m = aabb_gap_m(&l.lo, &l.hi, &bounds.lo, &bounds.hi);
                    if gap_m > 0.0 && out.min_clearance.is_some_and(|p| p.clearance_m <= gap_m) {
                        continue;
                    }
                }
                let above_m = out.min_clearance.map_or(f64::INFINITY, |p| p.clearance_m);
                let c = self.link_body(k, scratch, body, Need::ExactBelow { above_m });
                let pair = CellPair {
                    link: LinkId::ALL[k],
                    body: b,
                    clearance_m: c,
                };
                record(pair, &mut out.cell_contacts, &mut out.min_clearance);
            }
        }
        out.cell_contacts.sort_by_key(|c| (c.link, c.body));
        out.in_collision = !out.cell_contacts.is_empty() || !out.self_contacts.is_empty();
        out
    }

    /// The smallest robot–cell clearance at `q` (rad) among the pairs `keep(link, body)`
    /// accepts, the base column included; `None` when it accepts none. Reports use it
    /// to leave out the pairs whose distance no configuration changes, and to check
    /// those once.
    pub fn min_clearance_where(
        &self,
        q: &Joints,
        scratch: &mut Scratch,
        keep: impl Fn(LinkId, &CellBody) -> bool,
    ) -> Option<CellPair> {
        self.place(q, scratch);
        let mut best: Option<CellPair> = None;
        for (k, l) in scratch.links.iter().enumerate() {
            let link = LinkId::ALL[k];
            for (b, body) in self.bodies.iter().enumerate() {
                if !keep(link, body) {
                    continue;
                }
                if body.floor_z_m.is_none() {
                    let bounds = &self.bounds[b];
                    let gap_m = aabb_gap_m(&l.lo, &l.hi, &bounds.lo, &bounds.hi);
                    if gap_m > 0.0 && best.is_some_and(|p| p.clearance_m <= gap_m) {
                        continue;
                    }
                }
                let c = self.link_body(k, scratch, body, Need::Exact);
                if best.is_none_or(|p| c < p.clearance_m) {
                    best = Some(CellPair {
                        link,
                        body: b,
                        clearance_m: c,
                    });
                }
            }
        }
        best
    }

    /// [`Self::min_clearance_where`] piece by piece: the smallest robot–cell clearance
    /// at `q` (rad) among the (link, piece, body) triples `keep` accepts, with the
    /// piece's index in the link's [`super::super::RobotLink::pieces`] (a link that is its primitive
    /// has the one piece 0). Reports use it to leave out one piece of a link (a housing
    /// centred on a joint's axis) while the link's other pieces still count.
    pub fn closest_piece_where(
        &self,
        q: &Joints,
        scratch: &mut Scratch,
        keep: impl Fn(LinkId, usize, &CellBody) -> bool,
    ) -> Option<(CellPair, usize)> {
        self.place(q, scratch);
        let mut best: Option<(CellPair, usize)> = None;
        for (k, l) in scratch.links.iter().enumerate() {
            let link = LinkId::ALL[k];
            let n_pieces = self.links[k].pieces.len().max(1);
            for (b, body) in self.bodies.iter().enumerate() {
                for piece in 0..n_pieces {
                    if !keep(link, piece, body) {
                        continue;
                    }
                    if body.floor_z_m.is_none() {
                        let bounds = &self.bounds[b];
                        let gap_m = aabb_gap_m(&l.lo, &l.hi, &bounds.lo, &bounds.hi);
                        if gap_m > 0.0 && best.is_some_and(|(p, _)| p.clearance_m <= gap_m) {
                            continue;
                        }
                    }
                    let c = self.piece_body(k, piece, scratch, body);
                    if best.is_none_or(|(p, _)| c < p.clearance_m) {
                        let pair = CellPair {
                            link,
                            body: b,
                            clearance_m: c,
                        };
                        best = Some((pair, piece));
                    }
                }
            }
        }
        best
    }
}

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
    fn link_min_z_m(&self, k: usize, s: &Scratch) -> f64 {
        let link = &self.links[k];
        if link.pieces.is_empty() {
            s.links[k].min_z_m()
        } else {
            pieces_min_z_m(&link.pieces, &s.rot[link.frame], &s.pos[link.frame])
        }
    }

    /// Clearance (m) between links `i` and `j`, placed in `s`.
    #[inline]
    fn link_link(&self, i: usize, j: usize, s: &Scratch, need: Need) -> f64 {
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
    fn link_link_along(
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
    fn link_link_within(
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
    fn piece_body(&self, k: usize, piece: usize, s: &Scratch, body: &CellBody) -> f64 {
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

/// Slack (m) taken off every bound a [`PathMemo`] derives, for the rounding of the
/// distance queries (parry's GJK and the analytic distances agree with the exact
/// distance to far better than a micrometre).
const MEMO_SLACK_M: f64 = 1e-6;

/// What [`CollisionModel::report_along`] remembers between the checks of one path:
/// per checked pair (self pairs, then each moving link against each body), a lower
/// bound on its clearance, stored as `clearance + travel` at the check it was measured
/// (or bounded by its boxes), so that at travel `T` the pair's clearance is at least
/// `stored − T`. One memo per path; [`PathMemo::default`] knows nothing.
#[derive(Clone, Debug)]
pub struct PathMemo {
    keys: Vec<f64>,
    /// Per self pair, per pair of their pieces (`stride` × `stride` slots): the last
    /// separating axis and support vertices.
    axes: Vec<AxisMemo>,
    /// Per moving link, the smallest key of its pairs with the floors and with the
    /// other bodies (their keys follow different motions).
    rows: [[f64; 2]; N_LINKS],
    /// Pairs measured exactly, over the memo's life (for benchmarks and tests).
    measured: usize,
}

impl Default for PathMemo {
    fn default() -> Self {
        Self {
            keys: Vec::new(),
            axes: Vec::new(),
            rows: [[f64::NEG_INFINITY; 2]; N_LINKS],
            measured: 0,
        }
    }
}

impl PathMemo {
    /// Pairs whose exact distance was computed since the memo was made.
    pub fn measured(&self) -> usize {
        self.measured
    }
}

/// The smallest clearances a [`CollisionModel::report_along`] caller still cares about:
/// pairs certainly at or above them need not be measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlongNeed {
    /// Robot–cell pairs at or above this clearance (m) may be left out of the minimum.
    pub cell_below_m: f64,
    /// Link pairs at or above this clearance (m) may be left out of the minimum.
    pub self_below_m: f64,
}

/// Turn-weighted travel: `Σ rᵢ·travelᵢ` (m), the most a point with lever arms `r` (m)
/// moves for joint turns `joint_travel_rad`.
#[inline]
fn travel_m(r: &[f64; 6], joint_travel_rad: &Joints) -> f64 {
    (0..6).map(|i| r[i] * joint_travel_rad[i]).sum()
}

/// A positive lower bound `lb_m` at or above what is still wanted (`below_m`, or the
/// smallest clearance `min_m` of its kind measured so far): the pair cannot be a
/// contact, cannot be the minimum that matters.
#[inline]
fn skip(lb_m: f64, below_m: f64, min_m: Option<f64>) -> bool {
    lb_m > 0.0 && (lb_m >= below_m || min_m.is_some_and(|m| m <= lb_m))
}

/// One check's state while [`CollisionModel::report_along`] runs: the configuration,
/// whether the links are placed for it yet (only once a pair needs measuring), and the
/// report so far.
struct Check<'a> {
    q: &'a Joints,
    joint_travel_rad: &'a Joints,
    need: AlongNeed,
    placed: bool,
    out: CollisionReport,
}

impl CollisionModel {
    /// [`CollisionModel::report`] for one check of a path, measuring only the pairs that
    /// can matter. `joint_travel_rad` bounds, per joint, the total turn since the path's
    /// first check (`Σ |δqᵢ|` over the steps, never decreasing along one memo's path).
    /// A pair's clearance changes by at most its lever arms times that travel (the
    /// relative motion: for two links, only the joints between them), so a pair is
    /// skipped when a lower bound on its clearance (from `memo`: its last measurement
    /// minus the motion since, or its bounding boxes now) is positive and at or above
    /// `need` or the smallest clearance of its kind already measured at this check.
    ///
    /// What the result holds, against [`CollisionModel::report`] at `q`: the same
    /// contacts (every pair with clearance ≤ 0 is measured); `min_clearance` the same
    /// pair and value whenever the true minimum is below `need.cell_below_m` (otherwise
    /// some pair at or above it, or `None`), and likewise `min_self_clearance`.
    pub fn report_along(
        &self,
        q: &Joints,
        joint_travel_rad: &Joints,
        need: AlongNeed,
        memo: &mut PathMemo,
        scratch: &mut Scratch,
    ) -> CollisionReport {
        let ns = self.self_pairs.len();
        let nb = self.bodies.len();
        let total = ns + (N_LINKS - 1) * nb;
        let slots = self.piece_stride * self.piece_stride;
        if memo.keys.len() != total || memo.axes.len() != ns * slots {
            memo.keys.clear();
            memo.keys.resize(total, f64::NEG_INFINITY);
            memo.axes.clear();
            memo.axes.resize(ns * slots, AxisMemo::default());
            memo.rows = [[f64::NEG_INFINITY; 2]; N_LINKS];
        }
        let mut check = Check {
            q,
            joint_travel_rad,
            need,
            placed: false,
            out: CollisionReport {
                cell_contacts: self.base_contacts.clone(),
                ..Default::default()
            },
        };
        self.along_self_pairs(&mut check, memo, scratch);
        self.along_cell_pairs(&mut check, memo, scratch);
        let mut out = check.out;
        out.cell_contacts.sort_by_key(|c| (c.link, c.body));
        out.in_collision = !out.cell_contacts.is_empty() || !out.self_contacts.is_empty();
        out
    }

    /// Places the links for the check's configuration, once.
    #[inline]
    fn place_once(&self, check: &mut Check<'_>, scratch: &mut Scratch) {
        if !check.placed {
            self.place(check.q, scratch);
            check.placed = true;
        }
    }

    /// [`Self::report_along`]'s self pairs (the memo's first keys).
    fn along_self_pairs(&self, check: &mut Check<'_>, memo: &mut PathMemo, scratch: &mut Scratch) {
        let slots = self.piece_stride * self.piece_stride;
        let below_m = check.need.self_below_m;
        for (p, &(i, j)) in self.self_pairs.iter().enumerate() {
            let moved_m = travel_m(&self.pair_lever_m[p], check.joint_travel_rad);
            let key = &mut memo.keys[p];
            let min = check.out.min_self_clearance.map(|p| p.clearance_m);
            if skip(*key - moved_m - MEMO_SLACK_M, below_m, min) {
                continue;
            }
            self.place_once(check, scratch);
            let links = &scratch.links;
            let (l1, l2) = (&links[i as usize], &links[j as usize]);
            let gap_m = aabb_gap_m(&l1.lo, &l1.hi, &l2.lo, &l2.hi);
            if skip(gap_m, below_m, min) {
                *key = key.max(gap_m + moved_m);
                continue;
            }
            let above_m = min.unwrap_or(f64::INFINITY).min(below_m);
            let axes = &mut memo.axes[p * slots..(p + 1) * slots];
            let c = self
                .link_link_along(i as usize, j as usize, scratch, above_m, moved_m, axes)
                .unwrap_or_else(|| {
                    self.link_link(
                        i as usize,
                        j as usize,
                        scratch,
                        Need::ExactBelow { above_m },
                    )
                });
            memo.measured += 1;
            *key = c + moved_m;
            let pair = LinkPair {
                a: LinkId::ALL[i as usize],
                b: LinkId::ALL[j as usize],
                clearance_m: c,
            };
            let out = &mut check.out;
            record(pair, &mut out.self_contacts, &mut out.min_self_clearance);
        }
    }

    /// [`Self::report_along`]'s robot–cell pairs: one row of the memo per moving link,
    /// after the self pairs' keys.
    fn along_cell_pairs(&self, check: &mut Check<'_>, memo: &mut PathMemo, scratch: &mut Scratch) {
        let ns = self.self_pairs.len();
        let nb = self.bodies.len();
        let below_m = check.need.cell_below_m;
        for k in 1..N_LINKS {
            let moved_m = travel_m(&self.lever_m[k], check.joint_travel_rad);
            let floor_moved_m = travel_m(&self.floor_lever_m[k], check.joint_travel_rad);
            // The whole row first: every key is at least the row's smallest, and no pair
            // of the link moved more than `moved_m`.
            let min = check.out.min_clearance.map(|p| p.clearance_m);
            let [floor_key, other_key] = memo.rows[k];
            let row_lb = (floor_key - floor_moved_m).min(other_key - moved_m) - MEMO_SLACK_M;
            if skip(row_lb, below_m, min) {
                continue;
            }
            let row = ns + (k - 1) * nb..ns + k * nb;
            // The row's smallest keys (floors, other bodies) are gathered as the keys
            // are updated, in body order, for the next check's row test.
            let mut mins = [f64::INFINITY; 2];
            for (b, &is_floor) in self.is_floor.iter().enumerate() {
                if self.constant[k * nb + b] {
                    continue;
                }
                let moved_m = if is_floor { floor_moved_m } else { moved_m };
                let key = &mut memo.keys[row.start + b];
                'pair: {
                    let min = check.out.min_clearance.map(|p| p.clearance_m);
                    if skip(*key - moved_m - MEMO_SLACK_M, below_m, min) {
                        break 'pair;
                    }
                    self.place_once(check, scratch);
                    let l = &scratch.links[k];
                    if !is_floor {
                        let bounds = &self.bounds[b];
                        let gap_m = aabb_gap_m(&l.lo, &l.hi, &bounds.lo, &bounds.hi);
                        if skip(gap_m, below_m, min) {
                            *key = key.max(gap_m + moved_m);
                            break 'pair;
                        }
                    }
                    let above_m = min.unwrap_or(f64::INFINITY).min(below_m);
                    let c =
                        self.link_body(k, scratch, &self.bodies[b], Need::ExactBelow { above_m });
                    memo.measured += 1;
                    *key = c + moved_m;
                    let pair = CellPair {
                        link: LinkId::ALL[k],
                        body: b,
                        clearance_m: c,
                    };
                    let out = &mut check.out;
                    record(pair, &mut out.cell_contacts, &mut out.min_clearance);
                }
                let m = &mut mins[usize::from(!is_floor)];
                *m = m.min(*key);
            }
            memo.rows[k] = mins;
        }
    }
}
