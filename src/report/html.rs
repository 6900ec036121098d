//! The HTML report of a `verify` run (`verify --html`): one self-contained file, with
//! inline CSS, inline SVG plots and PNG pictures as `data:` URIs, and no scripts.
//!
//! It is written from the same [`VerifyReport`] the JSON report serialises: the
//! findings table shows each finding's serde fields (check, subject, outcome, message,
//! binding, fix, and any further field a finding carries under "details"), so what the
//! JSON holds the HTML holds. The markup is XHTML-compatible (every element closed,
//! every attribute quoted, all text escaped), so an XML parser reads it too.

use std::fmt::Write as _;

use crate::verify::{CellReport, CheckKind, Finding, Outcome, Section, VerifyReport};

/// What a cell's section shows besides its report.
#[derive(Clone, Debug, Default)]
pub struct HtmlExtras {
    /// The layout seen from above (PNG).
    pub layout_png: Option<Vec<u8>>,
    /// The camera frame at the pick (PNG) and what it shows, in words.
    pub camera_png: Option<(Vec<u8>, String)>,
    /// The reachability section at pick height with the targets (PNG), and its caption.
    pub reach_png: Option<(Vec<u8>, String)>,
    /// A link to the cell's glTF scene (relative to the HTML file).
    pub gltf_href: Option<String>,
}

/// Escapes text for HTML element content and attribute values.
pub fn html_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c if c.is_control() && c != '\n' && c != '\t' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        out.push(A[(n >> 18) as usize & 63] as char);
        out.push(A[(n >> 12) as usize & 63] as char);
        out.push(if chunk.len() > 1 {
            A[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        out.push(if chunk.len() > 2 {
            A[n as usize & 63] as char
        } else {
            '='
        });
    }
    out
}

const CSS: &str = "body{font-family:'DejaVu Sans',Arial,sans-serif;margin:1em 1.5em;color:#222;max-width:1240px;font-size:15px}\
h1{font-size:1.5em;margin:.2em 0 .3em}h2{margin-top:1.4em;border-bottom:1px solid #ccc;font-size:1.3em}\
h3{margin:1em 0 .4em;font-size:1.1em}\
table{border-collapse:collapse;margin:.5em 0;font-size:.9em}\
th,td{border:1px solid #ccc;padding:3px 7px;text-align:left;vertical-align:top}\
th{background:#f0f0f0}td.num{text-align:right;font-variant-numeric:tabular-nums}\
.verdict{display:inline-block;padding:.2em .7em;border-radius:4px;font-weight:bold;color:#fff}\
.pass{background:#2c8a2c}.fail{background:#c62828}.warn{background:#d98c00}.skipped{background:#777}.error{background:#6a1b9a}\
td.pass,td.fail,td.warn,td.skipped{color:#fff;font-weight:bold;text-align:center}\
td.low{background:#fde0e0}\
.verdict-line{font-size:1.25em;margin:.3em 0 .6em}\
.lead{display:flex;flex-wrap:wrap;gap:1.2em;align-items:flex-start}\
.lead .text{flex:1 1 420px;min-width:360px}.lead figure{margin:0}\
ol.failures{padding-left:1.4em;margin:.3em 0}ol.failures li{margin:.2em 0 .7em}\
.binding,.fix,.cause{font-size:.9em;margin-top:.15em}.fix{color:#1b5e20}.cause{color:#555}\
.none{color:#1b5e20;font-weight:bold}\
ul.notes{padding-left:1.2em;margin:.3em 0}\
figure{display:inline-block;margin:.5em 1em .5em 0;vertical-align:top}\
figcaption{font-size:.9em;color:#444;max-width:640px}img{border:1px solid #ccc}\
details{margin:.3em 0;border:1px solid #ddd;border-radius:4px;padding:.2em .6em}\
summary{cursor:pointer;font-weight:bold}details ul{margin:.3em 0;padding-left:1.2em;font-size:.9em}\
details li{margin:.15em 0}\
.small{font-size:.85em;color:#555}";

fn outcome_class(o: Outcome) -> &'static str {
    match o {
        Outcome::Pass => "pass",
        Outcome::Skipped => "skipped",
        Outcome::Warn => "warn",
        Outcome::Fail => "fail",
    }
}

/// A number with `d` decimals after scaling, or an em dash.
fn num(v: Option<f64>, scale: f64, d: usize) -> String {
    v.map_or("—".into(), |x| format!("{:.*}", d, x * scale))
}

/// A numeric table cell, marked `low` when below `min` (in the scaled unit).
fn num_cell(v: Option<f64>, scale: f64, d: usize, min: Option<f64>, extra: &str) -> String {
    let low = matches!((v, min), (Some(x), Some(m)) if x * scale < m);
    format!(
        "<td class=\"num{}\">{}{}</td>",
        if low { " low" } else { "" },
        html_escape(&num(v, scale, d)),
        html_escape(extra)
    )
}

/// A cell's verdict: its CSS class, its badge and what was and was not run.
/// A simulation that was skipped does not turn a pass into "SKIP": the badge says what
/// the checks that ran found, the sentence says what did not run.
pub fn cell_verdict(r: &CellReport) -> (&'static str, &'static str, String) {
    let fails = r
        .findings
        .iter()
        .filter(|f| f.outcome == Outcome::Fail)
        .count();
    let warns = r
        .findings
        .iter()
        .filter(|f| f.outcome == Outcome::Warn)
        .count();
    let sim_ran = r.simulation.is_some();
    let sim_finding = r.findings.iter().any(|f| f.check == CheckKind::Simulation);
    let ran = if sim_ran {
        "static checks and simulation"
    } else if sim_finding {
        "static checks; simulation not run"
    } else {
        "static checks; simulation not reached"
    };
    let warned = match warns {
        0 => String::new(),
        1 => ", 1 warning".into(),
        n => format!(", {n} warnings"),
    };
    if fails > 0 {
        (
            "fail",
            "FAIL",
            format!(
                "{fails} of {} checks failed — {ran}{warned}",
                r.findings.len()
            ),
        )
    } else {
        ("pass", "PASS", format!("{ran}{warned}"))
    }
}

/// The whole report as one HTML document. `extras[i]` belongs to `report.cells[i]`.
pub fn verify_html(report: &VerifyReport, extras: &[HtmlExtras]) -> String {
    let mut h = String::new();
    h += "<!DOCTYPE html>\n<html lang=\"en\" xmlns=\"http://www.w3.org/1999/xhtml\">\n<head>\n";
    h += "<meta charset=\"utf-8\"/>\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n";
    let single = match report.cells.as_slice() {
        [Section::Report(r)] => Some(r),
        _ => None,
    };
    let _ = writeln!(
        h,
        "<title>celldesign verify: {}</title>",
        html_escape(&single.map_or_else(
            || format!("{} cell files", report.cells.len()),
            |r| r.cell.clone()
        ))
    );
    let _ = writeln!(h, "<style>{CSS}</style>\n</head>\n<body>");
    // The run's verdict first, with what was run.
    let overall = report.outcome.as_str();
    let (class, badge, sentence) = match single {
        Some(r) => cell_verdict(r),
        None => {
            let sims = report
                .cells
                .iter()
                .filter(|s| matches!(s, Section::Report(r) if r.simulation.is_some()))
                .count();
            (
                match overall {
                    "pass" => "pass",
                    "fail" => "fail",
                    _ => "error",
                },
                match overall {
                    "pass" => "PASS",
                    "fail" => "FAIL",
                    _ => "ERROR",
                },
                format!(
                    "{} cell files; simulation run for {sims} of them",
                    report.cells.len()
                ),
            )
        }
    };
    let _ = writeln!(
        h,
        "<h1>celldesign verify{}</h1>\n<p class=\"verdict-line\"><span class=\"verdict {class}\" id=\"verdict\">{badge}</span> {} <span class=\"small\">(schema {})</span></p>",
        single.map_or(String::new(), |r| format!(
            ": <code>{}</code> <span class=\"small\">({})</span>",
            html_escape(&r.cell),
            html_escape(&r.source)
        )),
        html_escape(&sentence),
        html_escape(&report.schema),
    );
    let empty = HtmlExtras::default();
    for (k, section) in report.cells.iter().enumerate() {
        let extra = extras.get(k).unwrap_or(&empty);
        match section {
            Section::Error { source, error, .. } => {
                let _ = writeln!(
                    h,
                    "<section class=\"cell\" id=\"cell-{k}\">\n<h2>{}: <span class=\"verdict error\">ERROR</span></h2>\n<p>The cell file could not be verified:</p>\n<pre>{}</pre>\n</section>",
                    html_escape(source),
                    html_escape(error)
                );
            }
            Section::Report(r) => cell_section(&mut h, k, r, extra, single.is_none()),
        }
    }
    h += "<p class=\"small\">Written by celldesign ";
    h += env!("CARGO_PKG_VERSION");
    h += ". Self-contained: no scripts, no external files but the linked glTF scenes.</p>\n</body>\n</html>\n";
    h
}

/// A PNG as an `<img>` shown at its own size (1 image pixel = 1 CSS pixel, so the
/// plot's text keeps the size it was drawn at).
fn png_img(png: &[u8], alt: &str, id: &str) -> String {
    let (w, hgt) = png_size(png).unwrap_or((0, 0));
    format!(
        "<img id=\"{id}\" alt=\"{}\" width=\"{w}\" height=\"{hgt}\" src=\"data:image/png;base64,{}\"/>",
        html_escape(alt),
        base64(png)
    )
}

/// Width and height of a PNG from its IHDR chunk.
fn png_size(png: &[u8]) -> Option<(u32, u32)> {
    if png.len() < 24 || &png[1..4] != b"PNG" {
        return None;
    }
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    Some((be(&png[16..20]), be(&png[20..24])))
}

fn cell_section(h: &mut String, k: usize, r: &CellReport, extra: &HtmlExtras, heading: bool) {
    let (class, badge, sentence) = cell_verdict(r);
    let _ = writeln!(h, "<section class=\"cell\" id=\"cell-{k}\">");
    if heading {
        let _ = writeln!(
            h,
            "<h2>Cell <code>{}</code> ({}): <span class=\"verdict {class}\">{badge}</span> {}</h2>",
            html_escape(&r.cell),
            html_escape(&r.source),
            html_escape(&sentence)
        );
    }
    // The failures with their fixes (or one line saying there are none), beside the
    // layout from above.
    h.push_str("<div class=\"lead\">\n<div class=\"text\">\n");
    failures_list(h, r);
    notes_list(h, r);
    let bound = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{x:.1} cubes/min"));
    let _ = writeln!(
        h,
        "<p class=\"small\">{} gripper; cycle branch {} ({}); throughput bound {} (required {:.1} cubes/min).</p>",
        html_escape(r.gripper.name()),
        html_escape(r.branch.map_or("none", |b| b.label())),
        html_escape(&r.branch_reason),
        bound(r.throughput_bound_per_min),
        r.thresholds.throughput_min_per_min
    );
    if let Some(href) = &extra.gltf_href {
        let _ = writeln!(
            h,
            "<p class=\"small\">3D scene with the certified cycle: <a href=\"{}\">{}</a> (binary glTF: Blender, the three.js editor, Windows 3D Viewer)</p>",
            html_escape(href),
            html_escape(href)
        );
    }
    h.push_str("</div>\n");
    if let Some(png) = &extra.layout_png {
        let _ = writeln!(
            h,
            "<figure class=\"layout\">{}<figcaption>The layout from above: bins in their colours, obstacles hatched, the robot's reach as a ring, the pick and the drops marked.</figcaption></figure>",
            png_img(png, "layout seen from above", &format!("layout-{k}"))
        );
    }
    h.push_str("</div>\n");
    pictures(h, k, r, extra);
    margins_table(h, r);
    cycle_table(h, r);
    simulation_table(h, r);
    passing_groups(h, r);
    h.push_str("</section>\n");
}

/// The failed checks with their causes, binding constraints and fixes, or one line
/// saying there are none.
fn failures_list(h: &mut String, r: &CellReport) {
    let fails: Vec<&Finding> = r
        .findings
        .iter()
        .filter(|f| f.outcome == Outcome::Fail)
        .collect();
    if fails.is_empty() {
        let _ = writeln!(
            h,
            "<h3>Failures</h3>\n<p class=\"none\" id=\"no-failures\">No failures: {} checks ran, none failed.</p>",
            r.findings.len()
        );
    } else {
        let _ = writeln!(
            h,
            "<h3>Failures ({})</h3>\n<ol class=\"failures\">",
            fails.len()
        );
        for f in &fails {
            let _ = write!(
                h,
                "<li class=\"finding failure\"><b>{}</b> <span class=\"small\">{}</span><br/>{}",
                html_escape(f.check.name()),
                html_escape(&f.subject.to_string()),
                html_escape(&f.message)
            );
            if let Some(c) = &f.caused_by {
                let _ = write!(
                    h,
                    "<div class=\"cause\">follows from {}</div>",
                    html_escape(&c.to_string())
                );
            }
            // The binding constraint, unless the message already says it word for word.
            if let Some(b) = f
                .binding
                .as_ref()
                .filter(|b| !f.message.contains(b.as_str()))
            {
                let _ = write!(
                    h,
                    "<div class=\"binding\">binding: {}</div>",
                    html_escape(b)
                );
            }
            if let Some(x) = &f.fix {
                let _ = write!(h, "<div class=\"fix\">fix: {}</div>", html_escape(x));
            }
            h.push_str("</li>\n");
        }
        h.push_str("</ol>\n");
    }
}

/// The warnings and skipped checks, one line each.
fn notes_list(h: &mut String, r: &CellReport) {
    let notes: Vec<&Finding> = r
        .findings
        .iter()
        .filter(|f| matches!(f.outcome, Outcome::Warn | Outcome::Skipped))
        .collect();
    if !notes.is_empty() {
        h.push_str("<ul class=\"notes\">\n");
        for f in notes {
            let _ = writeln!(
                h,
                "<li class=\"finding\"><span class=\"verdict {}\">{}</span> {}</li>",
                outcome_class(f.outcome),
                f.outcome.label(),
                html_escape(&f.message)
            );
        }
        h.push_str("</ul>\n");
    }
}

/// The reachability and camera pictures when given, the cycle-time and clearance plots.
fn pictures(h: &mut String, k: usize, r: &CellReport, extra: &HtmlExtras) {
    h.push_str("<h3>Pictures</h3>\n<div class=\"plots\">\n");
    if let Some((png, what)) = &extra.reach_png {
        let _ = writeln!(
            h,
            "<figure>{}<figcaption>{}</figcaption></figure>",
            png_img(png, "reachability at pick height", &format!("reach-{k}")),
            html_escape(what)
        );
    }
    if let Some((png, what)) = &extra.camera_png {
        let _ = writeln!(
            h,
            "<figure>{}<figcaption>Camera frame at the pick: {}</figcaption></figure>",
            png_img(png, "camera frame at the pick", &format!("camera-{k}")),
            html_escape(what)
        );
    }
    let _ = writeln!(
        h,
        "<figure>{}<figcaption>Cycle time per colour: motion and gripper actuation (s).</figcaption></figure>",
        cycle_svg(r)
    );
    let _ = writeln!(
        h,
        "<figure>{}<figcaption>Per target, the closest approach of the parts that move (m), against the threshold; the pairs no configuration changes, or hardly (a housing on a joint's axis), are checked once, under layout.</figcaption></figure>",
        clearance_svg(r)
    );
    h.push_str("</div>\n");
}

/// The simulation's counts, when it ran.
fn simulation_table(h: &mut String, r: &CellReport) {
    if let Some(s) = &r.simulation {
        let _ = writeln!(
            h,
            "<h3>Simulation</h3>\n<table class=\"simulation\"><tr><th>simulated</th><th>cubes/min</th><th>success</th><th>produced</th><th>picked</th><th>sorted</th><th>mis-sorted</th><th>dropped</th><th>rejected</th><th>contacts</th><th>accounting errors</th><th>stalled</th></tr>\n<tr><td class=\"num\">{:.0} s</td><td class=\"num\">{:.2}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td></tr></table>",
            s.sim_time_s,
            s.cubes_per_min,
            s.accuracy
                .map_or("n/a".into(), |a| format!("{:.1} %", 100.0 * a)),
            s.produced,
            s.picked,
            s.sorted_correctly,
            s.missorted,
            s.dropped,
            s.rejected,
            s.contacts,
            s.accounting_errors,
            if s.stalled { "yes" } else { "no" }
        );
    }
}

/// The passing checks, one collapsed `<details>` group per stage (no script needed),
/// each finding with every serde field it carries.
fn passing_groups(h: &mut String, r: &CellReport) {
    let mut stages: Vec<CheckKind> = r
        .findings
        .iter()
        .filter(|f| f.outcome == Outcome::Pass)
        .map(|f| f.check)
        .collect();
    stages.sort();
    stages.dedup();
    if stages.is_empty() {
        return;
    }
    h.push_str("<h3>Passing checks</h3>\n");
    for stage in stages {
        let rows: Vec<&Finding> = r
            .findings
            .iter()
            .filter(|f| f.outcome == Outcome::Pass && f.check == stage)
            .collect();
        let _ = writeln!(
            h,
            "<details class=\"stage\"><summary>{} ({} passed)</summary>\n<ul>",
            html_escape(stage.name()),
            rows.len()
        );
        for f in rows {
            let details = finding_details(f);
            let _ = writeln!(
                h,
                "<li class=\"finding\">{}{}</li>",
                html_escape(&f.message),
                if details.is_empty() {
                    String::new()
                } else {
                    format!(" <span class=\"small\">({})</span>", html_escape(&details))
                }
            );
        }
        h.push_str("</ul></details>\n");
    }
}

/// The serde fields of a finding beyond check, outcome and message, as `key: value`.
fn finding_details(f: &Finding) -> String {
    const SHOWN: [&str; 3] = ["outcome", "check", "message"];
    let v = serde_json::to_value(f).unwrap_or_default();
    v.as_object()
        .map(|o| {
            o.iter()
                .filter(|(key, val)| !SHOWN.contains(&key.as_str()) && !val.is_null())
                .map(|(key, val)| match val {
                    serde_json::Value::String(s) => format!("{key}: {s}"),
                    other => format!("{key}: {other}"),
                })
                .collect::<Vec<_>>()
                .join("; ")
        })
        .unwrap_or_default()
}

fn margins_table(h: &mut String, r: &CellReport) {
    let t = &r.thresholds;
    h.push_str("<h3>Targets and margins</h3>\n<table class=\"margins\">\n<tr><th>outcome</th><th>target</th><th>branch</th><th>reach slack (m)</th><th>joint slack (°, joint)</th><th>clearance (m)</th><th>closest moving pair</th><th>self-clearance (m)</th><th>manipulability</th><th>singularity (which)</th></tr>\n");
    let _ = writeln!(
        h,
        "<tr class=\"threshold\"><td></td><td>threshold (minimum)</td><td></td><td class=\"num\">{:.3}</td><td class=\"num\">{:.1}</td><td class=\"num\">{:.3}</td><td></td><td class=\"num\">{:.3}</td><td class=\"num\">{:.3}</td><td class=\"num\">{:.2}</td></tr>",
        t.reach_slack_m,
        t.joint_slack_rad.to_degrees(),
        t.clearance_m,
        t.self_clearance_m,
        t.manipulability_min,
        t.singularity_min
    );
    let mut rows: Vec<_> = r.targets.iter().collect();
    rows.sort_by_key(|row| std::cmp::Reverse(row.outcome));
    let deg = 180.0 / std::f64::consts::PI;
    for row in rows {
        let m = &row.margins;
        let _ = writeln!(
            h,
            "<tr class=\"target\"><td class=\"{}\">{}</td><td>{}</td><td>{}</td>{}{}{}<td class=\"small\">{}</td>{}{}{}</tr>",
            outcome_class(row.outcome),
            row.outcome.label(),
            html_escape(&row.label),
            html_escape(row.branch.map_or("—", |b| b.label())),
            num_cell(m.reach_slack_m, 1.0, 3, Some(t.reach_slack_m), ""),
            num_cell(
                m.joint_slack_rad,
                deg,
                1,
                Some(t.joint_slack_rad * deg),
                &m.joint_slack_joint
                    .map_or(String::new(), |j| format!(" (j{j})"))
            ),
            num_cell(m.clearance_m, 1.0, 3, Some(t.clearance_m), ""),
            html_escape(m.clearance_pair.as_deref().unwrap_or("—")),
            num_cell(m.self_clearance_m, 1.0, 3, Some(t.self_clearance_m), ""),
            num_cell(m.manipulability, 1.0, 3, Some(t.manipulability_min), ""),
            num_cell(
                m.singularity,
                1.0,
                2,
                Some(t.singularity_min),
                &m.singularity_binding
                    .as_deref()
                    .map_or(String::new(), |b| format!(" ({b})"))
            ),
        );
    }
    h.push_str("</table>\n");
}

fn cycle_table(h: &mut String, r: &CellReport) {
    h.push_str("<h3>Cycle time</h3>\n<table class=\"cycles\">\n<tr><th>colour</th><th>bin</th><th>moves</th><th>motion (s)</th><th>actuation (s)</th><th>cycle (s)</th><th>slowest</th></tr>\n");
    for c in &r.cycles {
        let _ = writeln!(
            h,
            "<tr class=\"cycle\"><td>{}</td><td>{}</td><td class=\"small\">{}</td><td class=\"num\">{:.2}</td><td class=\"num\">{:.2}</td><td class=\"num\">{:.2}</td><td class=\"small\">{}</td></tr>",
            html_escape(&c.color),
            html_escape(&c.bin),
            html_escape(
                &c.moves
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(" → "),
            ),
            c.motion_s,
            c.actuation_s,
            c.cycle_s,
            html_escape(&c.slowest)
        );
    }
    h.push_str("</table>\n");
    let bound = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{x:.1} cubes/min"));
    let _ = writeln!(
        h,
        "<p>Arm bound {}, producer {:.1} cubes/min: throughput bound {} (required {:.1} cubes/min).</p>",
        bound(r.arm_bound_per_min),
        r.producer_rate_per_min,
        bound(r.throughput_bound_per_min),
        r.thresholds.throughput_min_per_min
    );
}

/// Horizontal bar chart, one bar per row `(label, [(value, colour, legend)])` stacked.
fn bar_svg(
    rows: &[(String, Vec<(f64, &'static str)>)],
    legend: &[(&str, &str)],
    unit: &str,
    marker: Option<(f64, String)>,
) -> String {
    let (w, row_h, left, top) = (600.0f64, 26.0f64, 130.0f64, 10.0f64);
    let right = 20.0;
    let legend_h = 24.0;
    let h = top + row_h * rows.len().max(1) as f64 + 30.0 + legend_h;
    let vmax = rows
        .iter()
        .map(|(_, s)| s.iter().map(|(v, _)| v.max(0.0)).sum::<f64>())
        .chain(marker.as_ref().map(|(v, _)| *v))
        .fold(0.0, f64::max)
        .max(1e-9)
        * 1.1;
    let x = |v: f64| left + (w - left - right) * v.max(0.0) / vmax;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"DejaVu Sans, Arial, sans-serif\" font-size=\"12\">"
    );
    let axis_y = top + row_h * rows.len().max(1) as f64;
    for (i, (label, stack)) in rows.iter().enumerate() {
        let y = top + row_h * i as f64;
        let _ = write!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            left - 6.0,
            y + 17.0,
            html_escape(label)
        );
        let mut acc = 0.0;
        for (v, colour) in stack {
            let (x0, x1) = (x(acc), x(acc + v));
            let _ = write!(
                s,
                "<rect x=\"{x0:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"18\" fill=\"{colour}\"/>",
                y + 4.0,
                (x1 - x0).max(0.0)
            );
            acc += v;
        }
        let _ = write!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\">{acc:.3}</text>",
            x(acc) + 4.0,
            y + 17.0
        );
    }
    let _ = write!(
        s,
        "<line x1=\"{left}\" y1=\"{axis_y}\" x2=\"{:.1}\" y2=\"{axis_y}\" stroke=\"#444\"/>",
        w - right
    );
    // Tick labels with enough decimals for three significant digits of the largest.
    let decimals = (2.0 - (vmax / 1.1).log10().floor()).clamp(0.0, 5.0) as usize;
    for k in 0..=4 {
        let v = vmax / 1.1 * k as f64 / 4.0;
        let _ = write!(
            s,
            "<line x1=\"{0:.1}\" y1=\"{axis_y}\" x2=\"{0:.1}\" y2=\"{1:.1}\" stroke=\"#444\"/><text x=\"{0:.1}\" y=\"{2:.1}\" text-anchor=\"middle\">{v:.3$}</text>",
            x(v),
            axis_y + 4.0,
            axis_y + 17.0,
            decimals
        );
    }
    let _ = write!(
        s,
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
        w - right,
        axis_y + 17.0,
        html_escape(unit)
    );
    if let Some((v, label)) = &marker {
        let _ = write!(
            s,
            "<line x1=\"{0:.1}\" y1=\"{top}\" x2=\"{0:.1}\" y2=\"{axis_y}\" stroke=\"#c62828\" stroke-dasharray=\"4 3\" stroke-width=\"1.5\"/>",
            x(*v)
        );
        let _ = write!(
            s,
            "<line x1=\"{left}\" y1=\"{0:.1}\" x2=\"{1:.1}\" y2=\"{0:.1}\" stroke=\"#c62828\" stroke-dasharray=\"4 3\" stroke-width=\"1.5\"/><text x=\"{2:.1}\" y=\"{3:.1}\">{4}</text>",
            h - 12.0,
            left + 22.0,
            left + 26.0,
            h - 8.0,
            html_escape(label)
        );
    }
    // Legend below the axis, outside the data, after the marker's label: widths from
    // the bundled font's metrics, with 20 % to spare for a browser that substitutes a
    // wider font.
    super::plots::register_font();
    let width = |t: &str| 1.2 * f64::from(super::plots::text_size(t, 12).0);
    let mut lx = left + marker.as_ref().map_or(0.0, |(_, l)| 26.0 + width(l) + 20.0);
    for (name, colour) in legend {
        let _ = write!(
            s,
            "<rect x=\"{lx:.1}\" y=\"{:.1}\" width=\"12\" height=\"12\" fill=\"{colour}\"/><text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
            h - 18.0,
            lx + 16.0,
            h - 8.0,
            html_escape(name)
        );
        lx += 16.0 + width(name) + 20.0;
    }
    s.push_str("</svg>");
    s
}

fn cycle_svg(r: &CellReport) -> String {
    let rows: Vec<(String, Vec<(f64, &'static str)>)> = r
        .cycles
        .iter()
        .map(|c| {
            (
                c.color.clone(),
                vec![(c.motion_s, "#4a78b5"), (c.actuation_s, "#a0a0a0")],
            )
        })
        .collect();
    let need = r.thresholds.throughput_min_per_min;
    let marker =
        (need > 0.0).then(|| (60.0 / need, format!("60 s / required {need:.1} cubes/min")));
    bar_svg(
        &rows,
        &[("motion", "#4a78b5"), ("actuation", "#a0a0a0")],
        "s",
        marker,
    )
}

fn clearance_svg(r: &CellReport) -> String {
    let rows: Vec<(String, Vec<(f64, &'static str)>)> = r
        .targets
        .iter()
        .map(|t| {
            let c = t.margins.clearance_m.unwrap_or(0.0);
            let colour = if c < r.thresholds.clearance_m {
                "#c62828"
            } else {
                "#2c8a2c"
            };
            (t.label.clone(), vec![(c, colour)])
        })
        .collect();
    bar_svg(
        &rows,
        &[("clearance ≥ threshold", "#2c8a2c"), ("below", "#c62828")],
        "m",
        Some((
            r.thresholds.clearance_m,
            format!("threshold {:.3} m", r.thresholds.clearance_m),
        )),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (plain, enc) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), enc);
        }
    }

    #[test]
    fn escaping_leaves_no_markup() {
        assert_eq!(
            html_escape("a <b> & \"c\" 'd'"),
            "a &lt;b&gt; &amp; &quot;c&quot; &#39;d&#39;"
        );
    }
}
