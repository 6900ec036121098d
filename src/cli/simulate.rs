//! `celldesign simulate`: the headless pick-and-place simulation, one run or the seed's
//! five-run tables per gripper.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::Context;
use rayon::prelude::*;

use super::Status;
use super::common::{TextOrJson, check_writable_dir, f64_in, int_in, load_cell, write_atomic};
use crate::model::{Cell, GripperKind};
use crate::sim::{self, RunsSummary, SimOptions, SimReport, SimRun};

/// Gripper choice on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum GripperArg {
    /// Suction cup.
    Vacuum,
    /// OnRobot RG2 two-finger gripper.
    Rg2,
}

impl From<GripperArg> for GripperKind {
    fn from(g: GripperArg) -> Self {
        match g {
            GripperArg::Vacuum => GripperKind::Vacuum,
            GripperArg::Rg2 => GripperKind::Rg2,
        }
    }
}

/// Arguments of `simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// Cell file (default: the built-in cell).
    #[arg(long)]
    pub cell: Option<PathBuf>,
    /// Simulated duration (s, 1 … 86400); default: the cell's `sim.duration` (300 s).
    #[arg(long, allow_negative_numbers = true, value_parser = f64_in(1.0, false, 86_400.0, " s"))]
    pub duration: Option<f64>,
    /// Producer seed; with --runs, the first of N consecutive seeds.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true,
          value_parser = int_in(0u64, u64::MAX))]
    pub seed: u64,
    /// Gripper; default: the cell's (one run) or both (with --runs).
    #[arg(long, value_enum)]
    pub gripper: Option<GripperArg>,
    /// Repeat with seeds N..N+runs−1 and print the seed's table layout (Tables 2–4).
    #[arg(long, allow_negative_numbers = true, value_parser = int_in(1u32, 1000))]
    pub runs: Option<u32>,
    /// Refuse to start when the runs add up to more than this many simulation steps
    /// (runs × grippers × duration / sim.time_step). The default, 2·10⁶, is about
    /// 4.6 simulated hours at the default 120 Hz; raise it for longer campaigns.
    #[arg(long, default_value_t = MAX_WORK_DEFAULT, allow_negative_numbers = true,
          value_parser = int_in(1u64, u64::MAX))]
    pub max_work: u64,
    /// Output format (text or json).
    #[arg(long, value_enum, default_value_t = TextOrJson::Text)]
    pub format: TextOrJson,
    /// Save the camera frame and a top view of the cell at every pick into DIR.
    #[arg(long, value_name = "DIR")]
    pub frames: Option<PathBuf>,
    /// Write a cycle-time histogram per run (PNG and SVG) into DIR.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Error added to every detected yaw (degrees): fault injection for the RG2.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true,
          value_parser = f64_in(-180.0, false, 180.0, "°"))]
    pub yaw_error_deg: f64,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Visual outputs (glTF animation, video).
    #[command(flatten)]
    pub visual: super::outputs::SimOutputArgs,
}

/// Default of `--max-work` (simulation steps).
pub const MAX_WORK_DEFAULT: u64 = 2_000_000;

/// Runs `simulate`.
pub fn run(args: &SimulateArgs) -> anyhow::Result<Status> {
    let base = load_cell(args.cell.as_deref())?;
    let duration_s = args.duration.unwrap_or(base.sim.duration_s);
    if !(duration_s.is_finite() && duration_s > 0.0) {
        anyhow::bail!("--duration must be a positive number of seconds, got {duration_s}");
    }
    if !args.yaw_error_deg.is_finite() {
        anyhow::bail!("--yaw-error-deg must be finite");
    }
    let grippers: Vec<GripperKind> = match (args.gripper, args.runs) {
        (Some(g), _) => vec![g.into()],
        (None, Some(_)) => vec![GripperKind::Vacuum, GripperKind::Rg2],
        (None, None) => vec![base.tool.gripper.kind],
    };
    let n_runs = args.runs.unwrap_or(1).max(1);
    if args.seed.checked_add(u64::from(n_runs) - 1).is_none() {
        anyhow::bail!(
            "--seed {} with --runs {n_runs} would go past the largest seed {}",
            args.seed,
            u64::MAX
        );
    }
    let steps = grippers.len() as f64 * f64::from(n_runs) * (duration_s / base.sim.dt_s).ceil();
    if steps > args.max_work as f64 {
        anyhow::bail!(
            "{} run(s) × {} gripper(s) × {duration_s} s at a {:.5} s time step is {steps:.3e} simulation steps, more than --max-work {}; shorten --duration, use fewer --runs, or raise --max-work",
            n_runs,
            grippers.len(),
            base.sim.dt_s,
            args.max_work
        );
    }
    if let Some(dir) = &args.frames {
        check_writable_dir("--frames", dir)?;
    }
    if let Some(dir) = &args.plots {
        check_writable_dir("--plots", dir)?;
    }
    let jobs: Vec<(GripperKind, u64)> = grippers
        .iter()
        .flat_map(|g| (0..n_runs).map(move |k| (*g, args.seed + u64::from(k))))
        .collect();
    let recorder = super::outputs::SimRecorder::new(&args.visual, jobs.len(), duration_s)?;
    let bar = progress_bar(!args.quiet && std::io::stderr().is_terminal(), jobs.len());
    let wall = Instant::now();
    let runs = simulate_jobs(
        args,
        &base,
        &jobs,
        duration_s,
        recorder.as_ref(),
        bar.as_ref(),
    )?;
    let wall_s = wall.elapsed().as_secs_f64();
    if let (Some(rec), Some((g, run))) = (recorder, runs.first()) {
        rec.finish(&sim::cell_with_gripper(&base, *g), run)?;
    }
    if let Some(dir) = &args.frames {
        save_frames(dir, &runs)?;
    }
    if let Some(dir) = &args.plots {
        save_plots(dir, &base, &runs)?;
    }
    let reports: Vec<&SimReport> = runs.iter().map(|(_, r)| &r.report).collect();
    let mut stdout = std::io::stdout().lock();
    match (args.format, args.runs.is_some()) {
        (TextOrJson::Json, false) => {
            writeln!(stdout, "{}", serde_json::to_string_pretty(reports[0])?)?
        }
        (TextOrJson::Json, true) => writeln!(
            stdout,
            "{}",
            serde_json::to_string_pretty(&RunsSummary::new(&reports, &grippers, wall_s))?
        )?,
        (TextOrJson::Text, false) => write!(stdout, "{}", reports[0].text(&base.name))?,
        (TextOrJson::Text, true) => write!(
            stdout,
            "{}",
            RunsSummary::new(&reports, &grippers, wall_s).text()
        )?,
    }
    let problems = reports
        .iter()
        .any(|r| !r.accounted() || !r.failures.given_up.is_empty() || !r.problems().is_empty());
    Ok(if problems {
        Status::Problems
    } else {
        Status::Ok
    })
}

/// The progress bar over all runs (1000 ticks each), when it is shown.
fn progress_bar(show: bool, runs: usize) -> Option<indicatif::ProgressBar> {
    if show {
        let b = indicatif::ProgressBar::new(runs as u64 * 1000);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} simulating [{bar:40}] {percent:>3}% {elapsed_precise} ETA {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        Some(b)
    } else {
        None
    }
}

/// Simulates every (gripper, seed) job in parallel; the last error when any failed.
fn simulate_jobs(
    args: &SimulateArgs,
    base: &Cell,
    jobs: &[(GripperKind, u64)],
    duration_s: f64,
    recorder: Option<&super::outputs::SimRecorder>,
    bar: Option<&indicatif::ProgressBar>,
) -> anyhow::Result<Vec<(GripperKind, SimRun)>> {
    let errors = Mutex::new(Vec::new());
    let runs: Vec<(GripperKind, SimRun)> = jobs
        .par_iter()
        .filter_map(|(g, seed)| {
            let cell = sim::cell_with_gripper(base, *g);
            let opts = SimOptions {
                gripper: *g,
                duration_s,
                seed: *seed,
                yaw_error_rad: args.yaw_error_deg.to_radians(),
                keep_frames: args.frames.is_some(),
                ..SimOptions::for_cell(&cell)
            };
            let mut perception = match sim::default_perception(&cell) {
                Ok(p) => p,
                Err(e) => {
                    if let Ok(mut v) = errors.lock() {
                        v.push(anyhow::Error::new(e).context("cannot set up the camera"));
                    }
                    return None;
                }
            };
            let mut last = 0u64;
            let mut progress = |f: f64| {
                if let Some(b) = bar {
                    let now = (f * 1000.0) as u64;
                    b.inc(now.saturating_sub(last));
                    last = now;
                }
            };
            match super::outputs::SimRecorder::simulate(
                recorder,
                &cell,
                &opts,
                perception.as_mut(),
                &mut progress,
            ) {
                Ok(r) => Some((*g, r)),
                Err(e) => {
                    if let Ok(mut v) = errors.lock() {
                        v.push(anyhow::Error::new(e).context(format!(
                            "simulation of cell `{}` ({} gripper, seed {seed}) failed",
                            cell.name,
                            g.name()
                        )));
                    }
                    None
                }
            }
        })
        .collect();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let Some(e) = errors.into_inner().ok().and_then(|mut v| v.pop()) {
        return Err(e);
    }
    Ok(runs)
}

fn save_plots(dir: &Path, cell: &Cell, runs: &[(GripperKind, SimRun)]) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create plots directory `{}`", dir.display()))?;
    for (g, run) in runs {
        let r = &run.report;
        let h = &r.cycle_histogram;
        let stem = format!("cycle_times_{}_seed{}", g.name(), r.seed);
        let title = format!(
            "{}: {} gripper, seed {}, {} cycles in {:.0} s",
            cell.name,
            g.name(),
            r.seed,
            h.counts.iter().sum::<usize>(),
            r.sim_time_s
        );
        let p = crate::report::cycle_time_histogram(
            &stem,
            &title,
            h.start_s,
            h.bin_width_s,
            &h.counts,
            r.mean_cycle_s,
        )?;
        write_atomic(&dir.join(format!("{stem}.png")), &p.png)?;
        write_atomic(&dir.join(format!("{stem}.svg")), p.svg.as_bytes())?;
    }
    Ok(())
}

fn save_frames(dir: &Path, runs: &[(GripperKind, SimRun)]) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create frames directory `{}`", dir.display()))?;
    for (g, run) in runs {
        for (k, f) in run.frames.iter().enumerate() {
            let stem = format!("{}_seed{}_pick{:03}", g.name(), run.report.seed, k);
            let png = |img: &image::RgbImage| -> anyhow::Result<Vec<u8>> {
                let mut bytes = Vec::new();
                img.write_to(
                    &mut std::io::Cursor::new(&mut bytes),
                    image::ImageFormat::Png,
                )
                .context("cannot encode PNG")?;
                Ok(bytes)
            };
            if let Some(cam) = &f.camera {
                write_atomic(&dir.join(format!("{stem}_camera.png")), &png(cam)?)?;
            }
            write_atomic(&dir.join(format!("{stem}_top.png")), &png(&f.top_view)?)?;
        }
    }
    Ok(())
}
