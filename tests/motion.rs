//! The motion layer end to end: configuration choice, throughput bound, planning and
//! timing, on the library's `evaluate` and on the real binary.

use celldesign::verify::{CheckKind, Outcome, evaluate};

use crate::cli::{default_toml, repo, run, stdout};

fn cell_file(rel: &str) -> celldesign::model::Cell {
    celldesign::spec::load_cell_file(&repo(rel)).unwrap()
}

/// Issue 9: the robot on a 0.1 m plate. Every target's equivalent nearest home put
/// joint 3 at +267° and the move from home folded the forearm through the upper arm;
/// the joint choice keeps joint 3 on the side of its principal value, and the cell passes.
#[test]
fn robot_on_a_plate_passes_with_joint_3_on_the_near_side() {
    let cell = cell_file("tests/data/motion/robot_on_plate.toml");
    let ev = evaluate(&cell, false).unwrap();
    let fails: Vec<&str> = ev
        .findings
        .iter()
        .filter(|f| f.outcome == Outcome::Fail)
        .map(|f| f.message.as_str())
        .collect();
    assert!(fails.is_empty(), "{fails:#?}");
    let pa = ev.targets.iter().find(|t| t.id == "pick/approach").unwrap();
    let q3 = pa.q_rad.unwrap()[2];
    assert!(
        q3.abs() < std::f64::consts::PI,
        "joint 3 at {}°",
        q3.to_degrees()
    );
    // Every move of the cycle is certified (and there are all of them: home → pick
    // approach, pick approach ⇄ pick, pick approach ⇄ each of the 3 drops).
    let motion: Vec<_> = ev
        .findings
        .iter()
        .filter(|f| f.check == CheckKind::Motion)
        .collect();
    assert_eq!(motion.len(), 9);
    assert!(motion.iter().all(|f| f.outcome == Outcome::Pass));
}

/// The throughput bound is the lower of the arm's and the producer's: a producer at
/// 8.6 cubes/min cannot meet 10/min, whatever the arm does.
#[test]
fn a_slow_producer_fails_the_static_throughput_bound() {
    let text = default_toml().replace(
        "interval = 4.0           # s between drops (tuned for throughput)",
        "interval = 6.98",
    );
    assert!(text.contains("interval = 6.98"));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("slow_producer.toml");
    std::fs::write(&path, text).unwrap();
    let o = run(&["verify", "--no-sim", path.to_str().unwrap()]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(out.contains("FAIL  cycle time"), "{out}");
    assert!(out.contains("the producer supplies 8.6/min"), "{out}");
    assert!(
        out.contains("throughput bound 8.6/min (set by the producer"),
        "{out}"
    );
    let cell = celldesign::spec::load_cell_file(&path).unwrap();
    let ev = evaluate(&cell, false).unwrap();
    let arm = ev.arm_bound_per_min.unwrap();
    let bound = ev.throughput_bound_per_min.unwrap();
    assert!((ev.producer_rate_per_min - 60.0 / 6.98).abs() < 1e-12);
    assert!(arm > 10.0, "{arm}");
    assert_eq!(bound, arm.min(ev.producer_rate_per_min));
}
