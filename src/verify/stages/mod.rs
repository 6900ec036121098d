//! The checks of `verify` as a pipeline: each stage is one function of the shared
//! [`Context`] that returns its findings, and [`run`] runs a list of them in order with
//! one stop rule.
//!
//! | stage | file | what it checks |
//! |---|---|---|
//! | layout | `layout.rs` | fixtures do not overlap each other or the robot base |
//! | seeds | `seeds.rs` | each IK seed leads the numeric IK onto the branch nearest it |
//! | targets | `targets.rs` | reach and margins of every target (plans the cycle first) |
//! | branch | `branch.rs` | one IK branch serves the pick and every drop |
//! | moves | `moves.rs` | every move of the certified cycle is collision-free |
//! | blends | `blends.rs` | every blend through the pick approach, on its timed trajectory |
//! | cycle | `cycle.rs` | cycle time per colour (the controller's time included) and the throughput bound |
//! | part | `part.rs` | grasp, hold, payload, joint torques, release into each bin |
//! | camera | `camera.rs` | the camera sees the pick point |
//! | simulation | `simulation.rs` | one seeded simulation judged against the thresholds |
//!
//! [`STATIC`] is the geometric part (what the fix search and the tolerance analysis
//! run); [`ALL`] adds the camera and the simulation (what `verify` runs).
//!
//! ## Adding a stage
//! Write `stages/<name>.rs` with `pub(super) const STAGE: Stage = Stage { name, run }`,
//! where `run(&mut Context) -> Vec<Finding>` reads what earlier stages left in the
//! context (`cx.ev`, [`Context::plan`]) and writes its own results there. Then add
//! `mod <name>;` and `<name>::STAGE` to [`ALL`] below (and to [`STATIC`] if the fix
//! search must see it). A stage with a check kind of its own also adds the kind to
//! [`super::CheckKind`] and its place in the chain of causes to [`super::ranking`].

mod blends;
mod branch;
mod camera;
mod cycle;
mod layout;
mod moves;
mod part;
mod seeds;
mod simulation;
mod targets;

use std::collections::BTreeSet;
use std::sync::Arc;

use crate::collision::Scratch;
use crate::kinematics::Branch;
use crate::model::Cell;
use crate::motion::{CellIk, CycleConfigs, CyclePlan, seed_branch};
pub use crate::payload::BinCells;

use super::{CaseName, CycleTime, Finding, MoveCheck, Outcome, VerifyError};

pub use branch::{BranchDiagnosis, OffBranch, RECONFIG_MAX_RAD, diagnose_branches};
pub use camera::camera_view;
pub use layout::OBSTACLE_OVERLAP_TOL_M;
pub use seeds::{SeedMemo, SeedResult, check_seeds, check_seeds_with};
pub use simulation::{SimSetting, SimSummary, judge as judge_simulation};
pub use targets::TargetRow;

/// Everything the checks computed.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// Per target.
    pub targets: Vec<TargetRow>,
    /// Per move.
    pub moves: Vec<MoveCheck>,
    /// Per colour.
    pub cycles: Vec<CycleTime>,
    /// The arm's bound, `60 / mean cycle` (cubes/min), when every colour's cycle could
    /// be planned.
    pub arm_bound_per_min: Option<f64>,
    /// What the producer supplies, `60 / producer.interval` (cubes/min).
    pub producer_rate_per_min: f64,
    /// The lower of the arm's bound and the producer's rate (cubes/min), when the arm's
    /// cycle could be planned.
    pub throughput_bound_per_min: Option<f64>,
    /// The seeds.
    pub seeds: Vec<SeedResult>,
    /// The cycle's branch.
    pub branch: Option<Branch>,
    /// Why that branch.
    pub branch_reason: String,
    /// Lever arms of the path-check bound (m).
    pub lever_arms_m: [f64; 6],
    /// The part's numbers (payload, torques, hold, release), when the part stage ran.
    pub part: Option<super::PartReport>,
    /// The simulation's numbers, when it ran.
    pub simulation: Option<SimSummary>,
    /// The release cells the part stage stacked each bin's parts over, when they were
    /// the controller's ([`ReleaseCells::Controller`] or [`ReleaseCells::Given`]).
    pub release_cells: Option<Arc<BinCells>>,
    /// Every finding, in stage order.
    pub findings: Vec<Finding>,
}

/// Which cells of each bin the part stage's release check stacks the bin's parts over.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum ReleaseCells {
    /// The cells the controller's corrected moves reach ([`crate::sim::release_cells`]),
    /// computed for the cell: what `verify` certifies, and what its simulation stage
    /// hands to the simulation.
    #[default]
    Controller,
    /// These cells: another layout's controller cells, reused for a layout displaced by
    /// installation errors (a tolerance sample reuses its nominal cell's).
    Given(Arc<BinCells>),
    /// Each bin's whole release pattern, which holds at least as many parts: the
    /// screening of fix and optimize candidates, re-checked with
    /// [`ReleaseCells::Controller`] before a result is reported.
    Pattern,
}

impl From<Option<Arc<BinCells>>> for ReleaseCells {
    /// Given cells, else each bin's whole pattern.
    fn from(cells: Option<Arc<BinCells>>) -> Self {
        cells.map_or(Self::Pattern, Self::Given)
    }
}

/// What the stages share: the cell, its solver, one scratch space, the simulation
/// setting, the certified cycle once planned, and what the stages computed so far.
pub struct Context<'a> {
    /// The cell.
    pub cell: &'a Cell,
    /// Its IK and collision model.
    pub solver: CellIk<'a>,
    /// Scratch space of the collision queries.
    pub scratch: Scratch,
    /// Whether and how long the simulation stage simulates.
    pub simulation: SimSetting,
    /// The results so far.
    pub ev: Evaluation,
    /// The branch the seeds agree on, once the seeds stage found it (the same rule as
    /// [`seed_branch`], which is run when the stage did not).
    seed_branch: Option<Option<crate::kinematics::Branch>>,
    configs: Option<CycleConfigs>,
    cycle: Option<CyclePlan>,
    /// Set by [`run`] with `allowed`: the failures a stage may report without stopping
    /// the run; the cycle's planning stops at the first move that fails otherwise.
    allowed: Option<BTreeSet<CaseName>>,
    /// The seeds' results by flange target, reused by the seeds stage
    /// ([`Context::reuse_seeds`]).
    seed_memo: Vec<seeds::SeedMemo>,
    /// Moves the cycle's planning takes first ([`CyclePlan::with_configs`]).
    first_moves: Vec<crate::motion::MoveId>,
    /// Which cells the release check stacks each bin's parts over.
    pub release: ReleaseCells,
}

impl<'a> Context<'a> {
    /// A fresh context for `cell`.
    pub fn new(cell: &'a Cell, simulation: SimSetting) -> Result<Self, VerifyError> {
        Ok(Self::with_solver(CellIk::new(cell)?, simulation))
    }

    /// A fresh context with a solver built already (a fix candidate's,
    /// [`CellIk::relocated`]).
    pub fn with_solver(solver: CellIk<'a>, simulation: SimSetting) -> Self {
        let cell = solver.cell();
        let lever_arms_m = crate::motion::lever_arms_m(solver.col());
        Self {
            cell,
            solver,
            scratch: Scratch::default(),
            simulation,
            ev: Evaluation {
                targets: Vec::new(),
                moves: Vec::new(),
                cycles: Vec::new(),
                arm_bound_per_min: None,
                producer_rate_per_min: 60.0 / cell.producer.interval_s,
                throughput_bound_per_min: None,
                seeds: Vec::new(),
                branch: None,
                branch_reason: String::new(),
                lever_arms_m,
                part: None,
                simulation: None,
                release_cells: None,
                findings: Vec::new(),
            },
            seed_branch: None,
            configs: None,
            cycle: None,
            allowed: None,
            first_moves: Vec::new(),
            release: ReleaseCells::Controller,
            seed_memo: Vec::new(),
        }
    }

    /// Reuse `memo` ([`check_seeds_with`] of the cell as given) for every seed whose
    /// flange target is unchanged.
    pub fn reuse_seeds(&mut self, memo: Vec<seeds::SeedMemo>) {
        self.seed_memo = memo;
    }

    /// Plan these moves of the cycle first (a fix candidate's target moves: where it
    /// still fails shows soonest). The plan is the same in any order.
    pub fn plan_first(&mut self, moves: Vec<crate::motion::MoveId>) {
        self.first_moves = moves;
    }

    /// The cycle's configurations (chosen on first use, the seeds' branch preferred),
    /// with the solver and the scratch space, borrowed apart: what the target checks
    /// need, before any move is planned.
    pub fn configs(&mut self) -> (&CycleConfigs, &CellIk<'a>, &mut Scratch) {
        if let Some(c) = &self.cycle {
            return (&c.configs, &self.solver, &mut self.scratch);
        }
        let (solver, scratch, seeds) = (&self.solver, &mut self.scratch, self.seed_branch);
        let configs = self.configs.get_or_insert_with(|| {
            let forced = seeds.unwrap_or_else(|| seed_branch(solver));
            CyclePlan::configs(solver, forced, scratch)
        });
        (configs, &self.solver, &mut self.scratch)
    }

    /// The certified cycle (planned on first use from [`Context::configs`]), with the
    /// solver and the scratch space, borrowed apart. Under [`run`] with `allowed`, the
    /// planning stops after the first move that fails outside `allowed`
    /// ([`CyclePlan::complete`]): the run stops at the moves stage then.
    pub fn plan(&mut self) -> (&CyclePlan, &CellIk<'a>, &mut Scratch) {
        let (solver, scratch, cell) = (&self.solver, &mut self.scratch, self.cell);
        let (configs, allowed, seeds) =
            (&mut self.configs, self.allowed.as_ref(), self.seed_branch);
        let first = &self.first_moves;
        let cycle = self.cycle.get_or_insert_with(|| {
            let configs = configs.take().unwrap_or_else(|| {
                let forced = seeds.unwrap_or_else(|| seed_branch(solver));
                CyclePlan::configs(solver, forced, scratch)
            });
            let mut keep_going = |m: &crate::motion::CycleMove| {
                allowed.is_none_or(|a| {
                    let f = moves::judge(m, cell, solver.col());
                    f.outcome != Outcome::Fail || a.contains(&f.case_name())
                })
            };
            CyclePlan::with_configs(solver, configs, scratch, first, &mut keep_going)
        });
        (cycle, &self.solver, scratch)
    }
}

/// One stage of the pipeline.
#[derive(Clone, Copy)]
pub struct Stage {
    /// Its name (the file under `stages/`).
    pub name: &'static str,
    /// The check: reads and extends the context, returns its findings.
    pub run: fn(&mut Context) -> Vec<Finding>,
}

/// The geometric stages, in order.
pub const STATIC: [Stage; 8] = [
    layout::STAGE,
    seeds::STAGE,
    targets::STAGE,
    branch::STAGE,
    moves::STAGE,
    blends::STAGE,
    cycle::STAGE,
    part::STAGE,
];

/// The geometric stages and the camera: what a candidate fix is re-verified with.
pub const WITH_CAMERA: [Stage; 9] = [
    layout::STAGE,
    seeds::STAGE,
    targets::STAGE,
    branch::STAGE,
    moves::STAGE,
    blends::STAGE,
    cycle::STAGE,
    part::STAGE,
    camera::STAGE,
];

/// Every stage, in order: what `verify` runs.
pub const ALL: [Stage; 10] = [
    layout::STAGE,
    seeds::STAGE,
    targets::STAGE,
    branch::STAGE,
    moves::STAGE,
    blends::STAGE,
    cycle::STAGE,
    part::STAGE,
    camera::STAGE,
    simulation::STAGE,
];

/// Runs `stages` in order, adding their findings to `cx.ev.findings`. The one stop rule:
/// with `allowed`, stop after the first stage that fails a finding whose case name is
/// not in `allowed` (a fix candidate is rejected at its first new failure); `None` runs
/// every stage.
pub fn run(cx: &mut Context, stages: &[Stage], allowed: Option<&BTreeSet<CaseName>>) {
    cx.allowed = allowed.cloned();
    for stage in stages {
        let found = (stage.run)(cx);
        let stop = allowed.is_some_and(|a| {
            found
                .iter()
                .any(|f| f.outcome == Outcome::Fail && !a.contains(&f.case_name()))
        }) || cx.cycle.as_ref().is_some_and(|c| !c.complete);
        cx.ev.findings.extend(found);
        if stop {
            return;
        }
    }
}

/// Runs the static checks (layout, seeds, targets, branch, moves, blends, cycle time,
/// part).
/// With `stop_early`, returns after the first stage with a failure.
pub fn evaluate(cell: &Cell, stop_early: bool) -> Result<Evaluation, VerifyError> {
    let none = BTreeSet::new();
    evaluate_until(cell, stop_early.then_some(&none))
}

/// Every static check of [`evaluate`], with the release check over `release`.
pub fn evaluate_with(cell: &Cell, release: ReleaseCells) -> Result<Evaluation, VerifyError> {
    let mut cx = Context::new(cell, SimSetting::SKIP)?;
    cx.release = release;
    run(&mut cx, &STATIC, None);
    Ok(cx.ev)
}

/// [`evaluate`] for the fix search: with `allowed`, returns after the first stage with a
/// failing finding whose case name (`check:subject`) is not in `allowed`; `None` runs
/// every check.
pub fn evaluate_until(
    cell: &Cell,
    allowed: Option<&BTreeSet<CaseName>>,
) -> Result<Evaluation, VerifyError> {
    let mut cx = Context::new(cell, SimSetting::SKIP)?;
    run(&mut cx, &STATIC, allowed);
    Ok(cx.ev)
}
