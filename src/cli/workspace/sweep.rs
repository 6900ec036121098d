//! `workspace --mode sweep`: the joint sweep, its CSV, boundary mesh and plots.

use anyhow::{Context, bail};

use super::Mode;
use super::files::{progress_bar, write_mesh, write_plots};
use super::plan::{Plan, SweepPlan};
use super::render::Summary;
use crate::cli::common::{output_dir, persist, temp_in};
use crate::workspace::{SweepCoverage, SweepCsv, sweep_coverage};

/// Runs the sweep of `sweep` and writes its outputs.
pub(super) fn run(plan: &Plan, sweep: &SweepPlan) -> anyhow::Result<Summary> {
    let (args, grid) = (&plan.args, &plan.grid);
    let cov = coverage_with_csv(plan, sweep)?;
    let (tried, kept) = (cov.tried, cov.kept);
    let occ = cov.occupied.clone();
    let meshes = if occ.iter().any(|&o| o) {
        vec![write_mesh(args.out_path(), grid, &occ, args.smooth)?]
    } else {
        bail!("no collision-free configuration in the sweep: nothing to mesh (checked {tried})");
    };
    let plots = write_plots(args, &plan.cell, &plan.collision, grid, &occ, None)?;
    Ok(Summary {
        mode: Mode::Sweep,
        tried,
        kept,
        compare: None,
        ply: None,
        coverage: Some(cov),
        orientation_text: String::new(),
        orientations: 0,
        voxels_reachable: occ.iter().filter(|&&o| o).count(),
        voxels_tool_down: None,
        grid: grid.clone(),
        meshes,
        csv: args.csv.clone(),
        plots,
    })
}

/// The sweep's coverage of the grid, its samples streamed into `--csv` (a temporary
/// file beside it, renamed when complete).
fn coverage_with_csv(plan: &Plan, sweep: &SweepPlan) -> anyhow::Result<SweepCoverage> {
    let (args, grid, spec) = (&plan.args, &plan.grid, &sweep.spec);
    let total = spec.count();
    let pb = progress_bar(total, args.quiet, "joint sweep");
    let mut csv = match &args.csv {
        Some(p) => {
            let dir = output_dir(p)?;
            let tmp = temp_in(dir).with_context(|| format!("cannot write `{}`", p.display()))?;
            Some(SweepCsv::new(std::io::BufWriter::new(tmp))?)
        }
        None => None,
    };
    let mut io_err: Option<csv::Error> = None;
    let max_gap_m = (!args.no_densify).then_some(0.5 * grid.voxel_m);
    let cov = sweep_coverage(
        &plan.collision,
        &plan.cell.tool.flange_from_tcp,
        spec,
        grid,
        max_gap_m,
        |samples| {
            for s in samples {
                if let (Some(w), None) = (csv.as_mut(), io_err.as_ref())
                    && let Err(e) = w.write(s)
                {
                    io_err = Some(e);
                }
            }
        },
        |done| pb.set_position(done),
    );
    pb.finish_and_clear();
    if let Some(e) = io_err {
        return Err(e).context("cannot write the CSV");
    }
    if let (Some(w), Some(p)) = (csv, &args.csv) {
        let tmp = w
            .into_inner()
            .context("cannot write the CSV")?
            .into_inner()
            .map_err(|e| e.into_error())
            .context("cannot write the CSV")?;
        persist(tmp, p)?;
    }
    Ok(cov)
}
