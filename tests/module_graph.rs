//! The module graph of src/: the `crate::` and `super::` paths of every file, read as
//! edges between modules. It fails on an edge that goes up the layering below, on a
//! cycle between top-level modules, and on a cycle between the modules inside one
//! top-level module (`cli::verify` ↔ `cli::tolerance` was one).
//!
//! The layering, lowest first; a module may use its own layer and the ones below:
//!
//! | layer | modules |
//! |---|---|
//! | 0 | `math`, `text` (how numbers are printed) |
//! | 1 | `model`, `spec` |
//! | 2 | `kinematics` |
//! | 3 | `collision`, `robot_desc` (URDF → kinematics chain and collision shapes) |
//! | 4 | `motion` |
//! | 5 | `payload` (part and torque rules over the certified cycle), `workspace`, `verify`, `sim`, `vision`, `tolerance` (Monte-Carlo over verify) |
//! | 6 | `report`, `scene3d`, `optimize` (searches with verify, writes reports) |
//! | 7 | `cli`, `fuzz` (the fuzz bodies drive the commands) |
//!
//! Edges known to break it are listed in [`KNOWN`] with the reason; the test also fails
//! when one of them is gone, so the list cannot go stale.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::cli::repo;

const LAYERS: &[(&str, u8)] = &[
    ("math", 0),
    ("text", 0),
    ("model", 1),
    ("spec", 1),
    ("kinematics", 2),
    ("collision", 3),
    ("robot_desc", 3),
    ("motion", 4),
    ("payload", 5),
    ("workspace", 5),
    ("verify", 5),
    ("sim", 5),
    ("vision", 5),
    ("tolerance", 5),
    ("report", 6),
    ("scene3d", 6),
    ("optimize", 6),
    ("cli", 7),
    ("fuzz", 7),
];

/// Upward edges that exist today, each with the file and why it is still there. There
/// are none: `fmt_f` lives in `text` (layer 0), so `sim` prints its numbers without
/// reaching up to `report`, and `sim` → `report` fails as an upward edge.
const KNOWN: &[(&str, &str, &str)] = &[];

/// A module path under the crate root (`["verify", "stages", "moves"]`).
type Module = Vec<String>;

/// Every .rs file under `dir` with its module path.
fn modules(dir: &Path, prefix: &Module, out: &mut Vec<(Module, String)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        if p.is_dir() {
            let mut m = prefix.clone();
            m.push(p.file_name().unwrap().to_string_lossy().into_owned());
            modules(&p, &m, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let mut m = prefix.clone();
            if !(name == "mod" || (prefix.is_empty() && (name == "lib" || name == "main"))) {
                m.push(name);
            }
            out.push((m, std::fs::read_to_string(&p).unwrap()));
        }
    }
}

/// The code of a file without its comments (line comments and doc comments; block
/// comments are not used in src/).
fn code(text: &str) -> String {
    text.lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]))
        .collect::<Vec<_>>()
        .join("\n")
}

fn ident(s: &str) -> (&str, &str) {
    let end = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    (&s[..end], &s[end..])
}

/// The module paths a path starting at `rest` (just after `crate::` or the last
/// `super::`) names, below `base`: the first two segments of the full path, or for a
/// group (`{a::X, b}`) of each member.
fn targets(base: &Module, rest: &str, out: &mut Vec<Module>) {
    if let Some(group) = rest.strip_prefix('{') {
        let mut depth = 0;
        let mut start = 0;
        for (i, c) in group.char_indices() {
            match c {
                '{' => depth += 1,
                '}' if depth == 0 => {
                    targets(base, group[start..i].trim_start(), out);
                    return;
                }
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    targets(base, group[start..i].trim_start(), out);
                    start = i + 1;
                }
                _ => {}
            }
        }
        return;
    }
    let (first, after) = ident(rest);
    if first.is_empty() {
        return;
    }
    let mut m = base.clone();
    m.push(first.to_string());
    let before = out.len();
    if let Some(more) = after.strip_prefix("::")
        && m.len() < 2
    {
        targets(&m, more, out);
    }
    if out.len() == before {
        out.push(m);
    }
}

/// Every module path that `text`, the code of module `of`, names with `crate::` or
/// `super::`.
fn uses(of: &Module, text: &str) -> Vec<Module> {
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    for (i, _) in text
        .match_indices("crate::")
        .chain(text.match_indices("super::"))
    {
        if i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_') {
            continue;
        }
        if i >= 2 && &text[i - 2..i] == "::" {
            continue; // the inner `super::` of `super::super::`
        }
        let mut base: Module = if text[i..].starts_with("crate::") {
            Vec::new()
        } else {
            of.clone()
        };
        let mut rest = &text[i..];
        if let Some(r) = rest.strip_prefix("crate::") {
            rest = r;
        }
        while let Some(r) = rest.strip_prefix("super::") {
            base.pop();
            rest = r;
        }
        targets(&base, rest, &mut out);
    }
    out
}

/// The cycles of a graph: its strongly connected components of more than one node.
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    let nodes: Vec<&String> = graph.keys().collect();
    let reach = |from: &String| {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from.clone()];
        while let Some(n) = stack.pop() {
            for m in graph.get(&n).into_iter().flatten() {
                if seen.insert(m.clone()) {
                    stack.push(m.clone());
                }
            }
        }
        seen
    };
    let reaches: BTreeMap<&String, BTreeSet<String>> =
        nodes.iter().map(|n| (*n, reach(n))).collect();
    let mut out: Vec<Vec<String>> = Vec::new();
    for n in &nodes {
        let comp: Vec<String> = nodes
            .iter()
            .filter(|m| reaches[*n].contains(**m) && reaches[**m].contains(*n))
            .map(|m| (*m).clone())
            .collect();
        if comp.len() > 1 && !out.contains(&comp) {
            out.push(comp);
        }
    }
    out
}

#[test]
fn no_module_cycle_and_no_upward_edge() {
    let mut files = Vec::new();
    modules(&repo("src"), &Vec::new(), &mut files);
    let layer: BTreeMap<&str, u8> = LAYERS.iter().copied().collect();
    let mut problems = Vec::new();
    let mut top: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut inner: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    let mut seen_known = BTreeSet::new();
    for (m, text) in &files {
        let Some(from) = m.first() else {
            continue; // lib.rs, main.rs
        };
        let Some(&from_layer) = layer.get(from.as_str()) else {
            problems.push(format!("src/{from}: not in LAYERS (add it with its layer)"));
            continue;
        };
        for t in uses(m, &code(text)) {
            let Some(to) = t.first() else { continue };
            if to == from {
                // Inside one top-level module: an edge between two of its children.
                if let (Some(a), Some(b)) = (m.get(1), t.get(1))
                    && a != b
                    && files
                        .iter()
                        .any(|(f, _)| f.len() >= 2 && f[0] == *from && f[1] == *b)
                {
                    inner
                        .entry(from.clone())
                        .or_default()
                        .entry(a.clone())
                        .or_default()
                        .insert(b.clone());
                }
                continue;
            }
            let Some(&to_layer) = layer.get(to.as_str()) else {
                continue; // an external crate's `crate::` in a macro, or a non-module
            };
            if let Some(k) = KNOWN.iter().find(|k| k.0 == from && k.1 == to) {
                seen_known.insert(k.0.to_string() + "->" + k.1);
                continue;
            }
            if to_layer > from_layer {
                problems.push(format!(
                    "{} uses {} ({}): an upward edge, layer {from_layer} → {to_layer}",
                    m.join("::"),
                    t.join("::"),
                    to
                ));
            }
            top.entry(from.clone()).or_default().insert(to.clone());
        }
    }
    for c in cycles(&top) {
        problems.push(format!(
            "a cycle between top-level modules: {}",
            c.join(", ")
        ));
    }
    for (parent, graph) in &inner {
        for c in cycles(graph) {
            problems.push(format!("a cycle inside {parent}: {}", c.join(", ")));
        }
    }
    for (a, b, why) in KNOWN {
        if !seen_known.contains(&format!("{a}->{b}")) {
            problems.push(format!(
                "KNOWN lists {a} → {b} ({why}), which is gone: remove it"
            ));
        }
    }
    problems.sort();
    problems.dedup();
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The reader itself: paths, groups and `super::super::` resolve to the modules meant.
#[test]
fn the_path_reader_resolves_groups_and_super() {
    let of: Module = ["verify", "stages", "moves"].map(String::from).to_vec();
    let got = uses(
        &of,
        "use super::super::{CheckKind, limits::LimitViolation};\nuse crate::motion::{MoveKind, id::TargetId};\nlet x = crate::sim::run(a);",
    );
    let mut got: Vec<String> = got.iter().map(|m| m.join("::")).collect();
    got.sort();
    assert_eq!(
        got,
        [
            "motion::MoveKind",
            "motion::id",
            "sim::run",
            "verify::CheckKind",
            "verify::limits",
        ]
    );
}
