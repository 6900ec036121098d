//! `celldesign workspace`: the reachable workspace of a cell — a collision-checked
//! joint sweep (the seed's method) or a reachability map with orientations — exported
//! as a watertight boundary STL, CSV and plots.
//!
//! The flags ([`WorkspaceArgs`]) become a [`plan::Plan`] (every check done and every
//! output path checked before the work starts), the plan runs ([`map`], [`sweep`]),
//! and its [`render::Summary`] is printed as text or JSON.

mod args;
mod compare;
mod files;
mod map;
mod plan;
mod render;
mod sweep;

use std::time::Instant;

pub use args::{MAX_WORK_DEFAULT, Mode, WorkspaceArgs, parse_orientation};

use super::Status;
use plan::{ModePlan, Plan};

/// Runs `workspace`.
pub fn run(args: &WorkspaceArgs) -> anyhow::Result<Status> {
    let plan = Plan::new(args)?;
    let started = Instant::now();
    let summary = plan.pool.install(|| match &plan.mode {
        ModePlan::Map(m) => map::run(&plan, m),
        ModePlan::Sweep(s) => sweep::run(&plan, s),
    })?;
    let elapsed_s = started.elapsed().as_secs_f64();
    render::print_summary(&plan.args, &summary, elapsed_s)?;
    Ok(Status::Ok)
}
