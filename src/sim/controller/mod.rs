//! The controller: the seed's main loop, made robust, driving the [`World`]. Wait for
//! the stop sensor → perceive → IK → approach, descend, grasp, lift, verify → drop pose
//! of the detected colour's bin → release → back over the pick point. Failed
//! detections, grasps and IK are retried `sim.retries` times and then reported.
//!
//! One file per concern, each an `impl Simulation` over the field groups below:
//! - [`step`]: the step loop (produce, sense, control, command, physics, track,
//!   observe, watch), the sensors and the servo reference;
//! - [`queue`]: the action queue the cycle is executed as;
//! - [`cycle`]: opening, planning and giving up a cycle;
//! - [`grasp`]: grasp, the check after the lift, release;
//! - [`watchdog`]: the stall detector;
//! - [`drop_cells`]: where in a bin each release goes;
//! - [`views`]: the camera's lines of sight, the out-of-view wait, the watcher's frame;
//! - [`finish`]: the report.

mod cycle;
mod drop_cells;
mod finish;
mod grasp;
mod queue;
mod step;
mod views;
mod watchdog;

use crate::math::{Iso3, Joints, Point3, Translation3, UnitQuaternion, Vector3};
use crate::model::{Cell, GripperKind};
use crate::motion::{CellIk, Config, CyclePlan, TargetId};

use super::accounting::Ledger;
use super::observer::ContactObserver;
use super::options::{MotionTrace, PickFrames, SimError, SimOptions};
use super::producer::PartSequence;
use super::report::{CycleLog, Failures, GraspRecord, UncertifiedMotion};
use super::world::World;

pub use crate::payload::{drop_offset_m, drop_pattern_len};
pub use drop_cells::BinFilled;

use cycle::Cycle;
use drop_cells::DropCells;
use grasp::GraspState;
use queue::ActionQueue;
use step::{Sensors, Servo};
use views::CameraState;
use watchdog::Watchdog;

/// The configurations one cycle runs through: the certified pick approach (the wait
/// pose), pick and per-bin drop (the cell's bin order).
#[derive(Clone, Debug)]
struct Targets {
    pa: Config,
    pick: Config,
    drops: Vec<Config>,
}

/// The producer's state: the part sequence and when the next drop is due.
struct ProducerState {
    seq: PartSequence,
    next_drop_t_s: f64,
}

/// What the run measured so far: the cube books, the bin sensors, the failures, the
/// cycles and grasps, the frames kept.
struct Books {
    /// The cube books.
    ledger: Ledger,
    /// Per cube, the bin whose sensor saw it arrive.
    bin_of: Vec<Option<usize>>,
    /// Per cube, whether the reject gate took it.
    rejected: Vec<bool>,
    /// Bin sensor counts (arrivals), by bin.
    bin_sensor: Vec<usize>,
    failures: Failures,
    /// The delivered cycles' times (s).
    cycle_times: Vec<f64>,
    grasps: Vec<GraspRecord>,
    cycles: Vec<CycleLog>,
    frames: Vec<PickFrames>,
    /// The arm–cube touches of the last step: `(part, cube, depth m)`.
    touches: Vec<(&'static str, usize, f64)>,
    /// The held cube's touches of cell bodies in the last step: `(body, depth m)`.
    held_touches: Vec<(usize, f64)>,
    /// The last seal break already booked.
    seal_broke_seen: Option<(f64, f64)>,
}

impl Books {
    /// Empty books for the cell's bins.
    fn new(cell: &Cell) -> Self {
        Self {
            ledger: Ledger::new(cell.bins.iter().map(|b| b.id.clone()).collect()),
            bin_of: Vec::new(),
            rejected: Vec::new(),
            bin_sensor: vec![0; cell.bins.len()],
            failures: Failures::default(),
            cycle_times: Vec::new(),
            grasps: Vec::new(),
            cycles: Vec::new(),
            frames: Vec::new(),
            touches: Vec::new(),
            held_touches: Vec::new(),
            seal_broke_seen: None,
        }
    }
}

/// One run of the controller over the world.
pub(super) struct Simulation<'c> {
    cell: &'c Cell,
    ik: CellIk<'c>,
    cycle_plan: CyclePlan,
    /// The configurations the cycle runs through (certified, or recorded as not).
    /// The wait pose is the certified pick approach (`targets.pa`): the steady-state
    /// cycle starts and ends there, as `verify` times it.
    targets: Targets,
    trace: MotionTrace,
    opts: SimOptions,
    world: World,
    sensors: Sensors,
    producer: ProducerState,
    /// The reference sent to the joint servos, and how well they follow it.
    servo: Servo,
    queue: ActionQueue,
    /// The cycle of the cube at the stop point, while one is open.
    cycle: Option<Cycle>,
    grasp: GraspState,
    /// What the run measured so far.
    books: Books,
    drops: DropCells,
    camera: CameraState,
    watchdog: Watchdog,
    /// The contact observer (collision model on the simulated joints).
    observer: ContactObserver,
}

impl<'c> Simulation<'c> {
    /// The controller for `cell` at the start of a run: each target of the certified
    /// cycle resolved, the world built with the arm at the wait pose.
    pub(in crate::sim) fn new(
        cell: &'c Cell,
        opts: &SimOptions,
        ik: CellIk<'c>,
        cycle_plan: CyclePlan,
        release_cells: Option<std::sync::Arc<crate::payload::BinCells>>,
    ) -> Result<Self, SimError> {
        let mut uncertified = Vec::new();
        let targets = resolve_targets(cell, &ik, &cycle_plan, &mut uncertified)?;
        let q_wait = targets.pa.q;
        let collision = crate::collision::CollisionModel::new(cell)?;
        let cells = release_cells.unwrap_or_else(|| {
            std::sync::Arc::new(drop_cells::reachable_drop_cells(
                cell,
                &collision,
                &ik,
                &cycle_plan,
                &targets.drops,
            ))
        });
        let drops = DropCells::new(cell, cells);
        let drop_cells = cell
            .bins
            .iter()
            .map(|b| {
                let of = drop_pattern_len(b.inner_size_m, cell.producer.cube_size_m);
                let used = drops.cells.get(&b.id).map_or(0, Vec::len);
                (b.id.clone(), [used, of])
            })
            .collect();
        let trace = MotionTrace {
            branch: cycle_plan.configs.branch,
            pick_approach: targets.pa.q,
            pick: targets.pick.q,
            pre_grasp: Vec::new(),
            certified_moves: 0,
            corrected_moves: 0,
            blended_moves: 0,
            uncertified,
            drop_cells,
        };
        let world = World::build(
            cell,
            &collision,
            opts.gripper,
            &q_wait,
            !opts.without_arm_colliders,
        );
        let camera = CameraState::new(cell, &ik, &cycle_plan.lever_m, &targets.pa);
        Ok(Self {
            cell,
            ik,
            cycle_plan,
            targets,
            trace,
            opts: opts.clone(),
            world,
            sensors: Sensors::new(cell),
            producer: ProducerState {
                seq: PartSequence::new(&cell.producer, opts.seed),
                next_drop_t_s: 0.0,
            },
            servo: Servo::new(cell, &q_wait),
            queue: ActionQueue::default(),
            cycle: None,
            grasp: GraspState::default(),
            books: Books::new(cell),
            drops,
            camera,
            watchdog: Watchdog::default(),
            observer: ContactObserver::new(collision),
        })
    }
}

/// Per bin id, the release offsets the controller uses in turn (bin frame, m):
/// [`drop_cells::reachable_drop_cells`] for the cell's own gripper and `plan`, as a run
/// of the simulation chooses them. `verify` stacks its parts over them
/// ([`crate::payload::Pile`]) for each bin's capacity.
pub fn release_cells(
    cell: &Cell,
    ik: &CellIk<'_>,
    plan: &CyclePlan,
) -> Result<crate::payload::BinCells, SimError> {
    let targets = resolve_targets(cell, ik, plan, &mut Vec::new())?;
    let collision = crate::collision::CollisionModel::new(cell)?;
    Ok(drop_cells::reachable_drop_cells(
        cell,
        &collision,
        ik,
        plan,
        &targets.drops,
    ))
}

/// Each target's certified configuration; where the cycle plan has none (no
/// collision-free solution: a post in a bin), the IK solution nearest the configuration
/// it follows, uncertified and recorded in `uncertified`: the run goes on and its
/// contacts fail it.
fn resolve_targets(
    cell: &Cell,
    ik: &CellIk<'_>,
    cycle_plan: &CyclePlan,
    uncertified: &mut Vec<UncertifiedMotion>,
) -> Result<Targets, SimError> {
    let cfg = &cycle_plan.configs;
    let nominal = crate::motion::CycleTargets::of_cell(cell);
    let mut resolve = |id: &str, certified: Option<Config>, pose: &Iso3, near: &Config| {
        if let Some(c) = certified {
            return Ok(c);
        }
        let sols = ik.solve(pose, near.q[5]);
        let cands = ik.nearest_per_branch(&sols, &near.q);
        let c = cands
            .iter()
            .find(|c| near.branch.is_some() && c.branch == near.branch)
            .or(cands.first())
            .copied()
            .ok_or_else(|| SimError::Unreachable { target: id.into() })?;
        uncertified.push(UncertifiedMotion {
            what: id.to_string(),
            why: "no collision-free configuration; the IK solution nearest the \
                  previous target was executed"
                .into(),
        });
        Ok::<Config, SimError>(c)
    };
    let pa = resolve("wait", cfg.pick_approach, &nominal.pick_approach, &cfg.home)?;
    let pick = resolve("pick", cfg.pick, &nominal.pick, &pa)?;
    let mut drops = Vec::new();
    for ((b, (_, d)), (_, pose)) in cell.bins.iter().zip(&cfg.bins).zip(&nominal.bins) {
        let id = TargetId::BinDrop(b.id.clone()).to_string();
        drops.push(resolve(&id, *d, pose, &pa)?);
    }
    Ok(Targets { pa, pick, drops })
}

impl Simulation<'_> {
    /// `world_from_tcp` at a point, tool down, turned by `yaw_rad` about the world z.
    fn pose_at(cell: &Cell, p: &Point3<f64>, yaw_rad: f64) -> Iso3 {
        Iso3::from_parts(
            Translation3::from(p.coords),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad)
                * cell.targets.world_from_tcp_down,
        )
    }

    /// Simulated time (s).
    fn t(&self) -> f64 {
        self.world.time_s()
    }

    /// A pose's configuration on the certified branch of `certified`, nearest to it.
    fn on_branch(&self, pose: &Iso3, certified: &Config) -> Option<Joints> {
        match certified.branch {
            Some(b) => self.ik.nearest_on_branch(pose, b, &certified.q),
            None => Some(certified.q),
        }
    }

    /// The injected RG2 yaw error: the option's plus the cell's `[faults]` (rad).
    fn yaw_error_rad(&self) -> f64 {
        self.opts.yaw_error_rad + self.cell.faults.rg2_yaw_error_rad
    }

    /// The cube the gripper physically carries (the simulator's truth, for the
    /// sensors' simulation and the observer).
    fn carried(&self) -> Option<usize> {
        match self.opts.gripper {
            GripperKind::Vacuum => self.world.vacuum_held(),
            GripperKind::Rg2 => self.rg2_between_fingers(),
        }
    }

    /// What the gripper's sensing says it holds.
    fn carrying(&self) -> bool {
        self.grasp.holding
    }
}
