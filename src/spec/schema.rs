//! The cell file's JSON Schema, generated from the raw TOML mirror ([`super::raw`]):
//! what an editor's TOML language server checks and completes a cell file with. The
//! committed copy is docs/schema/cell.schema.json (tests/schema.rs keeps it equal to
//! this).

use schemars::generate::SchemaSettings;
use serde_json::Value;

use super::raw::RawCell;

/// The cell file's JSON Schema (draft 2020-12): every table and key with its type, the
/// fixed-length arrays with their length, unknown keys refused, the raw fields' doc
/// comments as descriptions. It describes the file's shape; value ranges and rules
/// between keys are the loader's ([`super::parse_cell`]).
pub fn cell_schema() -> Value {
    let mut schema = SchemaSettings::draft2020_12()
        .into_generator()
        .into_root_schema_for::<RawCell>()
        .to_value();
    for_toml(&mut schema);
    schema
}

/// [`cell_schema`] as the text of docs/schema/cell.schema.json: pretty-printed, with a
/// final newline.
pub fn cell_schema_json() -> String {
    let mut text = serde_json::to_string_pretty(&cell_schema()).unwrap_or_default();
    text.push('\n');
    text
}

/// TOML has no null: a key is left at its default by leaving it out. So the `null`
/// schemars gives an `Option` (in `type`, as an `anyOf` branch, as `default`) goes, and
/// a doc comment's wrapped lines become one line per paragraph.
fn for_toml(v: &mut Value) {
    match v {
        Value::Object(m) => {
            if m.get("default").is_some_and(Value::is_null) {
                m.remove("default");
            }
            if let Some(Value::Array(types)) = m.get_mut("type") {
                types.retain(|t| t != "null");
                if let [only] = types.as_slice() {
                    let only = only.clone();
                    m.insert("type".into(), only);
                }
            }
            if let Some(Value::Array(any)) = m.get_mut("anyOf") {
                any.retain(|o| o.get("type").is_none_or(|t| t != "null"));
                if let [Value::Object(only)] = any.as_slice() {
                    let only = only.clone();
                    m.remove("anyOf");
                    for (k, x) in only {
                        m.entry(k).or_insert(x);
                    }
                }
            }
            if let Some(Value::String(d)) = m.get_mut("description") {
                *d = d
                    .split("\n\n")
                    .map(|p| p.split('\n').collect::<Vec<_>>().join(" "))
                    .collect::<Vec<_>>()
                    .join("\n\n");
            }
            m.values_mut().for_each(for_toml);
        }
        Value::Array(a) => a.iter_mut().for_each(for_toml),
        _ => {}
    }
}
