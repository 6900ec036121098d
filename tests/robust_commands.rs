//! Issue 14, second round: the mutation / extreme-input campaign against what was added
//! after the first one (`optimize`, `verify --tolerance`, `merge`, the visual outputs,
//! `view`, the `[faults]`, `[motion]`, `[tolerance.*]` tables, jerk limits, the vacuum
//! cup). Each test is a finding of that campaign, run on the real binary: it panicked,
//! ran without bound, accepted bad input, or named neither the option nor the file.

use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};

use crate::cli::{default_toml, run_in, stderr, stdout};
use crate::robust::{assert_exit2, assert_no_temp_files, check_bad, edit, line_of, run_cell};

/// A temp dir with the default cell as `cell.toml`, a directory `isdir` and a file
/// `file`.
fn workdir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("cell.toml"), default_toml()).unwrap();
    std::fs::create_dir(dir.path().join("isdir")).unwrap();
    std::fs::write(dir.path().join("file"), b"x").unwrap();
    dir
}

/// Runs `args` in `dir`, asserting it ends within `limit`.
fn timed(dir: &Path, args: &[&str], limit: Duration) -> Output {
    let t = Instant::now();
    let o = run_in(dir, args);
    assert!(
        t.elapsed() < limit,
        "{args:?} took {:?}: {}",
        t.elapsed(),
        stderr(&o)
    );
    o
}

fn fast(dir: &Path, args: &[&str]) -> Output {
    timed(dir, args, Duration::from_secs(5))
}

// ---- σ of the installation errors: bounded, so no displaced cell breaks the geometry ----

#[test]
fn tolerance_sigmas_are_bounded_and_a_large_tcp_sigma_does_not_panic() {
    let dir = workdir();
    // 1e300 m used to panic in parry; 1e300° was accepted.
    let o = fast(
        dir.path(),
        &["verify", "--tolerance", "1e300,0", "--samples", "2"],
    );
    assert_exit2(&o, &["--tolerance", "up to 1 m"]);
    let o = fast(
        dir.path(),
        &["verify", "--tolerance", "0,1e300", "--samples", "2"],
    );
    assert_exit2(&o, &["--tolerance", "up to 180°"]);
    let o = fast(
        dir.path(),
        &[
            "optimize",
            "cell.toml",
            "--out",
            "n.toml",
            "--tolerance",
            "10,0",
        ],
    );
    assert_exit2(&o, &["--tolerance", "up to 1 m"]);
    // σ = 1 m (allowed): the TCP moves up to 1.5 m behind the flange in some samples;
    // the carried cube's collision cylinder had a negative height (parry's assertion).
    let o = timed(
        dir.path(),
        &[
            "verify",
            "--tolerance",
            "1,0",
            "--samples",
            "3",
            "cell.toml",
        ],
        Duration::from_secs(30),
    );
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "{:?}: {}",
        o.status,
        stderr(&o)
    );
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    // The same bounds in the cell file, located.
    let text = format!("{}\n[tolerance.robot]\nposition = 1e6\n", default_toml());
    let line = text.lines().count();
    check_bad(
        &text,
        &[
            &format!("cell.toml:{line}:1: key `tolerance.robot.position`"),
            "allowed: 0 … 1 m",
        ],
    );
    let text = format!(
        "{}\n[tolerance.bins.red]\nangle_deg = 720\n",
        default_toml()
    );
    check_bad(
        &text,
        &["key `tolerance.bins.red.angle_deg`", "allowed: 0 … 180°"],
    );
    let text = format!("{}\n[tolerance.tcp]\nangle_deg = 1\n", default_toml());
    check_bad(&text, &["key `tolerance.tcp.angle_deg`", "`position` only"]);
}

#[test]
fn a_tcp_behind_the_flange_face_is_refused_where_verify_panicked() {
    let text = edit("", "tcp_offset", "tcp_offset = [0.0, 0.0, -0.5]");
    let line = line_of("", "tcp_offset");
    check_bad(
        &text,
        &[
            &format!("cell.toml:{line}:25: key `tool.tcp_offset`"),
            "element 2 -0.5 m is out of range",
            "allowed: 0 … 2 m",
        ],
    );
    let (o, _d) = run_cell(&text, &["verify", "--no-sim", "--no-fix"]);
    assert_exit2(&o, &["tool.tcp_offset"]);
}

// ---- work estimates and clap ranges on the new options ----

#[test]
fn tolerance_optimize_and_view_runs_beyond_the_work_limit_are_refused_at_once() {
    let dir = workdir();
    let d = dir.path();
    let opt = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["optimize", "cell.toml", "--out", "n.toml"]
            .iter()
            .map(ToString::to_string)
            .collect();
        v.extend(extra.iter().map(ToString::to_string));
        v
    };
    let cases: Vec<(Vec<String>, &[&str])> = vec![
        // `--samples 18446744073709551615` aborted allocating the index list.
        (
            [
                "verify",
                "--tolerance",
                "0.005,1",
                "--samples",
                "18446744073709551615",
            ]
            .map(String::from)
            .to_vec(),
            &["--samples", "1 … 1000000000"],
        ),
        (
            ["verify", "--tolerance", "0.005,1", "--samples", "1000000"]
                .map(String::from)
                .to_vec(),
            &["--samples 1000000", "--max-work 20000"],
        ),
        (
            [
                "verify",
                "--tolerance",
                "0.005,1",
                "--samples",
                "100000",
                "--shard",
                "0/2",
            ]
            .map(String::from)
            .to_vec(),
            &["--shard 0/2", "--max-work"],
        ),
        // `--restarts 1000000000` aborted; `--iterations 1000000` ran unbounded.
        (
            opt(&["--restarts", "1000000000"]),
            &["--restarts", "1 … 1000"],
        ),
        (opt(&["--restarts", "-1"]), &["--restarts", "1 … 1000"]),
        (opt(&["--iterations", "100000"]), &["--max-work"]),
        (
            opt(&["--tolerance", "0.005,1", "--samples", "10000000"]),
            &["--samples 10000000", "--max-work"],
        ),
        (
            opt(&["--tolerance", "0.005,1", "--search-samples", "1000"]),
            &["--search-samples 1000", "--max-work"],
        ),
        (
            opt(&["--seed", "-1", "--tolerance", "0.005,1"]),
            &["--seed", "0 …"],
        ),
        // `view --workspace`: no limit at all before.
        (
            [
                "view",
                "--workspace",
                "--directions",
                "18446744073709551615",
            ]
            .map(String::from)
            .to_vec(),
            &["--directions", "1 … 100000"],
        ),
        (
            ["view", "--workspace", "--directions", "100000"]
                .map(String::from)
                .to_vec(),
            &["--max-work"],
        ),
        (
            ["view", "--workspace", "--resolution", "0.01"]
                .map(String::from)
                .to_vec(),
            &["15739583 voxels", "--max-memory-mb 1024"],
        ),
        (
            ["view", "--workspace", "--resolution", "1e308"]
                .map(String::from)
                .to_vec(),
            &["--resolution", "0.01 … 1 m"],
        ),
        // Without --workspace these were ignored.
        (
            ["view", "--resolution", "0.5"].map(String::from).to_vec(),
            &["--workspace"],
        ),
    ];
    for (args, phrases) in &cases {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = fast(d, &a);
        assert_exit2(&o, phrases);
    }
    // 30000 candidates to score: refused before any is scored.
    let line = "{\"bins\": {\"red\": [0.9, 0.0, 0.0]}}\n";
    std::fs::write(d.join("c.jsonl"), line.repeat(30_000)).unwrap();
    let o = fast(d, &["optimize", "cell.toml", "--evaluate", "c.jsonl"]);
    assert_exit2(
        &o,
        &["--evaluate `c.jsonl`: 30000 candidates", "--max-work"],
    );
    assert!(stdout(&o).is_empty(), "{}", stdout(&o));
    assert!(!d.join("n.toml").exists());
}

#[test]
fn negative_values_of_the_new_options_name_the_option() {
    let dir = workdir();
    for (args, phrases) in [
        (
            &["verify", "--tolerance", "0.005,1", "--samples", "-1"][..],
            &["--samples", "1 …"][..],
        ),
        (
            &["verify", "--tolerance", "0.005,1", "--seed", "-1"],
            &["--seed", "0 …"],
        ),
        (
            &["verify", "--tolerance", "0.005,1", "--shard", "-1/2"],
            &["--shard `-1/2`", "0 ≤ I < N"],
        ),
        (
            &["verify", "--tolerance", "-0.005,1"],
            &["--tolerance `-0.005,1`", "non-negative"],
        ),
        (
            &[
                "optimize",
                "cell.toml",
                "--out",
                "n.toml",
                "--tolerance",
                "-1,1",
            ],
            &["--tolerance `-1,1`", "non-negative"],
        ),
        (
            &["simulate", "--video", "x.gif", "--video-fps", "-1"],
            &["--video-fps", "1 … 50"],
        ),
        (
            &["simulate", "--video", "x.gif", "--video-size", "-640x360"],
            &["--video-size", "16 … 4096"],
        ),
    ] {
        let o = fast(dir.path(), args);
        assert_exit2(&o, phrases);
    }
}

// ---- outputs: checked before the work, never an input, never two at one path ----

#[test]
fn optimize_outputs_are_checked_before_the_search_and_never_overwrite_the_cell() {
    let dir = workdir();
    let d = dir.path();
    let small = ["--restarts", "1", "--iterations", "2"];
    let with = |a: &[&'static str]| -> Vec<&'static str> {
        let mut v = vec!["optimize", "cell.toml"];
        v.extend_from_slice(a);
        v.extend_from_slice(&small);
        v
    };
    for (args, phrases) in [
        // Each of these ran the whole search, then wrote over the input or over itself.
        (
            with(&["--out", "cell.toml"]),
            &["--out `cell.toml`", "is an input"][..],
        ),
        (
            with(&["--out", "./isdir/../cell.toml"]),
            &["--out", "is an input"],
        ),
        (
            with(&["--out", "n.toml", "--plot", "cell.toml"]),
            &["--plot `cell.toml`", "is an input"],
        ),
        // `--out new.png`: the default plot is the same file.
        (
            with(&["--out", "new.png"]),
            &["--out and --plot both name `new.png`"],
        ),
        (
            with(&["--out", "n.toml", "--plot", "n.toml"]),
            &["--out and --plot both name"],
        ),
        (with(&["--out", "isdir"]), &["--out `isdir`"]),
        (
            with(&["--out", "n.toml", "--plot", "isdir"]),
            &["--plot `isdir`"],
        ),
        (with(&["--out", "file/n.toml"]), &["--out `file/n.toml`"]),
        // `--plot` was silently ignored with `--evaluate`.
        (
            vec![
                "optimize",
                "cell.toml",
                "--evaluate",
                "c.jsonl",
                "--plot",
                "p.png",
            ],
            &["--plot", "--evaluate"],
        ),
    ] {
        let o = fast(d, &args);
        assert_exit2(&o, phrases);
    }
    assert_eq!(
        std::fs::read_to_string(d.join("cell.toml")).unwrap(),
        default_toml()
    );
    for f in ["n.toml", "new.png", "n.png"] {
        assert!(!d.join(f).exists(), "{f} written");
    }
    assert_no_temp_files(d);
}

#[test]
fn evaluate_reads_are_located_at_their_line() {
    let dir = workdir();
    let d = dir.path();
    std::fs::write(
        d.join("c.jsonl"),
        b"{\"bins\": {\"red\": [0.9, 0.0, 0.0]}}\n{\"id\": \"\xff\"}\n",
    )
    .unwrap();
    let o = fast(d, &["optimize", "cell.toml", "--evaluate", "c.jsonl"]);
    assert_exit2(&o, &["`c.jsonl` line 2: not UTF-8 text"]);
    let o = fast(d, &["optimize", "cell.toml", "--evaluate", "isdir"]);
    assert_exit2(&o, &["`isdir` is a directory"]);
}

#[test]
fn verify_outputs_that_collide_or_name_an_input_are_refused_before_the_work() {
    let dir = workdir();
    let d = dir.path();
    std::fs::create_dir(d.join("a")).unwrap();
    std::fs::create_dir(d.join("b")).unwrap();
    std::fs::write(d.join("a/cell.toml"), default_toml()).unwrap();
    std::fs::write(d.join("b/cell.toml"), default_toml()).unwrap();
    let v = |a: &[&'static str]| -> Vec<&'static str> {
        let mut x = vec!["verify", "--no-sim", "--no-fix"];
        x.extend_from_slice(a);
        x
    };
    for (args, phrases) in [
        // Both were written, the second over the first.
        (
            v(&["cell.toml", "--html", "r.html", "--junit", "r.html"]),
            &["--junit and --html both name `r.html`"][..],
        ),
        (
            v(&["cell.toml", "--gltf", "r.xml", "--junit", "r.xml"]),
            &["--junit and --gltf both name `r.xml`"],
        ),
        // Two cells with one file stem: one glTF overwrote the other.
        (
            v(&["a/cell.toml", "b/cell.toml", "--gltf", "x.glb"]),
            &["give the cells different file names", "x-cell.glb"],
        ),
        (
            v(&["cell.toml", "--junit", "cell.toml"]),
            &["--junit `cell.toml` is an input"],
        ),
        (
            v(&["cell.toml", "--html", "isdir/../file/r.html"]),
            &["--html"],
        ),
        (v(&["cell.toml", "--gltf", "isdir"]), &["--gltf `isdir`"]),
        // The tolerance run found a bad --junit only after every sample.
        (
            vec![
                "verify",
                "--tolerance",
                "0.005,1",
                "--samples",
                "1000",
                "--junit",
                "isdir",
                "cell.toml",
            ],
            &["--junit `isdir`", "it is a directory"],
        ),
    ] {
        let o = timed(d, &args, Duration::from_secs(3));
        assert_exit2(&o, phrases);
    }
    assert_no_temp_files(d);
    assert_eq!(
        std::fs::read_to_string(d.join("cell.toml")).unwrap(),
        default_toml()
    );
}

#[test]
fn simulate_checks_plots_and_the_video_path_before_the_run() {
    let dir = workdir();
    let d = dir.path();
    std::fs::create_dir(d.join("v.gif")).unwrap();
    for (args, phrases) in [
        // `--plots` was checked only after the whole simulation.
        (
            &["simulate", "--duration", "60", "--plots", "file"][..],
            &["--plots `file` is a file, not a directory"][..],
        ),
        (
            &[
                "simulate",
                "--duration",
                "60",
                "--video",
                "x.png",
                "--gltf",
                "x.png",
            ],
            &["--gltf and --video both name `x.png`"],
        ),
        (
            &["simulate", "--duration", "60", "--video", "v.gif"],
            &["--video `v.gif`", "it is a directory"],
        ),
    ] {
        let o = timed(d, args, Duration::from_secs(3));
        assert_exit2(&o, phrases);
    }
    assert_no_temp_files(d);
}

// ---- merge: shard files that do not fit their header, named by file and line ----

fn shard(dir: &Path, spec: &str, seed: &str, name: &str) -> String {
    let o = run_in(
        dir,
        &[
            "verify",
            "--tolerance",
            "0.005,1",
            "--samples",
            "4",
            "--seed",
            seed,
            "--shard",
            spec,
            "cell.toml",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    std::fs::write(dir.join(name), &text).unwrap();
    text
}

#[test]
fn merge_refuses_shards_that_do_not_fit_and_names_the_file() {
    let dir = workdir();
    let d = dir.path();
    shard(d, "0/2", "1", "s0");
    let s1 = shard(d, "1/2", "1", "s1");
    shard(d, "1/2", "2", "seed2");
    let o = fast(d, &["merge", "s0", "s1"]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    let lines: Vec<&str> = s1.lines().collect();
    let header: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    let record: serde_json::Value = serde_json::from_str(lines[1]).unwrap();
    let with_record = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut r = record.clone();
        f(&mut r);
        format!("{}\n{}\n{}\n", lines[0], r, lines[2])
    };
    let with_header = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut h = header.clone();
        f(&mut h);
        format!("{h}\n{}\n", lines[1..].join("\n"))
    };
    let cases: Vec<(String, &[&str])> = vec![
        // Each of these three panicked (index out of bounds in the summary).
        (
            with_record(&|r| r["offsets"] = serde_json::json!([[0.0, 0.0, 0.0]])),
            &["`bad` line 2", "1 part offsets, the header lists"],
        ),
        (
            with_record(&|r| {
                let n = r["margins"].as_array().unwrap().len();
                r["margins"] = serde_json::json!(vec![[0.1]; n]);
            }),
            &["`bad` line 2", "margins"],
        ),
        // These were summarised as if valid.
        (
            with_record(&|r| r["margins"] = serde_json::json!([])),
            &["`bad` line 2", "margins for 0 targets"],
        ),
        (
            with_record(&|r| {
                let n = r["offsets"].as_array().unwrap().len();
                r["offsets"] = serde_json::json!(vec![[1e300, 0.0, 0.0]; n]);
            }),
            &["`bad` line 2", "beyond 3σ"],
        ),
        (
            with_record(&|r| r["index"] = serde_json::json!(0)),
            &["`bad` line 2", "not in shard 1/2"],
        ),
        (
            with_record(&|r| r["extra"] = serde_json::json!(1)),
            &["`bad` line 2", "unknown field `extra`"],
        ),
        (
            with_header(&|h| h["shard"] = serde_json::json!({"index": 5, "count": 2})),
            &["`bad` line 1", "shard 5/2"],
        ),
        (
            with_header(&|h| h["samples"] = serde_json::json!(0)),
            &["`bad` line 1", "sample count is 0"],
        ),
        (s1[..s1.len() / 2].to_string(), &["`bad` line"]),
    ];
    for (text, phrases) in &cases {
        std::fs::write(d.join("bad"), text).unwrap();
        let o = fast(d, &["merge", "s0", "bad"]);
        assert_exit2(&o, phrases);
    }
    std::fs::write(d.join("bad"), b"\xff\xfe\n").unwrap();
    let o = fast(d, &["merge", "s0", "bad"]);
    assert_exit2(&o, &["`bad` line 1: not UTF-8 text"]);
    // Across files: both are named.
    let o = fast(d, &["merge", "s0", "s1", "s1"]);
    assert_exit2(&o, &["is in both `s1` and `s1`"]);
    let o = fast(d, &["merge", "s0", "seed2"]);
    assert_exit2(
        &o,
        &[
            "`s0` and `seed2` are not shards of one run",
            "different seeds",
        ],
    );
    let o = fast(d, &["merge", "s0", "s1", "--junit", "s1"]);
    assert_exit2(&o, &["--junit `s1` is an input"]);
    let o = fast(d, &["merge", "s0", "s1", "--junit", "isdir"]);
    assert_exit2(&o, &["--junit `isdir`"]);
    let o = fast(d, &["merge", "isdir"]);
    assert_exit2(&o, &["`isdir` is a directory"]);
}
