//! Certification by simulation: run the cell's pick-and-place simulation
//! ([`crate::sim::simulate`], the cell's gripper, producer seed 0) for a set simulated
//! time and require throughput ≥ `throughput_min_per_min` and sort accuracy (the
//! simulation's success rate: sorted correctly / picked) ≥ `accuracy_min`.

use serde::{Deserialize, Serialize};

use crate::model::Cell;
use crate::sim::{SimOptions, simulate};

use super::{CheckKind, Finding, Outcome};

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

/// The simulation's numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimSummary {
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Cubes delivered to a bin per minute.
    pub cubes_per_min: f64,
    /// Sorted correctly / picked.
    pub accuracy: f64,
    /// Cubes produced, picked, sorted correctly.
    pub produced: usize,
    /// Cubes picked.
    pub picked: usize,
    /// Cubes in the right bin.
    pub sorted_correctly: usize,
}

/// The simulation finding (and its numbers when it ran).
pub fn certify(cell: &Cell, setting: SimSetting) -> (Finding, Option<SimSummary>) {
    let duration_s = match setting {
        SimSetting::Skip => {
            return (
                Finding::new(
                    CheckKind::Simulation,
                    "certification",
                    Outcome::Skipped,
                    "skipped: simulation not run (--no-sim)",
                ),
                None,
            );
        }
        SimSetting::Run { duration_s } => duration_s,
    };
    let mut opts = SimOptions::for_cell(cell);
    opts.duration_s = duration_s;
    let run = match simulate(cell, &opts) {
        Ok(r) => r,
        Err(e) => {
            return (
                Finding::new(
                    CheckKind::Simulation,
                    "certification",
                    Outcome::Fail,
                    format!("the simulation cannot run: {e}"),
                )
                .binding(e.to_string()),
                None,
            );
        }
    };
    let r = &run.report;
    let t = &cell.thresholds;
    let s = SimSummary {
        sim_time_s: r.sim_time_s,
        cubes_per_min: r.cubes_per_min,
        accuracy: r.success_rate,
        produced: r.produced,
        picked: r.picked,
        sorted_correctly: r.sorted_correctly,
    };
    let mut problems = Vec::new();
    if r.cubes_per_min < t.throughput_min_per_min {
        problems.push(format!(
            "throughput {:.2} cubes/min < {:.2} required",
            r.cubes_per_min, t.throughput_min_per_min
        ));
    }
    if r.success_rate < t.accuracy_min {
        problems.push(format!(
            "accuracy {:.1} % < {:.1} % required",
            100.0 * r.success_rate,
            100.0 * t.accuracy_min
        ));
    }
    let head = format!(
        "{:.0} s simulated ({} gripper): {} produced, {} picked, {} sorted correctly; {:.2} cubes/min, accuracy {:.1} %",
        r.sim_time_s,
        r.gripper,
        r.produced,
        r.picked,
        r.sorted_correctly,
        r.cubes_per_min,
        100.0 * r.success_rate
    );
    let f = if problems.is_empty() {
        Finding::new(CheckKind::Simulation, "certification", Outcome::Pass, head)
    } else {
        Finding::new(
            CheckKind::Simulation,
            "certification",
            Outcome::Fail,
            format!("{head}: {}", problems.join("; ")),
        )
        .binding(problems[0].clone())
    };
    (f, Some(s))
}
