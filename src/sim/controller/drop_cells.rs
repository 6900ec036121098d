//! Where in a bin each release goes: the cells of the release pattern
//! ([`crate::payload::drop_offset_m`]) whose corrected moves pass the certificate, per
//! bin, taken in turn where the bin's pile takes the part.

use std::collections::BTreeMap;
use std::sync::Arc;

use crate::math::{Iso3, Translation3, Vector3};
use crate::model::Cell;
use rayon::prelude::*;

use crate::motion::{CellIk, Config, CyclePlan, TargetId};
use crate::payload::{BinCells, Pile, drop_offset_m, drop_pattern_len};

/// Per bin, the cells of the release pattern ([`drop_offset_m`], one round, in its
/// visiting order) the controller may use: the drop pose has a solution on the drop
/// configuration's branch, near it (the controller's correction), that is
/// collision-free, and the moves the controller executes to and from it — the certified
/// blends and moves of the cycle retargeted to that configuration
/// ([`CyclePlan::retarget_blend`], [`CyclePlan::retarget`]) — pass the certificate with
/// the part on the tool ([`CyclePlan::executes_clear`]). A bin with no such cell keeps
/// its centre (the drop configuration itself). The simulation then runs only motion
/// `verify` certified or that passes the same check.
///
/// The RG2 run lost 14 picks per 300 s to IK failures at the far row of the grid before;
/// `short_pole.toml`'s held cube brushed its pole on the way to a corner cell.
pub(super) fn reachable_drop_cells(
    cell: &Cell,
    collision: &crate::collision::CollisionModel,
    ik: &CellIk,
    plan: &CyclePlan,
    drops: &[Config],
) -> BinCells {
    let s = cell.producer.cube_size_m;
    let (pa, pick) = (TargetId::PickApproach, TargetId::Pick);
    let q_of = |id: &TargetId| {
        plan.moves
            .iter()
            .find(|m| &m.from == id)
            .map(|m| m.trajectory.start())
    };
    let (q_pa, q_pick) = (q_of(&pa), q_of(&pick));
    // What the controller executes: the vacuum lifts into the transfer blend where the
    // plan has one (else the move from the pick approach) and returns by the move or,
    // with the next picture taken, the blend; the RG2 moves only.
    let vacuum = cell.tool.gripper.kind == crate::model::GripperKind::Vacuum;
    let usable = |bi: usize, k: usize, scratch: &mut crate::collision::Scratch| {
        let (bin, certified) = (&cell.bins[bi], &drops[bi]);
        let drop_id = TargetId::BinDrop(bin.id.clone());
        let offset = drop_offset_m(bin.inner_size_m, s, k);
        let base = cell.drop_pose_world(bin);
        let drop = Iso3::from_parts(
            Translation3::from(base.translation.vector + bin.world_from_bin.rotation * offset),
            base.rotation,
        );
        // On the certified branch, near the certified drop (the controller's
        // correction), and free of collision.
        let q = certified.branch.map_or(Some(certified.q), |b| {
            ik.nearest_on_branch(&drop, b, &certified.q)
        })?;
        if collision.in_collision(&q, scratch) {
            return None;
        }
        if q == certified.q {
            return Some(offset);
        }
        let lift_blend = vacuum.then(|| plan.blend(&pick, &drop_id)).flatten();
        let mut executed = Vec::new();
        for (from, to) in [(&pa, &drop_id), (&drop_id, &pa)] {
            if from == &pa && lift_blend.is_some() {
                continue;
            }
            if let (Some(mv), Some(qa)) = (plan.find(from, to), q_pa)
                && mv.certified()
            {
                let (a, b) = if from == &pa { (qa, q) } else { (q, qa) };
                executed.push((from, to, plan.retarget(mv, &a, &b)));
            }
        }
        for (from, to) in [(&pick, &drop_id), (&drop_id, &pick)] {
            let blend = vacuum.then(|| plan.blend(from, to)).flatten();
            if let (Some(bl), Some(qa), Some(qp)) = (blend, q_pa, q_pick) {
                let w = if from == &pick {
                    [qp, qa, q]
                } else {
                    [q, qa, qp]
                };
                executed.push((from, to, plan.retarget_blend(bl, &w)));
            }
        }
        executed
            .iter()
            .all(|(from, to, tr)| plan.executes_clear(ik, from, to, tr, scratch))
            .then_some(offset)
    };
    // Every bin's cells in one parallel pass, collected in order.
    let jobs: Vec<(usize, usize)> = cell
        .bins
        .iter()
        .enumerate()
        .take(drops.len())
        .flat_map(|(bi, bin)| (0..drop_pattern_len(bin.inner_size_m, s)).map(move |k| (bi, k)))
        .collect();
    let found: Vec<Option<Vector3<f64>>> = jobs
        .par_iter()
        .map_init(crate::collision::Scratch::default, |scratch, &(bi, k)| {
            usable(bi, k, scratch)
        })
        .collect();
    let mut out = BTreeMap::new();
    for (bi, bin) in cell.bins.iter().enumerate().take(drops.len()) {
        let mut cells: Vec<Vector3<f64>> = jobs
            .iter()
            .zip(&found)
            .filter(|((b, _), _)| *b == bi)
            .filter_map(|(_, c)| *c)
            .collect();
        if cells.is_empty() {
            cells.push(Vector3::zeros());
        }
        out.insert(bin.id.clone(), cells);
    }
    out
}

/// A bin the controller's releases filled: the release that found it full.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BinFilled {
    /// The bin's id.
    pub bin: String,
    /// Simulated time of the release (s).
    pub time_s: f64,
    /// Parts released into it before.
    pub parts: usize,
    /// Why this one did not fit, in words ([`crate::payload::BinFull::words`]).
    pub why: String,
}

/// Per bin, the release offsets (bin frame, m) of [`drop_offset_m`]'s pattern that are
/// reachable and collision-free, in its visiting order ([`reachable_drop_cells`]), and
/// the pile each bin's releases have built ([`crate::payload::Pile`], the picture
/// `verify`'s capacity comes from): the first release that does not fit is a
/// [`BinFilled`].
pub(super) struct DropCells {
    pub(super) cells: Arc<BinCells>,
    piles: BTreeMap<String, Pile>,
    /// Per bin: the cell after the last one released into.
    cursor: BTreeMap<String, usize>,
    pub(super) filled: Vec<BinFilled>,
}

impl DropCells {
    /// Each bin's empty pile, over `cells` ([`reachable_drop_cells`]).
    pub(super) fn new(cell: &Cell, cells: Arc<BinCells>) -> Self {
        let s = cell.producer.cube_size_m;
        let margin_m = cell.thresholds.clearance_m;
        let piles = cell
            .bins
            .iter()
            .map(|b| {
                let bottom_m = crate::payload::release_bottom_m(cell, b);
                (
                    b.id.clone(),
                    Pile::new(s, b.wall_height_m, bottom_m, margin_m),
                )
            })
            .collect();
        Self {
            cells,
            piles,
            cursor: BTreeMap::new(),
            filled: Vec::new(),
        }
    }

    /// The offset of the next release over bin `bin_id` (bin frame, m): the next cell
    /// in turn that its pile takes ([`crate::payload::next_cell`]), else (the bin is
    /// full) the next in turn.
    pub(super) fn next(&self, bin_id: &str) -> Vector3<f64> {
        let cells = &self.cells[bin_id];
        let at: Vec<[f64; 2]> = cells.iter().map(|o| [o.x, o.y]).collect();
        let cursor = self.cursor.get(bin_id).copied().unwrap_or(0);
        let i = crate::payload::next_cell(&self.piles[bin_id], &at, cursor)
            .unwrap_or(cursor % cells.len());
        cells[i]
    }

    /// A part released at `offset` over bin `bin_id` at `t_s`: onto its pile; the first
    /// that does not fit is the bin's [`BinFilled`].
    pub(super) fn landed(&mut self, bin_id: &str, offset: &Vector3<f64>, t_s: f64) {
        let (Some(pile), Some(cells)) = (self.piles.get_mut(bin_id), self.cells.get(bin_id)) else {
            return;
        };
        let at = [offset.x, offset.y];
        if let Some(full) = pile.blocks(at)
            && !self.filled.iter().any(|f| f.bin == bin_id)
        {
            self.filled.push(BinFilled {
                bin: bin_id.to_string(),
                time_s: t_s,
                parts: pile.len(),
                why: full.words(),
            });
        }
        pile.land(at);
        if let Some(i) = cells.iter().position(|c| c == offset) {
            self.cursor.insert(bin_id.to_string(), i + 1);
        }
    }
}
