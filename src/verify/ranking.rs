//! Causes before consequences: the order findings are reported in.
//!
//! A check that fails because an earlier one did is a consequence: a seed for a bin out
//! of reach stops on a local minimum, no branch serves a cycle with an unreachable
//! drop, a move to that drop is never planned, the cycle cannot be timed. Each failing
//! finding gets `caused_by`, the case name (`check:subject`) of the root failure it
//! follows from, by these rules (the first that applies):
//!
//! | failing check | follows from a failing … |
//! |---|---|
//! | reach of a bin's target | layout finding of that bin (an overlap blocks it) |
//! | seed `name` | reach of its target (`pick`, `bin:name/drop`) |
//! | branch | reach of any target, else layout |
//! | motion `a -> b` | reach of `a` or `b`, else release into `b`'s bin (`b` a drop: the carried part ends where the release check says it does not fit) |
//! | cycle | motion, else reach, else branch |
//! | simulation | any static check |
//!
//! Layout, margins, camera, grasp, release, torque and baseline findings are always
//! causes. Chains are followed
//! to their root (a cycle that follows from a motion that follows from a reach finding
//! names the reach finding).
//!
//! Order: by outcome (failures first); failures causes before consequences, then by
//! stage in the chain (layout, reach, margins and camera, seeds, branch, motion, cycle,
//! simulation, baseline); then in check order (stable; the only order of the others).

use crate::collision::BodyKind;
use crate::motion::TargetId;

use super::{CaseName, CheckKind, Finding, Outcome, Subject};

/// The check's place in the chain of causes (lower: earlier).
pub fn stage(kind: CheckKind) -> u8 {
    match kind {
        CheckKind::Layout => 0,
        CheckKind::Reach => 1,
        CheckKind::Margins | CheckKind::Camera | CheckKind::Grasp | CheckKind::Release => 2,
        CheckKind::Seed => 3,
        CheckKind::Branch => 4,
        CheckKind::Motion => 5,
        CheckKind::Cycle | CheckKind::Torque => 6,
        CheckKind::Simulation => 7,
        CheckKind::Baseline => 8,
    }
}

/// The failing finding `f` directly follows from (index into `all`), by the rules of
/// the module docs.
fn direct_cause(f: &Finding, all: &[Finding]) -> Option<usize> {
    let failing = |kind: CheckKind, pred: &dyn Fn(&Finding) -> bool| {
        all.iter()
            .position(|g| g.outcome == Outcome::Fail && g.check == kind && pred(g))
    };
    match f.check {
        CheckKind::Reach => {
            let bin = f.subject.target()?.bin()?;
            failing(CheckKind::Layout, &|g| {
                let names_bin = |k: &BodyKind| matches!(k, BodyKind::Bin(b) if b == bin);
                let overlaps = match &g.subject {
                    Subject::Overlap(a, b) => names_bin(a) || names_bin(b),
                    Subject::BaseOverlap(a) => names_bin(a),
                    _ => false,
                };
                overlaps || (g.fixture.is_some() && g.fixture == f.fixture)
            })
        }
        CheckKind::Seed => {
            let Subject::Seed(name) = &f.subject else {
                return None;
            };
            let target = Subject::Target(TargetId::of_seed(name));
            failing(CheckKind::Reach, &|g| g.subject == target)
        }
        CheckKind::Branch => {
            failing(CheckKind::Reach, &|_| true).or_else(|| failing(CheckKind::Layout, &|_| true))
        }
        CheckKind::Motion => {
            let Subject::Move(mv) = &f.subject else {
                return None;
            };
            failing(CheckKind::Reach, &|g| {
                g.subject
                    .target()
                    .is_some_and(|t| *t == mv.from || *t == mv.to)
            })
            .or_else(|| {
                let TargetId::BinDrop(bin) = &mv.to else {
                    return None;
                };
                failing(
                    CheckKind::Release,
                    &|g| matches!(&g.subject, Subject::Bin(b) if b == bin),
                )
            })
        }
        CheckKind::Cycle => failing(CheckKind::Motion, &|_| true)
            .or_else(|| failing(CheckKind::Reach, &|_| true))
            .or_else(|| failing(CheckKind::Branch, &|_| true)),
        CheckKind::Simulation => all.iter().position(|g| {
            g.outcome == Outcome::Fail && stage(g.check) < stage(CheckKind::Simulation)
        }),
        CheckKind::Layout
        | CheckKind::Margins
        | CheckKind::Camera
        | CheckKind::Grasp
        | CheckKind::Release
        | CheckKind::Torque
        | CheckKind::Baseline => None,
    }
}

/// Sets `caused_by` on every failing finding (the root of its chain; `None` for a
/// cause) and orders the findings: causes before consequences (see the module docs).
pub fn rank(findings: &mut Vec<Finding>) {
    let roots = roots(findings);
    for (f, root) in findings.iter_mut().zip(roots) {
        f.caused_by = root;
    }
    let mut keyed: Vec<(usize, Finding)> =
        std::mem::take(findings).into_iter().enumerate().collect();
    keyed.sort_by_key(|(i, f)| {
        let fail = f.outcome == Outcome::Fail;
        (
            std::cmp::Reverse(f.outcome),
            f.caused_by.is_some(),
            if fail { stage(f.check) } else { 0 },
            *i,
        )
    });
    findings.extend(keyed.into_iter().map(|(_, f)| f));
}

/// Per finding, the root failure it follows from (`None` for a cause and for every
/// finding that did not fail), by the rules of the module docs.
pub fn roots(findings: &[Finding]) -> Vec<Option<CaseName>> {
    let direct: Vec<Option<usize>> = findings
        .iter()
        .map(|f| {
            if f.outcome == Outcome::Fail {
                direct_cause(f, findings)
            } else {
                None
            }
        })
        .collect();
    (0..findings.len())
        .map(|i| {
            let mut at = direct[i]?;
            // Each step goes to an earlier stage, so a chain is at most 9 long.
            for _ in 0..findings.len() {
                match direct[at] {
                    Some(next) if next != at => at = next,
                    _ => break,
                }
            }
            (at != i).then(|| findings[at].case_name())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::MoveId;

    fn fail(check: CheckKind, subject: Subject) -> Finding {
        Finding::new(check, subject, Outcome::Fail, "")
    }

    fn target(text: &str) -> Subject {
        Subject::Target(text.parse().unwrap())
    }

    fn mv(text: &str) -> Subject {
        Subject::Move(text.parse::<MoveId>().unwrap())
    }

    fn texts(f: &[Finding]) -> Vec<(String, Option<String>)> {
        f.iter()
            .map(|f| {
                (
                    f.subject.to_string(),
                    f.caused_by.as_ref().map(ToString::to_string),
                )
            })
            .collect()
    }

    #[test]
    fn a_seed_of_an_unreachable_bin_follows_the_reach_failure_and_is_listed_after_it() {
        let mut f = vec![
            Finding::new(CheckKind::Layout, Subject::Fixtures, Outcome::Pass, "ok"),
            fail(CheckKind::Seed, Subject::Seed("red".into())),
            fail(CheckKind::Reach, target("bin:red/drop")),
            fail(CheckKind::Branch, Subject::Cycle),
            fail(CheckKind::Cycle, Subject::Throughput),
            fail(CheckKind::Seed, Subject::Seed("blue".into())),
        ];
        rank(&mut f);
        let root = Some("reach:bin:red/drop".to_string());
        assert_eq!(
            texts(&f),
            [
                ("bin:red/drop".into(), None),
                ("seed 'blue'".into(), None),
                ("seed 'red'".into(), root.clone()),
                ("cycle".into(), root.clone()),
                ("throughput".into(), root),
                ("fixtures".into(), None),
            ]
        );
    }

    #[test]
    fn a_move_follows_its_endpoint_and_the_cycle_the_root_of_the_move() {
        let mut f = vec![
            fail(CheckKind::Cycle, Subject::Throughput),
            fail(CheckKind::Motion, mv("pick/approach -> bin:red/drop")),
            fail(CheckKind::Reach, target("bin:red/drop")),
            fail(CheckKind::Motion, mv("home -> pick/approach")),
        ];
        rank(&mut f);
        let got = texts(&f);
        let get = |s: &str| got.iter().find(|x| x.0 == s).unwrap().1.clone();
        assert_eq!(
            get("pick/approach -> bin:red/drop").as_deref(),
            Some("reach:bin:red/drop")
        );
        assert_eq!(get("throughput").as_deref(), Some("reach:bin:red/drop"));
        assert_eq!(get("home -> pick/approach"), None);
        assert_eq!(got[0].0, "bin:red/drop");
        assert_eq!(got[1].0, "home -> pick/approach");
    }

    #[test]
    fn a_bin_target_follows_the_overlap_of_its_bin() {
        let mut f = vec![
            fail(CheckKind::Reach, target("bin:red/approach")),
            fail(
                CheckKind::Layout,
                Subject::Overlap(BodyKind::Bin("red".into()), BodyKind::Conveyor),
            ),
            fail(CheckKind::Reach, target("bin:blue/drop")),
        ];
        rank(&mut f);
        let got = texts(&f);
        assert_eq!(
            got,
            [
                ("bin:red / conveyor".into(), None),
                ("bin:blue/drop".into(), None),
                (
                    "bin:red/approach".into(),
                    Some("layout:bin:red / conveyor".into())
                ),
            ]
        );
    }
}
