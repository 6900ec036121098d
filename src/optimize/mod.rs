//! `celldesign optimize`: search fixture placements for the shortest mean cycle with
//! every static check passing.
//!
//! **Variables** ([`Placement`]): per bin x, y, yaw; the robot base x, y, yaw (the
//! conveyor and so the pick point stay where the line puts them); the camera with its
//! mount x, y (it keeps looking at its `look_at` point). Each candidate is written into
//! the cell file's text ([`placement::apply`], `toml_edit`), parsed and validated like
//! any cell file and run through every static check ([`crate::verify::evaluate`], what
//! `verify --no-sim` runs): the file `optimize` writes is exactly what was scored.
//!
//! **Objective** ([`score`]): the mean cycle time over the producer's colours (each
//! colour's cycle pick approach → pick → retreat → drop → pick approach, as `verify`
//! times it), plus, for a candidate that fails a check, `INFEASIBLE_S` and a penalty
//! measured by how far each failing margin is from its threshold (reach slack,
//! clearance, joint slack, manipulability, distance to singularity, path clearance,
//! fixture overlap depth, distance outside the region, throughput shortfall), so the
//! search is pulled back toward feasibility instead of meeting a flat wall. The IK seed
//! check is left out of the score: the seeds of the written file are regenerated from
//! the planned configurations of the optimised layout.
//!
//! **Tolerance** ([`Problem::with_tolerance`], `--tolerance POS_M,ANGLE_DEG`): a
//! candidate must also meet `thresholds.pass_probability_min` under installation errors
//! of that σ. Only a candidate that passes the static checks is sampled, on the first
//! few samples of the tolerance run (`--search-samples`, the same samples for every
//! candidate); its shortfall is a penalty measured by the probability missing and by
//! how far its failing samples miss their margins ([`add_tolerance`]). The input and the
//! final layout are then run on the full sample count (`--samples`), as `verify
//! --tolerance` runs them; the final one must meet the requirement to be written.
//!
//! **Search** ([`optimize`]): Nelder–Mead (argmin) from several deterministic starts
//! (the given layout; bins on rings around the pick point; the robot moved toward the
//! pick), run in parallel, then a final polish from the best. Deterministic: the starts
//! are fixed and every restart is sequential, so the result does not depend on the
//! thread count.

mod placement;
mod plot;
mod score;

pub use placement::{EditError, Placement, Vary, apply, apply_seeds};
pub use plot::{BEFORE_AFTER_PX, layout_plot, top_view};
pub use score::{
    INFEASIBLE_S, Score, TOLERANCE_W, ToleranceScore, WorstMargins, add_tolerance, sample_verdict,
    score,
};

use std::path::{Path, PathBuf};

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use rayon::prelude::*;
use toml_edit::DocumentMut;

use crate::model::Cell;
use crate::spec::{CellError, parse_cell};
use crate::tolerance::{PartInfo, ToleranceError, ToleranceOptions, part_infos};
use crate::verify::ReleaseCells;

/// A floor rectangle `[x0, y0, x1, y1]` (m) the moved fixtures must stay inside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    /// Lower corner (m).
    pub min_m: [f64; 2],
    /// Upper corner (m).
    pub max_m: [f64; 2],
}

impl Region {
    /// The bounding box of the layout (bins, conveyor, obstacles, robot base, camera
    /// mount; floor-plane AABBs of the collision bodies) grown by `grow_m`.
    pub fn around(cell: &Cell, grow_m: f64) -> Result<Self, crate::collision::CollisionError> {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut add = |x: f64, y: f64| {
            lo = [lo[0].min(x), lo[1].min(y)];
            hi = [hi[0].max(x), hi[1].max(y)];
        };
        for b in crate::collision::cell_bodies(cell)? {
            if b.kind == crate::collision::BodyKind::Floor {
                continue;
            }
            let (a, z) = b.aabb_world();
            add(a.x, a.y);
            add(z.x, z.y);
        }
        let base = cell.robot.world_from_base.translation.vector;
        add(base.x, base.y);
        Ok(Self {
            min_m: [lo[0] - grow_m, lo[1] - grow_m],
            max_m: [hi[0] + grow_m, hi[1] + grow_m],
        })
    }

    /// How far `(x, y)` is outside (0 inside) (m).
    pub fn outside_m(&self, x: f64, y: f64) -> f64 {
        let dx = (self.min_m[0] - x).max(x - self.max_m[0]).max(0.0);
        let dy = (self.min_m[1] - y).max(y - self.max_m[1]).max(0.0);
        dx.hypot(dy)
    }
}

/// Why `optimize` cannot run.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    /// The cell file is invalid, or a candidate made it invalid.
    #[error(transparent)]
    Cell(#[from] CellError),
    /// The cell file is not TOML `toml_edit` can edit.
    #[error("cannot edit the cell file: {0}")]
    Toml(String),
    /// A placement names something the file does not have.
    #[error(transparent)]
    Edit(#[from] EditError),
    /// The region cannot hold the fixtures.
    #[error("{0}")]
    Region(String),
    /// The collision geometry cannot be built.
    #[error(transparent)]
    Collision(#[from] crate::collision::CollisionError),
    /// The tolerance requirement's options are invalid.
    #[error(transparent)]
    Tolerance(#[from] ToleranceError),
}

/// The optional tolerance requirement of a search (`optimize --tolerance`): a candidate
/// must also meet `thresholds.pass_probability_min` under these installation errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToleranceGoal {
    /// σ, seed, and the sample count of the runs on the input and the final layout.
    pub opts: ToleranceOptions,
    /// Samples per candidate during the search: the run's first `search_samples`
    /// (clamped to `1..=opts.samples`).
    pub search_samples: u64,
}

/// One optimisation problem: the cell file, what may move, where.
pub struct Problem {
    /// The file's text.
    pub text: String,
    /// The file name (for messages).
    pub file: String,
    /// Where relative mesh paths start.
    pub dir: Option<PathBuf>,
    /// The validated input cell.
    pub cell: Cell,
    /// What may move.
    pub vary: Vec<Vary>,
    /// Where.
    pub region: Region,
    /// The input placement of the chosen fixtures.
    pub start: Placement,
    /// The tolerance requirement, when the search has one ([`Problem::with_tolerance`]).
    pub tolerance: Option<ToleranceGoal>,
    /// The parts and their σ under the tolerance requirement (empty without one).
    parts: Vec<PartInfo>,
    doc: DocumentMut,
}

impl Problem {
    /// Sets up the problem; `region: None` takes [`Region::around`] the layout grown by
    /// 0.5 m. Checks that the region can hold every moved fixture and reaches the robot.
    pub fn new(
        text: &str,
        file: &str,
        dir: Option<&Path>,
        vary: &[Vary],
        region: Option<Region>,
    ) -> Result<Self, OptimizeError> {
        let cell = parse_cell(text, file, dir)?;
        let doc: DocumentMut = text
            .parse()
            .map_err(|e: toml_edit::TomlError| OptimizeError::Toml(e.to_string()))?;
        let mut vary = vary.to_vec();
        vary.sort();
        vary.dedup();
        let region = match region {
            Some(r) => r,
            None => Region::around(&cell, 0.5)?,
        };
        let (w, h) = (
            region.max_m[0] - region.min_m[0],
            region.max_m[1] - region.min_m[1],
        );
        if !(w > 0.0 && h > 0.0) {
            return Err(OptimizeError::Region(format!(
                "--region {},{},{},{}: x0 < x1 and y0 < y1 required",
                region.min_m[0], region.min_m[1], region.max_m[0], region.max_m[1]
            )));
        }
        if vary.contains(&Vary::Bins) {
            for b in &cell.bins {
                let outer = b.inner_size_m[0].max(b.inner_size_m[1]) + 2.0 * b.wall_thickness_m;
                if w < outer || h < outer {
                    return Err(OptimizeError::Region(format!(
                        "the region {w:.2} m × {h:.2} m cannot hold bin '{}' ({outer:.2} m across): no placement fits",
                        b.id
                    )));
                }
            }
            // The region must come within the robot's reach of its base (or the base's
            // own region when the robot moves too).
            if !vary.contains(&Vary::Robot) {
                let base = cell.robot.world_from_base.translation.vector;
                let reach = cell.robot.max_reach_m(&cell.tool.flange_from_tcp);
                if region.outside_m(base.x, base.y) > reach {
                    return Err(OptimizeError::Region(format!(
                        "the region [{:.2}, {:.2}] × [{:.2}, {:.2}] m is more than the robot's reach ({reach:.2} m) from its base at ({:.2}, {:.2}): no bin placement in it can be reached",
                        region.min_m[0],
                        region.max_m[0],
                        region.min_m[1],
                        region.max_m[1],
                        base.x,
                        base.y
                    )));
                }
            }
        }
        let start = Placement::of(&cell, &vary);
        if vary.contains(&Vary::Robot) {
            let pick = cell.conveyor.stop_point_world();
            let reach = cell.robot.max_reach_m(&cell.tool.flange_from_tcp);
            if region.outside_m(pick.x, pick.y) > reach {
                return Err(OptimizeError::Region(format!(
                    "the region is more than the robot's reach ({reach:.2} m) from the pick point ({:.2}, {:.2}): no base placement in it can pick",
                    pick.x, pick.y
                )));
            }
        }
        Ok(Self {
            text: text.into(),
            file: file.into(),
            dir: dir.map(Path::to_path_buf),
            cell,
            vary,
            region,
            start,
            tolerance: None,
            parts: Vec::new(),
            doc,
        })
    }

    /// This problem with the tolerance requirement `goal`: every candidate that passes
    /// the static checks is also run on the first `goal.search_samples` samples of the
    /// tolerance run ([`add_tolerance`]).
    pub fn with_tolerance(mut self, mut goal: ToleranceGoal) -> Result<Self, OptimizeError> {
        goal.opts.validate()?;
        goal.search_samples = goal.search_samples.clamp(1, goal.opts.samples);
        self.parts = part_infos(&self.cell, &goal.opts);
        self.tolerance = Some(goal);
        Ok(self)
    }

    /// The file text with placement `p`.
    pub fn text_with(&self, p: &Placement) -> Result<String, OptimizeError> {
        let mut doc = self.doc.clone();
        apply(&mut doc, &self.cell, p)?;
        Ok(doc.to_string())
    }

    /// The validated cell with placement `p`.
    pub fn cell_with(&self, p: &Placement) -> Result<Cell, OptimizeError> {
        Ok(parse_cell(
            &self.text_with(p)?,
            &self.file,
            self.dir.as_deref(),
        )?)
    }

    /// The file text to write for placement `p`: the placement, and the IK seeds
    /// regenerated from the planned configurations when the moved layout's seeds fail
    /// their check. Returns the text and its validated cell.
    pub fn final_text(&self, p: &Placement) -> Result<(String, Cell), OptimizeError> {
        let mut doc = self.doc.clone();
        apply(&mut doc, &self.cell, p)?;
        let text = doc.to_string();
        let cell = parse_cell(&text, &self.file, self.dir.as_deref())?;
        let Ok(ev) = crate::verify::evaluate(&cell, false) else {
            return Ok((text, cell));
        };
        let seeds_fail = ev.findings.iter().any(|f| {
            f.check == crate::verify::CheckKind::Seed && f.outcome == crate::verify::Outcome::Fail
        });
        if !seeds_fail {
            return Ok((text, cell));
        }
        let planned: Vec<(String, [f64; 6])> = cell
            .targets
            .seeds
            .iter()
            .filter_map(|(name, _)| {
                let id = crate::motion::TargetId::of_seed(name);
                let row = ev.targets.iter().find(|t| t.id == id)?;
                row.q_rad.map(|q| (name.clone(), q))
            })
            .collect();
        apply_seeds(&mut doc, &planned)?;
        let text = doc.to_string();
        let cell = parse_cell(&text, &self.file, self.dir.as_deref())?;
        Ok((text, cell))
    }

    /// Scores placement `p` (an invalid candidate cell scores as infeasible), every
    /// check as `verify` runs it: what is reported.
    pub fn score(&self, p: &Placement) -> Score {
        self.score_with(p, ReleaseCells::Controller)
    }

    /// Scores placement `p` for the search: the release check over each bin's whole
    /// pattern ([`ReleaseCells::Pattern`]), which holds at least as many parts as the
    /// cells the controller reaches; the result is scored again with [`Problem::score`].
    pub fn screen(&self, p: &Placement) -> Score {
        self.score_with(p, ReleaseCells::Pattern)
    }

    fn score_with(&self, p: &Placement, release: ReleaseCells) -> Score {
        let (mut s, cell, cells) = match self.cell_with(p) {
            Ok(c) => {
                let (s, cells) = score(&c, p, &self.region, release);
                (s, Some(c), cells)
            }
            Err(e) => (Score::invalid(e.to_string()), None, None),
        };
        if let Some(g) = &self.tolerance {
            let cell = cell.as_ref().unwrap_or(&self.cell);
            let release = ReleaseCells::from(cells);
            let run = (g.opts.seed, g.search_samples);
            add_tolerance(&mut s, cell, &self.parts, run, release);
        }
        s
    }
}

/// The named floor points of a placement (for the region).
pub fn placement_points(p: &Placement) -> Vec<(String, f64, f64)> {
    let mut v: Vec<(String, f64, f64)> = p
        .bins
        .iter()
        .map(|(id, b)| (format!("bin '{id}'"), b[0], b[1]))
        .collect();
    if let Some(r) = p.robot {
        v.push(("the robot base".into(), r[0], r[1]));
    }
    if let Some(c) = p.camera {
        v.push(("the camera".into(), c[0], c[1]));
    }
    v
}

/// The search budget.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Nelder–Mead restarts (the first from the given layout).
    pub restarts: usize,
    /// Iterations per restart.
    pub iterations: u64,
}

impl Default for Budget {
    fn default() -> Self {
        Self {
            restarts: 4,
            iterations: 120,
        }
    }
}

/// The result of a search.
#[derive(Clone, Debug)]
pub struct Optimum {
    /// The input layout's score.
    pub before: Score,
    /// The best placement found.
    pub placement: Placement,
    /// Its score.
    pub after: Score,
    /// Candidates scored.
    pub evaluations: u64,
}

struct Cost<'a> {
    problem: &'a Problem,
    evals: std::sync::atomic::AtomicU64,
}

impl CostFunction for Cost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Self::Param) -> Result<f64, argmin::core::Error> {
        self.evals
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Ok(self.problem.screen(&self.problem.start.with_vec(x)).cost)
    }
}

/// Initial step per variable: 0.08 m for positions, 0.3 rad for yaws.
fn steps(p: &Placement) -> Vec<f64> {
    let mut v = Vec::new();
    for _ in &p.bins {
        v.extend([0.08, 0.08, 0.3]);
    }
    if p.robot.is_some() {
        v.extend([0.08, 0.08, 0.3]);
    }
    if p.camera.is_some() {
        v.extend([0.08, 0.08]);
    }
    v
}

/// The deterministic start of restart `k`.
fn start_of(problem: &Problem, k: usize) -> Placement {
    let mut p = problem.start.clone();
    if k == 0 {
        return p;
    }
    let cell = &problem.cell;
    let pick = cell.conveyor.stop_point_world();
    if !p.bins.is_empty() {
        // Bins on a ring around the pick point, spread over the arc away from the belt's
        // upstream side; radius and arc turn with k.
        let up = -cell.conveyor.travel_dir_world();
        let up_angle = up.y.atan2(up.x);
        let radius = [0.45, 0.55, 0.65, 0.5][(k - 1) % 4];
        let (lo, hi) = [
            (70f64, 290f64),
            (80.0, 230.0),
            (130.0, 280.0),
            (60.0, 300.0),
        ][(k - 1) % 4];
        let n = p.bins.len();
        for (i, (_, b)) in p.bins.iter_mut().enumerate() {
            let f = if n == 1 {
                0.5
            } else {
                i as f64 / (n - 1) as f64
            };
            let a = up_angle + (lo + f * (hi - lo)).to_radians();
            *b = [pick.x + radius * a.cos(), pick.y + radius * a.sin(), b[2]];
        }
    }
    if let Some(r) = &mut p.robot {
        // Toward the pick point by 0.2 m per restart, up to a pick distance of 0.6 m.
        let (dx, dy) = (pick.x - r[0], pick.y - r[1]);
        let d = dx.hypot(dy);
        let step = (0.2 * k as f64).min((d - 0.6).max(0.0));
        if d > 1e-9 {
            r[0] += dx / d * step;
            r[1] += dy / d * step;
        }
    }
    p
}

fn nelder_mead(
    problem: &Problem,
    x0: &[f64],
    step: &[f64],
    iterations: u64,
) -> (Vec<f64>, f64, u64) {
    let mut simplex = vec![x0.to_vec()];
    for i in 0..x0.len() {
        let mut x = x0.to_vec();
        x[i] += step[i];
        simplex.push(x);
    }
    let cost = Cost {
        problem,
        evals: std::sync::atomic::AtomicU64::new(0),
    };
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-4)
        .expect("a positive tolerance");
    let res = Executor::new(cost, solver)
        .configure(|s| s.max_iters(iterations))
        .run();
    match res {
        Ok(r) => {
            let evals = r
                .problem
                .problem
                .as_ref()
                .map_or(0, |c| c.evals.load(std::sync::atomic::Ordering::Relaxed));
            let state = r.state();
            let best = state
                .get_best_param()
                .cloned()
                .unwrap_or_else(|| x0.to_vec());
            (best, state.get_best_cost(), evals)
        }
        Err(_) => (x0.to_vec(), f64::INFINITY, 0),
    }
}

/// Runs the search.
pub fn optimize(problem: &Problem, budget: Budget) -> Optimum {
    let before = problem.score(&problem.start);
    let step = steps(&problem.start);
    let runs: Vec<(Vec<f64>, f64, u64)> = (0..budget.restarts.max(1))
        .into_par_iter()
        .map(|k| {
            let x0 = start_of(problem, k).to_vec();
            nelder_mead(problem, &x0, &step, budget.iterations)
        })
        .collect();
    let mut evaluations: u64 = runs.iter().map(|r| r.2).sum();
    let best = runs
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.1.total_cmp(&b.1.1).then(a.0.cmp(&b.0)))
        .map(|(_, r)| r.0.clone())
        .unwrap_or_else(|| problem.start.to_vec());
    // Polish from the best with a smaller simplex.
    let small: Vec<f64> = step.iter().map(|s| 0.25 * s).collect();
    let (polished, _, e) = nelder_mead(problem, &best, &small, budget.iterations);
    evaluations += e;
    let mut placement = problem.start.with_vec(&polished);
    let mut after = problem.score(&placement);
    let start_best = problem.start.with_vec(&best);
    let sb = problem.score(&start_best);
    if sb.cost < after.cost {
        placement = start_best;
        after = sb;
    }
    if before.cost <= after.cost {
        placement = problem.start.clone();
        after = before.clone();
    }
    Optimum {
        before,
        placement,
        after,
        evaluations,
    }
}
