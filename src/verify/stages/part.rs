//! The part stage: grasp, hold at the certified accelerations, payload and joint
//! torques along the certified trajectories, release into each bin
//! ([`part_findings`](super::super::part_findings), rules in [`crate::payload`]). It
//! reads the throughput bound the cycle stage left, for each bin's fill time and for
//! the parts the certification run ([`SimSetting::run_s`](super::SimSetting::run_s))
//! can bring it.

use super::super::{Finding, part_findings};
use super::{Context, Stage};

pub(super) const STAGE: Stage = Stage { name: "part", run };

fn run(cx: &mut Context) -> Vec<Finding> {
    let (cell, rate_per_min) = (cx.cell, cx.ev.throughput_bound_per_min);
    let (run_s, exact) = (cx.simulation.run_s(), cx.release_cells);
    let (plan, ik, _) = cx.plan();
    let (part, findings) = part_findings(cell, plan, exact.then_some(ik), rate_per_min, run_s);
    cx.ev.part = Some(part);
    findings
}
