//! The flags of `workspace`, exactly as given ([`WorkspaceArgs`]), and the parsers of
//! its structured values (`--orientation`, `--sweep`).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use crate::cli::common::{TextOrJson, f64_in, int_in};
use crate::workspace::{Cone, JointSweep};

/// What to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    /// Reachability map: voxel centres × tool orientations through analytic IK.
    Map,
    /// Joint sweep: step the chosen joints, keep the collision-free configurations.
    Sweep,
}

/// Arguments of `workspace`.
#[derive(Clone, Debug, clap::Args)]
pub struct WorkspaceArgs {
    /// Cell file (default: the built-in cell).
    #[arg(long)]
    pub cell: Option<PathBuf>,
    /// Map (default) or sweep.
    #[arg(long, value_enum, default_value_t = Mode::Map)]
    pub mode: Mode,
    /// Boundary STL of the reachable set (binary, metres, world frame). Default:
    /// `out/workspace.stl` (the `out/` directory is created when missing).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the samples (sweep) or voxels (map) as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write PNG and SVG plots into this directory.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Voxel edge length (m) of the map and of the STL's occupancy grid.
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true,
          value_parser = f64_in(0.005, false, 1.0, " m"))]
    pub resolution: f64,
    /// Map: approach directions per voxel (spread evenly over the sphere).
    #[arg(long, default_value_t = 50, allow_negative_numbers = true,
          value_parser = int_in(1usize, 100_000))]
    pub directions: usize,
    /// Map: roll angles about each approach direction.
    #[arg(long, default_value_t = 2, allow_negative_numbers = true,
          value_parser = int_in(1usize, 3600))]
    pub rolls: usize,
    /// Map: the task's orientations. `any` (default): the whole sphere.
    /// `tool-down:DEG`: the tool axis within DEG of straight down (the cell's tool-down
    /// orientation), any yaw. `axis:A:DEG` with A one of x, y, z, -x, -y, -z: the tool
    /// axis within DEG of that world axis, any roll. The cone is sampled with
    /// --directions directions (its axis plus an equal-area Fibonacci cap) × --rolls.
    #[arg(
        long,
        default_value = "any",
        value_name = "any|tool-down:DEG|axis:A:DEG"
    )]
    pub orientation: String,
    /// Sweep: a swept joint as JOINT:START_DEG:END_DEG:STEPS (joint 1–6), repeatable.
    /// Example (the seed's planar sweep): --sweep 2:-180:176.4:100 --sweep 3:-180:176.4:100
    #[arg(
        long,
        value_name = "J:START:END:STEPS",
        conflicts_with = "full_step_deg"
    )]
    pub sweep: Vec<String>,
    /// Sweep: sweep joints 1–5 over a full turn each at this step (degrees).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true,
          value_parser = f64_in(0.01, false, 360.0, "°"))]
    pub full_step_deg: Option<f64>,
    /// Sweep: voxelise only the sweep-grid configurations. By default the segments
    /// between neighbouring configurations are sampled so that consecutive TCP points
    /// are less than half a voxel apart (collision-checked), which closes the holes a
    /// coarse step leaves; without it, a warning gives the largest gap and the step
    /// that would close it.
    #[arg(long)]
    pub no_densify: bool,
    /// Sweep: values of the joints that are not swept, degrees (default: home).
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        num_args = 6,
        value_parser = f64_in(-720.0, false, 720.0, "°")
    )]
    pub hold_deg: Option<Vec<f64>>,
    /// Map: also write the reachable voxel centres as a binary PLY point cloud with
    /// per-vertex colour (the plots' viridis map of the reachability index) and the
    /// index as the float property `reach_index`. With --compare: the lost, kept and
    /// gained voxels coloured by class (red, grey, green; uchar `class` 0, 1, 2).
    #[arg(long, value_name = "FILE")]
    pub ply: Option<PathBuf>,
    /// Map: compare with another cell file: both maps on one grid; writes the lost,
    /// kept and gained voxels as `<out stem>_lost.stl` / `_kept` / `_gained`, a PLY
    /// coloured by class (--ply, default `<out stem>_compare.ply`), section plots of the
    /// difference, and a table of volumes and of the targets' reach index.
    #[arg(long, value_name = "OTHER.toml")]
    pub compare: Option<PathBuf>,
    /// Map: also write one STL per IK branch (`<out stem>_<branch>.stl`).
    #[arg(long)]
    pub per_branch: bool,
    /// Map: also write the tool-down region as STL here.
    #[arg(long, value_name = "FILE")]
    pub tool_down_stl: Option<PathBuf>,
    /// Taubin smoothing iterations on the STL (0: the exact voxel surface).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true,
          value_parser = int_in(0usize, 1000))]
    pub smooth: usize,
    /// Ignore the cell's fixtures: the robot alone on its floor.
    #[arg(long)]
    pub robot_only: bool,
    /// Worker threads (default: all cores). Output is identical for any count.
    #[arg(long, allow_negative_numbers = true, value_parser = int_in(1usize, 256))]
    pub threads: Option<usize>,
    /// Refuse to start when the estimated memory exceeds this (MB).
    #[arg(long, default_value_t = 1024, allow_negative_numbers = true,
          value_parser = int_in(1u64, 1 << 20))]
    pub max_memory_mb: u64,
    /// Refuse to start when the run would take more than this many evaluations (map:
    /// voxels × orientations; sweep: configurations). The default, 2·10⁹, is a few
    /// minutes on 2 cores; raise it for bigger runs.
    #[arg(long, default_value_t = MAX_WORK_DEFAULT, allow_negative_numbers = true,
          value_parser = int_in(1u64, u64::MAX))]
    pub max_work: u64,
    /// Summary format (text or json).
    #[arg(long, value_enum, default_value_t = TextOrJson::Text)]
    pub format: TextOrJson,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Default of `--max-work`.
pub const MAX_WORK_DEFAULT: u64 = 2_000_000_000;

impl WorkspaceArgs {
    pub(super) fn out_path(&self) -> &Path {
        self.out
            .as_deref()
            .unwrap_or(Path::new("out/workspace.stl"))
    }
}

/// Parses `--orientation`: `None` for `any`, else the task cone.
pub fn parse_orientation(
    s: &str,
    world_from_tcp_down: &nalgebra::UnitQuaternion<f64>,
) -> anyhow::Result<Option<Cone>> {
    let allowed =
        "allowed: any, tool-down:DEG, axis:A:DEG with A in x, y, z, -x, -y, -z and DEG in 0–180";
    let angle = |t: &str| -> anyhow::Result<f64> {
        let deg: f64 = t.trim().parse().with_context(|| {
            format!("--orientation `{s}`: `{t}` is not a number of degrees; {allowed}")
        })?;
        if !(0.0..=180.0).contains(&deg) {
            bail!("--orientation `{s}`: half-angle {deg}° is outside 0–180°; {allowed}");
        }
        Ok(deg.to_radians())
    };
    let parts: Vec<&str> = s.split(':').collect();
    match parts.as_slice() {
        ["any"] => Ok(None),
        ["tool-down", deg] => Ok(Some(Cone::tool_down(angle(deg)?, world_from_tcp_down))),
        ["axis", a, deg] => {
            let (negative, name) = match a.strip_prefix('-') {
                Some(n) => (true, n),
                None => (false, a.strip_prefix('+').unwrap_or(a)),
            };
            let axis = match name {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                _ => bail!("--orientation `{s}`: unknown axis `{a}`; {allowed}"),
            };
            Ok(Some(Cone::about_axis(axis, negative, angle(deg)?)))
        }
        _ => bail!("--orientation `{s}`: {allowed}"),
    }
}

pub(super) fn parse_sweep(s: &str) -> anyhow::Result<JointSweep> {
    let parts: Vec<&str> = s.split(':').collect();
    let what =
        || format!("--sweep `{s}`: expected JOINT:START_DEG:END_DEG:STEPS, e.g. 2:-180:176.4:100");
    if parts.len() != 4 {
        bail!(what());
    }
    let joint: usize = parts[0].parse().with_context(what)?;
    if !(1..=6).contains(&joint) {
        bail!("--sweep `{s}`: joint must be 1–6, got {joint}");
    }
    let start: f64 = parts[1].parse().with_context(what)?;
    let end: f64 = parts[2].parse().with_context(what)?;
    let steps: usize = parts[3].parse().with_context(what)?;
    if !(start.is_finite() && end.is_finite() && start.abs() <= 720.0 && end.abs() <= 720.0) {
        bail!("--sweep `{s}`: start and end must be within -720 … 720 degrees");
    }
    if !(1..=1_000_000).contains(&steps) {
        bail!("--sweep `{s}`: steps must be 1 … 1000000");
    }
    Ok(JointSweep {
        joint: joint - 1,
        start_rad: start.to_radians(),
        end_rad: end.to_radians(),
        steps,
    })
}
