//! The targets stage: reach and margins of every target of the cell
//! ([`super::super::cell_targets`]: home, the pick region, the pick approach, each bin's
//! approach and drop). It plans the certified cycle first ([`Context::plan`]): each
//! target's nominal configuration is the cycle's. Reach: an IK solution inside the joint
//! limits and free of collision at every sample pose. Margins: reach slack, joint slack,
//! clearance, self-clearance, manipulability, singularity distances.

use serde::{Deserialize, Serialize};

use crate::collision::Scratch;
use crate::kinematics::Branch;
use crate::math::{Joints, Point3};
use crate::model::Cell;
use crate::motion::{CellIk, Config, CycleConfigs, TargetId};

use super::super::limits::LimitViolation;
use super::super::targets::{Target, TargetKind, cell_targets};
use super::super::{CheckKind, Finding, Fixture, MarginKind, Margins, Outcome, Subject};
use super::{Context, Stage};

pub(super) const STAGE: Stage = Stage {
    name: "targets",
    run,
};

fn run(cx: &mut Context) -> Vec<Finding> {
    let targets = cell_targets(cx.cell);
    let (plan, solver, scratch) = cx.configs();
    let (branch, reason) = (plan.branch, plan.reason.clone());
    let mut rows = Vec::new();
    let mut findings = Vec::new();
    for t in &targets {
        let (row, f) = eval_target(solver, plan, t, scratch);
        rows.push(row);
        findings.extend(f);
    }
    cx.ev.branch = branch;
    cx.ev.branch_reason = reason;
    cx.ev.targets = rows;
    findings
}

/// One target's row of the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TargetRow {
    /// Stable id (`pick`, `bin:red/drop`).
    pub id: TargetId,
    /// Human name.
    pub label: String,
    /// Worst of its reach and margins findings.
    pub outcome: Outcome,
    /// Every sample pose has a feasible solution.
    pub reachable: bool,
    /// Poses checked (the pick region has several).
    pub samples: usize,
    /// Poses without a feasible solution.
    pub unreachable_samples: usize,
    /// Branch of the nominal pose's solution.
    pub branch: Option<Branch>,
    /// That solution (rad).
    pub q_rad: Option<Joints>,
    /// The worst margins over the samples.
    pub margins: Margins,
}

/// Why a target has no usable configuration: the values, worded by `Display`.
#[derive(Clone, Debug, PartialEq)]
pub enum Unusable {
    /// The home configuration is outside a joint's limits: the worst joint, its value
    /// as given and the limit it passes.
    HomeOutsideLimits(LimitViolation),
    /// The home configuration collides.
    HomeCollides {
        /// The first contact, described.
        contact: String,
    },
    /// No IK solution exists for the pose (analytic IK's `Unreachable`).
    OutOfReach {
        /// The TCP's distance from the shoulder (m).
        tcp_from_shoulder_m: f64,
        /// The TCP's reach in any orientation (m).
        reach_m: f64,
        /// Where the wrist centre is.
        cause: crate::kinematics::UnreachableCause,
        /// How far out (m).
        by_m: f64,
        /// What the solver's geometry allows, for the sentence.
        arm: crate::kinematics::WristReach,
    },
    /// Every IK solution is outside the joint limits.
    OutsideLimits {
        /// How many solutions.
        solutions: usize,
        /// The solution nearest to the limits: its branch and its worst joint (the angle
        /// it needs there, as the 2π-equivalent nearest the joint's range).
        nearest: Option<(Branch, LimitViolation)>,
    },
    /// Every IK solution within the limits collides.
    Blocked {
        /// How many solutions.
        solutions: usize,
        /// The nearest one's first contact, described.
        nearest: String,
    },
}

impl std::fmt::Display for Unusable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::HomeOutsideLimits(v) => write!(f, "outside the joint limits: {v}"),
            Self::HomeCollides { contact } => {
                write!(f, "the home configuration collides: {contact}")
            }
            Self::OutOfReach {
                tcp_from_shoulder_m,
                reach_m,
                cause,
                by_m,
                arm,
            } => {
                write!(
                    f,
                    "unreachable: the TCP is {tcp_from_shoulder_m:.2} m from the shoulder (the TCP's reach in any orientation is {reach_m:.2} m); in this orientation the wrist is {cause}: out by {by_m:.3} m ({})",
                    arm.describe(*cause)
                )
            }
            Self::OutsideLimits { solutions, nearest } => {
                write!(
                    f,
                    "unreachable within the joint limits: each of its {solutions} IK solutions needs a joint outside its limits"
                )?;
                if let Some((b, v)) = nearest {
                    write!(f, "; the nearest, on branch {b}, needs {v}")?;
                }
                Ok(())
            }
            Self::Blocked { solutions, nearest } => write!(
                f,
                "blocked: every IK solution collides ({solutions} solutions; nearest: {nearest})"
            ),
        }
    }
}

/// The first failing pose of a target: why, at which sample of a region, and the cell
/// body in the way (for the fix search).
#[derive(Clone, Debug, PartialEq)]
pub struct TargetFailure {
    /// Why.
    pub why: Unusable,
    /// The sample's label when the target is a region of several poses.
    pub at: Option<String>,
    /// Index of the collision body involved, when one is.
    pub body: Option<usize>,
}

impl std::fmt::Display for TargetFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.why)?;
        if let Some(at) = &self.at {
            write!(f, " (at {at})")?;
        }
        Ok(())
    }
}

fn why_unreachable(
    solver: &CellIk,
    cell: &Cell,
    pose: &crate::math::Iso3,
    reference: &Joints,
    scratch: &mut Scratch,
) -> (Unusable, Margins, Option<usize>) {
    let sols = solver.solve(pose, reference[5]);
    if let Some(u) = sols.unreachable {
        let shoulder = cell.robot.world_from_base * Point3::from(cell.robot.shoulder_base_m());
        return (
            Unusable::OutOfReach {
                tcp_from_shoulder_m: (pose.translation.vector - shoulder.coords).norm(),
                reach_m: cell.robot.max_reach_m(&cell.tool.flange_from_tcp),
                cause: u.cause,
                by_m: u.by_m,
                arm: solver.arm_ik().wrist_reach(),
            },
            Margins::unreachable(u.by_m),
            None,
        );
    }
    let cands = solver.nearest_per_branch(&sols, reference);
    if cands.is_empty() {
        let nearest = sols
            .iter()
            .filter_map(|s| {
                LimitViolation::of_solution(&s.q, &cell.robot.limits).map(|v| (s.branch, v))
            })
            .min_by(|a, b| a.1.by_rad().total_cmp(&b.1.by_rad()));
        return (
            Unusable::OutsideLimits {
                solutions: sols.len(),
                nearest,
            },
            Margins::default(),
            None,
        );
    }
    // Every candidate collides: describe the nearest one's first contact.
    let rep = solver.col().report(&cands[0].q, scratch);
    let (nearest, body) = match rep.cell_contacts.first() {
        Some(c) => (solver.col().describe(c), Some(c.body)),
        None => (
            rep.self_contacts
                .first()
                .map_or(String::new(), |p| solver.col().describe_links(p)),
            None,
        ),
    };
    let margins = Margins::at(cell, solver.col(), &cands[0].q, scratch);
    (
        Unusable::Blocked {
            solutions: cands.len(),
            nearest,
        },
        margins,
        body,
    )
}

fn planned(plan: &CycleConfigs, kind: TargetKind) -> Option<Config> {
    match kind {
        TargetKind::Home => None,
        TargetKind::Pick => plan.pick,
        TargetKind::PickApproach => plan.pick_approach,
        TargetKind::Drop(i) => plan.bins[i].1,
        TargetKind::DropApproach(i) => plan.bins[i].0,
    }
}

/// The computed part of a target's check: its row (margins worst over the samples) and
/// its first failing pose, if any.
fn check_target(
    solver: &CellIk,
    plan: &CycleConfigs,
    t: &Target,
    scratch: &mut Scratch,
) -> (TargetRow, Option<TargetFailure>) {
    let cell = solver.cell();
    let col = solver.col();
    let mut row = TargetRow {
        id: t.id.clone(),
        label: t.label.clone(),
        outcome: Outcome::Pass,
        reachable: true,
        samples: t.samples.len(),
        unreachable_samples: 0,
        branch: None,
        q_rad: None,
        margins: Margins::default(),
    };
    let mut failure: Option<TargetFailure> = None;
    let mut margins: Option<Margins> = None;
    let keep = |m: Margins, margins: &mut Option<Margins>| match margins {
        Some(w) => w.keep_worst(&m),
        None => *margins = Some(m),
    };
    if t.kind == TargetKind::Home {
        let q = cell.targets.home;
        row.q_rad = Some(q);
        let why = if let Some(v) = LimitViolation::of_joints(&q, &cell.robot.limits) {
            Some((Unusable::HomeOutsideLimits(v), None))
        } else if !solver.free(&q, scratch) {
            let rep = col.report(&q, scratch);
            let c = rep.cell_contacts.first();
            let contact = c.map_or_else(
                || {
                    rep.self_contacts
                        .first()
                        .map_or(String::new(), |p| col.describe_links(p))
                },
                |c| col.describe(c),
            );
            Some((Unusable::HomeCollides { contact }, c.map(|c| c.body)))
        } else {
            None
        };
        margins = Some(Margins::at(cell, col, &q, scratch));
        if let Some((why, body)) = why {
            row.unreachable_samples = 1;
            failure = Some(TargetFailure {
                why,
                at: None,
                body,
            });
        }
    } else {
        let nominal = planned(plan, t.kind);
        let reference = nominal.map_or(cell.targets.home, |c| c.q);
        let branch = nominal.and_then(|c| c.branch).or(plan.branch);
        row.branch = nominal.and_then(|c| c.branch);
        row.q_rad = nominal.map(|c| c.q);
        for (k, sample) in t.samples.iter().enumerate() {
            let found = if k == 0 && nominal.is_some() {
                nominal
            } else {
                sample
                    .alternatives
                    .iter()
                    .find_map(|pose| solver.feasible_near(pose, &reference, branch, true, scratch))
            };
            match found {
                Some(c) => keep(Margins::at(cell, col, &c.q, scratch), &mut margins),
                None => {
                    row.unreachable_samples += 1;
                    let (why, m, body) =
                        why_unreachable(solver, cell, &sample.alternatives[0], &reference, scratch);
                    keep(m, &mut margins);
                    if failure.is_none() {
                        failure = Some(TargetFailure {
                            why,
                            at: (t.samples.len() > 1).then(|| sample.label.clone()),
                            body,
                        });
                    }
                }
            }
        }
    }
    row.margins = margins.unwrap_or_default();
    row.reachable = failure.is_none();
    (row, failure)
}

/// The wording part: the reach and margins findings of a checked target, and the row's
/// outcome from them.
fn target_findings(
    solver: &CellIk,
    t: &Target,
    row: &mut TargetRow,
    failure: Option<&TargetFailure>,
) -> Vec<Finding> {
    let cell = solver.cell();
    let col = solver.col();
    let fixture_of = |body: Option<usize>| {
        body.and_then(|b| Fixture::of_body(cell, &col.bodies()[b].kind))
            .or(t.fixture)
    };
    let mut findings = Vec::new();
    let what = match t.kind {
        TargetKind::Home => "home configuration",
        TargetKind::Pick => "pick pose",
        TargetKind::PickApproach => "pick approach/retreat pose",
        TargetKind::Drop(_) => "drop pose",
        TargetKind::DropApproach(_) => "drop approach/retreat pose",
    };
    let owner = match t.kind {
        TargetKind::Drop(i) | TargetKind::DropApproach(i) => format!("bin '{}': ", cell.bins[i].id),
        _ => String::new(),
    };
    match failure {
        Some(fail) => {
            let count = if t.samples.len() > 1 {
                format!(
                    " ({} of {} poses of the pick region fail)",
                    row.unreachable_samples,
                    t.samples.len()
                )
            } else {
                String::new()
            };
            findings.push(
                Finding::new(
                    CheckKind::Reach,
                    Subject::Target(t.id.clone()),
                    Outcome::Fail,
                    format!("{owner}{what} {fail}{count}"),
                )
                .binding(fail.to_string())
                .fixture(fixture_of(fail.body)),
            );
        }
        None => findings.push(Finding::new(
            CheckKind::Reach,
            Subject::Target(t.id.clone()),
            Outcome::Pass,
            format!(
                "{owner}{what} reachable{}{}",
                row.branch
                    .map_or(String::new(), |b| format!(" on branch {b}")),
                if t.samples.len() > 1 {
                    format!(" at all {} poses of the pick region", t.samples.len())
                } else {
                    String::new()
                }
            ),
        )),
    }
    if row.reachable {
        let v = row.margins.violations(&cell.thresholds);
        if v.is_empty() {
            findings.push(Finding::new(
                CheckKind::Margins,
                Subject::Target(t.id.clone()),
                Outcome::Pass,
                format!("{owner}{what}: every margin meets its threshold"),
            ));
        } else {
            let body = if v.iter().any(|x| x.kind == MarginKind::Clearance) {
                row.margins.clearance_body
            } else {
                None
            };
            let words: Vec<String> = v.iter().map(ToString::to_string).collect();
            findings.push(
                Finding::new(
                    CheckKind::Margins,
                    Subject::Target(t.id.clone()),
                    Outcome::Fail,
                    format!("{owner}{what}: {}", words.join("; ")),
                )
                .binding(words[0].clone())
                .fixture(fixture_of(body)),
            );
        }
    } else {
        findings.push(Finding::new(
            CheckKind::Margins,
            Subject::Target(t.id.clone()),
            Outcome::Skipped,
            format!("{owner}{what}: margins not computed, the target is not reachable"),
        ));
    }
    row.outcome = findings
        .iter()
        .fold(Outcome::Pass, |o, f| o.worst(f.outcome));
    findings
}

fn eval_target(
    solver: &CellIk,
    plan: &CycleConfigs,
    t: &Target,
    scratch: &mut Scratch,
) -> (TargetRow, Vec<Finding>) {
    let (mut row, failure) = check_target(solver, plan, t, scratch);
    let findings = target_findings(solver, t, &mut row, failure.as_ref());
    (row, findings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::CyclePlan;

    /// The red bin of tests/data/verify/bin_out_of_reach.toml is out of reach: the check
    /// gives the values (how far, why), the finding the words built from them.
    #[test]
    fn an_unreachable_bin_is_a_typed_failure_worded_at_the_edge() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/verify/bin_out_of_reach.toml");
        let cell = crate::spec::load_cell_file(&path).unwrap();
        let solver = CellIk::new(&cell).unwrap();
        let mut scratch = Scratch::default();
        let cycle = CyclePlan::for_cell(&solver, &mut scratch);
        let red_drop = cell_targets(&cell)
            .into_iter()
            .find(|t| t.id == TargetId::BinDrop("red".into()))
            .unwrap();
        let (mut row, failure) = check_target(&solver, &cycle.configs, &red_drop, &mut scratch);
        let failure = failure.expect("the red bin is out of reach");
        let Unusable::OutOfReach {
            by_m, cause, arm, ..
        } = failure.why
        else {
            panic!("{failure:?}");
        };
        assert_eq!(cause, crate::kinematics::UnreachableCause::BeyondArmReach);
        assert!((by_m - 0.547).abs() < 5e-4, "{by_m}");
        let crate::kinematics::WristReach::Ur { a2_a3_m } = arm else {
            panic!("{arm:?}");
        };
        assert!((a2_a3_m - cell.robot.arm_reach_m()).abs() < 1e-12);
        assert!(!row.reachable);
        assert_eq!(row.margins.reach_slack_m, Some(-by_m));
        let findings = target_findings(&solver, &red_drop, &mut row, Some(&failure));
        assert_eq!(findings[0].outcome, Outcome::Fail);
        assert_eq!(
            findings[0].binding.as_deref(),
            Some(failure.to_string().as_str())
        );
        assert!(findings[0].message.contains(&format!("out by {by_m:.3} m")));
        assert_eq!(row.outcome, Outcome::Fail);
    }

    /// The same red bin served by the OPW test arm and by the offset-wrist arm: the
    /// sentence gives each solver's own reach, with no UR symbol.
    #[test]
    fn an_unreachable_bin_of_a_urdf_arm_is_worded_by_its_solvers_reach() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let text =
            std::fs::read_to_string(root.join("tests/data/verify/bin_out_of_reach.toml")).unwrap();
        let dir = tempfile::tempdir().unwrap();
        // OPW: c2 + √(c3² + a2²) = 0.315 + √(0.365² + 0.035²) m (opw_kinematics' KR6 R700).
        for (urdf, want) in [
            ("kr6_r700.urdf", "(shoulder-to-wrist-centre reach 0.682 m)"),
            ("offset_wrist.urdf", "(the flange reaches at most "),
        ] {
            let robot = format!(
                "urdf = {:?}\npackage_dirs = [{:?}]",
                root.join("tests/data/robots")
                    .join(urdf)
                    .display()
                    .to_string(),
                root.join("tests/data/robots").display().to_string()
            );
            let cell_text = text
                .replacen("model = \"ur10\"", &robot, 1)
                .replacen("lower_deg", "# lower_deg", 1)
                .replacen("upper_deg", "# upper_deg", 1)
                .replacen("max_speed_deg_s", "# max_speed_deg_s", 1);
            let path = dir.path().join("cell.toml");
            std::fs::write(&path, cell_text).unwrap();
            let cell = crate::robot_desc::load_cell_file(&path).unwrap();
            let solver = CellIk::new(&cell).unwrap();
            let mut scratch = Scratch::default();
            let cycle = CyclePlan::for_cell(&solver, &mut scratch);
            let red_drop = cell_targets(&cell)
                .into_iter()
                .find(|t| t.id == TargetId::BinDrop("red".into()))
                .unwrap();
            let (_, failure) = check_target(&solver, &cycle.configs, &red_drop, &mut scratch);
            let failure = failure.expect("the red bin is out of reach");
            let text = failure.to_string();
            assert!(text.contains(want), "{urdf}: {text}");
            assert!(!text.contains("a2") && !text.contains("a3"), "{text}");
        }
    }
}
