//! The suggested fix: the smallest floor-plane translation of the failing fixture that
//! makes every geometric check pass (layout, reach, margins, branch, motions; not the
//! seeds, the cycle time or the simulation).
//!
//! Search: rings of candidate offsets at radius `k·RING_STEP_M`, k = 1, 2, …, up to
//! [`MAX_OFFSET_M`], each ring with [`DIRECTIONS`] directions plus the direction toward
//! the robot base; every candidate re-runs the checks on the moved cell
//! ([`super::evaluate`] with `stop_early`). At the first ring with a passing candidate,
//! the distance is refined in [`REFINE_STEP_M`] steps back toward the previous ring along
//! that candidate's direction.

use rayon::prelude::*;

use crate::model::Cell;

use super::fixture::describe_offset;
use super::{Fixture, Outcome, evaluate};

/// Radial step between rings (m).
pub const RING_STEP_M: f64 = 0.05;
/// Resolution of the final distance (m).
pub const REFINE_STEP_M: f64 = 0.01;
/// Largest translation tried (m).
pub const MAX_OFFSET_M: f64 = 1.5;
/// Directions per ring.
pub const DIRECTIONS: usize = 16;

/// Planning budget (ms) of a candidate's moves: a candidate re-runs every check, and a
/// move no path serves would spend the cell's whole budget on each of hundreds of
/// candidates. With less budget the search can only miss fixes, never suggest one the
/// cell's own budget would refuse (a path found within less is found within more: the
/// planner's search is the same, cut earlier).
pub const FIX_PLAN_BUDGET_MS: u64 = 10;

fn passes(cell: &Cell, fixture: Fixture, dx: f64, dy: f64) -> bool {
    let mut moved = fixture.moved(cell, dx, dy);
    moved.motion.plan_budget_ms = moved.motion.plan_budget_ms.min(FIX_PLAN_BUDGET_MS);
    evaluate(&moved, true).is_ok_and(|ev| ev.findings.iter().all(|f| f.outcome != Outcome::Fail))
}

/// The suggested fix for a fixture, in words: `moving bin 'red' 0.34 m toward the robot
/// fixes it`, or that no translation up to [`MAX_OFFSET_M`] does.
pub fn suggest_fix(cell: &Cell, fixture: Fixture) -> String {
    let anchor = fixture.anchor_world(cell);
    let base = cell.robot.world_from_base.translation.vector;
    let mut dirs: Vec<(f64, f64)> = Vec::new();
    let to = (base.x - anchor.x, base.y - anchor.y);
    let n = to.0.hypot(to.1);
    if n > 1e-9 {
        dirs.push((to.0 / n, to.1 / n));
    }
    for k in 0..DIRECTIONS {
        let a = std::f64::consts::TAU * k as f64 / DIRECTIONS as f64;
        dirs.push((a.cos(), a.sin()));
    }
    let rings = (MAX_OFFSET_M / RING_STEP_M).round() as usize;
    for ring in 1..=rings {
        let r = ring as f64 * RING_STEP_M;
        let hit = dirs
            .par_iter()
            .enumerate()
            .filter(|(_, (ux, uy))| passes(cell, fixture, ux * r, uy * r))
            .map(|(i, _)| i)
            .min();
        if let Some(i) = hit {
            let (ux, uy) = dirs[i];
            let mut best = r;
            let mut d = r - REFINE_STEP_M;
            while d > r - RING_STEP_M + 1e-9 && d > 0.0 {
                if passes(cell, fixture, ux * d, uy * d) {
                    best = d;
                    d -= REFINE_STEP_M;
                } else {
                    break;
                }
            }
            return format!(
                "moving {} {} fixes it",
                fixture.noun(cell),
                describe_offset(cell, &anchor, ux * best, uy * best)
            );
        }
    }
    format!(
        "no translation of {} in the floor plane up to {MAX_OFFSET_M:.1} m makes every check pass",
        fixture.noun(cell)
    )
}
