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
fn sim_rg2_with_a_yaw_error_drops_cubes_and_counts_them() {
    let cell = default_cell();
    let r = run(&cell, GripperKind::Rg2, 60.0, 3, 40.0);
    assert!(r.accounted(), "{r:?}");
    assert!(
        r.dropped + r.failures.grasp_attempts > 0,
        "a 40° yaw error left no trace: {r:?}"
    );
    assert!(
        r.success_rate < 1.0 || r.failures.grasp_attempts > 0,
        "{r:?}"
    );
}
