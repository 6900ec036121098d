//! The simulation step of `verify`'s certification: one seeded run of the cell as
//! configured (its own gripper), judged against the cell's `[thresholds]`.

use serde::Serialize;

use crate::model::Cell;

use super::report::SimReport;
use super::run::{SimError, SimOptions, simulate};

/// The outcome of [`certify`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CertResult {
    /// `vacuum` or `rg2`: the cell's own gripper.
    pub gripper: String,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// Producer seed.
    pub seed: u64,
    /// Cubes delivered to a bin per minute of simulated time, start-up included (the
    /// first cube needs the belt's travel time to reach the stop point, so a short run
    /// reads a little below the steady rate).
    pub cubes_per_min: f64,
    /// `thresholds.throughput_min` (cubes/min).
    pub throughput_min_per_min: f64,
    /// Sorted correctly / every cube whose handling ended: sorted, mis-sorted, dropped
    /// or rejected (1 when none ended). Unlike [`SimReport::success_rate`], rejected
    /// cubes count against it.
    pub accuracy: f64,
    /// `thresholds.accuracy_min` (0–1).
    pub accuracy_min: f64,
    /// `cubes_per_min >= throughput_min_per_min`.
    pub throughput_ok: bool,
    /// `accuracy >= accuracy_min`.
    pub accuracy_ok: bool,
    /// The full run report (its `timing` is wall-clock and varies between runs).
    pub report: SimReport,
}

impl CertResult {
    /// Both thresholds met, and every cube accounted for.
    pub fn passed(&self) -> bool {
        self.throughput_ok && self.accuracy_ok && self.report.accounted()
    }
}

/// Simulates `cell` with its own gripper and the camera pipeline for `duration_s`
/// (producer seed `seed`, no fault injection) and judges throughput and accuracy
/// against the cell's thresholds.
///
/// Deterministic: the same cell, duration and seed give the same result apart from
/// `report.timing`. Cost: 120 s simulated take about 1 s of wall time in a release build
/// (default cell).
pub fn certify(cell: &Cell, duration_s: f64, seed: u64) -> Result<CertResult, SimError> {
    let opts = SimOptions {
        duration_s,
        seed,
        ..SimOptions::for_cell(cell)
    };
    let report = simulate(cell, &opts)?.report;
    let ended = report.sorted_correctly + report.missorted + report.dropped + report.rejected;
    let accuracy = if ended == 0 {
        1.0
    } else {
        report.sorted_correctly as f64 / ended as f64
    };
    let t = &cell.thresholds;
    Ok(CertResult {
        gripper: report.gripper.clone(),
        duration_s,
        seed,
        cubes_per_min: report.cubes_per_min,
        throughput_min_per_min: t.throughput_min_per_min,
        accuracy,
        accuracy_min: t.accuracy_min,
        throughput_ok: report.cubes_per_min >= t.throughput_min_per_min,
        accuracy_ok: accuracy >= t.accuracy_min,
        report,
    })
}
