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

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::model::Cell;
use crate::motion::{CellIk, CyclePlan};
use crate::payload::BinCells;
use crate::sim::{SimOptions, SimReport, simulate_planned};

use super::super::{CheckKind, Finding, Outcome, Subject};
use super::{Context, Stage};

pub(super) const STAGE: Stage = Stage {
    name: "simulation",
    run,
};

/// Whether and how long to simulate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SimSetting {
    /// Do not simulate: the finding is `skipped`, not a pass. The static checks certify
    /// the cell for a run this long (each bin holds what it can bring).
    Skip {
        /// The certification run's length (s).
        run_s: f64,
    },
    /// Simulate this long (s of simulated time).
    Run {
        /// Simulated duration (s).
        duration_s: f64,
    },
}

impl SimSetting {
    /// No simulation; the static checks certify the cell for the run `verify`
    /// simulates by default ([`DEFAULT_RUN_S`]).
    pub const SKIP: Self = Self::Skip {
        run_s: DEFAULT_RUN_S,
    };

    /// The certification run's length (s): the simulated one, or the one the static
    /// checks certify the cell for without the simulation.
    pub fn run_s(&self) -> f64 {
        match self {
            Self::Skip { run_s } => *run_s,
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
    let (setting, cells) = (cx.simulation, cx.ev.release_cells.clone());
    let (plan, ik, _) = cx.plan();
    let (f, summary) = certify(ik, plan, cells, setting);
    cx.ev.simulation = summary;
    vec![f]
}

/// The simulation finding (and its numbers when it ran): the cycle `plan` the static
/// checks certified, run by the controller over the release cells they checked.
fn certify(
    ik: &CellIk,
    plan: &CyclePlan,
    release_cells: Option<Arc<BinCells>>,
    setting: SimSetting,
) -> (Finding, Option<SimSummary>) {
    let cell = ik.cell();
    let finding = |outcome, message: String| {
        Finding::new(
            CheckKind::Simulation,
            Subject::Certification,
            outcome,
            message,
        )
    };
    let duration_s = match setting {
        SimSetting::Skip { .. } => {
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
    let r = match simulate_planned(&opts, ik.clone(), plan.clone(), release_cells) {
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

#[cfg(test)]
mod tests {
    use super::super::{Context, STATIC, run};
    use super::*;

    /// The simulation stage runs the static stages' plan and release cells instead of
    /// planning again: they must be what the simulation would compute itself.
    #[test]
    fn the_simulation_gets_the_plan_and_release_cells_it_would_compute() {
        for gripper in [
            crate::model::GripperKind::Vacuum,
            crate::model::GripperKind::Rg2,
        ] {
            let cell = crate::sim::cell_with_gripper(&crate::spec::default_cell(), gripper);
            let mut cx = Context::new(&cell, SimSetting::SKIP).unwrap();
            run(&mut cx, &STATIC, None);
            let given = cx.ev.release_cells.clone().expect("the controller's cells");
            let (plan, ik, _) = cx.plan();
            let mut scratch = crate::collision::Scratch::default();
            let own = CyclePlan::for_cell(&CellIk::new(&cell).unwrap(), &mut scratch);
            assert!(plan == &own, "{gripper:?}: the plans differ");
            let cells = crate::sim::release_cells(&cell, ik, &own).unwrap();
            assert_eq!(*given, cells, "{gripper:?}");
            assert!(cells.values().all(|c| c.len() > 1), "{cells:?}");
        }
    }
}
