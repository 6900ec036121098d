//! Finishing a run: the books closed and turned into the [`SimReport`].

use crate::model::Cell;

use super::Simulation;
use super::step::TrackingAcc;
use crate::sim::options::SimRun;
use crate::sim::report::*;
use crate::sim::world::CubeBody;

/// The cubes' final states, counted.
#[derive(Default)]
struct Counts {
    correct: usize,
    wrong: usize,
    dropped: usize,
    on_belt: usize,
    in_gripper: usize,
    in_flight: usize,
    rejected: usize,
    bins: Vec<BinCount>,
}

impl Counts {
    /// Counts `states` (one per cube of `cubes`) against the cell's bins.
    fn of(cell: &Cell, cubes: &[CubeBody], states: &[CubeStatus]) -> Self {
        let mut c = Counts {
            bins: cell
                .bins
                .iter()
                .map(|b| BinCount {
                    bin: b.id.clone(),
                    color: b.color,
                    correct: 0,
                    wrong: 0,
                })
                .collect(),
            ..Counts::default()
        };
        for (i, st) in states.iter().enumerate() {
            match *st {
                CubeStatus::Produced | CubeStatus::Released => c.in_flight += 1,
                CubeStatus::OnBelt => c.on_belt += 1,
                CubeStatus::Grasped => c.in_gripper += 1,
                CubeStatus::Fell => c.dropped += 1,
                CubeStatus::Rejected => c.rejected += 1,
                CubeStatus::InBin(b) => {
                    if cell.bins[b].color == cubes[i].color {
                        c.correct += 1;
                        c.bins[b].correct += 1;
                    } else {
                        c.wrong += 1;
                        c.bins[b].wrong += 1;
                    }
                }
            }
        }
        c
    }
}

/// The grasp records summed up.
fn grasp_offsets(g: &[GraspRecord]) -> GraspOffsets {
    GraspOffsets {
        n: g.len(),
        rms_m: if g.is_empty() {
            0.0
        } else {
            (g.iter().map(|r| r.offset_m * r.offset_m).sum::<f64>() / g.len() as f64).sqrt()
        },
        max_m: g.iter().map(|r| r.offset_m).fold(0.0, f64::max),
        max_yaw_rad: g.iter().map(|r| r.yaw_error_rad.abs()).fold(0.0, f64::max),
    }
}

/// The servo tracking summed up.
fn tracking(a: &TrackingAcc) -> Tracking {
    let nn = a.n.max(1) as f64;
    Tracking {
        joint_rms_rad: (a.joint_sq / nn).sqrt(),
        joint_max_rad: a.joint_max,
        tcp_rms_m: (a.tcp_sq / nn).sqrt(),
        tcp_max_m: a.tcp_max,
        tcp_max_carrying_m: a.tcp_max_carrying,
        tcp_max_at_grasp_m: a.tcp_max_at_grasp,
    }
}

impl Simulation<'_> {
    /// The run's report, after `steps` physics steps in `wall_s` of wall time.
    pub(super) fn finish(mut self, steps: u64, wall_s: f64) -> SimRun {
        let sim_time_s = self.world.time_s();
        // The sensors read the state before each step and the books the state after
        // it: one last reading, so both judge the final state (a cube entering a bin
        // on the last step is an arrival for both).
        self.sense();
        let bin_sensor = self.books.bin_sensor.clone();
        self.books.ledger.check_bins(sim_time_s, &bin_sensor);
        if let Some(c) = self.cycle.take() {
            self.books.cycles.push(c.log);
        }
        let contacts = self.observer.finish();
        let seal_load_n = {
            let (a, b) = self.world.seal_load_n();
            [a, b]
        };
        let ledger = std::mem::take(&mut self.books.ledger);
        let (states, events, errors) = ledger.into_parts();
        let n = self.world.cubes().len();
        let c = Counts::of(self.cell, self.world.cubes(), &states);
        let picked = (0..n)
            .filter(|i| {
                events
                    .iter()
                    .any(|e| e.cube == *i && e.event == CubeEventKind::Grasped)
            })
            .count();
        let ended = c.correct + c.wrong + c.dropped + c.rejected;
        let times = &self.books.cycle_times;
        let report = SimReport {
            cell: self.cell.name.clone(),
            gripper: self.opts.gripper,
            seed: self.opts.seed,
            sim_time_s,
            steps,
            produced: n,
            picked,
            sorted_correctly: c.correct,
            missorted: c.wrong,
            dropped: c.dropped,
            on_belt: c.on_belt,
            in_gripper: c.in_gripper,
            in_flight: c.in_flight,
            rejected: c.rejected,
            cubes_per_min: (c.correct + c.wrong) as f64 / (sim_time_s / 60.0),
            mean_cycle_s: if times.is_empty() {
                0.0
            } else {
                times.iter().sum::<f64>() / times.len() as f64
            },
            success_rate: (ended > 0).then(|| c.correct as f64 / ended as f64),
            bins: c.bins,
            tracking: tracking(&self.servo.tracking),
            timing: Timing {
                wall_s,
                speedup: sim_time_s / wall_s.max(1e-9),
                contact_check_s: contacts.query_wall_s,
            },
            contacts,
            accounting_errors: errors,
            cube_states: states,
            cube_events: events,
            grasp_offsets: grasp_offsets(&self.books.grasps),
            seal_load_n,
            cycle_histogram: Histogram::of(times, 0.25),
            failures: self.books.failures,
            grasps: self.books.grasps,
            cycles: self.books.cycles,
            stall: self.watchdog.stall,
            uncertified_motion: self.trace.uncertified.clone(),
            bins_filled: self.drops.filled.clone(),
        };
        SimRun {
            report,
            frames: self.books.frames,
            motion: self.trace,
        }
    }
}
