//! The cell's IK seeds (`targets.seeds`): where the seed project's numeric IK (BFGS on
//! the `ikunc` cost, [`ik_bfgs`]) goes from each.
//!
//! A seed passes when BFGS converges, inside the joint limits, onto the same branch as
//! the analytic solution nearest to the seed (so the seed means what it looks like),
//! and every seed lands on one branch (checked by the branch check). A seed fails when
//! BFGS stops on a local minimum or without progress (the seed's q0 = 0 problem), winds
//! a joint past its limits, or lands on another branch than the nearest analytic one.
//! Seeds are certified input like any other: a cell that ships a seed its controller
//! would follow into the wrong configuration does not pass.

use serde::{Deserialize, Serialize};

use crate::kinematics::{BfgsSettings, Branch, StopReason, ik_bfgs, nearest_solution};
use crate::math::Joints;
use crate::model::Cell;

use super::super::limits::wound_angle;
use super::super::{CheckKind, Finding, Outcome, Subject};
use super::{Context, Stage};
use crate::motion::{CellIk, landed_branch, seed_pose_world};

/// Where one seed went.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedResult {
    /// Target name (`pick` or a bin id).
    pub name: String,
    /// The seed (rad).
    pub seed_rad: Joints,
    /// Whether BFGS converged.
    pub converged: bool,
    /// Why it stopped (`converged`, `local minimum`, `no progress`, `max iterations`).
    pub stop: String,
    /// Iterations used.
    pub iterations: usize,
    /// Final position error (m).
    pub pos_err_m: f64,
    /// Final rotation error (rad).
    pub rot_err_rad: f64,
    /// Where it stopped (rad).
    pub q_rad: Joints,
    /// The branch it landed on, when it converged onto an analytic solution.
    pub landed_branch: Option<Branch>,
    /// The branch of the analytic solution nearest to the seed.
    pub nearest_branch: Option<Branch>,
    /// That solution (rad), the seed to use instead.
    pub nearest_q_rad: Option<Joints>,
    /// Whether the result is inside the joint limits.
    pub within_limits: bool,
}

fn stop_name(r: StopReason) -> &'static str {
    match r {
        StopReason::Converged => "converged",
        StopReason::LocalMinimum => "local minimum",
        StopReason::NoProgress => "no progress",
        StopReason::MaxIterations => "max iterations",
    }
}

fn fmt_q(q: &Joints) -> String {
    let v: Vec<String> = q.iter().map(|x| format!("{x:.3}")).collect();
    format!("[{}]", v.join(", "))
}

pub(super) const STAGE: Stage = Stage { name: "seeds", run };

fn run(cx: &mut Context) -> Vec<Finding> {
    let (seeds, findings, shared, memos) = check_seeds_with(&cx.solver, &cx.seed_memo);
    cx.seed_memo = memos;
    cx.ev.seeds = seeds;
    cx.seed_branch = Some(shared);
    findings
}

/// The failure of seed `name` converging to `q` outside the joint limits.
fn outside_limits(cell: &Cell, name: &str, q: &Joints, instead: &str) -> Finding {
    let (_, j) = cell.robot.limits.slack_rad(q);
    let (lo, hi) = (
        cell.robot.limits.lower_rad[j],
        cell.robot.limits.upper_rad[j],
    );
    let at = wound_angle(q[j], lo, hi);
    Finding::new(
        CheckKind::Seed,
        Subject::Seed(name.to_string()),
        Outcome::Fail,
        format!(
            "seed '{name}' converges outside the joint limits: joint {} at {at}, outside its limits {:.1}°…{:.1}°{instead}",
            j + 1,
            lo.to_degrees(),
            hi.to_degrees()
        ),
    )
    .binding(format!(
        "joint {} at {at}, limits {:.1}°…{:.1}°",
        j + 1,
        lo.to_degrees(),
        hi.to_degrees()
    ))
}

/// One seed's result and finding with the flange target (base frame) it was run for:
/// a fix candidate whose move leaves that target where it was reuses them
/// ([`Context::reuse_seeds`](super::Context::reuse_seeds)).
#[derive(Clone, Debug)]
pub struct SeedMemo {
    target: crate::math::Iso3,
    seed: Joints,
    result: SeedResult,
    finding: Finding,
}

/// Runs every seed. Returns the results, the findings, and the branch all converged
/// seeds share (`None` when there are no seeds or they disagree).
pub fn check_seeds(solver: &CellIk) -> (Vec<SeedResult>, Vec<Finding>, Option<Branch>) {
    let (results, findings, shared, _) = check_seeds_with(solver, &[]);
    (results, findings, shared)
}

/// [`check_seeds`], reusing the `memo` entry of a seed whose flange target is the same
/// to the bit (the same inputs give the same result), and returning every seed's memo.
pub fn check_seeds_with(
    solver: &CellIk,
    memo: &[SeedMemo],
) -> (Vec<SeedResult>, Vec<Finding>, Option<Branch>, Vec<SeedMemo>) {
    let cell: &Cell = solver.cell();
    let mut results = Vec::new();
    let mut findings = Vec::new();
    let mut memos = Vec::new();
    for (name, seed) in &cell.targets.seeds {
        let Some(pose) = seed_pose_world(cell, name) else {
            continue;
        };
        let subject = Subject::Seed(name.to_string());
        let target = solver.base_from_flange(&pose);
        if let Some(m) = memo.iter().find(|m| {
            m.result.name == *name
                && m.seed == *seed
                && m.target.to_homogeneous() == target.to_homogeneous()
        }) {
            findings.push(m.finding.clone());
            results.push(m.result.clone());
            memos.push(m.clone());
            continue;
        }
        let res = ik_bfgs(&cell.robot, &target, seed, &BfgsSettings::default());
        let sols = solver.solve(&pose, seed[5]);
        let near = nearest_solution(&sols, &cell.robot.limits, seed, &[1.0; 6]);
        let landed = if res.converged {
            landed_branch(&sols, &res.q)
        } else {
            None
        };
        let within = cell.robot.limits.contains(&res.q);
        let r = SeedResult {
            name: name.clone(),
            seed_rad: *seed,
            converged: res.converged,
            stop: stop_name(res.reason).into(),
            iterations: res.iterations,
            pos_err_m: res.pos_err_m,
            rot_err_rad: res.rot_err_rad,
            q_rad: res.q,
            landed_branch: landed,
            nearest_branch: near.map(|n| n.branch),
            nearest_q_rad: near.map(|n| n.q),
            within_limits: within,
        };
        let instead = near.map_or(String::new(), |n| {
            format!(
                "; seed with the nearest analytic solution {} (branch {}) instead",
                fmt_q(&n.q),
                n.branch
            )
        });
        let f = if !res.converged {
            Finding::new(
                CheckKind::Seed,
                subject.clone(),
                Outcome::Fail,
                format!(
                    "seed '{name}' lands on a local minimum of the numeric IK ({} after {} iterations, still {:.3} m and {:.1}° off){instead}",
                    r.stop,
                    r.iterations,
                    r.pos_err_m,
                    r.rot_err_rad.to_degrees()
                ),
            )
            .binding(format!("BFGS stopped: {}", r.stop))
        } else if !within {
            outside_limits(cell, name, &res.q, &instead)
        } else if landed.is_some() && near.is_some() && landed != near.map(|n| n.branch) {
            Finding::new(
                CheckKind::Seed,
                subject.clone(),
                Outcome::Fail,
                format!(
                    "seed '{name}' converges to the wrong branch: BFGS lands on {}, but the analytic solution nearest to the seed is on {}{instead}",
                    r.landed_branch.map_or("?", Branch::label),
                    r.nearest_branch.map_or("?", Branch::label),
                ),
            )
            .binding(format!(
                "branch {} instead of {}",
                r.landed_branch.map_or("?", Branch::label),
                r.nearest_branch.map_or("?", Branch::label)
            ))
        } else {
            Finding::new(
                CheckKind::Seed,
                subject.clone(),
                Outcome::Pass,
                format!(
                    "seed '{name}' converges in {} iterations onto branch {}, the branch of the nearest analytic solution",
                    r.iterations,
                    r.landed_branch.map_or("(unclassified)", Branch::label)
                ),
            )
        };
        memos.push(SeedMemo {
            target,
            seed: *seed,
            result: r.clone(),
            finding: f.clone(),
        });
        findings.push(f);
        results.push(r);
    }
    let ok: Vec<Option<Branch>> = results
        .iter()
        .filter(|r| r.converged && r.within_limits)
        .map(|r| r.landed_branch)
        .collect();
    let shared = if !ok.is_empty() && ok.len() == results.len() && ok.iter().all(|b| *b == ok[0]) {
        ok[0]
    } else {
        None
    };
    (results, findings, shared, memos)
}
