//! The checks of one path: [`CollisionModel::report_along`] and the [`PathMemo`] it
//! keeps between them, so a pair is measured only when its clearance can matter.

use crate::math::Joints;

use super::super::hull::AxisMemo;
use super::super::narrow::{Need, aabb_gap_m};
use super::super::report::{CellPair, CollisionReport, LinkPair};
use super::super::robot_links::{LinkId, N_LINKS};
use super::{CollisionModel, Scratch, record};

/// Slack (m) taken off every bound a [`PathMemo`] derives, for the rounding of the
/// distance queries (parry's GJK and the analytic distances agree with the exact
/// distance to far better than a micrometre).
pub(super) const MEMO_SLACK_M: f64 = 1e-6;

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
