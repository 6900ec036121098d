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
        Some(p) => Ok(crate::robot_desc::load_cell_file(p)?),
        None => Ok(spec::default_cell()),
    }
}

/// `--format` of the commands that write text or JSON only (check, verify, simulate,
/// workspace, optimize, merge): clap refuses `--format csv` there, naming the allowed
/// values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TextOrJson {
    /// Human-readable text.
    Text,
    /// JSON (one document).
    Json,
}

/// clap parser for a float option: finite and within `lo … hi` (`lo` excluded when
/// `lo_open`). The message gives the allowed range; clap adds the option's name.
pub fn f64_in(
    lo: f64,
    lo_open: bool,
    hi: f64,
    unit: &'static str,
) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |s: &str| {
        let range = if lo_open {
            format!("> {lo} and <= {hi}{unit}")
        } else {
            format!("{lo} … {hi}{unit}")
        };
        let x: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("not a number (allowed: {range})"))?;
        let ok = x.is_finite() && (if lo_open { x > lo } else { x >= lo }) && x <= hi;
        if ok {
            Ok(x)
        } else {
            Err(format!("out of range (allowed: {range})"))
        }
    }
}

/// clap parser for an integer option within `lo ..= hi`, with the range in the message
/// (also for `-1`, which clap's own integer parsers call "invalid digit").
pub fn int_in<T>(lo: T, hi: T) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static
where
    T: std::str::FromStr + PartialOrd + std::fmt::Display + Copy + Send + Sync + 'static,
{
    move |s: &str| match s.trim().parse::<T>() {
        Ok(x) if x >= lo && x <= hi => Ok(x),
        Ok(_) => Err(format!("out of range (allowed: {lo} … {hi})")),
        Err(_) => Err(format!("not a whole number in {lo} … {hi}")),
    }
}

/// Prefix of every temporary file this program writes: `ls -a` shows what a killed run
/// left behind, and it is safe to delete.
pub const TEMP_PREFIX: &str = ".celldesign-tmp-";

/// Temporary files not yet renamed into place, removed by the signal handler.
static LIVE_TEMPS: std::sync::Mutex<Vec<std::path::PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Removes unfinished temporary outputs when the process is interrupted (ctrl-c,
/// SIGTERM, SIGHUP) and exits with 128 + the signal number. `kill -9` cannot be caught:
/// what it leaves is named `.celldesign-tmp-*`.
pub fn install_cleanup_on_signal() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
            return;
        };
        let spawned = std::thread::Builder::new()
            .name("cleanup-on-signal".into())
            .spawn(move || {
                if let Some(sig) = signals.forever().next() {
                    remove_live_temps();
                    std::process::exit(128 + sig);
                }
            });
        // Without the thread, a signal kills the process as before: nothing is lost
        // but the clean-up.
        drop(spawned);
    }
}

fn remove_live_temps() {
    let paths = match LIVE_TEMPS.lock() {
        Ok(mut v) => std::mem::take(&mut *v),
        Err(poisoned) => std::mem::take(&mut *poisoned.into_inner()),
    };
    for p in paths {
        let _ = std::fs::remove_file(p);
    }
}

fn forget_temp(path: &Path) {
    if let Ok(mut v) = LIVE_TEMPS.lock() {
        v.retain(|p| p != path);
    }
}

/// A temporary file in `dir`, named `.celldesign-tmp-*`, deleted when dropped and on
/// ctrl-c; [`persist`] renames it into place.
pub fn temp_in(dir: &Path) -> std::io::Result<tempfile::NamedTempFile> {
    let tmp = tempfile::Builder::new()
        .prefix(TEMP_PREFIX)
        .tempfile_in(dir)?;
    if let Ok(mut v) = LIVE_TEMPS.lock() {
        v.push(tmp.path().to_path_buf());
    }
    Ok(tmp)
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

/// Fails early, before a long computation, when `path` could not be written: it is an
/// existing directory, or its directory cannot be created or is not writable.
pub fn check_writable(path: &Path) -> anyhow::Result<()> {
    if path.is_dir() {
        bail!(
            "cannot write `{}`: it is a directory (give a file name)",
            path.display()
        );
    }
    let dir = output_dir(path)?;
    temp_in(dir).with_context(|| {
        format!(
            "cannot write `{}`: directory `{}` is not writable",
            path.display(),
            dir.display()
        )
    })?;
    Ok(())
}

/// [`check_writable`] for every output of a command, and no file given twice (e.g.
/// `--out` = `--csv`, which would leave only the last one written). `outputs` are
/// `(option, path)` pairs; the message names both options.
pub fn check_outputs(outputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    for (i, (opt, p)) in outputs.iter().enumerate() {
        for (other, q) in &outputs[..i] {
            if same_file(p, q) {
                bail!(
                    "{other} and {opt} both name `{}`: give each output its own file",
                    p.display()
                );
            }
        }
        check_writable(p).with_context(|| format!("{opt} `{}`", p.display()))?;
    }
    Ok(())
}

/// Fails early when `dir` (an output directory) is an existing file or cannot be
/// created or written.
pub fn check_writable_dir(opt: &str, dir: &Path) -> anyhow::Result<()> {
    if dir.exists() && !dir.is_dir() {
        bail!("{opt} `{}` is a file, not a directory", dir.display());
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{opt}: cannot create directory `{}`", dir.display()))?;
    temp_in(dir)
        .with_context(|| format!("{opt}: directory `{}` is not writable", dir.display()))?;
    Ok(())
}

/// Refuses an output `out` (given as `opt`) that names one of the command's `inputs`:
/// writing it would destroy what the run reads (or what the user gave to compare).
pub fn check_not_an_input(opt: &str, out: &Path, inputs: &[&Path]) -> anyhow::Result<()> {
    for i in inputs {
        if same_file(out, i) {
            bail!(
                "{opt} `{}` is an input of this run: give the output its own file",
                out.display()
            );
        }
    }
    Ok(())
}

/// Refuses a run whose `work` (in `unit`, a float so products cannot overflow) exceeds
/// `max` (the value of `flag`), before any of it is done, naming the flag that raises
/// the limit.
pub fn check_work(work: f64, max: u64, what: &str, unit: &str, flag: &str) -> anyhow::Result<()> {
    // NaN counts as too much.
    if work.is_nan() || work > max as f64 {
        bail!(
            "{what} is about {work:.3e} {unit}, more than {flag} {max}; make it smaller, or raise {flag}"
        );
    }
    Ok(())
}

/// Whether two output paths are the same file (also `out/a.stl` and `./out/a.stl`).
fn same_file(a: &Path, b: &Path) -> bool {
    let norm = |p: &Path| -> std::path::PathBuf {
        let abs = if p.is_absolute() {
            p.to_path_buf()
        } else {
            std::env::current_dir().unwrap_or_default().join(p)
        };
        let mut out = std::path::PathBuf::new();
        for c in abs.components() {
            match c {
                std::path::Component::CurDir => {}
                std::path::Component::ParentDir => {
                    out.pop();
                }
                other => out.push(other),
            }
        }
        out
    };
    norm(a) == norm(b)
}

/// Writes a file atomically: a temporary file (`.celldesign-tmp-*`) in the same
/// directory, then a rename, so an interrupted run never leaves a truncated output.
/// Missing directories are created.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    if path.is_dir() {
        bail!(
            "cannot write `{}`: it is a directory (give a file name)",
            path.display()
        );
    }
    let dir = output_dir(path)?;
    let mut tmp =
        temp_in(dir).with_context(|| format!("cannot write to directory `{}`", dir.display()))?;
    tmp.write_all(bytes)
        .with_context(|| format!("cannot write `{}`", path.display()))?;
    persist(tmp, path)
}

/// Flushes a finished temporary file to disk, gives it ordinary permissions (rw-r--r--;
/// temporary files start private) and renames it over `path`.
pub fn persist(tmp: tempfile::NamedTempFile, path: &Path) -> anyhow::Result<()> {
    let what = || format!("cannot write `{}`", path.display());
    let tmp_path = tmp.path().to_path_buf();
    tmp.as_file().sync_all().with_context(what)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .with_context(what)?;
    }
    let result = tmp.persist(path);
    forget_temp(&tmp_path);
    result.with_context(what)?;
    Ok(())
}

/// `true` when the error is a broken pipe (e.g. output piped into `head`): not a failure.
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    let broken = |io: &std::io::Error| io.kind() == std::io::ErrorKind::BrokenPipe;
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some_and(broken)
            // The csv crate wraps the writer's io::Error without exposing it as a source.
            || c.downcast_ref::<csv::Error>()
                .is_some_and(|e| matches!(e.kind(), csv::ErrorKind::Io(io) if broken(io)))
    })
}

pub use crate::text::fmt_f;

/// Reads the numeric rows of a batch file or `-` (stdin) and calls `row(location,
/// values)` for each; `widths` are the row lengths allowed. The rules are
/// [`super::rows::parse_line`]'s; `location` is `FILE:LINE` for messages.
pub fn for_each_row(
    path: &Path,
    widths: &[usize],
    mut row: impl FnMut(&str, &[f64]) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let name = path.display().to_string();
    let mut reader: Box<dyn BufRead> = if name == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        let f = std::fs::File::open(path).with_context(|| format!("cannot open `{name}`"))?;
        Box::new(std::io::BufReader::new(f))
    };
    let mut buf = Vec::new();
    let mut line_no = 0;
    loop {
        buf.clear();
        let n = reader
            .read_until(b'\n', &mut buf)
            .with_context(|| format!("cannot read `{name}`"))?;
        if n == 0 {
            break;
        }
        line_no += 1;
        let Ok(line) = std::str::from_utf8(&buf) else {
            bail!("{name}:{line_no}: not UTF-8 text");
        };
        match super::rows::parse_line(line_no, line, widths) {
            Ok(Some(values)) => row(&format!("{name}:{line_no}"), &values)?,
            Ok(None) => {}
            Err(e) => bail!("{name}:{e}"),
        }
    }
    Ok(())
}

/// The lines of a text file, each with its 1-based number; a line that is not UTF-8
/// is an error at its number.
pub fn numbered_lines(path: &Path, what: &str) -> anyhow::Result<Vec<(usize, String)>> {
    if path.is_dir() {
        bail!("`{}` is a directory, not {what}", path.display());
    }
    let file = std::fs::File::open(path)
        .with_context(|| format!("cannot read {what} `{}`", path.display()))?;
    let mut reader = std::io::BufReader::new(file);
    let mut out = Vec::new();
    let mut buf = Vec::new();
    for n in 1.. {
        buf.clear();
        let got = reader
            .read_until(b'\n', &mut buf)
            .with_context(|| format!("cannot read {what} `{}`", path.display()))?;
        if got == 0 {
            break;
        }
        let Ok(line) = String::from_utf8(std::mem::take(&mut buf)) else {
            bail!(
                "`{}` line {n}: not UTF-8 text (expected {what}: JSON lines)",
                path.display()
            );
        };
        out.push((n, line));
    }
    Ok(out)
}
