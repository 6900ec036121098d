//! The published JSON schemas (docs/schema/) hold for the real output: `verify
//! --format json` (`celldesign.verify/3`) and `simulate --format json`.
//!
//! The checker is a small subset of JSON Schema 2020-12 (type, const, enum, required,
//! properties, items, anyOf, minimum, minItems, maxItems) and refuses any other keyword,
//! so no part of a schema is silently ignored. Not the `jsonschema` or `boon` crates:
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

/// Every violation of `s` by `v`, as `path: what`.
fn check(s: &Value, v: &Value, path: &str, errs: &mut Vec<String>) {
    let s = s.as_object().expect("a schema is an object");
    for key in s.keys() {
        assert!(
            matches!(
                key.as_str(),
                "$schema"
                    | "$id"
                    | "title"
                    | "description"
                    | "type"
                    | "const"
                    | "enum"
                    | "required"
                    | "properties"
                    | "items"
                    | "anyOf"
                    | "minimum"
                    | "minItems"
                    | "maxItems"
            ),
            "{path}: schema keyword `{key}` is not supported by this checker"
        );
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
    if let (Some(Value::Object(props)), Some(obj)) = (s.get("properties"), v.as_object()) {
        for (k, sub) in props {
            if let Some(x) = obj.get(k) {
                check(sub, x, &format!("{path}.{k}"), errs);
            }
        }
    }
    if let (Some(items), Some(arr)) = (s.get("items"), v.as_array()) {
        for (i, x) in arr.iter().enumerate() {
            check(items, x, &format!("{path}[{i}]"), errs);
        }
    }
    if let Some(Value::Array(any)) = s.get("anyOf") {
        let mut best: Option<Vec<String>> = None;
        for option in any {
            let mut e = Vec::new();
            check(option, v, path, &mut e);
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
    check(schema, v, "$", &mut errs);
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
