//! Plots of the workspace (plotters): top and side views of the reachable region with
//! the cell outlined and the targets marked, and reachability-index heat maps on
//! horizontal slices. Every plot is rendered to memory as PNG and SVG; callers write
//! the bytes atomically. Text uses the bundled DejaVu Sans (no system font lookup).

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::math::Point3;
use crate::workspace::{ReachMap, VoxelGrid};

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bundled font is a valid TrueType file (checked by the tests); if it
        // were not, text would be missing but the plots still drawn.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// What to draw besides the data: fixture outlines (world AABBs) and target points.
#[derive(Clone, Debug, Default)]
pub struct PlotScene {
    /// `(label, min corner, max corner)` in the world (m).
    pub outlines: Vec<(String, Point3<f64>, Point3<f64>)>,
    /// `(label, point)` in the world (m).
    pub targets: Vec<(String, Point3<f64>)>,
}

/// One rendered plot.
#[derive(Clone, Debug)]
pub struct Plot {
    /// File stem, e.g. `top`.
    pub name: String,
    /// PNG bytes.
    pub png: Vec<u8>,
    /// SVG text.
    pub svg: String,
}

/// A plotting failure (a plotters or PNG-encoder error), with what was being drawn.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw the {plot} plot: {message}")]
pub struct PlotError {
    /// Which plot.
    pub plot: String,
    /// The backend's message.
    pub message: String,
}

const W: u32 = 900;
const H: u32 = 760;

type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// A view: which world axes go right and up, and their names.
#[derive(Clone, Copy)]
struct View {
    name: &'static str,
    title: &'static str,
    h: usize,
    v: usize,
    depth: usize,
}

const VIEWS: [View; 3] = [
    View {
        name: "top",
        title: "Top view (x–y): reachable without collision",
        h: 0,
        v: 1,
        depth: 2,
    },
    View {
        name: "side_xz",
        title: "Side view (x–z): reachable without collision",
        h: 0,
        v: 2,
        depth: 1,
    },
    View {
        name: "side_yz",
        title: "Side view (y–z): reachable without collision",
        h: 1,
        v: 2,
        depth: 0,
    },
];

const AXIS: [&str; 3] = ["x (m)", "y (m)", "z (m)"];

fn render(
    name: &str,
    draw: impl Fn(DrawingArea<BitMapBackend<'_>, Shift>) -> DrawResult + Copy,
    draw_svg: impl Fn(DrawingArea<SVGBackend<'_>, Shift>) -> DrawResult,
) -> Result<Plot, PlotError> {
    register_font();
    let err = |e: Box<dyn std::error::Error>| PlotError {
        plot: name.to_string(),
        message: e.to_string(),
    };
    let mut rgb = vec![0u8; (W * H * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (W, H)).into_drawing_area();
        draw(root).map_err(err)?;
    }
    let img = image::RgbImage::from_raw(W, H, rgb).ok_or_else(|| PlotError {
        plot: name.into(),
        message: "bad buffer size".into(),
    })?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| PlotError {
            plot: name.into(),
            message: e.to_string(),
        })?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (W, H)).into_drawing_area();
        draw_svg(root).map_err(err)?;
    }
    Ok(Plot {
        name: name.to_string(),
        png,
        svg,
    })
}

/// Range of the grid along axis `a` (m).
fn axis_range(grid: &VoxelGrid, a: usize) -> std::ops::Range<f64> {
    grid.origin_m[a]..grid.origin_m[a] + grid.dims[a] as f64 * grid.voxel_m
}

fn draw_view<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    grid: &VoxelGrid,
    occ: &[bool],
    scene: &PlotScene,
    view: View,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (xr, yr) = (axis_range(grid, view.h), axis_range(grid, view.v));
    let mut chart = ChartBuilder::on(&root)
        .caption(view.title, (FAMILY, 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc(AXIS[view.h])
        .y_desc(AXIS[view.v])
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    // Project: a cell of the view is reachable when any voxel along the depth axis is.
    let (nh, nv, nd) = (grid.dims[view.h], grid.dims[view.v], grid.dims[view.depth]);
    let mut proj = vec![false; nh * nv];
    for d in 0..nd {
        for b in 0..nv {
            for a in 0..nh {
                let mut ijk = [0; 3];
                ijk[view.h] = a;
                ijk[view.v] = b;
                ijk[view.depth] = d;
                if occ[grid.index(ijk[0], ijk[1], ijk[2])] {
                    proj[b * nh + a] = true;
                }
            }
        }
    }
    let s = grid.voxel_m;
    let (oh, ov) = (grid.origin_m[view.h], grid.origin_m[view.v]);
    chart
        .draw_series(proj.iter().enumerate().filter(|(_, r)| **r).map(|(n, _)| {
            let (a, b) = ((n % nh) as f64, (n / nh) as f64);
            Rectangle::new(
                [
                    (oh + a * s, ov + b * s),
                    (oh + (a + 1.0) * s, ov + (b + 1.0) * s),
                ],
                RGBColor(110, 170, 230).filled(),
            )
        }))?
        .label("reachable")
        .legend(|(x, y)| {
            Rectangle::new(
                [(x, y - 5), (x + 12, y + 5)],
                RGBColor(110, 170, 230).filled(),
            )
        });
    draw_scene(&mut chart, scene, view.h, view.v)?;
    chart
        .configure_series_labels()
        .label_font((FAMILY, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn draw_scene<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    scene: &PlotScene,
    h: usize,
    v: usize,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    for (label, lo, hi) in &scene.outlines {
        chart.draw_series(std::iter::once(Rectangle::new(
            [(lo[h], lo[v]), (hi[h], hi[v])],
            BLACK.stroke_width(2),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            label.clone(),
            (lo[h], hi[v]),
            (FAMILY, 12).into_font().color(&BLACK),
        )))?;
    }
    for (label, p) in &scene.targets {
        chart.draw_series(std::iter::once(Cross::new(
            (p[h], p[v]),
            7,
            RGBColor(210, 30, 30).stroke_width(3),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            label.clone(),
            (p[h], p[v]),
            (FAMILY, 13).into_font().color(&RGBColor(160, 0, 0)),
        )))?;
    }
    Ok(())
}

/// Top view and the two side views of an occupancy grid.
pub fn workspace_views(
    grid: &VoxelGrid,
    occupied: &[bool],
    scene: &PlotScene,
) -> Result<Vec<Plot>, PlotError> {
    VIEWS
        .iter()
        .map(|&view| {
            render(
                view.name,
                |root| draw_view(root, grid, occupied, scene, view),
                |root| draw_view(root, grid, occupied, scene, view),
            )
        })
        .collect()
}

fn draw_slice<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    map: &ReachMap,
    k: usize,
    title: &str,
    scene: &PlotScene,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (main, bar) = root.split_horizontally(W - 110);
    let grid = &map.grid;
    let mut chart = ChartBuilder::on(&main)
        .caption(title, (FAMILY, 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(axis_range(grid, 0), axis_range(grid, 1))?;
    chart
        .configure_mesh()
        .x_desc(AXIS[0])
        .y_desc(AXIS[1])
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let s = grid.voxel_m;
    let (ox, oy) = (grid.origin_m.x, grid.origin_m.y);
    let cells = (0..grid.dims[1]).flat_map(|j| (0..grid.dims[0]).map(move |i| (i, j)));
    chart.draw_series(cells.filter_map(|(i, j)| {
        let v = map.voxels[grid.index(i, j, k)];
        (v.reach_index > 0.0).then(|| {
            let c = ViridisRGB::get_color(f64::from(v.reach_index));
            let (x, y) = (ox + i as f64 * s, oy + j as f64 * s);
            Rectangle::new([(x, y), (x + s, y + s)], c.filled())
        })
    }))?;
    draw_scene(&mut chart, scene, 0, 1)?;
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(60)
        .margin_right(10)
        .y_label_area_size(45)
        .caption("index", (FAMILY, 14))
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
    cb.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_labels(6)
        .label_style((FAMILY, 13))
        .draw()?;
    cb.draw_series((0..100).map(|n| {
        let (a, b) = (n as f64 / 100.0, (n + 1) as f64 / 100.0);
        Rectangle::new([(0.0, a), (1.0, b)], ViridisRGB::get_color(a).filled())
    }))?;
    root.present()?;
    Ok(())
}

/// Heat map of the reachability index on the horizontal voxel layer containing `z_m`.
/// `None` when `z_m` is outside the map.
pub fn reach_slice(
    map: &ReachMap,
    name: &str,
    z_m: f64,
    scene: &PlotScene,
) -> Result<Option<Plot>, PlotError> {
    let grid = &map.grid;
    let k = ((z_m - grid.origin_m.z) / grid.voxel_m).floor();
    if !(k >= 0.0 && (k as usize) < grid.dims[2]) {
        return Ok(None);
    }
    let k = k as usize;
    let zc = grid.origin_m.z + (k as f64 + 0.5) * grid.voxel_m;
    let title = format!("Reachability index at z = {zc:.3} m ({name})");
    render(
        name,
        |root| draw_slice(root, map, k, &title, scene),
        |root| draw_slice(root, map, k, &title, scene),
    )
    .map(Some)
}

/// Histogram of cycle times (s): `counts[k]` cycles in `[start_s + k·width_s,
/// start_s + (k+1)·width_s)`, with the mean marked. The plot is named `name`.
pub fn cycle_time_histogram(
    name: &str,
    title: &str,
    start_s: f64,
    width_s: f64,
    counts: &[usize],
    mean_s: f64,
) -> Result<Plot, PlotError> {
    fn draw<DB: DrawingBackend>(
        root: DrawingArea<DB, Shift>,
        title: &str,
        start_s: f64,
        width_s: f64,
        counts: &[usize],
        mean_s: f64,
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let n = counts.len().max(1);
        let x_hi = start_s + n as f64 * width_s;
        let y_hi = counts.iter().copied().max().unwrap_or(0).max(1) as f64 * 1.15;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FAMILY, 22))
            .margin(20)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(start_s..x_hi, 0.0..y_hi)?;
        chart
            .configure_mesh()
            .x_desc("cycle time (s): cube ready at the stop sensor → released over its bin")
            .y_desc("cycles")
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        chart.draw_series(counts.iter().enumerate().map(|(k, c)| {
            let x0 = start_s + k as f64 * width_s;
            Rectangle::new(
                [(x0, 0.0), (x0 + width_s, *c as f64)],
                RGBColor(70, 110, 180).filled(),
            )
        }))?;
        if mean_s > 0.0 {
            chart
                .draw_series(LineSeries::new(
                    [(mean_s, 0.0), (mean_s, y_hi)],
                    RGBColor(200, 40, 40).stroke_width(2),
                ))?
                .label(format!("mean {mean_s:.2} s"))
                .legend(|(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], RGBColor(200, 40, 40).stroke_width(2))
                });
            chart
                .configure_series_labels()
                .label_font((FAMILY, 14))
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()?;
        }
        root.present()?;
        Ok(())
    }
    render(
        name,
        |root| draw(root, title, start_s, width_s, counts, mean_s),
        |root| draw(root, title, start_s, width_s, counts, mean_s),
    )
}
