//! The visual outputs of `simulate` and `verify`: glTF animations (`--gltf`), and for
//! `simulate` the video (`--video`). The commands call in here; the work is in
//! [`crate::scene3d`] and [`crate::report`].

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, bail};
use image::RgbImage;
use rayon::prelude::*;

use super::common::{check_outputs, int_in, write_atomic};
use crate::collision::CollisionModel;
use crate::model::Cell;
use crate::model::PartColor;
use crate::report::{
    ApngWriter, GifWriter, HtmlExtras, VIDEO_SIDE_RANGE_PX, VideoRenderer, caption, frames_at_rate,
    verify_html,
};
use crate::scene3d::{CellScene, SceneMotion};
use crate::sim::{self, Perception, SimError, SimFrame, SimOptions, SimRun, Watch};
use crate::verify::{CellReport, Section, VerifyReport};
use crate::vision::{CubePose, PinholeCamera, RenderOptions, Scene, render};

/// `simulate`'s visual outputs.
#[derive(Debug, Default, clap::Args)]
pub struct SimOutputArgs {
    /// Write the simulated run as an animated glTF scene (binary `.glb`): per-link
    /// joint rotations keyed at 30 Hz from the simulated joints, cubes appearing when
    /// produced, riding the belt and the tool, landing in the bins.
    #[arg(long, value_name = "FILE")]
    pub gltf: Option<PathBuf>,
    /// Write a video of the run: an oblique view of the whole cell with the robot,
    /// ray-cast like the camera image, with a caption bar (simulated time, cubes
    /// produced / sorted / in the gripper). `FILE.gif` is a looping GIF, `FILE.png` an
    /// animated PNG (APNG, lossless).
    #[arg(long, value_name = "FILE")]
    pub video: Option<PathBuf>,
    /// Frames per second of simulated time in the video (1 … 50; GIF delays are
    /// whole hundredths of a second).
    #[arg(long, default_value_t = 10, value_name = "FPS", allow_negative_numbers = true,
          value_parser = int_in(1u32, 50), requires = "video")]
    pub video_fps: u32,
    /// Video picture size, WIDTHxHEIGHT in pixels (each side 16 … 4096).
    #[arg(long, default_value = "640x360", value_name = "WxH", allow_hyphen_values = true,
          value_parser = video_size, requires = "video")]
    pub video_size: VideoSize,
}

/// A `--video-size`: width × height (px).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VideoSize {
    /// Width (px).
    pub width_px: u32,
    /// Height (px).
    pub height_px: u32,
}

impl Default for VideoSize {
    fn default() -> Self {
        Self {
            width_px: 640,
            height_px: 360,
        }
    }
}

/// Parses `WIDTHxHEIGHT` with each side in [`VIDEO_SIDE_RANGE_PX`].
fn video_size(s: &str) -> Result<VideoSize, String> {
    let (lo, hi) = VIDEO_SIDE_RANGE_PX;
    let allowed = format!("WIDTHxHEIGHT in pixels, each side {lo} … {hi}, e.g. 640x360");
    let (w, h) = s
        .trim()
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| format!("not a size (allowed: {allowed})"))?;
    let side = |t: &str, name: &str| -> Result<u32, String> {
        match t.trim().parse::<u64>() {
            Ok(v) if v >= u64::from(lo) && v <= u64::from(hi) => Ok(v as u32),
            Ok(v) => Err(format!(
                "{name} {v} px is out of range (allowed: {allowed})"
            )),
            Err(_) => Err(format!(
                "{name} `{t}` is not a whole number (allowed: {allowed})"
            )),
        }
    };
    Ok(VideoSize {
        width_px: side(w, "width")?,
        height_px: side(h, "height")?,
    })
}

/// The most pixels one video may take (frames × width × height): about 8 700 frames of
/// 640×360 (14 min of simulated time at 10 frames per second), some minutes of
/// rendering on two cores.
pub const MAX_VIDEO_PIXELS: f64 = 2e9;

/// The container of a `--video` file, from its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum VideoFormat {
    Gif,
    Apng,
}

/// The video to write.
struct VideoJob {
    path: PathBuf,
    format: VideoFormat,
    fps: u32,
    size: VideoSize,
}

/// Records a run for [`SimOutputArgs`]: the frames a [`Watch`] sees.
pub struct SimRecorder {
    gltf: Option<PathBuf>,
    video: Option<VideoJob>,
    every_s: f64,
    frames: Mutex<Vec<SimFrame>>,
}

impl SimRecorder {
    /// `None` when no visual output is asked for. Fails when one is asked for with
    /// more than one run, or when an output cannot be written.
    pub fn new(
        args: &SimOutputArgs,
        n_jobs: usize,
        duration_s: f64,
    ) -> anyhow::Result<Option<Self>> {
        if args.gltf.is_none() && args.video.is_none() {
            return Ok(None);
        }
        if n_jobs != 1 {
            let flag = if args.gltf.is_some() {
                "--gltf"
            } else {
                "--video"
            };
            bail!(
                "{flag} records one run, but {n_jobs} runs were asked for (drop --runs, or give one --gripper)"
            );
        }
        if let (Some(g), Some(v)) = (&args.gltf, &args.video) {
            check_outputs(&[("--gltf", g), ("--video", v)])?;
        }
        if let Some(p) = &args.gltf {
            check_outputs(&[("--gltf", p)])?;
        }
        let video = match &args.video {
            None => None,
            Some(p) => {
                let ext = p
                    .extension()
                    .map(|e| e.to_string_lossy().to_ascii_lowercase());
                let format = match ext.as_deref() {
                    Some("gif") => VideoFormat::Gif,
                    Some("png" | "apng") => VideoFormat::Apng,
                    _ => bail!(
                        "--video `{}`: unknown video format (allowed: a file name ending in .gif, or .png / .apng for an animated PNG)",
                        p.display()
                    ),
                };
                let size = args.video_size;
                let n_frames = (duration_s * f64::from(args.video_fps)).floor();
                let pixels = n_frames * f64::from(size.width_px) * f64::from(size.height_px);
                if pixels > MAX_VIDEO_PIXELS {
                    bail!(
                        "--video: {n_frames} frames of {}x{} px is {pixels:.2e} pixels, more than the {MAX_VIDEO_PIXELS:.0e} a video may take; shorten --duration, or lower --video-fps or --video-size",
                        size.width_px,
                        size.height_px
                    );
                }
                check_outputs(&[("--video", p)])?;
                Some(VideoJob {
                    path: p.clone(),
                    format,
                    fps: args.video_fps,
                    size,
                })
            }
        };
        // One watch rate for both outputs: the glTF's 30 Hz, or the video's rate when
        // that is finer (the video picks its frames by time).
        let mut every_s = f64::INFINITY;
        if args.gltf.is_some() {
            every_s = every_s.min(1.0 / 30.0);
        }
        if let Some(v) = &video {
            every_s = every_s.min(1.0 / f64::from(v.fps));
        }
        Ok(Some(Self {
            gltf: args.gltf.clone(),
            video,
            every_s,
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
            let notes = std::mem::take(&mut scene.notes);
            let bytes = scene.to_glb();
            write_atomic(path, &bytes)?;
            for n in &notes {
                eprintln!("gltf: note: {n}");
            }
            eprintln!(
                "gltf: {} ({:.1} kB): {} keys over {:.1} s, {} cubes",
                path.display(),
                bytes.len() as f64 / 1e3,
                motion.robot.times_s.len(),
                run.report.sim_time_s,
                motion.cubes.len()
            );
        }
        if let Some(job) = &self.video {
            write_video(job, cell, &frames)?;
        }
        Ok(())
    }
}

/// Renders and writes a video: frames in parallel, a chunk at a time (so memory stays
/// bounded), encoded in order.
fn write_video(job: &VideoJob, cell: &Cell, frames: &[SimFrame]) -> anyhow::Result<()> {
    let picked = frames_at_rate(frames, job.fps);
    let renderer = VideoRenderer::new(cell, job.size.width_px, job.size.height_px)
        .context("cannot set up the video")?;
    let wall = std::time::Instant::now();
    let mut bytes: Vec<u8> = Vec::new();
    let render_all = |push: &mut dyn FnMut(&RgbImage) -> anyhow::Result<()>| {
        for chunk in picked.chunks(16) {
            let imgs: Vec<RgbImage> = chunk
                .par_iter()
                .map(|f| renderer.render(f))
                .collect::<Result<_, _>>()
                .context("cannot render a video frame")?;
            for img in &imgs {
                push(img)?;
            }
        }
        anyhow::Ok(())
    };
    match job.format {
        VideoFormat::Gif => {
            let mut gif = GifWriter::new(&mut bytes, job.fps)?;
            render_all(&mut |img| Ok(gif.push(img)?))?;
        }
        VideoFormat::Apng => {
            let mut apng = ApngWriter::new(
                &mut bytes,
                job.size.width_px,
                job.size.height_px,
                job.fps,
                picked.len(),
            )?;
            render_all(&mut |img| Ok(apng.push(img)?))?;
            apng.finish()?;
        }
    }
    write_atomic(&job.path, &bytes)?;
    let last = picked
        .last()
        .map(|f| format!(", last caption `{}`", caption(f)))
        .unwrap_or_default();
    eprintln!(
        "video: {} ({:.1} kB): {} frames of {}x{} px at {} fps, rendered and encoded in {:.1} s{last}",
        job.path.display(),
        bytes.len() as f64 / 1e3,
        picked.len(),
        job.size.width_px,
        job.size.height_px,
        job.fps,
        wall.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `verify`'s visual outputs.
#[derive(Debug, Default, clap::Args)]
pub struct VerifyOutputArgs {
    /// Write each cell with its certified cycle as an animated glTF scene (binary
    /// `.glb`): every colour's cycle in turn, the trajectories verify certified and
    /// timed (blended through the pick approach where it blends), keyed at 60 Hz, each
    /// colour lasting its reported cycle time. With several cells,
    /// `FILE`'s stem gets `-<cell file stem>` per cell.
    #[arg(long, value_name = "FILE")]
    pub gltf: Option<PathBuf>,
    /// Write the report as one self-contained HTML file (inline CSS, SVG plots, PNG
    /// pictures; no scripts): the verdict, the findings with binding constraints and
    /// fixes, the margins, the cycle times, the plots, the camera frame at the pick,
    /// and links to the glTF scenes of --gltf.
    #[arg(long, value_name = "FILE")]
    pub html: Option<PathBuf>,
}

impl VerifyOutputArgs {
    /// Fails early when an output cannot be written; with several `cells`, also when
    /// two of them would get the same glTF file (the same file stem).
    pub fn check(&self, cells: &[PathBuf]) -> anyhow::Result<()> {
        if let Some(p) = &self.gltf {
            if cells.len() > 1 {
                let paths: Vec<(String, PathBuf)> = cells
                    .iter()
                    .map(|c| {
                        let source = c.display().to_string();
                        let path = per_cell_path(p, &source);
                        (format!("--gltf (for `{source}`)"), path)
                    })
                    .collect();
                let named: Vec<(&str, &Path)> = paths
                    .iter()
                    .map(|(o, q)| (o.as_str(), q.as_path()))
                    .collect();
                check_outputs(&named).context(
                    "--gltf with several cells writes one file per cell file stem: give the cells different file names",
                )?;
            } else {
                check_outputs(&[("--gltf", p)])?;
            }
        }
        if let Some(p) = &self.html {
            let ext = p
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase());
            if !matches!(ext.as_deref(), Some("html" | "htm" | "xhtml")) {
                bail!(
                    "--html `{}`: the file name must end in .html (or .htm, .xhtml)",
                    p.display()
                );
            }
            check_outputs(&[("--html", p)])?;
        }
        Ok(())
    }

    /// Writes the outputs for the verified cells, noting each on stderr (`cells[i]` is
    /// the model of the `i`-th report section, `None` for a file that did not load).
    /// Returns the glTF files written.
    pub fn write(
        &self,
        all: &VerifyReport,
        cells: &[Option<Cell>],
    ) -> anyhow::Result<Vec<PathBuf>> {
        let gltf = self.write_gltf(all, cells)?;
        if let Some(path) = &self.html {
            let extras: Vec<HtmlExtras> = all
                .cells
                .iter()
                .zip(cells)
                .zip(&gltf)
                .map(|((section, cell), g)| html_extras(section, cell.as_ref(), g.as_deref(), path))
                .collect::<anyhow::Result<_>>()?;
            let text = verify_html(all, &extras);
            write_atomic(path, text.as_bytes())?;
            eprintln!(
                "html: {} ({:.1} kB)",
                path.display(),
                text.len() as f64 / 1e3
            );
        }
        Ok(gltf.into_iter().flatten().collect())
    }

    /// The glTF scenes, one entry per section (`None` where none was written).
    fn write_gltf(
        &self,
        all: &VerifyReport,
        cells: &[Option<Cell>],
    ) -> anyhow::Result<Vec<Option<PathBuf>>> {
        let mut written = Vec::new();
        let Some(base) = &self.gltf else {
            return Ok(vec![None; all.cells.len()]);
        };
        let n = all.cells.len();
        for (section, cell) in all.cells.iter().zip(cells) {
            let (Section::Report(report), Some(cell)) = (section, cell) else {
                written.push(None);
                continue;
            };
            let path = if n == 1 {
                base.clone()
            } else {
                per_cell_path(base, &report.source)
            };
            let (bytes, keys, notes) = certified_scene(cell, report)?;
            write_atomic(&path, &bytes)?;
            for n in &notes {
                eprintln!("gltf: note: {n}");
            }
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
            written.push(Some(path));
        }
        Ok(written)
    }
}

/// Size of the HTML report's layout picture (px): shown at 1×, beside the failures.
pub const HTML_LAYOUT_PX: (u32, u32) = (760, 600);

/// The pictures and link of one section of the HTML report.
fn html_extras(
    section: &Section,
    cell: Option<&Cell>,
    gltf: Option<&Path>,
    html: &Path,
) -> anyhow::Result<HtmlExtras> {
    let (Section::Report(_), Some(cell)) = (section, cell) else {
        return Ok(HtmlExtras::default());
    };
    let layout_png = crate::optimize::layout_plot(
        cell,
        cell,
        &format!("{}: layout from above", cell.name),
        HTML_LAYOUT_PX,
    )
    .context("cannot draw the layout for the HTML report")?
    .png;
    let reach_png = crate::report::pick_height_section(cell)
        .context("cannot draw the reachability section for the HTML report")?
        .map(|p| {
            (
                p.png,
                format!(
                    "Reachability at pick height (z = {:.3} m): the share of {} tool-down yaws reached without collision, per {:.0} mm cell, with the fixtures the plane cuts and the targets at that height.",
                    cell.pick_pose_world().translation.vector.z,
                    crate::report::SECTION_YAWS,
                    crate::report::SECTION_VOXEL_M * 1e3
                ),
            )
        });
    let cubes = CubePose::near_stop(cell, &[(PartColor::Red, 0.0, 0.0, 0.0)]);
    let mut scene = Scene::from_cell(cell, &cubes);
    let robot = CollisionModel::new(cell).context("cannot build the robot for the camera frame")?;
    scene.push_robot(&robot, &cell.targets.home);
    let camera_png = PinholeCamera::from_camera(&cell.camera)
        .and_then(|cam| render(&scene, &cam, &RenderOptions::default()))
        .ok()
        .map(|img| -> anyhow::Result<(Vec<u8>, String)> {
            let mut bytes = Vec::new();
            img.write_to(
                &mut std::io::Cursor::new(&mut bytes),
                image::ImageFormat::Png,
            )
            .context("cannot encode the camera frame")?;
            Ok((
                bytes,
                format!(
                    "the cell camera ({}×{} px) with a red cube at the stop point and the robot at home",
                    cell.camera.width_px, cell.camera.height_px
                ),
            ))
        })
        .transpose()?;
    Ok(HtmlExtras {
        layout_png: Some(layout_png),
        camera_png,
        reach_png,
        gltf_href: gltf.map(|g| relative_href(html, g)),
    })
}

/// A link from the HTML file to `target`: the path relative to the HTML file's
/// directory when `target` is inside it, else the absolute path.
fn relative_href(html: &Path, target: &Path) -> String {
    let dir = html.parent().unwrap_or(Path::new(""));
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let (dir, target) = (abs(dir), abs(target));
    match target.strip_prefix(&dir) {
        Ok(rel) => rel
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join("/"),
        Err(_) => format!("file://{}", target.display()),
    }
}

/// The scene of a verified cell with its certified cycle, the number of robot keys, and
/// the scene's notes ([`CellScene::notes`]).
pub fn certified_scene(
    cell: &Cell,
    report: &CellReport,
) -> anyhow::Result<(Vec<u8>, usize, Vec<String>)> {
    // The plan verify certified, planned again (deterministic: the same trajectories).
    let ik = crate::motion::CellIk::new(cell)?;
    let plan = crate::motion::CyclePlan::for_cell(&ik, &mut crate::collision::Scratch::default());
    let motion = SceneMotion::from_certified_cycles(cell, &plan)
        .with_context(|| format!("cannot animate the certified cycle of `{}`", report.source))?;
    let mut scene = CellScene::new(cell, &cell.targets.home).context("cannot build the scene")?;
    scene.add_motion(&motion)?;
    let notes = std::mem::take(&mut scene.notes);
    Ok((scene.to_glb(), motion.robot.times_s.len(), notes))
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
