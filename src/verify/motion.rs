//! The moves of the cycle as 3-4-5 quintics in joint space, checked for collision
//! along the whole path, and the cycle time they add up to.
//!
//! ## The path-check step bound
//! A quintic move is `q(t) = q₀ + Δ·s(t)` with `s` monotone from 0 to 1, so its path in
//! joint space is the straight segment from `q₀` to `q₁`, whatever the timing. The path
//! is checked at `s_k = k/N`, `k = 0…N`. Between two checks joint `i` turns by
//! `|Δᵢ|/N`. A point at distance `ρ` from joint `i`'s axis moves by at most `ρ·|δqᵢ|`
//! under that rotation (arc ≥ chord), and the displacements of the joints add, so no
//! point of any link moves by more than `Σᵢ rᵢ·|Δᵢ|/N`, where the **lever arm** `rᵢ`
//! bounds the distance from joint `i`'s axis to any point of a link it moves:
//! `rᵢ = max over links in DH frames f ≥ i of (Σ_{k=i}^{f} (|a_k| + |d_k|) + extent)`,
//! the DH offsets bounding the distance from the joint's origin to the link's frame
//! origin and `extent` (`LinkPrimitive::extent_from_origin_m`) the link's surface
//! beyond it, tool included. `N = ⌈Σᵢ rᵢ·|Δᵢ| / path_check_step_m⌉`, so every point
//! moves by at most `path_check_step_m` between two checks.
//!
//! The same bound holds for the relative motion of two links (only the joints between
//! them move one relative to the other). If a point moves at most `h` between two
//! checks, a pair whose clearance is above `h/2` at both ends of a step cannot touch in
//! between; so a move passes when every check has clearance (to the cell and between
//! links) of at least `max(threshold, h/2)`: a certificate for the continuous path, not
//! only for the samples. The lever arms and the general certification (polylines,
//! blends, timed trajectories) live in [`crate::motion::path`].

use serde::{Deserialize, Serialize};

use crate::collision::{CollisionModel, Scratch};
use crate::math::Joints;
use crate::model::Cell;
use crate::sim::{PEAK_ACC_FACTOR, PEAK_VEL_FACTOR, QuinticMove};

pub use crate::motion::path::{cartesian_bound_m, lever_arms_m};

/// One checked move.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MoveCheck {
    /// Start target id.
    pub from: String,
    /// Goal target id.
    pub to: String,
    /// Duration of the fastest quintic within the joint limits (s).
    pub duration_s: f64,
    /// The joint (1-based) whose limit sets the duration.
    pub slowest_joint: usize,
    /// Which of its limits: `speed` or `acceleration`.
    pub limited_by: String,
    /// Largest joint change (rad).
    pub max_delta_rad: f64,
    /// Collision checks along the path.
    pub checks: usize,
    /// Bound on the motion of any robot point between two checks (m).
    pub step_bound_m: f64,
    /// Smallest robot–cell clearance along the path (m).
    pub min_clearance_m: Option<f64>,
    /// Where it occurs, in words, with the path fraction.
    pub min_clearance_at: Option<String>,
    /// The cell body of that pair (internal).
    #[serde(skip)]
    pub min_clearance_body: Option<usize>,
    /// Smallest self-clearance along the path (m).
    pub min_self_clearance_m: Option<f64>,
    /// Where it occurs.
    pub min_self_clearance_at: Option<String>,
    /// The first contact along the path, in words, when there is one.
    pub first_contact: Option<String>,
}

/// Times and checks the move `a → b` (configurations in rad).
pub fn check_move(
    cell: &Cell,
    col: &CollisionModel,
    lever_m: &[f64; 6],
    (from, a): (&str, &Joints),
    (to, b): (&str, &Joints),
    scratch: &mut Scratch,
) -> MoveCheck {
    let l = &cell.robot.limits;
    let mv = QuinticMove::timed(*a, *b, &l.speed_rad_s, &l.accel_rad_s2, 0.0);
    let delta: Joints = std::array::from_fn(|i| b[i] - a[i]);
    let mut slowest = (0usize, 0.0f64, "speed");
    for i in 0..6 {
        let d = delta[i].abs();
        let t_vel = PEAK_VEL_FACTOR * d / l.speed_rad_s[i];
        let t_acc = (PEAK_ACC_FACTOR * d / l.accel_rad_s2[i]).sqrt();
        if t_vel > slowest.1 {
            slowest = (i, t_vel, "speed");
        }
        if t_acc > slowest.1 {
            slowest = (i, t_acc, "acceleration");
        }
    }
    let h = cell.thresholds.path_check_step_m;
    let total_m = cartesian_bound_m(lever_m, &delta);
    let n = ((total_m / h).ceil() as usize).max(1);
    let mut out = MoveCheck {
        from: from.into(),
        to: to.into(),
        duration_s: mv.duration_s,
        slowest_joint: slowest.0 + 1,
        limited_by: slowest.2.into(),
        max_delta_rad: delta.iter().map(|d| d.abs()).fold(0.0, f64::max),
        checks: n + 1,
        step_bound_m: total_m / n as f64,
        min_clearance_m: None,
        min_clearance_at: None,
        min_clearance_body: None,
        min_self_clearance_m: None,
        min_self_clearance_at: None,
        first_contact: None,
    };
    for k in 0..=n {
        let s = k as f64 / n as f64;
        let q: Joints = std::array::from_fn(|i| a[i] + delta[i] * s);
        let rep = col.report(&q, scratch);
        if let Some(p) = rep.min_clearance
            && out.min_clearance_m.is_none_or(|c| p.clearance_m < c)
        {
            out.min_clearance_m = Some(p.clearance_m);
            out.min_clearance_body = Some(p.body);
            out.min_clearance_at = Some(format!(
                "{} at {:.0} % of the move",
                col.describe(&p),
                100.0 * s
            ));
        }
        if let Some(p) = rep.min_self_clearance
            && out.min_self_clearance_m.is_none_or(|c| p.clearance_m < c)
        {
            out.min_self_clearance_m = Some(p.clearance_m);
            out.min_self_clearance_at = Some(format!(
                "{} – {}, clearance {:.4} m, at {:.0} % of the move",
                p.a,
                p.b,
                p.clearance_m,
                100.0 * s
            ));
        }
        if rep.in_collision && out.first_contact.is_none() {
            let what = rep
                .cell_contacts
                .first()
                .map(|c| col.describe(c))
                .or_else(|| {
                    rep.self_contacts
                        .first()
                        .map(|p| format!("{} hits {}", p.a, p.b))
                })
                .unwrap_or_default();
            out.first_contact = Some(format!("{what} at {:.0} % of the move", 100.0 * s));
        }
    }
    out
}

impl MoveCheck {
    /// `move from → to` id.
    pub fn id(&self) -> String {
        format!("{} -> {}", self.from, self.to)
    }

    /// Whether the path is certified: no contact, and the clearance to the cell and
    /// between links meets what [`MoveCheck::required_m`] asks at every check.
    pub fn passes(&self, t: &crate::model::Thresholds) -> bool {
        let need_c = Self::required_m(t.clearance_m, self.step_bound_m);
        let need_s = Self::required_m(t.self_clearance_m, self.step_bound_m);
        self.first_contact.is_none()
            && self.min_clearance_m.is_none_or(|c| c >= need_c)
            && self.min_self_clearance_m.is_none_or(|c| c >= need_s)
    }

    /// Clearance the path needs at every check: the threshold, or half the step bound if
    /// that is larger (see the module docs).
    pub fn required_m(threshold_m: f64, step_bound_m: f64) -> f64 {
        threshold_m.max(0.5 * step_bound_m)
    }
}

/// The cycle time of one colour.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CycleTime {
    /// The colour.
    pub color: String,
    /// Its bin.
    pub bin: String,
    /// The moves of the cycle (ids).
    pub moves: Vec<String>,
    /// Sum of the move durations (s).
    pub motion_s: f64,
    /// Gripper actuation, twice (grip and release) (s).
    pub actuation_s: f64,
    /// `motion_s + actuation_s` (s).
    pub cycle_s: f64,
    /// The slowest move of the cycle and its slowest joint, in words.
    pub slowest: String,
}
