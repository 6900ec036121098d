//! Issue 14: bad or extreme input never panics, aborts or runs without bound; every
//! exit-2 message names the file and line:column (or the option) and what is allowed.
//! Each test is one case of the "Robustness: what was found", run on the real
//! binary.

use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};

use crate::cli::{default_toml, run, run_in, stderr, stdout};

/// Replaces the one line of the default cell that starts with `old` (after `from`, the
/// first line containing it; "" = the start) by `new`.
pub fn edit(from: &str, old: &str, new: &str) -> String {
    let text = default_toml();
    let mut out = Vec::new();
    let mut armed = from.is_empty();
    let mut done = false;
    for line in text.lines() {
        if !armed && line.contains(from) {
            armed = true;
        }
        if armed && !done && line.starts_with(old) {
            out.push(new.to_string());
            done = true;
        } else {
            out.push(line.to_string());
        }
    }
    assert!(done, "no line `{old}` after `{from}`");
    out.join("\n") + "\n"
}

/// The 1-based line of the default cell that starts with `old` after `from`.
pub fn line_of(from: &str, old: &str) -> usize {
    let text = default_toml();
    let mut armed = from.is_empty();
    for (i, line) in text.lines().enumerate() {
        if !armed && line.contains(from) {
            armed = true;
        }
        if armed && line.starts_with(old) {
            return i + 1;
        }
    }
    panic!("no line `{old}`");
}

pub fn run_cell(text: &str, args: &[&str]) -> (Output, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("cell.toml"), text).unwrap();
    let mut all: Vec<&str> = args.to_vec();
    all.push("cell.toml");
    (run_in(dir.path(), &all), dir)
}

/// Exit 2 without a panic, and every phrase in stderr.
pub fn assert_exit2(o: &Output, phrases: &[&str]) {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "stderr: {err}\nstdout: {}",
        stdout(o)
    );
    assert!(!err.contains("panicked"), "{err}");
    for p in phrases {
        assert!(err.contains(p), "expected `{p}` in:\n{err}");
    }
}

pub fn check_bad(text: &str, phrases: &[&str]) {
    let (o, _d) = run_cell(text, &["check"]);
    assert_exit2(&o, phrases);
}

// ---- the loader: physical bounds, with the key's exact line:column and the range ----

#[test]
fn belt_height_1e308_is_refused_by_check_and_verify() {
    let text = edit("[conveyor]", "belt_height", "belt_height = 1e308");
    let at = format!(
        "cell.toml:{}:1: key `conveyor.belt_height`",
        line_of("", "belt_height")
    );
    check_bad(
        &text,
        &[&at, "1e308 m is out of range", "allowed: > 0 and <= 10 m"],
    );
    // verify used to panic in parry's EPA.
    let (o, _d) = run_cell(&text, &["verify", "--no-sim", "--no-fix"]);
    assert_exit2(&o, &["conveyor.belt_height"]);
}

#[test]
fn an_obstacle_box_of_1e308_is_refused_at_its_element() {
    let text = edit(
        "gantry_post_left",
        "size = [0.05, 0.05, 1.25]",
        "size = [0.05, 0.05, 1e308]",
    );
    let line = line_of("gantry_post_left", "size");
    check_bad(
        &text,
        &[
            &format!("cell.toml:{line}:21: key `obstacles[0].size`"),
            "element 2",
            "allowed: > 0 and <= 100 m",
        ],
    );
}

#[test]
fn joint_limits_beyond_720_degrees_are_refused() {
    let text = edit(
        "",
        "lower_deg",
        "lower_deg = [-1e12, -360.0, -360.0, -360.0, -360.0, -360.0]",
    );
    check_bad(
        &text,
        &[
            &format!(
                "cell.toml:{}:14: key `robot.lower_deg`",
                line_of("", "lower_deg")
            ),
            "element 0 -1e12° is out of range",
            "allowed: -720 … 720°",
        ],
    );
    // Within ±720° is allowed; check prints the real limits, not joint 1's upper only.
    let text = edit(
        "",
        "lower_deg",
        "lower_deg = [-720.0, -360.0, -360.0, -360.0, -360.0, -360.0]",
    );
    let (o, _d) = run_cell(&text, &["check"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("limits [-720, 360] [-360, 360]"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn path_check_step_below_0_1_mm_is_refused() {
    let text = edit(
        "[thresholds]",
        "path_check_step",
        "path_check_step = 1e-308",
    );
    check_bad(
        &text,
        &[
            "key `thresholds.path_check_step`",
            "1e-308 m is out of range",
            "allowed: 0.0001 … 1 m",
        ],
    );
}

#[test]
fn arrays_longer_or_shorter_than_the_schema_are_refused() {
    let line = line_of("", "tcp_offset");
    let text = edit("", "tcp_offset", "tcp_offset = [0, 0, 0.1, 0.5]");
    check_bad(
        &text,
        &[
            &format!("cell.toml:{line}:14: key `tool.tcp_offset`"),
            "invalid length 4, expected an array of exactly 3 numbers",
        ],
    );
    let text = edit("", "tcp_offset", "tcp_offset = [0, 0.1]");
    check_bad(&text, &["key `tool.tcp_offset`", "invalid length 2"]);
    let text = edit(
        "[targets.seeds]",
        "red =",
        "red = [0.18, -1.93, -0.96, -1.82, -4.71]",
    );
    check_bad(
        &text,
        &[
            "targets.seeds",
            "invalid length 5, expected an array of exactly 6",
        ],
    );
    let text = edit("[vision.hsv.blue]", "s =", "s = [100, 200, 255]");
    check_bad(&text, &["vision.hsv.blue.s", "invalid length 3"]);
}

// ---- exact locations: the key of the right table ----

#[test]
fn camera_width_is_located_in_the_camera_table_not_the_conveyor() {
    let line = line_of("[camera]", "width");
    assert_ne!(line, line_of("[conveyor]", "width"));
    let text = edit("[camera]", "width", "width = 4");
    check_bad(
        &text,
        &[
            &format!("cell.toml:{line}:1: key `camera.width`"),
            "allowed: 8 … 8192",
        ],
    );
}

#[test]
fn camera_position_is_located_in_the_camera_table_not_the_robot_or_mount() {
    let line = line_of("[camera]", "position");
    let text = edit("[camera]", "position", "position = [0.0, -0.8, nan]");
    check_bad(
        &text,
        &[
            &format!(
                "cell.toml:{line}:24: key `camera.position`: element 2 must be a finite number"
            ),
            "allowed: -100 … 100 m",
        ],
    );
    let mount = line_of("[camera.mount]", "position");
    let text = edit("[camera.mount]", "position", "position = [0.0, -0.8, 1e9]");
    check_bad(
        &text,
        &[&format!(
            "cell.toml:{mount}:24: key `camera.mount.position`"
        )],
    );
}

#[test]
fn hsv_errors_are_located_in_their_colour_table() {
    let line = line_of("[vision.hsv.green]", "h =");
    let text = edit("[vision.hsv.green]", "h =", "h = [40, 999]");
    check_bad(
        &text,
        &[
            &format!("cell.toml:{line}:1: key `vision.hsv.green.h`"),
            "999 is out of range",
        ],
    );
    let line = line_of("[vision.hsv.blue]", "v =");
    let text = edit("[vision.hsv.blue]", "v =", "v = [200, 60]");
    check_bad(
        &text,
        &[&format!("cell.toml:{line}:1: key `vision.hsv.blue.v`")],
    );
}

#[test]
fn a_missing_key_with_a_bad_default_is_located_at_its_table() {
    // length 1.5 < the default stop_at 1.8: the error is about the absent stop_at, at the
    // [conveyor] header.
    let text = edit("[conveyor]", "stop_at", "# no stop_at");
    let text = text.replace("length = 2.0", "length = 1.5");
    let line = line_of("", "[conveyor]");
    check_bad(
        &text,
        &[&format!("cell.toml:{line}:2: key `conveyor.stop_at`")],
    );
}

#[test]
fn invalid_utf8_gives_the_line_and_column() {
    let mut bytes = default_toml().into_bytes();
    let at = bytes.len();
    bytes.extend_from_slice(b"# caf\xe9\n");
    let lines = default_toml().lines().count();
    assert_eq!(bytes[at - 1], b'\n');
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("cell.toml"), &bytes).unwrap();
    let o = run_in(dir.path(), &["check", "cell.toml"]);
    assert_exit2(
        &o,
        &[&format!(
            "cell.toml:{}:6: TOML syntax error: invalid UTF-8 (byte 0xe9)",
            lines + 1
        )],
    );
}

// ---- clap: value ranges on every numeric option, negative values named ----

#[test]
fn options_out_of_range_name_the_option_and_the_range() {
    let cases: &[(&[&str], &str, &str)] = &[
        (
            &["workspace", "--rolls", "4294967295"],
            "--rolls",
            "1 … 3600",
        ),
        (
            &["workspace", "--directions", "18446744073709551615"],
            "--directions",
            "1 … 100000",
        ),
        (
            &["workspace", "--directions", "1000000"],
            "--directions",
            "1 … 100000",
        ),
        (
            &["workspace", "--directions", "-1"],
            "--directions",
            "1 … 100000",
        ),
        (
            &["workspace", "--resolution", "1e308"],
            "--resolution",
            "0.005 … 1 m",
        ),
        (
            &["workspace", "--resolution", "-1"],
            "--resolution",
            "0.005 … 1 m",
        ),
        (
            &["workspace", "--smooth", "100000000"],
            "--smooth",
            "0 … 1000",
        ),
        (&["workspace", "--threads", "20000"], "--threads", "1 … 256"),
        (&["workspace", "--threads", "0"], "--threads", "1 … 256"),
        (
            &["workspace", "--mode", "sweep", "--full-step-deg", "1e-6"],
            "--full-step-deg",
            "0.01 … 360°",
        ),
        (
            &["simulate", "--duration", "1e9"],
            "--duration",
            "1 … 86400 s",
        ),
        (
            &["simulate", "--duration", "1e-9"],
            "--duration",
            "1 … 86400 s",
        ),
        (&["simulate", "--runs", "0"], "--runs", "1 … 1000"),
        (&["simulate", "--runs", "-3"], "--runs", "1 … 1000"),
        (&["simulate", "--seed", "-1"], "--seed", "0 …"),
        (
            &["verify", "--sim-duration", "-5"],
            "--sim-duration",
            "1 … 3600 s",
        ),
        (
            &["verify", "--baseline-tol", "nan"],
            "--baseline-tol",
            "0 … 1",
        ),
        (
            &["camera", "--supersample", "1000"],
            "--supersample",
            "1 … 16",
        ),
        (&["camera", "--noise", "-1"], "--noise", "0 … 255"),
    ];
    for (args, option, range) in cases {
        let t = Instant::now();
        let o = run(args);
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "{args:?} took {:?}",
            t.elapsed()
        );
        assert_exit2(&o, &[option, range]);
    }
}

#[test]
fn format_csv_is_refused_where_there_is_no_csv() {
    for cmd in ["check", "verify", "simulate", "workspace"] {
        let o = run(&[cmd, "--format", "csv"]);
        assert_exit2(&o, &["--format", "[possible values: text, json]"]);
    }
    // fk, ik and vision do write CSV.
    let o = run(&["fk", "--format", "csv", "0", "0", "0", "0", "0", "0"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

// ---- work estimates: refused before the work, with the flag that raises the limit ----

#[test]
fn runs_beyond_the_work_limit_are_refused_at_once() {
    let cases: &[&[&str]] = &[
        &["workspace", "--directions", "100000", "--rolls", "3600"],
        &["workspace", "--mode", "sweep", "--full-step-deg", "0.01"],
        &[
            "workspace",
            "--mode",
            "sweep",
            "--sweep",
            "1:0:10:1000000",
            "--sweep",
            "2:0:10:1000000",
        ],
        &["simulate", "--duration", "86400", "--runs", "100"],
    ];
    for args in cases {
        let dir = tempfile::tempdir().unwrap();
        let t = Instant::now();
        let o = run_in(dir.path(), args);
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "{args:?} took {:?}",
            t.elapsed()
        );
        assert_exit2(&o, &["--max-work"]);
    }
    let o = run(&[
        "workspace",
        "--mode",
        "sweep",
        "--sweep",
        "1:0:10:18446744073709551615",
    ]);
    assert_exit2(&o, &["--sweep", "steps must be 1 … 1000000"]);
}

#[test]
fn a_map_whose_orientation_list_exceeds_memory_is_refused() {
    // 1 direction × 3600 rolls is fine; the memory bound counts orientations too.
    let o = run(&[
        "workspace",
        "--resolution",
        "0.2",
        "--directions",
        "100000",
        "--rolls",
        "3600",
        "--max-work",
        "18446744073709551615",
    ]);
    assert_exit2(&o, &["--max-memory-mb"]);
}

#[test]
fn simulate_seed_overflow_is_refused() {
    let o = run(&[
        "simulate",
        "--seed",
        "18446744073709551615",
        "--runs",
        "2",
        "--duration",
        "1",
    ]);
    assert_exit2(&o, &["--seed", "--runs"]);
}

// ---- batch rows: FILE:LINE:COLUMN, one header line only, BOM, widths, rotations ----

fn batch(cmd: &str, text: &[u8]) -> Output {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("rows.csv"), text).unwrap();
    run_in(dir.path(), &[cmd, "--batch", "rows.csv"])
}

#[test]
fn fk_batch_rows_that_are_not_numbers_are_refused_with_line_and_column() {
    let o = batch("fk", b"q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0\nnan,0,0,0,0,0\n");
    assert_exit2(&o, &["rows.csv:3:1: field 1 `nan` is not a finite number"]);
    let o = batch("fk", b"0,0,0,0,0,0\nabc,0,0,0,0,0\n");
    assert_exit2(
        &o,
        &["rows.csv:2:1: field 1 `abc` is not a number (only line 1 may be a header)"],
    );
    let o = batch("fk", b"0 0 0 x 0 0\n0,0,0,0,0,0\n");
    // Line 1 is a header only when its first field is not a number.
    assert_exit2(&o, &["rows.csv:1:7: field 4 `x` is not a number"]);
    let o = batch("fk", b"0,0,0,0,0,0,7\n");
    assert_exit2(
        &o,
        &["rows.csv:1:1: expected 6 or 18 numbers", "found 7 fields"],
    );
    let o = batch("fk", b"0,0,,0,0,0\n");
    assert_exit2(&o, &["rows.csv:1:5: field 3 is empty"]);
}

#[test]
fn fk_batch_strips_a_utf8_bom_before_the_header() {
    let o = batch("fk", b"\xef\xbb\xbfq1,q2,q3,q4,q5,q6\n0,0,0,0,0,0\n");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert_eq!(out.lines().count(), 2, "{out}");
    // q = 0: the flange at (-(a2 + a3), -d4 - ... ) of UR10's zero pose: x = -1.1843 m.
    assert!(out.lines().nth(1).unwrap().contains(",-1.1843,"), "{out}");
}

#[test]
fn ik_batch_refuses_matrices_that_are_not_rotations() {
    // r11 = 2: scaled, not orthonormal.
    let o = batch("ik", b"2,0,0,0.5,0,1,0,0.2,0,0,1,0.3\n");
    assert_exit2(
        &o,
        &["rows.csv:1: r11..r33 is not a rotation matrix", "1e-6"],
    );
    // A reflection (det −1) is orthonormal but not a rotation.
    let o = batch("ik", b"1,0,0,0.5,0,1,0,0.2,0,0,-1,0.3\n");
    assert_exit2(&o, &["rows.csv:1: r11..r33 is a reflection"]);
    // A proper rotation, off by 1e-9, is solved.
    let o = batch("ik", b"1,0,0,0.5,0,-1.000000001,0,0.2,0,0,-1,0.3\n");
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    assert!(stdout(&o).lines().count() > 1, "{}", stdout(&o));
}

#[test]
fn ik_pose_beyond_range_is_refused_naming_the_value() {
    let o = run(&["ik", "--pose", "1e308", "0", "0", "0", "0", "0"]);
    assert_exit2(
        &o,
        &["--pose X: 1e308 is out of range", "-100.000 … 100.000 m"],
    );
    let o = run(&["ik", "--pose", "0.5", "0", "0.5", "0", "1e308", "0"]);
    assert_exit2(&o, &["--pose RY"]);
}

// ---- vision: every file processed, size mismatches refused ----

#[test]
fn vision_processes_every_file_and_exits_2_if_any_failed() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(dir.path(), &["camera", "--out", "A.png"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::copy(dir.path().join("A.png"), dir.path().join("B.png")).unwrap();
    std::fs::write(dir.path().join("BAD.png"), b"not a png").unwrap();
    let o = run_in(dir.path(), &["vision", "A.png", "BAD.png", "B.png"]);
    assert_exit2(
        &o,
        &["`BAD.png` is not a readable PNG image", "1 of 3 image(s)"],
    );
    let out = stdout(&o);
    assert_eq!(
        out.lines().filter(|l| l.starts_with("A.png: ")).count(),
        3,
        "{out}"
    );
    assert_eq!(
        out.lines().filter(|l| l.starts_with("B.png: ")).count(),
        3,
        "{out}"
    );
}

#[test]
fn vision_with_a_cell_refuses_an_image_of_another_size() {
    let dir = tempfile::tempdir().unwrap();
    let big = default_toml()
        .replace("width = 256", "width = 512")
        .replace("height = 128", "height = 256");
    std::fs::write(dir.path().join("big.toml"), big).unwrap();
    std::fs::write(dir.path().join("cell.toml"), default_toml()).unwrap();
    let o = run_in(
        dir.path(),
        &["camera", "--cell", "big.toml", "--out", "big.png"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run_in(dir.path(), &["vision", "--cell", "cell.toml", "big.png"]);
    assert_exit2(
        &o,
        &["`big.png` is 512×256 px but the cell's camera is 256×128 px"],
    );
    // Without a cell there are no world positions: image measurements only, exit 0.
    let o = run_in(dir.path(), &["vision", "big.png"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn vision_csv_quotes_paths_with_commas() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(dir.path(), &["camera", "--out", "a,b.png"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run_in(
        dir.path(),
        &["vision", "--format", "csv", "--cell", "../x", "a,b.png"],
    );
    assert_exit2(&o, &["../x"]);
    std::fs::write(dir.path().join("cell.toml"), default_toml()).unwrap();
    let o = run_in(
        dir.path(),
        &[
            "vision",
            "--format",
            "csv",
            "--cell",
            "cell.toml",
            "a,b.png",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    let mut lines = out.lines();
    assert_eq!(
        lines.next(),
        Some("image,color,u_px,v_px,yaw_deg,area_px,x_m,y_m,z_m,yaw_world_deg,pick")
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 3, "{out}");
    assert!(rows.iter().all(|r| r.starts_with("\"a,b.png\",")), "{out}");
    assert_eq!(
        rows.iter().filter(|r| r.ends_with(",true")).count(),
        1,
        "{out}"
    );
}

// ---- NaN / inf never reach a report ----

#[test]
fn a_one_second_simulation_reports_no_nan() {
    let o = run(&["simulate", "--duration", "1", "--quiet"]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("cubes per minute"), "{out}");
    assert!(!out.contains("NaN") && !out.contains("inf"), "{out}");
    let o = run(&["simulate", "--duration", "1", "--quiet", "--format", "json"]);
    let out = stdout(&o);
    assert!(!out.contains("NaN") && !out.contains("inf"), "{out}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v.is_object());
}

// ---- outputs checked before the work starts ----

#[test]
fn outputs_are_checked_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("isdir")).unwrap();
    std::fs::write(dir.path().join("file"), b"x").unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["workspace", "--out", "isdir"], "it is a directory"),
        (
            &["workspace", "--out", "o/x.stl", "--csv", "o/x.stl"],
            "--out and --csv both name",
        ),
        (
            &["workspace", "--out", "o/x.stl", "--csv", "./o/../o/x.stl"],
            "--out and --csv both name",
        ),
        (
            &["workspace", "--out", "file/x.stl"],
            "cannot create directory",
        ),
        (
            &["workspace", "--plots", "file"],
            "is a file, not a directory",
        ),
        (&["camera", "--out", "isdir"], "it is a directory"),
        (
            &["verify", "--no-sim", "--junit", "isdir"],
            "it is a directory",
        ),
        (
            &["simulate", "--frames", "file"],
            "is a file, not a directory",
        ),
    ];
    for (args, phrase) in cases {
        let t = Instant::now();
        let o = run_in(dir.path(), args);
        assert!(
            t.elapsed() < Duration::from_secs(3),
            "{args:?} took {:?}",
            t.elapsed()
        );
        assert_exit2(&o, &[phrase]);
    }
    assert_no_temp_files(dir.path());
}

fn temp_files(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    for e in walk(dir) {
        let name = e.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with(".celldesign-tmp-") || name.starts_with(".tmp") {
            found.push(e.display().to_string());
        }
    }
    found
}

fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(walk(&p));
            }
            out.push(p);
        }
    }
    out
}

pub fn assert_no_temp_files(dir: &Path) {
    let left = temp_files(dir);
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

#[cfg(unix)]
#[test]
fn ctrl_c_during_a_run_removes_its_temporary_files() {
    let dir = tempfile::tempdir().unwrap();
    // A sweep streams its CSV into a `.celldesign-tmp-*` file while it runs.
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_celldesign"))
        .args([
            "workspace",
            "--mode",
            "sweep",
            "--sweep",
            "2:-180:180:4000",
            "--sweep",
            "3:-180:180:4000",
            "--csv",
            "out/s.csv",
            "--out",
            "out/s.stl",
            "--quiet",
            "--threads",
            "1",
        ])
        .current_dir(dir.path())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the temporary CSV to appear (the run has started writing).
    let t = Instant::now();
    while temp_files(dir.path()).is_empty() && t.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        !temp_files(dir.path()).is_empty(),
        "the run never wrote its temporary CSV"
    );
    let pid = child.id().to_string();
    let killed = std::process::Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "exit after SIGINT");
    assert_no_temp_files(dir.path());
    assert!(!dir.path().join("out/s.csv").exists());
}

// ---- fuzz bodies over the checked-in corpus; the mutation proptest of the loader ----

#[test]
fn fuzz_bodies_hold_over_the_checked_in_corpus() {
    let root = crate::cli::repo("fuzz/corpus");
    let mut counts = Vec::new();
    for (target, body) in [
        ("load_cell", celldesign::fuzz::load_cell as fn(&[u8])),
        ("batch_rows", celldesign::fuzz::batch_rows),
        ("png", celldesign::fuzz::png),
    ] {
        let mut n = 0;
        for e in std::fs::read_dir(root.join(target)).unwrap() {
            let bytes = std::fs::read(e.unwrap().path()).unwrap();
            body(&bytes);
            n += 1;
        }
        counts.push((target, n));
    }
    // The corpus is there: a test that ran over nothing would prove nothing.
    assert!(counts.iter().all(|(_, n)| *n >= 3), "{counts:?}");
}

mod mutations {
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRunner};

    use celldesign::spec::{CellError, parse_cell};

    use crate::cli::{default_toml, run_in, stderr};

    /// A number-like token as the mutation testing used them.
    const EXTREMES: &[&str] = &[
        "0",
        "-1",
        "1e308",
        "-1e308",
        "nan",
        "inf",
        "-inf",
        "1e-308",
        "-0.0",
        "99999999999999999999",
        "9223372036854775807",
        "-9223372036854775808",
        "0.5",
        "\"text\"",
        "[]",
        "[1, 2, 3, 4, 5, 6, 7]",
        "{}",
        "true",
    ];

    /// Keys that cells/default.toml does not set (the tables added after the first
    /// mutation round: faults, motion, jerk limits, the vacuum cup, stall timeout,
    /// per-part tolerances, seeds of unknown targets), as `(table, key)`: the mutation
    /// `SetKey` writes one of them with an extreme or plausible value. Every key of
    /// `RawFaults`, `RawMotion` and `RawSigma` must be here
    /// (`the_mutations_cover_every_key_of_the_new_tables`).
    const NEW_KEYS: &[(&str, &str)] = &[
        ("faults", "pixel_noise"),
        ("faults", "exposure"),
        ("faults", "camera_position_error"),
        ("faults", "camera_rotation_error"),
        ("faults", "camera_rotation_error_deg"),
        ("faults", "perception_latency"),
        ("faults", "controller_latency"),
        ("faults", "rg2_yaw_error"),
        ("faults", "rg2_yaw_error_deg"),
        ("motion", "profile"),
        ("motion", "plan_budget_ms"),
        ("robot", "max_jerk"),
        ("robot", "max_jerk_deg_s3"),
        ("tool", "cup_diameter"),
        ("tool", "vacuum_kpa"),
        ("sim", "stall_timeout"),
        ("sim", "time_step"),
        ("sim", "retries"),
        ("tolerance.robot", "position"),
        ("tolerance.robot", "angle_deg"),
        ("tolerance.tcp", "position"),
        ("tolerance.tcp", "angle"),
        ("tolerance.conveyor", "angle"),
        ("tolerance.camera", "position"),
        ("tolerance.bins.red", "position"),
        ("tolerance.bins.purple", "position"),
        ("tolerance.obstacles.gantry_post_left", "angle_deg"),
        ("tolerance.obstacles.nosuch", "position"),
        ("targets.seeds", "nosuch"),
        ("targets.seeds", "pick"),
        ("thresholds", "pass_probability_min"),
    ];

    /// Values that fit some of [`NEW_KEYS`] (the rest come from [`EXTREMES`]).
    const NEW_VALUES: &[&str] = &[
        "0.001",
        "2",
        "5.0001",
        "128",
        "60000",
        "-60",
        "-101.325",
        "12566.4",
        "\"trapezoid\"",
        "\"s-curve\"",
        "[0.01, 0.01, 0.01]",
        "[0.6, 0, 0]",
        "[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]",
        "[40, 40, 40, 40, 40, 40]",
        "[0.001, 40, 40, 40, 40, 40]",
    ];

    #[derive(Clone, Debug)]
    enum Mutation {
        DeleteLine(usize),
        ReplaceNumber(usize, usize),
        DuplicateLine(usize),
        ReplaceString(usize, String),
        Insert(usize, String),
        /// `NEW_KEYS[k] = EXTREMES ∪ NEW_VALUES [v]`.
        SetKey(usize, usize),
    }

    fn mutation(lines: usize) -> impl Strategy<Value = Mutation> {
        prop_oneof![
            1 => (0..lines).prop_map(Mutation::DeleteLine),
            1 => (0..lines, 0..EXTREMES.len()).prop_map(|(l, k)| Mutation::ReplaceNumber(l, k)),
            1 => (0..lines).prop_map(Mutation::DuplicateLine),
            1 => (0..lines, "[a-z_ ]{0,8}").prop_map(|(l, s)| Mutation::ReplaceString(l, s)),
            1 => (0..lines, "[\\[\\]=\"a-z0-9.,# -]{0,16}")
                .prop_map(|(l, s)| Mutation::Insert(l, s)),
            2 => (0..NEW_KEYS.len(), 0..EXTREMES.len() + NEW_VALUES.len())
                .prop_map(|(k, v)| Mutation::SetKey(k, v)),
        ]
    }

    /// `key = value` in `[table]`: the existing line replaced, else a line after the
    /// table's header, else the table appended.
    fn set_key(lines: &mut Vec<String>, table: &str, key: &str, value: &str) {
        let header = format!("[{table}]");
        let new = format!("{key} = {value}");
        let Some(h) = lines
            .iter()
            .position(|l| l.split('#').next().unwrap_or("").trim() == header)
        else {
            lines.push(String::new());
            lines.push(header);
            lines.push(new);
            return;
        };
        let end = lines[h + 1..]
            .iter()
            .position(|l| l.trim_start().starts_with('['))
            .map_or(lines.len(), |e| h + 1 + e);
        let existing = (h + 1..end).find(|&i| {
            lines[i]
                .split_once('=')
                .is_some_and(|(k, _)| k.trim() == key)
        });
        match existing {
            Some(i) => lines[i] = new,
            None => lines.insert(h + 1, new),
        }
    }

    fn apply(text: &str, m: &Mutation) -> String {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        match m {
            Mutation::DeleteLine(l) => {
                lines.remove(*l);
            }
            Mutation::ReplaceNumber(l, k) => {
                // The first number on the line, else the value after `=`.
                let line = &lines[*l];
                let start = line.find(|c: char| c.is_ascii_digit() || c == '-');
                if let Some(s) = start {
                    let end = line[s + 1..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                        .map_or(line.len(), |e| s + 1 + e);
                    lines[*l] = format!("{}{}{}", &line[..s], EXTREMES[*k], &line[end..]);
                } else if let Some((key, _)) = line.split_once('=') {
                    lines[*l] = format!("{key}= {}", EXTREMES[*k]);
                }
            }
            Mutation::DuplicateLine(l) => {
                let line = lines[*l].clone();
                lines.insert(*l, line);
            }
            Mutation::ReplaceString(l, s) => {
                let line = &lines[*l];
                if let (Some(a), Some(b)) = (line.find('"'), line.rfind('"'))
                    && b > a
                {
                    lines[*l] = format!("{}{s}{}", &line[..=a], &line[b..]);
                }
            }
            Mutation::Insert(l, s) => lines.insert(*l, s.clone()),
            Mutation::SetKey(k, v) => {
                let (table, key) = NEW_KEYS[*k];
                let value = EXTREMES
                    .iter()
                    .chain(NEW_VALUES)
                    .nth(*v)
                    .copied()
                    .unwrap_or("0");
                set_key(&mut lines, table, key, value);
            }
        }
        lines.join("\n") + "\n"
    }

    fn runner(cases: u32, seed: u64) -> TestRunner {
        TestRunner::new_with_rng(
            Config {
                cases,
                failure_persistence: None,
                rng_algorithm: RngAlgorithm::ChaCha,
                ..Config::default()
            },
            proptest::test_runner::TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes(seed)),
        )
    }

    fn seed_bytes(seed: u64) -> [u8; 32] {
        let mut b = [0u8; 32];
        b[..8].copy_from_slice(&seed.to_le_bytes());
        b
    }

    /// Every key of the tables added after the first round is one the mutations set.
    #[test]
    fn the_mutations_cover_every_key_of_the_new_tables() {
        let raw = std::fs::read_to_string(crate::cli::repo("src/spec/raw.rs")).unwrap();
        let fields = |name: &str| -> Vec<String> {
            let start = raw
                .find(&format!("pub struct {name} {{"))
                .unwrap_or_else(|| panic!("no struct {name} in raw.rs"));
            let body = &raw[start..];
            let body = &body[..body.find("\n}").unwrap()];
            body.lines()
                .filter_map(|l| l.trim().strip_prefix("pub "))
                .filter_map(|l| l.split_once(':').map(|(k, _)| k.trim().to_string()))
                .filter(|k| !k.starts_with("struct"))
                .collect()
        };
        let mut keys = Vec::new();
        for (name, tables) in [
            ("RawFaults", &["faults"][..]),
            ("RawMotion", &["motion"][..]),
            (
                "RawSigma",
                &[
                    "tolerance.robot",
                    "tolerance.tcp",
                    "tolerance.conveyor",
                    "tolerance.camera",
                ][..],
            ),
        ] {
            for f in fields(name) {
                keys.push(f.clone());
                assert!(
                    NEW_KEYS.iter().any(|(t, k)| tables.contains(t) && *k == f),
                    "`{name}.{f}` is not in NEW_KEYS"
                );
            }
        }
        assert!(keys.len() >= 14, "{keys:?}");
        for k in [
            "max_jerk",
            "max_jerk_deg_s3",
            "cup_diameter",
            "vacuum_kpa",
            "stall_timeout",
        ] {
            assert!(raw.contains(&format!("pub {k}:")), "raw.rs lost `{k}`");
            assert!(
                NEW_KEYS.iter().any(|(_, n)| *n == k),
                "`{k}` is not in NEW_KEYS"
            );
        }
    }

    /// 384 seeded mutations of cells/default.toml through the loader (a library call):
    /// no panic, and every error is located at a line:column and names what is wrong.
    #[test]
    fn mutated_default_cells_never_panic_and_every_error_is_located() {
        let text = default_toml();
        let lines = text.lines().count();
        let stats = [std::cell::Cell::new(0usize), std::cell::Cell::new(0usize)];
        runner(384, 14)
            .run(&prop::collection::vec(mutation(lines), 1..3), |ms| {
                let mut t = text.clone();
                for m in &ms {
                    let n = t.lines().count();
                    let m = match m.clone() {
                        Mutation::DeleteLine(l) => Mutation::DeleteLine(l % n),
                        Mutation::ReplaceNumber(l, k) => Mutation::ReplaceNumber(l % n, k),
                        Mutation::DuplicateLine(l) => Mutation::DuplicateLine(l % n),
                        Mutation::ReplaceString(l, s) => Mutation::ReplaceString(l % n, s),
                        Mutation::Insert(l, s) => Mutation::Insert(l % n, s),
                        Mutation::SetKey(k, v) => Mutation::SetKey(k, v),
                    };
                    t = apply(&t, &m);
                }
                match parse_cell(&t, "mutant.toml", None) {
                    Ok(_) => stats[0].set(stats[0].get() + 1),
                    Err(e) => {
                        stats[1].set(stats[1].get() + 1);
                        let msg = e.to_string();
                        match &e {
                            CellError::Syntax { line, column, .. } => {
                                prop_assert!(*line >= 1 && *column >= 1, "{}", msg);
                            }
                            CellError::Invalid(k) => {
                                prop_assert!(k.location.is_some(), "not located: {}\n{}", msg, t);
                                prop_assert!(!k.key.is_empty(), "{}", msg);
                            }
                            CellError::Io { .. } => prop_assert!(false, "{}", msg),
                        }
                        prop_assert!(msg.starts_with("mutant.toml:"), "{}", msg);
                    }
                }
                Ok(())
            })
            .unwrap();
        // Both outcomes occur: the mutations reach the validator, not only the parser.
        let (valid, invalid) = (stats[0].get(), stats[1].get());
        assert!(valid > 0 && invalid > 0, "valid {valid}, invalid {invalid}");
    }

    /// A few mutants through the binary's `check`: exit 0 or 2, never a panic, and an
    /// exit-2 message starts with `cell.toml:LINE:COL`.
    #[test]
    fn mutated_default_cells_through_check_exit_0_or_2_with_a_location() {
        let text = default_toml();
        let lines = text.lines().count();
        let dir = tempfile::tempdir().unwrap();
        runner(12, 41)
            .run(&mutation(lines), |m| {
                let t = apply(&text, &m);
                std::fs::write(dir.path().join("cell.toml"), &t).unwrap();
                let o = run_in(dir.path(), &["check", "cell.toml"]);
                let err = stderr(&o);
                prop_assert!(
                    matches!(o.status.code(), Some(0 | 2)),
                    "{:?}: {}",
                    o.status,
                    err
                );
                prop_assert!(!err.contains("panicked"), "{}", err);
                if o.status.code() == Some(2) {
                    let rest = err.strip_prefix("error: cell.toml:").unwrap_or("");
                    let mut parts = rest.splitn(3, ':');
                    let line_ok = parts.next().is_some_and(|l| l.parse::<usize>().is_ok());
                    let col_ok = parts.next().is_some_and(|c| c.parse::<usize>().is_ok());
                    prop_assert!(line_ok && col_ok, "not located: {}", err);
                }
                Ok(())
            })
            .unwrap();
    }
}
