//! Unit size in src/: no file over [`MAX_FILE_LINES`] lines and no function over
//! [`MAX_FN_LINES`] (from its `fn` line to its closing brace, doc comments not
//! counted), so a concept that grows is split by concern instead of growing one unit.
//!
//! Generated tables are exempt ([`GENERATED`]). Functions known to be over the limit
//! are listed in [`KNOWN`] with the reason; the test also fails when one of them is
//! back under it, so the list cannot go stale.

use std::path::Path;

use crate::cli::repo;

const MAX_FILE_LINES: usize = 900;
const MAX_FN_LINES: usize = 120;

/// Files written by a script, exempt from both limits (paths below src/).
const GENERATED: &[(&str, &str)] = &[("collision/ur_hulls.rs", "scripts/ur_hulls.py")];

/// Functions over [`MAX_FN_LINES`] today: (file below src/, function, why). None.
const KNOWN: &[(&str, &str, &str)] = &[];

/// `text` with comments, string literals and character literals blanked to spaces
/// (newlines kept), so the braces left are the code's.
fn blank(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = b.to_vec();
    let wipe = |out: &mut Vec<u8>, from: usize, to: usize| {
        for c in &mut out[from..to.min(b.len())] {
            if *c != b'\n' {
                *c = b' ';
            }
        }
    };
    let mut i = 0;
    while i < b.len() {
        let rest = &b[i..];
        let word_before = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if rest.starts_with(b"//") {
            let end = rest
                .iter()
                .position(|&c| c == b'\n')
                .map_or(b.len(), |n| i + n);
            wipe(&mut out, i, end);
            i = end;
        } else if rest.starts_with(b"/*") {
            let (mut depth, mut j) = (0, i);
            loop {
                if b[j..].starts_with(b"/*") {
                    depth += 1;
                    j += 2;
                } else if b[j..].starts_with(b"*/") {
                    depth -= 1;
                    j += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    j += 1;
                }
            }
            wipe(&mut out, i, j);
            i = j;
        } else if !word_before && raw_string_start(rest).is_some() {
            let (open, hashes) = raw_string_start(rest).unwrap();
            let close: Vec<u8> = std::iter::once(b'"')
                .chain(std::iter::repeat_n(b'#', hashes))
                .collect();
            let from = i + open;
            let end = b[from..]
                .windows(close.len())
                .position(|w| w == close.as_slice())
                .map_or(b.len(), |n| from + n + close.len());
            wipe(&mut out, i, end);
            i = end;
        } else if b[i] == b'"' {
            let mut j = i + 1;
            while j < b.len() && b[j] != b'"' {
                j += if b[j] == b'\\' { 2 } else { 1 };
            }
            wipe(&mut out, i, j + 1);
            i = j + 1;
        } else if b[i] == b'\'' {
            // A character literal ('x', '\n', '\u{7f}'); a lifetime has no closing quote.
            let len = if rest.get(1) == Some(&b'\\') {
                rest.iter().skip(3).position(|&c| c == b'\'').map(|n| n + 4)
            } else {
                text[i + 1..]
                    .chars()
                    .next()
                    .map(char::len_utf8)
                    .filter(|&n| rest.get(1 + n) == Some(&b'\''))
                    .map(|n| n + 2)
            };
            let n = len.unwrap_or(1);
            wipe(&mut out, i, i + n);
            i += n;
        } else {
            i += 1;
        }
    }
    String::from_utf8(out).unwrap()
}

/// `r"`, `r#"`, `br"`…: the opening's length and its number of `#`.
fn raw_string_start(s: &[u8]) -> Option<(usize, usize)> {
    let prefix = if s.starts_with(b"br") {
        2
    } else if s.starts_with(b"r") {
        1
    } else {
        return None;
    };
    let hashes = s[prefix..].iter().take_while(|&&c| c == b'#').count();
    (s.get(prefix + hashes) == Some(&b'"')).then_some((prefix + hashes + 1, hashes))
}

/// Every function with a body in `text`: (name, lines from `fn` to its closing brace).
fn functions(text: &str) -> Vec<(String, usize)> {
    let code = blank(text);
    let b = code.as_bytes();
    let line_of = |at: usize| code[..at].matches('\n').count();
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(n) = code[from..].find("fn ") {
        let at = from + n;
        from = at + 3;
        if at > 0 && (b[at - 1].is_ascii_alphanumeric() || b[at - 1] == b'_') {
            continue;
        }
        let name: String = code[at + 3..]
            .trim_start()
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if name.is_empty() {
            continue;
        }
        // The body opens at the first `{` outside the signature's brackets; a `;`
        // first is a declaration without a body.
        let mut depth = 0i32;
        let mut open = None;
        for (k, &c) in b.iter().enumerate().skip(at) {
            match c {
                b'(' | b'[' => depth += 1,
                b')' | b']' => depth -= 1,
                b'{' if depth == 0 => {
                    open = Some(k);
                    break;
                }
                b';' if depth == 0 => break,
                _ => {}
            }
        }
        let Some(open) = open else { continue };
        let mut depth = 0;
        let close = b[open..]
            .iter()
            .position(|&c| {
                match c {
                    b'{' => depth += 1,
                    b'}' => depth -= 1,
                    _ => {}
                }
                depth == 0
            })
            .map_or(b.len(), |n| open + n);
        out.push((name, line_of(close) - line_of(at) + 1));
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Every unit over its limit, as `file: what`.
fn oversized() -> Vec<(String, String, usize)> {
    let src = repo("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut out = Vec::new();
    for p in files {
        let rel = p
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if GENERATED.iter().any(|(g, _)| *g == rel) {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        let lines = text.lines().count();
        if lines > MAX_FILE_LINES {
            out.push((rel.clone(), String::new(), lines));
        }
        for (name, n) in functions(&text) {
            if n > MAX_FN_LINES {
                out.push((rel.clone(), name, n));
            }
        }
    }
    out
}

#[test]
fn no_source_file_or_function_is_over_its_limit() {
    let over = oversized();
    let mut errs = Vec::new();
    for (file, name, n) in &over {
        let known = KNOWN.iter().any(|(f, k, _)| f == file && k == name);
        if name.is_empty() {
            errs.push(format!(
                "src/{file}: {n} lines, more than {MAX_FILE_LINES}: split it by concern"
            ));
        } else if !known {
            errs.push(format!(
                "src/{file}: fn {name} is {n} lines, more than {MAX_FN_LINES}"
            ));
        }
    }
    for (file, name, why) in KNOWN {
        if !over.iter().any(|(f, k, _)| f == file && k == name) {
            errs.push(format!(
                "src/{file}: fn {name} is listed in KNOWN ({why}) but within the limit now: \
                 remove it from the list"
            ));
        }
    }
    for (file, by) in GENERATED {
        assert!(
            repo("src").join(file).is_file(),
            "GENERATED lists src/{file} ({by}), which is gone"
        );
    }
    assert!(errs.is_empty(), "{}", errs.join("\n"));
}

/// The measure can fail: braces in strings, characters and comments do not count,
/// lifetimes are not characters, and a long function is found.
#[test]
fn the_function_measure_counts_the_body_only() {
    let text = "/// doc { \nfn short<'a>(s: &'a str) -> char {\n    let _ = \"}\";\n    \
                let _ = r#\"{\"#;\n    // }\n    '{'; '\\''; '}'\n}\nfn decl();\n";
    assert_eq!(functions(text), [("short".to_string(), 6)]);
    let long = format!("fn long() {{\n{}}}\n", "    f();\n".repeat(MAX_FN_LINES));
    assert_eq!(functions(&long), [("long".to_string(), MAX_FN_LINES + 2)]);
}
