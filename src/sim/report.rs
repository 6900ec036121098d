//! What a simulation run measured. Everything but [`Timing`] is a function of the cell,
//! the options and the seed: the same inputs give the same JSON byte for byte.

use serde::Serialize;

/// Per-bin sensor counts.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BinCount {
    /// Bin id.
    pub bin: String,
    /// The colour the bin takes.
    pub color: String,
    /// Cubes of that colour that arrived.
    pub correct: usize,
    /// Cubes of another colour that arrived.
    pub wrong: usize,
}

/// A failure the controller gave up on after its retries: reported, never skipped.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FailureEvent {
    /// Simulated time (s).
    pub time_s: f64,
    /// `detection`, `grasp` or `ik`.
    pub kind: String,
    /// Attempts made (1 + retries).
    pub attempts: u32,
}

/// Failure counters: every failed attempt, and the ones given up on.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Failures {
    /// Attempts where the camera found no cube at the stop point.
    pub detection_attempts: usize,
    /// Attempts where the gripper did not hold the cube after the lift.
    pub grasp_attempts: usize,
    /// Attempts where a pose had no IK solution.
    pub ik_attempts: usize,
    /// Cycles given up after all retries.
    pub given_up: Vec<FailureEvent>,
}

/// Joint-servo tracking: commanded trajectory vs simulated joints.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Tracking {
    /// RMS over time of the largest joint error (rad).
    pub joint_rms_rad: f64,
    /// Largest joint error (rad).
    pub joint_max_rad: f64,
    /// RMS TCP position error, FK of the reference vs the simulated flange (m).
    pub tcp_rms_m: f64,
    /// Largest TCP position error (m).
    pub tcp_max_m: f64,
    /// Largest TCP position error while carrying a cube (m).
    pub tcp_max_carrying_m: f64,
    /// Largest TCP position error at the grasp poses, when the gripper acts (m).
    pub tcp_max_at_grasp_m: f64,
}

/// Wall-clock measurements: the only fields that differ between identical runs.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Timing {
    /// Wall time of the run (s).
    pub wall_s: f64,
    /// Simulated seconds per wall second.
    pub speedup: f64,
}

/// The result of one run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimReport {
    /// Cell name.
    pub cell: String,
    /// `vacuum` or `rg2`.
    pub gripper: String,
    /// Random seed of the producer.
    pub seed: u64,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Physics steps taken.
    pub steps: u64,
    /// Cubes the producer dropped.
    pub produced: usize,
    /// Cubes the gripper lifted off the belt (each counted once).
    pub picked: usize,
    /// Cubes in the bin of their colour.
    pub sorted_correctly: usize,
    /// Cubes in a bin of another colour.
    pub missorted: usize,
    /// Cubes neither in a bin, nor on the belt, nor in the gripper (floor, …).
    pub dropped: usize,
    /// Cubes still on the belt.
    pub on_belt: usize,
    /// Cubes held by the gripper when the run ended.
    pub in_gripper: usize,
    /// Cubes the controller gave up on at the stop point (every attempt failed) and
    /// pushed off the belt into the reject chute, so the line goes on. Not sorted.
    pub rejected: usize,
    /// Cubes delivered to a bin (correct or not) per minute of simulated time.
    pub cubes_per_min: f64,
    /// Mean time from "cube ready at the stop sensor" to its release over a bin (s).
    pub mean_cycle_s: f64,
    /// Sorted correctly / (picked − still in the gripper at the end): the share of the
    /// cubes whose transfer finished that reached their own bin (1 when none finished).
    pub success_rate: f64,
    /// Bin-sensor counts.
    pub bins: Vec<BinCount>,
    /// Failures.
    pub failures: Failures,
    /// Servo tracking.
    pub tracking: Tracking,
    /// Wall-clock fields.
    pub timing: Timing,
}

impl SimReport {
    /// `true` when the outcome categories add up to the cubes produced.
    pub fn accounted(&self) -> bool {
        self.sorted_correctly
            + self.missorted
            + self.dropped
            + self.on_belt
            + self.in_gripper
            + self.rejected
            == self.produced
    }
}
