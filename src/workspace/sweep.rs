//! The seed's workspace method done properly: a collision-checked joint sweep.
//!
//! The chosen joints step over their ranges (every combination), the others stay at
//! held values; every configuration is checked for self-collision and collision with
//! the cell, and each collision-free one is a sample: the TCP position in the world,
//! the tool angle, and the joints that produced it. The work is split into fixed-size
//! chunks processed in parallel and merged in index order, so the output is the same
//! for any thread count.

use rayon::prelude::*;

use crate::collision::{CollisionModel, Scratch};
use crate::kinematics::flange_rt;
use crate::math::{Iso3, Joints, Point3, Vector3};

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

/// Configurations per parallel work item: large enough to amortise scheduling, small
/// enough to balance two cores.
pub const SWEEP_CHUNK: u64 = 16_384;

/// Runs the sweep over configurations `range` and hands every chunk's samples, in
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
