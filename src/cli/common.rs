//! Helpers shared by the subcommands: loading the cell, output formats, atomic writes.

use std::io::{BufRead, Write};
use std::path::Path;

use anyhow::{Context, bail};

use crate::model::Cell;
use crate::spec;

/// Output format for data-producing commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Human-readable table.
    Text,
    /// JSON (one document, or JSON lines for streams).
    Json,
    /// Comma-separated values with a header row.
    Csv,
}

/// Loads `--cell`, or the built-in default cell when none is given.
pub fn load_cell(path: Option<&Path>) -> anyhow::Result<Cell> {
    match path {
        Some(p) => Ok(spec::load_cell_file(p)?),
        None => Ok(spec::default_cell()),
    }
}

/// The directory an output goes into, created when missing.
pub fn output_dir(path: &Path) -> anyhow::Result<&Path> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).with_context(|| {
        format!(
            "cannot write `{}`: cannot create directory `{}`",
            path.display(),
            dir.display()
        )
    })?;
    Ok(dir)
}

/// Fails early, before a long computation, when `path` could not be written: its
/// directory cannot be created or is not writable.
pub fn check_writable(path: &Path) -> anyhow::Result<()> {
    let dir = output_dir(path)?;
    tempfile::NamedTempFile::new_in(dir).with_context(|| {
        format!(
            "cannot write `{}`: directory `{}` is not writable",
            path.display(),
            dir.display()
        )
    })?;
    Ok(())
}

/// Writes a file atomically: a temporary file in the same directory, then a rename, so
/// an interrupted run never leaves a truncated output. Missing directories are created.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = output_dir(path)?;
    let mut tmp = tempfile::NamedTempFile::new_in(dir)
        .with_context(|| format!("cannot write to directory `{}`", dir.display()))?;
    tmp.write_all(bytes)
        .with_context(|| format!("cannot write `{}`", path.display()))?;
    persist(tmp, path)
}

/// Flushes a finished temporary file to disk, gives it ordinary permissions (rw-r--r--;
/// temporary files start private) and renames it over `path`.
pub fn persist(tmp: tempfile::NamedTempFile, path: &Path) -> anyhow::Result<()> {
    let what = || format!("cannot write `{}`", path.display());
    tmp.as_file().sync_all().with_context(what)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .with_context(what)?;
    }
    tmp.persist(path).with_context(what)?;
    Ok(())
}

/// `true` when the error is a broken pipe (e.g. output piped into `head`): not a failure.
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Formats a float for tables: fixed decimals, no negative zero.
pub fn fmt_f(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Reads numeric rows from a file or `-` (stdin) and calls `row(location, fields)` for
/// every data line; blank lines, `#` comments and a header line (starting with a
/// letter) are skipped. Fields are separated by commas or white space. `location` is
/// `file:line` for messages.
pub fn for_each_row(
    path: &Path,
    mut row: impl FnMut(&str, &[&str]) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let name = path.display().to_string();
    let reader: Box<dyn BufRead> = if name == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        let f = std::fs::File::open(path).with_context(|| format!("cannot open `{name}`"))?;
        Box::new(std::io::BufReader::new(f))
    };
    for (n, line) in reader.lines().enumerate() {
        let line = line.with_context(|| format!("cannot read `{name}`"))?;
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') || t.starts_with(|c: char| c.is_alphabetic()) {
            continue;
        }
        let fields: Vec<&str> = t
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|s| !s.is_empty())
            .collect();
        row(&format!("{name}:{}", n + 1), &fields)?;
    }
    Ok(())
}

/// Parses exactly `N` finite numbers; `what` names the source for errors.
pub fn parse_numbers<const N: usize>(fields: &[&str], what: &str) -> anyhow::Result<[f64; N]> {
    if fields.len() != N {
        bail!("{what}: expected {N} numbers, found {}", fields.len());
    }
    let mut out = [0.0; N];
    for (i, v) in fields.iter().enumerate() {
        let x: f64 = v
            .parse()
            .with_context(|| format!("{what}: value {} `{v}` is not a number", i + 1))?;
        if !x.is_finite() {
            bail!("{what}: value {} is not finite", i + 1);
        }
        out[i] = x;
    }
    Ok(out)
}
