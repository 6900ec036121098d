//! Helpers shared by the subcommands: loading the cell, output formats, atomic writes.

use std::io::Write;
use std::path::Path;

use anyhow::Context;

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
