//! The validated run of `workspace` ([`Plan`]): the cell and its collision model, the
//! grid, the worker pool, the output paths checked, and per mode what to compute with
//! its work and memory within the limits. Every check happens here, in the order the
//! user meets them, before any work starts.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use super::args::parse_sweep;
use super::files::sibling;
use super::{Mode, WorkspaceArgs, parse_orientation};
use crate::cli::common::{check_outputs, check_writable_dir, load_cell};
use crate::collision::CollisionModel;
use crate::kinematics::Branch;
use crate::model::Cell;
use crate::report::PlyPoint;
use crate::workspace::{JointSweep, OrientationSet, SweepSpec, VoxelGrid, map_grid};

/// A `workspace` run with every input checked.
pub(super) struct Plan {
    /// The flags, `--out` filled in with its default.
    pub args: WorkspaceArgs,
    pub cell: Cell,
    pub collision: CollisionModel,
    /// The grid of the map or the sweep (for `--compare`, covering both cells).
    pub grid: VoxelGrid,
    pub pool: rayon::ThreadPool,
    pub mode: ModePlan,
}

/// What to compute.
pub(super) enum ModePlan {
    Map(MapPlan),
    Sweep(SweepPlan),
}

/// A reachability map, and with `--compare` the other cell's.
pub(super) struct MapPlan {
    pub orientations: OrientationSet,
    pub other: Option<OtherCell>,
}

/// The cell of `--compare`, with its orientation set (the same flags, its own tool-down
/// direction).
pub(super) struct OtherCell {
    pub cell: Cell,
    pub collision: CollisionModel,
    pub orientations: OrientationSet,
}

/// A joint sweep.
pub(super) struct SweepPlan {
    pub spec: SweepSpec,
}

impl Plan {
    /// Checks the flags and the cell, in this order: the resolution, the cell, the
    /// output paths, the flags of the other mode, the threads, then the mode's own
    /// flags with its work and memory.
    pub fn new(args: &WorkspaceArgs) -> anyhow::Result<Self> {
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
        let args = WorkspaceArgs {
            out: Some(out),
            ..args.clone()
        };
        let branches =
            crate::kinematics::ArmIk::new(&cell.robot).map_or(Branch::ALL, |ik| ik.branches());
        check_output_paths(&args, branches)?;
        check_mode_flags(&args)?;
        let grid = map_grid(
            &collision,
            &cell.tool.flange_from_tcp,
            cell.floor_z_m,
            args.resolution,
        );
        let pool = thread_pool(args.threads)?;
        let (grid, mode) = match args.mode {
            Mode::Map => {
                let (grid, plan) = MapPlan::new(&args, &cell, grid)?;
                (grid, ModePlan::Map(plan))
            }
            Mode::Sweep => {
                let plan = SweepPlan::new(&args, &cell, &grid)?;
                (grid, ModePlan::Sweep(plan))
            }
        };
        Ok(Self {
            args,
            cell,
            collision,
            grid,
            pool,
            mode,
        })
    }
}

/// Every output is checked before the work starts.
fn check_output_paths(args: &WorkspaceArgs, branches: [Branch; 8]) -> anyhow::Result<()> {
    let mut outputs: Vec<(String, PathBuf)> = vec![("--out".into(), args.out_path().to_path_buf())];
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
    Ok(())
}

/// Refuses the flags of the other mode.
fn check_mode_flags(args: &WorkspaceArgs) -> anyhow::Result<()> {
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
    Ok(())
}

fn thread_pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            bail!("--threads must be at least 1");
        }
        pool = pool.num_threads(n);
    }
    pool.build().context("cannot start the worker threads")
}

impl MapPlan {
    /// The orientations, the other cell of `--compare` and the grid covering both, with
    /// the work and memory checked against `--max-work` and `--max-memory-mb`.
    fn new(
        args: &WorkspaceArgs,
        cell: &Cell,
        grid: VoxelGrid,
    ) -> anyhow::Result<(VoxelGrid, Self)> {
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
        refuse_if_map_too_big(args, &grid, other.is_some())?;
        let orientations = OrientationSet {
            directions: args.directions,
            rolls: args.rolls,
            cone: parse_orientation(&args.orientation, &cell.targets.world_from_tcp_down)?,
        };
        let other = match other {
            Some((cell, collision)) => Some(OtherCell {
                orientations: OrientationSet {
                    cone: parse_orientation(&args.orientation, &cell.targets.world_from_tcp_down)?,
                    ..orientations
                },
                cell,
                collision,
            }),
            None => None,
        };
        Ok((
            grid,
            Self {
                orientations,
                other,
            },
        ))
    }
}

/// The work and memory of one map, or two when comparing.
fn refuse_if_map_too_big(
    args: &WorkspaceArgs,
    grid: &VoxelGrid,
    comparing: bool,
) -> anyhow::Result<()> {
    // One map (or two and their classes when comparing), the PLY's points.
    let per_voxel = std::mem::size_of::<crate::workspace::VoxelReach>() as u64;
    let per_voxel = if comparing {
        2 * per_voxel + 2
    } else {
        per_voxel
    } + if args.ply.is_some() || comparing {
        2 * std::mem::size_of::<PlyPoint>() as u64
    } else {
        0
    };
    let n_orientations = args.directions as f64 * args.rolls as f64;
    // Two maps when comparing.
    let maps = if comparing { 2.0 } else { 1.0 };
    refuse_if_too_much_work(
        args,
        maps * grid.len() as f64 * n_orientations,
        &format!(
            "{} of {} voxels × {} directions × {} rolls",
            if comparing { "two maps" } else { "a map" },
            grid.len(),
            args.directions,
            args.rolls
        ),
    )?;
    refuse_if_too_big(
        args,
        grid,
        per_voxel,
        // The orientation list (one rotation each, twice for the tool-down set).
        (n_orientations * 2.0 * std::mem::size_of::<crate::math::UnitQuaternion<f64>>() as f64)
            as u64,
    )
}

impl SweepPlan {
    /// The sweep of `--full-step-deg` or `--sweep`, holding the other joints at
    /// `--hold-deg` (default: the cell's home), within `--max-work` and
    /// `--max-memory-mb`.
    fn new(args: &WorkspaceArgs, cell: &Cell, grid: &VoxelGrid) -> anyhow::Result<Self> {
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
        refuse_if_too_big(args, grid, 0, 0)?;
        Ok(Self { spec })
    }
}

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

/// The collision model the workspace uses: the whole cell, or the robot on its floor.
fn collision_for(cell: &Cell, robot_only: bool) -> anyhow::Result<CollisionModel> {
    Ok(if robot_only {
        CollisionModel::robot_only(cell)?
    } else {
        CollisionModel::new(cell)?
    })
}

fn refuse_if_too_big(
    args: &WorkspaceArgs,
    grid: &VoxelGrid,
    per_voxel_bytes: u64,
    extra_bytes: u64,
) -> anyhow::Result<()> {
    let mb = grid.estimate_memory_mb(per_voxel_bytes, extra_bytes);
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
