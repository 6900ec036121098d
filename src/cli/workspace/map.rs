//! `workspace --mode map`: the reachability map, its boundary meshes (all branches, each
//! branch, tool down), CSV, PLY and plots, and with `--compare` the other cell's map.

use std::path::{Path, PathBuf};

use anyhow::bail;

use super::Mode;
use super::compare;
use super::files::{MeshSummary, progress_bar, sibling, write_mesh, write_plots};
use super::plan::{MapPlan, Plan};
use super::render::Summary;
use crate::cli::common::write_atomic;
use crate::collision::CollisionModel;
use crate::kinematics::Branch;
use crate::model::Cell;
use crate::report::{PlyPoint, PlyValue, ply_points_bytes, reach_colour};
use crate::workspace::{OrientationSet, ReachMap, VoxelGrid, compute_reach_map};

/// Computes the map of `map_plan` and writes its outputs.
pub(super) fn run(plan: &Plan, map_plan: &MapPlan) -> anyhow::Result<Summary> {
    let (args, grid) = (&plan.args, &plan.grid);
    let orientations = map_plan.orientations;
    let map = compute(
        plan,
        &plan.cell,
        &plan.collision,
        orientations,
        "reachability map",
    )?;
    let occ = map.reachable();
    if !occ.iter().any(|&o| o) {
        bail!(
            "no voxel of the {}×{}×{} grid is reachable: nothing to mesh (a coarser --resolution than the arm's reach?)",
            grid.dims[0],
            grid.dims[1],
            grid.dims[2]
        );
    }
    let down = map.tool_down();
    let meshes = write_meshes(plan, &map, &occ, &down)?;
    if let Some(p) = &args.csv {
        write_atomic(p, &map.csv()?)?;
    }
    let ply = match (&args.ply, &map_plan.other) {
        (Some(p), None) => Some(write_ply(p, grid, &map, &orientations)?),
        _ => None,
    };
    let mut plots = write_plots(args, &plan.cell, &plan.collision, grid, &occ, Some(&map))?;
    let compare = match &map_plan.other {
        Some(other) => {
            let map_b = compute(
                plan,
                &other.cell,
                &other.collision,
                other.orientations,
                "reachability map (compare)",
            )?;
            Some(compare::write(plan, other, &map, &map_b, &mut plots)?)
        }
        None => None,
    };
    Ok(Summary {
        mode: Mode::Map,
        compare,
        ply,
        coverage: None,
        orientation_text: orientations.describe(),
        tried: map.solutions_checked,
        kept: occ.iter().filter(|&&o| o).count() as u64,
        orientations: orientations.count(),
        voxels_reachable: occ.iter().filter(|&&o| o).count(),
        voxels_tool_down: Some(down.iter().filter(|&&o| o).count()),
        grid: grid.clone(),
        meshes,
        csv: args.csv.clone(),
        plots,
    })
}

/// The map of one cell over the plan's grid, with a progress bar named `what`.
fn compute(
    plan: &Plan,
    cell: &Cell,
    collision: &CollisionModel,
    orientations: OrientationSet,
    what: &str,
) -> anyhow::Result<ReachMap> {
    let grid = &plan.grid;
    let pb = progress_bar(grid.len() as u64, plan.args.quiet, what);
    let map = compute_reach_map(
        collision,
        &cell.tool.flange_from_tcp,
        &cell.targets.world_from_tcp_down,
        grid.clone(),
        orientations,
        &|n| pb.inc(n),
    )?;
    pb.finish_and_clear();
    Ok(map)
}

/// The boundary meshes: `--out`, one per branch with `--per-branch`, and the tool-down
/// set with `--tool-down-stl`.
fn write_meshes(
    plan: &Plan,
    map: &ReachMap,
    occ: &[bool],
    down: &[bool],
) -> anyhow::Result<Vec<MeshSummary>> {
    let (args, grid) = (&plan.args, &plan.grid);
    let mut meshes = vec![write_mesh(args.out_path(), grid, occ, args.smooth)?];
    if args.per_branch {
        for b in Branch::ALL.map(|b| b.with_style(map.branch_style)) {
            let occ_b = map.reachable_by_branch(b.index());
            meshes.push(write_mesh(
                &sibling(args.out_path(), b.label()),
                grid,
                &occ_b,
                args.smooth,
            )?);
        }
    }
    if let Some(p) = &args.tool_down_stl {
        meshes.push(write_mesh(p, grid, down, args.smooth)?);
    }
    Ok(meshes)
}

/// `--ply`: the reachable voxel centres coloured by reachability index; the path and
/// the number of points.
fn write_ply(
    p: &Path,
    grid: &VoxelGrid,
    map: &ReachMap,
    orientations: &OrientationSet,
) -> anyhow::Result<(PathBuf, usize)> {
    let points: Vec<PlyPoint> = map
        .voxels
        .iter()
        .enumerate()
        .filter(|(_, v)| v.reach_index > 0.0)
        .map(|(idx, v)| {
            let [i, j, k] = grid.coords(idx);
            PlyPoint {
                p_world: grid.center(i, j, k),
                rgb: reach_colour(v.reach_index),
                value: v.reach_index,
            }
        })
        .collect();
    let comments = vec![
        "celldesign workspace: reachable voxel centres, world frame, metres".to_string(),
        format!("voxel {} m; {}", grid.voxel_m, orientations.describe()),
        "colour: viridis of reach_index (0 … 1)".to_string(),
    ];
    let bytes = ply_points_bytes(&points, PlyValue::ReachIndex, &comments)?;
    write_atomic(p, &bytes)?;
    Ok((p.to_path_buf(), points.len()))
}
