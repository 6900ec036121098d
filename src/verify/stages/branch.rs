//! The branch stage: one IK branch serves the pick and every drop, with no wrist flip,
//! and joints 2–5 change by at most [`RECONFIG_MAX_RAD`] between the pick and a drop;
//! the seeds must agree on it. When no branch serves every target,
//! [`diagnose_branches`] names the nearest one and what keeps it from serving the rest.

use crate::collision::Scratch;
use crate::kinematics::Branch;
use crate::motion::{CellIk, CycleConfigs, CycleTargets};

use super::super::limits::LimitViolation;
use super::super::{CheckKind, Finding, Fixture, Outcome, Subject};
use super::seeds::SeedResult;
use super::{Context, Stage};

pub(super) const STAGE: Stage = Stage {
    name: "branch",
    run,
};

fn run(cx: &mut Context) -> Vec<Finding> {
    let seeds = std::mem::take(&mut cx.ev.seeds);
    let (configs, solver, scratch) = cx.configs();
    let f = branch_finding(solver, configs, &seeds, scratch);
    cx.ev.seeds = seeds;
    vec![f]
}

/// Joints 2–5 may change by at most this between the pick and a drop before the change
/// counts as a reconfiguration (rad): π/2.
pub const RECONFIG_MAX_RAD: f64 = std::f64::consts::FRAC_PI_2;

/// Why a cycle target has no usable solution on a branch.
#[derive(Clone, Debug, PartialEq)]
pub enum OffBranch {
    /// No branch has a solution: the pose is out of reach.
    OutOfReach,
    /// Other branches have solutions, this one has none.
    NoSolution,
    /// Its solution needs a joint outside the limits (the angle as the 2π-equivalent
    /// nearest the joint's range).
    Limits(LimitViolation),
    /// Its solution collides: the first contact, described.
    Collides(String),
}

impl std::fmt::Display for OffBranch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::OutOfReach => f.write_str("is out of reach on every branch"),
            Self::NoSolution => f.write_str("has no IK solution on this branch"),
            Self::Limits(v) => write!(f, "needs {v}"),
            Self::Collides(c) => write!(f, "collides: {c}"),
        }
    }
}

/// When no single branch serves the cycle: the branch that serves the most of its
/// targets (pick approach, pick, each bin's approach and drop; the lowest branch index
/// among equals), and why it does not serve the others.
#[derive(Clone, Debug, PartialEq)]
pub struct BranchDiagnosis {
    /// The branch.
    pub branch: Branch,
    /// How many targets it serves.
    pub served: usize,
    /// Of how many.
    pub total: usize,
    /// The targets it does not serve: their label, the fixture whose move could fix
    /// it, and why.
    pub misses: Vec<(String, Option<Fixture>, OffBranch)>,
}

/// The [`BranchDiagnosis`] of the cell's nominal cycle targets (the poses the cycle's
/// configuration choice uses); `None` when some branch serves every target.
pub fn diagnose_branches(solver: &CellIk, scratch: &mut Scratch) -> Option<BranchDiagnosis> {
    let cell = solver.cell();
    let limits = &cell.robot.limits;
    let t = CycleTargets::of_cell(cell);
    let hint = t.home[5];
    let mut targets: Vec<(String, Option<Fixture>, crate::math::Iso3)> = vec![
        (
            "the pick approach".into(),
            Some(Fixture::Conveyor),
            t.pick_approach,
        ),
        ("the pick".into(), Some(Fixture::Conveyor), t.pick),
    ];
    for (i, (a, d)) in t.bins.iter().enumerate() {
        let id = &cell.bins[i].id;
        targets.push((format!("bin '{id}' approach"), Some(Fixture::Bin(i)), *a));
        targets.push((format!("bin '{id}' drop"), Some(Fixture::Bin(i)), *d));
    }
    let solved: Vec<_> = targets
        .iter()
        .map(|(_, _, p)| solver.solve(p, hint))
        .collect();
    let mut best: Option<BranchDiagnosis> = None;
    for b in solver.branches() {
        let mut misses = Vec::new();
        for ((label, fixture, _), sols) in targets.iter().zip(&solved) {
            let why = match sols.get(b) {
                None if sols.is_empty() => Some(OffBranch::OutOfReach),
                None => Some(OffBranch::NoSolution),
                Some(s) => match LimitViolation::of_solution(&s.q, limits) {
                    Some(v) => Some(OffBranch::Limits(v)),
                    None if !solver.free(&s.q, scratch) => {
                        let rep = solver.col().report(&s.q, scratch);
                        let contact = match rep.cell_contacts.first() {
                            Some(c) => solver.col().describe(c),
                            None => rep
                                .self_contacts
                                .first()
                                .map_or(String::new(), |p| solver.col().describe_links(p)),
                        };
                        Some(OffBranch::Collides(contact))
                    }
                    None => None,
                },
            };
            if let Some(why) = why {
                misses.push((label.clone(), *fixture, why));
            }
        }
        if best.as_ref().is_none_or(|x| misses.len() < x.misses.len()) {
            best = Some(BranchDiagnosis {
                branch: b,
                served: targets.len() - misses.len(),
                total: targets.len(),
                misses,
            });
        }
    }
    best.filter(|d| !d.misses.is_empty())
}

/// The branch finding when no branch serves every target: the nearest branch and what
/// keeps it from serving the rest.
fn no_common_branch(diag: Option<&BranchDiagnosis>) -> Finding {
    const HEAD: &str = "no single IK branch serves the pick and every drop free of collision within the joint limits";
    let Some(d) = diag else {
        return Finding::new(CheckKind::Branch, Subject::Cycle, Outcome::Fail, HEAD)
            .binding("no common branch");
    };
    let shown: Vec<String> = d
        .misses
        .iter()
        .take(3)
        .map(|(label, _, why)| format!("{label} {why}"))
        .collect();
    let more = match d.misses.len().saturating_sub(3) {
        0 => String::new(),
        n => format!("; and {n} more"),
    };
    let (label, fixture, why) = &d.misses[0];
    Finding::new(
        CheckKind::Branch,
        Subject::Cycle,
        Outcome::Fail,
        format!(
            "{HEAD}: the nearest, branch {}, serves {} of {} targets; on it {}{more}",
            d.branch,
            d.served,
            d.total,
            shown.join("; ")
        ),
    )
    .binding(format!("{label} {why} (branch {})", d.branch))
    .fixture(*fixture)
}

fn branch_finding(
    solver: &CellIk,
    plan: &CycleConfigs,
    seeds: &[SeedResult],
    scratch: &mut Scratch,
) -> Finding {
    let cell = solver.cell();
    let mut seed_branches: Vec<(String, Branch)> = seeds
        .iter()
        .filter_map(|s| s.landed_branch.map(|b| (s.name.clone(), b)))
        .collect();
    seed_branches.dedup();
    if let Some((_, b0)) = seed_branches.first()
        && seed_branches.iter().any(|(_, b)| b != b0)
    {
        let list: Vec<String> = seed_branches
            .iter()
            .map(|(n, b)| format!("{n} → {b}"))
            .collect();
        return Finding::new(
            CheckKind::Branch,
            Subject::Cycle,
            Outcome::Fail,
            format!(
                "the IK seeds land on different branches ({}): the controller would reconfigure the arm between pick and drop",
                list.join(", ")
            ),
        )
        .binding("seeds on different branches");
    }
    let Some(b) = plan.branch else {
        return no_common_branch(diagnose_branches(solver, scratch).as_ref());
    };
    let Some(pick) = plan.pick else {
        return Finding::new(
            CheckKind::Branch,
            Subject::Cycle,
            Outcome::Fail,
            "no pick solution",
        );
    };
    let mut worst = (0.0f64, String::new(), 0usize);
    for (i, (_, d)) in plan.bins.iter().enumerate() {
        if let Some(d) = d {
            for j in 1..5 {
                let change = (d.q[j] - pick.q[j]).abs();
                if change > worst.0 {
                    worst = (change, cell.bins[i].id.clone(), j + 1);
                }
            }
        }
    }
    if worst.0 > RECONFIG_MAX_RAD {
        Finding::new(
            CheckKind::Branch,
            Subject::Cycle,
            Outcome::Fail,
            format!(
                "branch {b} serves every target, but joint {} changes by {:.0}° between the pick and bin '{}' (more than {:.0}°): a large reconfiguration",
                worst.2,
                worst.0.to_degrees(),
                worst.1,
                RECONFIG_MAX_RAD.to_degrees()
            ),
        )
        .binding(format!("joint {} reconfiguration", worst.2))
    } else {
        Finding::new(
            CheckKind::Branch,
            Subject::Cycle,
            Outcome::Pass,
            format!(
                "branch {b} ({}) serves the pick and all {} drops without a wrist flip; joints 2–5 change by at most {:.0}° between the pick and a drop",
                plan.reason,
                cell.bins.len(),
                worst.0.to_degrees()
            ),
        )
    }
}
