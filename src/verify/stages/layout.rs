//! Fixtures against fixtures: bins, the conveyor, the camera and obstacles must not
//! overlap, and nothing may overlap the robot's base column.
//!
//! The robot's mounting: the robot–cell pairs no configuration changes
//! ([`crate::collision::CollisionModel::pair_is_constant`]: the base column against anything, the
//! shoulder against the floor or the plate the base stands on), and the pieces the
//! configuration hardly moves at home (the upper arm's housing on the joint-2 axis over
//! the floor: [`super::super::margins::HELD_TOL_M`]), are checked here, once, against
//! the clearance threshold, and left out of every target's clearance. The base
//! column against the floor or plate it stands on is by design and not checked.
//!
//! Checked pairs: every bin against every other fixture (conveyor, other bins, camera
//! and mount, obstacles), the conveyor against the camera and obstacles, and obstacles
//! against each other. Camera mounts and obstacles are not checked against each other:
//! posts that hold a camera beam touch it by design. The floor is not a fixture.
//!
//! Two obstacles may touch or overlap: they can be one welded fixture (a beam resting
//! on posts, a fence panel against a post). Entering each other by more than
//! [`OBSTACLE_OVERLAP_TOL_M`] is a note (`warn`), not a failure. Every other pair (a
//! bin, the conveyor, the robot base inside anything) fails at contact.
//!
//! Depths are printed in millimetres, or as "touching" below half a millimetre
//! ([`depth_words`]): never "0.000 m".

use std::collections::BTreeMap;

use crate::collision::depth_words;
use crate::collision::{BodyKind, CollisionModel, LinkId, Scratch, body_clearance_m};
use crate::model::Cell;

use super::super::{CheckKind, Finding, Fixture, Outcome, Subject};
use super::{Context, Stage};

pub(super) const STAGE: Stage = Stage {
    name: "layout",
    run,
};

fn run(cx: &mut Context) -> Vec<Finding> {
    check_layout(cx.cell, cx.solver.col())
}

/// How far two obstacles may enter each other before the overlap is noted (m): touching
/// is not worth a note, and 1 mm covers the contact query's rounding on faces that meet.
pub const OBSTACLE_OVERLAP_TOL_M: f64 = 1e-3;

fn checked(a: &BodyKind, b: &BodyKind) -> bool {
    use BodyKind::*;
    match (a, b) {
        (Floor, _) | (_, Floor) => false,
        (Bin(x), Bin(y)) => x != y,
        (Obstacle(x), Obstacle(y)) => x != y,
        (Bin(_), _) | (_, Bin(_)) => true,
        (Conveyor, Camera | Obstacle(_)) | (Camera | Obstacle(_), Conveyor) => true,
        _ => false,
    }
}

/// Which of two fixtures a fix should move: a bin before an obstacle before the camera
/// mount before the conveyor; of two of a kind, the second (listed later in the cell,
/// as the collision model's bodies are).
fn mover(a: Option<Fixture>, b: Option<Fixture>) -> Option<Fixture> {
    let rank = |f: &Option<Fixture>| match f {
        Some(Fixture::Bin(_)) => 0,
        Some(Fixture::Obstacle(_)) => 1,
        Some(Fixture::CameraMount) => 2,
        Some(Fixture::Conveyor) => 3,
        Some(Fixture::RobotBase) | None => 4,
    };
    if rank(&a) < rank(&b) { a } else { b }
}

/// The layout findings: one per overlapping pair, or one pass with the smallest gap.
pub fn check_layout(cell: &Cell, col: &CollisionModel) -> Vec<Finding> {
    let bodies = col.bodies();
    // Smallest clearance per pair of fixtures (by kind), with the parts.
    let mut worst: BTreeMap<(String, String), (f64, usize, usize)> = BTreeMap::new();
    for (i, a) in bodies.iter().enumerate() {
        for (j, b) in bodies.iter().enumerate().skip(i + 1) {
            if a.kind == b.kind || !checked(&a.kind, &b.kind) {
                continue;
            }
            let c = body_clearance_m(a, b);
            let key = (a.kind.tag(), b.kind.tag());
            if worst.get(&key).is_none_or(|w| c < w.0) {
                worst.insert(key, (c, i, j));
            }
        }
    }
    let mut out = Vec::new();
    let mut notes = Vec::new();
    let mut smallest: Option<(f64, String)> = None;
    for (c, i, j) in worst.values() {
        let (a, b) = (&bodies[*i], &bodies[*j]);
        let words = format!("{} and {} ({} / {})", a.kind, b.kind, a.id, b.id);
        let tol_m = match (&a.kind, &b.kind) {
            (BodyKind::Obstacle(_), BodyKind::Obstacle(_)) => OBSTACLE_OVERLAP_TOL_M,
            _ => 0.0,
        };
        let welded = matches!(
            (&a.kind, &b.kind),
            (BodyKind::Obstacle(_), BodyKind::Obstacle(_))
        );
        if welded && *c <= -tol_m {
            notes.push(Finding::new(
                CheckKind::Layout,
                Subject::Overlap(a.kind.clone(), b.kind.clone()),
                Outcome::Warn,
                format!(
                    "{} and {} overlap ({}): taken as one welded fixture, not a failure",
                    a.kind,
                    b.kind,
                    depth_words(-c)
                ),
            ));
        } else if *c <= -tol_m {
            let fix = mover(
                Fixture::of_body(cell, &a.kind),
                Fixture::of_body(cell, &b.kind),
            );
            let what = if matches!(a.kind, BodyKind::Bin(_)) {
                format!("{} overlaps {}", a.kind, b.kind)
            } else {
                format!("{} overlaps {}", b.kind, a.kind)
            };
            out.push(
                Finding::new(
                    CheckKind::Layout,
                    Subject::Overlap(a.kind.clone(), b.kind.clone()),
                    Outcome::Fail,
                    format!("{what}: {}", depth_words(-c)),
                )
                .binding(words)
                .fixture(fix),
            );
        } else if smallest.as_ref().is_none_or(|s| *c < s.0) {
            smallest = Some((*c, words));
        }
    }
    if let Some(p) = col.base_clearance()
        && p.clearance_m <= 0.0
    {
        let body = &bodies[p.body];
        out.push(
            Finding::new(
                CheckKind::Layout,
                Subject::BaseOverlap(body.kind.clone()),
                Outcome::Fail,
                format!("{} overlaps the robot's base column", body.kind),
            )
            .binding(col.describe(&p))
            .fixture(Fixture::of_body(cell, &body.kind)),
        );
    }
    let mounting = mounting_finding(cell, col);
    if out.is_empty() {
        let head = if notes.is_empty() {
            "no fixtures overlap"
        } else {
            "no fixtures overlap apart from the welded obstacles noted"
        };
        let msg = match smallest {
            Some((c, w)) if c < 5e-4 => format!("{head}; {w} touch"),
            Some((c, w)) => format!("{head}; smallest gap {c:.3} m, between {w}"),
            None => head.into(),
        };
        out.push(Finding::new(
            CheckKind::Layout,
            Subject::Fixtures,
            Outcome::Pass,
            msg,
        ));
    }
    out.extend(notes);
    out.extend(mounting);
    out
}

/// The closest robot–cell pair whose distance no configuration changes, or hardly
/// changes at home (a piece that is left out of the targets' clearance:
/// [`super::super::margins::HELD_TOL_M`]), against the clearance threshold: one
/// finding, or none for a cell with no such pair.
fn mounting_finding(cell: &Cell, col: &CollisionModel) -> Option<Finding> {
    use super::super::margins::{HELD_TOL_M, pair_name, split_pairs};
    let seat = |b: &crate::collision::CellBody| b.kind == BodyKind::Floor || col.is_seat(b);
    let home = &cell.targets.home;
    let mut scratch = Scratch::default();
    let constant = col.min_clearance_where(home, &mut scratch, |l, b| {
        col.pair_is_constant(l, b) && !(l == LinkId::Base && seat(b))
    });
    let held = split_pairs(col, home, &mut scratch).held;
    let (p, is_held) = match (constant, held) {
        (Some(c), Some(h)) if h.clearance_m < c.clearance_m => (h, true),
        (Some(c), _) => (c, false),
        (None, Some(h)) => (h, true),
        (None, None) => return None,
    };
    let need_m = cell.thresholds.clearance_m;
    let name = pair_name(col, &p);
    let tol_mm = 1e3 * HELD_TOL_M;
    let f = if p.clearance_m >= need_m {
        let what = if is_held {
            format!(
                "the closest pair the configuration hardly changes (within {tol_mm:.0} mm) is {name}, {:.3} m at home",
                p.clearance_m
            )
        } else {
            format!(
                "the closest pair no configuration changes is {name}, {:.3} m",
                p.clearance_m
            )
        };
        Finding::new(
            CheckKind::Layout,
            Subject::RobotMounting,
            Outcome::Pass,
            format!(
                "robot mounting: {what} ≥ {need_m:.3} m (checked once, left out of the targets' clearance)"
            ),
        )
    } else {
        let how = if is_held {
            format!("at home (a piece the configuration hardly moves: within {tol_mm:.0} mm)")
        } else {
            "in every configuration".into()
        };
        Finding::new(
            CheckKind::Layout,
            Subject::RobotMounting,
            Outcome::Fail,
            format!(
                "robot mounting: {name} is {:.3} m apart {how}, < {need_m:.3} m required",
                p.clearance_m
            ),
        )
        .binding(col.describe(&p))
    };
    Some(f)
}
