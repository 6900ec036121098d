//! The optimiser's score of one candidate cell: mean cycle time, plus a penalty
//! measured by the margins when a check fails.
//!
//! | violation | penalty per unit |
//! |---|---|
//! | fixture overlap (penetration, or a gap under [`GAP_M`]) | 100 per m |
//! | a moved fixture's reference point outside the region | 100 per m |
//! | reach slack, clearance, self-clearance, manipulability below threshold | 100 per unit short |
//! | joint slack, singularity distance below threshold | 10 per unit short |
//! | a target with no solution and no margins | 1 + the fraction of its poses that fail |
//! | path clearance of a move below what is required | 100 per m short (+1 on contact) |
//! | a failing branch, layout or reach finding | 1 each |
//! | throughput bound under `throughput_min` | 1 per cube/min short |
//! | a cycle that cannot be timed | 5 |
//! | with `--tolerance`: pass probability under `pass_probability_min` | [`TOLERANCE_W`] per unit short + `m/(1+m)` ([`add_tolerance`]) |
//!
//! A candidate with any violation costs its mean cycle (or [`UNTIMED_S`]) +
//! [`INFEASIBLE_S`] + the penalty: every feasible layout beats every infeasible one.

use std::sync::Arc;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{Placement, Region, placement_points};
use crate::collision::{BodyKind, CollisionModel, body_clearance_m};
use crate::model::Cell;
use crate::tolerance::{PartInfo, sample_cell};
use crate::verify::{BinCells, CheckKind, Evaluation, Outcome, ReleaseCells, evaluate_with};

/// Added to the cost of every infeasible candidate (s).
pub const INFEASIBLE_S: f64 = 10.0;
/// The mean cycle charged when the cycle cannot be timed (s).
pub const UNTIMED_S: f64 = 20.0;
/// Penalty per unit of pass-probability shortfall under the tolerance requirement.
pub const TOLERANCE_W: f64 = 10.0;
/// The gap the optimiser keeps between a moved bin and any other fixture (m).
pub const GAP_M: f64 = 0.005;

/// The worst margins over the targets.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WorstMargins {
    /// Smallest reach slack (m).
    pub reach_slack_m: Option<f64>,
    /// Smallest robot–cell clearance at a target (m).
    pub clearance_m: Option<f64>,
    /// Smallest joint-limit slack (rad).
    pub joint_slack_rad: Option<f64>,
    /// Smallest path clearance over the moves (m).
    pub path_clearance_m: Option<f64>,
}

/// One candidate's score.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// What the optimiser minimises (s).
    pub cost: f64,
    /// Every static check (but the seeds) passes, no overlap, inside the region.
    pub feasible: bool,
    /// The penalty (0 when feasible).
    pub penalty: f64,
    /// Mean cycle over the producer's colours (s).
    pub mean_cycle_s: Option<f64>,
    /// Per colour: `(colour, cycle_s)`.
    pub cycles_s: Vec<(String, f64)>,
    /// `60 / mean cycle`: what the arm can do (cubes/min).
    pub arm_bound_per_min: Option<f64>,
    /// The worst margins.
    pub worst: WorstMargins,
    /// The failing findings and violations, in words.
    pub failures: Vec<String>,
    /// With a tolerance requirement: the candidate's pass probability on the search's
    /// samples (absent for a candidate that fails a static check: not evaluated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<ToleranceScore>,
}

/// A candidate's pass probability on the first `samples` samples of the tolerance run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ToleranceScore {
    /// Samples evaluated.
    pub samples: u64,
    /// Samples where every static check (but the seeds) passed.
    pub passed: u64,
    /// `passed / samples`.
    pub pass_probability: f64,
    /// Mean over the samples of their margin penalty (the table above without the
    /// region and overlap rows; 0 for a passing sample).
    pub mean_sample_penalty: f64,
}

impl Score {
    /// Every static check (but the seeds) passes, no overlap, inside the region: feasible
    /// apart from the tolerance requirement (a candidate is sampled only then).
    pub fn static_pass(&self) -> bool {
        self.feasible || self.tolerance.is_some()
    }

    /// A candidate that does not even make a valid cell file.
    pub fn invalid(why: String) -> Self {
        Self {
            cost: UNTIMED_S + INFEASIBLE_S + 100.0,
            feasible: false,
            penalty: 100.0,
            mean_cycle_s: None,
            cycles_s: Vec::new(),
            arm_bound_per_min: None,
            worst: WorstMargins::default(),
            failures: vec![why],
            tolerance: None,
        }
    }
}

fn short(v: Option<f64>, min: f64) -> f64 {
    v.map_or(0.0, |v| (min - v).max(0.0))
}

fn min_opt(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

/// Scores a candidate cell whose moved fixtures are at `p`, with the release check
/// over `release` ([`ReleaseCells::Pattern`] while searching,
/// [`ReleaseCells::Controller`] for what is reported); with the release cells the check
/// used when they were the controller's.
pub fn score(
    cell: &Cell,
    p: &Placement,
    region: &Region,
    release: ReleaseCells,
) -> (Score, Option<Arc<BinCells>>) {
    let mut penalty = 0.0;
    let mut failures = Vec::new();
    for (name, x, y) in placement_points(p) {
        let out = region.outside_m(x, y);
        if out > 0.0 {
            penalty += 100.0 * out;
            failures.push(format!("{name} is {out:.3} m outside the region"));
        }
    }
    // Overlaps of the bins with anything (as the layout check pairs them), with a gap.
    let col = match CollisionModel::new(cell) {
        Ok(c) => c,
        Err(e) => return (Score::invalid(e.to_string()), None),
    };
    let bodies = col.bodies();
    for (i, a) in bodies.iter().enumerate() {
        for b in bodies.iter().skip(i + 1) {
            let pair = matches!((&a.kind, &b.kind), (BodyKind::Bin(x), BodyKind::Bin(y)) if x != y)
                || (matches!(a.kind, BodyKind::Bin(_))
                    && !matches!(b.kind, BodyKind::Bin(_) | BodyKind::Floor))
                || (matches!(b.kind, BodyKind::Bin(_))
                    && !matches!(a.kind, BodyKind::Bin(_) | BodyKind::Floor));
            if !pair {
                continue;
            }
            let c = body_clearance_m(a, b);
            if c < GAP_M {
                penalty += 100.0 * (GAP_M - c);
            }
        }
    }
    if let Some(b) = col.base_clearance()
        && b.clearance_m < GAP_M
    {
        penalty += 100.0 * (GAP_M - b.clearance_m);
    }
    let ev = match evaluate_with(cell, release) {
        Ok(ev) => ev,
        Err(e) => return (Score::invalid(e.to_string()), None),
    };
    (judge(cell, &ev, penalty, failures), ev.release_cells)
}

/// The evaluation's part of a score: margins, moves, findings, throughput, added to the
/// `penalty` and `failures` so far.
fn judge(cell: &Cell, ev: &Evaluation, mut penalty: f64, mut failures: Vec<String>) -> Score {
    let t = &cell.thresholds;
    let mut worst = WorstMargins::default();
    for row in &ev.targets {
        let m = &row.margins;
        worst.reach_slack_m = min_opt(worst.reach_slack_m, m.reach_slack_m);
        worst.clearance_m = min_opt(worst.clearance_m, m.clearance_m);
        worst.joint_slack_rad = min_opt(worst.joint_slack_rad, m.joint_slack_rad);
        penalty += 100.0 * short(m.reach_slack_m, t.reach_slack_m)
            + 100.0 * short(m.clearance_m, t.clearance_m)
            + 100.0 * short(m.self_clearance_m, t.self_clearance_m)
            + 100.0 * short(m.manipulability, t.manipulability_min)
            + 10.0 * short(m.joint_slack_rad, t.joint_slack_rad)
            + 10.0 * short(m.singularity, t.singularity_min);
        if !row.reachable && m.reach_slack_m.is_none() && m.clearance_m.is_none() {
            penalty += 1.0 + row.unreachable_samples as f64 / row.samples.max(1) as f64;
        }
    }
    for mv in &ev.moves {
        worst.path_clearance_m = min_opt(worst.path_clearance_m, mv.min_clearance_m);
        let need = mv.required_clearance_m;
        penalty += 100.0 * short(mv.min_clearance_m, need);
        if mv.first_contact.is_some() {
            penalty += 1.0;
        }
    }
    for f in ev.findings.iter().filter(|f| f.outcome == Outcome::Fail) {
        match f.check {
            // Regenerated for the written file.
            CheckKind::Seed => continue,
            CheckKind::Branch | CheckKind::Layout | CheckKind::Reach => penalty += 1.0,
            _ => {}
        }
        failures.push(format!("{} {}: {}", f.check.name(), f.subject, f.message));
    }
    let cycles_s: Vec<(String, f64)> = ev
        .cycles
        .iter()
        .map(|c| (c.color.clone(), c.cycle_s))
        .collect();
    let mean_cycle_s = ev
        .throughput_bound_per_min
        .filter(|_| !cycles_s.is_empty())
        .map(|_| cycles_s.iter().map(|c| c.1).sum::<f64>() / cycles_s.len() as f64);
    let arm_bound_per_min = mean_cycle_s.map(|m| 60.0 / m);
    match arm_bound_per_min {
        Some(b) => penalty += (t.throughput_min_per_min - b).max(0.0),
        None => penalty += 5.0,
    }
    let feasible = penalty == 0.0 && failures.is_empty();
    let cost = mean_cycle_s.unwrap_or(UNTIMED_S)
        + if feasible {
            0.0
        } else {
            INFEASIBLE_S + penalty
        };
    Score {
        cost,
        feasible,
        penalty,
        mean_cycle_s,
        cycles_s,
        arm_bound_per_min,
        worst,
        failures,
        tolerance: None,
    }
}

/// One displaced sample of a candidate: whether every static check but the seeds
/// passes, and its margin penalty ([`score`]'s table without the region and overlap
/// rows: the layout check's findings cover a displaced fixture's overlaps).
pub fn sample_verdict(cell: &Cell, release: ReleaseCells) -> (bool, f64) {
    match evaluate_with(cell, release) {
        Ok(ev) => {
            let s = judge(cell, &ev, 0.0, Vec::new());
            (s.feasible, s.penalty)
        }
        Err(_) => (false, 1.0),
    }
}

/// Adds the tolerance requirement (`thresholds.pass_probability_min`) to `s`, the score
/// of `cell`: samples `0..samples` of the run with `seed` over `parts` (the same samples
/// for every candidate, so candidates are compared on the same installation errors),
/// evaluated in parallel and counted in index order. A candidate that passes the static
/// checks and meets the requirement keeps its score; one below it becomes infeasible
/// with the penalty `TOLERANCE_W · (P_min − P) + m/(1 + m)`, `m` the mean margin penalty
/// of its samples, so a candidate whose failing samples fail by less scores better. A
/// candidate that fails a static check is not sampled: it is charged `TOLERANCE_W · P_min
/// + 1`, more than any sampled candidate can be charged.
///
/// The samples' release checks stack over `release`: the candidate's release cells
/// where its score computed them ([`ReleaseCells::Given`]), else the bins' whole
/// patterns.
pub fn add_tolerance(
    s: &mut Score,
    cell: &Cell,
    parts: &[PartInfo],
    (seed, samples): (u64, u64),
    release: ReleaseCells,
) {
    let p_min = cell.thresholds.pass_probability_min;
    if !s.feasible {
        let add = TOLERANCE_W * p_min + 1.0;
        s.penalty += add;
        s.cost += add;
        return;
    }
    let verdicts: Vec<(bool, f64)> = (0..samples)
        .into_par_iter()
        .map(|i| sample_verdict(&sample_cell(cell, parts, seed, i).0, release.clone()))
        .collect();
    let n = verdicts.len().max(1) as f64;
    let passed = verdicts.iter().filter(|v| v.0).count() as u64;
    let mean = verdicts.iter().map(|v| v.1).sum::<f64>() / n;
    let p = passed as f64 / n;
    s.tolerance = Some(ToleranceScore {
        samples,
        passed,
        pass_probability: p,
        mean_sample_penalty: mean,
    });
    if p >= p_min {
        return;
    }
    let add = TOLERANCE_W * (p_min - p) + mean / (1.0 + mean);
    s.feasible = false;
    s.penalty += add;
    s.cost += INFEASIBLE_S + add;
    s.failures.push(format!(
        "pass probability {p:.3} ({passed} of {samples} search samples) < {p_min:.3} required"
    ));
}
