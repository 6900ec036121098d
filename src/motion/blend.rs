//! Blends through the pick approach.
//!
//! The cycle stops at the pick approach twice: after the lift (pick → pick approach →
//! drop) and before the descent (drop → pick approach → pick). Where both moves of
//! such a pair are direct and certified, [`CyclePlan::new`](super::CyclePlan::new) also builds the pair as one
//! trajectory that passes the pick approach without stopping
//! ([`PathTrajectory::overlapped`]: the second move starts before the first has ended,
//! within every joint's speed, acceleration and jerk limit) and certifies that timed
//! trajectory itself ([`certify_timed`](super::path::certify_timed): samples in time,
//! the lever-arm step bound, the cell's clearances). The carrying blend (pick → drop)
//! is certified with the part on the tool, as the lift and the transfer are
//! ([`super::carry`]). The overlap
//! is at most [`PICK_SIDE_OVERLAP`] of the vertical pick move, so the arm moves sideways
//! only
//! once the part (lift) or the cup (descent) is at least half the approach height
//! above the belt's cube: the cube waiting on the belt is not in the collision model.
//! A blend whose certificate fails is tried with half the overlap, twice; then the pair
//! is left to stop at the pick approach ([`CyclePlan::blend`](super::CyclePlan::blend) is `None`). Blends are
//! built for the vacuum gripper only: the RG2 stops above the pick to turn to the
//! cube's yaw and waits there for its fingers to settle before the transfer.

use crate::collision::Scratch;
use crate::model::MotionProfile;

use super::carry::Load;
use super::id::{BlendId, MoveId, TargetId};
use super::ik::CellIk;
use super::moves::{CycleMove, MoveMethod, Timing};
use super::path::{SegmentCheck, certify_timed, lever_arms_m};
use super::profile::{PathTrajectory, Trajectory};

/// Largest overlap of a blend through the pick approach, as a fraction of the vertical
/// pick move's duration: the sideways motion starts (lift) or ends (descent) while the
/// vertical move is at most half done, so only above half the approach height (module
/// docs).
pub const PICK_SIDE_OVERLAP: f64 = 0.5;

/// Two moves of the cycle through their shared waypoint without stopping, certified.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleBlend {
    /// Start target (`pick` or a bin's drop).
    pub from: TargetId,
    /// The waypoint passed without stopping (`pick/approach`).
    pub via: TargetId,
    /// Goal target.
    pub to: TargetId,
    /// The timed trajectory ([`Trajectory::Path`] of an overlapped path).
    pub trajectory: Trajectory,
    /// How long the two moves overlap (s).
    pub overlap_s: f64,
    /// The two moves stopping at `via` (s).
    pub stop_and_go_s: f64,
    /// The certificate of the timed trajectory ([`certify_timed`]).
    pub cert: SegmentCheck,
    /// Certified with the carried cube on the tool.
    pub carrying: bool,
}

impl CycleBlend {
    /// `from -> to (through via)`.
    pub fn id(&self) -> BlendId {
        BlendId {
            from: self.from.clone(),
            via: self.via.clone(),
            to: self.to.clone(),
        }
    }

    /// Duration (s).
    pub fn duration_s(&self) -> f64 {
        self.trajectory.duration_s()
    }
}

/// A blend through the pick approach the cycle does without: it stops at the pick
/// approach there, on its two moves (certified on their own).
#[derive(Clone, Debug, PartialEq)]
pub struct RejectedBlend {
    /// Which blend.
    pub id: BlendId,
    /// Tried (or it would be) with the carried cube on the tool.
    pub carrying: bool,
    /// Why not.
    pub why: BlendRejection,
}

/// Why a blend through the pick approach is not used.
#[derive(Clone, Debug, PartialEq)]
pub enum BlendRejection {
    /// Tried, and the certificate of its last try (the smallest overlap tried) did not
    /// pass.
    Uncertified(SegmentCheck),
    /// Not tried: this move of the pair is not a certified direct move (planned around
    /// something, blocked, or failing); a blend joins two direct moves.
    NotDirect(MoveId),
    /// Not tried: no overlap of the two moves fits the joints' limits.
    NoOverlap,
}

/// The blends through the pick approach of a vacuum cycle (module docs).
pub(super) fn blends(
    ik: &CellIk,
    moves: &[CycleMove],
    timing: &Timing,
    scratch: &mut Scratch,
) -> (Vec<CycleBlend>, Vec<RejectedBlend>) {
    let cell = ik.cell();
    let t = &cell.thresholds;
    if timing.kind != MotionProfile::TimeOptimal {
        return (Vec::new(), Vec::new());
    }
    let carry = ik.carry();
    let bare_lever_m = lever_arms_m(ik.col());
    // A pair's move, or the move a blend cannot start from (`None`: not planned).
    let find = |from: &TargetId, to: &TargetId| -> Result<&CycleMove, Option<MoveId>> {
        let m = moves
            .iter()
            .find(|m| &m.from == from && &m.to == to)
            .ok_or(None)?;
        if m.method == MoveMethod::Direct && m.certified() {
            Ok(m)
        } else {
            Err(Some(MoveId::new(from.clone(), to.clone())))
        }
    };
    let (pa, pick) = (&TargetId::PickApproach, &TargetId::Pick);
    let mut out = Vec::new();
    let mut rejected = Vec::new();
    for bin in &cell.bins {
        let drop = TargetId::BinDrop(bin.id.clone());
        for carrying in [true, false] {
            let (from, to) = if carrying {
                (pick, &drop)
            } else {
                (&drop, pick)
            };
            let id = BlendId {
                from: from.clone(),
                via: pa.clone(),
                to: to.clone(),
            };
            let (m1, m2) = match (find(from, pa), find(pa, to)) {
                (Ok(m1), Ok(m2)) => (m1, m2),
                (Err(Some(m)), _) | (_, Err(Some(m))) => {
                    rejected.push(RejectedBlend {
                        id,
                        carrying,
                        why: BlendRejection::NotDirect(m),
                    });
                    continue;
                }
                _ => continue,
            };
            let (col, lever) = match carry.model(Load::of(&m1.from, &m2.to)) {
                Some(g) => g,
                None => (ik.col(), &bare_lever_m),
            };
            let w = [
                m1.trajectory.start(),
                m1.trajectory.goal(),
                m2.trajectory.goal(),
            ];
            let pick_side = if carrying { m1 } else { m2 };
            let mut cap_s = PICK_SIDE_OVERLAP * pick_side.duration_s();
            let stop_and_go_s = m1.duration_s() + m2.duration_s();
            let mut last_fail = Some(BlendRejection::NoOverlap);
            for _try in 0..3 {
                let Ok(p) = PathTrajectory::overlapped(&w, &timing.limits, &[cap_s]) else {
                    break;
                };
                let overlap_s = p.overlaps_s().first().copied().unwrap_or(0.0);
                if overlap_s <= 0.0 {
                    break;
                }
                let tr = Trajectory::Path(p);
                let cert = certify_timed(
                    col,
                    lever,
                    |t_s| tr.sample(t_s).q,
                    tr.duration_s(),
                    &tr.speed_bound_rad_s(&timing.limits),
                    t.clearance_m,
                    t.self_clearance_m,
                    t.path_check_step_m,
                    scratch,
                );
                let cert = if carrying {
                    carry.certify_lift(cell, timing, &tr, cert, scratch)
                } else {
                    cert
                };
                if cert.passes() {
                    out.push(CycleBlend {
                        from: m1.from.clone(),
                        via: m1.to.clone(),
                        to: m2.to.clone(),
                        trajectory: tr,
                        overlap_s,
                        stop_and_go_s,
                        cert,
                        carrying,
                    });
                    last_fail = None;
                    break;
                }
                last_fail = Some(BlendRejection::Uncertified(cert));
                cap_s = 0.5 * overlap_s;
            }
            if let Some(why) = last_fail {
                rejected.push(RejectedBlend { id, carrying, why });
            }
        }
    }
    (out, rejected)
}
