//! The README's "Cell-file reference" table against the loader: every key the loader
//! accepts, in every table, has a row inside the table. A row after a blank line is no
//! longer part of the Markdown table (it renders as a stray paragraph): `stall_timeout`
//! once sat there, outside the `[sim]` rows. The allowed keys are not listed here by
//! hand: each table's are read from the loader's own "unknown key" message.

use celldesign::spec::parse_cell;

/// The rows of the reference table: from its header to the first line that is not a
/// table row (a blank line ends a Markdown table).
fn reference_rows() -> Vec<String> {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let start = readme
        .find("## Cell-file reference")
        .expect("a Cell-file reference section");
    let section = &readme[start..];
    let mut rows = Vec::new();
    let mut in_table = false;
    for line in section.lines() {
        if line.starts_with("| key |") {
            in_table = true;
        }
        if in_table {
            if !line.starts_with('|') {
                break;
            }
            rows.push(line.to_string());
        }
    }
    assert!(rows.len() > 50, "the table has {} rows", rows.len());
    rows
}

/// The keys the loader allows in the table at `header` (a TOML header line, "" for the
/// top level), from the message an unknown key gets. The probe is the header alone:
/// unknown keys are refused while the file is deserialised, before any validation.
fn allowed_keys(header: &str) -> Vec<String> {
    let text = format!("{header}\nzz_not_a_key = 1\n");
    let err = parse_cell(&text, "probe.toml", None)
        .expect_err("an unknown key must be refused")
        .to_string();
    let allowed = err
        .split("(allowed: ")
        .nth(1)
        .unwrap_or_else(|| panic!("{header}: no allowed list in `{err}`"));
    let allowed = allowed.trim_end().trim_end_matches(')');
    allowed.split(", ").map(str::to_string).collect()
}

/// Whether the table documents `key` of the table `header`: as `key`, or as the
/// heading of its own sub-table (`[robot.links]`, `[tolerance.bins.<id>]`, `[[bins]]`).
fn documents(table: &str, header: &str, key: &str) -> bool {
    let path = header.trim_matches(|c| c == '[' || c == ']');
    let mut forms = vec![
        format!("`{key}`"),
        format!("`[{key}]`"),
        format!("`[[{key}]]`"),
    ];
    if !path.is_empty() {
        forms.push(format!("`[{path}.{key}]"));
        forms.push(format!("`[{path}.{key}."));
    }
    forms.iter().any(|f| table.contains(f.as_str()))
}

#[test]
fn every_key_the_loader_accepts_has_a_row_in_the_reference_table() {
    let rows = reference_rows();
    let table = rows.join("\n");
    let headers = [
        "",
        "[robot]",
        "[robot.links]",
        "[tool]",
        "[floor]",
        "[conveyor]",
        "[producer]",
        "[camera]",
        "[camera.mount]",
        "[[bins]]",
        "[[obstacles]]",
        "[targets]",
        "[vision]",
        "[vision.hsv.red]",
        "[thresholds]",
        "[sim]",
        "[faults]",
        "[motion]",
        "[tolerance]",
        "[tolerance.robot]",
        "[tolerance.tcp]",
    ];
    let mut checked = 0;
    let mut missing = Vec::new();
    for header in headers {
        let keys = allowed_keys(header);
        assert!(!keys.is_empty(), "{header}");
        for key in keys {
            checked += 1;
            if !documents(&table, header, &key) {
                missing.push(format!("{header} {key}"));
            }
        }
    }
    assert!(checked > 100, "{checked} keys checked");
    assert!(
        missing.is_empty(),
        "keys without a row in the README's cell-file reference table: {missing:?}"
    );
}

/// The `[sim]` keys sit under the `[sim]` heading row, before the next table's heading.
#[test]
fn sim_keys_are_in_the_sim_rows() {
    let rows = reference_rows();
    let sim = rows
        .iter()
        .position(|r| r.contains("**`[sim]`**"))
        .expect("a [sim] heading row");
    let next = rows[sim + 1..]
        .iter()
        .position(|r| r.starts_with("| **"))
        .map_or(rows.len(), |i| sim + 1 + i);
    let sim_rows = rows[sim..next].join("\n");
    for key in allowed_keys("[sim]") {
        assert!(
            sim_rows.contains(&format!("`{key}`")),
            "[sim] key `{key}` is not among the [sim] rows:\n{sim_rows}"
        );
    }
}
