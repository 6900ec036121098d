//! The suggested fix for a group of failing findings (those one fixture is blamed for):
//! the smallest floor-plane translation of that fixture the search finds that clears
//! every finding of the group and makes no other static check fail that passed before.
//! Other failures may remain: with two independent failures, each gets its own fix.
//!
//! Search: rings of candidate offsets ([`ring_radii_m`]: every [`RING_STEP_M`] up to
//! [`NEAR_M`], then every [`FAR_STEP_M`] up to [`MAX_OFFSET_M`]), each ring with
//! [`DIRECTIONS`] directions plus the direction toward the robot base; every candidate
//! re-runs the static checks on the moved cell (the robot's and the tool's collision
//! geometry reused, [`CellIk::relocated`]) and stops at its first new failure: after the
//! first stage that reports one, and inside the cycle's planning at the first move that
//! fails. Candidates plan detours within [`FIX_PLAN_BUDGET_MS`] (or the cell's budget,
//! if smaller). At the first ring with a passing candidate, the distance is refined in
//! [`REFINE_STEP_M`] steps back toward the previous ring along that candidate's
//! direction. The search is a fixed list of candidates, evaluated in parallel and
//! judged in order: the same fix for any thread count.
//!
//! Before a fix is printed it is re-verified: every static check, the camera's view
//! included, runs on the moved layout with the cell's own planning budget, and the fix
//! is printed only if the group's findings are cleared and nothing new fails; else the
//! search goes on. When no candidate does it, the message says so with what was tried
//! ("no move of bin 'red' among the 306 tried up to 1.5 m fixes this"; with the cut
//! planning budget named when it is below the cell's: a longer detour may exist) and
//! the same search moves the robot base.
//!
//! A fix never pushes a fixture into anything: a new overlap of two obstacles, a note
//! (`warn`) in the layout check rather than a failure, counts against a candidate as a
//! failure does ([`counts_against_fix`]).

use std::collections::BTreeSet;

use rayon::prelude::*;

use crate::model::Cell;
use crate::motion::CellIk;

use super::fixture::describe_offset;
use super::stages;
use super::{CaseName, Fixture, Outcome};

/// Radial step between rings up to [`NEAR_M`] (m).
pub const RING_STEP_M: f64 = 0.05;
/// Where the rings widen to [`FAR_STEP_M`] (m).
pub const NEAR_M: f64 = 0.3;
/// Radial step between rings beyond [`NEAR_M`] (m).
pub const FAR_STEP_M: f64 = 0.1;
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
/// planner's search is the same, cut earlier); the re-verification uses the cell's own.
pub const FIX_PLAN_BUDGET_MS: u64 = 10;

/// What a fix must do: clear `targets` (case names, `check:subject`) and add no failure
/// outside `allowed` (the cell's other failures).
#[derive(Clone, Debug, PartialEq)]
pub struct FixGoal {
    /// The findings the fix is for.
    pub targets: BTreeSet<CaseName>,
    /// The failing static findings of the cell as given, minus `targets`.
    pub allowed: BTreeSet<CaseName>,
    /// The certification run's length (s) the moved layout is checked for
    /// ([`stages::SimSetting::run_s`]).
    pub run_s: f64,
}

impl FixGoal {
    /// The goal for `targets` in a cell whose failing static findings are `failing`,
    /// certified for a run of `run_s` (s).
    pub fn new(targets: BTreeSet<CaseName>, failing: &BTreeSet<CaseName>, run_s: f64) -> Self {
        let allowed = failing.difference(&targets).cloned().collect();
        Self {
            targets,
            allowed,
            run_s,
        }
    }
}

/// A fix found and re-verified.
#[derive(Clone, Debug, PartialEq)]
pub struct Fix {
    /// What moves.
    pub fixture: Fixture,
    /// The translation in the world floor plane (m).
    pub dx_m: f64,
    /// The translation in the world floor plane (m).
    pub dy_m: f64,
    /// The failures the moved layout still has (none of the goal's targets).
    pub remaining: BTreeSet<CaseName>,
}

/// A finding a fix may not add: a failure, or a layout note (two obstacles overlapping).
pub fn counts_against_fix(f: &super::Finding) -> bool {
    f.outcome == Outcome::Fail
        || (f.check == super::CheckKind::Layout && f.outcome == Outcome::Warn)
}

/// The radii of the candidate rings (m), smallest first: every [`RING_STEP_M`] up to
/// [`NEAR_M`], then every [`FAR_STEP_M`] up to [`MAX_OFFSET_M`].
pub fn ring_radii_m() -> Vec<f64> {
    let near = (NEAR_M / RING_STEP_M).round() as usize;
    let far = ((MAX_OFFSET_M - NEAR_M) / FAR_STEP_M).round() as usize;
    (1..=near)
        .map(|k| k as f64 * RING_STEP_M)
        .chain((1..=far).map(|k| NEAR_M + k as f64 * FAR_STEP_M))
        .collect()
}

/// The failing case names of a candidate run, or `None` when a failure outside
/// `allowed` appeared (or the cell could not be checked).
fn failures(
    solver: CellIk,
    goal: &FixGoal,
    seeds: Vec<stages::SeedMemo>,
    with_camera: bool,
    release: stages::ReleaseCells,
) -> Option<BTreeSet<CaseName>> {
    let allowed = &goal.allowed;
    let run_s = goal.run_s;
    let mut cx = stages::Context::with_solver(solver, stages::SimSetting::Skip { run_s });
    cx.release = release;
    cx.reuse_seeds(seeds);
    cx.plan_first(
        goal.targets
            .iter()
            .filter_map(|c| match &c.subject {
                super::Subject::Move(m) => Some(m.clone()),
                _ => None,
            })
            .collect(),
    );
    let list: &[stages::Stage] = if with_camera {
        &stages::WITH_CAMERA
    } else {
        &stages::STATIC
    };
    stages::run(&mut cx, list, Some(allowed));
    let fails: BTreeSet<CaseName> = cx
        .ev
        .findings
        .iter()
        .filter(|f| counts_against_fix(f))
        .map(super::Finding::case_name)
        .collect();
    fails.is_subset(allowed).then_some(fails)
}

/// The cell as given, what every candidate reuses: its IK and collision geometry, and
/// its seeds' results (a seed whose target a move leaves in place is not run again).
struct Base<'a> {
    ik: CellIk<'a>,
    seeds: Vec<stages::SeedMemo>,
}

/// A cheap candidate test: the cut planning budget; the camera's view only when the
/// goal is about it.
fn passes(base: &Base, goal: &FixGoal, fixture: Fixture, dx: f64, dy: f64) -> bool {
    let mut moved = fixture.moved(base.ik.cell(), dx, dy);
    moved.motion.plan_budget_ms = moved.motion.plan_budget_ms.min(FIX_PLAN_BUDGET_MS);
    let camera = goal
        .targets
        .iter()
        .any(|c| c.check == super::CheckKind::Camera);
    base.ik
        .relocated(&moved)
        .ok()
        .and_then(|solver| {
            failures(
                solver,
                goal,
                base.seeds.clone(),
                camera,
                stages::ReleaseCells::Pattern,
            )
        })
        .is_some()
}

/// The re-verification: every static check with the cell's own budget.
pub fn reverify(cell: &Cell, goal: &FixGoal, fixture: Fixture, dx: f64, dy: f64) -> Option<Fix> {
    let moved = fixture.moved(cell, dx, dy);
    let solver = CellIk::new(&moved).ok()?;
    failures(
        solver,
        goal,
        Vec::new(),
        true,
        stages::ReleaseCells::Controller,
    )
    .map(|remaining| Fix {
        fixture,
        dx_m: dx,
        dy_m: dy,
        remaining,
    })
}

/// What a search tried when it found no fix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Searched {
    /// Candidate moves tested (ring positions; the refinement steps not counted).
    pub candidates: usize,
    /// The planning budget each candidate's detours had (ms).
    pub plan_budget_ms: u64,
}

/// The smallest re-verified translation of `fixture` that meets `goal` the search
/// finds (module docs), if any up to [`MAX_OFFSET_M`].
pub fn search(cell: &Cell, goal: &FixGoal, fixture: Fixture) -> Option<Fix> {
    search_counted(cell, goal, fixture).ok()
}

/// [`search`], saying what was tried when nothing was found.
pub fn search_counted(cell: &Cell, goal: &FixGoal, fixture: Fixture) -> Result<Fix, Searched> {
    let searched = |candidates| Searched {
        candidates,
        plan_budget_ms: cell.motion.plan_budget_ms.min(FIX_PLAN_BUDGET_MS),
    };
    let Ok(ik) = CellIk::new(cell) else {
        return Err(searched(0));
    };
    let seeds = stages::check_seeds_with(&ik, &[]).3;
    let base = Base { ik, seeds };
    let anchor = fixture.anchor_world(cell);
    let robot = cell.robot.world_from_base.translation.vector;
    let mut dirs: Vec<(f64, f64)> = Vec::new();
    let to = (robot.x - anchor.x, robot.y - anchor.y);
    let n = to.0.hypot(to.1);
    if n > 1e-9 {
        dirs.push((to.0 / n, to.1 / n));
    }
    for k in 0..DIRECTIONS {
        let a = std::f64::consts::TAU * k as f64 / DIRECTIONS as f64;
        dirs.push((a.cos(), a.sin()));
    }
    let mut tried = 0;
    let mut prev = 0.0;
    for r in ring_radii_m() {
        tried += dirs.len();
        let hits: Vec<usize> = dirs
            .par_iter()
            .enumerate()
            .filter(|(_, (ux, uy))| passes(&base, goal, fixture, ux * r, uy * r))
            .map(|(i, _)| i)
            .collect();
        for i in hits {
            let (ux, uy) = dirs[i];
            let mut best = r;
            let mut d = r - REFINE_STEP_M;
            while d > prev + 1e-9 && d > 0.0 {
                if passes(&base, goal, fixture, ux * d, uy * d) {
                    best = d;
                    d -= REFINE_STEP_M;
                } else {
                    break;
                }
            }
            // The refined distance, else the ring's, must survive the re-verification.
            for dist in [best, r] {
                if let Some(fix) = reverify(cell, goal, fixture, ux * dist, uy * dist) {
                    return Ok(fix);
                }
            }
        }
        prev = r;
    }
    Err(searched(tried))
}

fn others(fix: &Fix) -> String {
    match fix.remaining.len() {
        0 => String::new(),
        1 => " (1 other failure remains)".into(),
        n => format!(" ({n} other failures remain)"),
    }
}

/// What a search that found nothing tried, in words: `among the 306 moves tried up
/// to 1.5 m`, with the cut planning budget when it is below the cell's.
fn tried_words(cell: &Cell, s: &Searched) -> String {
    let cut = if s.plan_budget_ms < cell.motion.plan_budget_ms {
        format!(
            ", detours planned within {} ms of the cell's {} ms: a longer detour may exist",
            s.plan_budget_ms, cell.motion.plan_budget_ms
        )
    } else {
        String::new()
    };
    format!(
        "among the {} moves tried up to {MAX_OFFSET_M:.1} m{cut}",
        s.candidates
    )
}

/// The suggested fix for the findings `goal.targets`, blamed on `fixture`, in words:
/// `moving bin 'red' 0.74 m toward the robot fixes this`, or "no single-fixture move
/// fixes this" with what was tried and the robot-base move that does (or that none the
/// search tried does).
pub fn suggest_fix(cell: &Cell, fixture: Fixture, goal: &FixGoal) -> String {
    let searched = match search_counted(cell, goal, fixture) {
        Ok(fix) => {
            let anchor = fixture.anchor_world(cell);
            return format!(
                "moving {} {} fixes this{}",
                fixture.noun(cell),
                describe_offset(cell, &anchor, fix.dx_m, fix.dy_m),
                others(&fix)
            );
        }
        Err(s) => s,
    };
    let head = format!(
        "no single-fixture move fixes this (no move of {} {})",
        fixture.noun(cell),
        tried_words(cell, &searched)
    );
    if fixture == Fixture::RobotBase {
        return head;
    }
    match search_counted(cell, goal, Fixture::RobotBase) {
        Ok(fix) => format!(
            "{head}; moving the robot base {} does{}",
            describe_offset(
                cell,
                &Fixture::RobotBase.anchor_world(cell),
                fix.dx_m,
                fix.dy_m
            ),
            others(&fix)
        ),
        Err(_) => format!("{head}, nor does any robot-base move tried"),
    }
}
