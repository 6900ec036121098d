//! The controller's cycle, timed: what the simulation's controller adds to the
//! certified moves of one colour's cycle ([`crate::sim`]'s action queue), so the
//! certified throughput predicts the simulated rate.
//!
//! Per cube the controller
//! - waits `sim.settle_time` before the grasp and before the release (at most; it goes
//!   on once the arm is at rest),
//! - actuates twice (`tool.actuation_time`),
//! - waits for the picture's result (`faults.perception_latency`; taking the picture
//!   costs no simulated time),
//! - and moves along the certified trajectories *corrected* to where the cube is: the
//!   grasp over the detected cube (lateral spread on the belt, and for the RG2 its yaw:
//!   it turns to the cube above it), the drop over the bin's next free cell
//!   ([`crate::payload::drop_offset_m`]) and, for the vacuum cup, turned back by the cube's
//!   yaw so it lands square. These corrections change the moves' durations: a yaw of up
//!   to ±45° on the last joint can make it the slowest.
//! - Every action ends at a physics step: on average half a step later than its time
//!   (`sim.time_step / 2` per timed action).
//!
//! The corrections are averaged over the producer's spreads (uniform yaw and lateral
//! offset, drawn from a fixed low-discrepancy sequence) and over the bin's drop cells in
//! the controller's visiting order: an expectation, not a bound.

use crate::math::{Iso3, Joints, Translation3, UnitQuaternion, Vector3};
use crate::model::{Cell, GripperKind};
use crate::motion::{CellIk, Config, CyclePlan, TargetId};

/// Cubes averaged over per bin (drop cells visited in order, each with its own yaw and
/// lateral offset).
pub const EXPECTED_SAMPLES: usize = 32;

/// The controller's additions to one colour's certified cycle (s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerTime {
    /// Mean change of the motion time from the corrections (s; may be negative).
    pub correction_s: f64,
    /// Settle waits, `2 · sim.settle_time` (s).
    pub settle_s: f64,
    /// Perception latency (s).
    pub perception_s: f64,
    /// Step quantisation: half a physics step per timed action (s).
    pub steps_s: f64,
}

impl ControllerTime {
    /// Everything added (s).
    pub fn total_s(&self) -> f64 {
        self.correction_s + self.settle_s + self.perception_s + self.steps_s
    }
}

/// The `k`-th point of the golden-ratio sequence in (−1, 1).
fn spread(k: usize) -> f64 {
    let g = 0.618_033_988_749_894_9_f64;
    2.0 * ((k as f64 + 0.5) * g).fract() - 1.0
}

fn pose_at(cell: &Cell, p: &Vector3<f64>, yaw_rad: f64) -> Iso3 {
    Iso3::from_parts(
        Translation3::from(*p),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad)
            * cell.targets.world_from_tcp_down,
    )
}

/// The controller's additions to the cycle of bin `bi` (index into `cell.bins`),
/// given the certified plan; `nominal_motion_s` the certified cycle's motion time.
pub fn controller_time(
    cell: &Cell,
    ik: &CellIk,
    plan: &CyclePlan,
    bi: usize,
    nominal_motion_s: f64,
) -> ControllerTime {
    controller_time_with(cell, ik, plan, bi, nominal_motion_s, true)
}

/// [`controller_time`] for the cycle that stops at the pick approach even where the
/// blends certify: what the blends are compared with.
pub fn stop_and_go_controller_time(
    cell: &Cell,
    ik: &CellIk,
    plan: &CyclePlan,
    bi: usize,
    nominal_motion_s: f64,
) -> ControllerTime {
    controller_time_with(cell, ik, plan, bi, nominal_motion_s, false)
}

fn controller_time_with(
    cell: &Cell,
    ik: &CellIk,
    plan: &CyclePlan,
    bi: usize,
    nominal_motion_s: f64,
    allow_blend: bool,
) -> ControllerTime {
    let settle_s = 2.0 * cell.sim.settle_time_s;
    let perception_s = cell.faults.perception_latency_s;
    let kind = cell.tool.gripper.kind;
    let dt = cell.sim.dt_s;
    let c = &plan.configs;
    let (Some(pa), Some(pick), Some(drop)) = (c.pick_approach, c.pick, c.bins[bi].1) else {
        return ControllerTime {
            settle_s,
            perception_s,
            ..ControllerTime::default()
        };
    };
    let bin = &cell.bins[bi];
    let s = cell.producer.cube_size_m;
    let drop_id = TargetId::BinDrop(bin.id.clone());
    let (pick_id, pa_id) = (&TargetId::Pick, &TargetId::PickApproach);
    let blended = allow_blend
        && kind == GripperKind::Vacuum
        && plan.blend(pick_id, &drop_id).is_some()
        && plan.blend(&drop_id, pick_id).is_some();
    // Timed actions per cycle: two moves or blends (vacuum, blended) or five moves
    // (RG2: to the pre-grasp, down, up, across, back; vacuum stop-and-go: four), two
    // settles, two actuation dwells; plus the RG2's grasp check.
    let actions = match (kind, blended) {
        (GripperKind::Vacuum, true) => 6,
        (GripperKind::Vacuum, false) => 8,
        (GripperKind::Rg2, _) => 10,
    };
    let on = |pose: &Iso3, cfg: &Config| -> Joints {
        cfg.branch
            .and_then(|b| ik.nearest_on_branch(pose, b, &cfg.q))
            .unwrap_or(cfg.q)
    };
    let dur = |from: &TargetId, to: &TargetId, a: &Joints, b: &Joints| -> f64 {
        plan.find(from, to)
            .map_or(0.0, |m| plan.retarget(m, a, b).duration_s())
    };
    let lateral = cell.conveyor.world_from_conveyor.rotation * Vector3::y();
    let top0 = cell.cube_top_world().coords;
    let drop0 = cell.drop_pose_world(bin);
    let n_cells = crate::payload::drop_pattern_len(bin.inner_size_m, s).max(1);
    let mut total = 0.0;
    for k in 0..EXPECTED_SAMPLES {
        let yaw = cell.producer.yaw_spread_rad * spread(k);
        let side = cell.producer.lateral_spread_m * spread(k + 7 * EXPECTED_SAMPLES);
        let top = top0 + lateral * side;
        let offset = crate::payload::drop_offset_m(bin.inner_size_m, s, k % n_cells);
        let at_drop = drop0.translation.vector + bin.world_from_bin.rotation * offset;
        let motion = match kind {
            GripperKind::Vacuum => {
                let grasp = on(&pose_at(cell, &top, 0.0), &pick);
                let pre = on(
                    &pose_at(
                        cell,
                        &(top + Vector3::z() * cell.targets.approach_height_m),
                        0.0,
                    ),
                    &pa,
                );
                let q_drop = on(&pose_at(cell, &at_drop, -yaw), &drop);
                if blended {
                    let out = plan.blend(pick_id, &drop_id).map_or(0.0, |b| {
                        plan.retarget_blend(b, &[grasp, pre, q_drop]).duration_s()
                    });
                    let back = plan.blend(&drop_id, pick_id).map_or(0.0, |b| {
                        plan.retarget_blend(b, &[q_drop, pa.q, grasp]).duration_s()
                    });
                    out + back
                } else {
                    dur(pa_id, pick_id, &pa.q, &grasp)
                        + dur(pick_id, pa_id, &grasp, &pre)
                        + dur(pa_id, &drop_id, &pre, &q_drop)
                        + dur(&drop_id, pa_id, &q_drop, &pa.q)
                }
            }
            GripperKind::Rg2 => {
                let grasp_p = top - Vector3::z() * kind.tcp_below_top_m(s);
                let grasp = on(&pose_at(cell, &grasp_p, yaw), &pick);
                let pre = on(
                    &pose_at(
                        cell,
                        &(grasp_p + Vector3::z() * cell.targets.approach_height_m),
                        yaw,
                    ),
                    &pa,
                );
                let q_drop = on(&pose_at(cell, &at_drop, 0.0), &drop);
                dur(pa_id, pick_id, &pa.q, &pre)
                    + dur(pa_id, pick_id, &pre, &grasp)
                    + dur(pick_id, pa_id, &grasp, &pre)
                    + dur(pa_id, &drop_id, &pre, &q_drop)
                    + dur(&drop_id, pa_id, &q_drop, &pa.q)
            }
        };
        total += motion;
    }
    let mean = total / EXPECTED_SAMPLES as f64;
    ControllerTime {
        correction_s: mean - nominal_motion_s,
        settle_s,
        perception_s,
        steps_s: 0.5 * dt * actions as f64,
    }
}

/// A trajectory's duration (s), for the tests.
#[cfg(test)]
fn d(t: &crate::motion::Trajectory) -> f64 {
    t.duration_s()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::Scratch;

    #[test]
    fn the_spread_sequence_is_uniform_in_minus_one_to_one() {
        let v: Vec<f64> = (0..1000).map(spread).collect();
        assert!(v.iter().all(|x| (-1.0..1.0).contains(x)));
        let mean = v.iter().sum::<f64>() / 1000.0;
        assert!(mean.abs() < 0.01, "{mean}");
        let quarter = v.iter().filter(|x| **x > 0.5).count();
        assert!((230..=270).contains(&quarter), "{quarter}");
    }

    #[test]
    fn the_vacuum_cycle_grows_with_the_cubes_yaw_and_the_settle_waits() {
        let cell = crate::spec::default_cell();
        let ik = CellIk::new(&cell).unwrap();
        let plan = CyclePlan::for_cell(&ik, &mut Scratch::default());
        let red = TargetId::BinDrop("red".into());
        let out = plan.blend(&TargetId::Pick, &red).unwrap();
        let back = plan.blend(&red, &TargetId::Pick).unwrap();
        let nominal = d(&out.trajectory) + d(&back.trajectory);
        let t = controller_time(&cell, &ik, &plan, 0, nominal);
        assert!((t.settle_s - 0.1).abs() < 1e-12);
        assert!((t.steps_s - 3.0 / 120.0).abs() < 1e-12);
        // Turning the cube back by up to 45° at the drop costs time on the last joint.
        assert!(t.correction_s > 0.05, "{t:?}");
        let mut square = cell.clone();
        square.producer.yaw_spread_rad = 0.0;
        square.producer.lateral_spread_m = 0.0;
        let t0 = controller_time(&square, &ik, &plan, 0, nominal);
        assert!(t0.correction_s < t.correction_s, "{t0:?} {t:?}");
    }
}
