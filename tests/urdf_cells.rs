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

fn kr6_dirs() -> String {
    format!(
        "package_dirs = [{:?}]",
        repo("tests/data/robots").display().to_string()
    )
}

/// `text` without its `<visual>…</visual>` elements.
fn without_visuals(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("<visual>") {
        out.push_str(&rest[..start]);
        let end = rest[start..].find("</visual>").expect("a closed <visual>");
        rest = &rest[start + end + "</visual>".len()..];
    }
    out.push_str(rest);
    out
}

#[test]
fn view_draws_a_urdf_arms_visuals_under_their_links_frames_and_nothing_checked_changes() {
    use std::collections::BTreeMap;

    use celldesign::kinematics::chain_frames;
    use celldesign::robot_desc::{LoadOptions, load_urdf};

    use crate::visual::Loaded;

    let dir = tempfile::tempdir().unwrap();
    let urdf = repo("tests/data/robots/kr6_r700.urdf");
    let cell_path = default_cell_with_urdf(dir.path(), &urdf, &kr6_dirs());
    let o = crate::cli::run_in(
        dir.path(),
        &["view", "--cell", "cell.toml", "--out", "kr6.glb"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stdout(&o).contains("note"), "{}", stdout(&o));
    let loaded = Loaded::read(&dir.path().join("kr6.glb"));

    // Each visual is a node named by its link, under the frame of the link's body, with
    // a material of that name; the two STL meshes (binary on the base, ASCII on the
    // flange) keep their 12 triangles.
    let expected = [
        ("base_link", "robot base", Some(12)),
        ("link_1", "frame 1", None),
        ("link_2", "frame 2", Some(12)),
        ("link_3", "frame 3", None),
        ("link_6", "flange", Some(12)),
    ];
    let visual_nodes: Vec<String> = loaded
        .names()
        .into_iter()
        .filter(|n| n.starts_with("visual/"))
        .collect();
    assert_eq!(visual_nodes.len(), expected.len(), "{visual_nodes:?}");
    for (link, parent, triangles) in expected {
        let name = format!("visual/{link}");
        assert_eq!(loaded.parent_name(&name).as_deref(), Some(parent), "{name}");
        let mesh = loaded.node(&name).mesh().unwrap();
        let prim = mesh.primitives().next().unwrap();
        assert_eq!(prim.material().name(), Some(name.as_str()));
        let count = prim.indices().unwrap().count() / 3;
        match triangles {
            Some(n) => assert_eq!(count, n, "{name}"),
            None => assert!(count > 0, "{name}"),
        }
    }
    // The collision pieces are still drawn beside them.
    let cell = celldesign::robot_desc::load_cell_file(&cell_path).unwrap();
    let names = loaded.names();
    for (piece, _) in crate::visual::link_nodes(&cell) {
        assert!(
            names.contains(&piece),
            "no collision node `{piece}` in {names:?}"
        );
    }

    // Each visual node sits where the URDF puts it: composed from the file's nodes
    // (DH frames) against the URDF chain's own FK at the home pose.
    let options = LoadOptions {
        package_dirs: vec![repo("tests/data/robots")],
        ..LoadOptions::default()
    };
    let desc = load_urdf(&urdf, &options).unwrap();
    let frames = chain_frames(&desc.chain, &cell.targets.home);
    let mut worst_m: f64 = 0.0;
    for (b, body) in desc.bodies.iter().enumerate() {
        let base_from_body = if b == 0 {
            celldesign::math::Iso3::identity()
        } else {
            frames.base_from_joint[b - 1]
        };
        for v in &body.visuals {
            let want = cell.robot.world_from_base * base_from_body * v.body_from_geometry;
            let got = loaded.world_from_node(&format!("visual/{}", v.link), &BTreeMap::new());
            for p in [
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ] {
                let p = nalgebra::Point3::from(p);
                worst_m = worst_m.max((got * p - want * p).norm());
            }
        }
    }
    assert!(worst_m < 1e-5, "visual poses off by {worst_m:e} m");

    // Everything the checks read is the same as for the URDF without its visuals.
    let bare = dir.path().join("bare.urdf");
    let text = std::fs::read_to_string(&urdf).unwrap();
    let stripped = without_visuals(&text);
    assert!(stripped.len() < text.len() && !stripped.contains("<visual"));
    std::fs::write(&bare, stripped).unwrap();
    let bare_cell = celldesign::robot_desc::load_cell_file(&default_cell_with_urdf(
        dir.path(),
        &bare,
        &kr6_dirs(),
    ))
    .unwrap();
    let (mut a, b) = (cell.clone(), bare_cell);
    let celldesign::model::RobotSource::Urdf(arm) = &mut a.robot.source else {
        panic!("a URDF cell");
    };
    assert_eq!(arm.visuals.len(), expected.len());
    let arm = std::sync::Arc::make_mut(arm);
    arm.visuals.clear();
    arm.file = bare.clone();
    assert_eq!(a, b, "the cell model changes with the URDF's visuals");
}

#[test]
fn a_visual_that_cannot_be_drawn_is_a_note_and_the_rest_is_drawn() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("tests/data/robots/kr6_r700.urdf")).unwrap();
    let extra = [
        (
            "link_4",
            r#"<visual><geometry><mesh filename="package://kr6_description/meshes/visual/link_4.dae"/></geometry></visual>"#,
        ),
        (
            "link_5",
            r#"<visual><geometry><cone radius="0.1"/></geometry></visual>"#,
        ),
        (
            "tool0",
            r#"<visual><geometry><mesh filename="meshes/gone.stl"/></geometry></visual>"#,
        ),
    ];
    let mut edited = text.clone();
    for (link, visual) in extra {
        let open = format!("<link name=\"{link}\">");
        let empty = format!("<link name=\"{link}\"/>");
        edited = if edited.contains(&open) {
            edited.replacen(&open, &format!("{open}\n    {visual}"), 1)
        } else {
            edited.replacen(&empty, &format!("{open}\n    {visual}\n  </link>"), 1)
        };
    }
    assert_eq!(edited.matches("<visual>").count(), 8, "{edited}");
    let urdf = dir.path().join("kr6_dae.urdf");
    std::fs::write(&urdf, edited).unwrap();
    let cell = default_cell_with_urdf(dir.path(), &urdf, &kr6_dirs());
    let o = run(&["check", cell.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = crate::cli::run_in(
        dir.path(),
        &["view", "--cell", "cell.toml", "--out", "a.glb"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    let notes: Vec<&str> = out.lines().filter(|l| l.starts_with("note: ")).collect();
    assert_eq!(notes.len(), 3, "{out}");
    assert!(
        notes[0].starts_with(
            "note: visual/link_4 not drawn: `package://kr6_description/meshes/visual/link_4.dae`"
        ) && notes[0].ends_with("is not STL: only STL visual meshes are drawn"),
        "{out}"
    );
    assert!(
        notes[1].starts_with("note: visual/link_5 not drawn: ") && notes[1].contains("cone"),
        "{out}"
    );
    assert!(
        notes[2].starts_with("note: visual/tool0 not drawn: ")
            && notes[2].contains("gone.stl cannot be read"),
        "{out}"
    );
    let loaded = crate::visual::Loaded::read(&dir.path().join("a.glb"));
    let names = loaded.names();
    for drawn in ["visual/base_link", "visual/link_2", "visual/link_6"] {
        assert!(names.iter().any(|n| n == drawn), "{drawn} not in {names:?}");
    }
    for skipped in ["visual/link_4", "visual/link_5", "visual/tool0"] {
        assert!(
            !names.iter().any(|n| n == skipped),
            "{skipped} in {names:?}"
        );
    }
}
