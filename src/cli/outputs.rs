//! The visual outputs of `simulate` and `verify`: glTF animations (`--gltf`), and for
//! `simulate` the video (`--video`). The commands call in here; the work is in
//! [`crate::scene3d`] and [`crate::report`].

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, bail};

use super::common::{check_writable, write_atomic};
use crate::model::Cell;
use crate::scene3d::{CellScene, SceneMotion};
use crate::sim::{self, Perception, SimError, SimFrame, SimOptions, SimRun, Watch};
use crate::verify::{CellReport, Section, VerifyReport};

/// `simulate`'s visual outputs.
#[derive(Debug, Default, clap::Args)]
pub struct SimOutputArgs {
    /// Write the simulated run as an animated glTF scene (binary `.glb`): per-link
    /// joint rotations keyed at 30 Hz from the simulated joints, cubes appearing when
    /// produced, riding the belt and the tool, landing in the bins.
    #[arg(long, value_name = "FILE")]
    pub gltf: Option<PathBuf>,
}

/// Records a run for [`SimOutputArgs`]: the frames a [`Watch`] sees.
pub struct SimRecorder {
    gltf: Option<PathBuf>,
    every_s: f64,
    frames: Mutex<Vec<SimFrame>>,
}

impl SimRecorder {
    /// `None` when no visual output is asked for. Fails when one is asked for with
    /// more than one run, or when an output cannot be written.
    pub fn new(args: &SimOutputArgs, n_jobs: usize) -> anyhow::Result<Option<Self>> {
        if args.gltf.is_none() {
            return Ok(None);
        }
        if n_jobs != 1 {
            bail!(
                "--gltf records one run, but {n_jobs} runs were asked for (drop --runs, or give one --gripper)"
            );
        }
        if let Some(p) = &args.gltf {
            check_writable(p)?;
        }
        Ok(Some(Self {
            gltf: args.gltf.clone(),
            every_s: 1.0 / 30.0,
            frames: Mutex::new(Vec::new()),
        }))
    }

    /// Runs the simulation, watched when there is a recorder.
    pub fn simulate(
        recorder: Option<&Self>,
        cell: &Cell,
        opts: &SimOptions,
        perception: &mut dyn Perception,
        progress: &mut dyn FnMut(f64),
    ) -> Result<SimRun, SimError> {
        let Some(rec) = recorder else {
            return sim::simulate_with(cell, opts, perception, progress);
        };
        let mut local: Vec<SimFrame> = Vec::new();
        let mut push = |f: &SimFrame| local.push(f.clone());
        let mut watch = Watch {
            every_s: rec.every_s,
            on_frame: &mut push,
        };
        let run = sim::simulate_watched(cell, opts, perception, progress, Some(&mut watch));
        if let Ok(mut frames) = rec.frames.lock() {
            *frames = local;
        }
        run
    }

    /// Writes the outputs of the recorded run, noting each on stderr (stdout may be
    /// the JSON report).
    pub fn finish(self, cell: &Cell, run: &SimRun) -> anyhow::Result<()> {
        let frames = self.frames.into_inner().unwrap_or_default();
        if let Some(path) = &self.gltf {
            let motion = SceneMotion::from_sim_frames("simulation", &frames);
            let mut scene =
                CellScene::new(cell, &cell.targets.home).context("cannot build the scene")?;
            scene
                .add_motion(&motion)
                .context("cannot animate the simulated run")?;
            let bytes = scene.to_glb();
            write_atomic(path, &bytes)?;
            eprintln!(
                "gltf: {} ({:.1} kB): {} keys over {:.1} s, {} cubes",
                path.display(),
                bytes.len() as f64 / 1e3,
                motion.robot.times_s.len(),
                run.report.sim_time_s,
                motion.cubes.len()
            );
        }
        Ok(())
    }
}

/// `verify`'s visual outputs.
#[derive(Debug, Default, clap::Args)]
pub struct VerifyOutputArgs {
    /// Write each cell with its certified cycle as an animated glTF scene (binary
    /// `.glb`): every colour's moves in turn, keyed at 60 Hz. With several cells,
    /// `FILE`'s stem gets `-<cell file stem>` per cell.
    #[arg(long, value_name = "FILE")]
    pub gltf: Option<PathBuf>,
}

impl VerifyOutputArgs {
    /// Fails early when an output cannot be written.
    pub fn check(&self) -> anyhow::Result<()> {
        if let Some(p) = &self.gltf {
            check_writable(p)?;
        }
        Ok(())
    }

    /// Writes the outputs for the verified cells, noting each on stderr (`cells[i]` is the model of the
    /// `i`-th report section, `None` for a file that did not load).
    pub fn write(
        &self,
        all: &VerifyReport,
        cells: &[Option<Cell>],
    ) -> anyhow::Result<Vec<PathBuf>> {
        let mut written = Vec::new();
        let Some(base) = &self.gltf else {
            return Ok(written);
        };
        let n = all.cells.len();
        for (section, cell) in all.cells.iter().zip(cells) {
            let (Section::Report(report), Some(cell)) = (section, cell) else {
                continue;
            };
            let path = if n == 1 {
                base.clone()
            } else {
                per_cell_path(base, &report.source)
            };
            let (bytes, keys) = certified_scene(cell, report)?;
            write_atomic(&path, &bytes)?;
            if keys > 0 {
                eprintln!(
                    "gltf: {} ({:.1} kB): certified cycle, {keys} keys",
                    path.display(),
                    bytes.len() as f64 / 1e3
                );
            } else {
                eprintln!(
                    "gltf: {} ({:.1} kB): no certified cycle to animate",
                    path.display(),
                    bytes.len() as f64 / 1e3
                );
            }
            written.push(path);
        }
        Ok(written)
    }
}

/// The scene of a verified cell with its certified cycle, and the number of robot keys.
pub fn certified_scene(cell: &Cell, report: &CellReport) -> anyhow::Result<(Vec<u8>, usize)> {
    let motion =
        SceneMotion::from_certified_cycles(cell, &report.targets, &report.moves, &report.cycles)
            .with_context(|| {
                format!("cannot animate the certified cycle of `{}`", report.source)
            })?;
    let mut scene = CellScene::new(cell, &cell.targets.home).context("cannot build the scene")?;
    scene.add_motion(&motion)?;
    Ok((scene.to_glb(), motion.robot.times_s.len()))
}

/// `out/run.glb` + `cells/a.toml` → `out/run-a.glb`.
fn per_cell_path(base: &Path, source: &str) -> PathBuf {
    let stem = base
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = base.extension().map(|s| s.to_string_lossy().into_owned());
    let cell = Path::new(source)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "cell".into());
    let name = match ext {
        Some(e) => format!("{stem}-{cell}.{e}"),
        None => format!("{stem}-{cell}"),
    };
    base.with_file_name(name)
}
