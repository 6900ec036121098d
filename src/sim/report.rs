//! What a simulation run measured. Everything but [`Timing`] is a function of the cell,
//! the options and the seed: the same inputs give the same JSON byte for byte.

use serde::Serialize;

use crate::model::{GripperKind, PartColor};

pub use super::accounting::{AccountingError, CubeEvent, CubeStatus};
pub use super::events::{CubeEventKind, CycleOutcome, CycleStepKind, FailureKind};
pub use super::observer::{ContactEvent, ContactKind, Contacts};

/// Per-bin sensor counts.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BinCount {
    /// Bin id.
    pub bin: String,
    /// The colour the bin takes.
    pub color: PartColor,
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
    /// What failed.
    pub kind: FailureKind,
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
    /// Times the arm hid the pick point from the camera when a cube was ready (the
    /// controller then moved out of view before taking the picture).
    pub occluded_views: usize,
    /// Pictures taken with the arm in view because no certified way out of view was
    /// found: the controller says it could not take a clear one.
    pub occluded_pictures: Vec<OccludedPicture>,
}

/// A picture taken with the arm in the camera's view.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OccludedPicture {
    /// Simulated time (s).
    pub time_s: f64,
    /// The link that hid the pick point.
    pub link: String,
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
    /// Wall time spent in the contact observer's collision queries (s).
    pub contact_check_s: f64,
}

/// One pick: where the controller aimed and where the cube really was at the grasp.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GraspRecord {
    /// Simulated time of the grasp (s).
    pub time_s: f64,
    /// The cube (the observer's identification: the one nearest the aimed point).
    pub cube: usize,
    /// The aimed top-face centre (world, m).
    pub planned_m: [f64; 3],
    /// The cube's true top-face centre at the grasp (world, m).
    pub actual_m: [f64; 3],
    /// Horizontal distance between the two (m).
    pub offset_m: f64,
    /// Commanded gripper yaw minus the cube's true yaw, folded to a quarter turn (rad);
    /// meaningful for the RG2 (the vacuum cup ignores yaw).
    pub yaw_error_rad: f64,
}

/// Summary of the grasp offsets.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct GraspOffsets {
    /// Grasps recorded.
    pub n: usize,
    /// RMS horizontal offset (m).
    pub rms_m: f64,
    /// Largest horizontal offset (m).
    pub max_m: f64,
    /// Largest absolute yaw error (rad).
    pub max_yaw_rad: f64,
}

/// A target or move the simulation executed without a certificate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UncertifiedMotion {
    /// The target (`bin:red/drop`) or move (`pick/approach -> bin:red/drop`).
    pub what: String,
    /// Why it has no certificate, and what was executed instead.
    pub why: String,
}

/// One timed step of a cycle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleStep {
    /// What happened.
    pub what: CycleStepKind,
    /// Simulated time (s).
    pub time_s: f64,
}

/// One pick-and-place cycle of the controller.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleLog {
    /// The colour detected, once detected.
    pub color: Option<PartColor>,
    /// The bin aimed at.
    pub bin: Option<String>,
    /// Attempts made.
    pub attempts: u32,
    /// How it ended.
    pub outcome: CycleOutcome,
    /// From "cube ready at the stop sensor" to the release (s), when delivered.
    pub cycle_s: Option<f64>,
    /// Its steps.
    pub steps: Vec<CycleStep>,
}

/// Histogram of the delivered cycles' times.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Histogram {
    /// Width of a bin (s).
    pub bin_width_s: f64,
    /// Left edge of the first bin (s).
    pub start_s: f64,
    /// Cycles per bin.
    pub counts: Vec<usize>,
}

impl Histogram {
    /// Histogram of `values` (s) with bins of `width_s` from a multiple of the width.
    pub fn of(values: &[f64], width_s: f64) -> Self {
        let Some(lo) = values.iter().copied().reduce(f64::min) else {
            return Self {
                bin_width_s: width_s,
                ..Self::default()
            };
        };
        let hi = values.iter().copied().fold(lo, f64::max);
        let start_s = (lo / width_s).floor() * width_s;
        let n = (((hi - start_s) / width_s).floor() as usize) + 1;
        let mut counts = vec![0; n];
        for v in values {
            let k = (((v - start_s) / width_s).floor() as usize).min(n - 1);
            counts[k] += 1;
        }
        Self {
            bin_width_s: width_s,
            start_s,
            counts,
        }
    }
}

/// The watchdog's finding: nothing progressed for `[sim] stall_timeout`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stall {
    /// Simulated time the watchdog fired (s).
    pub time_s: f64,
    /// Time since the last progress (s).
    pub idle_s: f64,
    /// What waits for what.
    pub waiting: String,
}

/// The result of one run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimReport {
    /// Cell name.
    pub cell: String,
    /// The gripper.
    pub gripper: GripperKind,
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
    /// Cubes that came to rest outside the belt and every bin (each with a `fell`
    /// event and its position).
    pub dropped: usize,
    /// Cubes still on the belt.
    pub on_belt: usize,
    /// Cubes held by the gripper when the run ended.
    pub in_gripper: usize,
    /// Cubes in the air when the run ended (just produced, or released and falling).
    pub in_flight: usize,
    /// Cubes the controller gave up on at the stop point (every attempt failed) and
    /// pushed off the belt into the reject chute, so the line goes on. Not sorted.
    pub rejected: usize,
    /// Cubes delivered to a bin (correct or not) per minute of simulated time.
    pub cubes_per_min: f64,
    /// Mean time from "cube ready at the stop sensor" to its release over a bin (s).
    pub mean_cycle_s: f64,
    /// Sorted correctly / (sorted correctly + mis-sorted + dropped + rejected): the share
    /// of the cubes whose handling ended that reached their own bin; `None` ("n/a")
    /// when none ended.
    pub success_rate: Option<f64>,
    /// Bin-sensor counts.
    pub bins: Vec<BinCount>,
    /// Failures.
    pub failures: Failures,
    /// Servo tracking.
    pub tracking: Tracking,
    /// Arm and tool contacts with the cell, with itself and with cubes it was not
    /// handling.
    pub contacts: Contacts,
    /// Accounting errors: a cube in two places, an impossible move, a bin sensor that
    /// disagrees. Empty when the books balance.
    pub accounting_errors: Vec<AccountingError>,
    /// Every cube's final state, by cube.
    pub cube_states: Vec<CubeStatus>,
    /// Every cube's life, in order.
    pub cube_events: Vec<CubeEvent>,
    /// Per pick: aimed vs actual grasp point.
    pub grasps: Vec<GraspRecord>,
    /// Summary of `grasps`.
    pub grasp_offsets: GraspOffsets,
    /// Vacuum: the largest pull the seal carried and the most it holds (N).
    pub seal_load_n: [f64; 2],
    /// The controller's cycles.
    pub cycles: Vec<CycleLog>,
    /// Histogram of the delivered cycles' `cycle_s`.
    pub cycle_histogram: Histogram,
    /// The watchdog's finding, when the run stalled (the run stops there).
    pub stall: Option<Stall>,
    /// Targets and moves the controller executed without a certificate from the
    /// certified cycle (a target with no collision-free configuration, a move `verify`
    /// could not certify). Empty when the run executed the certified motion only.
    pub uncertified_motion: Vec<UncertifiedMotion>,
    /// Bins the releases filled: per bin, the first release that did not fit its pile
    /// ([`crate::payload::Pile`]: above the rim, or lowered onto the parts there).
    pub bins_filled: Vec<super::BinFilled>,
    /// Wall-clock fields.
    pub timing: Timing,
}

impl SimReport {
    /// `true` when the books balance: no accounting error, and one final state per
    /// cube produced.
    pub fn accounted(&self) -> bool {
        self.accounting_errors.is_empty()
            && self.cube_states.len() == self.produced
            && self.sorted_correctly
                + self.missorted
                + self.dropped
                + self.on_belt
                + self.in_gripper
                + self.in_flight
                + self.rejected
                == self.produced
    }

    /// The contacts in one line, `None` when there were none.
    pub fn contact_summary(&self) -> Option<String> {
        let c = &self.contacts;
        c.any().then(|| {
            let first = c.events.first().map_or(String::new(), |e| {
                format!(
                    "; first at {:.2} s: {} touches {} ({})",
                    e.start_s,
                    e.link,
                    e.body,
                    crate::collision::depth_words(e.max_depth_m)
                )
            });
            format!(
                "{} contacts (cell {} steps, self {} steps, other cubes {} steps, held part {} steps){first}",
                c.events_total, c.cell_steps, c.self_steps, c.cube_steps, c.part_steps
            )
        })
    }

    /// Cubes whose handling ended: sorted, mis-sorted, dropped or rejected.
    pub fn ended(&self) -> usize {
        self.sorted_correctly + self.missorted + self.dropped + self.rejected
    }

    /// Every reason this run is not a clean pass of the cell, in words (empty when
    /// clean): any contact of the arm or tool with the cell, itself or a cube it was
    /// not handling ([`SimReport::contact_summary`]), motion executed without a
    /// certificate, accounting errors, a stall. Thresholds are judged by
    /// `verify`'s simulation stage.
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(f) = self.bins_filled.first() {
            out.push(format!(
                "bin '{}' full at {:.1} s after {} parts: {}",
                f.bin, f.time_s, f.parts, f.why
            ));
        }
        if let Some(c) = self.contact_summary() {
            out.push(c);
        }
        if let Some(u) = self.uncertified_motion.first() {
            out.push(format!(
                "{} targets or moves executed without a certificate; first: {}: {}",
                self.uncertified_motion.len(),
                u.what,
                u.why
            ));
        }
        if !self.accounting_errors.is_empty() {
            out.push(format!(
                "{} accounting errors; first: {}",
                self.accounting_errors.len(),
                self.accounting_errors[0].message
            ));
        }
        if let Some(s) = &self.stall {
            out.push(format!(
                "stalled at {:.1} s: nothing progressed for {:.1} s; {}",
                s.time_s, s.idle_s, s.waiting
            ));
        }
        out
    }
}
