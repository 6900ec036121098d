//! `celldesign vision`: detect coloured cubes in images; with a cell, place them on the
//! belt and mark the one to pick.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;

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

/// Runs `vision`. Exit status: problems when some image has no cube.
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
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.format == Format::Csv {
        let extra = if world {
            ",x_m,y_m,z_m,yaw_world_deg,pick"
        } else {
            ""
        };
        writeln!(out, "image,color,u_px,v_px,yaw_deg,area_px{extra}")?;
    }
    let mut status = Status::Ok;
    for path in &args.images {
        let name = path.display().to_string();
        let image = image::ImageReader::open(path)
            .with_context(|| format!("cannot read image `{name}`"))?
            .with_guessed_format()
            .with_context(|| format!("cannot read image `{name}`"))?
            .decode()
            .with_context(|| format!("`{name}` is not a readable PNG image"))?
            .to_rgb8();
        let detections = detector
            .detect(&image, &colors)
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
        let found: Vec<(LocatedCube, bool)> = located
            .into_iter()
            .map(|c| (c, Some(c.detection.centroid_px) == chosen))
            .collect();
        if found.is_empty() {
            status = Status::Problems;
        }
        match args.format {
            Format::Json => writeln!(out, "{}", json_of(&name, &found, world))?,
            Format::Csv => {
                for (c, pick) in &found {
                    let d = &c.detection;
                    write!(
                        out,
                        "{name},{},{:.3},{:.3},{:.2},{:.0}",
                        d.color.name(),
                        d.centroid_px[0],
                        d.centroid_px[1],
                        d.yaw_rad.to_degrees(),
                        d.area_px
                    )?;
                    if world {
                        write!(
                            out,
                            ",{:.5},{:.5},{:.5},{:.2},{pick}",
                            c.center_world.x,
                            c.center_world.y,
                            c.center_world.z,
                            c.yaw_world_rad.to_degrees()
                        )?;
                    }
                    writeln!(out)?;
                }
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
    }
    Ok(status)
}
