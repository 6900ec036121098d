//! The certified cycle: the configurations ([`super::config`]), one timed, certified
//! trajectory per move and the blends through the pick approach: what `verify` reports,
//! what its `--gltf` animation plays, and what the simulation executes (with its vision
//! corrections: [`CyclePlan::retarget`], [`CyclePlan::retarget_blend`]).
//!
//! ## A move
//! 1. **Direct** when the straight joint-space segment is clear: a point-to-point move
//!    with the cell's profile ([`MotionProfile`](crate::model::MotionProfile):
//!    time-optimal by default, or the 3-4-5 quintic). A time-synchronised time-optimal move leaves the straight segment by at
//!    most [`Trajectory::max_deviation_rad`] per joint, so it is certified on the
//!    segment with that allowance ([`certify_polyline_within`]); when the allowance
//!    does not fit, the move is re-timed on the straight line
//!    ([`Synchronisation::Straight`](super::profile::Synchronisation::Straight), zero
//!    deviation) and certified again.
//! 2. **Planned** when the direct segment is blocked: RRT-Connect in joint space
//!    ([`super::planner`]) with the cell's budget (`[motion] plan_budget_ms`) and a
//!    fixed seed per move, so the same cell gives the same path. The path is timed
//!    with blends ([`PathTrajectory::new`]: the arm does not stop at the waypoints) and
//!    certified on its polyline with the blends' deviation allowance; if that does not
//!    fit, it stops at the waypoints ([`PathTrajectory::with_stops`]), and where a
//!    segment of that leaves the polyline (time-synchronised) beyond its allowance,
//!    every segment is straight ([`PathTrajectory::with_straight_stops`]), certified
//!    on the polyline itself.
//! 3. **Blocked** when the planner finds no path within the budget: the direct move is
//!    kept (so the cycle can still be timed) with its failing certificate, the
//!    blocking bodies and the budget spent.
//!
//! A move and its reverse share their geometry: the reverse of a planned path is the
//! same path backwards, so each pair is planned once.
//!
//! The blends through the pick approach are built by [`super::blend`].

use crate::collision::{CollisionModel, Scratch};
use crate::kinematics::Branch;
use crate::math::Joints;
use crate::model::GripperKind;

use super::blend::{CycleBlend, PICK_SIDE_OVERLAP, RejectedBlend, blends};
use super::carry::Load;
use super::config::{CycleConfigs, CycleTargets, choose_configs, seed_branch};
use super::id::{MoveId, TargetId};
use super::ik::CellIk;
use super::moves::{CycleMove, MoveMethod, Timing};
use super::path::{
    CheckSpec, PathAt, SegmentCheck, certify_polyline_within, certify_polyline_within_or_fail,
    certify_timed_or_fail, lever_arms_m, segment_free,
};
use super::planner::{PlanBudget, PlanOutcome, PlanRequest, plan};
use super::profile::{PathTrajectory, Trajectory};

/// Seed of the planner's random numbers for the `k`-th distinct move of a cycle.
pub const PLAN_SEED: u64 = 0x9e37_79b9;

/// One leg of a cycle as planned and certified: a move, or a blend through the pick
/// approach.
#[derive(Clone, Copy, Debug)]
pub struct Leg<'a> {
    /// Where it starts.
    pub from: &'a TargetId,
    /// Where it ends.
    pub to: &'a TargetId,
    /// The timed trajectory its certificate is for.
    pub trajectory: &'a Trajectory,
}

impl<'a> Leg<'a> {
    fn of_blend(b: &'a CycleBlend) -> Self {
        Self {
            from: &b.from,
            to: &b.to,
            trajectory: &b.trajectory,
        }
    }
}

/// The cycle: configurations and moves, certified.
#[derive(Clone, Debug, PartialEq)]
pub struct CyclePlan {
    /// The chosen configurations.
    pub configs: CycleConfigs,
    /// Every move of the cycle ([`CycleConfigs::moves`] order).
    pub moves: Vec<CycleMove>,
    /// Lever arms of the path-check bound (m).
    pub lever_m: [f64; 6],
    /// The timing it was built with.
    pub timing: Timing,
    /// The certified blends through the pick approach (module docs): per bin, the lift
    /// into the transfer and the return into the descent, where they certify.
    pub blends: Vec<CycleBlend>,
    /// The blends tried that did not certify (the cycle stops at the pick approach
    /// there).
    pub rejected_blends: Vec<RejectedBlend>,
    /// Every move was planned (`false`: [`CyclePlan::with_configs`] was told to stop
    /// after a move, and the moves after it and the blends are missing).
    pub complete: bool,
}

impl CyclePlan {
    /// Chooses the configurations and plans, times and certifies every move of the
    /// cycle. `forced`: the branch the seeds agree on, preferred when it serves every
    /// target.
    pub fn new(ik: &CellIk, forced: Option<Branch>, scratch: &mut Scratch) -> Self {
        let configs = Self::configs(ik, forced, scratch);
        Self::with_configs(ik, configs, scratch, &[], &mut |_| true)
    }

    /// The configurations [`CyclePlan::new`] plans the moves between.
    pub fn configs(ik: &CellIk, forced: Option<Branch>, scratch: &mut Scratch) -> CycleConfigs {
        let cell = ik.cell();
        let col = ik.col();
        let t = &cell.thresholds;
        let lever_m = lever_arms_m(col);
        let timing = Timing::of_cell(cell);
        let margin_m = t
            .clearance_m
            .max(t.self_clearance_m)
            .max(0.5 * t.path_check_step_m);
        let duration = |a: &Joints, b: &Joints| timing.duration_s(a, b);
        let mut path_scratch = Scratch::default();
        let mut clear = |a: &Joints, b: &Joints| {
            segment_free(
                col,
                &lever_m,
                a,
                b,
                margin_m,
                t.path_check_step_m,
                &mut path_scratch,
            )
        };
        choose_configs(
            ik,
            &CycleTargets::of_cell(cell),
            forced,
            &duration,
            &mut clear,
            scratch,
        )
    }

    /// Plans, times and certifies every move between `configs` (and the blends), as
    /// [`CyclePlan::new`] does; after each move, `keep_going` sees it, and when it says
    /// `false` the plan stops there ([`CyclePlan::complete`] `false`): a fix candidate
    /// rejected at its first new failure plans no further. The moves in `first` are
    /// planned first (each after the earlier move it is the reverse of): where a
    /// candidate fails is found sooner. Each move is planned from the moves before it in
    /// the cycle's order only, so the order changes no move.
    pub fn with_configs(
        ik: &CellIk,
        configs: CycleConfigs,
        scratch: &mut Scratch,
        first: &[MoveId],
        keep_going: &mut dyn FnMut(&CycleMove) -> bool,
    ) -> Self {
        let cell = ik.cell();
        let col = ik.col();
        let lever_m = lever_arms_m(col);
        let timing = Timing::of_cell(cell);
        let carry = ik.carry();
        let list = configs.moves(cell);
        let reverse_of = |k: usize| {
            list[..k]
                .iter()
                .position(|(m, _, _)| m.from == list[k].0.to && m.to == list[k].0.from)
        };
        let mut order: Vec<usize> = Vec::new();
        for k in (0..list.len()).filter(|&k| first.contains(&list[k].0)) {
            for j in reverse_of(k).into_iter().chain([k]) {
                if !order.contains(&j) {
                    order.push(j);
                }
            }
        }
        let rest: Vec<usize> = (0..list.len()).filter(|k| !order.contains(k)).collect();
        order.extend(rest);
        let mut planned: Vec<Option<CycleMove>> = (0..list.len()).map(|_| None).collect();
        let mut complete = true;
        for k in order {
            let (id, a, b) = list[k].clone();
            let load = Load::of(&id.from, &id.to);
            let g = match carry.model(load) {
                Some((col, lever_m)) => Geometry { col, lever_m },
                None => Geometry {
                    col,
                    lever_m: &lever_m,
                },
            };
            // The reverse of a move already planned: the same path backwards, certified
            // with this move's load; planned afresh when that load does not pass on it.
            let reverse = reverse_of(k)
                .and_then(|j| planned[j].as_ref())
                .and_then(|m| {
                    let same = Load::of(&m.from, &m.to) == load;
                    let r = reversed(m, &timing, ik, g, same, scratch);
                    (same || r.certified()).then_some(r)
                });
            let mut m =
                reverse.unwrap_or_else(|| plan_move(ik, g, &timing, id, (&a, &b), k, scratch));
            if load == Load::Lift && !matches!(m.method, MoveMethod::Blocked { .. }) {
                m.cert = carry.certify_lift(cell, &timing, &m.trajectory, m.cert, scratch);
            }
            let go_on = keep_going(&m);
            planned[k] = Some(m);
            if !go_on {
                complete = false;
                break;
            }
        }
        let moves: Vec<CycleMove> = planned.into_iter().flatten().collect();
        let (blends, rejected_blends) = if !complete {
            (Vec::new(), Vec::new())
        } else if cell.tool.gripper.kind == GripperKind::Vacuum {
            blends(ik, &moves, &timing, scratch)
        } else {
            (Vec::new(), Vec::new())
        };
        Self {
            configs,
            moves,
            lever_m,
            timing,
            blends,
            rejected_blends,
            complete,
        }
    }

    /// The legs of the steady-state cycle through bin `bin`'s drop, from the pick back
    /// to it: the two blends through the pick approach when both are certified, else the
    /// four moves pick → pick approach → drop → pick approach → pick. `None` when a move
    /// of it is missing.
    pub fn bin_loop(&self, bin: &str) -> Option<Vec<Leg<'_>>> {
        let (pa, pick) = (&TargetId::PickApproach, &TargetId::Pick);
        let drop = &TargetId::BinDrop(bin.to_string());
        if let (Some(out), Some(back)) = (self.blend(pick, drop), self.blend(drop, pick)) {
            return Some(vec![Leg::of_blend(out), Leg::of_blend(back)]);
        }
        [(pick, pa), (pa, drop), (drop, pa), (pa, pick)]
            .iter()
            .map(|(a, b)| {
                self.find(a, b).map(|m| Leg {
                    from: &m.from,
                    to: &m.to,
                    trajectory: &m.trajectory,
                })
            })
            .collect()
    }

    /// The certified blend `from -> to` through the pick approach, if there is one.
    pub fn blend(&self, from: &TargetId, to: &TargetId) -> Option<&CycleBlend> {
        self.blends.iter().find(|b| &b.from == from && &b.to == to)
    }

    /// The trajectory that executes `blend` through `waypoints` (start, via, goal)
    /// instead of its own (the simulation's corrections): the certified trajectory for
    /// its own waypoints, else the same overlapped timing re-fitted between the new
    /// ones, with at most the certified overlap.
    pub fn retarget_blend(&self, blend: &CycleBlend, waypoints: &[Joints; 3]) -> Trajectory {
        let Trajectory::Path(p) = &blend.trajectory else {
            return blend.trajectory.clone();
        };
        let same = |a: &Joints, b: &Joints| (0..6).all(|i| (a[i] - b[i]).abs() <= 1e-12);
        if p.waypoints().iter().zip(waypoints).all(|(a, b)| same(a, b)) {
            return blend.trajectory.clone();
        }
        let pick_side = if blend.carrying {
            self.timing.duration_s(&waypoints[0], &waypoints[1])
        } else {
            self.timing.duration_s(&waypoints[1], &waypoints[2])
        };
        let cap_s = blend.overlap_s.min(PICK_SIDE_OVERLAP * pick_side);
        match PathTrajectory::overlapped(waypoints, &self.timing.limits, &[cap_s]) {
            Ok(p) => Trajectory::Path(p),
            Err(_) => blend.trajectory.clone(),
        }
    }

    /// Whether `tr`, executed for the move or blend `from -> to`, is collision-free with
    /// the cell's margins, with the geometry its load needs (the part on the tool from
    /// the pick to a drop, a lift's bottom slab as [`Carry::lift_passes`] leaves it):
    /// the check the simulation holds its corrected moves to before it uses them. A
    /// verdict: each check stops at its first failing sample.
    ///
    /// [`Carry::lift_passes`]: super::carry::Carry::lift_passes
    pub fn executes_clear(
        &self,
        ik: &CellIk,
        from: &TargetId,
        to: &TargetId,
        tr: &Trajectory,
        scratch: &mut Scratch,
    ) -> bool {
        let load = Load::of(from, to);
        if load == Load::Lift {
            return ik.carry().lift_passes(ik.cell(), &self.timing, tr, scratch);
        }
        let (col, lever_m) = ik.carry().model(load).unwrap_or((ik.col(), &self.lever_m));
        let waypoints: Vec<Joints> = match tr {
            Trajectory::Path(p) => p.waypoints().to_vec(),
            _ => vec![tr.start(), tr.goal()],
        };
        let g = Geometry { col, lever_m };
        trajectory_passes(ik, g, &self.timing, &waypoints, tr, scratch)
    }

    /// [`CyclePlan::new`] preferring the branch the cell's seeds agree on
    /// ([`seed_branch`]): the plan `verify` certifies.
    pub fn for_cell(ik: &CellIk, scratch: &mut Scratch) -> Self {
        Self::new(ik, seed_branch(ik), scratch)
    }

    /// The move `from -> to`.
    pub fn find(&self, from: &TargetId, to: &TargetId) -> Option<&CycleMove> {
        self.moves.iter().find(|m| &m.from == from && &m.to == to)
    }

    /// The trajectory that executes `mv` from `start` to `goal` instead of its own
    /// endpoints (the simulation's corrections of the certified configurations): the
    /// certified trajectory itself when the endpoints are its own, else the same method
    /// (the straight segment, or the planned path with its ends moved) re-timed.
    pub fn retarget(&self, mv: &CycleMove, start: &Joints, goal: &Joints) -> Trajectory {
        let same = |a: &Joints, b: &Joints| (0..6).all(|i| (a[i] - b[i]).abs() <= 1e-12);
        if same(start, &mv.trajectory.start()) && same(goal, &mv.trajectory.goal()) {
            return mv.trajectory.clone();
        }
        match &mv.method {
            MoveMethod::Planned { waypoints, blended } => {
                let mut w = waypoints.clone();
                let n = w.len();
                w[0] = *start;
                w[n - 1] = *goal;
                let tr = self.timing.path(&w, *blended);
                // A path certified at rest on its polyline stays on it.
                let on_polyline =
                    matches!(&mv.trajectory, Trajectory::Path(p) if p.is_straight_stops());
                if on_polyline && tr.max_deviation_rad().iter().any(|d| *d != 0.0) {
                    self.timing.straight_path(&w)
                } else {
                    tr
                }
            }
            _ => match &mv.trajectory {
                Trajectory::Ptp(p) if !p.is_straight() => self.timing.ptp(start, goal),
                Trajectory::Ptp(_) => self.timing.straight(start, goal),
                _ => self.timing.ptp(start, goal),
            },
        }
    }
}

/// The geometry a move is certified and planned with: the cell's own model, or the
/// tool holding the part ([`super::carry`]).
#[derive(Clone, Copy)]
struct Geometry<'g> {
    col: &'g CollisionModel,
    lever_m: &'g [f64; 6],
}

fn certify(
    ik: &CellIk,
    g: Geometry,
    waypoints: &[Joints],
    deviation_rad: &Joints,
    scratch: &mut Scratch,
) -> SegmentCheck {
    let t = &ik.cell().thresholds;
    certify_polyline_within(
        g.col,
        g.lever_m,
        waypoints,
        deviation_rad,
        t.clearance_m,
        t.self_clearance_m,
        t.path_check_step_m,
        scratch,
    )
}

/// The certificate of a trajectory that follows `waypoints` within its
/// [`Trajectory::max_deviation_rad`]: on the polyline with the deviation allowance, or,
/// when that allowance does not fit, on the timed trajectory itself
/// ([`certify_timed`](super::path::certify_timed): samples in time, no allowance needed).
fn certify_trajectory(
    ik: &CellIk,
    g: Geometry,
    timing: &Timing,
    waypoints: &[Joints],
    tr: &Trajectory,
    scratch: &mut Scratch,
) -> SegmentCheck {
    let dev = tr.max_deviation_rad();
    if dev.iter().all(|d| *d == 0.0) {
        return certify(ik, g, waypoints, &dev, scratch);
    }
    // Verdicts first (each stops at its first failing check); the full failing
    // certificate of the polyline only when both fail.
    let spec = CheckSpec::of_cell(&ik.cell().thresholds);
    if let Some(cert) =
        certify_polyline_within_or_fail(g.col, g.lever_m, waypoints, &dev, spec, scratch)
    {
        return cert;
    }
    certify_timed_or_fail(
        g.col,
        g.lever_m,
        |t_s| tr.sample(t_s).q,
        tr.duration_s(),
        // The move's own peak speeds (rounding allowance 1e-9): a synchronised move's
        // slower joints need fewer checks than their limits would ask.
        &tr.speed_bound_rad_s(&timing.limits)
            .map(|v| v * (1.0 + 1e-9)),
        spec,
        scratch,
    )
    .unwrap_or_else(|| certify(ik, g, waypoints, &dev, scratch))
}

/// [`certify_trajectory`]'s verdict, each check stopped at its first failing sample
/// (no failing certificate is measured).
fn trajectory_passes(
    ik: &CellIk,
    g: Geometry,
    timing: &Timing,
    waypoints: &[Joints],
    tr: &Trajectory,
    scratch: &mut Scratch,
) -> bool {
    let dev = tr.max_deviation_rad();
    let spec = CheckSpec::of_cell(&ik.cell().thresholds);
    if certify_polyline_within_or_fail(g.col, g.lever_m, waypoints, &dev, spec, scratch).is_some() {
        return true;
    }
    dev.iter().any(|d| *d != 0.0)
        && certify_timed_or_fail(
            g.col,
            g.lever_m,
            |t_s| tr.sample(t_s).q,
            tr.duration_s(),
            &tr.speed_bound_rad_s(&timing.limits)
                .map(|v| v * (1.0 + 1e-9)),
            spec,
            scratch,
        )
        .is_some()
}

/// A timed, certified point-to-point move on the straight segment `a → b`: the
/// profile's move when its deviation fits, else the straight-line timing.
fn direct(
    ik: &CellIk,
    g: Geometry,
    timing: &Timing,
    a: &Joints,
    b: &Joints,
    scratch: &mut Scratch,
) -> (Trajectory, SegmentCheck) {
    let tr = timing.ptp(a, b);
    let cert = certify_trajectory(ik, g, timing, &[*a, *b], &tr, scratch);
    if cert.passes() || tr.max_deviation_rad().iter().all(|d| *d == 0.0) {
        return (tr, cert);
    }
    let tr = timing.straight(a, b);
    let cert = certify(ik, g, &[*a, *b], &[0.0; 6], scratch);
    (tr, cert)
}

fn plan_move(
    ik: &CellIk,
    g: Geometry,
    timing: &Timing,
    MoveId { from, to }: MoveId,
    (a, b): (&Joints, &Joints),
    k: usize,
    scratch: &mut Scratch,
) -> CycleMove {
    let cell = ik.cell();
    let t = &cell.thresholds;
    let (tr, cert) = direct(ik, g, timing, a, b, scratch);
    let mut mv = CycleMove {
        from,
        to,
        method: MoveMethod::Direct,
        limiting: timing.limiting(&tr),
        trajectory: tr,
        avoided: cert.blocking.clone(),
        cert,
    };
    if mv.cert.passes() {
        mv.avoided.clear();
        return mv;
    }
    let base_m = t.clearance_m.max(t.self_clearance_m);
    let budget = PlanBudget {
        budget_ms: cell.motion.plan_budget_ms as f64,
    };
    let request = |clearance_m: f64, seed: u64| PlanRequest {
        col: g.col,
        lever_m: g.lever_m,
        limits: &cell.robot.limits,
        start: *a,
        goal: *b,
        clearance_m,
        step_m: t.path_check_step_m,
        budget,
        seed,
    };
    let seed = PLAN_SEED.wrapping_add(k as u64);
    match plan(&request(base_m, seed), scratch) {
        PlanOutcome::Direct => mv,
        PlanOutcome::Planned {
            waypoints, avoided, ..
        } => {
            let (tr, cert, blended) = timed_path(ik, g, timing, &waypoints, scratch);
            mv.limiting = timing.limiting(&tr);
            mv.trajectory = tr;
            mv.cert = cert;
            mv.method = MoveMethod::Planned { waypoints, blended };
            mv.avoided = avoided;
            mv
        }
        PlanOutcome::NoPath {
            blocking,
            budget_ms,
            reason,
            ..
        } => {
            mv.method = MoveMethod::Blocked { budget_ms, reason };
            if !blocking.is_empty() {
                mv.avoided = blocking;
            }
            mv
        }
    }
}

/// The blended timing of a planned path when its certificate with the blends'
/// allowance passes, else the timing with stops; when a segment of that leaves the
/// polyline (time-synchronised joints) and its allowance does not fit, every segment
/// straight in joint space, certified on the polyline itself (the planner kept the
/// required clearance there).
fn timed_path(
    ik: &CellIk,
    g: Geometry,
    timing: &Timing,
    waypoints: &[Joints],
    scratch: &mut Scratch,
) -> (Trajectory, SegmentCheck, bool) {
    let blended = |t: &Trajectory| matches!(t, Trajectory::Path(p) if p.is_blended());
    let mut tr = timing.path(waypoints, true);
    let mut cert = certify_trajectory(ik, g, timing, waypoints, &tr, scratch);
    if !cert.passes() && blended(&tr) {
        tr = timing.path(waypoints, false);
        cert = certify_trajectory(ik, g, timing, waypoints, &tr, scratch);
    }
    if !cert.passes() && tr.max_deviation_rad().iter().any(|d| *d != 0.0) {
        tr = timing.straight_path(waypoints);
        cert = certify(ik, g, waypoints, &[0.0; 6], scratch);
    }
    let b = blended(&tr);
    (tr, cert, b)
}

/// The certificate of the reverse of a passing direct move, from the forward one: the
/// same straight segment checked at the same density with the same allowance, so the
/// same continuous path is certified; locations mirrored (`s → 1 − s`). `None` unless
/// the forward certificate passes on the segment (not the timed fallback) and the
/// reverse profile leaves the segment by exactly as much (so `direct` would keep it
/// too). A passing certificate has no contacts and no blocking bodies to reorder; where
/// the minimum clearance is reached over a stretch, the location given is the forward
/// first one, mirrored.
fn mirrored(
    cert: &SegmentCheck,
    forward: &Trajectory,
    reverse: &Trajectory,
) -> Option<SegmentCheck> {
    let on_segment = |at: &PathAt| matches!(at, PathAt::Segment { index: 0, .. });
    let same_profile = matches!(
        (forward, reverse),
        (Trajectory::Ptp(_), Trajectory::Ptp(_)) | (Trajectory::Quintic(_), Trajectory::Quintic(_))
    );
    if !cert.passes()
        || !same_profile
        || forward.max_deviation_rad() != reverse.max_deviation_rad()
        || cert.min_clearance.is_some_and(|c| !on_segment(&c.at))
        || cert.min_self_clearance.is_some_and(|c| !on_segment(&c.at))
    {
        return None;
    }
    let flip = |at: PathAt| match at {
        PathAt::Segment { index, s } => PathAt::Segment { index, s: 1.0 - s },
        t => t,
    };
    let mut out = cert.clone();
    if let Some(c) = &mut out.min_clearance {
        c.at = flip(c.at);
    }
    if let Some(c) = &mut out.min_self_clearance {
        c.at = flip(c.at);
    }
    Some(out)
}

/// The reverse of a move: the same geometry backwards, re-timed (rest-to-rest profiles
/// are symmetric, so the certificate is the same path's).
fn reversed(
    m: &CycleMove,
    timing: &Timing,
    ik: &CellIk,
    g: Geometry,
    same_geometry: bool,
    scratch: &mut Scratch,
) -> CycleMove {
    let (a, b) = (m.trajectory.goal(), m.trajectory.start());
    let (method, trajectory, cert) = match &m.method {
        MoveMethod::Planned { waypoints, .. } => {
            let w: Vec<Joints> = waypoints.iter().rev().copied().collect();
            let (tr, cert, blended) = timed_path(ik, g, timing, &w, scratch);
            (
                MoveMethod::Planned {
                    waypoints: w,
                    blended,
                },
                tr,
                cert,
            )
        }
        other => {
            let tr = timing.ptp(&a, &b);
            match mirrored(&m.cert, &m.trajectory, &tr).filter(|_| same_geometry) {
                Some(cert) => (other.clone(), tr, cert),
                None => {
                    let (tr, cert) = direct(ik, g, timing, &a, &b, scratch);
                    (other.clone(), tr, cert)
                }
            }
        }
    };
    CycleMove {
        from: m.to.clone(),
        to: m.from.clone(),
        method,
        limiting: timing.limiting(&trajectory),
        trajectory,
        cert,
        avoided: m.avoided.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Joints, b: &Joints) -> bool {
        (0..6).all(|i| (a[i] - b[i]).abs() <= 1e-12)
    }

    #[test]
    fn retarget_keeps_the_certified_trajectory_and_moves_only_the_ends() {
        let cell = crate::spec::default_cell();
        let ik = CellIk::new(&cell).unwrap();
        let mut scratch = Scratch::default();
        let plan = CyclePlan::for_cell(&ik, &mut scratch);
        let mv = plan
            .find(&TargetId::PickApproach, &TargetId::BinDrop("red".into()))
            .unwrap();
        let (a, b) = (mv.trajectory.start(), mv.trajectory.goal());
        // Its own endpoints: the certified trajectory itself, bit for bit.
        assert_eq!(plan.retarget(mv, &a, &b), mv.trajectory);
        // A vision correction of a few millimetres: the same profile between the new
        // ends, as fast as the limits allow.
        let b2: Joints = std::array::from_fn(|i| b[i] + if i == 0 { 0.004 } else { -0.002 });
        let tr = plan.retarget(mv, &a, &b2);
        assert!(close(&tr.start(), &a) && close(&tr.goal(), &b2));
        assert!(close(&tr.sample(tr.duration_s()).q, &b2));
        let expect = match &mv.trajectory {
            Trajectory::Ptp(p) if p.is_straight() => plan.timing.straight(&a, &b2),
            _ => plan.timing.ptp(&a, &b2),
        };
        assert_eq!(tr, expect);
        // 4 mm of base turn at the end changes the 1.3 s transfer by well under 0.05 s.
        assert!(tr != mv.trajectory);
        assert!((tr.duration_s() - mv.duration_s()).abs() < 0.05);
    }

    #[test]
    fn the_default_cycle_blends_through_the_pick_approach_within_the_limits() {
        let cell = crate::spec::default_cell();
        let ik = CellIk::new(&cell).unwrap();
        let mut scratch = Scratch::default();
        let plan = CyclePlan::for_cell(&ik, &mut scratch);
        let l = plan.timing.limits;
        // Per bin: the lift into the transfer (with the carried cube) and the return
        // into the descent, each certified, faster than stopping by its overlap.
        assert_eq!(plan.blends.len(), 2 * cell.bins.len(), "{:?}", plan.blends);
        for b in &plan.blends {
            assert!(b.cert.passes(), "{}", b.id());
            assert_eq!(b.carrying, b.from == TargetId::Pick);
            let (first, second) = (
                plan.find(&b.from, &b.via).unwrap(),
                plan.find(&b.via, &b.to).unwrap(),
            );
            let stops = first.duration_s() + second.duration_s();
            assert!((b.stop_and_go_s - stops).abs() < 1e-12);
            assert!(b.overlap_s > 0.0, "{}", b.id());
            assert!((b.duration_s() - (stops - b.overlap_s)).abs() < 1e-9);
            // At most half the vertical pick move overlaps the transfer.
            let pick_side = if b.carrying { first } else { second };
            assert!(b.overlap_s <= PICK_SIDE_OVERLAP * pick_side.duration_s() + 1e-12);
            // Sampled every 0.5 ms: every joint within its speed and acceleration
            // limit, and the ends exactly the certified configurations, at rest.
            let n = (b.duration_s() / 5e-4).ceil() as usize;
            for k in 0..=n {
                let s = b.trajectory.sample(b.duration_s() * k as f64 / n as f64);
                for i in 0..6 {
                    assert!(
                        s.qd[i].abs() <= l.speed_rad_s[i] * (1.0 + 1e-9),
                        "{}",
                        b.id()
                    );
                    assert!(
                        s.qdd[i].abs() <= l.accel_rad_s2[i] * (1.0 + 1e-9),
                        "{}",
                        b.id()
                    );
                }
            }
            assert!(close(&b.trajectory.start(), &first.trajectory.start()));
            assert!(close(&b.trajectory.goal(), &second.trajectory.goal()));
            // Its own waypoints give the certified trajectory back.
            let w = [
                first.trajectory.start(),
                first.trajectory.goal(),
                second.trajectory.goal(),
            ];
            assert_eq!(plan.retarget_blend(b, &w), b.trajectory);
        }
    }

    #[test]
    fn the_rg2_stops_at_the_pick_approach() {
        // The gripper's kind alone decides whether blends are built.
        let mut cell = crate::spec::default_cell();
        cell.tool.gripper.kind = crate::model::GripperKind::Rg2;
        let ik = CellIk::new(&cell).unwrap();
        let plan = CyclePlan::for_cell(&ik, &mut Scratch::default());
        assert!(plan.blends.is_empty());
    }

    #[test]
    fn retarget_of_a_planned_move_keeps_its_interior_waypoints() {
        let wall = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/motion/guard_wall.toml");
        let cell = crate::spec::load_cell_file(&wall).unwrap();
        let ik = CellIk::new(&cell).unwrap();
        let mut scratch = Scratch::default();
        let plan = CyclePlan::for_cell(&ik, &mut scratch);
        let mv = plan
            .moves
            .iter()
            .find(|m| matches!(m.method, MoveMethod::Planned { .. }))
            .expect("the guard wall makes one move planned");
        let MoveMethod::Planned { waypoints, .. } = &mv.method else {
            unreachable!()
        };
        let start: Joints = std::array::from_fn(|i| waypoints[0][i] + 0.003);
        let goal: Joints = std::array::from_fn(|i| waypoints[waypoints.len() - 1][i] - 0.003);
        let tr = plan.retarget(mv, &start, &goal);
        let Trajectory::Path(p) = &tr else {
            panic!("a planned move stays a path: {tr:?}")
        };
        let w = p.waypoints();
        assert_eq!(w.len(), waypoints.len());
        assert!(close(&w[0], &start) && close(&w[w.len() - 1], &goal));
        for (x, y) in w[1..w.len() - 1]
            .iter()
            .zip(&waypoints[1..waypoints.len() - 1])
        {
            assert_eq!(x, y, "interior waypoints are the certified ones");
        }
        assert!(close(&tr.sample(tr.duration_s()).q, &goal));
    }
}
