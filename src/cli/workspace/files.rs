//! What `workspace` writes: boundary meshes, plots, and the progress bar while it works.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};

use super::WorkspaceArgs;
use crate::cli::common::write_atomic;
use crate::collision::CollisionModel;
use crate::model::Cell;
use crate::report::{PlotScene, SectionData, SectionPlane, section, stl_bytes, workspace_views};
use crate::workspace::{ReachMap, VoxelGrid, boundary_mesh, check_mesh};

pub(super) fn progress_bar(len: u64, quiet: bool, what: &str) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template(
            "{msg} {bar:40.cyan/blue} {percent:>3}% {human_pos}/{human_len} ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb.set_message(what.to_string());
    pb
}

#[derive(Clone)]
pub(super) struct MeshSummary {
    pub path: PathBuf,
    pub triangles: usize,
    pub watertight: bool,
    pub euler: i64,
    pub volume_m3: f64,
    pub voxels_added: usize,
}

pub(super) fn write_mesh(
    path: &Path,
    grid: &VoxelGrid,
    occ: &[bool],
    smooth: usize,
) -> anyhow::Result<MeshSummary> {
    let (mesh, stats) = boundary_mesh(grid, occ, smooth);
    let check = check_mesh(&mesh);
    let bytes = stl_bytes(&mesh).context("cannot encode the STL")?;
    write_atomic(path, &bytes)?;
    Ok(MeshSummary {
        path: path.to_path_buf(),
        triangles: check.triangles,
        watertight: check.is_watertight(),
        euler: check.euler,
        volume_m3: check.volume_m3,
        voxels_added: stats.voxels_added,
    })
}

pub(super) fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "workspace".into());
    let ext = path
        .extension()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "stl".into());
    path.with_file_name(format!("{stem}_{suffix}.{ext}"))
}

/// The four section planes of `--plots`: vertical through the robot base (x–z at the
/// base's y, y–z at its x) and horizontal at the pick and the first drop height.
pub(super) fn section_planes(cell: &Cell) -> [(&'static str, SectionPlane); 4] {
    let base = cell.robot.world_from_base.translation.vector;
    let pick_z = cell.pick_pose_world().translation.vector.z;
    let drop_z = cell.bins.first().map_or(pick_z, |b| b.drop_point_world().z);
    [
        ("section_xz", SectionPlane::Y(base.y)),
        ("section_yz", SectionPlane::X(base.x)),
        ("slice_pick", SectionPlane::Z(pick_z)),
        ("slice_drop", SectionPlane::Z(drop_z)),
    ]
}

pub(super) fn write_plot_files(
    dir: &Path,
    plots: Vec<crate::report::Plot>,
) -> anyhow::Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    for p in plots {
        let png = dir.join(format!("{}.png", p.name));
        let svg = dir.join(format!("{}.svg", p.name));
        write_atomic(&png, &p.png)?;
        write_atomic(&svg, p.svg.as_bytes())?;
        written.push(png);
        written.push(svg);
    }
    Ok(written)
}

pub(super) fn write_plots(
    args: &WorkspaceArgs,
    cell: &Cell,
    collision: &CollisionModel,
    grid: &VoxelGrid,
    occ: &[bool],
    map: Option<&ReachMap>,
) -> anyhow::Result<Vec<PathBuf>> {
    let Some(dir) = &args.plots else {
        return Ok(Vec::new());
    };
    let scene = PlotScene::from_cell(cell, collision);
    let mut plots = workspace_views(grid, occ, &scene)?;
    let (data, what) = match map {
        Some(m) => (SectionData::Index(m), "Reachability index"),
        None => (SectionData::Occupancy(occ), "Reachable (sweep)"),
    };
    for (name, plane) in section_planes(cell) {
        match section(grid, data, plane, name, what, &scene)? {
            Some(p) => plots.push(p),
            None => bail!("the {name} plane ({plane:?}, m) lies outside the workspace grid"),
        }
    }
    write_plot_files(dir, plots)
}
