//! `celldesign camera`: render the cell's camera view with cubes on the belt to a PNG.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, bail};

use super::Status;
use super::common::{check_outputs, f64_in, int_in, load_cell, write_atomic};
use crate::math::{Point3, Vector3};
use crate::model::{Cell, PartColor};
use crate::vision::{CubePose, PinholeCamera, RenderOptions, Scene, render};

/// Arguments of `camera`.
#[derive(Debug, clap::Args)]
pub struct CameraArgs {
    /// Cell file (default: the built-in cell).
    #[arg(long)]
    pub cell: Option<PathBuf>,
    /// Where to write the PNG (written atomically; the directory is created).
    #[arg(long, default_value = "out/camera.png")]
    pub out: PathBuf,
    /// Cubes resting on the belt: `color:x,y,yaw_deg;...` with world x, y in metres and
    /// the yaw about world z in degrees, e.g. `red:0,-0.8,15;blue:0.05,-1.0,-30`.
    /// Default: one cube of each colour at and just before the stop point.
    #[arg(long, allow_hyphen_values = true)]
    pub cubes: Option<String>,
    /// Standard deviation of Gaussian pixel noise (grey levels, 0 … 255).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true,
          value_parser = f64_in(0.0, false, 255.0, " grey levels"))]
    pub noise: f64,
    /// Brightness factor (1 = nominal; 0 … 10).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true,
          value_parser = f64_in(0.0, false, 10.0, ""))]
    pub brightness: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true,
          value_parser = int_in(0u64, u64::MAX))]
    pub seed: u64,
    /// Supersampling per pixel edge on edge pixels (1 = no anti-aliasing; 1 … 16).
    #[arg(long, default_value_t = 4, allow_negative_numbers = true,
          value_parser = int_in(1u32, 16))]
    pub supersample: u32,
}

/// Where a cube of the cell resting on the belt at world `(x, y)` has its centre.
fn resting_center(cell: &Cell, x_m: f64, y_m: f64) -> Point3<f64> {
    let conv = &cell.conveyor;
    let n = conv.world_from_conveyor * Vector3::z();
    let p0 = conv.world_from_conveyor * Point3::origin();
    // The belt plane's height at (x, y), then half a cube up along its normal.
    let z_m = p0.z - (n.x * (x_m - p0.x) + n.y * (y_m - p0.y)) / n.z;
    Point3::new(x_m, y_m, z_m) + n * (0.5 * cell.producer.cube_size_m)
}

/// The default scene: red at the stop point, green and blue upstream of it.
fn default_cubes(cell: &Cell) -> Vec<CubePose> {
    let conv = &cell.conveyor;
    let s_m = cell.producer.cube_size_m;
    [
        (PartColor::Red, 0.0, 0.0, 15.0),
        (PartColor::Green, -2.0 * s_m, 0.6 * s_m, -30.0),
        (PartColor::Blue, -3.8 * s_m, -0.6 * s_m, 40.0),
    ]
    .into_iter()
    .map(|(color, dx_m, dy_m, yaw_deg)| {
        let p = conv.world_from_conveyor * Point3::new(conv.stop_x_m + dx_m, dy_m, 0.0);
        CubePose {
            color,
            center_world: resting_center(cell, p.x, p.y),
            yaw_rad: f64::to_radians(yaw_deg),
        }
    })
    .collect()
}

/// Parses `--cubes`.
pub fn parse_cubes(cell: &Cell, text: &str) -> anyhow::Result<Vec<CubePose>> {
    let mut cubes = Vec::new();
    for (k, item) in text.split(';').map(str::trim).enumerate() {
        if item.is_empty() {
            continue;
        }
        let what = || format!("--cubes item {} `{item}`", k + 1);
        let Some((color, nums)) = item.split_once(':') else {
            bail!("{}: expected `color:x,y,yaw_deg`", what());
        };
        let Some(color) = PartColor::from_name(color.trim()) else {
            bail!(
                "{}: unknown colour `{}` (allowed: red, green, blue)",
                what(),
                color.trim()
            );
        };
        let values: Vec<f64> = nums
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("{}: x, y and yaw_deg must be numbers", what()))?;
        let [x_m, y_m, yaw_deg] = values[..] else {
            bail!(
                "{}: expected three numbers x,y,yaw_deg, got {}",
                what(),
                values.len()
            );
        };
        if !(x_m.is_finite() && y_m.is_finite() && yaw_deg.is_finite()) {
            bail!("{}: values must be finite", what());
        }
        if x_m.abs() > 100.0 || y_m.abs() > 100.0 || yaw_deg.abs() > 720.0 {
            bail!(
                "{}: out of range (allowed: x, y within ±100 m, yaw_deg within ±720)",
                what()
            );
        }
        cubes.push(CubePose {
            color,
            center_world: resting_center(cell, x_m, y_m),
            yaw_rad: yaw_deg.to_radians(),
        });
    }
    Ok(cubes)
}

/// Runs `camera`.
pub fn run(args: &CameraArgs) -> anyhow::Result<Status> {
    let cell = load_cell(args.cell.as_deref())?;
    check_outputs(&[("--out", &args.out)])?;
    let cubes = match &args.cubes {
        Some(text) => parse_cubes(&cell, text)?,
        None => default_cubes(&cell),
    };
    let camera = PinholeCamera::from_camera(&cell.camera).context("the cell's camera")?;
    let options = RenderOptions {
        supersample: args.supersample,
        brightness: args.brightness,
        noise_sigma: args.noise,
        seed: args.seed,
        ..RenderOptions::default()
    };
    let image = render(&Scene::from_cell(&cell, &cubes), &camera, &options)?;
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .context("cannot encode the PNG")?;
    write_atomic(&args.out, &png)?;
    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "wrote {} ({}×{} px, {} cube{})",
        args.out.display(),
        camera.width_px,
        camera.height_px,
        cubes.len(),
        if cubes.len() == 1 { "" } else { "s" }
    )?;
    Ok(Status::Ok)
}
