//! The published JSON schemas (docs/schema/) hold for the real output: `verify
//! --format json` (`celldesign.verify/3`) and `simulate --format json`.
//!
//! The cell file's schema (docs/schema/cell.schema.json) is generated from the types
//! (`celldesign::spec::cell_schema`); the committed file is the generated one, and every
//! cell file the loader accepts follows it.
//!
//! The checker is a small subset of JSON Schema 2020-12 (type, const, enum, required,
//! properties, additionalProperties, items, anyOf, minimum, minItems, maxItems, format
//! for the number formats, `$ref` into `$defs`) and refuses any other keyword, so no
//! part of a schema is silently ignored. Not the `jsonschema` or `boon` crates:
//! both change the features of crates the binary shares (hashbrown and regex; syn and
//! smallvec), so `cargo test --release` would rebuild parry and rapier after `cargo run
//! --release` instead of reusing its build.

use serde_json::Value;

use crate::cli::{repo, run};

fn schema(name: &str) -> Value {
    let text = std::fs::read_to_string(repo(&format!("docs/schema/{name}.schema.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn type_ok(t: &str, v: &Value) -> bool {
    match t {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "string" => v.is_string(),
        "boolean" => v.is_boolean(),
        "null" => v.is_null(),
        "number" => v.is_number(),
        "integer" => v.is_i64() || v.is_u64(),
        other => panic!("unknown type `{other}` in a schema"),
    }
}

/// Every violation of `s` by `v`, as `path: what`; `root` holds the `$defs` that `$ref`
/// names.
fn check(root: &Value, s: &Value, v: &Value, path: &str, errs: &mut Vec<String>) {
    let s = s.as_object().expect("a schema is an object");
    for key in s.keys() {
        assert!(
            matches!(
                key.as_str(),
                "$schema"
                    | "$id"
                    | "$defs"
                    | "$ref"
                    | "title"
                    | "description"
                    | "type"
                    | "const"
                    | "enum"
                    | "required"
                    | "properties"
                    | "additionalProperties"
                    | "items"
                    | "anyOf"
                    | "minimum"
                    | "minItems"
                    | "maxItems"
                    | "format"
            ),
            "{path}: schema keyword `{key}` is not supported by this checker"
        );
    }
    if let Some(r) = s.get("$ref") {
        let name = r
            .as_str()
            .and_then(|r| r.strip_prefix("#/$defs/"))
            .unwrap_or_else(|| panic!("{path}: `$ref` {r} is not into `#/$defs/`"));
        let target = root["$defs"]
            .get(name)
            .unwrap_or_else(|| panic!("{path}: `$ref` to a missing definition `{name}`"));
        check(root, target, v, path, errs);
    }
    if let Some(t) = s.get("type") {
        let ok = match t {
            Value::String(t) => type_ok(t, v),
            Value::Array(ts) => ts.iter().any(|t| type_ok(t.as_str().unwrap(), v)),
            _ => panic!("{path}: bad `type`"),
        };
        if !ok {
            errs.push(format!("{path}: {v} is not of type {t}"));
            return;
        }
    }
    if let Some(f) = s.get("format").and_then(Value::as_str) {
        let ok = match f {
            "double" | "float" => !v.is_number() || v.as_f64().is_some_and(f64::is_finite),
            "int64" => !v.is_number() || v.is_i64(),
            "uint" | "uint64" => !v.is_number() || v.is_u64(),
            other => panic!("{path}: `format` {other} is not supported by this checker"),
        };
        if !ok {
            errs.push(format!("{path}: {v} is not a {f}"));
        }
    }
    if let Some(c) = s.get("const")
        && c != v
    {
        errs.push(format!("{path}: {v} is not {c}"));
    }
    if let Some(Value::Array(options)) = s.get("enum")
        && !options.contains(v)
    {
        errs.push(format!("{path}: {v} is not one of {options:?}"));
    }
    if let (Some(min), Some(x)) = (s.get("minimum").and_then(Value::as_f64), v.as_f64())
        && x < min
    {
        errs.push(format!("{path}: {x} is less than {min}"));
    }
    if let Some(arr) = v.as_array() {
        let len = arr.len() as u64;
        if let Some(min) = s.get("minItems").and_then(Value::as_u64)
            && len < min
        {
            errs.push(format!("{path}: {len} items, fewer than {min}"));
        }
        if let Some(max) = s.get("maxItems").and_then(Value::as_u64)
            && len > max
        {
            errs.push(format!("{path}: {len} items, more than {max}"));
        }
    }
    if let (Some(Value::Array(req)), Some(obj)) = (s.get("required"), v.as_object()) {
        for r in req {
            if !obj.contains_key(r.as_str().unwrap()) {
                errs.push(format!(
                    "{path}: required key `{}` is missing",
                    r.as_str().unwrap()
                ));
            }
        }
    }
    let props = s.get("properties").and_then(Value::as_object);
    if let (Some(props), Some(obj)) = (props, v.as_object()) {
        for (k, sub) in props {
            if let Some(x) = obj.get(k) {
                check(root, sub, x, &format!("{path}.{k}"), errs);
            }
        }
    }
    if let (Some(extra), Some(obj)) = (s.get("additionalProperties"), v.as_object()) {
        for (k, x) in obj {
            if props.is_some_and(|p| p.contains_key(k)) {
                continue;
            }
            match extra {
                Value::Bool(false) => errs.push(format!("{path}: unknown key `{k}`")),
                Value::Bool(true) => {}
                sub => check(root, sub, x, &format!("{path}.{k}"), errs),
            }
        }
    }
    if let (Some(items), Some(arr)) = (s.get("items"), v.as_array()) {
        for (i, x) in arr.iter().enumerate() {
            check(root, items, x, &format!("{path}[{i}]"), errs);
        }
    }
    if let Some(Value::Array(any)) = s.get("anyOf") {
        let mut best: Option<Vec<String>> = None;
        for option in any {
            let mut e = Vec::new();
            check(root, option, v, path, &mut e);
            if e.is_empty() {
                return;
            }
            if best.as_ref().is_none_or(|b| e.len() < b.len()) {
                best = Some(e);
            }
        }
        errs.extend(best.unwrap_or_default());
    }
}

fn violations(schema: &Value, v: &Value) -> Vec<String> {
    let mut errs = Vec::new();
    check(schema, schema, v, "$", &mut errs);
    errs
}

fn json_of(args: &[&str]) -> Value {
    let o = run(args);
    assert!(matches!(o.status.code(), Some(0..=2)), "{args:?}");
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "{args:?}: not JSON ({e}): {}",
            String::from_utf8_lossy(&o.stdout)
        )
    })
}

#[test]
fn verify_json_follows_its_published_schema() {
    let s = schema("verify-report");
    assert_eq!(
        s["$id"],
        celldesign::verify::SCHEMA,
        "the schema file's id is the code's"
    );
    // A passing cell, failing cells (unreachable bin, obstacle in the path, seeds on
    // the wrong branch) and an invalid file, in one document.
    let mut args = vec!["verify", "--no-sim", "--format", "json"];
    let files: Vec<String> = [
        "bin_out_of_reach",
        "obstacle_in_path",
        "matlab_seeds",
        "invalid_toml",
    ]
    .iter()
    .map(|f| {
        repo(&format!("tests/data/verify/{f}.toml"))
            .display()
            .to_string()
    })
    .collect();
    args.extend(files.iter().map(String::as_str));
    let report = json_of(&args);
    assert_eq!(report["outcome"], "error");
    let outcomes: Vec<&Value> = report["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| &c["outcome"])
        .collect();
    assert_eq!(outcomes, ["fail", "fail", "fail", "error"]);
    assert_eq!(violations(&s, &report), Vec::<String>::new());
    // The default cell, passing.
    let default = json_of(&["verify", "--no-sim", "--format", "json"]);
    assert_eq!(default["outcome"], "pass");
    assert_eq!(violations(&s, &default), Vec::<String>::new());
    // The check can fail: a report without its outcome, a retyped field, a short joint
    // vector or an outcome the schema does not know are each refused.
    let mut broken = report.clone();
    broken.as_object_mut().unwrap().remove("outcome");
    assert!(
        violations(&s, &broken)
            .iter()
            .any(|e| e.contains("`outcome`"))
    );
    let mut broken = default.clone();
    broken["cells"][0]["thresholds"]["clearance_m"] = Value::from("1 cm");
    assert!(!violations(&s, &broken).is_empty());
    let mut broken = default.clone();
    broken["cells"][0]["targets"][0]["q_rad"] = serde_json::json!([0.0, 1.0]);
    assert!(!violations(&s, &broken).is_empty());
    let mut broken = default.clone();
    broken["cells"][0]["findings"][0]["outcome"] = Value::from("ok");
    assert!(!violations(&s, &broken).is_empty());
}

#[test]
fn simulate_json_follows_its_published_schema() {
    let s = schema("simulate-report");
    for gripper in ["vacuum", "rg2"] {
        let report = json_of(&[
            "simulate",
            "--duration",
            "30",
            "--gripper",
            gripper,
            "--format",
            "json",
            "--quiet",
        ]);
        assert!(
            report["picked"].as_u64().unwrap() > 0,
            "{gripper}: nothing picked in 30 s"
        );
        assert_eq!(violations(&s, &report), Vec::<String>::new(), "{gripper}");
        let mut broken = report.clone();
        broken["produced"] = Value::from(-0.5);
        assert!(
            violations(&s, &broken)
                .iter()
                .any(|e| e.contains("$.produced"))
        );
        let mut broken = report.clone();
        broken["cubes_per_min"] = Value::Null;
        assert!(
            violations(&s, &broken)
                .iter()
                .any(|e| e.contains("$.cubes_per_min"))
        );
    }
    // --runs N: every run follows the one-run schema (2 seeds × both grippers).
    let runs = json_of(&[
        "simulate",
        "--duration",
        "5",
        "--runs",
        "2",
        "--format",
        "json",
        "--quiet",
    ]);
    let list = runs["runs"].as_array().unwrap();
    assert_eq!(list.len(), 4);
    for r in list {
        assert_eq!(violations(&s, r), Vec::<String>::new());
    }
}

/// `SCHEMA_UPDATE=1 cargo test --release --test main cell_schema` rewrites the file
/// from the types; review the diff with `git diff docs/schema/`.
#[test]
fn cell_schema_file_is_the_one_the_types_generate() {
    let generated = celldesign::spec::cell_schema_json();
    let path = repo("docs/schema/cell.schema.json");
    if std::env::var_os("SCHEMA_UPDATE").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "docs/schema/cell.schema.json is not the schema src/spec/raw.rs generates \
         (SCHEMA_UPDATE=1 cargo test --release --test main cell_schema rewrites it)"
    );
}

fn toml_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            toml_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "toml") {
            out.push(p);
        }
    }
}

/// A cell file as the JSON value a TOML language server checks against the schema.
fn cell_json(text: &str) -> Value {
    serde_json::to_value(toml::from_str::<toml::Value>(text).unwrap()).unwrap()
}

#[test]
fn every_cell_file_the_loader_accepts_follows_the_cell_schema() {
    let s = schema("cell");
    let mut files = Vec::new();
    toml_files(&repo("cells"), &mut files);
    toml_files(&repo("tests/data"), &mut files);
    files.sort();
    let mut checked = Vec::new();
    for f in &files {
        if celldesign::robot_desc::load_cell_file(f).is_err() {
            continue;
        }
        let v = cell_json(&std::fs::read_to_string(f).unwrap());
        assert_eq!(violations(&s, &v), Vec::<String>::new(), "{}", f.display());
        checked.push(f.clone());
    }
    let valid = crate::test_cells::PASSING
        .iter()
        .map(|rel| repo(&format!("tests/data/{rel}")))
        .chain(["cells/default.toml", "cells/irb2400.toml"].map(repo));
    for f in valid {
        assert!(checked.contains(&f), "{}: not loaded", f.display());
    }
    assert!(checked.len() >= 30, "{} cell files checked", checked.len());
}

/// The schema can fail, where the loader fails too: an unknown key (top level and in a
/// table), an array of the wrong length (a key, a table of seeds, an HSV range), a
/// number where a table goes, a fraction where a count goes.
#[test]
fn the_cell_schema_refuses_what_the_loader_refuses() {
    let s = schema("cell");
    let path = repo("cells/default.toml");
    let default = cell_json(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(violations(&s, &default), Vec::<String>::new());
    type Edit = fn(&mut Value);
    let edits: [(&str, Edit); 8] = [
        ("$: unknown key `robto`", |v| v["robto"] = Value::from(1)),
        ("$.robot: unknown key `modle`", |v| {
            v["robot"]["modle"] = Value::from("ur10")
        }),
        ("$.tool.tcp_offset: 4 items", |v| {
            v["tool"]["tcp_offset"] = serde_json::json!([0.0, 0.0, 0.1, 0.5])
        }),
        ("$.robot.lower_deg: 5 items", |v| {
            v["robot"]["lower_deg"] = serde_json::json!([0, 0, 0, 0, 0])
        }),
        ("$.targets.seeds_deg.pick: 7 items", |v| {
            v["targets"]["seeds_deg"] = serde_json::json!({"pick": [0, 0, 0, 0, 0, 0, 0]})
        }),
        ("$.vision.hsv.red.h: 3 items", |v| {
            v["vision"]["hsv"] = serde_json::json!({"red": {"h": [170, 10, 5]}})
        }),
        ("$.floor: 0 is not of type", |v| v["floor"] = Value::from(0)),
        ("$.camera.width: 256.5 is not of type", |v| {
            v["camera"]["width"] = Value::from(256.5)
        }),
    ];
    for (want, edit) in edits {
        let mut v = default.clone();
        edit(&mut v);
        let errs = violations(&s, &v);
        assert!(errs.iter().any(|e| e.starts_with(want)), "{want}: {errs:?}");
        let text = toml::to_string(&v).unwrap();
        let dir = path.parent();
        assert!(
            celldesign::spec::parse_cell(&text, "edited.toml", dir).is_err(),
            "{want}: the loader accepts it"
        );
    }
}
