//! End-to-end simulation runs: real outcomes of the pick-and-place loop.

use celldesign::model::{GripperKind, PartColor};
use celldesign::sim::{SimOptions, SimReport, simulate};
use celldesign::spec::default_cell;

fn run(
    cell: &celldesign::model::Cell,
    gripper: GripperKind,
    secs: f64,
    seed: u64,
    yaw_err_deg: f64,
) -> SimReport {
    let mut o = SimOptions::for_cell(cell);
    o.gripper = gripper;
    o.duration_s = secs;
    o.seed = seed;
    o.yaw_error_rad = yaw_err_deg.to_radians();
    simulate(cell, &o)
        .expect("the default cell simulates")
        .report
}

fn without_timing(r: &SimReport) -> String {
    let mut v = serde_json::to_value(r).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    serde_json::to_string(&v).unwrap()
}

#[test]
fn sim_vacuum_sorts_every_cube_into_its_bin_and_is_deterministic() {
    let cell = default_cell();
    let r = run(&cell, GripperKind::Vacuum, 60.0, 3, 0.0);
    assert!(r.accounted(), "{r:?}");
    assert!(
        r.sorted_correctly >= 6,
        "only {} sorted in 60 s",
        r.sorted_correctly
    );
    assert_eq!(r.missorted, 0);
    assert_eq!(r.dropped, 0);
    assert_eq!(r.success_rate, 1.0);
    assert!(r.failures.given_up.is_empty());
    assert_eq!(
        r.bins.iter().map(|b| b.correct).sum::<usize>(),
        r.sorted_correctly
    );
    assert!(r.bins.iter().all(|b| b.wrong == 0));
    assert!(r.tracking.tcp_max_at_grasp_m < cell.tool.gripper.cup_tolerance_m);
    let again = run(&cell, GripperKind::Vacuum, 60.0, 3, 0.0);
    assert_eq!(without_timing(&r), without_timing(&again));
    let other = run(&cell, GripperKind::Vacuum, 60.0, 4, 0.0);
    assert_ne!(without_timing(&r), without_timing(&other));
}

#[test]
fn sim_wrong_hsv_ranges_are_counted_as_missorts() {
    let mut cell = default_cell();
    // Swap the red and blue ranges: red cubes go to the blue bin and vice versa.
    let red = *cell.vision.range(PartColor::Red).unwrap();
    let blue = *cell.vision.range(PartColor::Blue).unwrap();
    for (c, r) in cell.vision.hsv.iter_mut() {
        match c {
            PartColor::Red => *r = blue,
            PartColor::Blue => *r = red,
            PartColor::Green => {}
        }
    }
    let r = run(&cell, GripperKind::Vacuum, 60.0, 3, 0.0);
    assert!(r.accounted(), "{r:?}");
    assert!(r.missorted >= 2, "{r:?}");
    let wrong: usize = r.bins.iter().map(|b| b.wrong).sum();
    assert_eq!(wrong, r.missorted);
    let green = r.bins.iter().find(|b| b.color == "green").unwrap();
    assert_eq!(green.wrong, 0);
    assert_eq!(r.sorted_correctly, green.correct);
    assert!(r.success_rate < 1.0);
}

#[test]
fn sim_rg2_with_a_yaw_error_still_accounts_for_every_cube() {
    // The squeeze turns a cube that is 40° off into the pads (pads at 40 N, μ ≈ 0.9):
    // the fault shows in no failure count, but every cube stays accounted for.
    let cell = default_cell();
    let r = run(&cell, GripperKind::Rg2, 60.0, 3, 40.0);
    assert!(r.accounted(), "{r:?}");
    assert!(r.sorted_correctly >= 6, "{r:?}");
}

#[test]
fn sim_rg2_too_weak_to_lift_fails_grasps_counts_and_rejects() {
    // 0.3 N per pad: friction 2 · 0.9 · 0.3 = 0.54 N cannot carry the 0.98 N cube.
    let mut cell = celldesign::sim::cell_with_gripper(&default_cell(), GripperKind::Rg2);
    cell.tool.gripper.force_n = 0.3;
    let r = run(&cell, GripperKind::Rg2, 60.0, 3, 0.0);
    assert!(r.accounted(), "{r:?}");
    assert_eq!(r.sorted_correctly + r.missorted, 0, "{r:?}");
    assert!(r.failures.grasp_attempts >= 3, "{r:?}");
    assert!(r.rejected >= 1, "{r:?}");
    assert_eq!(r.rejected, r.failures.given_up.len());
}

/// A camera that never sees anything: every cycle fails detection.
struct Blind;

impl celldesign::sim::Perception for Blind {
    fn perceive(
        &mut self,
        _cell: &celldesign::model::Cell,
        _cubes: &[celldesign::sim::CubeState],
    ) -> Option<celldesign::sim::PickTarget> {
        None
    }
}

#[test]
fn sim_a_cube_that_cannot_be_picked_is_rejected_and_the_line_goes_on() {
    let cell = default_cell();
    let mut o = SimOptions::for_cell(&cell);
    o.duration_s = 40.0;
    o.seed = 2;
    let r = celldesign::sim::simulate_with(&cell, &o, &mut Blind, &mut |_| {})
        .expect("the default cell simulates")
        .report;
    assert!(r.accounted(), "{r:?}");
    assert_eq!(r.picked, 0);
    assert_eq!(r.sorted_correctly + r.missorted, 0);
    // Each stop-point cube is given up on after 1 + retries detections and rejected;
    // the belt brings the next: several cubes pass through the reject gate.
    assert!(r.rejected >= 4, "{r:?}");
    assert_eq!(r.failures.given_up.len(), r.rejected);
    assert!(
        r.failures
            .given_up
            .iter()
            .all(|g| g.kind == "detection" && g.attempts == cell.sim.retries + 1)
    );
    assert_eq!(r.dropped, 0);
}

#[test]
fn sim_certify_judges_the_cells_own_gripper_against_its_thresholds() {
    let cell = default_cell();
    let c = celldesign::sim::certify(&cell, 120.0, 1).expect("the default cell simulates");
    assert_eq!(c.gripper, "vacuum");
    assert!(c.report.accounted());
    assert!(c.cubes_per_min >= 10.0, "{c:?}");
    assert_eq!(c.accuracy, 1.0, "{c:?}");
    assert!(c.passed(), "{c:?}");
    let again = celldesign::sim::certify(&cell, 120.0, 1).unwrap();
    assert_eq!(
        (again.cubes_per_min, again.accuracy, &again.report.bins),
        (c.cubes_per_min, c.accuracy, &c.report.bins)
    );
    // A stricter throughput threshold than the cell achieves fails.
    let mut strict = cell.clone();
    strict.thresholds.throughput_min_per_min = 100.0;
    let s = celldesign::sim::certify(&strict, 120.0, 1).unwrap();
    assert!(!s.throughput_ok && !s.passed());
}
