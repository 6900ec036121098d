//! Configuration choice: one joint configuration per cycle target, chosen jointly for
//! the whole cycle.
//!
//! The targets are home (given as joints), the pick approach, the pick and, per bin, the
//! drop approach and the drop. The steady-state cycle of a colour is pick approach →
//! pick → pick approach → drop → pick approach ([`CycleTargets`]); home → pick approach
//! happens once.
//!
//! ## The search
//! Candidates are every in-limit 2π-equivalent of every collision-free analytic solution
//! ([`CellIk::feasible`]). For a branch `b` and each equivalent `pa` of the pick
//! approach on `b`, the pick and every drop take their solution on `b` mapped joint by
//! joint to the equivalent nearest `pa` (and each drop approach nearest its drop). A
//! move's duration is monotone in every joint's `|Δ|` for any of the profiles, so for a
//! given `pa` this choice is exactly the fastest cycle on `b`; what is left to choose is
//! `b` and `pa`, at most 8 × 64 assignments.
//!
//! Assignments are ranked by the cycle time (sum over the colours of their steady-state
//! cycles, timed with the cell's profile), then by the time of the home → pick approach
//! move, then by branch index and enumeration order: deterministic. Equal cycle times
//! (within [`TIE_S`]) are ties: two equivalents of the pick approach that differ by
//! a full turn of a joint give the same cycle, but not the same move from home.
//!
//! The first assignment whose moves are all clear (the caller's `path_clear`, the
//! continuous path certification) wins; at most [`MAX_PATH_TRIES`] assignments are
//! tried, else the best one is kept and its blocked moves are left to the planner. This
//! is what keeps joint 3 off +267° when home is at +90° and the pick at −93°: the
//! nearer equivalent folds the forearm through the upper arm on the way (a move that
//! fails its certification), the other one does not.
//!
//! A branch the seeds agree on (`forced`) is preferred when it serves every target;
//! when no single branch does, each target takes the feasible configuration nearest to
//! the previous one, on any branch (and the branch check reports it).

use crate::collision::Scratch;
use crate::kinematics::{BfgsSettings, Branch, IkSolutions, ik_bfgs, nearest_equivalent};
use crate::math::{Iso3, Joints, Translation3, Vector3, wrap_pi};
use crate::model::Cell;

use super::id::{MoveId, TargetId};
use super::ik::{CellIk, Config};

/// Cycle times within this (s) are ties, broken by the move from home.
pub const TIE_S: f64 = 1e-6;

/// How many assignments, best first, have their moves certified before the best one
/// is kept as it is.
pub const MAX_PATH_TRIES: usize = 8;

/// The nominal poses (`world_from_tcp`) of the cycle and the home joints.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleTargets {
    /// Home (rad).
    pub home: Joints,
    /// Above the pick.
    pub pick_approach: Iso3,
    /// The pick: TCP on the top face of a cube at the stop point.
    pub pick: Iso3,
    /// Per bin (in the cell's order): (approach above the drop, drop).
    pub bins: Vec<(Iso3, Iso3)>,
}

fn lifted(pose: Iso3, h_m: f64) -> Iso3 {
    Iso3::from_parts(
        Translation3::from(pose.translation.vector + Vector3::z() * h_m),
        pose.rotation,
    )
}

impl CycleTargets {
    /// The cell's nominal targets: approach poses `targets.approach_height` above.
    pub fn of_cell(cell: &Cell) -> Self {
        let h = cell.targets.approach_height_m;
        Self {
            home: cell.targets.home,
            pick_approach: cell.pick_approach_pose_world(),
            pick: cell.pick_pose_world(),
            bins: cell
                .bins
                .iter()
                .map(|b| {
                    let d = cell.drop_pose_world(b);
                    (lifted(d, h), d)
                })
                .collect(),
        }
    }
}

/// The chosen configurations.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleConfigs {
    /// Home (rad).
    pub home: Config,
    /// The branch every target is on, when one serves them all.
    pub branch: Option<Branch>,
    /// Why that branch, in words.
    pub reason: String,
    /// Pick approach (`None`: no feasible solution).
    pub pick_approach: Option<Config>,
    /// Pick.
    pub pick: Option<Config>,
    /// Per bin: (approach, drop).
    pub bins: Vec<(Option<Config>, Option<Config>)>,
    /// Assignments whose moves were certified before this one was kept.
    pub tried: usize,
    /// Whether every direct move of the chosen assignment was certified clear.
    pub direct_clear: bool,
}

impl CycleConfigs {
    /// Every target has a configuration.
    pub fn complete(&self) -> bool {
        self.pick_approach.is_some()
            && self.pick.is_some()
            && self.bins.iter().all(|(a, d)| a.is_some() && d.is_some())
    }

    /// The distinct moves of the cycle, `(id, a, b)`: home →
    /// pick approach, pick approach ⇄ pick, pick approach ⇄ each drop. Missing
    /// configurations leave their moves out.
    pub fn moves(&self, cell: &Cell) -> Vec<(MoveId, Joints, Joints)> {
        let mut out = Vec::new();
        let Some(pa) = self.pick_approach else {
            return out;
        };
        let mv = MoveId::new;
        out.push((
            mv(TargetId::Home, TargetId::PickApproach),
            self.home.q,
            pa.q,
        ));
        if let Some(p) = self.pick {
            out.push((mv(TargetId::PickApproach, TargetId::Pick), pa.q, p.q));
            out.push((mv(TargetId::Pick, TargetId::PickApproach), p.q, pa.q));
        }
        for (i, (_, d)) in self.bins.iter().enumerate() {
            if let Some(d) = d {
                let id = TargetId::BinDrop(cell.bins[i].id.clone());
                out.push((mv(TargetId::PickApproach, id.clone()), pa.q, d.q));
                out.push((mv(id, TargetId::PickApproach), d.q, pa.q));
            }
        }
        out
    }
}

/// One assignment on a branch: the pick approach's equivalent and what follows.
struct Assignment {
    cycle_s: f64,
    home_s: f64,
    branch: Branch,
    index: usize,
    pa: Joints,
    pick: Joints,
    bins: Vec<(Joints, Joints)>,
}

/// The collision-free analytic solution of a target on each branch (principal values).
type PerBranch = [Option<Joints>; 8];

/// Per target, its [`PerBranch`] solutions.
struct Solved {
    pa: PerBranch,
    pick: PerBranch,
    bins: Vec<(PerBranch, PerBranch)>,
}

fn free_per_branch(
    ik: &CellIk,
    pose: &Iso3,
    hint: f64,
    scratch: &mut Scratch,
) -> [Option<Joints>; 8] {
    let mut out = [None; 8];
    for s in &ik.solve(pose, hint) {
        if ik.free(&s.q, scratch) {
            out[s.branch.index()] = Some(s.q);
        }
    }
    out
}

/// Every assignment of the cycle's targets on branch `b`: per 2π-equivalent of the pick
/// approach, each other target's equivalent nearest it, with the cycle and home-move
/// times; none when the branch misses a target.
fn assignments_on(
    cell: &Cell,
    solved: &Solved,
    home: &Joints,
    duration_s: &dyn Fn(&Joints, &Joints) -> f64,
    b: Branch,
) -> Vec<Assignment> {
    let limits = &cell.robot.limits;
    let k = b.index();
    let (Some(pa0), Some(p0)) = (solved.pa[k], solved.pick[k]) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    'pa: for (index, pa) in crate::kinematics::limit_equivalents(&pa0, limits).enumerate() {
        let Some(pick) = nearest_equivalent(&p0, limits, &pa) else {
            continue;
        };
        let mut cycle_s = 0.0;
        let t_pick = 2.0 * duration_s(&pa, &pick);
        let mut bins = Vec::with_capacity(solved.bins.len());
        for (a, d) in &solved.bins {
            let (Some(a0), Some(d0)) = (a[k], d[k]) else {
                return Vec::new();
            };
            let Some(d) = nearest_equivalent(&d0, limits, &pa) else {
                continue 'pa;
            };
            let Some(a) = nearest_equivalent(&a0, limits, &d) else {
                continue 'pa;
            };
            bins.push((a, d));
        }
        // Every colour's cycle: the bins of the produced colours.
        for c in &cell.producer.colors {
            if let Some(i) = cell.bins.iter().position(|bin| bin.color == *c) {
                let d = bins[i].1;
                cycle_s += t_pick + duration_s(&pa, &d) + duration_s(&d, &pa);
            }
        }
        out.push(Assignment {
            cycle_s,
            home_s: duration_s(home, &pa),
            branch: b,
            index,
            pa,
            pick,
            bins,
        });
    }
    out
}

/// Chooses the cycle's configurations (see the module docs). `duration_s(a, b)` times
/// a move with the cell's profile; `path_clear(a, b)` certifies the direct move.
pub fn choose_configs(
    ik: &CellIk,
    targets: &CycleTargets,
    forced: Option<Branch>,
    duration_s: &dyn Fn(&Joints, &Joints) -> f64,
    path_clear: &mut dyn FnMut(&Joints, &Joints) -> bool,
    scratch: &mut Scratch,
) -> CycleConfigs {
    let cell = ik.cell();
    let home = targets.home;
    let hint = home[5];
    let solved = Solved {
        pa: free_per_branch(ik, &targets.pick_approach, hint, scratch),
        pick: free_per_branch(ik, &targets.pick, hint, scratch),
        bins: targets
            .bins
            .iter()
            .map(|(a, d)| {
                (
                    free_per_branch(ik, a, hint, scratch),
                    free_per_branch(ik, d, hint, scratch),
                )
            })
            .collect(),
    };
    let assignments_on = |b: Branch| assignments_on(cell, &solved, &home, duration_s, b);
    let (mut all, reason) = match forced.map(|b| (b, assignments_on(b))) {
        Some((_, a)) if !a.is_empty() => (a, "the branch the cell's IK seeds converge to"),
        _ => (
            ik.branches().into_iter().flat_map(assignments_on).collect(),
            "the branch with the shortest cycle that serves every target",
        ),
    };
    if all.is_empty() {
        return per_target(ik, targets, scratch);
    }
    all.sort_by(|x, y| {
        let qx = (x.cycle_s / TIE_S).round();
        let qy = (y.cycle_s / TIE_S).round();
        qx.total_cmp(&qy)
            .then(x.home_s.total_cmp(&y.home_s))
            .then(x.branch.index().cmp(&y.branch.index()))
            .then(x.index.cmp(&y.index))
    });
    let mut chosen = 0;
    let mut clear = false;
    let mut tried = 0;
    for (n, a) in all.iter().take(MAX_PATH_TRIES).enumerate() {
        tried = n + 1;
        let ok = path_clear(&home, &a.pa)
            && path_clear(&a.pa, &a.pick)
            && a.bins.iter().all(|(_, d)| path_clear(&a.pa, d));
        if ok {
            chosen = n;
            clear = true;
            break;
        }
    }
    let a = &all[chosen];
    let on = |q: Joints| {
        Some(Config {
            q,
            branch: Some(a.branch),
        })
    };
    CycleConfigs {
        home: Config {
            q: home,
            branch: None,
        },
        branch: Some(a.branch),
        reason: reason.into(),
        pick_approach: on(a.pa),
        pick: on(a.pick),
        bins: a.bins.iter().map(|(x, d)| (on(*x), on(*d))).collect(),
        tried,
        direct_clear: clear,
    }
}

/// No branch serves every target: each takes the feasible configuration nearest the
/// previous one, on any branch.
fn per_target(ik: &CellIk, targets: &CycleTargets, scratch: &mut Scratch) -> CycleConfigs {
    let home = targets.home;
    let pa = ik.feasible_near(&targets.pick_approach, &home, None, true, scratch);
    let reference = pa.map_or(home, |c| c.q);
    let pick = ik.feasible_near(
        &targets.pick,
        &reference,
        pa.and_then(|c| c.branch),
        true,
        scratch,
    );
    let bins = targets
        .bins
        .iter()
        .map(|(a, d)| {
            let d = ik.feasible_near(d, &reference, pa.and_then(|c| c.branch), true, scratch);
            let a = ik.feasible_near(
                a,
                &d.map_or(reference, |c| c.q),
                d.and_then(|c| c.branch),
                true,
                scratch,
            );
            (a, d)
        })
        .collect();
    CycleConfigs {
        home: Config {
            q: home,
            branch: None,
        },
        branch: None,
        reason: "no single branch serves every target".into(),
        pick_approach: pa,
        pick,
        bins,
        tried: 0,
        direct_clear: false,
    }
}

/// The nominal pose (`world_from_tcp`) an IK seed of `targets.seeds` is for: `pick`, or
/// a bin's id (its drop); `None` for any other name.
pub fn seed_pose_world(cell: &Cell, name: &str) -> Option<Iso3> {
    match TargetId::of_seed(name) {
        TargetId::Pick => Some(cell.pick_pose_world()),
        id => cell
            .bins
            .iter()
            .find(|b| Some(b.id.as_str()) == id.bin())
            .map(|b| cell.drop_pose_world(b)),
    }
}

/// The branch of the analytic solution (one of `solutions`) that a numeric IK result
/// `q_rad` converged to: the one within 1e-4 rad of it on every joint, modulo 2π.
pub fn landed_branch(solutions: &IkSolutions, q_rad: &Joints) -> Option<Branch> {
    solutions
        .iter()
        .find(|s| (0..6).all(|i| wrap_pi(q_rad[i] - s.q[i]).abs() < 1e-4))
        .map(|s| s.branch)
}

/// The branch the cell's IK seeds (`targets.seeds`) agree on: the seed project's numeric
/// IK (BFGS) from each seed, matched to the analytic solution it converges to; `Some`
/// when every seed converges inside the limits and all land on one branch (the same
/// rule `verify`'s seed check reports on).
pub fn seed_branch(ik: &CellIk) -> Option<Branch> {
    let cell = ik.cell();
    let mut shared: Option<Branch> = None;
    let mut any = false;
    for (name, seed) in &cell.targets.seeds {
        let Some(pose) = seed_pose_world(cell, name) else {
            continue;
        };
        let res = ik_bfgs(
            &cell.robot,
            &ik.base_from_flange(&pose),
            seed,
            &BfgsSettings::default(),
        );
        if !res.converged || !cell.robot.limits.contains(&res.q) {
            return None;
        }
        let landed = landed_branch(&ik.solve(&pose, seed[5]), &res.q)?;
        if shared.is_some_and(|b| b != landed) {
            return None;
        }
        shared = Some(landed);
        any = true;
    }
    if any { shared } else { None }
}
