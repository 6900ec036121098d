//! The motion layer end to end: configuration choice, throughput bound, planning and
//! timing, on the library's `evaluate` and on the real binary.

use celldesign::motion::{MoveKind, TargetId};
use celldesign::verify::{CheckKind, Outcome, Subject, evaluate};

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
    let pa = ev
        .targets
        .iter()
        .find(|t| t.id == TargetId::PickApproach)
        .unwrap();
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
    assert_eq!(ev.moves.len(), 9);
    // Plus, per bin, the two blends through the pick approach (lift into transfer,
    // return into descent), each certified on its timed trajectory.
    assert_eq!(motion.len(), 9 + 2 * 3);
    assert_eq!(
        motion
            .iter()
            .filter(|f| f.message.starts_with("blend "))
            .count(),
        6
    );
    assert!(motion.iter().all(|f| f.outcome == Outcome::Pass));
    assert!(
        ev.cycles
            .iter()
            .all(|c| c.blended && c.cycle_s < c.stop_and_go_s)
    );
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

/// The configuration (rad) `verify --format json` reports for target `id` of a cell.
fn target_q(c: &serde_json::Value, id: &str) -> [f64; 6] {
    let t = c["targets"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["id"] == id)
        .unwrap_or_else(|| panic!("no target {id}"));
    let q: Vec<f64> = t["q_rad"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    q.try_into().unwrap()
}

/// The fastest rest-to-rest time of one joint under a speed and an acceleration limit:
/// a trapezoid when it reaches `V` (`d/V + V/A`), else a triangle (`2√(d/A)`).
fn trapezoid_s(d_rad: f64, v_rad_s: f64, a_rad_s2: f64) -> f64 {
    if d_rad >= v_rad_s * v_rad_s / a_rad_s2 {
        d_rad / v_rad_s + v_rad_s / a_rad_s2
    } else {
        2.0 * (d_rad / a_rad_s2).sqrt()
    }
}

/// Every direct move of the default cell's cycle lasts (within 2 %) the time-optimal
/// synchronised duration: the slowest joint's trapezoid, computed here from the
/// configurations `verify --format json` reports and the cell's limits.
#[test]
fn default_cell_moves_are_time_optimal_and_the_arm_bound_is_at_least_14_per_min() {
    let o = run(&["verify", "--no-sim", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &v["cells"][0];
    assert_eq!(v["schema"], "celldesign.verify/3");
    let q_of = |id: &str| target_q(c, id);
    // cells/default.toml: 120, 120, 180, 180, 180, 180 °/s; 229 °/s² for every joint.
    let speed = [120.0f64, 120.0, 180.0, 180.0, 180.0, 180.0].map(f64::to_radians);
    let accel = 229.0f64.to_radians();
    let moves = c["moves"].as_array().unwrap();
    assert_eq!(moves.len(), 9);
    let mut worst: f64 = 0.0;
    for m in moves {
        assert_eq!(m["method"], "direct", "{m}");
        let a = q_of(m["from"].as_str().unwrap());
        let b = q_of(m["to"].as_str().unwrap());
        let expect = (0..6)
            .map(|i| trapezoid_s((b[i] - a[i]).abs(), speed[i], accel))
            .fold(0.0, f64::max);
        let got = m["duration_s"].as_f64().unwrap();
        let rel = (got - expect).abs() / expect;
        worst = worst.max(rel);
        assert!(
            rel <= 0.02,
            "{} -> {}: {got} s vs {expect} s",
            m["from"],
            m["to"]
        );
    }
    eprintln!("worst relative difference to the trapezoid: {worst:.2e}");
    let arm = c["arm_bound_per_min"].as_f64().unwrap();
    assert!(arm >= 14.0, "arm bound {arm}");
    let producer = c["producer_rate_per_min"].as_f64().unwrap();
    let bound = c["throughput_bound_per_min"].as_f64().unwrap();
    assert_eq!(bound, arm.min(producer));
}

/// The fastest rest-to-rest time of one joint under speed, acceleration and jerk limits
/// (the seven-phase S-curve in closed form): the peak speed `v ≤ V` covers `d` in
/// `v·Tₐ(v)` while speeding up and slowing down, with `Tₐ(v) = v/A + A/J` when the
/// acceleration reaches `A` (`v ≥ A²/J`), else `2√(v/J)`; plus a cruise `d/V − Tₐ(V)`
/// when `V` is reached.
fn s_curve_s(d_rad: f64, v_max: f64, a_max: f64, j_max: f64) -> f64 {
    let t_acc = |v: f64| {
        if v >= a_max * a_max / j_max {
            v / a_max + a_max / j_max
        } else {
            2.0 * (v / j_max).sqrt()
        }
    };
    if d_rad >= v_max * t_acc(v_max) {
        return d_rad / v_max + t_acc(v_max);
    }
    let v_a = a_max * a_max / j_max;
    let v = if d_rad >= v_a * t_acc(v_a) {
        // v²/A + v·A/J = d
        0.5 * a_max * (-(a_max / j_max) + ((a_max / j_max).powi(2) + 4.0 * d_rad / a_max).sqrt())
    } else {
        // 2·v^(3/2)/√J = d
        (0.5 * d_rad * j_max.sqrt()).powf(2.0 / 3.0)
    };
    2.0 * t_acc(v)
}

/// Issue 9: with `[robot] max_jerk` set, every direct move of the default cell lasts
/// (within 2 %) the slowest joint's S-curve, computed here in closed form from the
/// configurations `verify --format json` reports; and the jerk limit makes the cycle
/// slower than the acceleration-limited one.
#[test]
fn jerk_limited_moves_match_the_closed_form_s_curve() {
    let jerk_rad_s3 = 40.0;
    let text = default_toml().replace(
        "max_accel_deg_s2 = [229.0, 229.0, 229.0, 229.0, 229.0, 229.0]",
        "max_accel_deg_s2 = [229.0, 229.0, 229.0, 229.0, 229.0, 229.0]\nmax_jerk = [40.0, 40.0, 40.0, 40.0, 40.0, 40.0]",
    );
    assert!(
        text.contains("max_jerk = "),
        "the default cell's limits line moved"
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("jerk.toml");
    std::fs::write(&path, text).unwrap();
    let o = run(&[
        "verify",
        "--no-sim",
        "--format",
        "json",
        path.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &v["cells"][0];
    let q_of = |id: &str| target_q(c, id);
    let speed = [120.0f64, 120.0, 180.0, 180.0, 180.0, 180.0].map(f64::to_radians);
    let accel = 229.0f64.to_radians();
    let moves = c["moves"].as_array().unwrap();
    assert_eq!(moves.len(), 9);
    let (mut worst, mut slower): (f64, usize) = (0.0, 0);
    for m in moves {
        assert_eq!(m["method"], "direct", "{m}");
        let a = q_of(m["from"].as_str().unwrap());
        let b = q_of(m["to"].as_str().unwrap());
        let expect = (0..6)
            .map(|i| s_curve_s((b[i] - a[i]).abs(), speed[i], accel, jerk_rad_s3))
            .fold(0.0, f64::max);
        let trapezoid = (0..6)
            .map(|i| trapezoid_s((b[i] - a[i]).abs(), speed[i], accel))
            .fold(0.0, f64::max);
        let got = m["duration_s"].as_f64().unwrap();
        let rel = (got - expect).abs() / expect;
        worst = worst.max(rel);
        assert!(
            rel <= 0.02,
            "{} -> {}: {got} s vs S-curve {expect} s",
            m["from"],
            m["to"]
        );
        if got > trapezoid * 1.01 {
            slower += 1;
        }
    }
    eprintln!("worst relative difference to the S-curve: {worst:.2e}");
    assert_eq!(
        slower,
        moves.len(),
        "every move is slower than its trapezoid"
    );
}

/// The findings of `verify --no-sim` on a test cell, and its exit code.
fn verify_cell(rel: &str) -> (i32, String) {
    let o = run(&["verify", "--no-sim", repo(rel).to_str().unwrap()]);
    (o.status.code().unwrap(), stdout(&o))
}

fn move_line<'a>(out: &'a str, id: &str) -> &'a str {
    out.lines()
        .find(|l| l.contains(&format!("move {id}:")))
        .unwrap_or_else(|| panic!("no move {id} in:\n{out}"))
}

/// A low guard wall across the red transfer: the direct move hits it, the planner goes
/// over it; the cell passes with a longer red cycle, and the report names the wall.
#[test]
fn a_low_guard_wall_is_planned_around_and_the_cycle_gets_longer() {
    let (code, out) = verify_cell("tests/data/motion/guard_wall.toml");
    assert_eq!(code, 0, "{out}");
    let l = move_line(&out, "pick/approach -> bin:red/drop");
    assert!(l.contains("PASS  move"), "{l}");
    assert!(l.contains("planned around obstacle 'guard_wall'"), "{l}");
    let base = evaluate(&celldesign::spec::default_cell(), false).unwrap();
    let walled = evaluate(&cell_file("tests/data/motion/guard_wall.toml"), false).unwrap();
    let red = |ev: &celldesign::verify::Evaluation| {
        ev.cycles.iter().find(|c| c.color == "red").unwrap().cycle_s
    };
    assert!(
        red(&walled) > red(&base) + 0.1,
        "{} vs {}",
        red(&walled),
        red(&base)
    );
    let m = walled
        .moves
        .iter()
        .find(|m| m.id().to_string() == "pick/approach -> bin:red/drop")
        .unwrap();
    assert_eq!(m.method, MoveKind::Planned);
    assert_eq!(m.avoided, ["obstacle 'guard_wall'"]);
    assert!(m.waypoints >= 1 && m.path_rad.len() == m.waypoints + 2);
    assert!(m.passes());
}

/// A short pole beside the blue transfer. Planned with the cube on the cup, the blue
/// transfer goes round the pole and the return does too; the static checks pass. The
/// red transfer stays direct. (Its simulation passes too, `tests/test_cells.rs`: the
/// controller drops only into cells whose corrected moves certify.)
#[test]
fn a_short_pole_is_planned_around() {
    let (code, out) = verify_cell("tests/data/motion/short_pole.toml");
    assert_eq!(code, 0, "{out}");
    let l = move_line(&out, "pick/approach -> bin:blue/drop");
    assert!(l.starts_with("  PASS"), "{l}");
    assert!(
        l.contains("carrying the part, planned around obstacle 'pole'"),
        "{l}"
    );
    let back = move_line(&out, "bin:blue/drop -> pick/approach");
    assert!(back.contains("planned around obstacle 'pole'"), "{back}");
    assert!(move_line(&out, "pick/approach -> bin:red/drop").contains("direct"));
}

/// A partition no path gets round (joint limits forbid the way round the back and
/// folding inside it): the transfer fails after the whole budget, naming the partition.
#[test]
fn a_walled_off_bin_fails_naming_the_partition_and_the_budget() {
    let (code, out) = verify_cell("tests/data/motion/walled_off.toml");
    assert_eq!(code, 1, "{out}");
    let l = move_line(&out, "pick/approach -> bin:red/drop");
    assert!(l.starts_with("  FAIL"), "{l}");
    assert!(
        l.contains("no collision-free path found within the 200 ms planning budget"),
        "{l}"
    );
    assert!(l.contains("obstacle 'partition'"), "{l}");
    // Only the transfers fail: every target is reachable.
    assert!(
        !out.contains("unreachable") && !out.contains("pose blocked"),
        "{out}"
    );
    let ev = evaluate(&cell_file("tests/data/motion/walled_off.toml"), false).unwrap();
    let m = ev
        .moves
        .iter()
        .find(|m| m.id().to_string() == "pick/approach -> bin:red/drop")
        .unwrap();
    assert_eq!(m.method, MoveKind::Blocked);
    assert_eq!(m.plan_budget_ms, Some(200.0));
    assert_eq!(m.avoided, ["obstacle 'partition'"]);
}

/// The walled-off cell's cycle is timed with the blocked direct move (through the
/// partition), so its throughput is no certificate: the cycle check used to PASS
/// ("the arm moves at most 16.0 cubes/min") beside the failed transfers. It fails now,
/// naming the blocked move, and follows from the motion failure.
#[test]
fn a_cycle_timed_through_a_blocked_move_fails_the_throughput_check() {
    let ev = evaluate(&cell_file("tests/data/motion/walled_off.toml"), false).unwrap();
    let f = ev
        .findings
        .iter()
        .find(|f| f.check == CheckKind::Cycle && f.subject == Subject::Throughput)
        .expect("a throughput finding");
    assert_eq!(f.outcome, Outcome::Fail, "{}", f.message);
    assert!(
        f.message.contains(
            "not certified: timed with the straight move of pick/approach -> bin:red/drop"
        ),
        "{}",
        f.message
    );
    // Still timed (the optimiser's score uses it), with the straight move.
    assert!(ev.arm_bound_per_min.is_some());
    let (code, out) = verify_cell("tests/data/motion/walled_off.toml");
    assert_eq!(code, 1, "{out}");
    let cycle = out
        .lines()
        .position(|l| l.contains("not certified: timed with the straight move"))
        .unwrap_or_else(|| panic!("{out}"));
    let lines: Vec<&str> = out.lines().collect();
    assert!(lines[cycle].starts_with("  FAIL"), "{}", lines[cycle]);
    assert!(
        lines[cycle + 1..]
            .iter()
            .take(3)
            .any(|l| l.contains("follows from:") && l.contains("pick/approach -> bin:red/drop")),
        "{out}"
    );
    // The default cell, whose moves are all direct, still passes the check.
    let ev = evaluate(&celldesign::spec::default_cell(), false).unwrap();
    let f = ev
        .findings
        .iter()
        .find(|f| f.check == CheckKind::Cycle && f.subject == Subject::Throughput)
        .unwrap();
    assert_eq!(f.outcome, Outcome::Pass, "{}", f.message);
}
