//! `celldesign merge SHARD.jsonl...`: combine the outputs of `verify --tolerance
//! --shard I/N` into the report of the whole run, byte for byte what one unsharded run
//! prints. Exit 0 when the requirement holds, 1 when not, 2 for shards that do not make
//! up one whole run.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use super::Status;
use super::common::{TextOrJson, check_not_an_input, check_outputs, numbered_lines};
use crate::tolerance::{RunHeader, SHARD_SCHEMA, SampleRecord};

/// Arguments of `merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Shard files (JSON lines from `verify --tolerance … --shard I/N`).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output format (text or json).
    #[arg(long, value_enum, default_value_t = TextOrJson::Text)]
    pub format: TextOrJson,
    /// Also write a JUnit XML report (one testcase: the tolerance requirement).
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
}

fn read_shard(path: &Path) -> anyhow::Result<(RunHeader, Vec<SampleRecord>)> {
    let lines = numbered_lines(path, "the shard file")?;
    let mut lines = lines.into_iter();
    let (_, first) = lines
        .next()
        .with_context(|| format!("`{}` is empty, not a shard file", path.display()))?;
    let header: RunHeader = serde_json::from_str(&first).with_context(|| {
        format!(
            "`{}` line 1 is not a shard header (schema `{SHARD_SCHEMA}`)",
            path.display()
        )
    })?;
    if header.schema != SHARD_SCHEMA {
        bail!(
            "`{}`: schema `{}`, expected `{SHARD_SCHEMA}`",
            path.display(),
            header.schema
        );
    }
    header
        .validate()
        .with_context(|| format!("`{}` line 1: not a usable shard header", path.display()))?;
    let mut records = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let r: SampleRecord = serde_json::from_str(&line)
            .with_context(|| format!("`{}` line {n}: not a sample record", path.display()))?;
        header.check_record(&r).with_context(|| {
            format!("`{}` line {n}: not a record of its header", path.display())
        })?;
        records.push(r);
    }
    Ok((header, records))
}

/// Runs `merge`.
pub fn run(args: &MergeArgs) -> anyhow::Result<Status> {
    if let Some(p) = &args.junit {
        check_outputs(&[("--junit", p)])?;
        let inputs: Vec<&std::path::Path> = args.files.iter().map(PathBuf::as_path).collect();
        check_not_an_input("--junit", p, &inputs)?;
    }
    let shards = args
        .files
        .iter()
        .map(|p| read_shard(p))
        .collect::<anyhow::Result<Vec<_>>>()?;
    // Name the files of a mismatch or a duplicate (the library names only samples).
    let mut seen: std::collections::HashMap<u64, usize> = std::collections::HashMap::new();
    for (k, (h, recs)) in shards.iter().enumerate() {
        if let Some(why) = shards[0].0.differs_from(h) {
            bail!(
                "`{}` and `{}` are not shards of one run: {why}",
                args.files[0].display(),
                args.files[k].display()
            );
        }
        for r in recs {
            if let Some(j) = seen.insert(r.index, k) {
                bail!(
                    "sample {} is in both `{}` and `{}`: give each shard once",
                    r.index,
                    args.files[j].display(),
                    args.files[k].display()
                );
            }
        }
    }
    let report = crate::tolerance::merge(shards).context("cannot merge the shard files")?;
    super::tolerance::emit(vec![report], args.format, args.junit.as_ref())
}
