//! `celldesign view`: the cell as a binary glTF 2.0 scene (`.glb`), optionally with
//! the reachability map.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};

use super::Status;
use super::common::{check_writable, load_cell, write_atomic};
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
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub resolution: f64,
    /// Approach directions per voxel of the `--workspace` map.
    #[arg(long, default_value_t = 20)]
    pub directions: usize,
}

/// Runs `view`.
pub fn run(args: &ViewArgs) -> anyhow::Result<Status> {
    let cell = load_cell(args.cell.as_deref())?;
    check_writable(&args.out)?;
    let home = cell.targets.home;
    let mut scene = CellScene::new(&cell, &home).context("cannot build the scene")?;
    let mut workspace_s = None;
    let mut boundary = None;
    if args.workspace {
        if !(args.resolution.is_finite() && args.resolution >= 0.01) {
            bail!(
                "--resolution {}: the voxel edge must be a finite length ≥ 0.01 m",
                args.resolution
            );
        }
        if args.directions == 0 {
            bail!("--directions must be at least 1");
        }
        let t0 = Instant::now();
        let collision = CollisionModel::new(&cell).context("cannot build the collision model")?;
        let grid = map_grid(
            &collision,
            &cell.tool.flange_from_tcp,
            cell.floor_z_m,
            args.resolution,
        );
        let map = compute_reach_map(
            &collision,
            &cell.tool.flange_from_tcp,
            &cell.targets.world_from_tcp_down,
            grid,
            OrientationSet {
                directions: args.directions,
                rolls: 2,
                cone: None,
            },
            &|_| {},
        )?;
        workspace_s = Some(t0.elapsed().as_secs_f64());
        boundary = Some(scene.add_reach_map(&map));
    }
    let t0 = Instant::now();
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
    if let (Some(ws), Some(n)) = (workspace_s, boundary) {
        writeln!(
            stdout,
            "workspace: {n} boundary voxels at {} m; map {ws:.2} s, scene {scene_s:.2} s",
            args.resolution
        )?;
    }
    Ok(Status::Ok)
}
