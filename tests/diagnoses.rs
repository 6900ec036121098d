//! Issue 14, "diagnoses that lead to the fix": joint-limit findings name the target,
//! the joint, the angle needed and the limit; `ik` words an out-of-reach pose; a fixture
//! inside another fails the layout (two obstacles overlapping are a note since issue
//! 20: one welded fixture). Each test builds the cell with the situation from
//! cells/default.toml.

use crate::cli::{default_toml, run_in, stdout};

/// The default cell with each `(from, to)` text replaced (each `from` must occur).
fn edited(edits: &[(&str, &str)]) -> String {
    let mut text = default_toml();
    for (from, to) in edits {
        assert!(text.contains(from), "`{from}` not in cells/default.toml");
        text = text.replacen(from, to, 1);
    }
    text
}

/// The default cell without its `[targets.seeds]` table.
fn without_seeds(text: &str) -> String {
    let start = text.find("[targets.seeds]").expect("a seeds table");
    let end = start + text[start..].find("[vision]").expect("a vision table");
    format!("{}{}", &text[..start], &text[end..])
}

/// `verify --no-sim` of a cell text: exit code and stdout.
fn verify(text: &str, extra: &[&str]) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("cell.toml"), text).unwrap();
    let mut args = vec!["verify", "--no-sim"];
    args.extend_from_slice(extra);
    args.push("cell.toml");
    let o = run_in(dir.path(), &args);
    (o.status.code(), stdout(&o))
}

const LIMITS_360: &str = "lower_deg = [-360.0, -360.0, -360.0, -360.0, -360.0, -360.0]\nupper_deg = [360.0, 360.0, 360.0, 360.0, 360.0, 360.0]";

/// Joint 1 limited to ±120° and no seeds: every target is reachable on some branch,
/// but the pick (in front) and the green bin (behind) need different shoulders. The
/// branch finding names the nearest branch, the bin, the joint, the angle and the limit.
#[test]
fn issue_14_joint_limits_name_the_target_joint_angle_and_limit() {
    let text = without_seeds(&edited(&[(
        LIMITS_360,
        "lower_deg = [-120.0, -360.0, -360.0, -360.0, -360.0, -360.0]\nupper_deg = [120.0, 360.0, 360.0, 360.0, 360.0, 360.0]",
    )]));
    let (code, out) = verify(&text, &[]);
    assert_eq!(code, Some(1), "{out}");
    let branch = out
        .lines()
        .find(|l| l.contains("no single IK branch serves"))
        .unwrap_or_else(|| panic!("no branch finding in\n{out}"));
    assert!(branch.contains("the nearest, branch "), "{branch}");
    assert!(branch.contains("bin '"), "{branch}");
    assert!(branch.contains("needs joint 1 at "), "{branch}");
    // The angle is wrapped: the equivalent nearest ±120°, never beyond ±180° + 120°.
    let at = branch.split("needs joint 1 at ").nth(1).unwrap();
    let deg: f64 = at.split('°').next().unwrap().parse().unwrap();
    assert!(deg.abs() > 120.0 && deg.abs() <= 300.0, "{deg} in {branch}");
    assert!(
        branch.contains("past its upper limit 120.0°")
            || branch.contains("past its lower limit -120.0°"),
        "{branch}"
    );
}

/// Joint 1 limited to 80°…100° (home at 90°): every target but home has all its IK
/// solutions outside the limits; each finding names the nearest solution's branch, the
/// joint, the angle it needs and the limit it passes.
#[test]
fn issue_14_a_target_outside_the_limits_names_the_nearest_solution() {
    let text = without_seeds(&edited(&[(
        LIMITS_360,
        "lower_deg = [80.0, -360.0, -360.0, -360.0, -360.0, -360.0]\nupper_deg = [100.0, 360.0, 360.0, 360.0, 360.0, 360.0]",
    )]));
    let (code, out) = verify(&text, &["--no-fix"]);
    assert_eq!(code, Some(1), "{out}");
    let drop = out
        .lines()
        .find(|l| l.contains("bin 'blue': drop pose unreachable within the joint limits"))
        .unwrap_or_else(|| panic!("no blue drop finding in\n{out}"));
    assert!(
        drop.contains("IK solutions needs a joint outside its limits; the nearest, on branch "),
        "{drop}"
    );
    // The blue bin is at +90° azimuth; the nearest solution needs joint 1 just past 100°.
    let at = drop.split("needs joint 1 at ").nth(1).unwrap();
    let deg: f64 = at.split('°').next().unwrap().parse().unwrap();
    assert!(deg > 100.0 && deg < 110.0, "{drop}");
    assert!(drop.contains("past its upper limit 100.0°"), "{drop}");
    // The green bin (behind, −90° from the limits' side) wraps to the nearer equivalent.
    let green = out
        .lines()
        .find(|l| l.contains("bin 'green': drop pose unreachable within the joint limits"))
        .unwrap();
    let at = green.split("needs joint 1 at ").nth(1).unwrap();
    let deg: f64 = at.split('°').next().unwrap().parse().unwrap();
    assert!((-180.0..=180.0).contains(&deg), "{green}");
}

/// `ik` on a pose out of reach words the cause (no Debug name), and the JSON gives a
/// stable snake_case name.
#[test]
fn issue_14_ik_out_of_reach_is_worded() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &["ik", "--pose", "3", "0", "0.5", "0", "0", "0"],
    );
    assert_eq!(o.status.code(), Some(1));
    let out = stdout(&o);
    assert!(
        out.contains("(the wrist is beyond the arm's reach)"),
        "{out}"
    );
    assert!(!out.contains("BeyondArmReach"), "{out}");
    let o = run_in(
        dir.path(),
        &[
            "ik", "--pose", "3", "0", "0.5", "0", "0", "0", "--format", "json",
        ],
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["unreachable"]["cause"], "beyond_arm_reach", "{v}");
}

/// An obstacle that enters a gantry post is a layout note naming both and the depth in
/// millimetres, not a failure (a beam resting on posts is one welded fixture); one
/// standing against it (touching, as a fence panel against a post) gets no note.
#[test]
fn issue_20_overlapping_obstacles_are_a_note_and_touching_ones_say_nothing() {
    // The left post spans x −0.975…−0.925, y −0.825…−0.775, z 0…1.25.
    let fence = |x: f64| {
        format!(
            "[[obstacles]]\nid = \"fence\"\nshape = \"box\"\nposition = [{x}, -0.8, 0.3]\nsize = [0.1, 0.05, 0.6]\n\n[targets]"
        )
    };
    let into = edited(&[("[targets]", &fence(-1.0))]);
    let (code, out) = verify(&into, &[]);
    assert_eq!(code, Some(0), "{out}");
    assert!(
        out.lines().any(|l| l.contains("WARN")
            && l.contains("overlap (25 mm deep)")
            && l.contains("obstacle 'fence'")
            && l.contains("obstacle 'gantry_post_left'")
            && l.contains("welded")),
        "{out}"
    );
    assert!(!out.contains("0.000 m"), "{out}");
    // Touching: the fence's face at x = −0.975 meets the post's.
    let touching = edited(&[("[targets]", &fence(-1.025))]);
    let (_, out) = verify(&touching, &[]);
    assert!(
        !out.lines()
            .any(|l| l.contains("WARN") && l.contains("fence")),
        "{out}"
    );
    // The touch is worded, never as a zero gap in metres.
    assert!(!out.contains("0.000 m"), "{out}");
}

/// The red bin moved out of reach (its drop TCP 1.6 m out); the cell's seed for it stays.
const RED_FAR: (&str, &str) = ("position = [0.9, 0.0, 0.0]", "position = [1.6, 0.0, 0.0]");

/// A fence panel standing in the conveyor's belt beam (x ±0.15 m) beyond the pick: a
/// layout failure that has nothing to do with the red bin.
const FENCE_IN_POST: (&str, &str) = (
    "[targets]",
    "[[obstacles]]\nid = \"fence\"\nshape = \"box\"\nposition = [0.0, -1.2, 0.3]\nsize = [0.1, 0.05, 0.6]\n\n[targets]",
);

/// A bin out of reach: the reach failure is listed first, and the seed that stops on a
/// local minimum, the branch and the cycle follow from it, in the text and in the JSON.
#[test]
fn issue_14_causes_are_listed_before_their_consequences() {
    let text = edited(&[RED_FAR]);
    let (code, out) = verify(&text, &["--no-fix"]);
    assert_eq!(code, Some(1), "{out}");
    let fail_lines: Vec<&str> = out
        .lines()
        .filter(|l| l.trim_start().starts_with("FAIL "))
        .collect();
    let checks_at = out.lines().position(|l| l.trim() == "checks").unwrap();
    let first = out
        .lines()
        .skip(checks_at + 1)
        .find(|l| l.contains("FAIL"))
        .unwrap();
    assert!(
        first.contains("bin 'red'") && first.contains("unreachable"),
        "{out}"
    );
    let pos = |needle: &str| {
        out.lines()
            .position(|l| l.contains(needle))
            .unwrap_or_else(|| panic!("`{needle}` not in\n{out}"))
    };
    let reach = pos("bin 'red': drop pose unreachable");
    let seed = pos("seed 'red'");
    assert!(reach < seed, "{out}");
    assert!(
        out.lines()
            .nth(seed + 1)
            .unwrap()
            .contains("follows from: reach:bin:red/drop (above)"),
        "{out}"
    );
    assert!(fail_lines.len() >= 3, "{out}");

    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("cell.toml"), &text).unwrap();
    let o = run_in(
        dir.path(),
        &[
            "verify",
            "--no-sim",
            "--no-fix",
            "--format",
            "json",
            "cell.toml",
        ],
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["schema"], "celldesign.verify/3");
    let findings = v["cells"][0]["findings"].as_array().unwrap();
    let seed = findings
        .iter()
        .find(|f| f["subject"] == "seed 'red'")
        .unwrap();
    assert_eq!(seed["caused_by"], "reach:bin:red/drop", "{seed}");
    // Every failure that is a cause comes before every consequence.
    let fails: Vec<&serde_json::Value> =
        findings.iter().filter(|f| f["outcome"] == "fail").collect();
    let first_consequence = fails
        .iter()
        .position(|f| !f["caused_by"].is_null())
        .unwrap();
    assert!(
        fails[first_consequence..]
            .iter()
            .all(|f| !f["caused_by"].is_null()),
        "{v}"
    );
    assert!(
        fails[..first_consequence]
            .iter()
            .any(|f| f["subject"] == "bin:red/drop")
    );
}

/// Two independent failures (the red bin out of reach, a fence in a gantry post): each
/// gets its own fix, and each fix, applied to the cell, clears the findings it is for
/// and adds no failure.
#[test]
fn issue_14_each_failure_gets_a_fix_that_reverifies_when_applied() {
    use celldesign::verify::{
        CaseName, FixGoal, Fixture, Outcome, VerifyOptions, search_fix, verify_cell,
    };
    use std::collections::BTreeSet;
    let text = edited(&[RED_FAR, FENCE_IN_POST]);
    let cell = celldesign::spec::parse_cell(&text, "two-failures.toml", None).unwrap();
    let opts = VerifyOptions {
        simulation: celldesign::verify::SimSetting::SKIP,
        suggest_fixes: true,
    };
    let report = verify_cell(&cell, "two-failures.toml", &opts).unwrap();
    let failing: BTreeSet<CaseName> = report
        .findings
        .iter()
        .filter(|f| f.outcome == Outcome::Fail)
        .map(|f| f.case_name())
        .collect();
    let fix_of = |subject: &str| {
        let f = report
            .findings
            .iter()
            .find(|f| f.subject.to_string() == subject)
            .unwrap();
        f.fix
            .clone()
            .unwrap_or_else(|| panic!("no fix for {subject}"))
    };
    let red = fix_of("bin:red/drop");
    assert!(
        red.starts_with("moving bin 'red' ") && red.contains("fixes this"),
        "{red}"
    );
    let fence = report
        .findings
        .iter()
        .find(|f| f.outcome == Outcome::Fail && f.subject.to_string().contains("obstacle:fence"))
        .unwrap();
    let fence_fix = fence.fix.clone().unwrap();
    assert!(fence_fix.contains("fixes this"), "{fence_fix}");
    assert!(!fence_fix.contains("no move of"), "{fence_fix}");

    // Apply each fix: the findings it is for pass on the moved cell, nothing new fails.
    let fence_i = cell.obstacles.iter().position(|o| o.id == "fence").unwrap();
    for (fixture, ids) in [
        (
            Fixture::Bin(0),
            vec![
                "reach:bin:red/drop".to_string(),
                "reach:bin:red/approach".to_string(),
            ],
        ),
        (
            Fixture::Obstacle(fence_i),
            vec![fence.case_name().to_string()],
        ),
    ] {
        let targets: BTreeSet<CaseName> = report
            .findings
            .iter()
            .filter(|f| f.outcome == Outcome::Fail && f.fixture == Some(fixture))
            .map(|f| f.case_name())
            .collect();
        for id in &ids {
            assert!(
                targets.iter().any(|t| t.to_string() == *id),
                "{id} not among {targets:?}"
            );
        }
        let fix = search_fix(
            &cell,
            &FixGoal::new(targets.clone(), &failing, 120.0),
            fixture,
        )
        .unwrap_or_else(|| panic!("no fix for {fixture:?}"));
        let moved = fixture.moved(&cell, fix.dx_m, fix.dy_m);
        let after = verify_cell(
            &moved,
            "moved",
            &VerifyOptions {
                suggest_fixes: false,
                ..opts
            },
        )
        .unwrap();
        for f in after.findings.iter().filter(|f| f.outcome == Outcome::Fail) {
            let id = f.case_name();
            assert!(
                !targets.contains(&id),
                "{fixture:?} fix leaves {id}: {}",
                f.message
            );
            assert!(
                failing.contains(&id),
                "{fixture:?} fix adds {id}: {}",
                f.message
            );
        }
    }
}

/// A candidate fix that moves the fence out of the belt into a gantry post is refused
/// (a fix never pushes a fixture into anything: the new obstacle–obstacle overlap note
/// counts against it), one that moves it clear is accepted.
#[test]
fn issue_14_a_fix_into_another_obstacle_is_refused() {
    use celldesign::verify::{CaseName, FixGoal, Fixture, Outcome, evaluate, reverify};
    use std::collections::BTreeSet;
    let cell = celldesign::spec::parse_cell(&edited(&[FENCE_IN_POST]), "fence.toml", None).unwrap();
    let ev = evaluate(&cell, false).unwrap();
    let failing: BTreeSet<CaseName> = ev
        .findings
        .iter()
        .filter(|f| f.outcome == Outcome::Fail)
        .map(|f| f.case_name())
        .collect();
    assert_eq!(failing.len(), 1, "{failing:?}");
    let fence = Fixture::Obstacle(cell.obstacles.iter().position(|o| o.id == "fence").unwrap());
    let goal = FixGoal::new(failing.clone(), &failing, 120.0);
    // (+0.95, +0.4) puts the fence (centre (0, −1.2)) at (0.95, −0.8): into the right
    // post, clear of the belt.
    assert_eq!(reverify(&cell, &goal, fence, 0.95, 0.4), None);
    // 0.3 m sideways (−x) clears the belt and touches nothing.
    let fix = reverify(&cell, &goal, fence, -0.3, 0.0).expect("clear of the belt");
    assert!(fix.remaining.is_empty(), "{:?}", fix.remaining);
}
