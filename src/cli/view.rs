//! `celldesign view`: the cell as a binary glTF 2.0 scene (`.glb`), optionally with
//! the reachability map.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};

use super::Status;
use super::common::{check_outputs, check_work, f64_in, int_in, load_cell, write_atomic};
use crate::collision::CollisionModel;
use crate::scene3d::CellScene;
use crate::workspace::{OrientationSet, compute_reach_map, map_grid};

/// Arguments of `view`.
#[derive(Debug, clap::Args)]
pub struct ViewArgs {
    /// Cell file (default: the built-in cell).
    #[arg(long)]
    pub cell: Option<PathBuf>,
    /// Where to write the scene (binary glTF; written atomically, the directory is
    /// created).
    #[arg(long, default_value = "out/cell.glb")]
    pub out: PathBuf,
    /// Add the reachable voxels, coloured by reachability index.
    #[arg(long)]
    pub workspace: bool,
    /// Voxel edge of the `--workspace` map (m).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true, requires = "workspace",
          value_parser = f64_in(0.01, false, 1.0, " m"))]
    pub resolution: f64,
    /// Approach directions per voxel of the `--workspace` map.
    #[arg(long, default_value_t = 20, allow_negative_numbers = true, requires = "workspace",
          value_parser = int_in(1usize, 100_000))]
    pub directions: usize,
    /// `--workspace`: refuse to start when the map would take more than this many
    /// evaluations (voxels × directions × 2 rolls), as `workspace --max-work`.
    #[arg(long, default_value_t = super::workspace::MAX_WORK_DEFAULT, requires = "workspace",
          allow_negative_numbers = true, value_parser = int_in(1u64, u64::MAX))]
    pub max_work: u64,
    /// `--workspace`: refuse to start when the estimated memory exceeds this (MB).
    #[arg(long, default_value_t = 1024, requires = "workspace", allow_negative_numbers = true,
          value_parser = int_in(1u64, 1 << 20))]
    pub max_memory_mb: u64,
}

/// Roll angles per approach direction of the `--workspace` map.
const ROLLS: usize = 2;

/// Runs `view`.
pub fn run(args: &ViewArgs) -> anyhow::Result<Status> {
    let cell = load_cell(args.cell.as_deref())?;
    check_outputs(&[("--out", &args.out)])?;
    let home = cell.targets.home;
    let mut scene = CellScene::new(&cell, &home).context("cannot build the scene")?;
    let mut workspace_s = None;
    let mut boundary = None;
    if args.workspace {
        let t0 = Instant::now();
        let collision = CollisionModel::new(&cell).context("cannot build the collision model")?;
        let grid = map_grid(
            &collision,
            &cell.tool.flange_from_tcp,
            cell.floor_z_m,
            args.resolution,
        );
        check_work(
            grid.len() as f64 * args.directions as f64 * ROLLS as f64,
            args.max_work,
            &format!(
                "a --workspace map of {} voxels × {} --directions × {ROLLS} rolls",
                grid.len(),
                args.directions
            ),
            "evaluations",
            "--max-work",
        )?;
        let per_voxel = std::mem::size_of::<crate::workspace::VoxelReach>() as u64;
        let mb = grid.estimate_memory_mb(per_voxel, 0);
        if mb > args.max_memory_mb {
            bail!(
                "a --workspace map of {} voxels at --resolution {} m needs about {mb} MB, more than --max-memory-mb {}; use a coarser --resolution, or raise --max-memory-mb",
                grid.len(),
                args.resolution,
                args.max_memory_mb
            );
        }
        let map = compute_reach_map(
            &collision,
            &cell.tool.flange_from_tcp,
            &cell.targets.world_from_tcp_down,
            grid,
            OrientationSet {
                directions: args.directions,
                rolls: ROLLS,
                cone: None,
            },
            &|_| {},
        )?;
        workspace_s = Some(t0.elapsed().as_secs_f64());
        boundary = Some(scene.add_reach_map(&map));
    }
    let t0 = Instant::now();
    let notes = std::mem::take(&mut scene.notes);
    let bytes = scene.to_glb();
    write_atomic(&args.out, &bytes)?;
    let scene_s = t0.elapsed().as_secs_f64();
    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "scene: {} ({:.1} kB), world z-up → glTF y-up (x→x, z→y, y→−z)",
        args.out.display(),
        bytes.len() as f64 / 1e3
    )?;
    for n in &notes {
        writeln!(stdout, "note: {n}")?;
    }
    if let (Some(ws), Some(n)) = (workspace_s, boundary) {
        writeln!(
            stdout,
            "workspace: {n} boundary voxels at {} m; map {ws:.2} s, scene {scene_s:.2} s",
            args.resolution
        )?;
    }
    Ok(Status::Ok)
}
