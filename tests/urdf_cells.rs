//! Integration tests: URDF arms in cells (issue 21) — the built-in UR10 written as a URDF
//! (tests/data/robots/ur10_preset/, by examples/preset_urdf.rs) gives the preset's
//! reports to the byte, an ortho-parallel arm (cells/irb2400.toml) verifies on its OPW
//! closed form, an arm without one gets the numeric IK, and bad URDF cells exit 2
//! naming the file and the element.

use std::path::{Path, PathBuf};

use crate::cli::{default_toml, repo, run, stderr, stdout};

/// The default cell with its UR10 replaced by `urdf` (absolute path), in `dir`.
fn default_cell_with_urdf(dir: &Path, urdf: &Path, extra: &str) -> PathBuf {
    let text = default_toml().replace(
        "model = \"ur10\"",
        &format!("urdf = {:?}\n{extra}", urdf.display().to_string()),
    );
    assert!(text.contains("urdf ="), "the default cell names its model");
    let path = dir.join("cell.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn ur10_urdf() -> PathBuf {
    repo("tests/data/robots/ur10_preset/ur10.urdf")
}

/// A verify report of the URDF twin with its description put back to the preset's:
/// the cell file, the joint and link names, where the inertias come from.
fn as_preset(report: &str, twin: &Path) -> String {
    let names = [
        ("shoulder_pan_joint", "base"),
        ("shoulder_lift_joint", "shoulder"),
        ("elbow_joint", "elbow"),
        ("wrist_1_joint", "wrist 1"),
        ("wrist_2_joint", "wrist 2"),
        ("wrist_3_joint", "wrist 3"),
        ("the URDF's <inertial> elements", "UR's published tensors"),
        ("the ur10's rated payload", "the UR10's rated payload"),
        ("base_link", "base column"),
        ("shoulder_link", "shoulder"),
        ("upper_arm_link", "upper arm"),
        ("elbow_link", "elbow"),
        ("forearm_link", "forearm"),
        ("wrist_1_link", "wrist 1"),
        ("wrist_2_link", "wrist 2"),
        ("wrist_3_link", "wrist 3"),
    ];
    let mut out = report.replace(
        &twin.display().to_string(),
        &repo("cells/default.toml").display().to_string(),
    );
    for (a, b) in names {
        out = out.replace(a, b);
    }
    out
}

#[test]
fn the_ur10_as_urdf_gives_the_presets_verify_report_to_the_byte() {
    let dir = tempfile::tempdir().unwrap();
    let twin = default_cell_with_urdf(dir.path(), &ur10_urdf(), "rated_payload = 10.0");
    let preset = repo("cells/default.toml");
    let args = |cell: &Path| {
        vec![
            "verify".to_string(),
            cell.display().to_string(),
            "--format".into(),
            "json".into(),
            "--sim-duration".into(),
            "30".into(),
        ]
    };
    let run_s = |a: Vec<String>| {
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        run(&a)
    };
    let a = run_s(args(&preset));
    let b = run_s(args(&twin));
    assert_eq!(a.status.code(), Some(0), "{}", stderr(&a));
    assert_eq!(b.status.code(), Some(0), "{}", stderr(&b));
    let (a, b) = (stdout(&a), stdout(&b));
    assert_ne!(a, b, "the twin's report names its own file and joints");
    let b = as_preset(&b, &twin);
    for (k, (la, lb)) in a.lines().zip(b.lines()).enumerate() {
        assert_eq!(la, lb, "line {}", k + 1);
    }
    assert_eq!(a.len(), b.len());
}

#[test]
fn the_ur10_as_urdf_gives_the_presets_reachability_map_to_the_byte() {
    let dir = tempfile::tempdir().unwrap();
    let twin = default_cell_with_urdf(dir.path(), &ur10_urdf(), "rated_payload = 10.0");
    let mut outputs = Vec::new();
    for (tag, cell) in [("preset", repo("cells/default.toml")), ("twin", twin)] {
        let stl = dir.path().join(format!("{tag}.stl"));
        let csv = dir.path().join(format!("{tag}.csv"));
        let o = run(&[
            "workspace",
            "--cell",
            cell.to_str().unwrap(),
            "--resolution",
            "0.15",
            "--directions",
            "8",
            "--out",
            stl.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(o.status.code(), Some(0), "{tag}: {}", stderr(&o));
        outputs.push((std::fs::read(&stl).unwrap(), std::fs::read(&csv).unwrap()));
    }
    let csv = String::from_utf8(outputs[0].1.clone()).unwrap();
    let reachable = csv.lines().skip(1).filter(|l| !l.contains(",0,")).count();
    assert!(reachable > 100, "{reachable} voxel rows");
    assert!(outputs[0].0 == outputs[1].0, "the STLs differ");
    assert!(outputs[0].1 == outputs[1].1, "the voxel CSVs differ");
}

#[test]
fn an_ortho_parallel_arm_serves_the_default_layout_on_its_closed_form() {
    let cell = repo("cells/irb2400.toml");
    let o = run(&["check", cell.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("ik        ortho-parallel with a spherical wrist (OPW)"),
        "{out}"
    );
    assert!(out.contains("robot `abb_irb2400`"), "{out}");
    let o = run(&["verify", cell.to_str().unwrap(), "--no-sim"]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(0), "{out}");
    // The OPW branches are named front/back.
    assert!(out.contains("  PASS  pick                   F-"), "{out}");
    assert!(out.contains("joint torques not checked"), "{out}");
}

#[test]
fn an_arm_without_a_closed_form_gets_the_numeric_ik_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let cell = default_cell_with_urdf(
        dir.path(),
        &repo("tests/data/robots/offset_wrist.urdf"),
        &format!(
            "package_dirs = [{:?}]",
            repo("tests/data/robots").display().to_string()
        ),
    );
    let o = run(&["check", cell.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("may be incomplete"), "{out}");
    let o = run(&[
        "ik",
        "--cell",
        cell.to_str().unwrap(),
        "--frame",
        "tcp",
        "--world",
        "--rpy",
        "--deg",
        "--pose",
        "0.45",
        "0.1",
        "0.5",
        "180",
        "0",
        "0",
    ]);
    let out = stdout(&o);
    // 0: a collision-free solution; 1: every one collides (the cell's fixtures).
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "{out}{}",
        stderr(&o)
    );
    let solutions = out.lines().filter(|l| l.starts_with(['F', 'B'])).count();
    assert!(solutions >= 2, "{out}");
    for l in out.lines().filter(|l| l.starts_with(['F', 'B'])) {
        let err: f64 = l.split_whitespace().nth(7).unwrap().parse().unwrap();
        assert!(err < 1e-9, "{l}");
    }
}

#[test]
fn bad_urdf_cells_exit_2_naming_the_file_and_what_is_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.urdf");
    let five = dir.path().join("five.urdf");
    let text = std::fs::read_to_string(repo("tests/data/robots/kr6_r700.urdf")).unwrap();
    // Joint a6 made fixed: five moving joints from the base to tool0.
    let cut = text.replacen(
        r#"<joint name="joint_a6" type="revolute">"#,
        r#"<joint name="joint_a6" type="fixed">"#,
        1,
    );
    assert_ne!(cut, text);
    std::fs::write(&five, cut).unwrap();
    let kr6_dirs = format!(
        "package_dirs = [{:?}]",
        repo("tests/data/robots").display().to_string()
    );
    let cases: Vec<(PathBuf, String, Vec<&str>)> = vec![
        (
            missing.clone(),
            String::new(),
            vec!["robot.urdf", "nope.urdf", "cannot read the URDF"],
        ),
        (
            five.clone(),
            kr6_dirs.clone(),
            vec!["robot.urdf", "five.urdf", "5"],
        ),
        (
            repo("tests/data/robots/kr6_r700.urdf"),
            format!("{kr6_dirs}\nmodel = \"ur10\""),
            vec!["robot.urdf", "both `model` and `urdf`"],
        ),
        (
            repo("tests/data/robots/kr6_r700.urdf"),
            format!("{kr6_dirs}\ntip_link = \"no_such_link\""),
            vec!["no_such_link"],
        ),
    ];
    for (urdf, extra, want) in cases {
        let cell = default_cell_with_urdf(dir.path(), &urdf, &extra);
        let o = run(&["check", cell.to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", urdf.display());
        assert!(err.contains("cell.toml:"), "{err}");
        for w in want {
            assert!(err.contains(w), "{w:?} not in: {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
    }
    // A capsule cover on a URDF arm.
    let cell = default_cell_with_urdf(
        dir.path(),
        &repo("tests/data/robots/kr6_r700.urdf"),
        &kr6_dirs,
    );
    let text = std::fs::read_to_string(&cell).unwrap() + "\n[robot.links]\nwrist_radius = 0.05\n";
    std::fs::write(&cell, text).unwrap();
    let o = run(&["check", cell.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("robot.links.wrist_radius"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("capsule cover"), "{}", stderr(&o));
    // `package_dirs` without `urdf`.
    let text = default_toml().replace(
        "model = \"ur10\"",
        "model = \"ur10\"\npackage_dirs = [\"x\"]",
    );
    let p = dir.path().join("preset.toml");
    std::fs::write(&p, text).unwrap();
    let o = run(&["check", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("robot.package_dirs"), "{}", stderr(&o));
}
