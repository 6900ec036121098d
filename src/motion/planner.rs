//! Collision-free paths in joint space when the direct move collides: bidirectional
//! RRT-Connect, then shortcutting and a pass that drops redundant waypoints.
//!
//! ## Method
//! 1. **Direct.** The straight segment `start → goal` is tested with
//!    [`segment_free`] at the margin `max(clearance_m, step_m/2)`; when it is free the
//!    answer is [`PlanOutcome::Direct`].
//! 2. **RRT-Connect** (J. J. Kuffner, S. M. LaValle, "RRT-Connect: An efficient approach
//!    to single-query path planning", ICRA 2000). Two trees grow from the start and the
//!    goal. Each iteration draws a random configuration, *extends* one tree toward it by
//!    at most [`EXTEND_M`], then *connects* the other tree toward the new node
//!    (repeated extensions until it reaches it or is trapped); the trees swap roles
//!    every iteration. The distance is the lever-arm metric `Σᵢ rᵢ·|Δqᵢ|` of
//!    [`cartesian_bound_m`] (a bound on how far any robot point moves), so a step of the
//!    tree is a bounded motion of the arm, not a number of radians. Nearest neighbours
//!    by linear scan (the trees stay in the hundreds of nodes).
//! 3. **Shortcutting.** [`SHORTCUT_ATTEMPTS`] times: two random points on two random
//!    segments of the path; when the three segments that replace the stretch between
//!    them (to the first point, between them, from the second) are all free, they
//!    replace it. Then a final pass keeps, from each waypoint, the farthest later
//!    waypoint it sees directly, which removes every redundant waypoint.
//!
//! Every edge of the returned path was accepted by the same sampling as
//! [`crate::motion::path::certify_segment`] (same cut, same configurations, exact
//! endpoints), at the margin above, so each edge certifies with threshold
//! `clearance_m` and step `step_m`.
//!
//! Samples are drawn per joint from the joint limits intersected with
//! `[min(start, goal) − π, max(start, goal) + π]`: a plain interval, so a joint with
//! ±360° limits is one interval of up to 4π, never wrapped, and no joint turns more than
//! half a turn beyond the span of its own move.
//!
//! ## Why not the `rrt` crate
//! `rrt` 0.7 (openrr) implements the same dual RRT-Connect, but its callback tests
//! configurations, not edges (a path through a thin wall between two free nodes would
//! pass), its `smooth_path` draws from `rand::thread_rng` (not reproducible), it pulls in
//! `rand` 0.8 (we use 0.9), `kdtree` and `tracing`, and allocates a `Vec` per node and per
//! extension. The planner here is about 200 lines and owns those choices.
//!
//! ## Determinism and the budget
//! All randomness comes from one `ChaCha8Rng` seeded with [`PlanRequest::seed`]; the
//! planner is single-threaded and reads no clock to decide anything. The budget
//! ([`PlanBudget::budget_ms`], the cell's `[motion] plan_budget_ms`) is converted into
//! a number of collision checks, [`PlanBudget::checks`] `= budget_ms ×`
//! [`CHECKS_PER_MS`], a constant measured on the development machine; the search stops
//! when that many configurations have been tested. Same request and seed → the same
//! checks in the same order → the same waypoints, on any machine and thread count; only
//! the reported wall time ([`PlanStats::wall_ms`]) varies. Shortcutting has its own cap
//! of a quarter of the budget's checks on top.
//!
//! ## Limits
//! - Probabilistically complete only: [`PlanOutcome::NoPath`] means "none found within
//!   the budget", not a proof that none exists (a narrow passage may need more).
//! - Geometric paths only: the waypoints are joint positions; timing (and the blends
//!   that keep the arm from stopping at each waypoint) is the profile's job.
//! - Paths are short, not optimal: shortcutting improves them, it does not make them
//!   shortest (no RRT*).
//! - The bodies named as blocking are those the *direct* segment touches or comes within
//!   the margin of; a self-collision of the direct segment names no body
//!   ([`crate::motion::path::SegmentCheck::self_blocked`]).

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::collision::{CollisionModel, Scratch};
use crate::math::Joints;
use crate::model::JointLimits;

use super::path::{
    SegmentCheck, Verdict, cartesian_bound_m, certify_segment, joint_length_rad, lerp,
    segment_free, segment_verdict,
};

/// Collision checks per millisecond of budget: the release build's
/// [`CollisionModel::in_collision_within`] rate inside this planner on the default cell
/// with the guard-wall test obstacle, measured on the development machine (2 cores
/// shared by 8 builds, so the rate swings with the load): `benches/motion.rs` printed
/// 321–665 checks/ms (the wall detour, seed 1: 10 331 checks, median 23.7–37.5 ms
/// including the direct segment's full certificate), the free direct transfer 443 checks
/// in 0.73–0.93 ms; under a parallel test run it fell to about 190/ms. The budget is a
/// check count, so a loaded machine plans the same path, only slower.
pub const CHECKS_PER_MS: f64 = 500.0;

/// Longest tree step, in the lever-arm metric (m): a bound on how far any robot point
/// moves in one extension. Long enough to cross the cell in a few steps, short enough
/// that a blocked extension wastes few checks.
pub const EXTEND_M: f64 = 0.4;

/// Random shortcut attempts after a path is found.
pub const SHORTCUT_ATTEMPTS: usize = 64;

/// How much planning is allowed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanBudget {
    /// The budget (ms of the development machine; see the module docs).
    pub budget_ms: f64,
}

impl PlanBudget {
    /// The default budget, the cell's default `[motion] plan_budget_ms`
    /// ([`crate::model::DEFAULT_PLAN_BUDGET_MS`], 200).
    pub const DEFAULT_MS: f64 = crate::model::DEFAULT_PLAN_BUDGET_MS as f64;

    /// The budget as a number of collision checks (deterministic).
    pub fn checks(&self) -> usize {
        (self.budget_ms.max(0.0) * CHECKS_PER_MS).round() as usize
    }
}

impl Default for PlanBudget {
    fn default() -> Self {
        Self {
            budget_ms: Self::DEFAULT_MS,
        }
    }
}

/// One planning query.
#[derive(Clone, Copy, Debug)]
pub struct PlanRequest<'a> {
    /// The cell's collision model.
    pub col: &'a CollisionModel,
    /// Its lever arms ([`crate::motion::path::lever_arms_m`]).
    pub lever_m: &'a [f64; 6],
    /// Position limits: every sample lies inside them.
    pub limits: &'a JointLimits,
    /// Start configuration (rad).
    pub start: Joints,
    /// Goal configuration (rad).
    pub goal: Joints,
    /// Clearance every check must keep, robot–cell and self pairs alike (m): pass the
    /// larger of the cell's clearance and self-clearance thresholds.
    pub clearance_m: f64,
    /// Largest motion of any robot point between two checks (m): the cell's
    /// `path_check_step`.
    pub step_m: f64,
    /// How much search is allowed.
    pub budget: PlanBudget,
    /// Seed of the planner's random numbers.
    pub seed: u64,
}

/// Why no path was returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoPathReason {
    /// The budget was spent without connecting start and goal.
    BudgetSpent,
    /// The start itself is within the clearance of something.
    StartBlocked,
    /// The goal itself is within the clearance of something.
    GoalBlocked,
}

/// The answer to a [`PlanRequest`].
#[derive(Clone, Debug, PartialEq)]
pub enum PlanOutcome {
    /// The straight segment is free: move directly.
    Direct,
    /// A collision-free path around what blocks the direct segment.
    Planned {
        /// The path, start and goal included (at least three waypoints).
        waypoints: Vec<Joints>,
        /// Cell bodies (indices into [`CollisionModel::bodies`]) the direct segment
        /// touches or comes within the clearance of.
        avoided: Vec<usize>,
        /// RRT-Connect iterations used (one random sample each).
        iterations: usize,
        /// Collision checks used, search and smoothing.
        checks: usize,
        /// Joint-space length of the path, Σ‖Δq‖ (rad).
        length_rad: f64,
        /// Joint-space length of the direct segment (rad).
        direct_length_rad: f64,
        /// The certificate of the direct segment (why it was refused).
        direct: SegmentCheck,
    },
    /// No path within the budget.
    NoPath {
        /// Cell bodies the direct segment touches or comes within the clearance of.
        blocking: Vec<usize>,
        /// The budget that was spent (ms).
        budget_ms: f64,
        /// RRT-Connect iterations used.
        iterations: usize,
        /// Collision checks used (the budget's [`PlanBudget::checks`] when spent).
        checks: usize,
        /// Why.
        reason: NoPathReason,
        /// The certificate of the direct segment.
        direct: SegmentCheck,
    },
}

/// What a plan cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanStats {
    /// Wall time of [`plan`] (ms): the one non-deterministic number, for reports.
    pub wall_ms: f64,
    /// Collision checks used.
    pub checks: usize,
    /// The budget's checks.
    pub budget_checks: usize,
}

/// Plans the move of `req`: [`PlanOutcome::Direct`] when the straight segment is free,
/// else a path found by RRT-Connect and shortened (module docs).
pub fn plan(req: &PlanRequest, scratch: &mut Scratch) -> PlanOutcome {
    plan_with_stats(req, scratch).0
}

/// [`plan`] with what it cost.
pub fn plan_with_stats(req: &PlanRequest, scratch: &mut Scratch) -> (PlanOutcome, PlanStats) {
    let t0 = Instant::now();
    let margin_m = req.clearance_m.max(0.5 * req.step_m);
    let budget_checks = req.budget.checks();
    let stats = |checks: usize| PlanStats {
        wall_ms: t0.elapsed().as_secs_f64() * 1e3,
        checks,
        budget_checks,
    };
    if segment_free(
        req.col,
        req.lever_m,
        &req.start,
        &req.goal,
        margin_m,
        req.step_m,
        scratch,
    ) {
        return (PlanOutcome::Direct, stats(0));
    }
    let direct = certify_segment(
        req.col,
        req.lever_m,
        &req.start,
        &req.goal,
        margin_m,
        margin_m,
        req.step_m,
        scratch,
    );
    let no_path = |reason, iterations, checks, direct: SegmentCheck| PlanOutcome::NoPath {
        blocking: direct.blocking.clone(),
        budget_ms: req.budget.budget_ms,
        iterations,
        checks,
        reason,
        direct,
    };
    for (q, reason) in [
        (&req.start, NoPathReason::StartBlocked),
        (&req.goal, NoPathReason::GoalBlocked),
    ] {
        if req.col.in_collision_within(q, margin_m, scratch) {
            return (no_path(reason, 0, 0, direct), stats(0));
        }
    }
    let mut s = Search::new(req, margin_m, budget_checks, scratch);
    let Some(path) = s.connect_trees() else {
        let (it, used) = (s.iterations, s.used);
        return (
            no_path(NoPathReason::BudgetSpent, it, used, direct),
            stats(used),
        );
    };
    s.limit = s.used.saturating_add(budget_checks / 4);
    let path = s.shortcut(path);
    let path = s.prune(path);
    let out = PlanOutcome::Planned {
        length_rad: joint_length_rad(&path),
        direct_length_rad: joint_length_rad(&[req.start, req.goal]),
        waypoints: path,
        avoided: direct.blocking.clone(),
        iterations: s.iterations,
        checks: s.used,
        direct,
    };
    (out, stats(s.used))
}

/// One tree: configurations and parent indices (the root's parent is itself).
struct Tree {
    q: Vec<Joints>,
    parent: Vec<u32>,
}

impl Tree {
    fn new(root: Joints) -> Self {
        Self {
            q: vec![root],
            parent: vec![0],
        }
    }

    fn nearest(&self, lever_m: &[f64; 6], q: &Joints) -> usize {
        let mut best = (f64::INFINITY, 0usize);
        for (k, n) in self.q.iter().enumerate() {
            let d = dist_m(lever_m, n, q);
            if d < best.0 {
                best = (d, k);
            }
        }
        best.1
    }

    fn push(&mut self, q: Joints, parent: usize) -> usize {
        self.q.push(q);
        self.parent.push(parent as u32);
        self.q.len() - 1
    }

    /// Node `k` back to the root.
    fn to_root(&self, mut k: usize) -> Vec<Joints> {
        let mut out = vec![self.q[k]];
        while k != 0 {
            k = self.parent[k] as usize;
            out.push(self.q[k]);
        }
        out
    }
}

fn dist_m(lever_m: &[f64; 6], a: &Joints, b: &Joints) -> f64 {
    let d: Joints = std::array::from_fn(|i| b[i] - a[i]);
    cartesian_bound_m(lever_m, &d)
}

enum Ext {
    Trapped,
    Advanced(usize),
    Reached(usize),
    OutOfChecks,
}

struct Search<'r, 's> {
    req: &'r PlanRequest<'r>,
    margin_m: f64,
    used: usize,
    limit: usize,
    iterations: usize,
    lo: Joints,
    hi: Joints,
    rng: ChaCha8Rng,
    scratch: &'s mut Scratch,
}

impl<'r, 's> Search<'r, 's> {
    fn new(
        req: &'r PlanRequest<'r>,
        margin_m: f64,
        limit: usize,
        scratch: &'s mut Scratch,
    ) -> Self {
        let l = req.limits;
        let pi = std::f64::consts::PI;
        let lo = std::array::from_fn(|i| {
            (req.start[i].min(req.goal[i]) - pi)
                .max(l.lower_rad[i].min(req.start[i]).min(req.goal[i]))
        });
        let hi = std::array::from_fn(|i| {
            (req.start[i].max(req.goal[i]) + pi)
                .min(l.upper_rad[i].max(req.start[i]).max(req.goal[i]))
        });
        Self {
            req,
            margin_m,
            used: 0,
            limit,
            iterations: 0,
            lo,
            hi,
            rng: ChaCha8Rng::seed_from_u64(req.seed),
            scratch,
        }
    }

    fn edge(&mut self, a: &Joints, b: &Joints, skip_start: bool) -> Verdict {
        segment_verdict(
            self.req.col,
            self.req.lever_m,
            a,
            b,
            self.margin_m,
            self.req.step_m,
            skip_start,
            &mut self.used,
            self.limit,
            self.scratch,
        )
    }

    fn sample(&mut self) -> Joints {
        std::array::from_fn(|i| self.lo[i] + (self.hi[i] - self.lo[i]) * self.rng.random::<f64>())
    }

    /// One step of `tree` toward `target`, at most [`EXTEND_M`] long.
    fn extend(&mut self, tree: &mut Tree, target: &Joints) -> Ext {
        let lever_m = self.req.lever_m;
        let near = tree.nearest(lever_m, target);
        let q_near = tree.q[near];
        let d = dist_m(lever_m, &q_near, target);
        let (q_new, reached) = if d <= EXTEND_M {
            (*target, true)
        } else {
            (lerp(&q_near, target, EXTEND_M / d), false)
        };
        match self.edge(&q_near, &q_new, true) {
            Verdict::Free => {
                let k = tree.push(q_new, near);
                if reached {
                    Ext::Reached(k)
                } else {
                    Ext::Advanced(k)
                }
            }
            Verdict::Blocked => Ext::Trapped,
            Verdict::OutOfChecks => Ext::OutOfChecks,
        }
    }

    /// RRT-Connect until the trees meet (the path start → goal) or the checks run out.
    fn connect_trees(&mut self) -> Option<Vec<Joints>> {
        let mut a = Tree::new(self.req.start);
        let mut b = Tree::new(self.req.goal);
        let mut a_is_start = true;
        loop {
            self.iterations += 1;
            let q_rand = self.sample();
            let new = match self.extend(&mut a, &q_rand) {
                Ext::OutOfChecks => return None,
                Ext::Trapped => None,
                Ext::Advanced(k) | Ext::Reached(k) => Some(k),
            };
            if let Some(k) = new {
                let q_new = a.q[k];
                loop {
                    match self.extend(&mut b, &q_new) {
                        Ext::Advanced(_) => continue,
                        Ext::Trapped => break,
                        Ext::OutOfChecks => return None,
                        Ext::Reached(j) => {
                            let (s, g) = if a_is_start { (&a, k) } else { (&b, j) };
                            let (t, h) = if a_is_start { (&b, j) } else { (&a, k) };
                            let mut path = s.to_root(g);
                            path.reverse();
                            // The meeting configuration is in both trees: once.
                            path.extend(t.to_root(h).into_iter().skip(1));
                            return Some(path);
                        }
                    }
                }
            }
            std::mem::swap(&mut a, &mut b);
            a_is_start = !a_is_start;
        }
    }

    /// Random shortcuts between points on two different segments (module docs).
    fn shortcut(&mut self, mut path: Vec<Joints>) -> Vec<Joints> {
        for _ in 0..SHORTCUT_ATTEMPTS {
            let segs = path.len() - 1;
            if segs < 2 {
                break;
            }
            let i = self.rng.random_range(0..segs);
            let j = self.rng.random_range(0..segs);
            let (i, j) = (i.min(j), i.max(j));
            let (ti, tj): (f64, f64) = (self.rng.random(), self.rng.random());
            if i == j {
                continue;
            }
            let pa = lerp(&path[i], &path[i + 1], ti);
            let pb = lerp(&path[j], &path[j + 1], tj);
            let lever_m = self.req.lever_m;
            let old_m = dist_m(lever_m, &pa, &path[i + 1])
                + (i + 1..j)
                    .map(|k| dist_m(lever_m, &path[k], &path[k + 1]))
                    .sum::<f64>()
                + dist_m(lever_m, &path[j], &pb);
            if dist_m(lever_m, &pa, &pb) >= old_m - 1e-9 {
                continue;
            }
            let mut ok = true;
            for (x, y) in [(path[i], pa), (pa, pb), (pb, path[j + 1])] {
                match self.edge(&x, &y, true) {
                    Verdict::Free => {}
                    Verdict::Blocked => {
                        ok = false;
                        break;
                    }
                    Verdict::OutOfChecks => return path,
                }
            }
            if ok {
                let tail = path.split_off(j + 1);
                path.truncate(i + 1);
                path.push(pa);
                path.push(pb);
                path.extend(tail);
            }
        }
        path
    }

    /// Keeps, from each waypoint, the farthest later one it reaches directly.
    fn prune(&mut self, path: Vec<Joints>) -> Vec<Joints> {
        let mut out = vec![path[0]];
        let mut k = 0;
        while k + 1 < path.len() {
            let mut next = k + 1;
            for j in (k + 2..path.len()).rev() {
                match self.edge(&path[k], &path[j], true) {
                    Verdict::Free => {
                        next = j;
                        break;
                    }
                    Verdict::Blocked => {}
                    Verdict::OutOfChecks => break,
                }
            }
            if path[next] != path[k] {
                out.push(path[next]);
            }
            k = next;
        }
        out
    }
}
