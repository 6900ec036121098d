//! The simulation stage: certification by simulation. One seeded run (producer seed 0)
//! of the cell as configured — its own gripper, the camera pipeline, the cell's
//! `[faults]` — for a set simulated time, judged here against the cell's
//! `[thresholds]` and against what the run itself saw. It passes when throughput ≥
//! `throughput_min_per_min`, the success rate (sorted correctly / every cube whose
//! handling ended: sorted, mis-sorted, dropped or rejected) ≥ `accuracy_min` (a rate
//! with nothing ended is "n/a" and fails), every cube is accounted for, the arm and tool
//! touched nothing they should not (cell, themselves, other cubes) and the run did not
//! stall ([`SimReport::problems`]).
//!
//! Deterministic: the same cell and duration give the same finding. Cost: 120 s
//! simulated take about 1 s of wall time in a release build (default cell).

use serde::{Deserialize, Serialize};

use crate::model::Cell;
use crate::sim::{SimOptions, SimReport, simulate};

use super::super::{CheckKind, Finding, Outcome, Subject};
use super::{Context, Stage};

pub(super) const STAGE: Stage = Stage {
    name: "simulation",
    run,
};

/// Whether and how long to simulate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SimSetting {
    /// Do not simulate: the finding is `skipped`, not a pass.
    Skip,
    /// Simulate this long (s of simulated time).
    Run {
        /// Simulated duration (s).
        duration_s: f64,
    },
}

impl SimSetting {
    /// The certification run's length (s): the simulated one, or without the
    /// simulation the run `verify` simulates by default ([`DEFAULT_RUN_S`]). The
    /// static checks certify the cell for it (each bin holds what it can bring).
    pub fn run_s(&self) -> f64 {
        match self {
            Self::Skip => DEFAULT_RUN_S,
            Self::Run { duration_s } => *duration_s,
        }
    }
}

/// The certification run's default length (s).
pub const DEFAULT_RUN_S: f64 = 120.0;

/// The simulation's numbers, as the verify report gives them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimSummary {
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Cubes delivered to a bin per minute.
    pub cubes_per_min: f64,
    /// The success rate ([`SimReport::success_rate`]); `None` = n/a.
    pub accuracy: Option<f64>,
    /// Cubes produced.
    pub produced: usize,
    /// Cubes picked.
    pub picked: usize,
    /// Cubes in the right bin.
    pub sorted_correctly: usize,
    /// Cubes in a wrong bin.
    pub missorted: usize,
    /// Cubes that fell outside the belt and the bins.
    pub dropped: usize,
    /// Cubes the controller gave up on.
    pub rejected: usize,
    /// Arm/tool contact events (cell, self, other cubes).
    pub contacts: usize,
    /// Accounting errors.
    pub accounting_errors: usize,
    /// Whether the watchdog stopped the run.
    pub stalled: bool,
}

impl From<&SimReport> for SimSummary {
    fn from(r: &SimReport) -> Self {
        Self {
            sim_time_s: r.sim_time_s,
            cubes_per_min: r.cubes_per_min,
            accuracy: r.success_rate,
            produced: r.produced,
            picked: r.picked,
            sorted_correctly: r.sorted_correctly,
            missorted: r.missorted,
            dropped: r.dropped,
            rejected: r.rejected,
            contacts: r.contacts.events_total,
            accounting_errors: r.accounting_errors.len(),
            stalled: r.stall.is_some(),
        }
    }
}

/// Why a run fails the cell's thresholds or its own bookkeeping, in words (empty when
/// it passes): throughput, accuracy, then the run's own problems.
pub fn judge(cell: &Cell, r: &SimReport) -> Vec<String> {
    let t = &cell.thresholds;
    let mut out = Vec::new();
    if r.cubes_per_min < t.throughput_min_per_min {
        out.push(format!(
            "throughput {:.2} cubes/min < {:.2} required",
            r.cubes_per_min, t.throughput_min_per_min
        ));
    }
    match r.success_rate {
        Some(a) if a >= t.accuracy_min => {}
        Some(a) => out.push(format!(
            "accuracy {:.1} % < {:.1} % required",
            100.0 * a,
            100.0 * t.accuracy_min
        )),
        None => out.push("accuracy n/a: no cube's handling ended".to_string()),
    }
    out.extend(r.problems());
    if !r.accounted() && r.accounting_errors.is_empty() {
        out.push("the cube counts do not add up to the cubes produced".into());
    }
    out
}

fn run(cx: &mut Context) -> Vec<Finding> {
    let (f, summary) = certify(cx.cell, cx.simulation);
    cx.ev.simulation = summary;
    vec![f]
}

/// The simulation finding (and its numbers when it ran).
fn certify(cell: &Cell, setting: SimSetting) -> (Finding, Option<SimSummary>) {
    let finding = |outcome, message: String| {
        Finding::new(
            CheckKind::Simulation,
            Subject::Certification,
            outcome,
            message,
        )
    };
    let duration_s = match setting {
        SimSetting::Skip => {
            let skipped = "skipped: simulation not run (--no-sim)".to_string();
            return (finding(Outcome::Skipped, skipped), None);
        }
        SimSetting::Run { duration_s } => duration_s,
    };
    let opts = SimOptions {
        duration_s,
        seed: 0,
        ..SimOptions::for_cell(cell)
    };
    let r = match simulate(cell, &opts) {
        Ok(run) => run.report,
        Err(e) => {
            let f = finding(Outcome::Fail, format!("the simulation cannot run: {e}"));
            return (f.binding(e.to_string()), None);
        }
    };
    let accuracy = r
        .success_rate
        .map_or("n/a".to_string(), |a| format!("{:.1} %", 100.0 * a));
    let head = format!(
        "{:.0} s simulated ({} gripper): {} produced, {} picked, {} sorted correctly, {} mis-sorted, {} dropped, {} rejected; {:.2} cubes/min, accuracy {accuracy}; {} contacts",
        r.sim_time_s,
        r.gripper.name(),
        r.produced,
        r.picked,
        r.sorted_correctly,
        r.missorted,
        r.dropped,
        r.rejected,
        r.cubes_per_min,
        r.contacts.events_total,
    );
    let problems = judge(cell, &r);
    let f = match problems.first() {
        None => finding(Outcome::Pass, head),
        Some(first) => finding(Outcome::Fail, format!("{head}: {}", problems.join("; ")))
            .binding(first.clone()),
    };
    (f, Some(SimSummary::from(&r)))
}
