//! Issue 23: the report a designer reads at a glance.
//!
//! - Per-target clearance: every target's clearance was 0.052 m, the shoulder against
//!   the floor, a pair no configuration changes. Now each target reports its closest
//!   pair that can change, and the constant pairs are checked once, as a layout check.
//!   With the real geometry every target then read the upper arm's housing on the
//!   joint-2 axis over the floor (0.050–0.052 m): the rule now goes piece by piece.
//! - Plot labels overlapped each other and the outlines ("bin green", "the conveyor"
//!   and "bin red" printed on top of each other). The layout (both sizes), the
//!   pick-height section, the histogram and the report's charts are measured here for
//!   the default cell and two obstacle cells: no label covers ink of the unlabelled
//!   picture or another label, and none is smaller than 11 px (`workspace`'s views and
//!   sections: an ignored test, not passing yet).
//! - The HTML report is opened in headless Chromium when it is installed (see
//!   `chromium_*` below; without it the test says it was skipped).

use std::path::{Path, PathBuf};

use celldesign::collision::{CollisionModel, LinkId, Scratch};
use celldesign::math::Joints;
use celldesign::model::Cell;
use celldesign::report::{LabelBox, Plot, PlotScene, SectionData, SectionPlane};
use celldesign::spec::{default_cell, load_cell_file};
use celldesign::verify::{CheckKind, Outcome, Subject, evaluate, pair_name};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::cli::{repo, run_in, stderr, stdout};

fn cell(rel: &str) -> Cell {
    load_cell_file(&repo(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The cells of the label test: the default cell and two with obstacles.
const CELLS: [&str; 3] = [
    "cells/default.toml",
    "tests/data/verify/obstacle_in_path.toml",
    "tests/data/motion/guard_wall.toml",
];

// ---------------------------------------------------------------- clearances

/// The constant-pair rule agrees with the geometry: a pair it calls constant has the
/// same clearance at 200 random configurations (to 1e-9 m), and every moving link has
/// some pair it does not call constant whose clearance changes.
#[test]
fn issue_23_constant_pairs_do_not_change_with_the_configuration() {
    for rel in [
        "cells/default.toml",
        "tests/data/motion/robot_on_plate.toml",
    ] {
        let cell = cell(rel);
        let col = CollisionModel::new(&cell).unwrap();
        let mut s = Scratch::default();
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        let qs: Vec<Joints> = (0..200)
            .map(|_| std::array::from_fn(|_| rng.random_range(-3.1..3.1)))
            .collect();
        let mut constant = 0;
        for link in LinkId::ALL {
            for (b, body) in col.bodies().iter().enumerate() {
                if !col.pair_is_constant(link, body) {
                    continue;
                }
                constant += 1;
                let only = |l: LinkId, x: &celldesign::collision::CellBody| {
                    l == link && std::ptr::eq(x, &col.bodies()[b])
                };
                let home = col
                    .min_clearance_where(&cell.targets.home, &mut s, only)
                    .unwrap()
                    .clearance_m;
                for q in &qs {
                    let c = col
                        .min_clearance_where(q, &mut s, only)
                        .unwrap()
                        .clearance_m;
                    assert!(
                        (c - home).abs() < 1e-9,
                        "{rel}: {link} ↔ {} called constant: {home} at home, {c} at {q:?}",
                        body.id
                    );
                }
            }
        }
        // Base column × every body, and the shoulder × the floor (× the plate).
        let expect = col.bodies().len() + if rel.contains("plate") { 2 } else { 1 };
        assert_eq!(constant, expect, "{rel}");
    }
}

/// No target's clearance is a constant pair; the constant ones are checked once, under
/// layout, and the default cell's targets no longer all read 0.052 m.
#[test]
fn issue_23_no_per_target_clearance_is_a_constant_pair() {
    for rel in [
        "cells/default.toml",
        "tests/data/motion/robot_on_plate.toml",
    ] {
        let cell = cell(rel);
        let col = CollisionModel::new(&cell).unwrap();
        let mut constant: Vec<String> = Vec::new();
        for &l in &LinkId::ALL {
            for (i, b) in col.bodies().iter().enumerate() {
                if col.pair_is_constant(l, b) {
                    let p = celldesign::collision::CellPair {
                        link: l,
                        body: i,
                        clearance_m: 0.0,
                    };
                    constant.push(pair_name(&col, &p));
                }
            }
        }
        let ev = evaluate(&cell, false).unwrap();
        assert!(ev.targets.len() >= 9, "{rel}");
        let mut values = Vec::new();
        for t in &ev.targets {
            let pair = t.margins.clearance_pair.as_deref().expect("a pair");
            assert!(
                !pair.starts_with("base column") && !pair.starts_with("shoulder ↔ the floor"),
                "{rel}: {} reports the constant pair {pair}",
                t.label
            );
            assert!(
                !constant.iter().any(|c| c == pair),
                "{rel}: {} reports the constant pair {pair}",
                t.label
            );
            values.push(t.margins.clearance_m.unwrap());
        }
        let distinct = {
            let mut v: Vec<i64> = values.iter().map(|c| (c * 1e4).round() as i64).collect();
            v.sort();
            v.dedup();
            v.len()
        };
        assert!(distinct >= 3, "{rel}: clearances {values:?}");
        let mounting: Vec<_> = ev
            .findings
            .iter()
            .filter(|f| f.check == CheckKind::Layout && f.subject == Subject::RobotMounting)
            .collect();
        assert_eq!(mounting.len(), 1, "{rel}");
        assert_eq!(mounting[0].outcome, Outcome::Pass, "{rel}");
        assert!(
            mounting[0].message.contains("shoulder ↔"),
            "{rel}: {}",
            mounting[0].message
        );
    }
    // The default cell: the real shoulder housing 0.038 m above the floor, checked once.
    let ev = evaluate(&default_cell(), false).unwrap();
    let m = ev
        .findings
        .iter()
        .find(|f| f.subject == Subject::RobotMounting)
        .unwrap();
    assert!(
        m.message.contains("shoulder ↔ the floor, 0.038 m"),
        "{}",
        m.message
    );
}

/// With the real geometry every target of the default cell read "upper arm ↔ the floor",
/// 0.050–0.052 m: the upper arm's shoulder-side housing, centred on the joint-2 axis,
/// which hardly moves with the configuration. The rule goes piece by piece: the housing
/// is left out (checked once, under layout), the rest of the upper arm still counts, and
/// each target names what moves near it.
#[test]
fn issue_23_per_target_clearance_is_not_the_housing_on_the_joint_2_axis() {
    let ev = evaluate(&default_cell(), false).unwrap();
    let row = |label: &str| {
        let t = ev
            .targets
            .iter()
            .find(|t| t.label == label)
            .unwrap_or_else(|| panic!("no target {label}"));
        (
            t.margins.clearance_pair.clone().expect("a pair"),
            t.margins.clearance_m.expect("a clearance"),
        )
    };
    let (pick_pair, pick_m) = row("pick");
    assert_eq!(pick_pair, "tcp tip ↔ the conveyor (belt)");
    assert!((pick_m - 0.060).abs() < 0.005, "pick {pick_m}");
    let (home_pair, home_m) = row("home");
    assert!(
        home_pair.starts_with("tcp tip ↔ the conveyor"),
        "{home_pair}"
    );
    assert!((home_m - 0.172).abs() < 0.01, "home {home_m}");
    // The drops: the upper arm's tube over the floor, 0.2 m, not its housing at 0.05 m.
    let (drop_pair, drop_m) = row("bin 'red' drop");
    assert_eq!(drop_pair, "upper arm ↔ the floor");
    assert!((0.15..0.3).contains(&drop_m), "drop {drop_m}");
    let values: Vec<f64> = ev
        .targets
        .iter()
        .map(|t| t.margins.clearance_m.unwrap())
        .collect();
    let spread = values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - values.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(spread > 0.1, "{values:?}");
}

/// A robot mounted so low that its shoulder clears the floor by less than the
/// threshold fails the mounting check (and only it names the pair).
#[test]
fn issue_23_a_shoulder_too_close_to_the_floor_fails_the_mounting_check() {
    let mut cell = default_cell();
    // The shoulder housing's underside is 0.0383 m above the base plane: put the floor
    // 0.031 m up, 0.0073 m below it (the threshold is 0.01 m).
    cell.floor_z_m = Some(0.031);
    let col = CollisionModel::new(&cell).unwrap();
    let _ = col;
    let ev = evaluate(&cell, false).unwrap();
    let m = ev
        .findings
        .iter()
        .find(|f| f.subject == Subject::RobotMounting)
        .expect("a mounting finding");
    assert_eq!(m.outcome, Outcome::Fail, "{}", m.message);
    assert!(
        m.message.contains("shoulder ↔ the floor is 0.007 m"),
        "{}",
        m.message
    );
}

// ---------------------------------------------------------------- labels

/// Asserts the label rule on one plot and returns how many labels it has.
fn check_labels(what: &str, plot: &Plot) -> usize {
    let img = image::load_from_memory(&plot.png).unwrap().to_rgb8();
    let (w, h) = (img.width() as i32, img.height() as i32);
    let ls: &[LabelBox] = &plot.labels;
    for (i, a) in ls.iter().enumerate() {
        // plotters draws (and writes into the SVG) text at size / 1.24 px.
        assert!(
            f64::from(a.size_px) / 1.24 >= 11.0,
            "{what}: `{}` is {:.1} px",
            a.text,
            f64::from(a.size_px) / 1.24
        );
        assert!(
            a.rect[0] >= 0 && a.rect[1] >= 0 && a.rect[2] <= w && a.rect[3] <= h,
            "{what}: `{}` outside the picture: {:?}",
            a.text,
            a.rect
        );
        assert_eq!(
            a.covered_px, 0,
            "{what}: `{}` at {:?} covers {} px of outlines or data",
            a.text, a.rect, a.covered_px
        );
        for b in &ls[i + 1..] {
            assert!(
                !celldesign::report::labels::intersects(a.rect, b.rect),
                "{what}: `{}` {:?} and `{}` {:?} overlap",
                a.text,
                a.rect,
                b.text,
                b.rect
            );
        }
        // The text really is drawn in its box: dark pixels inside it.
        let ink = (a.rect[1]..a.rect[3])
            .flat_map(|y| (a.rect[0]..a.rect[2]).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x as u32, y as u32).0.iter().any(|&c| c < 200))
            .count();
        assert!(
            ink > 10,
            "{what}: `{}` is not drawn at {:?}",
            a.text,
            a.rect
        );
    }
    // The SVG carries the same labels.
    for l in ls {
        assert!(
            plot.svg.contains(&l.text.replace('&', "&amp;")),
            "{what}: `{}` missing from the SVG",
            l.text
        );
    }
    ls.len()
}

#[test]
fn issue_23_no_plot_label_overlaps_a_label_an_outline_or_the_data() {
    let mut total = 0;
    for rel in CELLS {
        let c = cell(rel);
        // The layout, as the HTML report draws it and as `optimize` does (a bin moved).
        let p = celldesign::optimize::layout_plot(&c, &c, "layout", (760, 600)).unwrap();
        let n = check_labels(&format!("{rel} layout"), &p);
        assert!(n >= c.bins.len() + 3, "{rel}: {n} labels");
        total += n;
        let mut moved = c.clone();
        moved.bins[0].world_from_bin.translation.vector.y += 0.15;
        let p = celldesign::optimize::layout_plot(
            &c,
            &moved,
            "before/after",
            celldesign::optimize::BEFORE_AFTER_PX,
        )
        .unwrap();
        total += check_labels(&format!("{rel} before/after"), &p);
        // The report's reachability section at pick height.
        let p = celldesign::report::pick_height_section(&c)
            .unwrap()
            .unwrap();
        total += check_labels(&format!("{rel} pick-height section"), &p);
    }
    // `simulate`'s cycle-time histogram.
    let p = celldesign::report::cycle_time_histogram(
        "cycle_time",
        "Cycle time",
        3.0,
        0.1,
        &[1, 4, 9, 12, 7, 3, 1],
        3.32,
    )
    .unwrap();
    total += check_labels("histogram", &p);
    assert!(total >= 40, "{total} labels checked");
}

/// The text boxes (font metrics of the bundled font) and rectangles of one of the
/// report's inline SVG charts, from its markup.
type TextBoxes = Vec<(String, [f64; 4])>;

fn svg_boxes(svg: &str) -> (TextBoxes, Vec<[f64; 4]>) {
    celldesign::report::register_font();
    let attr = |tag: &str, name: &str| -> Option<f64> {
        let tag = format!(" {tag}");
        let k = format!(" {name}=\"");
        let i = tag.find(&k)? + k.len();
        tag[i..].split('"').next()?.parse().ok()
    };
    let mut texts = Vec::new();
    let mut rects = Vec::new();
    for part in svg.split('<').skip(1) {
        if let Some(rest) = part.strip_prefix("text ") {
            let (tag, content) = rest.split_once('>').unwrap();
            let content = content
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&#39;", "'")
                .replace("&quot;", "\"")
                .replace("&amp;", "&");
            let (x, y) = (attr(tag, "x").unwrap(), attr(tag, "y").unwrap());
            let w = f64::from(celldesign::report::text_size(&content, 12).0);
            let x0 = if tag.contains("text-anchor=\"end\"") {
                x - w
            } else if tag.contains("text-anchor=\"middle\"") {
                x - 0.5 * w
            } else {
                x
            };
            // DejaVu Sans: ascent 0.76 em, descent 0.24 em.
            texts.push((content, [x0, y - 0.76 * 12.0, x0 + w, y + 0.24 * 12.0]));
        } else if let Some(tag) = part.strip_prefix("rect ") {
            let (x, y) = (attr(tag, "x").unwrap(), attr(tag, "y").unwrap());
            let (w, h) = (attr(tag, "width").unwrap(), attr(tag, "height").unwrap());
            if w > 0.0 && h > 0.0 {
                rects.push([x, y, x + w, y + h]);
            }
        }
    }
    (texts, rects)
}

fn overlap(a: [f64; 4], b: [f64; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// The HTML report's bar charts (cycle time, clearance per target): no text box
/// overlaps another or a bar, for the three cells.
#[test]
fn issue_23_report_charts_have_no_overlapping_text() {
    let mut n = 0;
    for rel in CELLS {
        let dir = tempfile::tempdir().unwrap();
        let o = run_in(
            dir.path(),
            &[
                "verify",
                &repo(rel).display().to_string(),
                "--no-sim",
                "--html",
                "r.html",
            ],
        );
        assert!(o.status.code().is_some_and(|c| c <= 1), "{}", stderr(&o));
        let html = std::fs::read_to_string(dir.path().join("r.html")).unwrap();
        let svgs: Vec<&str> = html
            .split("<svg ")
            .skip(1)
            .map(|s| s.split("</svg>").next().unwrap())
            .collect();
        assert_eq!(svgs.len(), 2, "{rel}");
        for svg in svgs {
            assert!(svg.contains("font-size=\"12\""), "{rel}: text ≥ 11 px");
            let (texts, rects) = svg_boxes(svg);
            for (i, (t, a)) in texts.iter().enumerate() {
                for (u, b) in &texts[i + 1..] {
                    assert!(
                        !overlap(*a, *b),
                        "{rel}: `{t}` {a:?} and `{u}` {b:?} overlap"
                    );
                }
                for r in &rects {
                    assert!(!overlap(*a, *r), "{rel}: `{t}` {a:?} covers the bar {r:?}");
                }
                n += 1;
            }
        }
    }
    assert!(n > 60, "{n} texts");
}

/// `workspace --plots`: the three views and the sections. In the side views of a coarse
/// map the data leaves the bins' labels no room inside the plot: they go to the
/// picture's margins, with a leader line.
#[test]
fn issue_23_workspace_plot_labels_overlap_nothing() {
    use celldesign::workspace::{OrientationSet, compute_reach_map, map_grid};
    let mut total = 0;
    for rel in CELLS {
        let c = cell(rel);
        let col = CollisionModel::new(&c).unwrap();
        let grid = map_grid(&col, &c.tool.flange_from_tcp, c.floor_z_m, 0.1);
        let map = compute_reach_map(
            &col,
            &c.tool.flange_from_tcp,
            &c.targets.world_from_tcp_down,
            grid.clone(),
            OrientationSet::sphere(6, 2),
            &|_| {},
        )
        .unwrap();
        let occ = map.reachable();
        let scene = PlotScene::from_cell(&c, &col);
        for p in celldesign::report::workspace_views(&grid, &occ, &scene).unwrap() {
            total += check_labels(&format!("{rel} view {}", p.name), &p);
        }
        let pick_z = c.pick_pose_world().translation.vector.z;
        let drop_z = c.bins[0].drop_point_world().z;
        for (name, plane) in [
            ("xz", SectionPlane::Y(0.0)),
            ("pick", SectionPlane::Z(pick_z)),
            ("drop", SectionPlane::Z(drop_z)),
        ] {
            if let Some(p) = celldesign::report::section(
                &grid,
                SectionData::Index(&map),
                plane,
                name,
                "Reachability index",
                &scene,
            )
            .unwrap()
            {
                total += check_labels(&format!("{rel} section {name}"), &p);
            }
        }
    }
    assert!(total >= 20, "{total} labels checked");
}

// ---------------------------------------------------------------- browser

/// Chromium's path, or `None` (then the browser tests print that they were skipped).
fn chromium() -> Option<PathBuf> {
    [
        "/usr/bin/chromium",
        "/usr/bin/chromium-browser",
        "/usr/bin/google-chrome",
    ]
    .iter()
    .map(PathBuf::from)
    .find(|p| p.exists())
}

/// What the probe script reports about a page.
#[derive(Debug, serde::Deserialize)]
struct Probe {
    errors: Vec<String>,
    verdict_bottom: f64,
    verdict_text: String,
    layout_top: f64,
    layout_bottom: f64,
    layout_loaded: bool,
    images_broken: usize,
    text: String,
}

/// Opens `page` (a file) at 1280 × 900 in headless Chromium, with a probe script
/// added to a copy of it that records load errors and measures the verdict and the
/// layout picture, and returns the probe's report and Chromium's console lines.
fn open_in_chromium(chrome: &Path, page: &Path, image_only: bool) -> (Probe, String) {
    let dir = tempfile::tempdir().unwrap();
    let probe = r#"<script>
window.__errors = [];
window.addEventListener('error', function (e) {
  window.__errors.push(String(e.message || (e.target && (e.target.src || e.target.tagName)) || 'error'));
}, true);
window.addEventListener('load', function () {
  var v = document.getElementById('verdict');
  var l = document.querySelector('img[id^="layout"]') || document.querySelector('img');
  var imgs = Array.prototype.slice.call(document.images);
  var r = v ? v.getBoundingClientRect() : {bottom: -1};
  var q = l ? l.getBoundingClientRect() : {top: -1, bottom: -1};
  var out = {
    errors: window.__errors,
    verdict_bottom: r.bottom, verdict_text: v ? v.textContent : '',
    layout_top: q.top, layout_bottom: q.bottom,
    layout_loaded: !!(l && l.complete && l.naturalWidth > 0),
    images_broken: imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); }).length,
    text: document.body.textContent
  };
  var pre = document.createElement('pre');
  pre.id = '__probe';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>"#;
    let copy = dir.path().join("probe.html");
    let html = if image_only {
        let src = std::fs::read(page).unwrap();
        format!(
            "<!DOCTYPE html><html><head><meta charset=\"utf-8\"/>{probe}</head><body style=\"margin:0\"><p id=\"verdict\">optimize</p><img id=\"layout\" src=\"data:image/png;base64,{}\"/></body></html>",
            celldesign::report::base64(&src)
        )
    } else {
        let text = std::fs::read_to_string(page).unwrap();
        text.replacen("<head>", &format!("<head>{probe}"), 1)
    };
    std::fs::write(&copy, html).unwrap();
    let run = |target: &Path, dump: bool| {
        let profile = tempfile::tempdir().unwrap();
        let mut cmd = std::process::Command::new(chrome);
        cmd.args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1280,900",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()));
        if dump {
            cmd.arg("--dump-dom");
        }
        cmd.arg(format!("file://{}", target.display()));
        let o = cmd.output().expect("chromium runs");
        (stdout(&o), stderr(&o))
    };
    // The probe copy for the measurements; the page itself for its console.
    let (dom, _) = run(&copy, true);
    let (_, console) = run(page, true);
    let json = dom
        .split("<pre id=\"__probe\">")
        .nth(1)
        .and_then(|s| s.split("</pre>").next())
        .unwrap_or_else(|| {
            panic!(
                "no probe output in the DOM of {}:\n{dom:.2000}",
                page.display()
            )
        });
    let json = json
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    let probe: Probe = serde_json::from_str(&json).unwrap_or_else(|e| panic!("{e}: {json:.500}"));
    (probe, console)
}

/// Console errors of a page, from Chromium's log (`CONSOLE` lines of level error).
fn console_errors(console: &str) -> Vec<&str> {
    console
        .lines()
        .filter(|l| l.contains("CONSOLE") && (l.contains(":ERROR:") || l.contains("Uncaught")))
        .collect()
}

fn assert_report_reads_at_a_glance(chrome: &Path, page: &Path, json: &serde_json::Value) {
    let (p, console) = open_in_chromium(chrome, page, false);
    let what = page.display();
    assert!(p.errors.is_empty(), "{what}: errors {:?}", p.errors);
    assert!(console_errors(&console).is_empty(), "{what}: {console}");
    assert_eq!(p.images_broken, 0, "{what}");
    assert!(p.layout_loaded, "{what}: the layout picture did not load");
    assert!(
        p.verdict_bottom > 0.0 && p.verdict_bottom <= 900.0,
        "{what}: verdict at {}",
        p.verdict_bottom
    );
    assert!(
        p.layout_top >= 0.0 && p.layout_bottom <= 900.0,
        "{what}: layout at {}…{} px, not all in the first 900 px",
        p.layout_top,
        p.layout_bottom
    );
    let outcome = json["outcome"].as_str().unwrap().to_uppercase();
    assert_eq!(p.verdict_text, outcome, "{what}");
    // Every finding of the JSON is in the page, with its binding and fix.
    let text: String = p.text.split_whitespace().collect::<Vec<_>>().join(" ");
    let norm = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut n = 0;
    for cell in json["cells"].as_array().unwrap() {
        for f in cell["findings"].as_array().unwrap() {
            for key in ["message", "binding", "fix"] {
                if let Some(s) = f[key].as_str() {
                    assert!(
                        text.contains(&norm(s)),
                        "{what}: {key} `{s}` not in the page"
                    );
                }
            }
            n += 1;
        }
    }
    assert!(n > 10, "{what}: {n} findings");
}

/// Writes a report with `args` (plus `--format json --html report.html`) for `cell`
/// in `dir` and returns the JSON.
fn write_report(dir: &Path, cell: &str, extra: &[&str], expect: i32) -> serde_json::Value {
    let mut args = vec!["verify", cell, "--format", "json", "--html", "report.html"];
    args.extend_from_slice(extra);
    let o = run_in(dir, &args);
    assert_eq!(o.status.code(), Some(expect), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

#[test]
fn issue_23_chromium_reports_show_verdict_and_layout_on_the_first_screen() {
    let Some(chrome) = chromium() else {
        println!(
            "SKIPPED: chromium is not installed (apt-get install chromium); the browser checks did not run"
        );
        return;
    };
    let cases: [(&str, &[&str], i32); 3] = [
        ("cells/default.toml", &["--no-sim"], 0),
        ("cells/default.toml", &["--sim-duration", "30"], 0),
        ("tests/data/verify/bin_out_of_reach.toml", &["--no-sim"], 1),
    ];
    for (rel, extra, code) in cases {
        let dir = tempfile::tempdir().unwrap();
        let json = write_report(dir.path(), &repo(rel).display().to_string(), extra, code);
        assert_report_reads_at_a_glance(&chrome, &dir.path().join("report.html"), &json);
    }
    // `optimize`'s before/after view.
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("view.png");
    std::fs::write(
        &png,
        celldesign::optimize::top_view(
            &cell("cells/default.toml"),
            &cell("tests/data/optimize/robot_back.toml"),
            "before (grey) and after",
        )
        .unwrap(),
    )
    .unwrap();
    let (p, console) = open_in_chromium(&chrome, &png, true);
    assert!(
        p.errors.is_empty() && console_errors(&console).is_empty(),
        "{p:?}"
    );
    assert!(p.layout_loaded && p.layout_bottom <= 900.0, "{p:?}");
}
