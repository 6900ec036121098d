//! `celldesign merge SHARD.jsonl...`: combine the outputs of `verify --tolerance
//! --shard I/N` into the report of the whole run, byte for byte what one unsharded run
//! prints. Exit 0 when the requirement holds, 1 when not, 2 for shards that do not make
//! up one whole run.

use std::io::BufRead;
use std::path::PathBuf;

use anyhow::{Context, bail};

use super::Status;
use super::common::TextOrJson;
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

fn read_shard(path: &PathBuf) -> anyhow::Result<(RunHeader, Vec<SampleRecord>)> {
    let file = std::fs::File::open(path)
        .with_context(|| format!("cannot read the shard file `{}`", path.display()))?;
    let mut lines = std::io::BufReader::new(file).lines();
    let first = lines
        .next()
        .transpose()?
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
    let mut records = Vec::new();
    for (k, line) in lines.enumerate() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let r: SampleRecord = serde_json::from_str(&line)
            .with_context(|| format!("`{}` line {}: not a sample record", path.display(), k + 2))?;
        records.push(r);
    }
    Ok((header, records))
}

/// Runs `merge`.
pub fn run(args: &MergeArgs) -> anyhow::Result<Status> {
    let shards = args
        .files
        .iter()
        .map(read_shard)
        .collect::<anyhow::Result<Vec<_>>>()?;
    let report = crate::tolerance::merge(shards).context("cannot merge the shard files")?;
    super::tolerance::emit(vec![report], args.format, args.junit.as_ref())
}
