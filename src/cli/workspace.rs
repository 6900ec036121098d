//! `celldesign workspace`: the reachable workspace of a cell — a collision-checked
//! joint sweep (the seed's method) or a reachability map with orientations — exported
//! as a watertight boundary STL, CSV and plots.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};

use super::Status;
use super::common::{
    TextOrJson, check_outputs, check_writable_dir, f64_in, fmt_f, int_in, load_cell, output_dir,
    persist, temp_in, write_atomic,
};
use crate::collision::CollisionModel;
use crate::kinematics::Branch;
use crate::model::Cell;
use crate::report::{
    CLASS_COLOURS, PlotScene, PlyPoint, PlyValue, SectionData, SectionPlane, ply_points_bytes,
    reach_colour, section, stl_bytes, workspace_views,
};
use crate::workspace::{
    Cone, JointSweep, OrientationSet, ReachClass, ReachComparison, ReachMap, SweepCoverage,
    SweepCsv, SweepSpec, VoxelGrid, boundary_mesh, check_mesh, compute_reach_map, map_grid,
    sweep_coverage,
};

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

/// Refuses a run whose `work` (evaluations, as a float so products cannot overflow)
/// exceeds `--max-work`.
fn refuse_if_too_much_work(args: &WorkspaceArgs, work: f64, what: &str) -> anyhow::Result<()> {
    if work > args.max_work as f64 {
        bail!(
            "{what} needs about {work:.2e} evaluations, more than --max-work {}; make it smaller, or raise --max-work",
            args.max_work
        );
    }
    Ok(())
}

impl WorkspaceArgs {
    fn out_path(&self) -> &Path {
        self.out
            .as_deref()
            .unwrap_or(Path::new("out/workspace.stl"))
    }
}

/// The collision model the workspace uses: the whole cell, or the robot on its floor.
fn collision_for(cell: &Cell, robot_only: bool) -> anyhow::Result<CollisionModel> {
    Ok(if robot_only {
        CollisionModel::robot_only(cell)?
    } else {
        CollisionModel::new(cell)?
    })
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

/// A one-line description of the orientation set.
fn describe_orientations(o: &OrientationSet) -> String {
    match &o.cone {
        None => format!(
            "any orientation: {} directions × {} rolls",
            o.directions, o.rolls
        ),
        Some(c) => {
            let a = c.axis_world;
            let name = ["x", "y", "z"]
                .iter()
                .enumerate()
                .find(|(i, _)| a[*i].abs() > 0.5)
                .map(|(i, n)| format!("{}{n}", if a[i] < 0.0 { "−" } else { "+" }))
                .unwrap_or_default();
            let deg = c.half_angle_rad.to_degrees();
            if c.half_angle_rad == 0.0 {
                format!("tool axis along world {name}: {} rolls", o.rolls)
            } else {
                format!(
                    "tool axis within {}° of world {name}: {} directions × {} rolls",
                    fmt_f(deg, 1),
                    o.directions,
                    o.rolls
                )
            }
        }
    }
}

fn parse_sweep(s: &str) -> anyhow::Result<JointSweep> {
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

fn progress_bar(len: u64, quiet: bool, what: &str) -> ProgressBar {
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
struct MeshSummary {
    path: PathBuf,
    triangles: usize,
    watertight: bool,
    euler: i64,
    volume_m3: f64,
    voxels_added: usize,
}

fn write_mesh(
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

fn sibling(path: &Path, suffix: &str) -> PathBuf {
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

/// Runs `workspace`.
pub fn run(args: &WorkspaceArgs) -> anyhow::Result<Status> {
    if !(args.resolution.is_finite() && args.resolution > 0.0) {
        bail!(
            "--resolution must be a positive number of metres, got {}",
            args.resolution
        );
    }
    let cell = load_cell(args.cell.as_deref())?;
    let collision = collision_for(&cell, args.robot_only)?;
    let out = match &args.out {
        Some(p) => p.clone(),
        None => {
            std::fs::create_dir_all("out")
                .context("cannot create the default output directory `out`")?;
            PathBuf::from("out/workspace.stl")
        }
    };
    let args = &WorkspaceArgs {
        out: Some(out),
        ..args.clone()
    };
    // Every output is checked before the work starts.
    let mut outputs: Vec<(String, PathBuf)> = vec![("--out".into(), args.out_path().to_path_buf())];
    let branches =
        crate::kinematics::ArmIk::new(&cell.robot).map_or(Branch::ALL, |ik| ik.branches());
    if args.per_branch {
        for b in branches {
            outputs.push((
                format!("--per-branch ({})", b.label()),
                sibling(args.out_path(), b.label()),
            ));
        }
    }
    outputs.extend(args.csv.clone().map(|p| ("--csv".into(), p)));
    outputs.extend(
        args.tool_down_stl
            .clone()
            .map(|p| ("--tool-down-stl".into(), p)),
    );
    outputs.extend(args.ply.clone().map(|p| ("--ply".into(), p)));
    let named: Vec<(&str, &Path)> = outputs
        .iter()
        .map(|(o, p)| (o.as_str(), p.as_path()))
        .collect();
    check_outputs(&named)?;
    if let Some(dir) = &args.plots {
        check_writable_dir("--plots", dir)?;
    }
    if args.mode == Mode::Sweep
        && (args.per_branch
            || args.tool_down_stl.is_some()
            || args.ply.is_some()
            || args.compare.is_some()
            || args.orientation != "any")
    {
        bail!(
            "--per-branch, --tool-down-stl, --ply, --compare and --orientation need --mode map (a sweep has no orientation set)"
        );
    }
    if args.mode == Mode::Map
        && (!args.sweep.is_empty() || args.full_step_deg.is_some() || args.hold_deg.is_some())
    {
        bail!("--sweep, --full-step-deg and --hold-deg need --mode sweep");
    }
    let grid = map_grid(
        &collision,
        &cell.tool.flange_from_tcp,
        cell.floor_z_m,
        args.resolution,
    );
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        if n == 0 {
            bail!("--threads must be at least 1");
        }
        pool = pool.num_threads(n);
    }
    let pool = pool.build().context("cannot start the worker threads")?;
    let started = Instant::now();
    let summary = pool.install(|| match args.mode {
        Mode::Map => run_map(args, &cell, &collision, grid),
        Mode::Sweep => run_sweep_mode(args, &cell, &collision, grid),
    })?;
    let elapsed_s = started.elapsed().as_secs_f64();
    print_summary(args, &summary, elapsed_s)?;
    Ok(Status::Ok)
}

struct Summary {
    mode: Mode,
    compare: Option<CompareSummary>,
    ply: Option<(PathBuf, usize)>,
    coverage: Option<SweepCoverage>,
    orientation_text: String,
    tried: u64,
    kept: u64,
    orientations: usize,
    grid: VoxelGrid,
    voxels_reachable: usize,
    voxels_tool_down: Option<usize>,
    meshes: Vec<MeshSummary>,
    csv: Option<PathBuf>,
    plots: Vec<PathBuf>,
}

pub(super) fn estimate_memory_mb(grid: &VoxelGrid, per_voxel_bytes: u64, extra_bytes: u64) -> u64 {
    // Map results + occupancy + the padded grid and lattice index of the mesher, plus
    // what does not scale with the grid (the orientation list).
    (grid.len() as u64)
        .saturating_mul(per_voxel_bytes + 1 + 1 + 4)
        .saturating_add(extra_bytes)
        / (1 << 20)
        + 16
}

fn refuse_if_too_big(
    args: &WorkspaceArgs,
    grid: &VoxelGrid,
    per_voxel_bytes: u64,
    extra_bytes: u64,
) -> anyhow::Result<()> {
    let mb = estimate_memory_mb(grid, per_voxel_bytes, extra_bytes);
    if mb > args.max_memory_mb {
        bail!(
            "a {}×{}×{} grid at {} m needs about {mb} MB, more than --max-memory-mb {}; use a coarser --resolution (memory grows with 1/resolution³)",
            grid.dims[0],
            grid.dims[1],
            grid.dims[2],
            args.resolution,
            args.max_memory_mb
        );
    }
    Ok(())
}

/// The four section planes of `--plots`: vertical through the robot base (x–z at the
/// base's y, y–z at its x) and horizontal at the pick and the first drop height.
fn section_planes(cell: &Cell) -> [(&'static str, SectionPlane); 4] {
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

fn write_plot_files(dir: &Path, plots: Vec<crate::report::Plot>) -> anyhow::Result<Vec<PathBuf>> {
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

fn write_plots(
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

fn run_map(
    args: &WorkspaceArgs,
    cell: &Cell,
    collision: &CollisionModel,
    grid: VoxelGrid,
) -> anyhow::Result<Summary> {
    if args.directions == 0 || args.rolls == 0 {
        bail!("--directions and --rolls must be at least 1");
    }
    let other = match &args.compare {
        Some(p) => {
            let other_cell = load_cell(Some(p))?;
            let other_collision = collision_for(&other_cell, args.robot_only)?;
            Some((other_cell, other_collision))
        }
        None => None,
    };
    let grid = match &other {
        Some((c, col)) => grid.union_aligned(&map_grid(
            col,
            &c.tool.flange_from_tcp,
            c.floor_z_m,
            args.resolution,
        )),
        None => grid,
    };
    // One map (or two and their classes when comparing), the PLY's points.
    let per_voxel = std::mem::size_of::<crate::workspace::VoxelReach>() as u64;
    let per_voxel = match other {
        Some(_) => 2 * per_voxel + 2,
        None => per_voxel,
    } + if args.ply.is_some() || other.is_some() {
        2 * std::mem::size_of::<PlyPoint>() as u64
    } else {
        0
    };
    let n_orientations = args.directions as f64 * args.rolls as f64;
    // Two maps when comparing.
    let maps = if other.is_some() { 2.0 } else { 1.0 };
    refuse_if_too_much_work(
        args,
        maps * grid.len() as f64 * n_orientations,
        &format!(
            "{} of {} voxels × {} directions × {} rolls",
            if other.is_some() { "two maps" } else { "a map" },
            grid.len(),
            args.directions,
            args.rolls
        ),
    )?;
    refuse_if_too_big(
        args,
        &grid,
        per_voxel,
        // The orientation list (one rotation each, twice for the tool-down set).
        (n_orientations * 2.0 * std::mem::size_of::<crate::math::UnitQuaternion<f64>>() as f64)
            as u64,
    )?;
    let orientations = OrientationSet {
        directions: args.directions,
        rolls: args.rolls,
        cone: parse_orientation(&args.orientation, &cell.targets.world_from_tcp_down)?,
    };
    let pb = progress_bar(grid.len() as u64, args.quiet, "reachability map");
    let map = compute_reach_map(
        collision,
        &cell.tool.flange_from_tcp,
        &cell.targets.world_from_tcp_down,
        grid.clone(),
        orientations,
        &|n| pb.inc(n),
    )?;
    pb.finish_and_clear();
    let occ = map.reachable();
    if !occ.iter().any(|&o| o) {
        bail!(
            "no voxel of the {}×{}×{} grid is reachable: nothing to mesh (a coarser --resolution than the arm's reach?)",
            grid.dims[0],
            grid.dims[1],
            grid.dims[2]
        );
    }
    let mut meshes = vec![write_mesh(args.out_path(), &grid, &occ, args.smooth)?];
    if args.per_branch {
        for b in Branch::ALL.map(|b| b.with_style(map.branch_style)) {
            let occ_b = map.reachable_by_branch(b.index());
            meshes.push(write_mesh(
                &sibling(args.out_path(), b.label()),
                &grid,
                &occ_b,
                args.smooth,
            )?);
        }
    }
    let down = map.tool_down();
    if let Some(p) = &args.tool_down_stl {
        meshes.push(write_mesh(p, &grid, &down, args.smooth)?);
    }
    if let Some(p) = &args.csv {
        write_atomic(p, &map.csv()?)?;
    }
    let mut ply_written = None;
    if let (Some(p), None) = (&args.ply, &other) {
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
            format!(
                "voxel {} m; {}",
                grid.voxel_m,
                describe_orientations(&orientations)
            ),
            "colour: viridis of reach_index (0 … 1)".to_string(),
        ];
        let bytes = ply_points_bytes(&points, PlyValue::ReachIndex, &comments)?;
        write_atomic(p, &bytes)?;
        ply_written = Some((p.clone(), points.len()));
    }
    let mut plots = write_plots(args, cell, collision, &grid, &occ, Some(&map))?;
    let compare = match &other {
        Some((other_cell, other_collision)) => {
            let pb = progress_bar(grid.len() as u64, args.quiet, "reachability map (compare)");
            let map_b = compute_reach_map(
                other_collision,
                &other_cell.tool.flange_from_tcp,
                &other_cell.targets.world_from_tcp_down,
                grid.clone(),
                OrientationSet {
                    cone: parse_orientation(
                        &args.orientation,
                        &other_cell.targets.world_from_tcp_down,
                    )?,
                    ..orientations
                },
                &|n| pb.inc(n),
            )?;
            pb.finish_and_clear();
            let c = write_compare(
                args,
                cell,
                collision,
                other_cell,
                other_collision,
                &map,
                &map_b,
                &mut plots,
            )?;
            Some(c)
        }
        None => None,
    };
    Ok(Summary {
        mode: Mode::Map,
        compare,
        ply: ply_written,
        coverage: None,
        orientation_text: describe_orientations(&orientations),
        tried: map.solutions_checked,
        kept: occ.iter().filter(|&&o| o).count() as u64,
        orientations: orientations.count(),
        voxels_reachable: occ.iter().filter(|&&o| o).count(),
        voxels_tool_down: Some(down.iter().filter(|&&o| o).count()),
        grid,
        meshes,
        csv: args.csv.clone(),
        plots,
    })
}

/// What a compare wrote and found.
struct CompareSummary {
    other: PathBuf,
    counts: [usize; 3],
    voxel_m3: f64,
    /// (target, index in A, index in B); `None` where the cell has no such target or
    /// it lies outside the grid.
    targets: Vec<(String, Option<f32>, Option<f32>)>,
    meshes: Vec<(ReachClass, Option<MeshSummary>)>,
    ply: PathBuf,
}

fn write_compare(
    args: &WorkspaceArgs,
    cell: &Cell,
    collision: &CollisionModel,
    other: &Cell,
    other_collision: &CollisionModel,
    a: &ReachMap,
    b: &ReachMap,
    plots: &mut Vec<PathBuf>,
) -> anyhow::Result<CompareSummary> {
    let cmp = ReachComparison::new(a, b)?;
    let grid = &cmp.grid;
    let out = args.out_path();
    let mut meshes = Vec::new();
    for class in ReachClass::ALL {
        let path = sibling(out, class.label());
        let occ = cmp.occupancy(class);
        if cmp.counts[class.index()] == 0 {
            // An empty class has no surface: an STL without triangles says so.
            let bytes = stl_bytes(&crate::workspace::TriMesh::default())
                .context("cannot encode the STL")?;
            write_atomic(&path, &bytes)?;
            meshes.push((class, None));
        } else {
            meshes.push((class, Some(write_mesh(&path, grid, &occ, args.smooth)?)));
        }
    }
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
        let mut p = sibling(out, "compare");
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
    // Section plots of the difference.
    let dir = match &args.plots {
        Some(d) => d.clone(),
        None => out
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
    };
    // Fixtures of both cells: B's new ones marked.
    let mut scene = PlotScene::from_cell(cell, collision);
    let scene_b = PlotScene::from_cell(other, other_collision);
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
    let mut planes: Vec<(String, SectionPlane)> = section_planes(cell)
        .iter()
        .map(|(n, p)| {
            (
                n.replace("section", "compare").replace("slice", "compare"),
                *p,
            )
        })
        .collect();
    // Through the centroid of the changed voxels, where the difference is.
    let changed: Vec<nalgebra::Point3<f64>> = cmp
        .classes
        .iter()
        .enumerate()
        .filter(|(_, c)| matches!(c, Some(ReachClass::Lost | ReachClass::Gained)))
        .map(|(idx, _)| {
            let [i, j, k] = grid.coords(idx);
            grid.center(i, j, k)
        })
        .collect();
    if !changed.is_empty() {
        let n = changed.len() as f64;
        let m = changed
            .iter()
            .fold(nalgebra::Vector3::zeros(), |s, p| s + p.coords)
            / n;
        planes.push(("compare_change_top".into(), SectionPlane::Z(m.z)));
        planes.push(("compare_change_xz".into(), SectionPlane::Y(m.y)));
    }
    let mut figs = Vec::new();
    for (name, plane) in planes {
        if let Some(p) = section(
            grid,
            SectionData::Classes(&cmp.classes),
            plane,
            &name,
            "Reach lost / kept / gained",
            &scene,
        )? {
            figs.push(p);
        }
    }
    plots.extend(write_plot_files(&dir, figs)?);
    // Targets by name: A's at A's positions in map A, B's at B's in map B.
    let ta = PlotScene::cell_targets(cell);
    let tb = PlotScene::cell_targets(other);
    let mut names: Vec<String> = ta.iter().map(|t| t.0.clone()).collect();
    for (n, _) in &tb {
        if !names.contains(n) {
            names.push(n.clone());
        }
    }
    let index = |map: &ReachMap, list: &[(String, nalgebra::Point3<f64>)], n: &str| {
        list.iter()
            .find(|t| t.0 == n)
            .and_then(|t| map.at(&t.1))
            .map(|v| v.reach_index)
    };
    let targets = names
        .iter()
        .map(|n| (n.clone(), index(a, &ta, n), index(b, &tb, n)))
        .collect();
    Ok(CompareSummary {
        other: args.compare.clone().unwrap_or_default(),
        counts: cmp.counts,
        voxel_m3: grid.voxel_volume_m3(),
        targets,
        meshes,
        ply,
    })
}

fn compare_lines(c: &CompareSummary) -> String {
    let mut out = format!("compare with {} (same grid):\n", c.other.display());
    out += "  class    voxels   volume m³   file\n";
    for (class, mesh) in &c.meshes {
        let n = c.counts[class.index()];
        out += &format!(
            "  {:<7} {:>7}   {:>9}   {}\n",
            class.label(),
            n,
            fmt_f(n as f64 * c.voxel_m3, 3),
            match mesh {
                Some(m) => format!(
                    "{} ({} triangles, {}, χ = {})",
                    m.path.display(),
                    m.triangles,
                    if m.watertight {
                        "watertight"
                    } else {
                        "NOT watertight"
                    },
                    m.euler
                ),
                None => "empty (STL without triangles)".to_string(),
            }
        );
    }
    out += "  target         index A   index B   change\n";
    let mut changed = 0;
    for (name, a, b) in &c.targets {
        let f = |x: &Option<f32>| x.map_or("n/a".to_string(), |v| fmt_f(f64::from(v), 2));
        let delta = match (a, b) {
            (Some(a), Some(b)) if a != b => {
                changed += 1;
                format!("{:+.2}", b - a)
            }
            (Some(_), Some(_)) => "=".to_string(),
            _ => {
                changed += 1;
                "n/a".to_string()
            }
        };
        out += &format!("  {:<14} {:>7}   {:>7}   {}\n", name, f(a), f(b), delta);
    }
    out += &format!(
        "  {changed} of {} targets changed; wrote {}\n",
        c.targets.len(),
        c.ply.display()
    );
    out
}

fn run_sweep_mode(
    args: &WorkspaceArgs,
    cell: &Cell,
    collision: &CollisionModel,
    grid: VoxelGrid,
) -> anyhow::Result<Summary> {
    let hold = match &args.hold_deg {
        Some(v) => {
            if v.iter().any(|x| !x.is_finite()) {
                bail!("--hold-deg values must be finite");
            }
            std::array::from_fn(|i| v[i].to_radians())
        }
        None => cell.targets.home,
    };
    let spec = match (args.full_step_deg, args.sweep.is_empty()) {
        // clap refuses --sweep with --full-step-deg.
        (Some(step), _) => {
            if !(step.is_finite() && step > 0.0) {
                bail!("--full-step-deg must be positive, got {step}");
            }
            SweepSpec::full(step.to_radians(), hold)
        }
        (None, false) => {
            let joints: Vec<JointSweep> = args
                .sweep
                .iter()
                .map(|s| parse_sweep(s))
                .collect::<anyhow::Result<_>>()?;
            for (i, a) in joints.iter().enumerate() {
                if joints[..i].iter().any(|b| b.joint == a.joint) {
                    bail!("joint {} is swept twice", a.joint + 1);
                }
            }
            SweepSpec {
                joints,
                hold_rad: hold,
            }
        }
        (None, true) => bail!(
            "--mode sweep needs --sweep J:START:END:STEPS (repeatable) or --full-step-deg DEG"
        ),
    };
    refuse_if_too_much_work(
        args,
        spec.joints.iter().map(|j| j.steps as f64).product(),
        &format!(
            "a sweep of {}",
            spec.joints
                .iter()
                .map(|j| format!("{} steps of joint {}", j.steps, j.joint + 1))
                .collect::<Vec<_>>()
                .join(" × ")
        ),
    )?;
    refuse_if_too_big(args, &grid, 0, 0)?;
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
        collision,
        &cell.tool.flange_from_tcp,
        &spec,
        &grid,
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
    let (tried, kept) = (cov.tried, cov.kept);
    let occ = cov.occupied.clone();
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
    let meshes = if occ.iter().any(|&o| o) {
        vec![write_mesh(args.out_path(), &grid, &occ, args.smooth)?]
    } else {
        bail!("no collision-free configuration in the sweep: nothing to mesh (checked {tried})");
    };
    let plots = write_plots(args, cell, collision, &grid, &occ, None)?;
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
        grid,
        meshes,
        csv: args.csv.clone(),
        plots,
    })
}

/// The gap lines of a sweep summary (text), with the warning when the sweep does not
/// cover its grid.
fn gap_lines(c: &SweepCoverage, voxel_m: f64) -> String {
    let g = &c.gaps;
    let half = 0.5 * voxel_m;
    let mut out = format!(
        "TCP gaps between neighbouring configurations: max {} m, mean {} m ({} segments)\n",
        fmt_f(g.max_before_m, 3),
        fmt_f(g.mean_before_m, 3),
        g.segments
    );
    match c.max_gap_m {
        Some(_) => {
            out += &format!(
                "densified: {} samples added ({} collision-checked), gaps now max {} m, mean {} m (< half a voxel, {} m)\n",
                g.samples_added,
                c.added_checked,
                fmt_f(g.max_after_m, 4),
                fmt_f(g.mean_after_m, 4),
                fmt_f(half, 4)
            );
        }
        None if g.max_before_m >= half => {
            out += &format!(
                "warning: the sweep does not cover the {} m grid: the largest TCP gap, {} m (joint {} at {}° steps), is more than half a voxel; a step of {}° on joint {} would close it, or drop --no-densify\n",
                fmt_f(voxel_m, 3),
                fmt_f(g.max_before_m, 3),
                g.worst_joint + 1,
                fmt_f(g.worst_step_rad.to_degrees(), 2),
                fmt_f(g.step_to_close_rad(half).to_degrees(), 2),
                g.worst_joint + 1
            );
        }
        None => {}
    }
    out
}

fn print_summary(args: &WorkspaceArgs, s: &Summary, elapsed_s: f64) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    let voxel_m3 = s.grid.voxel_volume_m3();
    let volume_m3 = s.voxels_reachable as f64 * voxel_m3;
    let rate = s.tried as f64 / elapsed_s.max(1e-9);
    match args.format {
        TextOrJson::Json => {
            let mut v = serde_json::json!({
                "mode": match s.mode { Mode::Map => "map", Mode::Sweep => "sweep" },
                "grid": {"dims": s.grid.dims, "voxel_m": s.grid.voxel_m, "origin_m": [s.grid.origin_m.x, s.grid.origin_m.y, s.grid.origin_m.z]},
                "configurations_tried": s.tried,
                "configurations_kept": if s.mode == Mode::Sweep { Some(s.kept) } else { None },
                "gaps": s.coverage.as_ref().map(|c| serde_json::json!({
                    "segments": c.gaps.segments,
                    "max_before_m": c.gaps.max_before_m,
                    "mean_before_m": c.gaps.mean_before_m,
                    "max_after_m": c.gaps.max_after_m,
                    "mean_after_m": c.gaps.mean_after_m,
                    "densified": c.max_gap_m.is_some(),
                    "samples_added": c.gaps.samples_added,
                    "worst_joint": c.gaps.worst_joint + 1,
                    "step_to_close_deg": c.gaps.step_to_close_rad(0.5 * s.grid.voxel_m).to_degrees(),
                })),
                "orientations_per_voxel": if s.mode == Mode::Map { Some(s.orientations) } else { None },
                "orientations": if s.mode == Mode::Map { Some(&s.orientation_text) } else { None },
                "voxels_reachable": s.voxels_reachable,
                "voxels_tool_down": s.voxels_tool_down,
                "reachable_volume_m3": volume_m3,
                "meshes": s.meshes.iter().map(|m| serde_json::json!({
                    "path": m.path.display().to_string(), "triangles": m.triangles, "watertight": m.watertight,
                    "euler_characteristic": m.euler, "volume_m3": m.volume_m3, "voxels_added_by_repair": m.voxels_added,
                })).collect::<Vec<_>>(),
                "compare": s.compare.as_ref().map(|c| serde_json::json!({
                    "other": c.other.display().to_string(),
                    "voxels": {"lost": c.counts[0], "kept": c.counts[1], "gained": c.counts[2]},
                    "volume_m3": {"lost": c.counts[0] as f64 * c.voxel_m3, "kept": c.counts[1] as f64 * c.voxel_m3, "gained": c.counts[2] as f64 * c.voxel_m3},
                    "targets": c.targets.iter().map(|(n, a, b)| serde_json::json!({"target": n, "index_a": a, "index_b": b})).collect::<Vec<_>>(),
                    "ply": c.ply.display().to_string(),
                })),
                "ply": s.ply.as_ref().map(|(p, n)| serde_json::json!({"path": p.display().to_string(), "points": n})),
                "csv": s.csv.as_ref().map(|p| p.display().to_string()),
                "plots": s.plots.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
                // Everything that depends on the machine or the thread schedule lives
                // here: the collision checks at densified samples skip voxels another
                // worker already marked, so their count changes with the thread count
                // (the marked voxels do not).
                "timing": {
                    "wall_s": elapsed_s,
                    "configurations_per_s": rate,
                },
            });
            if let Some(c) = &s.coverage {
                v["timing"]["added_collision_checks"] = c.added_checked.into();
            }
            writeln!(stdout, "{}", serde_json::to_string_pretty(&v)?)?;
        }
        TextOrJson::Text => {
            let mut out = String::new();
            let d = s.grid.dims;
            match s.mode {
                Mode::Sweep => {
                    out += &format!(
                        "joint sweep: {} configurations checked, {} collision-free ({:.1} %)\n",
                        s.tried,
                        s.kept,
                        100.0 * s.kept as f64 / s.tried.max(1) as f64
                    );
                    if let Some(c) = &s.coverage {
                        out += &gap_lines(c, s.grid.voxel_m);
                    }
                }
                Mode::Map => {
                    out += &format!(
                        "reachability map: {} orientations per voxel ({}), {} IK solutions collision-checked\n",
                        s.orientations, s.orientation_text, s.tried
                    );
                }
            }
            out += &format!(
                "grid: {}×{}×{} voxels of {} m\n",
                d[0],
                d[1],
                d[2],
                fmt_f(s.grid.voxel_m, 3)
            );
            out += &format!(
                "reachable: {} voxels, {} m³\n",
                s.voxels_reachable,
                fmt_f(volume_m3, 3)
            );
            if let Some(n) = s.voxels_tool_down {
                out += &format!(
                    "tool-down reachable: {n} voxels, {} m³\n",
                    fmt_f(n as f64 * voxel_m3, 3)
                );
            }
            for m in &s.meshes {
                out += &format!(
                    "wrote {}: {} triangles, {}, χ = {}, {} m³{}\n",
                    m.path.display(),
                    m.triangles,
                    if m.watertight {
                        "watertight"
                    } else {
                        "NOT watertight"
                    },
                    m.euler,
                    fmt_f(m.volume_m3, 3),
                    if m.voxels_added > 0 {
                        format!(" ({} voxels added for a manifold surface)", m.voxels_added)
                    } else {
                        String::new()
                    }
                );
            }
            if let Some(c) = &s.compare {
                out += &compare_lines(c);
            }
            if let Some((p, n)) = &s.ply {
                out += &format!("wrote {}: {n} points\n", p.display());
            }
            if let Some(p) = &s.csv {
                out += &format!("wrote {}\n", p.display());
            }
            if !s.plots.is_empty() {
                out += &format!(
                    "wrote {} plots into {}\n",
                    s.plots.len(),
                    args.plots
                        .as_ref()
                        .map(|p| p.display().to_string())
                        .unwrap_or_default()
                );
            }
            out += &format!("time: {:.2} s, {:.0} configurations/s\n", elapsed_s, rate);
            write!(stdout, "{out}")?;
        }
    }
    Ok(())
}
