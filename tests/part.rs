//! Issue 20, the part in the certificate: each check has a cell in tests/data/part/ that
//! fails for the named reason and a valid neighbour that passes (each cell states its
//! expected exit code and key phrase in its header). `verify --no-sim --no-fix`.

use std::path::Path;

use crate::cli::{repo, run, stderr, stdout};

/// `# verify-expect: N` and `# verify-phrase: …` from a test cell's header.
fn expectation(path: &Path) -> (i32, String) {
    let text = std::fs::read_to_string(path).unwrap();
    let get = |key: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(key))
            .unwrap_or_else(|| panic!("{}: no `{key}` line", path.display()))
            .trim()
            .to_string()
    };
    (
        get("# verify-expect:").parse().unwrap(),
        get("# verify-phrase:"),
    )
}

/// Runs the cell; asserts its expected exit code and phrase; returns the output.
fn check(file: &str) -> String {
    let path = repo(&format!("tests/data/part/{file}"));
    let (code, phrase) = expectation(&path);
    let o = run(&["verify", "--no-sim", "--no-fix", path.to_str().unwrap()]);
    let all = format!("{}{}", stdout(&o), stderr(&o));
    assert_eq!(o.status.code(), Some(code), "{file}:\n{all}");
    assert!(all.contains(&phrase), "{file}: `{phrase}` not in:\n{all}");
    assert!(!all.contains("panicked"), "{all}");
    all
}

/// The `FAIL` lines of a report.
fn fail_lines(out: &str) -> Vec<&str> {
    out.lines()
        .filter(|l| l.trim_start().starts_with("FAIL "))
        .collect()
}

#[test]
fn issue_20_a_drop_into_a_tray_ends_in_its_floor_and_a_higher_drop_clears() {
    let out = check("tray_low_drop.toml");
    let fails = fail_lines(&out);
    assert!(
        fails.iter().any(|l| l
            .contains("bin 'red': at the drop pose the hanging part ends 20 mm into the floor")),
        "{out}"
    );
    assert!(out.contains("raise drop_height by 30 mm"), "{out}");
    let out = check("tray.toml");
    assert!(fail_lines(&out).is_empty(), "{out}");
}

#[test]
fn issue_20_a_low_drop_into_a_small_tray_stops_at_the_first_cube_it_would_come_down_on() {
    let out = check("tray_small.toml");
    let fails = fail_lines(&out);
    assert_eq!(fails.len(), 1, "{out}");
    assert!(
        fails[0].contains("bin 'red': it holds 2 parts")
            && fails[0].contains(
                "(the pile 60 mm high under it, the hanging part's bottom 20 mm above the floor)"
            )
            && fails[0].contains("the 120 s certification run can bring it 18"),
        "{out}"
    );
    let out = check("tray.toml");
    assert!(
        out.contains("bin 'red': at the drop pose the hanging part is 40 mm above the floor")
            && out.contains("it holds 28 parts"),
        "{out}"
    );
}

#[test]
fn issue_20_a_bin_too_small_for_the_certification_run_fails_naming_what_it_holds() {
    let out = check("bin_full.toml");
    let fails = fail_lines(&out);
    // Every bin, and nothing else: the blocks are within the payload and the torques.
    assert_eq!(fails.len(), 3, "{out}");
    for bin in ["red", "blue", "green"] {
        assert!(
            fails
                .iter()
                .any(|l| l.contains(&format!("bin '{bin}': it holds 5 parts"))
                    && l.contains("the 120 s certification run can bring it 19")),
            "{bin}: {out}"
        );
    }
    let out = check("rated_payload.toml");
    assert!(out.contains("it holds 21 parts"), "{out}");
}

#[test]
fn issue_20_without_the_simulation_the_bins_hold_the_run_sim_duration_names() {
    // The same bins certified for a 30 s run (5 parts at most each) pass; the 120 s
    // default fails them, with or without `--no-sim`.
    let path = repo("tests/data/part/bin_full.toml");
    let o = run(&[
        "verify",
        "--no-sim",
        "--no-fix",
        "--sim-duration",
        "30",
        path.to_str().unwrap(),
    ]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{}", stderr(&o));
    for bin in ["red", "blue", "green"] {
        assert!(
            out.lines().any(|l| l.contains("PASS")
                && l.contains(&format!("bin '{bin}': at the drop pose"))
                && l.contains("it holds 5 parts")
                && l.contains("the 30 s certification run can bring it 5")),
            "{bin}: {out}"
        );
    }
}

#[test]
fn issue_20_a_small_cube_under_a_large_cup_does_not_seal_and_a_small_cup_does() {
    let out = check("small_cube.toml");
    assert!(
        fail_lines(&out)
            .iter()
            .any(|l| l.contains("grasp") && l.contains("no seal forms")),
        "{out}"
    );
    let out = check("small_cube_small_cup.toml");
    assert!(fail_lines(&out).is_empty(), "{out}");
}

#[test]
fn issue_20_a_block_too_heavy_for_the_cup_fails_before_any_motion_and_a_bigger_cup_holds_it() {
    let out = check("heavy_block.toml");
    let fails = fail_lines(&out);
    assert!(
        fails.iter().any(|l| l.contains("hold")
            && l.contains("the cup holds 75.4 N at -60 kPa; the part needs 77.0 N +")),
        "{out}"
    );
    let out = check("heavy_block_big_cup.toml");
    assert!(fail_lines(&out).is_empty(), "{out}");
}

#[test]
fn issue_20_a_part_beyond_the_rated_payload_fails_and_one_within_passes() {
    let out = check("over_payload.toml");
    let fails = fail_lines(&out);
    assert!(
        fails
            .iter()
            .any(|l| l.contains("payload") && l.contains("= 10.30 kg")),
        "{out}"
    );
    // Only the payload fails: the cup holds the block, the torques are within rating.
    assert_eq!(fails.len(), 1, "{out}");
    let out = check("rated_payload.toml");
    assert!(fail_lines(&out).is_empty(), "{out}");
}

#[test]
fn issue_20_a_trajectory_over_a_joints_rated_torque_names_joint_torque_move_and_limit() {
    let out = check("torque_over.toml");
    let fails = fail_lines(&out);
    let line = fails
        .iter()
        .find(|l| l.contains("torque") && l.contains("N·m on "))
        .unwrap_or_else(|| panic!("no torque failure in\n{out}"));
    assert!(line.contains("joint 3 (elbow) needs 201."), "{line}");
    assert!(line.contains("carrying the part"), "{line}");
    assert!(line.contains(" -> "), "{line}");
    let out = check("torque_within.toml");
    assert!(fail_lines(&out).is_empty(), "{out}");
}

#[test]
fn issue_20_a_rail_just_above_the_pick_approach_is_cleared_on_the_planned_path_itself() {
    // The planner keeps the 10 mm threshold along its path; the stopped timing must not
    // leave that path, or the check asks the threshold plus the deviation (0.11 m).
    let out = check("rail_low.toml");
    assert!(fail_lines(&out).is_empty(), "{out}");
    let path = repo("tests/data/part/rail_low.toml");
    let o = run(&[
        "verify",
        "--no-sim",
        "--format",
        "json",
        path.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let moves = v["cells"][0]["moves"].as_array().unwrap();
    let planned: Vec<_> = moves
        .iter()
        .filter(|m| m["method"] == "planned" && m["blended"] == false)
        .collect();
    assert!(!planned.is_empty(), "no stopped planned move");
    for m in planned {
        assert_eq!(m["deviation_m"], 0.0, "{m}");
        assert!(m["min_clearance_m"].as_f64().unwrap() >= 0.010, "{m}");
    }
}

/// The moves that carry the part, from a report: every `move … carrying the part` line.
fn carrying_moves(out: &str) -> Vec<&str> {
    out.lines()
        .filter(|l| l.contains("move ") && l.contains("carrying the part"))
        .collect()
}

#[test]
fn issue_20_raised_rails_send_the_carried_cube_around_the_conveyor_or_fail_naming_the_rail() {
    let out = check("rail.toml");
    assert!(fail_lines(&out).is_empty(), "{out}");
    // The lift and the three transfers carry the part; the transfers go around the
    // conveyor, which the bare tool would have cleared on the straight move.
    let carried = carrying_moves(&out);
    assert_eq!(carried.len(), 4, "{out}");
    for bin in ["red", "green", "blue"] {
        let line = carried
            .iter()
            .find(|l| l.contains(&format!("pick/approach -> bin:{bin}/drop")))
            .unwrap_or_else(|| panic!("no carried transfer to {bin} in\n{out}"));
        assert!(line.contains("planned around the conveyor"), "{line}");
        // No blend is dropped silently: the carrying blend through the pick approach is
        // not tried, and the report says why.
        let blend = format!(
            "WARN  blend pick -> bin:{bin}/drop (through pick/approach): not tried: the move pick/approach -> bin:{bin}/drop is planned around what blocks the straight move"
        );
        assert!(out.contains(&blend), "{blend}\nnot in\n{out}");
    }
    let out = check("rail_no_detour.toml");
    let fails = fail_lines(&out);
    let transfers: Vec<_> = fails
        .iter()
        .filter(|l| {
            l.contains("carrying the part") && l.contains("the carried part hits the conveyor")
        })
        .collect();
    assert_eq!(transfers.len(), 3, "{out}");
}

#[test]
fn issue_20_a_deep_tote_takes_the_carried_cube_over_its_rim_or_fails_naming_the_rim() {
    let out = check("tote.toml");
    assert!(fail_lines(&out).is_empty(), "{out}");
    assert!(
        out.contains("bin 'red': at the drop pose the hanging part is 590 mm above the floor (10 mm inside the walls)"),
        "{out}"
    );
    let out = check("tote_no_detour.toml");
    let fails = fail_lines(&out);
    assert!(
        fails.iter().any(
            |l| l.contains("move pick/approach -> bin:red/drop: carrying the part")
                && l.contains("tcp tip with the carried part hits bin 'red'")
        ),
        "{out}"
    );
    // Every failure is the red tote in the way (the blue moves pass over it too).
    assert!(fails.iter().all(|l| l.contains("red")), "{out}");
}
