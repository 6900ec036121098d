//! The README and the book (`docs/`) against the binary and the loader, so the docs
//! cannot drift:
//! - every ```console block of every Markdown file is run, command by command, and its
//!   output compared, or is marked as not checked with its reason;
//! - every relative link points at a file of the repository (and an anchor at a
//!   heading of that file);
//! - every key the loader accepts has a row in the cell-file reference table
//!   (docs/cell-file.md). A row after a blank line is no longer part of the Markdown
//!   table (it renders as a stray paragraph), so the table ends at the first line that
//!   is not a row.

use std::path::{Path, PathBuf};

use celldesign::spec::parse_cell;

use crate::cli::{default_toml, repo, run_in};

/// README.md, then every Markdown file under docs/ (sorted), as (repository-relative
/// name, text).
fn markdown_files() -> Vec<(String, String)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "md") {
                out.push(path);
            }
        }
    }
    let mut paths = Vec::new();
    walk(&repo("docs"), &mut paths);
    paths.sort();
    paths.insert(0, repo("README.md"));
    let files: Vec<(String, String)> = paths
        .iter()
        .map(|p| {
            let name = p
                .strip_prefix(repo(""))
                .unwrap()
                .to_string_lossy()
                .into_owned();
            (name, std::fs::read_to_string(p).unwrap())
        })
        .collect();
    assert!(files.len() >= 10, "{} Markdown files", files.len());
    files
}

// ---- console blocks ----

/// The marker, on the line right before a ```console fence, of a block the test does not
/// run; it must say why (in parentheses).
const NOT_CHECKED: &str = "<!-- console: not checked (";

/// A console block: commands with the output each one prints.
struct Block {
    /// 1-based line of the fence.
    line: usize,
    /// Why the block is not run, when it is marked so.
    not_checked: Option<String>,
    steps: Vec<Step>,
}

struct Step {
    line: usize,
    command: String,
    expected: String,
}

/// The ```console blocks of `text` (the file `file`). A `$ celldesign` line in a fence of
/// another kind is refused: it would be a console block the test never sees.
fn console_blocks(file: &str, text: &str) -> Vec<Block> {
    let mut blocks = Vec::new();
    let mut current: Option<Block> = None;
    let mut other_fence: Option<usize> = None;
    let mut previous = "";
    for (i, line) in text.lines().enumerate() {
        let at = format!("{file}:{}", i + 1);
        if line.trim_start().starts_with("```") {
            if other_fence.take().is_some() {
            } else if let Some(b) = current.take() {
                blocks.push(b);
            } else if line.trim() == "```console" {
                let not_checked = previous.strip_prefix(NOT_CHECKED).map(|r| {
                    let why = r
                        .strip_suffix(") -->")
                        .unwrap_or_else(|| panic!("{at}: the marker ends with `) -->`"));
                    assert!(!why.trim().is_empty(), "{at}: say why it is not checked");
                    why.to_string()
                });
                current = Some(Block {
                    line: i + 1,
                    not_checked,
                    steps: Vec::new(),
                });
            } else {
                other_fence = Some(i + 1);
            }
            previous = line;
            continue;
        }
        previous = line;
        if other_fence.is_some() {
            assert!(
                !line.trim_start().starts_with("$ celldesign"),
                "{at}: a `$ celldesign` command outside a ```console block (make it one)"
            );
            continue;
        }
        let Some(block) = current.as_mut() else {
            continue;
        };
        if let Some(cmd) = line.strip_prefix("$ ") {
            block.steps.push(Step {
                line: i + 1,
                command: cmd.to_string(),
                expected: String::new(),
            });
        } else if let Some(step) = block.steps.last_mut() {
            step.expected += line;
            step.expected += "\n";
        } else {
            panic!("{at}: output before the first `$ ` command");
        }
    }
    assert!(
        current.is_none() && other_fence.is_none(),
        "{file}: a code block is not closed"
    );
    blocks
}

/// Whether `got` matches `expected`, where a line `…` in `expected` stands for any
/// number of lines (none included).
fn matches(expected: &[&str], got: &[&str]) -> bool {
    match expected.split_first() {
        None => got.is_empty(),
        Some((&"…", rest)) => (0..=got.len()).any(|k| matches(rest, &got[k..])),
        Some((line, rest)) => got.first() == Some(line) && matches(rest, &got[1..]),
    }
}

/// The file a command names that is not in the repository: built from the default cell
/// by the edit in the command's comment, `# table.key = value` (that key set) or
/// `# OLD → NEW` (the first `OLD` in the text replaced). `at` is `file:line`.
fn make_input(dir: &Path, name: &str, comment: Option<&str>, at: &str) {
    let text = default_toml();
    let c = comment.unwrap_or_else(|| {
        panic!("{at}: `{name}` is not in the repository and has no `# key = value`")
    });
    if let Some((old, new)) = c.split_once(" → ") {
        assert!(
            text.contains(old),
            "{at}: `{old}` is not in the default cell"
        );
        std::fs::write(dir.join(name), text.replacen(old, new, 1)).unwrap();
        return;
    }
    let (key, value) = c.split_once(" = ").expect("`# key = value`");
    let (table, leaf) = key.rsplit_once('.').unwrap_or(("", key));
    let header = if table.is_empty() {
        String::new()
    } else {
        format!("[{table}]")
    };
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let start = lines
        .iter()
        .position(|l| header.is_empty() || l.trim() == header)
        .unwrap_or_else(|| panic!("{at}: no table {header} in the default cell"));
    let line = (start..lines.len())
        .find(|&i| lines[i].starts_with(&format!("{leaf} =")))
        .unwrap_or_else(|| panic!("{at}: no key {key} in the default cell"));
    lines[line] = format!("{leaf} = {value}");
    std::fs::write(dir.join(name), lines.join("\n") + "\n").unwrap();
}

/// Copies the files of `from` (recursively) into `to`.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let p = entry.unwrap().path();
        let dest = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &dest);
        } else {
            std::fs::copy(&p, &dest).unwrap();
        }
    }
}

/// Runs one checked block in its own temporary directory (as if from a clone); returns
/// how many commands ran, and pushes a message per command whose output differs.
fn run_block(file: &str, block: &Block, failures: &mut Vec<String>) -> usize {
    let dir = tempfile::tempdir().unwrap();
    for step in &block.steps {
        let at = format!("{file}:{}", step.line);
        let (cmd, comment) = match step.command.split_once("  #") {
            Some((c, k)) => (c.trim(), Some(k.trim())),
            None => (step.command.trim(), None),
        };
        let words: Vec<&str> = cmd.split_whitespace().collect();
        assert_eq!(words[0], "celldesign", "{at}");
        for w in &words[1..] {
            if !w.ends_with(".toml") || (comment.is_none() && dir.path().join(w).exists()) {
                continue;
            }
            let from = repo(w);
            if from.is_file() && comment.is_none() {
                let to = dir.path().join(w);
                std::fs::create_dir_all(to.parent().unwrap()).unwrap();
                std::fs::copy(&from, &to).unwrap();
                // A URDF cell's robots/ directory goes with it.
                let robots = from.parent().unwrap().join("robots");
                if robots.is_dir() {
                    copy_dir(&robots, &to.parent().unwrap().join("robots"));
                }
            } else {
                make_input(dir.path(), w, comment, &at);
            }
        }
        let o = run_in(dir.path(), &words[1..]);
        let got = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        // A blank line separates commands in a block.
        let expected: Vec<&str> = step.expected.trim_end_matches('\n').lines().collect();
        let got_lines: Vec<&str> = got.trim_end_matches('\n').lines().collect();
        if !matches(&expected, &got_lines) {
            failures.push(format!(
                "{at}: `{cmd}` prints something else:\n--- {file}\n{}--- binary\n{got}",
                step.expected
            ));
        }
    }
    block.steps.len()
}

/// Every ```console block of the README and the book is either run here, command by
/// command, with the output compared line by line (`…` skips lines), or marked as not
/// checked with its reason. A command's files come from the repository (copied into a
/// temporary directory) or are made from the default cell by the command's
/// `# key = value`.
#[test]
fn console_blocks_match_the_binary() {
    let mut ran = 0;
    let mut checked_blocks = 0;
    let mut marked = 0;
    let mut failures = Vec::new();
    for (file, text) in markdown_files() {
        for block in console_blocks(&file, &text) {
            assert!(
                !block.steps.is_empty() || block.not_checked.is_some(),
                "{file}:{}: a console block without a `$ ` command must be marked {NOT_CHECKED}…) -->",
                block.line
            );
            if block.not_checked.is_some() {
                marked += 1;
                continue;
            }
            checked_blocks += 1;
            ran += run_block(&file, &block, &mut failures);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    println!("{ran} commands in {checked_blocks} checked blocks; {marked} blocks marked");
    assert!(
        checked_blocks >= 10 && ran >= 15,
        "only {ran} commands in {checked_blocks} blocks ran"
    );
}

/// Every block kind the parser sees: a marked block, a checked one, a `$ celldesign`
/// line hidden in a plain fence.
#[test]
fn console_blocks_are_parsed_and_hidden_commands_refused() {
    let text = "<!-- console: not checked (slow) -->\n```console\n$ celldesign workspace\nx\n```\n\n```console\n$ celldesign check\nvalid\n…\n$ celldesign fk 0 0 0 0 0 0\n```\n\n```sh\ncargo test\n```\n";
    let blocks = console_blocks("t.md", text);
    assert_eq!(blocks.len(), 2);
    assert_eq!(blocks[0].not_checked.as_deref(), Some("slow"));
    assert_eq!(blocks[1].line, 7);
    assert_eq!(blocks[1].steps.len(), 2);
    assert_eq!(blocks[1].steps[0].expected, "valid\n…\n");
    let hidden = std::panic::catch_unwind(|| {
        console_blocks("t.md", "```\n$ celldesign check\n```\n");
    });
    assert!(hidden.is_err(), "a `$ celldesign` line in a plain fence");
}

// ---- links ----

/// The anchor GitHub and mdBook give a heading: lower case, spaces to `-`, every other
/// character but letters, digits, `-` and `_` dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a Markdown file's headings (outside code blocks).
fn anchors(text: &str) -> Vec<String> {
    let mut in_code = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
        } else if !in_code && line.starts_with('#') {
            out.push(slug(line.trim_start_matches('#')));
        }
    }
    out
}

/// Every relative link `](target)` of the README and the book names a file or folder
/// of the repository, and its `#anchor`, if any, a heading of that file.
#[test]
fn relative_links_point_at_files_and_headings() {
    let mut checked = 0;
    let mut broken = Vec::new();
    for (file, text) in markdown_files() {
        let base = repo(&file).parent().unwrap().to_path_buf();
        let mut in_code = false;
        for (n, line) in text.lines().enumerate() {
            if line.trim_start().starts_with("```") {
                in_code = !in_code;
            }
            if in_code {
                continue;
            }
            let mut rest = line;
            while let Some(i) = rest.find("](") {
                rest = &rest[i + 2..];
                let Some(end) = rest.find(')') else { break };
                let target = &rest[..end];
                rest = &rest[end..];
                if target.contains("://") || target.starts_with("mailto:") {
                    continue;
                }
                let (path, anchor) = target.split_once('#').unwrap_or((target, ""));
                let to = if path.is_empty() {
                    repo(&file)
                } else {
                    base.join(path)
                };
                checked += 1;
                if !to.exists() {
                    broken.push(format!("{file}:{}: `{target}`: no such file", n + 1));
                } else if !anchor.is_empty() {
                    let heads = anchors(&std::fs::read_to_string(&to).unwrap());
                    if !heads.iter().any(|h| h == anchor) {
                        broken.push(format!("{file}:{}: `{target}`: no such heading", n + 1));
                    }
                }
            }
        }
    }
    assert!(broken.is_empty(), "{}", broken.join("\n"));
    assert!(checked >= 40, "only {checked} links");
}

#[test]
fn slugs_follow_github() {
    assert_eq!(
        slug(" Watching it: `simulate --video` and `verify --html`"),
        "watching-it-simulate---video-and-verify---html"
    );
    assert_eq!(
        slug(" The README's two commands"),
        "the-readmes-two-commands"
    );
}

// ---- the cell-file reference ----

/// The rows of the reference table in docs/cell-file.md: from its header to the first
/// line that is not a table row (a blank line ends a Markdown table).
fn reference_rows() -> Vec<String> {
    let text = std::fs::read_to_string(repo("docs/cell-file.md")).expect("docs/cell-file.md");
    let mut rows = Vec::new();
    let mut in_table = false;
    for line in text.lines() {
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
        "keys without a row in docs/cell-file.md's reference table: {missing:?}"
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
