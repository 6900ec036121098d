//! The part stage: grasp, hold at the certified accelerations, payload and joint
//! torques along the certified trajectories, release into each bin
//! ([`part_findings`](super::super::part_findings), rules in [`crate::payload`]). It
//! reads the throughput bound the cycle stage left, for each bin's fill time and for
//! the parts the certification run ([`SimSetting::run_s`](super::SimSetting::run_s))
//! can bring it.

use std::sync::Arc;

use super::super::{Finding, part_findings};
use super::{Context, ReleaseCells, Stage};

pub(super) const STAGE: Stage = Stage { name: "part", run };

fn run(cx: &mut Context) -> Vec<Finding> {
    let (cell, rate_per_min) = (cx.cell, cx.ev.throughput_bound_per_min);
    let run_s = cx.simulation.run_s();
    let release = cx.release.clone();
    let (plan, ik, _) = cx.plan();
    // Without the controller's cells (a target the simulation cannot resolve, which
    // other checks report), the check stacks over the bin's whole pattern.
    let cells = match release {
        ReleaseCells::Controller => crate::sim::release_cells(cell, ik, plan).ok().map(Arc::new),
        ReleaseCells::Given(c) => Some(c),
        ReleaseCells::Pattern => None,
    };
    let (part, findings) = part_findings(cell, plan, cells.as_deref(), rate_per_min, run_s);
    cx.ev.part = Some(part);
    cx.ev.release_cells = cells;
    findings
}
