//! `celldesign verify [CELL]...`: certify cells offline. One section per cell; exit 0
//! when every check of every cell passes, 1 when any check fails, 2 when a cell file
//! is invalid (the worst over the cells). See [`crate::verify`] for the checks and the
//! JSON schema.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;

use super::Status;
use super::common::{TextOrJson, check_not_an_input, check_outputs, f64_in, int_in, write_atomic};
use crate::verify::{
    RunOutcome, SCHEMA, Section, SimSetting, VerifyOptions, VerifyReport, verify_cell,
};

/// Arguments of `verify`.
#[derive(Debug, clap::Args)]
pub struct VerifyArgs {
    /// Cell files (TOML). Without any, the built-in default cell.
    pub cells: Vec<PathBuf>,
    /// Output format (text or json).
    #[arg(long, value_enum, default_value_t = TextOrJson::Text)]
    pub format: TextOrJson,
    /// Also write a JUnit XML report (one testcase per check), atomically.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// A previous `--format json` report: also fail when a margin got worse than there.
    #[arg(long, value_name = "REPORT.json")]
    pub baseline: Option<PathBuf>,
    /// Relative tolerance for `--baseline` (a margin may drop by this fraction, or by
    /// 0.005 in its unit, whichever is larger).
    #[arg(long, default_value_t = 0.10, allow_negative_numbers = true,
          value_parser = f64_in(0.0, false, 1.0, ""))]
    pub baseline_tol: f64,
    /// Skip certification by simulation (reported as `skipped`, not as a pass).
    /// `--tolerance` never simulates: there it changes nothing.
    #[arg(long)]
    pub no_sim: bool,
    /// Simulated time for the certification run (s).
    #[arg(long, default_value_t = 120.0, allow_negative_numbers = true,
          value_parser = f64_in(1.0, false, 3600.0, " s"))]
    pub sim_duration: f64,
    /// Do not search for fixture moves that fix failing checks.
    #[arg(long)]
    pub no_fix: bool,
    /// Visual outputs (glTF animation of the certified cycle, HTML report).
    #[command(flatten)]
    pub visual: super::outputs::VerifyOutputArgs,
    /// Monte-Carlo over installation errors instead of one verification: σ of every
    /// fixture's planar offset per axis (m) and of its yaw (°), e.g. `0.005,1` (see
    /// `[tolerance]` for per-fixture values).
    #[arg(long, value_name = "POS_M,ANGLE_DEG", allow_hyphen_values = true,
          conflicts_with_all = ["baseline", "sim_duration", "no_fix", "gltf", "html"])]
    pub tolerance: Option<String>,
    /// `--tolerance`: number of samples.
    #[arg(long, default_value_t = 1000, requires = "tolerance", allow_negative_numbers = true,
          value_parser = int_in(1u64, MAX_SAMPLES))]
    pub samples: u64,
    /// `--tolerance`: the seed; a sample is a pure function of (cell, seed, index).
    #[arg(long, default_value_t = 1, requires = "tolerance", allow_negative_numbers = true,
          value_parser = int_in(0u64, u64::MAX))]
    pub seed: u64,
    /// `--tolerance`: refuse to start when the run (this shard's part of it with
    /// `--shard`) would evaluate more than this many samples, each a static
    /// verification. The default, 20000, is a few minutes on 2 cores (about 136 samples
    /// per CPU-second were measured on the default cell); raise it for bigger runs.
    #[arg(long, default_value_t = MAX_WORK_DEFAULT, requires = "tolerance",
          allow_negative_numbers = true, value_parser = int_in(1u64, u64::MAX))]
    pub max_work: u64,
    /// `--tolerance`: evaluate only the samples i ≡ I (mod N), I in 0..N, and write them
    /// as JSON lines for `celldesign merge`.
    #[arg(
        long,
        value_name = "I/N",
        allow_hyphen_values = true,
        requires = "tolerance",
        conflicts_with = "junit"
    )]
    pub shard: Option<String>,
}

/// The most samples `--samples` takes (the work estimate, `--max-work`, refuses far
/// fewer unless raised).
pub const MAX_SAMPLES: u64 = 1_000_000_000;

/// Default of `--max-work` (samples, each a static verification).
pub const MAX_WORK_DEFAULT: u64 = 20_000;

/// Fails early when an output of `verify` cannot be written, two outputs name one file,
/// or an output names an input cell (or the baseline).
pub(super) fn check_verify_outputs(args: &VerifyArgs) -> anyhow::Result<()> {
    let mut outputs: Vec<(&str, &std::path::Path)> = Vec::new();
    if let Some(p) = &args.junit {
        outputs.push(("--junit", p));
    }
    if let Some(p) = &args.visual.html {
        outputs.push(("--html", p));
    }
    // With several cells the glTF files are per cell (checked by `visual.check`).
    let gltf_single = args.cells.len() <= 1;
    if let (Some(p), true) = (&args.visual.gltf, gltf_single) {
        outputs.push(("--gltf", p));
    }
    // The formats are checked first (`--html` must end in .html): the clearer message.
    args.visual.check(&args.cells)?;
    check_outputs(&outputs)?;
    let mut inputs: Vec<&std::path::Path> = args.cells.iter().map(PathBuf::as_path).collect();
    if let Some(b) = &args.baseline {
        inputs.push(b);
    }
    for (opt, p) in &outputs {
        check_not_an_input(opt, p, &inputs)?;
    }
    Ok(())
}

/// `--baseline`: an earlier verify JSON report, checked to be one.
fn read_baseline(args: &VerifyArgs) -> anyhow::Result<Option<serde_json::Value>> {
    Ok(match &args.baseline {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read the baseline `{}`", p.display()))?;
            let v: serde_json::Value = serde_json::from_str(&text).with_context(|| {
                format!("the baseline `{}` is not a verify JSON report", p.display())
            })?;
            if v["schema"] != SCHEMA {
                anyhow::bail!(
                    "the baseline `{}` is not a verify JSON report (schema `{SCHEMA}` expected)",
                    p.display()
                );
            }
            Some(v)
        }
        None => None,
    })
}

/// Runs `verify` without `--tolerance` (with it, [`super::tolerance::run`]: the
/// dispatch is in `cli::run`, so this file and the tolerance command's do not use each
/// other both ways).
pub fn run(args: &VerifyArgs) -> anyhow::Result<Status> {
    check_verify_outputs(args)?;
    if !(args.baseline_tol.is_finite() && args.baseline_tol >= 0.0) {
        anyhow::bail!(
            "--baseline-tol must be a non-negative fraction, got {}",
            args.baseline_tol
        );
    }
    if !(args.no_sim || args.sim_duration.is_finite() && args.sim_duration > 0.0) {
        anyhow::bail!(
            "--sim-duration must be positive and finite, got {} s",
            args.sim_duration
        );
    }
    let baseline = read_baseline(args)?;
    let opts = VerifyOptions {
        simulation: if args.no_sim {
            SimSetting::Skip {
                run_s: args.sim_duration,
            }
        } else {
            SimSetting::Run {
                duration_s: args.sim_duration,
            }
        },
        suggest_fixes: !args.no_fix,
    };
    let inputs: Vec<Option<PathBuf>> = if args.cells.is_empty() {
        vec![None]
    } else {
        args.cells.iter().cloned().map(Some).collect()
    };
    let mut sections = Vec::new();
    let mut models = Vec::new();
    let mut worst = 0u8;
    for input in &inputs {
        let source = input.as_ref().map_or_else(
            || crate::spec::DEFAULT_CELL_NAME.to_string(),
            |p| p.display().to_string(),
        );
        let cell = match input {
            Some(p) => crate::robot_desc::load_cell_file(p),
            None => Ok(crate::spec::default_cell()),
        };
        let cell = match cell {
            Ok(c) => c,
            Err(e) => {
                let err = anyhow::Error::new(e);
                let mut text = format!("{err}");
                for c in err.chain().skip(1) {
                    text += &format!("\n  caused by: {c}");
                }
                if args.format != TextOrJson::Json {
                    eprintln!("error: {text}");
                }
                worst = 2;
                sections.push(Section::Error {
                    source,
                    outcome: RunOutcome::Error,
                    error: text,
                });
                models.push(None);
                continue;
            }
        };
        let mut report = verify_cell(&cell, &source, &opts)
            .with_context(|| format!("cannot verify `{source}`"))?;
        if let Some(b) = &baseline {
            report.add_baseline(b, args.baseline_tol);
        }
        if !report.passed() {
            worst = worst.max(1);
        }
        if args.format != TextOrJson::Json {
            write!(std::io::stdout().lock(), "{}", report.text())?;
        }
        sections.push(Section::Report(Box::new(report)));
        models.push(Some(cell));
    }
    let all = VerifyReport {
        schema: SCHEMA.into(),
        outcome: RunOutcome::from_exit_code(worst),
        cells: sections,
    };
    if args.format == TextOrJson::Json {
        writeln!(
            std::io::stdout().lock(),
            "{}",
            serde_json::to_string_pretty(&all)?
        )?;
    }
    if let Some(p) = &args.junit {
        write_atomic(p, all.junit()?.as_bytes())?;
    }
    args.visual.write(&all, &models)?;
    match worst {
        0 => Ok(Status::Ok),
        1 => Ok(Status::Problems),
        _ => Err(anyhow::anyhow!(
            "{} of {} cell file(s) invalid",
            all.cells
                .iter()
                .filter(|s| matches!(s, Section::Error { .. }))
                .count(),
            all.cells.len()
        )),
    }
}
