//! `celldesign vision`: detect coloured cubes in images; with a cell, place them on the
//! belt and mark the one to pick.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, bail};

use super::Status;
use super::common::{Format, fmt_f, load_cell};
use crate::model::PartColor;
use crate::vision::{CubeLocator, Detector, DetectorConfig, LocatedCube};

/// Which colours to look for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorArg {
    /// Red.
    #[value(alias = "r")]
    Red,
    /// Green.
    #[value(alias = "g")]
    Green,
    /// Blue.
    #[value(alias = "b")]
    Blue,
    /// Every colour of the cell's vision parameters.
    All,
}

/// Arguments of `vision`.
#[derive(Debug, clap::Args)]
pub struct VisionArgs {
    /// PNG images to analyse.
    #[arg(required = true)]
    pub images: Vec<PathBuf>,
    /// Cell file: its vision parameters and camera are used, and world positions are
    /// reported. Without it the built-in cell's parameters are used and only image
    /// measurements are printed.
    #[arg(long)]
    pub cell: Option<PathBuf>,
    /// Colour to detect (`r`, `g`, `b` or `all`).
    #[arg(long, value_enum, default_value_t = ColorArg::All)]
    pub color: ColorArg,
    /// Output format: text, JSON lines (one object per image) or CSV.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

fn json_of(path: &str, found: &[(LocatedCube, bool)], world: bool) -> serde_json::Value {
    let detections: Vec<serde_json::Value> = found
        .iter()
        .map(|(c, pick)| {
            let d = &c.detection;
            let mut v = serde_json::json!({
                "color": d.color.name(),
                "u_px": d.centroid_px[0],
                "v_px": d.centroid_px[1],
                "yaw_deg": d.yaw_rad.to_degrees(),
                "area_px": d.area_px,
            });
            if world {
                v["x_m"] = c.center_world.x.into();
                v["y_m"] = c.center_world.y.into();
                v["z_m"] = c.center_world.z.into();
                v["yaw_world_deg"] = c.yaw_world_rad.to_degrees().into();
                v["pick"] = (*pick).into();
            }
            v
        })
        .collect();
    serde_json::json!({ "image": path, "detections": detections })
}

/// One CSV row (the `csv` crate quotes paths with commas or quotes in them).
#[derive(serde::Serialize)]
struct CsvRow<'a> {
    image: &'a str,
    color: &'a str,
    u_px: String,
    v_px: String,
    yaw_deg: String,
    area_px: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    x_m: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    y_m: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    z_m: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    yaw_world_deg: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pick: Option<bool>,
}

/// Fixed decimals; empty (CSV for "no value") when the value could not be computed.
fn fixed(x: f64, decimals: usize) -> String {
    if x.is_finite() {
        format!("{x:.decimals$}")
    } else {
        String::new()
    }
}

/// Reads one image and finds its cubes; with a cell, the image must have the camera's
/// size (the world positions come from the camera's intrinsics).
fn analyse(
    path: &std::path::Path,
    detector: &mut Detector,
    locator: &CubeLocator,
    colors: &[PartColor],
    expect_px: Option<(u32, u32)>,
) -> anyhow::Result<Vec<(LocatedCube, bool)>> {
    let name = path.display().to_string();
    let image = image::ImageReader::open(path)
        .with_context(|| format!("cannot read image `{name}`"))?
        .with_guessed_format()
        .with_context(|| format!("cannot read image `{name}`"))?
        .decode()
        .with_context(|| format!("`{name}` is not a readable PNG image"))?
        .to_rgb8();
    if let Some((w, h)) = expect_px
        && (image.width(), image.height()) != (w, h)
    {
        bail!(
            "`{name}` is {}×{} px but the cell's camera is {w}×{h} px: world positions would be wrong (allowed: images of the camera's size, see `camera.width`/`camera.height`)",
            image.width(),
            image.height()
        );
    }
    let detections = detector
        .detect(&image, colors)
        .with_context(|| format!("cannot analyse `{name}`"))?;
    let located: Vec<LocatedCube> = detections
        .iter()
        .map(|d| {
            locator.locate(d).unwrap_or(LocatedCube {
                detection: *d,
                center_world: crate::math::Point3::new(f64::NAN, f64::NAN, f64::NAN),
                yaw_world_rad: f64::NAN,
            })
        })
        .collect();
    let chosen = locator.select(&located).map(|c| c.detection.centroid_px);
    Ok(located
        .into_iter()
        .map(|c| (c, Some(c.detection.centroid_px) == chosen))
        .collect())
}

/// Runs `vision`. Every image is processed; exit status: problems when some image has
/// no cube, an error (exit 2) after all images when some could not be analysed.
pub fn run(args: &VisionArgs) -> anyhow::Result<Status> {
    let world = args.cell.is_some();
    let cell = load_cell(args.cell.as_deref())?;
    let locator = CubeLocator::from_cell(&cell).context("the cell's camera and belt")?;
    let config = DetectorConfig::from_params(&cell.vision, locator.expected_top_area_px());
    let mut detector = Detector::new(config).context("the cell's vision parameters")?;
    let colors: Vec<PartColor> = match args.color {
        ColorArg::Red => vec![PartColor::Red],
        ColorArg::Green => vec![PartColor::Green],
        ColorArg::Blue => vec![PartColor::Blue],
        ColorArg::All => Vec::new(),
    };
    let expect_px = world.then_some((cell.camera.width_px, cell.camera.height_px));
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut csv = (args.format == Format::Csv).then(|| {
        csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(std::io::stdout())
    });
    if let Some(w) = csv.as_mut() {
        let mut header = vec!["image", "color", "u_px", "v_px", "yaw_deg", "area_px"];
        if world {
            header.extend(["x_m", "y_m", "z_m", "yaw_world_deg", "pick"]);
        }
        w.write_record(&header)?;
        w.flush()?;
    }
    let mut status = Status::Ok;
    let mut failed = 0usize;
    for path in &args.images {
        let name = path.display().to_string();
        let found = match analyse(path, &mut detector, &locator, &colors, expect_px) {
            Ok(f) => f,
            Err(e) => {
                // Report it and go on with the next image; the exit code says it.
                eprintln!("error: {e}");
                for cause in e.chain().skip(1) {
                    eprintln!("  caused by: {cause}");
                }
                failed += 1;
                continue;
            }
        };
        if found.is_empty() {
            status = Status::Problems;
        }
        match args.format {
            Format::Json => writeln!(out, "{}", json_of(&name, &found, world))?,
            Format::Csv => {
                let w = csv.as_mut().context("the CSV writer")?;
                for (c, pick) in &found {
                    let d = &c.detection;
                    w.serialize(CsvRow {
                        image: &name,
                        color: d.color.name(),
                        u_px: format!("{:.3}", d.centroid_px[0]),
                        v_px: format!("{:.3}", d.centroid_px[1]),
                        yaw_deg: format!("{:.2}", d.yaw_rad.to_degrees()),
                        area_px: format!("{:.0}", d.area_px),
                        x_m: world.then(|| fixed(c.center_world.x, 5)),
                        y_m: world.then(|| fixed(c.center_world.y, 5)),
                        z_m: world.then(|| fixed(c.center_world.z, 5)),
                        yaw_world_deg: world.then(|| fixed(c.yaw_world_rad.to_degrees(), 2)),
                        pick: world.then_some(*pick),
                    })?;
                }
                w.flush()?;
            }
            Format::Text => {
                if found.is_empty() {
                    writeln!(out, "{name}: no cubes found")?;
                }
                for (c, pick) in &found {
                    let d = &c.detection;
                    write!(
                        out,
                        "{name}: {:<5} centre ({}, {}) px  yaw {}°  area {} px",
                        d.color.name(),
                        fmt_f(d.centroid_px[0], 2),
                        fmt_f(d.centroid_px[1], 2),
                        fmt_f(d.yaw_rad.to_degrees(), 1),
                        fmt_f(d.area_px, 0)
                    )?;
                    if world {
                        write!(
                            out,
                            "  world ({}, {}, {}) m  yaw {}°{}",
                            fmt_f(c.center_world.x, 4),
                            fmt_f(c.center_world.y, 4),
                            fmt_f(c.center_world.z, 4),
                            fmt_f(c.yaw_world_rad.to_degrees(), 1),
                            if *pick { "  ← pick" } else { "" }
                        )?;
                    }
                    writeln!(out)?;
                }
            }
        }
        out.flush()?;
    }
    if let Some(w) = csv.as_mut() {
        w.flush()?;
    }
    if failed > 0 {
        bail!(
            "{failed} of {} image(s) could not be analysed",
            args.images.len()
        );
    }
    Ok(status)
}
