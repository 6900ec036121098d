//! `workspace --compare`: the voxels a layout change loses, keeps and gains, as one mesh
//! per class, a classified PLY, section plots of the difference and the targets'
//! reachability in both cells.

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::files::{MeshSummary, section_planes, sibling, write_mesh, write_plot_files};
use super::plan::{OtherCell, Plan};
use crate::cli::common::write_atomic;
use crate::report::{
    CLASS_COLOURS, PlotScene, PlyPoint, PlyValue, SectionData, SectionPlane, ply_points_bytes,
    section, stl_bytes,
};
use crate::workspace::{ReachClass, ReachComparison, ReachMap, target_indices};

/// What a compare wrote and found.
pub(super) struct CompareSummary {
    pub other: PathBuf,
    pub counts: [usize; 3],
    pub voxel_m3: f64,
    /// (target, index in A, index in B); `None` where the cell has no such target or
    /// it lies outside the grid.
    pub targets: Vec<(String, Option<f32>, Option<f32>)>,
    pub meshes: Vec<(ReachClass, Option<MeshSummary>)>,
    pub ply: PathBuf,
}

/// Compares map `a` (the plan's cell) with map `b` (`other`) and writes the meshes, the
/// PLY and the plots (their paths appended to `plots`).
pub(super) fn write(
    plan: &Plan,
    other: &OtherCell,
    a: &ReachMap,
    b: &ReachMap,
    plots: &mut Vec<PathBuf>,
) -> anyhow::Result<CompareSummary> {
    let args = &plan.args;
    let cmp = ReachComparison::new(a, b)?;
    let meshes = write_class_meshes(plan, &cmp)?;
    let ply = write_ply(plan, &cmp)?;
    plots.extend(write_plots(plan, other, &cmp)?);
    // Targets by name: A's at A's positions in map A, B's at B's in map B.
    let targets = target_indices(
        a,
        &PlotScene::cell_targets(&plan.cell),
        b,
        &PlotScene::cell_targets(&other.cell),
    );
    Ok(CompareSummary {
        other: args.compare.clone().unwrap_or_default(),
        counts: cmp.counts,
        voxel_m3: cmp.grid.voxel_volume_m3(),
        targets,
        meshes,
        ply,
    })
}

/// One boundary mesh per class beside `--out`; an empty class has no surface, and an
/// STL without triangles says so.
fn write_class_meshes(
    plan: &Plan,
    cmp: &ReachComparison,
) -> anyhow::Result<Vec<(ReachClass, Option<MeshSummary>)>> {
    let args = &plan.args;
    let mut meshes = Vec::new();
    for class in ReachClass::ALL {
        let path = sibling(args.out_path(), class.label());
        let occ = cmp.occupancy(class);
        if cmp.counts[class.index()] == 0 {
            let bytes = stl_bytes(&crate::workspace::TriMesh::default())
                .context("cannot encode the STL")?;
            write_atomic(&path, &bytes)?;
            meshes.push((class, None));
        } else {
            meshes.push((
                class,
                Some(write_mesh(&path, &cmp.grid, &occ, args.smooth)?),
            ));
        }
    }
    Ok(meshes)
}

/// The classified voxel centres, into `--ply` or `<out>_compare.ply`.
fn write_ply(plan: &Plan, cmp: &ReachComparison) -> anyhow::Result<PathBuf> {
    let (args, grid) = (&plan.args, &cmp.grid);
    let points: Vec<PlyPoint> = cmp
        .classes
        .iter()
        .enumerate()
        .filter_map(|(idx, c)| {
            let c = (*c)?;
            let [i, j, k] = grid.coords(idx);
            Some(PlyPoint {
                p_world: grid.center(i, j, k),
                rgb: CLASS_COLOURS[c.index()],
                value: c.index() as f32,
            })
        })
        .collect();
    let ply = args.ply.clone().unwrap_or_else(|| {
        let mut p = sibling(args.out_path(), "compare");
        p.set_extension("ply");
        p
    });
    let comments = vec![
        "celldesign workspace --compare: voxel centres, world frame, metres".to_string(),
        format!(
            "A = {}, B = {}",
            args.cell
                .as_ref()
                .map_or("the built-in default cell".into(), |p| p
                    .display()
                    .to_string()),
            args.compare
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        ),
        "class: 0 lost (red), 1 kept (grey), 2 gained (green)".to_string(),
    ];
    write_atomic(
        &ply,
        &ply_points_bytes(&points, PlyValue::Class, &comments)?,
    )?;
    Ok(ply)
}

/// Section plots of the difference, into `--plots` or beside `--out`: the cell's four
/// planes and two through the centroid of the change, over the fixtures of both cells.
fn write_plots(
    plan: &Plan,
    other: &OtherCell,
    cmp: &ReachComparison,
) -> anyhow::Result<Vec<PathBuf>> {
    let out = plan.args.out_path();
    let dir = match &plan.args.plots {
        Some(d) => d.clone(),
        None => out
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
    };
    let scene = both_scenes(plan, other);
    let mut planes: Vec<(String, SectionPlane)> = section_planes(&plan.cell)
        .iter()
        .map(|(n, p)| {
            (
                n.replace("section", "compare").replace("slice", "compare"),
                *p,
            )
        })
        .collect();
    // Through the centroid of the changed voxels, where the difference is.
    if let Some(m) = cmp.change_centroid() {
        planes.push(("compare_change_top".into(), SectionPlane::Z(m.z)));
        planes.push(("compare_change_xz".into(), SectionPlane::Y(m.y)));
    }
    let mut figs = Vec::new();
    for (name, plane) in planes {
        if let Some(p) = section(
            &cmp.grid,
            SectionData::Classes(&cmp.classes),
            plane,
            &name,
            "Reach lost / kept / gained",
            &scene,
        )? {
            figs.push(p);
        }
    }
    write_plot_files(&dir, figs)
}

/// Fixtures of both cells: B's new ones marked.
fn both_scenes(plan: &Plan, other: &OtherCell) -> PlotScene {
    let mut scene = PlotScene::from_cell(&plan.cell, &plan.collision);
    let scene_b = PlotScene::from_cell(&other.cell, &other.collision);
    for o in scene_b.outlines {
        if !scene.outlines.contains(&o) {
            let label = if o.0.is_empty() {
                o.0
            } else {
                format!("{} (B)", o.0)
            };
            scene.outlines.push((label, o.1, o.2));
        }
    }
    scene
}
