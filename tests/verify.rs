//! `celldesign verify`: the real binary on the default cell and on the broken cells in
//! tests/data/verify/ (each states its expected exit code and key phrase in its header).

use std::path::Path;

use crate::cli::{repo, run, run_in, stderr, stdout};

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

fn broken(file: &str) -> String {
    let path = repo(&format!("tests/data/verify/{file}"));
    let (code, phrase) = expectation(&path);
    let o = run(&["verify", "--no-sim", path.to_str().unwrap()]);
    let all = format!("{}{}", stdout(&o), stderr(&o));
    assert_eq!(o.status.code(), Some(code), "{file}:\n{all}");
    assert!(all.contains(&phrase), "{file}: `{phrase}` not in:\n{all}");
    assert!(!all.contains("panicked"), "{all}");
    all
}

#[test]
fn verify_bin_out_of_reach_says_how_far_and_how_to_fix_it() {
    let out = broken("bin_out_of_reach.toml");
    assert!(out.contains("bin 'red': drop pose unreachable"), "{out}");
    assert!(out.contains("the TCP is 1.78 m from the shoulder"), "{out}");
    assert!(out.contains("out by 0.547 m"), "{out}");
    assert!(out.contains("moving bin 'red'"), "{out}");
    assert!(out.contains("toward the robot fixes this"), "{out}");
}

#[test]
fn verify_bin_overlapping_the_conveyor_fails_the_layout() {
    let out = broken("bin_on_conveyor.toml");
    assert!(out.contains("bin 'blue' overlaps the conveyor"), "{out}");
    assert!(out.contains("fix: moving bin 'blue'"), "{out}");
}

#[test]
fn verify_obstacle_in_the_path_fails_the_motion_not_the_targets() {
    let out = broken("obstacle_in_path.toml");
    assert!(out.contains("hits obstacle 'pillar'"), "{out}");
    assert!(out.contains("fix: moving obstacle 'pillar'"), "{out}");
    // The endpoints are fine: every target row passes.
    assert!(!out.contains("unreachable"), "{out}");
    assert!(!out.contains("blocked"), "{out}");
}

#[test]
fn verify_camera_mount_in_the_arms_way_names_it_and_moves_it() {
    let out = broken("camera_mount_in_way.toml");
    assert!(out.contains("pick pose blocked"), "{out}");
    assert!(out.contains("fix: moving the camera mount"), "{out}");
}

/// Issue 20 item 7: a throughput the arm limits names its slowest cycle and gets a
/// re-verified move of that colour's bin; moved so, the cell passes its static checks.
#[test]
fn issue_20_a_throughput_the_arm_limits_is_fixed_by_moving_the_slowest_bin() {
    let out = broken("throughput_arm.toml");
    assert!(out.contains("set by the arm; required 14.5/min"), "{out}");
    assert!(out.contains("(blue cycle 5.19 s)"), "{out}");
    let line = out
        .lines()
        .find(|l| l.contains("fix: moving bin 'blue'"))
        .unwrap_or_else(|| panic!("{out}"));
    assert!(line.ends_with("fixes this"), "{line}");
}

/// Issue 20 item 7: a throughput the producer limits says no fixture move changes it
/// and what producer interval meets the requirement; no search runs.
#[test]
fn issue_20_a_throughput_the_producer_limits_names_the_producers_rate() {
    let out = broken("throughput_producer.toml");
    assert!(
        out.contains("set by the producer; required 14.5/min"),
        "{out}"
    );
    assert!(out.contains("no fixture move changes it"), "{out}");
    assert!(!out.contains("fix: moving"), "{out}");
}

/// Issue 20 item 7: the move into a drop whose release fails (the hanging part ends in
/// the tray's floor) follows from the release, and no floor-plane move is searched for
/// it: the release's own fix is the fix.
#[test]
fn issue_20_a_move_into_a_drop_the_release_fails_follows_from_it_and_starts_no_search() {
    let path = repo("tests/data/part/tray_low_drop.toml");
    let o = run(&["verify", "--no-sim", path.to_str().unwrap()]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(out.contains("fix: raise drop_height by 30 mm"), "{out}");
    assert!(
        out.contains("follows from: release:bin:red (above)"),
        "{out}"
    );
    assert!(!out.contains("fix: moving"), "{out}");
    assert!(!out.contains("fix: no single-fixture move"), "{out}");
}

/// Issue 20 item 7: a fix search that finds nothing says what it tried (how many
/// moves, how far, and the cut planning budget when it is below the cell's), never
/// that no move exists.
#[test]
fn issue_20_a_fix_search_that_finds_nothing_says_what_it_tried() {
    let path = repo("tests/data/part/rail_no_detour.toml");
    let o = run(&["verify", "--no-sim", path.to_str().unwrap()]);
    let out = stdout(&o);
    assert!(
        out.contains("no move of the conveyor among the 306 moves tried up to 1.5 m"),
        "{out}"
    );
    assert!(out.contains("nor does any robot-base move tried"), "{out}");
    assert!(!out.contains("no translation"), "{out}");
}

#[test]
fn verify_matlab_seeds_converge_to_the_wrong_branch_and_a_local_minimum() {
    let out = broken("matlab_seeds.toml");
    assert!(
        out.contains("seed 'blue' converges to the wrong branch"),
        "{out}"
    );
    assert!(
        out.contains("seed 'green' lands on a local minimum"),
        "{out}"
    );
    assert!(out.contains("land on different branches"), "{out}");
}

#[test]
fn verify_invalid_toml_is_exit_2_with_line_and_column() {
    let out = broken("invalid_toml.toml");
    assert!(out.contains("invalid_toml.toml:26:10"), "{out}");
}

#[test]
fn verify_every_broken_cell_states_its_expectation() {
    let mut n = 0;
    for e in std::fs::read_dir(repo("tests/data/verify")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let (code, phrase) = expectation(&p);
            assert!((1..=2).contains(&code) && !phrase.is_empty());
            n += 1;
        }
    }
    assert_eq!(n, 9);
}

#[test]
fn verify_default_cell_passes_with_the_simulation() {
    let o = run(&["verify", repo("cells/default.toml").to_str().unwrap()]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{}", stderr(&o));
    assert!(out.contains("result  PASS"), "{out}");
    assert!(out.contains("120 s simulated"), "{out}");
    assert!(!out.contains("FAIL"), "{out}");
}

#[test]
fn verify_without_argument_checks_the_built_in_cell_and_no_sim_is_skipped_not_passed() {
    let o = run(&["verify", "--no-sim"]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{}", stderr(&o));
    assert!(out.contains("<built-in default cell>"), "{out}");
    assert!(out.contains("SKIP  skipped: simulation not run"), "{out}");
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = run(args);
    assert!(o.status.code().is_some_and(|c| c <= 1), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("verify --format json prints JSON")
}

const MARGINS: [&str; 13] = [
    "reach_slack_m",
    "joint_slack_rad",
    "joint_slack_joint",
    "clearance_m",
    "clearance_pair",
    "self_clearance_m",
    "self_clearance_pair",
    "manipulability",
    "singularity_wrist",
    "singularity_elbow",
    "singularity_shoulder_m",
    "singularity",
    "singularity_binding",
];

#[test]
fn verify_json_has_every_margin_of_every_target() {
    let v = json(&["verify", "--no-sim", "--format", "json"]);
    assert_eq!(v["schema"], "celldesign.verify/3");
    assert_eq!(v["outcome"], "pass");
    let c = &v["cells"][0];
    let ids: Vec<&str> = c["targets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["id"].as_str().unwrap())
        .collect();
    assert_eq!(
        ids,
        [
            "home",
            "pick/approach",
            "pick",
            "bin:red/approach",
            "bin:red/drop",
            "bin:blue/approach",
            "bin:blue/drop",
            "bin:green/approach",
            "bin:green/drop"
        ]
    );
    for t in c["targets"].as_array().unwrap() {
        for k in MARGINS {
            assert!(!t["margins"][k].is_null(), "{} {k}", t["id"]);
        }
        // Reach slack is within the UR10's annulus: |a2|+|a3| = 1.1843 m.
        let r = t["margins"]["reach_slack_m"].as_f64().unwrap();
        assert!(r > 0.02 && r < 0.6, "{} {r}", t["id"]);
    }
    assert_eq!(c["targets"][2]["samples"], 9);
    // Moves: home → pick approach, 2 at the pick, 2 per bin (transfer to the drop and
    // back to the pick approach).
    let moves = c["moves"].as_array().unwrap();
    assert_eq!(moves.len(), 3 + 2 * 3);
    for m in moves {
        assert!(m["step_bound_m"].as_f64().unwrap() <= 0.01 + 1e-12);
        assert!(m["min_clearance_m"].as_f64().unwrap() > 0.01);
        assert!((1..=6).contains(&m["slowest_joint"].as_u64().unwrap()));
    }
    let bound = c["throughput_bound_per_min"].as_f64().unwrap();
    let cycles = c["cycles"].as_array().unwrap();
    let mean_s = cycles
        .iter()
        .map(|c| c["cycle_s"].as_f64().unwrap())
        .sum::<f64>()
        / cycles.len() as f64;
    let arm = c["arm_bound_per_min"].as_f64().unwrap();
    let producer = c["producer_rate_per_min"].as_f64().unwrap();
    assert!((arm - 60.0 / mean_s).abs() < 1e-9);
    assert_eq!(bound, arm.min(producer));
    assert!(bound >= 10.0, "{bound}");
    // Blended through the pick approach: faster than stopping there.
    for c in cycles {
        assert_eq!(c["blended"], true, "{c}");
        assert!(c["cycle_s"].as_f64().unwrap() < c["stop_and_go_s"].as_f64().unwrap());
    }
    // A broken cell keeps every key, null where not computed.
    let v = json(&[
        "verify",
        "--no-sim",
        "--no-fix",
        "--format",
        "json",
        repo("tests/data/verify/bin_out_of_reach.toml")
            .to_str()
            .unwrap(),
    ]);
    assert_eq!(v["outcome"], "fail");
    let drop = v["cells"][0]["targets"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["id"] == "bin:red/drop")
        .unwrap()
        .clone();
    assert_eq!(drop["reachable"], false);
    assert!(drop["margins"]["reach_slack_m"].as_f64().unwrap() < -0.5);
    for k in MARGINS {
        assert!(drop["margins"].get(k).is_some(), "{k}");
    }
}

/// A minimal XML well-formedness check: balanced tags, quoted attributes, no stray `<`
/// or `&` in text. Returns the element names in document order.
fn xml_elements(xml: &str) -> Vec<String> {
    let body = xml
        .strip_prefix("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n")
        .expect("XML declaration");
    let mut stack: Vec<String> = Vec::new();
    let mut names = Vec::new();
    let mut rest = body;
    while let Some(i) = rest.find('<') {
        let text = &rest[..i];
        for (k, _) in text.match_indices('&') {
            let t = &text[k..];
            assert!(
                ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
                    .iter()
                    .any(|e| t.starts_with(e)),
                "bad entity in {text}"
            );
        }
        let j = rest[i..].find('>').expect("tag closes") + i;
        let tag = &rest[i + 1..j];
        assert!(!tag.contains('<'), "{tag}");
        assert_eq!(tag.matches('"').count() % 2, 0, "{tag}");
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(name), "unbalanced </{name}>");
        } else {
            let name = tag
                .trim_end_matches('/')
                .split_whitespace()
                .next()
                .unwrap()
                .to_string();
            names.push(name.clone());
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
        rest = &rest[j + 1..];
    }
    assert!(stack.is_empty(), "unclosed: {stack:?}");
    assert!(rest.trim().is_empty());
    names
}

#[test]
fn verify_junit_is_valid_xml_with_one_testcase_per_check() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("afile"), "a file, not a directory").unwrap();
    let cell = repo("tests/data/verify/obstacle_in_path.toml");
    let o = run_in(
        dir.path(),
        &[
            "verify",
            "--no-sim",
            "--no-fix",
            "--format",
            "json",
            "--junit",
            "afile/report.xml",
            cell.to_str().unwrap(),
        ],
    );
    // The directory cannot be created (a file is in the way): an error, exit 2.
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = run_in(
        dir.path(),
        &[
            "verify",
            "--no-sim",
            "--no-fix",
            "--format",
            "json",
            "--junit",
            "report.xml",
            cell.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let findings = v["cells"][0]["findings"].as_array().unwrap();
    let fails = findings.iter().filter(|f| f["outcome"] == "fail").count();
    let xml = std::fs::read_to_string(dir.path().join("report.xml")).unwrap();
    let names = xml_elements(&xml);
    assert_eq!(
        names.iter().filter(|n| *n == "testcase").count(),
        findings.len()
    );
    assert_eq!(names.iter().filter(|n| *n == "failure").count(), fails);
    assert!(fails >= 1);
    assert!(xml.contains(&format!("failures=\"{fails}\"")), "{xml}");
    assert!(xml.contains("hits obstacle &apos;pillar&apos;"), "{xml}");
    // Each case's classname is the cell file, so two copies of a cell do not collide.
    let classname = format!("classname=\"{}\"", cell.display());
    assert_eq!(xml.matches(&classname).count(), findings.len(), "{xml}");
}

#[test]
fn verify_baseline_detects_a_margin_regression() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(dir.path(), &["verify", "--no-sim", "--format", "json"]);
    assert_eq!(o.status.code(), Some(0));
    std::fs::write(dir.path().join("base.json"), &o.stdout).unwrap();
    // The same cell against its own report: no regression.
    let o = run_in(
        dir.path(),
        &["verify", "--no-sim", "--baseline", "base.json"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    assert!(stdout(&o).contains("no margin got worse than the baseline"));
    // The red bin 0.03 m farther out: still passing on its own, but its reach slack
    // drops by more than 10 % and 5 mm.
    let text = crate::cli::default_toml().replacen(
        "position = [0.9, 0.0, 0.0]",
        "position = [0.93, 0.0, 0.0]",
        1,
    );
    std::fs::write(dir.path().join("moved.toml"), text).unwrap();
    let o = run_in(dir.path(), &["verify", "--no-sim", "moved.toml"]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    let o = run_in(
        dir.path(),
        &[
            "verify",
            "--no-sim",
            "--no-fix",
            "moved.toml",
            "--baseline",
            "base.json",
        ],
    );
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(
        out.contains("bin:red/drop: reach_slack_m got worse than the baseline"),
        "{out}"
    );
}

#[test]
fn verify_several_cells_each_get_a_section_and_the_worst_exit_code() {
    let good = repo("cells/default.toml");
    let bad = repo("tests/data/verify/bin_on_conveyor.toml");
    let invalid = repo("tests/data/verify/invalid_toml.toml");
    let (g, b, i) = (
        good.to_str().unwrap(),
        bad.to_str().unwrap(),
        invalid.to_str().unwrap(),
    );
    let o = run(&["verify", "--no-sim", "--no-fix", g, b]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(out.contains("cell `seed-ur10`") && out.contains("cell `bin-on-conveyor`"));
    assert_eq!(out.matches("  result  ").count(), 2);
    let o = run(&["verify", "--no-sim", "--no-fix", i, g, b]);
    assert_eq!(o.status.code(), Some(2), "{}", stdout(&o));
    assert_eq!(stdout(&o).matches("  result  ").count(), 2);
    assert!(stderr(&o).contains("TOML syntax error"));
    let v = json(&["verify", "--no-sim", "--no-fix", "--format", "json", g, g]);
    assert_eq!(v["cells"].as_array().unwrap().len(), 2);
    assert_eq!(v["outcome"], "pass");
}
