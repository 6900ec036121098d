//! The seed's workspace method done properly: a collision-checked joint sweep.
//!
//! The chosen joints step over their ranges (every combination), the others stay at
//! held values; every configuration is checked for self-collision and collision with
//! the cell, and each collision-free one is a sample: the TCP position in the world,
//! the tool angle, and the joints that produced it. The work is split into fixed-size
//! chunks processed in parallel and merged in index order, so the output is the same
//! for any thread count.
//!
//! ## Covering sweeps (densification)
//! A sweep voxelises TCP points; at 20° steps two neighbouring configurations of the
//! sweep grid (one step apart in one joint) put the TCP up to ~0.5 m apart at full
//! reach, so the voxel set has holes and its boundary hundreds of tunnels.
//! [`sweep_coverage`] closes them: from every collision-free configuration `q` and every
//! swept joint `j`, the segment to each sweep neighbour `q ± δⱼ·eⱼ` (wrapping for a
//! full turn) is cut into `Nⱼ = ⌊cartesian_bound(lever, δⱼ·eⱼ) / gap⌋ + 1` equal joint
//! steps, with the lever-arm step bound of the collision module
//! ([`crate::motion::lever_arms_m`], [`crate::motion::cartesian_bound_m`]): no point of
//! the robot, the TCP included, moves by more than `rⱼ·δⱼ/Nⱼ < gap` between two
//! consecutive samples. Only joint `j` moves along the segment, so the TCP runs on a
//! circle about joint `j`'s axis and the added samples' TCP positions are exact
//! rotations of `q`'s TCP (no FK per sample). Each added sample whose voxel is still
//! empty is collision-checked at its full configuration and marks its voxel when free;
//! a sample in an already-marked voxel cannot change the result and is not checked.
//! The occupancy is therefore the same set for any thread count or order (the number
//! of collision checks is not, and is reported only as a cost).
//!
//! Gap statistics are exact arc geometry: the gap of a segment before densification is
//! the chord `2r·sin(δ/2)` between the two TCP points (`r` = the TCP's distance from the
//! joint axis), after it `2r·sin(δ/2N)`.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use super::grid::VoxelGrid;
use crate::collision::{CollisionModel, Scratch};
use crate::kinematics::{dh_finish, dh_start, dh_step, flange_rt};
use crate::math::{Iso3, Joints, Point3, Rotation3, Vector3};

/// One swept joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSweep {
    /// Joint index, 0-based.
    pub joint: usize,
    /// First value (rad).
    pub start_rad: f64,
    /// Last value (rad), included when `steps > 1`.
    pub end_rad: f64,
    /// Number of values, ≥ 1.
    pub steps: usize,
}

impl JointSweep {
    /// The value at step `i`: `start + i · (end − start) / (steps − 1)`; with the
    /// seed's convention of a full turn, use `end = start + 2π·(steps−1)/steps`.
    #[inline]
    pub fn value(&self, i: usize) -> f64 {
        if self.steps <= 1 {
            self.start_rad
        } else {
            self.start_rad + (self.end_rad - self.start_rad) * i as f64 / (self.steps - 1) as f64
        }
    }
}

/// What to sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    /// Swept joints (distinct).
    pub joints: Vec<JointSweep>,
    /// Values of every joint that is not swept (rad).
    pub hold_rad: Joints,
}

impl SweepSpec {
    /// Number of configurations.
    pub fn count(&self) -> u64 {
        self.joints.iter().map(|j| j.steps as u64).product()
    }

    /// Configuration number `n` (mixed radix, first swept joint fastest).
    #[inline]
    pub fn config(&self, mut n: u64) -> Joints {
        let mut q = self.hold_rad;
        for j in &self.joints {
            let i = (n % j.steps as u64) as usize;
            n /= j.steps as u64;
            q[j.joint] = j.value(i);
        }
        q
    }

    /// The seed's full sweep of joints 1–5 at `step_rad` over one turn each (joint 6
    /// only rolls the tool about its axis and does not move the TCP position for a tool
    /// on the flange axis; it is held).
    pub fn full(step_rad: f64, hold_rad: Joints) -> Self {
        let steps = ((std::f64::consts::TAU / step_rad).round() as usize).max(1);
        let joints = (0..5)
            .map(|joint| JointSweep {
                joint,
                start_rad: -std::f64::consts::PI,
                end_rad: -std::f64::consts::PI
                    + std::f64::consts::TAU * (steps - 1) as f64 / steps as f64,
                steps,
            })
            .collect();
        Self { joints, hold_rad }
    }
}

impl JointSweep {
    /// Joint step between consecutive values (rad); 0 for a single value.
    pub fn step_rad(&self) -> f64 {
        if self.steps <= 1 {
            0.0
        } else {
            (self.end_rad - self.start_rad) / (self.steps - 1) as f64
        }
    }

    /// `true` when one more step after the last value lands on the first one again
    /// (a full turn, as [`SweepSpec::full`] makes): the first and last values are
    /// neighbours.
    pub fn wraps(&self) -> bool {
        self.steps > 2
            && ((self.step_rad() * self.steps as f64).abs() - std::f64::consts::TAU).abs() < 1e-9
    }
}

/// One collision-free configuration of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepSample {
    /// TCP position in the world (m).
    pub p_world: Point3<f64>,
    /// Angle between the tool axis (TCP z) and straight down (rad): 0 = pointing down.
    pub angle_rad: f64,
    /// The joints.
    pub q: Joints,
}

/// One CSV row of a joint sweep ([`SweepCsv`]).
#[derive(serde::Serialize)]
struct SweepRow {
    x: f64,
    y: f64,
    z: f64,
    angle_rad: f64,
    q: Joints,
}

/// A sweep's samples as CSV, written as they come: the header
/// `x,y,z,angle_rad,q1,…,q6`, then one row per [`SweepSample`] (the TCP in the world, m;
/// the tool axis's angle from straight down, rad; the joints, rad).
pub struct SweepCsv<W: std::io::Write> {
    w: csv::Writer<W>,
}

impl<W: std::io::Write> SweepCsv<W> {
    /// Starts the table on `out` with its header row.
    pub fn new(out: W) -> csv::Result<Self> {
        let mut w = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(out);
        w.write_record(
            ["x", "y", "z", "angle_rad"]
                .into_iter()
                .chain(crate::kinematics::JOINT_COLUMNS),
        )?;
        Ok(Self { w })
    }

    /// Writes one sample's row.
    pub fn write(&mut self, s: &SweepSample) -> csv::Result<()> {
        self.w.serialize(SweepRow {
            x: s.p_world.x,
            y: s.p_world.y,
            z: s.p_world.z,
            angle_rad: s.angle_rad,
            q: s.q,
        })
    }

    /// Flushes the table and returns the writer.
    pub fn into_inner(self) -> csv::Result<W> {
        self.w.into_inner().map_err(|e| e.into_error().into())
    }
}

/// Configurations per parallel work item: large enough to amortise scheduling, small
/// enough to balance two cores.
pub const SWEEP_CHUNK: u64 = 16_384;

/// Runs the sweep over all configurations and hands every chunk's samples, in
/// index order, to `sink`. `progress` is called with the number of configurations
/// finished after each batch. Returns (tried, kept).
pub fn run_sweep(
    collision: &CollisionModel,
    flange_from_tcp: &Iso3,
    spec: &SweepSpec,
    mut sink: impl FnMut(&[SweepSample]),
    mut progress: impl FnMut(u64),
) -> (u64, u64) {
    let total = spec.count();
    let robot = collision.robot();
    let world_from_base = robot.world_from_base;
    let n_chunks = total.div_ceil(SWEEP_CHUNK);
    // Batches of chunks bound the memory held at once; within a batch chunks run in
    // parallel and are emitted in order.
    let batch = (rayon::current_num_threads() as u64 * 8).max(8);
    let mut kept = 0u64;
    let mut done = 0u64;
    let t_tcp = flange_from_tcp.translation.vector;
    let z_tcp = flange_from_tcp.rotation * Vector3::z();
    let down = -Vector3::z();
    let rot_wb = world_from_base.rotation.to_rotation_matrix();
    let p_wb = world_from_base.translation.vector;
    let mut first = 0;
    while first < n_chunks {
        let last = (first + batch).min(n_chunks);
        let results: Vec<Vec<SweepSample>> = (first..last)
            .into_par_iter()
            .map_init(Scratch::default, |scratch, c| {
                let lo = c * SWEEP_CHUNK;
                let hi = (lo + SWEEP_CHUNK).min(total);
                let mut out = Vec::new();
                for n in lo..hi {
                    let q = spec.config(n);
                    if collision.in_collision(&q, scratch) {
                        continue;
                    }
                    let (rot, pos) = flange_rt(robot, &q);
                    let p_base = pos + rot * t_tcp;
                    let axis_base = rot * z_tcp;
                    let p_world = rot_wb * p_base + p_wb;
                    let axis_world = rot_wb * axis_base;
                    let angle_rad = axis_world.dot(&down).clamp(-1.0, 1.0).acos();
                    out.push(SweepSample {
                        p_world: Point3::from(p_world),
                        angle_rad,
                        q,
                    });
                }
                out
            })
            .collect();
        for r in &results {
            kept += r.len() as u64;
            sink(r);
        }
        done = (last * SWEEP_CHUNK).min(total);
        progress(done);
        first = last;
    }
    (done, kept)
}

/// Gap statistics of a sweep: distances between consecutive TCP points along the
/// segments from each collision-free configuration to its sweep-grid neighbours.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GapStats {
    /// Segments measured (collision-free configuration × swept joint × direction).
    pub segments: u64,
    /// Largest gap between neighbouring sweep configurations' TCP points (m).
    pub max_before_m: f64,
    /// Mean of those gaps (m).
    pub mean_before_m: f64,
    /// Largest gap between consecutive samples after densification (m); equal to
    /// `max_before_m` without densification.
    pub max_after_m: f64,
    /// Mean gap between consecutive samples after densification (m).
    pub mean_after_m: f64,
    /// The joint (0-based) and its sweep step (rad) of the segment with the largest gap
    /// before densification.
    pub worst_joint: usize,
    /// Step of `worst_joint` (rad).
    pub worst_step_rad: f64,
    /// TCP distance from `worst_joint`'s axis on that segment (m).
    pub worst_radius_m: f64,
    /// Samples added between neighbours (deterministic: counted whether or not their
    /// voxel was already marked).
    pub samples_added: u64,
}

impl GapStats {
    /// The sweep step (rad) of `worst_joint` that brings its largest gap below
    /// `gap_m` without densification: `2r·sin(δ/2) < gap` ⇐ `δ < gap / r`.
    pub fn step_to_close_rad(&self, gap_m: f64) -> f64 {
        if self.worst_radius_m <= 0.0 {
            self.worst_step_rad
        } else {
            (gap_m / self.worst_radius_m).min(self.worst_step_rad)
        }
    }
}

/// Chunk-local sums, merged in chunk order.
#[derive(Clone, Copy, Default)]
struct GapAcc {
    segments: u64,
    max_before_m: f64,
    sum_before_m: f64,
    max_after_m: f64,
    sum_after_m: f64,
    steps_after: u64,
    worst: (usize, f64, f64),
    samples_added: u64,
}

impl GapAcc {
    fn merge(&mut self, o: &GapAcc) {
        self.segments += o.segments;
        self.sum_before_m += o.sum_before_m;
        self.sum_after_m += o.sum_after_m;
        self.steps_after += o.steps_after;
        self.samples_added += o.samples_added;
        if o.max_before_m > self.max_before_m {
            self.max_before_m = o.max_before_m;
            self.worst = o.worst;
        }
        self.max_after_m = self.max_after_m.max(o.max_after_m);
    }

    fn stats(&self) -> GapStats {
        GapStats {
            segments: self.segments,
            max_before_m: self.max_before_m,
            mean_before_m: self.sum_before_m / self.segments.max(1) as f64,
            max_after_m: self.max_after_m,
            mean_after_m: self.sum_after_m / self.steps_after.max(1) as f64,
            worst_joint: self.worst.0,
            worst_step_rad: self.worst.1,
            worst_radius_m: self.worst.2,
            samples_added: self.samples_added,
        }
    }
}

/// The occupancy of a covering sweep and what it cost.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepCoverage {
    /// Voxels holding a collision-free TCP point (grid samples or added samples),
    /// `grid.index` order.
    pub occupied: Vec<bool>,
    /// Sweep-grid configurations checked.
    pub tried: u64,
    /// Collision-free sweep-grid configurations.
    pub kept: u64,
    /// Collision checks at added samples (depends on the thread schedule: a cost, not
    /// a result).
    pub added_checked: u64,
    /// Gap statistics.
    pub gaps: GapStats,
    /// The target gap (m) densification kept below, if it ran.
    pub max_gap_m: Option<f64>,
}

/// Samples per segment for each swept joint: `⌊bound / gap⌋ + 1` with the lever-arm
/// bound of a step of that joint (module docs). 1 without densification.
pub fn segment_divisions(
    collision: &CollisionModel,
    spec: &SweepSpec,
    max_gap_m: Option<f64>,
) -> Vec<usize> {
    let lever = crate::motion::lever_arms_m(collision);
    spec.joints
        .iter()
        .map(|js| match max_gap_m {
            Some(gap) => {
                let mut dq = [0.0; 6];
                dq[js.joint] = js.step_rad();
                (crate::motion::cartesian_bound_m(&lever, &dq) / gap).floor() as usize + 1
            }
            None => 1,
        })
        .collect()
}

/// Runs the sweep and voxelises every collision-free TCP point into `grid`; with
/// `max_gap_m`, densifies the segments between neighbouring configurations so that
/// consecutive TCP samples are closer than `max_gap_m` (module docs). `sink` receives
/// the sweep-grid samples in index order (added samples are not passed on); `progress`
/// the number of configurations finished.
pub fn sweep_coverage(
    collision: &CollisionModel,
    flange_from_tcp: &Iso3,
    spec: &SweepSpec,
    grid: &VoxelGrid,
    max_gap_m: Option<f64>,
    mut sink: impl FnMut(&[SweepSample]),
    mut progress: impl FnMut(u64),
) -> SweepCoverage {
    let total = spec.count();
    let sweeper = Sweeper::new(collision, flange_from_tcp, spec, grid, max_gap_m);
    let n_chunks = total.div_ceil(SWEEP_CHUNK);
    let batch = (rayon::current_num_threads() as u64 * 8).max(8);
    let mut acc = GapAcc::default();
    let mut kept = 0u64;
    let mut added_checked = 0u64;
    let mut done = 0u64;
    let mut first = 0;
    while first < n_chunks {
        let last = (first + batch).min(n_chunks);
        let results: Vec<(Vec<SweepSample>, GapAcc, u64)> = (first..last)
            .into_par_iter()
            .map_init(Scratch::default, |scratch, c| {
                sweeper.chunk(c, total, scratch)
            })
            .collect();
        for (samples, gap, checked) in &results {
            kept += samples.len() as u64;
            acc.merge(gap);
            added_checked += checked;
            sink(samples);
        }
        done = (last * SWEEP_CHUNK).min(total);
        progress(done);
        first = last;
    }
    let mut gaps = acc.stats();
    if max_gap_m.is_none() {
        gaps.max_after_m = gaps.max_before_m;
        gaps.mean_after_m = gaps.mean_before_m;
    }
    SweepCoverage {
        occupied: sweeper
            .occ
            .into_iter()
            .map(AtomicBool::into_inner)
            .collect(),
        tried: done,
        kept,
        added_checked,
        gaps,
        max_gap_m,
    }
}

/// What every chunk of a sweep shares: the sweep, the grid's occupancy, and the
/// geometry of the densified segments.
struct Sweeper<'a> {
    collision: &'a CollisionModel,
    spec: &'a SweepSpec,
    grid: &'a VoxelGrid,
    occ: Vec<AtomicBool>,
    /// Per swept joint: the segments between neighbouring configurations are cut in
    /// this many.
    divisions: Vec<usize>,
    /// Per swept joint: (cos, sin) of k·δ/N for k = 1 … N−1.
    trig: Vec<Vec<(f64, f64)>>,
    /// Mixed-radix strides of the swept joints.
    strides: Vec<u64>,
    /// The TCP's position and z axis in the flange frame.
    t_tcp: Vector3<f64>,
    z_tcp: Vector3<f64>,
    rot_wb: Rotation3<f64>,
    p_wb: Vector3<f64>,
}

impl<'a> Sweeper<'a> {
    fn new(
        collision: &'a CollisionModel,
        flange_from_tcp: &Iso3,
        spec: &'a SweepSpec,
        grid: &'a VoxelGrid,
        max_gap_m: Option<f64>,
    ) -> Self {
        let world_from_base = collision.robot().world_from_base;
        let occ: Vec<AtomicBool> = (0..grid.len()).map(|_| AtomicBool::new(false)).collect();
        let divisions = segment_divisions(collision, spec, max_gap_m);
        let trig: Vec<Vec<(f64, f64)>> = spec
            .joints
            .iter()
            .zip(&divisions)
            .map(|(js, &n)| {
                (1..n)
                    .map(|k| {
                        let a = js.step_rad() * k as f64 / n as f64;
                        (a.cos(), a.sin())
                    })
                    .collect()
            })
            .collect();
        let mut strides = Vec::with_capacity(spec.joints.len());
        let mut s = 1u64;
        for js in &spec.joints {
            strides.push(s);
            s *= js.steps as u64;
        }
        Self {
            collision,
            spec,
            grid,
            occ,
            divisions,
            trig,
            strides,
            t_tcp: flange_from_tcp.translation.vector,
            z_tcp: flange_from_tcp.rotation * Vector3::z(),
            rot_wb: world_from_base.rotation.to_rotation_matrix(),
            p_wb: world_from_base.translation.vector,
        }
    }

    fn voxel(&self, p_world: &Point3<f64>) -> Option<usize> {
        let [i, j, k] = self.grid.voxel_of(p_world)?;
        Some(self.grid.index(i, j, k))
    }

    /// Configurations `c·SWEEP_CHUNK …` (at most `SWEEP_CHUNK`, below `total`): the
    /// collision-free samples, their gaps, and the collision checks densifying took.
    fn chunk(&self, c: u64, total: u64, scratch: &mut Scratch) -> (Vec<SweepSample>, GapAcc, u64) {
        let lo = c * SWEEP_CHUNK;
        let hi = (lo + SWEEP_CHUNK).min(total);
        let mut out = Vec::new();
        let mut gap = GapAcc::default();
        let mut checked = 0u64;
        let down = -Vector3::z();
        for n in lo..hi {
            let q = self.spec.config(n);
            if self.collision.in_collision(&q, scratch) {
                continue;
            }
            // FK keeping every joint axis (origin, z) in the base frame.
            let robot = self.collision.robot();
            let (mut rot, mut pos) = dh_start(robot);
            let mut axes = [(Vector3::zeros(), Vector3::z()); 6];
            for (i, row) in robot.dh.iter().enumerate() {
                axes[i] = (pos, rot.column(2).into_owned());
                dh_step(&mut rot, &mut pos, row, q[i]);
            }
            dh_finish(robot, &mut rot, &mut pos);
            let p_base = pos + rot * self.t_tcp;
            let p_world = Point3::from(self.rot_wb * p_base + self.p_wb);
            let axis_world = self.rot_wb * (rot * self.z_tcp);
            let angle_rad = axis_world.dot(&down).clamp(-1.0, 1.0).acos();
            if let Some(idx) = self.voxel(&p_world) {
                self.occ[idx].store(true, Ordering::Relaxed);
            }
            out.push(SweepSample {
                p_world,
                angle_rad,
                q,
            });
            for (s, js) in self.spec.joints.iter().enumerate() {
                if js.steps <= 1 {
                    continue;
                }
                let (o, z) = axes[js.joint];
                self.densify(s, n, &q, &p_base, &o, &z, &mut gap, &mut checked, scratch);
            }
        }
        (out, gap, checked)
    }

    /// The arcs the TCP at `p_base` (base frame) sweeps to its two neighbours along
    /// swept joint `s` (axis through `o` along `z`): their gaps, and the voxels of
    /// their collision-free intermediate samples marked.
    fn densify(
        &self,
        s: usize,
        n: u64,
        q: &Joints,
        p_base: &Vector3<f64>,
        o: &Vector3<f64>,
        z: &Vector3<f64>,
        gap: &mut GapAcc,
        checked: &mut u64,
        scratch: &mut Scratch,
    ) {
        let js = &self.spec.joints[s];
        let i = ((n / self.strides[s]) % js.steps as u64) as usize;
        let v = p_base - o;
        let along = z * z.dot(&v);
        let radial = v - along;
        let r = radial.norm();
        let side = z.cross(&radial);
        let nseg = self.divisions[s];
        let delta = js.step_rad();
        let chord = 2.0 * r * (0.5 * delta.abs()).sin();
        let sub = 2.0 * r * (0.5 * delta.abs() / nseg as f64).sin();
        for dir in [1.0f64, -1.0] {
            let has_neighbour = if dir > 0.0 {
                i + 1 < js.steps || js.wraps()
            } else {
                i > 0 || js.wraps()
            };
            if !has_neighbour {
                continue;
            }
            gap.segments += 1;
            gap.sum_before_m += chord;
            if chord > gap.max_before_m {
                gap.max_before_m = chord;
                gap.worst = (js.joint, delta.abs(), r);
            }
            gap.max_after_m = gap.max_after_m.max(sub);
            gap.sum_after_m += sub * nseg as f64;
            gap.steps_after += nseg as u64;
            gap.samples_added += (nseg - 1) as u64;
            for (k, &(c, sn)) in self.trig[s].iter().enumerate() {
                let p_sub = o + along + radial * c + side * (sn * dir);
                let Some(idx) = self.voxel(&Point3::from(self.rot_wb * p_sub + self.p_wb)) else {
                    continue;
                };
                if self.occ[idx].load(Ordering::Relaxed) {
                    continue;
                }
                let mut q_sub = *q;
                q_sub[js.joint] += dir * delta * (k + 1) as f64 / nseg as f64;
                *checked += 1;
                if !self.collision.in_collision(&q_sub, scratch) {
                    self.occ[idx].store(true, Ordering::Relaxed);
                }
            }
        }
    }
}
