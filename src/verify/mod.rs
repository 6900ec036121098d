//! `verify`: checks → findings with margins, for certifying a cell offline.
//!
//! [`verify_cell`] runs, in order:
//! 1. **layout** (`stages/layout.rs`): fixtures do not overlap each other or the robot base.
//! 2. **seed** (`stages/seeds.rs`): each `targets.seeds` entry leads the seed project's BFGS IK
//!    onto the branch of the analytic solution nearest to it, inside the limits.
//! 3. **reach** and **margins** per target ([`targets`], [`margins`]): home, the pick
//!    region (lateral spread × along-belt tolerance × the gripper's yaws), the pick
//!    approach/retreat, each bin's approach and drop. Reach: an IK solution inside the
//!    joint limits and free of collision at every pose. Margins: reach slack, joint
//!    slack, clearance, self-clearance, manipulability, singularity distances, branch.
//! 4. **branch**: one IK branch serves pick and every drop, no wrist flip, joints 2–5
//!    change by at most [`RECONFIG_MAX_RAD`] between pick and drop.
//! 5. **motion** ([`motion`], from [`crate::motion::CyclePlan`]): every move of the
//!    cycle (home → pick approach once; then per colour pick approach → pick → retreat →
//!    drop → pick approach, the sequence the simulation's controller runs): direct when
//!    the straight joint-space segment is clear, else planned around what blocks it (RRT-Connect within
//!    `[motion] plan_budget_ms`), timed with the cell's profile (time-optimal by default,
//!    or the 3-4-5 quintic) and certified on the path it follows at a step bounded by
//!    `path_check_step_m` plus the allowance for blends (the bound is documented in
//!    [`crate::motion::path`]); a move with no path within the budget fails, naming the
//!    bodies that block it. **cycle**: cycle time per colour, the arm's bound
//!    `60 / mean cycle`, the producer's rate, and the throughput bound (the lower of the
//!    two) against `throughput_min_per_min`.
//! 6. **grasp**, **torque**, **release** ([`part`], rules in [`crate::payload`]): the cup
//!    seals on the part's face (or the RG2's opening passes it) and holds it against its
//!    weight and its inertial load at the certified trajectories' peak acceleration
//!    times `thresholds.hold_safety_factor`; tool and part within the rated payload;
//!    every joint's torque along every certified trajectory (inverse dynamics) within
//!    its rating, the margin per joint; at each drop pose the hanging part clears the
//!    bin's floor and lands inside its walls with the clearance, and the bin's capacity
//!    and fill time at the certified rate.
//! 7. **simulation** (`stages/simulation.rs`): the pick-and-place simulation for a set time;
//!    throughput and accuracy against the thresholds (`skipped` with `--no-sim`).
//!
//! Every failing geometric finding carries its binding constraint and, where a fixture
//! is to blame, a suggested fix ([`fix`]): the smallest floor-plane translation of it
//! that clears the findings it is blamed for without making another static check fail,
//! re-verified on the moved layout before it is printed (else "no single-fixture move
//! fixes this", and a move of the robot base is tried). Findings are reported causes
//! first ([`ranking`]): a failure that follows from another names it in `caused_by`.
//!
//! ## JSON schema (`celldesign verify --format json`), `schema = "celldesign.verify/3"`
//! ```text
//! { "schema": "celldesign.verify/3",
//!   "outcome": "pass" | "fail" | "error",          // worst over the cells
//!   "cells": [                                     // one per cell argument, in order
//!     { "source": str, "outcome": "error", "error": str }          // invalid input, or:
//!     { "cell": str, "source": str, "outcome": "pass"|"warn"|"skipped"|"fail",
//!       "gripper": "vacuum"|"rg2",
//!       "thresholds": { reach_slack_m, joint_slack_rad, clearance_m, self_clearance_m,
//!                       manipulability_min, singularity_min, path_check_step_m,
//!                       throughput_min_per_min, accuracy_min, pass_probability_min,
//!                       hold_safety_factor },
//!       "branch": str|null, "branch_reason": str,
//!       "lever_arms_m": [6 × f64],
//!       "targets": [ { "id": "home"|"pick"|"pick/approach"|"bin:<id>/approach"|"bin:<id>/drop",
//!                      "label": str, "outcome": str, "reachable": bool,
//!                      "samples": int, "unreachable_samples": int,
//!                      "branch": str|null, "q_rad": [6 × f64]|null,
//!                      "margins": { "reach_slack_m", "joint_slack_rad", "joint_slack_joint",
//!                                   "clearance_m", "clearance_pair", "self_clearance_m",
//!                                   "self_clearance_pair", "manipulability",
//!                                   "singularity_wrist", "singularity_elbow",
//!                                   "singularity_shoulder_m", "singularity",
//!                                   "singularity_binding" } } ],   // every key present, null when not computed
//!       "moves": [ { "from", "to",
//!                    "method": "direct"|"planned"|"blocked",
//!                    "waypoints": int,                  // interior waypoints of a planned path
//!                    "path_rad": [[6 × f64]],           // the planned path, ends included; [] otherwise
//!                    "blended": bool,                   // planned path timed without stops
//!                    "avoided": [str],                  // bodies blocking the direct path
//!                    "plan_budget_ms": f64|null,        // spent without a path (blocked)
//!                    "duration_s", "slowest_joint", "limited_by": "speed"|"acceleration"|"jerk",
//!                    "max_delta_rad", "checks", "step_bound_m", "deviation_m",
//!                    "required_clearance_m", "required_self_clearance_m",
//!                    "min_clearance_m", "min_clearance_at", "min_self_clearance_m",
//!                    "min_self_clearance_at", "first_contact" } ],
//!       "cycles": [ { "color", "bin", "moves", "motion_s", "actuation_s",
//!                     "controller_s",              // settle, perception, corrections, steps
//!                     "cycle_s", "slowest",
//!                     "blended": bool,             // through the pick approach without stopping
//!                     "stop_and_go_s" } ],         // the same cycle stopping there
//!       "arm_bound_per_min": f64|null,             // 60 / mean cycle (blended where certified)
//!       "producer_rate_per_min": f64,              // 60 / producer.interval
//!       "throughput_bound_per_min": f64|null,      // the lower of the two
//!       "seeds": [ { "name", "seed_rad", "converged", "stop", "iterations", "pos_err_m",
//!                    "rot_err_rad", "q_rad", "landed_branch", "nearest_branch",
//!                    "nearest_q_rad", "within_limits" } ],
//!       "part": { "payload_kg", "rated_payload_kg", "rated_torque_nm": [6], "peak_torque_nm": [6],
//!                 "torque_margin_nm": [6], "peak_torque_move": [6 × str],
//!                 "peak_part_accel_m_s2", "hold_capacity_n", "hold_required_n",
//!                 "bins": [ { "bin", "bottom_above_floor_m", "wall_gap_m", "capacity",
//!                             "fill_time_s": f64|null } ] } | null,
//!       "simulation": { "sim_time_s", "cubes_per_min", "accuracy" (null = n/a),
//!                       "produced", "picked", "sorted_correctly", "missorted", "dropped",
//!                       "rejected", "contacts", "accounting_errors", "stalled" } | null,
//!       "findings": [ { "check": "layout"|"reach"|"margins"|"seed"|"branch"|"motion"|
//!                                "cycle"|"camera"|"grasp"|"release"|"torque"|
//!                                "simulation"|"baseline",
//!                       "subject": str, "outcome": str, "message": str,
//!                       "binding": str|null, "fix": str|null,
//!                       "caused_by": str|null } ] } ] }   // failures first, causes first
//! ```
//! Units are SI, as the key suffixes say; angles in radians.

mod baseline;
mod error;
mod finding;
mod fix;
mod fixture;
mod limits;
mod margins;
mod motion;
mod part;
mod ranking;
mod report;
pub mod stages;
mod targets;
mod timing;

pub use crate::motion::path::{cartesian_bound_m, lever_arms_m};
pub use baseline::{ABS_FLOOR, compare as compare_baseline};
pub use error::VerifyError;
pub use finding::{CaseName, CheckKind, Finding, Outcome, Subject};
pub use fix::{
    Fix, FixGoal, MAX_OFFSET_M, counts_against_fix, reverify, search as search_fix, suggest_fix,
};
pub use fixture::{Fixture, describe_offset};
pub use limits::{LimitViolation, nearest_to_range_rad, wound_angle};
pub use margins::{HELD_TOL_M, MarginKind, Margins, Violation, closest_moving_pair, pair_name};
pub use motion::{CycleTime, MoveCheck};
pub use part::{BinRelease, PartReport, grasp_findings, part_findings};
pub use report::{CellReport, RunOutcome, SCHEMA, Section, VerifyReport};
pub use stages::{
    BinCells, BranchDiagnosis, Evaluation, OffBranch, RECONFIG_MAX_RAD, ReleaseCells, SeedResult,
    SimSetting, SimSummary, TargetRow, camera_view, check_seeds, diagnose_branches, evaluate,
    evaluate_until, evaluate_with, judge_simulation,
};
pub use targets::{PICK_ALONG_TOL_M, PoseSample, Target, TargetKind, cell_targets, rg2_yaws_rad};
pub use timing::{ControllerTime, EXPECTED_SAMPLES, controller_time};

use std::collections::BTreeSet;

use crate::model::Cell;

/// How to verify.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VerifyOptions {
    /// Whether and how long to simulate.
    pub simulation: SimSetting,
    /// Search a fixture move for failing findings.
    pub suggest_fixes: bool,
}

impl Default for VerifyOptions {
    fn default() -> Self {
        Self {
            simulation: SimSetting::Run { duration_s: 120.0 },
            suggest_fixes: true,
        }
    }
}

/// Verifies one cell: every stage ([`stages::ALL`]), then the fixes, then the order of
/// causes. `source` names the file.
pub fn verify_cell(
    cell: &Cell,
    source: &str,
    opts: &VerifyOptions,
) -> Result<CellReport, VerifyError> {
    let mut cx = stages::Context::new(cell, opts.simulation)?;
    stages::run(&mut cx, &stages::ALL, None);
    let ev = cx.ev;
    let mut findings = ev.findings;
    if opts.suggest_fixes {
        suggest_fixes(cell, &mut findings, opts.simulation.run_s());
    }
    ranking::rank(&mut findings);
    Ok(CellReport {
        cell: cell.name.clone(),
        source: source.to_string(),
        outcome: findings
            .iter()
            .fold(Outcome::Pass, |o, f| o.worst(f.outcome)),
        gripper: cell.tool.gripper.kind,
        thresholds: cell.thresholds.clone(),
        branch: ev.branch,
        branch_reason: ev.branch_reason,
        lever_arms_m: ev.lever_arms_m,
        targets: ev.targets,
        moves: ev.moves,
        cycles: ev.cycles,
        arm_bound_per_min: ev.arm_bound_per_min,
        throughput_bound_per_min: ev.throughput_bound_per_min,
        producer_rate_per_min: ev.producer_rate_per_min,
        seeds: ev.seeds,
        part: ev.part,
        simulation: ev.simulation,
        findings,
    })
}

/// Gives every failing finding with a fixture to blame the fix found for that
/// fixture's failures (searched once per fixture). A finding that follows from a
/// failure no floor-plane move changes (the part at a drop pose inside the bin: the
/// release check, with its own fix) starts no search: it is listed after its cause.
/// The moved layouts are certified for a run of `run_s` (s).
fn suggest_fixes(cell: &Cell, findings: &mut [Finding], run_s: f64) {
    // The cell's own overlap notes may stay; a fix may not add one.
    let failing: BTreeSet<CaseName> = findings
        .iter()
        .filter(|f| counts_against_fix(f))
        .map(Finding::case_name)
        .collect();
    let unmovable = |c: &CaseName| {
        matches!(
            c.check,
            CheckKind::Release | CheckKind::Grasp | CheckKind::Torque
        )
    };
    let blame: Vec<Option<Fixture>> = ranking::roots(findings)
        .iter()
        .zip(findings.iter())
        .map(|(root, f)| {
            let searched = f.outcome == Outcome::Fail && !root.as_ref().is_some_and(unmovable);
            f.fixture.filter(|_| searched)
        })
        .collect();
    let fixtures: BTreeSet<Fixture> = blame.iter().flatten().copied().collect();
    for fx in fixtures {
        let is_for: Vec<bool> = blame.iter().map(|b| *b == Some(fx)).collect();
        let targets = findings
            .iter()
            .zip(&is_for)
            .filter(|(_, b)| **b)
            .map(|(f, _)| f.case_name())
            .collect();
        let text = suggest_fix(cell, fx, &FixGoal::new(targets, &failing, run_s));
        for (f, _) in findings.iter_mut().zip(&is_for).filter(|(_, b)| **b) {
            f.fix = Some(text.clone());
        }
    }
}

impl CellReport {
    /// Adds the `--baseline` findings and updates the outcome.
    pub fn add_baseline(&mut self, baseline: &serde_json::Value, tol_frac: f64) {
        let f = compare_baseline(self, baseline, tol_frac);
        self.findings.extend(f);
        ranking::rank(&mut self.findings);
        self.outcome = self
            .findings
            .iter()
            .fold(Outcome::Pass, |o, f| o.worst(f.outcome));
    }

    /// `true` when no finding failed.
    pub fn passed(&self) -> bool {
        self.findings.iter().all(|f| f.outcome != Outcome::Fail)
    }
}
