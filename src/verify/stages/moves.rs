//! The moves stage: every move of the certified cycle ([`crate::motion::CyclePlan`]):
//! home → pick approach once, then pick approach ⇄ pick and pick approach ⇄ each drop.
//! The transfer goes straight from the pick approach to the drop pose, as the
//! simulation's controller does (its whole path is certified, so no stop above the bin
//! is needed); the bin approach is checked as a target only. A move passes when its
//! path is collision-free with the clearance its step bound and deviation allowance
//! ask at every check ([`MoveCheck::passes`]).

use crate::collision::CollisionModel;
use crate::model::Cell;
use crate::motion::path::required_words;
use crate::motion::{CycleMove, MoveKind};

use super::super::{CheckKind, Finding, Fixture, MoveCheck, Outcome, Subject};
use super::{Context, Stage};

pub(super) const STAGE: Stage = Stage { name: "moves", run };

fn run(cx: &mut Context) -> Vec<Finding> {
    let cell = cx.cell;
    let (cycle, solver, _) = cx.plan();
    let col = solver.col();
    let mut checks = Vec::new();
    let mut findings = Vec::new();
    for mv in &cycle.moves {
        let m = MoveCheck::of(mv, col);
        findings.push(move_finding(&m, cell, col));
        checks.push(m);
    }
    cx.ev.moves = checks;
    findings
}

/// The finding of one planned move, as this stage words it.
pub(super) fn judge(mv: &CycleMove, cell: &Cell, col: &CollisionModel) -> Finding {
    move_finding(&MoveCheck::of(mv, col), cell, col)
}

/// Duration, slowest joint, checks and allowance, in words.
fn timing_words(m: &MoveCheck) -> String {
    format!(
        "{:.2} s, slowest joint {} ({}-limited), {} checks ≤ {:.4} m apart{}",
        m.duration_s,
        m.slowest_joint,
        m.limited_by,
        m.checks,
        m.step_bound_m,
        if m.deviation_m > 0.0 {
            format!(", {:.4} m allowance for leaving the path", m.deviation_m)
        } else {
            String::new()
        }
    )
}

/// How the move goes, in words (`direct, ` or `planned around … (…), `), after what it
/// carries (`carrying the part, `).
fn method_words(m: &MoveCheck) -> String {
    let load = if m.carrying {
        "carrying the part, "
    } else {
        ""
    };
    let how: String = match m.method {
        MoveKind::Planned => format!(
            "planned around {} ({} waypoint{}, {}), ",
            m.avoided_list(),
            m.waypoints,
            if m.waypoints == 1 { "" } else { "s" },
            if m.blended {
                "blended, no stop"
            } else {
                "stopping at each"
            }
        ),
        MoveKind::Direct | MoveKind::Blocked => "direct, ".into(),
    };
    format!("{load}{how}")
}

/// The finding of a blocked move: no path within the budget, what blocks the direct one.
fn blocked(m: &MoveCheck) -> Finding {
    let why = m
        .first_contact
        .as_ref()
        .map(|c| format!("collision along the path: {c}"))
        .or_else(|| {
            m.min_clearance_at.as_ref().map(|c| {
                format!(
                    "clearance below the {}: {c}",
                    required_words(m.required_clearance_m, m.deviation_m)
                )
            })
        })
        .unwrap_or_default();
    Finding::new(
        CheckKind::Motion,
        Subject::Move(m.id()),
        Outcome::Fail,
        format!(
            "move {}: {}no collision-free path found within the {:.0} ms planning budget; in the direct path: {} ({why})",
            m.id(),
            if m.carrying { "carrying the part, " } else { "" },
            m.plan_budget_ms.unwrap_or(0.0),
            m.avoided_list()
        ),
    )
    .binding(why)
}

/// The finding of one checked move, with the fixture to blame when it fails.
fn move_finding(m: &MoveCheck, cell: &Cell, col: &CollisionModel) -> Finding {
    let how = method_words(m);
    let fail = |message: String, binding: String| {
        Finding::new(
            CheckKind::Motion,
            Subject::Move(m.id()),
            Outcome::Fail,
            message,
        )
        .binding(binding)
    };
    let f = if m.method == MoveKind::Blocked {
        blocked(m)
    } else if let Some(c) = &m.first_contact {
        fail(
            format!("move {}: {how}collision along the path: {c}", m.id()),
            c.clone(),
        )
    } else if m
        .min_clearance_m
        .is_some_and(|c| c < m.required_clearance_m)
    {
        let at = m.min_clearance_at.clone().unwrap_or_default();
        fail(
            format!(
                "move {}: {how}clearance along the path {:.4} m < {}: {at}",
                m.id(),
                m.min_clearance_m.unwrap_or(0.0),
                required_words(m.required_clearance_m, m.deviation_m)
            ),
            at,
        )
    } else if m
        .min_self_clearance_m
        .is_some_and(|c| c < m.required_self_clearance_m)
    {
        let at = m.min_self_clearance_at.clone().unwrap_or_default();
        fail(
            format!(
                "move {}: {how}self-clearance along the path {:.4} m < {}: {at}",
                m.id(),
                m.min_self_clearance_m.unwrap_or(0.0),
                required_words(m.required_self_clearance_m, m.deviation_m)
            ),
            at,
        )
    } else {
        return Finding::new(
            CheckKind::Motion,
            Subject::Move(m.id()),
            Outcome::Pass,
            format!(
                "move {}: {how}collision-free, clearance ≥ {:.3} m; {}",
                m.id(),
                m.min_clearance_m.unwrap_or(f64::INFINITY),
                timing_words(m)
            ),
        );
    };
    let body = m
        .blocking_body
        .or(m.min_clearance_body)
        .and_then(|b| Fixture::of_body(cell, &col.bodies()[b].kind));
    f.fixture(body)
}
