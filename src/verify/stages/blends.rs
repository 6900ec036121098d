//! The blends stage: each blend through the pick approach
//! ([`crate::motion::CycleBlend`]), certified on its timed trajectory. Only certified
//! blends are kept by the plan; a pair whose blend does not certify stops at the pick
//! approach and is timed so (the moves stage covers its two moves, with the part where
//! they carry it), and a note says which blend and why
//! ([`crate::motion::RejectedBlend`]): its certificate failed, or it was not tried
//! because one of its moves is planned, blocked or failing, or no overlap fits.

use crate::motion::{BlendRejection, MoveMethod};

use super::super::motion::why_uncertified;
use super::super::{CheckKind, Finding, Outcome, Subject};
use super::{Context, Stage};

pub(super) const STAGE: Stage = Stage {
    name: "blends",
    run,
};

fn run(cx: &mut Context) -> Vec<Finding> {
    let (cycle, ik, _) = cx.plan();
    let mut out = Vec::new();
    for b in &cycle.blends {
        let c = &b.cert;
        out.push(Finding::new(
            CheckKind::Motion,
            Subject::Blend(b.id()),
            Outcome::Pass,
            format!(
                "blend {}: no stop at {}, {:.2} s instead of {:.2} s ({:.2} s overlap); the timed trajectory collision-free{}, clearance ≥ {:.3} m; {} checks ≤ {:.4} m apart",
                b.id(),
                b.via,
                b.duration_s(),
                b.stop_and_go_s,
                b.overlap_s,
                if b.carrying { " with the carried cube" } else { "" },
                c.min_clearance.map_or(f64::INFINITY, |p| p.pair.clearance_m),
                c.checks,
                c.step_bound_m
            ),
        ));
    }
    for r in &cycle.rejected_blends {
        let why = match &r.why {
            BlendRejection::Uncertified(cert) => {
                let why = why_uncertified(ik.col(), cert, r.carrying)
                    .unwrap_or_else(|| "its certificate did not pass".into());
                format!(
                    "not used: the timed trajectory{} does not certify ({why}); the cycle stops at {} there, on its two certified moves",
                    if r.carrying {
                        " with the carried cube"
                    } else {
                        ""
                    },
                    r.id.via
                )
            }
            BlendRejection::NotDirect(id) => {
                let how = match cycle.find(&id.from, &id.to).map(|m| &m.method) {
                    Some(MoveMethod::Planned { .. }) => {
                        "planned around what blocks the straight move"
                    }
                    Some(MoveMethod::Blocked { .. }) => {
                        "without a collision-free path within the planning budget"
                    }
                    _ => "not collision-free",
                };
                format!(
                    "not tried: the move {id} is {how}, and a blend joins two direct moves; the cycle stops at {} there",
                    r.id.via
                )
            }
            BlendRejection::NoOverlap => format!(
                "not tried: no overlap of its two moves fits the joints' limits; the cycle stops at {} there, on its two certified moves",
                r.id.via
            ),
        };
        out.push(Finding::new(
            CheckKind::Motion,
            Subject::Blend(r.id.clone()),
            Outcome::Warn,
            format!("blend {}: {why}", r.id),
        ));
    }
    out
}
