//! The moves of the cycle as `verify` reports them: each move of the certified cycle
//! ([`crate::motion::CyclePlan`]) with its method (direct, planned with its waypoints,
//! or blocked), its timing (duration, slowest joint, which limit) and the certificate of
//! the path it follows (the lever-arm step bound with the clearance margin, see
//! [`crate::motion::path`]), and the cycle time they add up to.

use serde::Serialize;

use crate::collision::{CollisionModel, LinkId};
use crate::math::Joints;
use crate::motion::path::{ContactPair, SegmentCheck, required_words};
use crate::motion::{CycleMove, LimitKind, Load, MoveId, MoveKind, MoveMethod, TargetId};

use super::Subject;

/// One checked move.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MoveCheck {
    /// Start target.
    pub from: TargetId,
    /// Goal target.
    pub to: TargetId,
    /// `direct` (the straight joint-space segment), `planned` (a path around what
    /// blocks it) or `blocked` (no collision-free path found within the budget).
    pub method: MoveKind,
    /// Interior waypoints of a planned path (0 otherwise).
    pub waypoints: usize,
    /// The planned path, start and goal included (rad); empty otherwise.
    pub path_rad: Vec<Joints>,
    /// A planned path is timed with blends (the arm does not stop at its waypoints).
    pub blended: bool,
    /// The cell bodies that block the direct segment: what a planned path avoids, or
    /// what blocks a blocked move (`obstacle 'wall'`).
    pub avoided: Vec<String>,
    /// The planning budget spent without finding a path (ms), for a blocked move.
    pub plan_budget_ms: Option<f64>,
    /// Duration of the timed trajectory (s).
    pub duration_s: f64,
    /// The joint (1-based) whose limit sets the duration (for a path: of its slowest
    /// segment).
    pub slowest_joint: usize,
    /// Which of its limits: `speed`, `acceleration` or `jerk`.
    pub limited_by: LimitKind,
    /// Largest joint change between start and goal (rad).
    pub max_delta_rad: f64,
    /// Collision checks along the path.
    pub checks: usize,
    /// Bound on the motion of any robot point between two checks (m).
    pub step_bound_m: f64,
    /// Allowance for the trajectory leaving the checked path (blends, time
    /// synchronisation), `Σ rᵢ·δᵢ` (m).
    pub deviation_m: f64,
    /// Clearance every check needs, `max(threshold, step/2) + deviation` (m).
    pub required_clearance_m: f64,
    /// Self-clearance every check needs (m).
    pub required_self_clearance_m: f64,
    /// Smallest robot–cell clearance along the path (m).
    pub min_clearance_m: Option<f64>,
    /// Where it occurs, in words, with the path fraction.
    pub min_clearance_at: Option<String>,
    /// The cell body of that pair (internal).
    #[serde(skip)]
    pub min_clearance_body: Option<usize>,
    /// The first blocking body (internal).
    #[serde(skip)]
    pub blocking_body: Option<usize>,
    /// Smallest self-clearance along the path (m).
    pub min_self_clearance_m: Option<f64>,
    /// Where it occurs.
    pub min_self_clearance_at: Option<String>,
    /// The first contact along the path, in words, when there is one.
    pub first_contact: Option<String>,
    /// Certified with the part on the tool (the lift and the transfer).
    pub carrying: bool,
}

/// A link's name in a move's report: the tool tip of a move that carries the part is
/// named with it (the part is one of the tip's pieces).
pub fn link_name(col: &CollisionModel, link: LinkId, carrying: bool) -> &str {
    match link {
        LinkId::Tip if carrying => "tcp tip with the carried part",
        l => col.link_name(l),
    }
}

fn contact(col: &CollisionModel, c: &SegmentCheck, carrying: bool) -> Option<String> {
    c.first_contact.as_ref().map(|c| {
        let what = match &c.pair {
            ContactPair::Cell(p) => col.describe_as(p, link_name(col, p.link, carrying)),
            ContactPair::Links(p) => format!(
                "{} hits {}",
                link_name(col, p.a, carrying),
                link_name(col, p.b, carrying)
            ),
        };
        format!("{what} {}", c.at)
    })
}

/// Why a path's certificate `c` fails, in words: its first contact, else its smallest
/// clearance or self-clearance under the requirement; `None` when it passes.
pub fn why_uncertified(col: &CollisionModel, c: &SegmentCheck, carrying: bool) -> Option<String> {
    if let Some(hit) = contact(col, c, carrying) {
        return Some(format!("collision: {hit}"));
    }
    let name = |l: LinkId| link_name(col, l, carrying);
    if let Some(p) = c
        .min_clearance
        .filter(|p| p.pair.clearance_m < c.required_clearance_m)
    {
        return Some(format!(
            "clearance {:.4} m < {}: {} {}",
            p.pair.clearance_m,
            required_words(c.required_clearance_m, c.deviation_m),
            col.describe_as(&p.pair, name(p.pair.link)),
            p.at
        ));
    }
    c.min_self_clearance
        .filter(|p| p.pair.clearance_m < c.required_self_clearance_m)
        .map(|p| {
            format!(
                "self-clearance {:.4} m < {}: {} – {} {}",
                p.pair.clearance_m,
                required_words(c.required_self_clearance_m, c.deviation_m),
                name(p.pair.a),
                name(p.pair.b),
                p.at
            )
        })
}

impl MoveCheck {
    /// The report of a move of the certified cycle.
    pub fn of(mv: &CycleMove, col: &CollisionModel) -> Self {
        let c = &mv.cert;
        let carrying = Load::of(&mv.from, &mv.to).carries();
        let name = |l: LinkId| link_name(col, l, carrying);
        let (a, b) = (mv.trajectory.start(), mv.trajectory.goal());
        let (path_rad, blended, budget) = match &mv.method {
            MoveMethod::Planned { waypoints, blended } => (waypoints.clone(), *blended, None),
            MoveMethod::Blocked { budget_ms, .. } => (Vec::new(), false, Some(*budget_ms)),
            MoveMethod::Direct => (Vec::new(), false, None),
        };
        Self {
            from: mv.from.clone(),
            to: mv.to.clone(),
            method: mv.method.kind(),
            waypoints: mv.method.interior_waypoints(),
            path_rad,
            blended,
            avoided: mv
                .avoided
                .iter()
                .map(|&i| col.bodies()[i].kind.to_string())
                .collect(),
            plan_budget_ms: budget,
            duration_s: mv.duration_s(),
            slowest_joint: mv.limiting.0 + 1,
            limited_by: mv.limiting.1,
            max_delta_rad: (0..6).map(|i| (b[i] - a[i]).abs()).fold(0.0, f64::max),
            checks: c.checks,
            step_bound_m: c.step_bound_m,
            deviation_m: c.deviation_m,
            required_clearance_m: c.required_clearance_m,
            required_self_clearance_m: c.required_self_clearance_m,
            min_clearance_m: c.min_clearance.map(|p| p.pair.clearance_m),
            min_clearance_at: c
                .min_clearance
                .map(|p| format!("{} {}", col.describe_as(&p.pair, name(p.pair.link)), p.at)),
            min_clearance_body: c.min_clearance.map(|p| p.pair.body),
            blocking_body: mv.avoided.first().copied(),
            min_self_clearance_m: c.min_self_clearance.map(|p| p.pair.clearance_m),
            min_self_clearance_at: c.min_self_clearance.map(|p| {
                format!(
                    "{} – {}, clearance {:.4} m, {}",
                    name(p.pair.a),
                    name(p.pair.b),
                    p.pair.clearance_m,
                    p.at
                )
            }),
            first_contact: contact(col, c, carrying),
            carrying,
        }
    }

    /// `from -> to`.
    pub fn id(&self) -> MoveId {
        MoveId::new(self.from.clone(), self.to.clone())
    }

    /// Whether the path is certified: not blocked, no contact, and every clearance
    /// meets what the step bound and the deviation allowance ask at every check.
    pub fn passes(&self) -> bool {
        self.method != MoveKind::Blocked
            && self.first_contact.is_none()
            && self
                .min_clearance_m
                .is_none_or(|c| c >= self.required_clearance_m)
            && self
                .min_self_clearance_m
                .is_none_or(|c| c >= self.required_self_clearance_m)
    }

    /// The avoided/blocking bodies in words (`obstacle 'wall', the conveyor`).
    pub fn avoided_list(&self) -> String {
        if self.avoided.is_empty() {
            "no cell body (the arm itself)".into()
        } else {
            self.avoided.join(", ")
        }
    }
}

/// The cycle time of one colour.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleTime {
    /// The colour.
    pub color: String,
    /// Its bin.
    pub bin: String,
    /// The moves of the cycle, or its two blends.
    pub moves: Vec<Subject>,
    /// Sum of the move durations (s).
    pub motion_s: f64,
    /// Gripper actuation, twice (grip and release) (s).
    pub actuation_s: f64,
    /// What the controller adds ([`super::timing`]): its settle waits, the perception
    /// latency, the mean change of the motion from its corrections (cube yaw and
    /// position, drop cell) and the physics step (s).
    #[serde(default)]
    pub controller_s: f64,
    /// `motion_s + actuation_s + controller_s` (s).
    pub cycle_s: f64,
    /// The slowest move of the cycle and its slowest joint, in words.
    pub slowest: String,
    /// The cycle passes the pick approach without stopping (both blends certified:
    /// [`crate::motion::CycleBlend`]); `moves` are then the two blends.
    pub blended: bool,
    /// The same cycle stopping at the pick approach, actuation and the controller's
    /// time included (s).
    pub stop_and_go_s: f64,
}
