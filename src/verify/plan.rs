//! Choosing one IK solution per target: the cycle's branch, and the configuration on it
//! nearest to the previous one in cycle order.
//!
//! Candidates are the analytic solutions ([`UrIk`]) of every branch, each mapped to its
//! 2π-equivalent inside the joint limits that is nearest to a reference configuration
//! (home for the first target, then the previous target of the cycle). A candidate is
//! feasible when it is free of collision. The cycle branch is, in order of preference:
//! the branch the cell's IK seeds converge to (when they agree), else the branch that
//! serves every cycle target and gives the shortest cycle.

use crate::collision::{CollisionModel, Scratch};
use crate::kinematics::{Branch, IkSolutions, UrIk, limit_equivalents};
use crate::math::{Iso3, Joints};
use crate::model::Cell;
use crate::sim::min_duration_s;

/// The IK of one cell: solver, collision model and the base frame.
pub struct Solver<'a> {
    /// The cell.
    pub cell: &'a Cell,
    /// Its collision model.
    pub col: &'a CollisionModel,
    ik: UrIk,
    base_from_world: Iso3,
}

/// A chosen configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Joint values (rad), inside the limits.
    pub q: Joints,
    /// Its branch (`None` for home, which is given as joints).
    pub branch: Option<Branch>,
}

/// Joint-space distance, the largest per-joint difference (rad).
pub fn joint_dist_rad(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

impl<'a> Solver<'a> {
    /// A solver for a cell and its collision model.
    pub fn new(cell: &'a Cell, col: &'a CollisionModel) -> Result<Self, super::VerifyError> {
        Ok(Self {
            cell,
            col,
            ik: UrIk::new(&cell.robot)?,
            base_from_world: cell.robot.world_from_base.inverse(),
        })
    }

    /// Every analytic solution for a TCP pose in the world.
    pub fn solve(&self, world_from_tcp: &Iso3, q6_hint_rad: f64) -> IkSolutions {
        self.ik.solve_tcp(
            &(self.base_from_world * world_from_tcp),
            &self.cell.tool.flange_from_tcp,
            q6_hint_rad,
        )
    }

    /// The solutions as flange target in the base frame (for the numeric IK).
    pub fn base_from_flange(&self, world_from_tcp: &Iso3) -> Iso3 {
        self.base_from_world * world_from_tcp * self.cell.tool.flange_from_tcp.inverse()
    }

    /// Per branch, the limit-respecting equivalent nearest to `reference` (max-norm),
    /// nearest first.
    pub fn candidates(&self, sols: &IkSolutions, reference: &Joints) -> Vec<Config> {
        let mut out: Vec<(f64, Config)> = Vec::new();
        for s in sols {
            let best = limit_equivalents(&s.q, &self.cell.robot.limits)
                .map(|q| (joint_dist_rad(&q, reference), q))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((d, q)) = best {
                out.push((
                    d,
                    Config {
                        q,
                        branch: Some(s.branch),
                    },
                ));
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out.into_iter().map(|(_, c)| c).collect()
    }

    /// `true` when `q` is free of collision.
    pub fn free(&self, q: &Joints, scratch: &mut Scratch) -> bool {
        !self.col.in_collision(q, scratch)
    }

    /// The feasible configuration for a pose: on `branch` when given (and feasible
    /// there), else the nearest feasible one of any branch.
    pub fn feasible(
        &self,
        world_from_tcp: &Iso3,
        reference: &Joints,
        branch: Option<Branch>,
        any_branch: bool,
        scratch: &mut Scratch,
    ) -> Option<Config> {
        let sols = self.solve(world_from_tcp, reference[5]);
        let cands = self.candidates(&sols, reference);
        if let Some(b) = branch
            && let Some(c) = cands.iter().find(|c| c.branch == Some(b))
            && self.free(&c.q, scratch)
        {
            return Some(*c);
        }
        if !any_branch && branch.is_some() {
            return None;
        }
        cands.into_iter().find(|c| self.free(&c.q, scratch))
    }
}

/// The cycle's configurations: pick approach, pick, and per bin its approach and drop.
#[derive(Clone, Debug, PartialEq)]
pub struct CyclePlan {
    /// The branch every target is on, when one serves them all.
    pub branch: Option<Branch>,
    /// Why that branch: `seeds`, `shortest cycle`, or `none serves every target`.
    pub reason: String,
    /// Pick approach (`None`: no feasible solution).
    pub pick_approach: Option<Config>,
    /// Pick.
    pub pick: Option<Config>,
    /// Per bin: (approach, drop).
    pub bins: Vec<(Option<Config>, Option<Config>)>,
}

impl CyclePlan {
    fn complete(&self) -> bool {
        self.pick_approach.is_some()
            && self.pick.is_some()
            && self.bins.iter().all(|(a, d)| a.is_some() && d.is_some())
    }

    /// Sum of the quintic move durations of every colour's cycle (s), for ranking.
    fn cycle_time_s(&self, cell: &Cell) -> f64 {
        let l = &cell.robot.limits;
        let t = |a: &Config, b: &Config| {
            let d: Joints = std::array::from_fn(|i| b.q[i] - a.q[i]);
            min_duration_s(&d, &l.speed_rad_s, &l.accel_rad_s2, 0.0)
        };
        let (Some(pa), Some(p)) = (&self.pick_approach, &self.pick) else {
            return f64::INFINITY;
        };
        let mut sum = 0.0;
        for (a, d) in &self.bins {
            let (Some(a), Some(d)) = (a, d) else {
                return f64::INFINITY;
            };
            sum += 2.0 * t(pa, p) + t(pa, a) + t(a, d) + t(d, pa);
        }
        sum
    }
}

fn plan_on(
    solver: &Solver,
    targets: &[super::Target],
    branch: Option<Branch>,
    any_branch: bool,
    scratch: &mut Scratch,
) -> CyclePlan {
    let cell = solver.cell;
    let home = cell.targets.home;
    let nominal = |kind: super::TargetKind| {
        targets
            .iter()
            .find(|t| t.kind == kind)
            .map(|t| t.nominal)
            .unwrap_or_else(Iso3::identity)
    };
    let pa = solver.feasible(
        &nominal(super::TargetKind::PickApproach),
        &home,
        branch,
        any_branch,
        scratch,
    );
    let reference = pa.map_or(home, |c| c.q);
    let p = solver
        .feasible(
            &nominal(super::TargetKind::Pick),
            &reference,
            branch.or(pa.and_then(|c| c.branch)),
            true,
            scratch,
        )
        .filter(|c| any_branch || branch.is_none() || c.branch == branch);
    let mut bins = Vec::new();
    for i in 0..cell.bins.len() {
        let a = solver.feasible(
            &nominal(super::TargetKind::DropApproach(i)),
            &reference,
            branch,
            any_branch,
            scratch,
        );
        let d = solver
            .feasible(
                &nominal(super::TargetKind::Drop(i)),
                &a.map_or(reference, |c| c.q),
                branch.or(a.and_then(|c| c.branch)),
                true,
                scratch,
            )
            .filter(|c| any_branch || branch.is_none() || c.branch == branch);
        bins.push((a, d));
    }
    CyclePlan {
        branch,
        reason: String::new(),
        pick_approach: pa,
        pick: p,
        bins,
    }
}

/// The cycle plan: on `forced` (the seeds' branch) when it serves every target, else on
/// the branch with the shortest cycle, else target by target on any branch.
pub fn plan_cycle(
    solver: &Solver,
    targets: &[super::Target],
    forced: Option<Branch>,
    scratch: &mut Scratch,
) -> CyclePlan {
    if let Some(b) = forced {
        let mut p = plan_on(solver, targets, Some(b), false, scratch);
        if p.complete() {
            p.reason = "the branch the cell's IK seeds converge to".into();
            return p;
        }
    }
    let mut best: Option<(f64, CyclePlan)> = None;
    for b in Branch::ALL {
        let p = plan_on(solver, targets, Some(b), false, scratch);
        if p.complete() {
            let t = p.cycle_time_s(solver.cell);
            if best.as_ref().is_none_or(|(bt, _)| t < *bt) {
                best = Some((t, p));
            }
        }
    }
    if let Some((_, mut p)) = best {
        p.reason = "the branch with the shortest cycle that serves every target".into();
        return p;
    }
    let mut p = plan_on(solver, targets, None, true, scratch);
    p.branch = None;
    p.reason = "no single branch serves every target".into();
    p
}
