//! Integration tests: the real binary, its exit codes and messages.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the built binary with `args` in `dir`.
pub fn run_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_celldesign"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// Runs the built binary in a fresh temporary directory.
pub fn run(args: &[&str]) -> Output {
    let dir = tempfile::tempdir().unwrap();
    run_in(dir.path(), args)
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

pub fn default_toml() -> String {
    std::fs::read_to_string(repo("cells/default.toml")).unwrap()
}

/// Writes `text` as `cell.toml` in a temp dir and runs `check` on it.
fn check_text(text: &str) -> (Output, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("cell.toml"), text).unwrap();
    let o = run_in(dir.path(), &["check", "cell.toml"]);
    (o, dir)
}

fn assert_bad(text: &str, phrases: &[&str]) {
    let (o, _d) = check_text(text);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "exit code; stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for p in phrases {
        assert!(err.contains(p), "expected `{p}` in:\n{err}");
    }
}

#[test]
fn check_default_cell_without_argument_from_any_directory() {
    let o = run(&["check"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("seed-ur10"), "{out}");
    assert!(out.contains("drop point (0.900, 0.000, 0.650)"), "{out}");
    assert!(out.contains("pick TCP (0.000, -0.800, 0.405)"), "{out}");
}

#[test]
fn every_shipped_cell_is_valid() {
    for entry in std::fs::read_dir(repo("cells")).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let o = run(&["check", p.to_str().unwrap()]);
            assert_eq!(o.status.code(), Some(0), "{}: {}", p.display(), stderr(&o));
        }
    }
}

#[test]
fn toml_syntax_error_gives_line_and_column() {
    let text = default_toml().replace("[conveyor]", "[conveyor");
    let line = text
        .lines()
        .position(|l| l.starts_with("[conveyor"))
        .unwrap()
        + 1;
    assert_bad(
        &text,
        &["cell.toml:", &format!(":{line}:"), "TOML syntax error"],
    );
}

#[test]
fn unknown_key_is_rejected_with_the_nearest_valid_key() {
    let text = default_toml().replace("belt_height = 0.345", "belt_hieght = 0.345");
    assert_bad(
        &text,
        &["conveyor.belt_hieght", "did you mean `belt_height`"],
    );
    let text = default_toml().replace("rpy_deg = [0.0, 0.0, 0.0]", "rpy_degs = [0.0, 0.0, 0.0]");
    assert_bad(&text, &["robot.rpy_degs", "did you mean `rpy_deg`"]);
}

#[test]
fn wrong_type_names_the_key() {
    let text: String = default_toml()
        .lines()
        .map(|l| {
            if l.starts_with("speed = ") {
                "speed = \"fast\""
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_bad(&text, &["conveyor.speed", "invalid type"]);
}

#[test]
fn non_finite_numbers_are_rejected() {
    let text = default_toml().replace("cube_mass = 0.1", "cube_mass = nan");
    assert_bad(&text, &["producer.cube_mass", "finite"]);
    let text = default_toml().replace("position = [0.9, 0.0, 0.0]", "position = [inf, 0.0, 0.0]");
    assert_bad(&text, &["bins[0].position", "finite"]);
}

#[test]
fn negative_sizes_are_rejected_with_what_is_allowed() {
    let text = default_toml().replacen("inner_size = [0.3, 0.3]", "inner_size = [0.3, -0.3]", 2);
    assert_bad(
        &text,
        &[
            "bins[0].inner_size",
            "-0.3 m is out of range",
            "> 0 and <= 10 m",
        ],
    );
    let text = default_toml().replace("width = 0.3", "width = -0.3");
    assert_bad(&text, &["conveyor.width", "is out of range", "> 0"]);
}

#[test]
fn duplicate_ids_are_rejected() {
    let text = default_toml().replace("id = \"blue\"", "id = \"red\"");
    assert_bad(&text, &["bins[1].id", "duplicate id `red`"]);
}

#[test]
fn a_produced_colour_without_a_bin_is_rejected() {
    let mut text = default_toml();
    let start = text.find("[[bins]]\nid = \"green\"").unwrap();
    let end = text[start..].find("[[obstacles]]").unwrap() + start;
    text.replace_range(start..end, "");
    assert_bad(&text, &["producer.colors[1]", "no bin takes it"]);
}

#[test]
fn a_missing_mesh_file_is_rejected() {
    let text = default_toml()
        + "\n[[obstacles]]\nid = \"fixture\"\nshape = \"mesh\"\nposition = [0.5, 0.5, 0.0]\npath = \"meshes/nope.stl\"\n";
    assert_bad(
        &text,
        &["obstacles[2].path", "cannot open mesh", "nope.stl"],
    );
}

#[test]
fn unknown_enum_values_list_the_allowed_ones() {
    let text = default_toml().replace("model = \"ur10\"", "model = \"ur20\"");
    assert_bad(&text, &["robot.model", "ur3, ur5, ur10, ur10e"]);
    let text = default_toml().replace("gripper = \"vacuum\"", "gripper = \"magnet\"");
    assert_bad(&text, &["tool.gripper", "vacuum, rg2"]);
}

#[test]
fn an_unreadable_cell_file_is_exit_2() {
    let o = run(&["check", "does/not/exist.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("does/not/exist.toml"), "{}", stderr(&o));
}

#[test]
fn fk_batch_reproduces_the_robotics_toolbox_reference() {
    let reference = repo("tests/data/ur10_fk_rtb.csv");
    let o = run(&["fk", "--batch", reference.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    let ref_text = std::fs::read_to_string(&reference).unwrap();
    let mut rows = 0;
    for (got, want) in out.lines().skip(1).zip(ref_text.lines().skip(1)) {
        let g: Vec<f64> = got.split(',').map(|s| s.parse().unwrap()).collect();
        let w: Vec<f64> = want.split(',').map(|s| s.parse().unwrap()).collect();
        assert_eq!(g.len(), 18);
        for k in 0..18 {
            assert!(
                (g[k] - w[k]).abs() < 1e-12,
                "row {rows} col {k}: {} vs {}",
                g[k],
                w[k]
            );
        }
        rows += 1;
    }
    assert_eq!(rows, 300);
}

#[test]
fn fk_rejects_a_wrong_number_of_joints() {
    let o = run(&["fk", "0", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("expected 6 joint values"));
}

#[test]
fn ik_batch_solves_every_reference_pose_to_1e_9() {
    let reference = repo("tests/data/ur10_fk_rtb.csv");
    let o = run(&["ik", "--batch", reference.to_str().unwrap()]);
    // Exit 1 is allowed: some reference configurations put the arm through the floor,
    // so a row can have no collision-free solution.
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    let out = stdout(&o);
    let ref_rows: Vec<Vec<f64>> = std::fs::read_to_string(&reference)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let mut found = vec![false; ref_rows.len()];
    let mut solutions = 0;
    for line in out.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let row: usize = f[0].parse().unwrap();
        let q: Vec<f64> = f[2..8].iter().map(|x| x.parse().unwrap()).collect();
        let pos_err: f64 = f[8].parse().unwrap();
        let rot_err: f64 = f[9].parse().unwrap();
        assert!(
            pos_err < 1e-9 && rot_err < 1e-9,
            "row {row}: {pos_err} {rot_err}"
        );
        solutions += 1;
        // The generating configuration is among the solutions, modulo 2π.
        let same = (0..6).all(|j| {
            let d = (q[j] - ref_rows[row][j]).rem_euclid(std::f64::consts::TAU);
            d < 1e-7 || std::f64::consts::TAU - d < 1e-7
        });
        found[row] |= same;
    }
    // Up to 8 per row; fewer where the arm is near a boundary (merged branches).
    assert!(solutions >= 300, "{solutions} solutions");
    let missing: Vec<usize> = (0..found.len()).filter(|&i| !found[i]).collect();
    assert!(
        missing.is_empty(),
        "generating configuration not found for rows {missing:?}"
    );
}

#[test]
fn ik_single_pose_lists_branches_and_unreachable_is_exit_1() {
    let o = run(&[
        "ik", "--frame", "tcp", "--world", "--rpy", "--deg", "--pose", "0", "-0.8", "0.405", "180",
        "0", "90",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    for b in [
        "L-U-N", "L-U-F", "L-D-N", "L-D-F", "R-U-N", "R-U-F", "R-D-N", "R-D-F",
    ] {
        assert!(out.contains(b), "{b} missing in\n{out}");
    }
    assert!(out.contains(" ok"), "{out}");
    let o = run(&["ik", "--pose", "3", "0", "0", "0", "0", "0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stdout(&o).contains("out of reach by 1.70"),
        "{}",
        stdout(&o)
    );
    let o = run(&["ik"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn ik_json_solutions_reproduce_the_pose_through_fk() {
    let o = run(&[
        "ik", "--pose", "0.5", "-0.4", "0.3", "3.0", "0.2", "0.1", "--format", "json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 8);
    for s in sols {
        let q: Vec<String> = s["q_rad"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap().to_string())
            .collect();
        let mut args = vec!["fk", "--format", "json", "--"];
        args.extend(q.iter().map(String::as_str));
        let f = run(&args);
        let fv: serde_json::Value = serde_json::from_str(&stdout(&f)).unwrap();
        let p: Vec<f64> = fv["position_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!(
            (p[0] - 0.5).abs() < 1e-9 && (p[1] + 0.4).abs() < 1e-9 && (p[2] - 0.3).abs() < 1e-9,
            "{p:?}"
        );
    }
}

#[test]
fn a_closed_stdout_pipe_is_not_an_error() {
    // The reading end closed at once, as `celldesign … | head -1` does: exit 0, nothing
    // on stderr (no panic, no error). Every command writes to a locked stdout with
    // `writeln!`: the closed pipe comes back as a broken-pipe error, not a panic. `fk
    // --batch` writes more than a pipe buffer through a CSV writer; the others print
    // text, JSON or CSV once.
    let reference = repo("tests/data/ur10_fk_rtb.csv").display().to_string();
    let words = |s: &str| -> Vec<String> { s.split_whitespace().map(String::from).collect() };
    let pose = "--pose 0.5 -0.4 0.3 3.0 0.2 0.1";
    let q = "0 -1.5 1.5 0 1.5 0";
    let mut cases = vec![
        words(&format!("fk {q}")),
        words(&format!("fk --format json {q}")),
        words(&format!("fk --format csv {q}")),
        words(&format!("ik {pose}")),
        words(&format!("ik --format json {pose}")),
        words(&format!("ik --format csv {pose}")),
        words("check"),
        words("check --format json"),
    ];
    for cmd in ["fk", "ik"] {
        cases.push(vec![cmd.into(), "--batch".into(), reference.clone()]);
    }
    for args in cases {
        let mut child = Command::new(env!("CARGO_BIN_EXE_celldesign"))
            .args(&args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert_eq!(stderr(&o), "", "{args:?}");
    }
}

#[test]
fn conflicting_options_are_refused_by_name() {
    // clap's `conflicts_with`: exit 2 before any work, naming both options.
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&[&str], &str, &str)] = &[
        (
            &["fk", "--batch", "rows.csv", "0", "0", "0", "0", "0", "0"],
            "--batch",
            "[Q]",
        ),
        (
            &[
                "ik", "--batch", "rows.csv", "--pose", "0.5", "0", "0.5", "0", "0", "0",
            ],
            "--pose",
            "--batch",
        ),
        (
            &[
                "workspace",
                "--mode",
                "sweep",
                "--sweep",
                "2:0:90:10",
                "--full-step-deg",
                "20",
            ],
            "--sweep",
            "--full-step-deg",
        ),
        (
            &["verify", "--tolerance", "0.005,1", "--baseline", "old.json"],
            "--tolerance",
            "--baseline",
        ),
        (
            &["verify", "--tolerance", "0.005,1", "--no-fix"],
            "--tolerance",
            "--no-fix",
        ),
        (
            &[
                "verify",
                "--tolerance",
                "0.005,1",
                "--shard",
                "0/2",
                "--junit",
                "t.xml",
            ],
            "--shard",
            "--junit",
        ),
    ];
    for (args, a, b) in cases {
        let o = run_in(dir.path(), args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("cannot be used with"), "{args:?}: {err}");
        assert!(err.contains(a) && err.contains(b), "{args:?}: {err}");
    }
    // Nothing was started: no file written.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn text_or_json_commands_refuse_csv_by_name() {
    // A per-command format: `merge` and `optimize` write text or JSON only, and clap
    // says so (before reading any file).
    for args in [
        &["merge", "--format", "csv", "shard.jsonl"][..],
        &["optimize", "--format", "csv", "cell.toml"][..],
    ] {
        let o = run(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("--format") && err.contains("[possible values: text, json]"),
            "{args:?}: {err}"
        );
    }
}
