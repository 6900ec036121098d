//! Margins of one configuration at a target, and the thresholds they are held to.
//!
//! | margin | how it is computed | threshold |
//! |---|---|---|
//! | `reach_slack_m` | the shoulder → wrist-1 distance `r = |o3 − o1|` (DH frame origins; the planar 2R part of the arm) against the annulus it must lie in: `min(|a2|+|a3| − r, r − ||a2|−|a3||)`; for an unreachable target, minus the analytic IK's `Unreachable::by_m` | `reach_slack_m` |
//! | `joint_slack_rad` (+ `joint_slack_joint`, 1-based) | `JointLimits::slack_rad`: the smallest distance of a joint to its lower or upper limit | `joint_slack_rad` |
//! | `clearance_m` (+ `clearance_pair`) | [`closest_moving_pair`]: smallest robot–cell clearance, piece by piece, among the pairs a configuration changes ([`CollisionModel::pair_is_constant`] is false, and turning the joints that move the piece changes it by more than [`HELD_TOL_M`]), named by [`pair_name`] (`wrist 2 ↔ the camera (mount)`); the others are checked once, by the layout check | `clearance_m` |
//! | `self_clearance_m` (+ `self_clearance_pair`) | smallest clearance between non-adjacent links | `self_clearance_m` |
//! | `manipulability` | Yoshikawa `|det J|` of the TCP Jacobian | `manipulability_min` |
//! | `singularity_wrist`, `singularity_elbow`, `singularity_shoulder_m` | `singularity_distances`: `|sin q5|`, `|sin q3|`, wrist-centre distance from the shoulder plane | — |
//! | `singularity` (+ `singularity_binding`) | `min_normalised(|a2|+|a3|)`: the smallest of `|sin q5|`, `|sin q3|`, `shoulder_m / (|a2|+|a3|)` | `singularity_min` |

use serde::{Deserialize, Serialize};

use crate::collision::{CellBody, CellPair, CollisionModel, LinkId, Scratch};
use crate::kinematics::{jacobian_tcp, link_frames, manipulability, singularity_distances};
use crate::math::Joints;
use crate::model::{Cell, Thresholds};

/// Every margin of a target (or of the worst sample of a region). `None` where it could
/// not be computed (no IK solution).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Margins {
    /// Distance to the reach boundary (m); negative: out of reach by that much.
    pub reach_slack_m: Option<f64>,
    /// Smallest distance of a joint to a position limit (rad).
    pub joint_slack_rad: Option<f64>,
    /// Which joint (1-based) has that slack.
    pub joint_slack_joint: Option<usize>,
    /// Smallest robot–cell clearance (m).
    pub clearance_m: Option<f64>,
    /// The pair with that clearance, in words.
    pub clearance_pair: Option<String>,
    /// The cell body of that pair (index into the collision model's bodies; internal).
    #[serde(skip)]
    pub clearance_body: Option<usize>,
    /// Smallest clearance between two non-adjacent links (m).
    pub self_clearance_m: Option<f64>,
    /// The link pair with that clearance.
    pub self_clearance_pair: Option<String>,
    /// Yoshikawa manipulability of the TCP Jacobian.
    pub manipulability: Option<f64>,
    /// Wrist singularity measure `|sin q5|`.
    pub singularity_wrist: Option<f64>,
    /// Elbow singularity measure `|sin q3|`.
    pub singularity_elbow: Option<f64>,
    /// Shoulder singularity distance (m).
    pub singularity_shoulder_m: Option<f64>,
    /// The normalised distance to the nearest singularity.
    pub singularity: Option<f64>,
    /// Which singularity is nearest (`wrist`, `elbow`, `shoulder`).
    pub singularity_binding: Option<String>,
}

/// How far, at most, each joint that moves a piece is turned to see whether the piece's
/// clearance depends on the configuration (rad, ≈ 29°); [`HELD_PROBES`] fractions of it,
/// both ways.
const PROBE_RAD: f64 = 0.5;

/// The fractions of [`PROBE_RAD`] probed.
const HELD_PROBES: [f64; 4] = [0.25, 0.5, 0.75, 1.0];

/// A piece–body clearance that no probe changes by more than this (m) hardly moves with
/// the configuration. The UR housings centred on joint 2's axis are round underneath to
/// 3.4 mm (their hulls' facets) while the upper arm is within about 65° of vertical, so
/// over the floor they read the same at every target. A piece that does move changes by
/// at least `ρ (1 − cos PROBE_RAD)` = 0.12 ρ, even at the bottom of its swing (its lowest
/// point right under the joint's axis, ρ from it): more than this unless ρ < 41 mm.
pub const HELD_TOL_M: f64 = 5e-3;

/// The closest robot–cell pairs at a configuration, split by whether it moves them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct SplitPairs {
    /// The closest pair, piece by piece, that the configuration changes.
    pub moving: Option<CellPair>,
    /// The closest pair held by a piece the configuration hardly changes (see
    /// [`closest_moving_pair`]), when it is closer than `moving`.
    pub held: Option<CellPair>,
}

/// The closest robot–cell pair at `q` whose distance the configuration changes, piece by
/// piece. Left out are the pairs constant for every configuration ([`CollisionModel::pair_is_constant`])
/// and a piece–body pair that at `q` hardly changes: turning any joint that moves the
/// piece by up to ±[`PROBE_RAD`] changes its clearance by at most [`HELD_TOL_M`] (the
/// upper arm's shoulder-side housing, centred on the joint-2 axis, over the floor; the
/// rest of the upper arm still counts). Those read the same for every target and say
/// nothing about it; the layout check reports them once. `None` for a cell with no
/// bodies; when every pair is held, the closest of them.
pub fn closest_moving_pair(
    col: &CollisionModel,
    q: &Joints,
    scratch: &mut Scratch,
) -> Option<CellPair> {
    let s = split_pairs(col, q, scratch);
    s.moving.or(s.held)
}

/// [`closest_moving_pair`], with the closest held pair beside it.
pub(crate) fn split_pairs(col: &CollisionModel, q: &Joints, scratch: &mut Scratch) -> SplitPairs {
    let bodies = col.bodies();
    let mut held: Vec<(CellPair, usize)> = Vec::new();
    loop {
        let found = col.closest_piece_where(q, scratch, |l, piece, b| {
            !col.pair_is_constant(l, b)
                && !held
                    .iter()
                    .any(|(h, k)| h.link == l && *k == piece && std::ptr::eq(b, &bodies[h.body]))
        });
        let Some((p, piece)) = found else {
            return SplitPairs {
                moving: None,
                held: held.first().map(|h| h.0),
            };
        };
        if !is_held(col, q, scratch, &p, piece) {
            return SplitPairs {
                moving: Some(p),
                held: held.first().map(|h| h.0),
            };
        }
        held.push((p, piece));
    }
}

/// Whether piece `piece` of `pair.link` against `pair.body`, `pair.clearance_m` apart
/// at `q`, hardly changes: no joint that moves the piece, turned by any of the probes
/// up to ±[`PROBE_RAD`], changes that clearance by more than [`HELD_TOL_M`].
fn is_held(
    col: &CollisionModel,
    q: &Joints,
    scratch: &mut Scratch,
    pair: &CellPair,
    piece: usize,
) -> bool {
    let body = &col.bodies()[pair.body];
    let only =
        |l: LinkId, k: usize, b: &CellBody| l == pair.link && k == piece && std::ptr::eq(b, body);
    !(0..pair.link.frame()).any(|j| {
        HELD_PROBES.iter().any(|f| {
            [-1.0, 1.0].iter().any(|sign| {
                let mut q2 = *q;
                q2[j] += sign * f * PROBE_RAD;
                col.closest_piece_where(&q2, scratch, only)
                    .is_some_and(|(c, _)| (c.clearance_m - pair.clearance_m).abs() > HELD_TOL_M)
            })
        })
    })
}

/// A robot–cell pair in words, link first: `wrist 2 ↔ the camera (mount)`,
/// `tcp tip ↔ the conveyor (belt)`, `shoulder ↔ the floor`.
pub fn pair_name(col: &CollisionModel, pair: &CellPair) -> String {
    let body = &col.bodies()[pair.body];
    match body.id.split_once('/') {
        Some((_, part)) => format!("{} ↔ {} ({part})", col.link_name(pair.link), body.kind),
        None => format!("{} ↔ {}", col.link_name(pair.link), body.kind),
    }
}

/// The margins, one row each: what `--baseline` compares, what the tolerance analysis
/// collects and what [`Margins::violations`] holds to the thresholds. Each row gives its
/// JSON key, value, threshold, unit and short name; [`MarginKind::ALL`] is table order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum MarginKind {
    /// `reach_slack_m` against `thresholds.reach_slack_m` (m).
    #[serde(rename = "reach_slack_m")]
    ReachSlack,
    /// `joint_slack_rad` against `thresholds.joint_slack_rad` (rad).
    #[serde(rename = "joint_slack_rad")]
    JointSlack,
    /// `clearance_m` against `thresholds.clearance_m` (m).
    #[serde(rename = "clearance_m")]
    Clearance,
    /// `self_clearance_m` against `thresholds.self_clearance_m` (m).
    #[serde(rename = "self_clearance_m")]
    SelfClearance,
    /// `manipulability` against `thresholds.manipulability_min`.
    #[serde(rename = "manipulability")]
    Manipulability,
    /// `singularity` against `thresholds.singularity_min`.
    #[serde(rename = "singularity")]
    Singularity,
    /// `singularity_shoulder_m`, the shoulder singularity distance (m): no threshold of
    /// its own (it is part of `singularity`), compared with a baseline only.
    #[serde(rename = "singularity_shoulder_m")]
    SingularityShoulder,
}

impl MarginKind {
    /// Every margin, in table order.
    pub const ALL: [MarginKind; 7] = [
        Self::ReachSlack,
        Self::JointSlack,
        Self::Clearance,
        Self::SelfClearance,
        Self::Manipulability,
        Self::Singularity,
        Self::SingularityShoulder,
    ];

    /// The words for the margin.
    pub fn label(self) -> &'static str {
        match self {
            Self::ReachSlack => "reach slack",
            Self::JointSlack => "joint-limit slack",
            Self::Clearance => "clearance",
            Self::SelfClearance => "self-clearance",
            Self::Manipulability => "manipulability",
            Self::Singularity => "distance to the singularity",
            Self::SingularityShoulder => "shoulder singularity distance",
        }
    }

    /// The JSON name of the margin in [`Margins`].
    pub fn key(self) -> &'static str {
        match self {
            Self::ReachSlack => "reach_slack_m",
            Self::JointSlack => "joint_slack_rad",
            Self::Clearance => "clearance_m",
            Self::SelfClearance => "self_clearance_m",
            Self::Manipulability => "manipulability",
            Self::Singularity => "singularity",
            Self::SingularityShoulder => "singularity_shoulder_m",
        }
    }

    /// Short name for table columns (`reach`, `clear`).
    pub fn short(self) -> &'static str {
        match self {
            Self::ReachSlack => "reach",
            Self::JointSlack => "joint",
            Self::Clearance => "clear",
            Self::SelfClearance => "self",
            Self::Manipulability => "manip",
            Self::Singularity => "sing",
            Self::SingularityShoulder => "shoulder",
        }
    }

    /// The SI unit of the value (`m`, `rad`, or empty for a ratio).
    pub fn unit(self) -> &'static str {
        match self {
            Self::ReachSlack
            | Self::Clearance
            | Self::SelfClearance
            | Self::SingularityShoulder => "m",
            Self::JointSlack => "rad",
            Self::Manipulability | Self::Singularity => "",
        }
    }

    /// A value in the unit shown to people and that unit's suffix: degrees for the
    /// joint slack, `" m"` for lengths, nothing for ratios.
    pub fn shown(self, value: f64) -> (f64, &'static str) {
        match self.unit() {
            "rad" => (value.to_degrees(), "°"),
            "m" => (value, " m"),
            _ => (value, ""),
        }
    }

    /// Its value in the margins `m` (`None` where not computed).
    pub fn value(self, m: &Margins) -> Option<f64> {
        match self {
            Self::ReachSlack => m.reach_slack_m,
            Self::JointSlack => m.joint_slack_rad,
            Self::Clearance => m.clearance_m,
            Self::SelfClearance => m.self_clearance_m,
            Self::Manipulability => m.manipulability,
            Self::Singularity => m.singularity,
            Self::SingularityShoulder => m.singularity_shoulder_m,
        }
    }

    /// What binds it in the margins `m`, in words: the joint, the pair of bodies, the singularity.
    fn binding(self, m: &Margins) -> Option<String> {
        match self {
            Self::JointSlack => m.joint_slack_joint.map(|j| format!("joint {j}")),
            Self::Clearance => m.clearance_pair.clone(),
            Self::SelfClearance => m.self_clearance_pair.clone(),
            Self::Singularity => m.singularity_binding.clone(),
            Self::ReachSlack | Self::Manipulability | Self::SingularityShoulder => None,
        }
    }

    /// Its threshold in `t`, when it has one.
    pub fn threshold(self, t: &Thresholds) -> Option<f64> {
        match self {
            Self::ReachSlack => Some(t.reach_slack_m),
            Self::JointSlack => Some(t.joint_slack_rad),
            Self::Clearance => Some(t.clearance_m),
            Self::SelfClearance => Some(t.self_clearance_m),
            Self::Manipulability => Some(t.manipulability_min),
            Self::Singularity => Some(t.singularity_min),
            Self::SingularityShoulder => None,
        }
    }
}

impl std::fmt::Display for MarginKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.key())
    }
}

/// A margin below its threshold: the values (SI) and what it is about; the words come
/// from `Display` at the edge (`clearance 0.004 m < 0.010 m (wrist 3 hits …)`).
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// Which margin.
    pub kind: MarginKind,
    /// Its value (m, rad or unitless, as the margin).
    pub value: f64,
    /// The threshold it is below (same unit).
    pub limit: f64,
    /// What binds: the joint (`joint 3`), the pair of bodies, or the singularity.
    pub subject: Option<String>,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (value, unit) = self.kind.shown(self.value);
        let (limit, _) = self.kind.shown(self.limit);
        write!(
            f,
            "{} {value:.3}{unit} < {limit:.3}{unit}",
            self.kind.label()
        )?;
        if let Some(s) = &self.subject {
            write!(f, " ({s})")?;
        }
        Ok(())
    }
}

fn min_opt(a: Option<f64>, b: Option<f64>) -> (Option<f64>, bool) {
    match (a, b) {
        (Some(x), Some(y)) => {
            if y < x {
                (Some(y), true)
            } else {
                (Some(x), false)
            }
        }
        (None, y) => (y, y.is_some()),
        (x, None) => (x, false),
    }
}

impl Margins {
    /// Margins of configuration `q` (rad).
    pub fn at(cell: &Cell, col: &CollisionModel, q: &Joints, scratch: &mut Scratch) -> Self {
        let robot = &cell.robot;
        let frames = link_frames(robot, q);
        // The arm's triangle: shoulder (on axis 2), elbow (on axis 3) and the wrist point
        // (UR: on axis 4 in the arm's plane; a spherical wrist: its centre, DH frame 4).
        let o = |i: usize| frames[i].translation.vector;
        let wrist = if robot.is_ur_layout() { 3 } else { 4 };
        let r_m = (o(wrist) - o(1)).norm();
        let (upper_m, fore_m) = if robot.is_ur_layout() {
            let [_, a2, a3, ..] = robot.lengths_m();
            (a2.abs(), a3.abs())
        } else {
            ((o(2) - o(1)).norm(), (o(4) - o(2)).norm())
        };
        let outer_m = upper_m + fore_m;
        let inner_m = (upper_m - fore_m).abs();
        let (js, jj) = robot.limits.slack_rad(q);
        let rep = col.report(q, scratch);
        let moving = closest_moving_pair(col, q, scratch);
        let sd = singularity_distances(robot, q);
        let norm = sd.min_normalised(outer_m);
        let binding = if norm == sd.wrist {
            "wrist"
        } else if norm == sd.elbow {
            "elbow"
        } else {
            "shoulder"
        };
        Self {
            reach_slack_m: Some((outer_m - r_m).min(r_m - inner_m)),
            joint_slack_rad: Some(js),
            joint_slack_joint: Some(jj + 1),
            clearance_m: moving.map(|p| p.clearance_m),
            clearance_pair: moving.map(|p| pair_name(col, &p)),
            clearance_body: moving.map(|p| p.body),
            self_clearance_m: rep.min_self_clearance.map(|p| p.clearance_m),
            self_clearance_pair: rep
                .min_self_clearance
                .map(|p| col.describe_self_clearance(&p)),
            manipulability: Some(manipulability(&jacobian_tcp(
                robot,
                q,
                &cell.tool.flange_from_tcp,
            ))),
            singularity_wrist: Some(sd.wrist),
            singularity_elbow: Some(sd.elbow),
            singularity_shoulder_m: Some(sd.shoulder_m),
            singularity: Some(norm),
            singularity_binding: Some(binding.into()),
        }
    }

    /// Margins of an unreachable target: only the (negative) reach slack.
    pub fn unreachable(by_m: f64) -> Self {
        Self {
            reach_slack_m: Some(-by_m),
            ..Self::default()
        }
    }

    /// Keeps, margin by margin, the smaller of `self` and `other` (with its pair).
    pub fn keep_worst(&mut self, other: &Margins) {
        self.reach_slack_m = min_opt(self.reach_slack_m, other.reach_slack_m).0;
        let (v, took) = min_opt(self.joint_slack_rad, other.joint_slack_rad);
        self.joint_slack_rad = v;
        if took {
            self.joint_slack_joint = other.joint_slack_joint;
        }
        let (v, took) = min_opt(self.clearance_m, other.clearance_m);
        self.clearance_m = v;
        if took {
            self.clearance_pair.clone_from(&other.clearance_pair);
            self.clearance_body = other.clearance_body;
        }
        let (v, took) = min_opt(self.self_clearance_m, other.self_clearance_m);
        self.self_clearance_m = v;
        if took {
            self.self_clearance_pair
                .clone_from(&other.self_clearance_pair);
        }
        self.manipulability = min_opt(self.manipulability, other.manipulability).0;
        self.singularity_wrist = min_opt(self.singularity_wrist, other.singularity_wrist).0;
        self.singularity_elbow = min_opt(self.singularity_elbow, other.singularity_elbow).0;
        self.singularity_shoulder_m =
            min_opt(self.singularity_shoulder_m, other.singularity_shoulder_m).0;
        let (v, took) = min_opt(self.singularity, other.singularity);
        self.singularity = v;
        if took {
            self.singularity_binding
                .clone_from(&other.singularity_binding);
        }
    }

    /// Every margin below its threshold, as values (see [`Violation`] for the words).
    pub fn violations(&self, t: &Thresholds) -> Vec<Violation> {
        MarginKind::ALL
            .into_iter()
            .filter_map(|kind| {
                let (value, limit) = (kind.value(self)?, kind.threshold(t)?);
                (value < limit).then(|| Violation {
                    kind,
                    value,
                    limit,
                    subject: kind.binding(self),
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::BodyKind;

    /// The violations of a margin set are values (kind, value, limit, subject); the words
    /// are made only by `Display`, and a margin at or above its threshold is no violation.
    #[test]
    fn violations_are_values_worded_at_the_edge() {
        let t = crate::spec::default_cell().thresholds;
        let m = Margins {
            reach_slack_m: Some(t.reach_slack_m),
            joint_slack_rad: Some(0.5 * t.joint_slack_rad),
            joint_slack_joint: Some(3),
            clearance_m: Some(0.004),
            clearance_pair: Some("wrist 3 hits bin 'red'".into()),
            self_clearance_m: None,
            manipulability: Some(1.0),
            singularity: Some(1.0),
            ..Margins::default()
        };
        let v = m.violations(&t);
        let kinds: Vec<MarginKind> = v.iter().map(|x| x.kind).collect();
        assert_eq!(kinds, [MarginKind::JointSlack, MarginKind::Clearance]);
        assert_eq!(v[0].value, 0.5 * t.joint_slack_rad);
        assert_eq!(v[0].limit, t.joint_slack_rad);
        assert_eq!(v[0].subject.as_deref(), Some("joint 3"));
        assert_eq!(v[1].value, 0.004);
        assert_eq!(v[1].limit, t.clearance_m);
        assert_eq!(
            v[1].to_string(),
            format!(
                "clearance 0.004 m < {:.3} m (wrist 3 hits bin 'red')",
                t.clearance_m
            )
        );
        assert_eq!(
            v[0].to_string(),
            format!(
                "joint-limit slack {:.3}° < {:.3}° (joint 3)",
                (0.5 * t.joint_slack_rad).to_degrees(),
                t.joint_slack_rad.to_degrees()
            )
        );
        assert!(Margins::default().violations(&t).is_empty());
    }

    /// The upper arm's shoulder-side housing is centred on joint 2's axis. Over the floor
    /// at home no probe of joints 1 and 2 changes its clearance by more than
    /// `HELD_TOL_M`, so it is held (the layout check reports it) and the closest moving
    /// pair is the tip over the conveyor. It is no constant pair: a full turn of joint 2
    /// brings the tube's end under the axis. Decided from the hulls for every preset.
    #[test]
    fn the_housing_on_the_joint_2_axis_is_held_not_constant() {
        use crate::model::{RobotModel, RobotPreset};
        for preset in [
            RobotPreset::Ur3,
            RobotPreset::Ur5,
            RobotPreset::Ur10,
            RobotPreset::Ur10e,
        ] {
            let mut cell = crate::spec::default_cell();
            let world_from_base = cell.robot.world_from_base;
            cell.robot = RobotModel::from_preset(preset);
            cell.robot.world_from_base = world_from_base;
            let col = CollisionModel::new(&cell).unwrap();
            let mut s = Scratch::default();
            let home = cell.targets.home;
            let split = split_pairs(&col, &home, &mut s);
            let held = split
                .held
                .unwrap_or_else(|| panic!("{preset:?}: {split:?}"));
            let floor = &col.bodies()[held.body];
            assert_eq!(held.link, LinkId::UpperArm, "{preset:?}");
            assert_eq!(floor.kind, BodyKind::Floor, "{preset:?}");
            assert!(!col.pair_is_constant(held.link, floor), "{preset:?}");
            let moving = split.moving.expect("a moving pair");
            assert!(
                moving.clearance_m > held.clearance_m + 0.05,
                "{preset:?}: {moving:?} {held:?}"
            );
            // Piece 0 of the upper arm is the housing.
            let housing_m = |q: &Joints, s: &mut Scratch| {
                col.closest_piece_where(q, s, |l, k, b| {
                    l == LinkId::UpperArm && k == 0 && std::ptr::eq(b, floor)
                })
                .unwrap()
                .0
                .clearance_m
            };
            assert_eq!(housing_m(&home, &mut s), held.clearance_m, "{preset:?}");
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for i in 0..360 {
                let mut q = home;
                q[1] += f64::from(i).to_radians();
                let c = housing_m(&q, &mut s);
                (lo, hi) = (lo.min(c), hi.max(c));
                if i <= 28 || i >= 332 {
                    assert!(
                        (c - held.clearance_m).abs() <= HELD_TOL_M,
                        "{preset:?}: {i}°: {c} vs {}",
                        held.clearance_m
                    );
                }
            }
            assert!(hi - lo > 0.03, "{preset:?}: {lo}..{hi}");
        }
    }

    /// A piece that swings is never held: the tube of the upper arm, at the bottom of
    /// its swing over the floor (its lowest point straight under the joint-2 axis, where
    /// the clearance is stationary), still changes by more than `HELD_TOL_M` within the
    /// probes.
    #[test]
    fn a_swinging_piece_is_never_held() {
        let cell = crate::spec::default_cell();
        let col = CollisionModel::new(&cell).unwrap();
        let mut s = Scratch::default();
        let home = cell.targets.home;
        let floor = col
            .bodies()
            .iter()
            .find(|b| b.kind == BodyKind::Floor)
            .unwrap();
        let tube_m = |q: &Joints, s: &mut Scratch| {
            col.closest_piece_where(q, s, |l, k, b| {
                l == LinkId::UpperArm && k == 1 && std::ptr::eq(b, floor)
            })
            .unwrap()
            .0
            .clearance_m
        };
        // The joint-2 angle where the tube is lowest (the bottom of its swing).
        let bottom = (0..3600)
            .map(|i| {
                let mut q = home;
                q[1] = f64::from(i).to_radians() / 10.0;
                (tube_m(&q, &mut s), q)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap()
            .1;
        let c0 = tube_m(&bottom, &mut s);
        let mut q = bottom;
        q[1] += PROBE_RAD;
        assert!(tube_m(&q, &mut s) - c0 > HELD_TOL_M);
        let floor_index = col
            .bodies()
            .iter()
            .position(|b| std::ptr::eq(b, floor))
            .unwrap();
        let tube = CellPair {
            link: LinkId::UpperArm,
            body: floor_index,
            clearance_m: c0,
        };
        assert!(!is_held(&col, &bottom, &mut s, &tube, 1));
        // The housing at home, for contrast.
        let housing = CellPair {
            clearance_m: col
                .closest_piece_where(&home, &mut s, |l, k, b| {
                    l == LinkId::UpperArm && k == 0 && std::ptr::eq(b, floor)
                })
                .unwrap()
                .0
                .clearance_m,
            ..tube
        };
        assert!(is_held(&col, &home, &mut s, &housing, 0));
    }
}
