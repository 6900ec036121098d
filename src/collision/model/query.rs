//! The queries at one configuration: the boolean with early exit (optionally within a
//! margin), the full report with contacts and clearances, and the smallest clearance
//! among chosen pairs or pieces.

use crate::math::Joints;

use super::super::cell_bodies::CellBody;
use super::super::hull::AxisMemo;
use super::super::narrow::{Need, aabb_gap_m, aabb_overlap};
use super::super::report::{CellPair, CollisionReport, LinkPair};
use super::super::robot_links::{LinkId, N_LINKS};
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
