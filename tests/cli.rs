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
    let text = default_toml().replace("speed = 0.5 ", "speed = \"fast\" ");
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
    assert_bad(&text, &["bins[0].inner_size", "must be positive", "> 0"]);
    let text = default_toml().replace("width = 0.3", "width = -0.3");
    assert_bad(&text, &["conveyor.width", "must be positive"]);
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
