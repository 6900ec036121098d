//! Plots of the workspace (plotters): top and side views of the reachable region with
//! the cell outlined and the targets marked, and sections (vertical through the robot
//! base, horizontal at the pick and drop heights) coloured by reachability index,
//! occupancy or compare class. Every plot is rendered to memory as PNG and SVG; callers write
//! the bytes atomically. Text uses the bundled DejaVu Sans (no system font lookup).

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::collision::{BodyKind, BodyPart, CollisionModel};
use crate::math::Point3;
use crate::model::Cell;
use crate::workspace::{ReachClass, ReachMap, VoxelGrid};

pub(crate) use super::labels::FAMILY;
use super::labels::{LabelBox, Pending, PxRect};

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the bundled DejaVu Sans as the plots' font (once).
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bundled font is a valid TrueType file (checked by the tests); if it
        // were not, text would be missing but the plots still drawn.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// The colour of a reachability index (0 … 1) in every plot and export: viridis
/// (matplotlib's default map; 0 → (68, 1, 84), 1 → (254, 232, 37)).
pub fn reach_colour(index: f32) -> [u8; 3] {
    let c = ViridisRGB::get_color(f64::from(index.clamp(0.0, 1.0)));
    [c.0, c.1, c.2]
}

/// Colours of the compare classes: lost (red), kept (grey), gained (green).
pub const CLASS_COLOURS: [[u8; 3]; 3] = [[214, 39, 40], [170, 170, 170], [44, 160, 44]];

/// What to draw besides the data: fixture outlines (world AABBs) and target points.
#[derive(Clone, Debug, Default)]
pub struct PlotScene {
    /// `(label, min corner, max corner)` in the world (m).
    pub outlines: Vec<(String, Point3<f64>, Point3<f64>)>,
    /// `(label, point)` in the world (m).
    pub targets: Vec<(String, Point3<f64>)>,
    /// The robot base origin (m, world): sections through it draw the base axis.
    pub base_world: Option<Point3<f64>>,
}

impl PlotScene {
    /// What the plots of `cell` draw: the outlines of the fixtures in `collision` (its
    /// bodies' world AABBs, the floor left out, so none for
    /// [`CollisionModel::robot_only`]; each bin labelled once, on its floor), the robot
    /// base, and the targets ([`PlotScene::cell_targets`]).
    pub fn from_cell(cell: &Cell, collision: &CollisionModel) -> Self {
        let mut outlines = Vec::new();
        for b in collision.bodies() {
            if b.kind == BodyKind::Floor {
                continue;
            }
            let (lo, hi) = b.aabb_world();
            let label = match &b.kind {
                BodyKind::Bin(id) if b.part == BodyPart::BinFloor => format!("bin {id}"),
                BodyKind::Obstacle(id) => id.clone(),
                _ => String::new(),
            };
            outlines.push((label, lo, hi));
        }
        Self {
            outlines,
            targets: Self::cell_targets(cell),
            base_world: Some(Point3::from(cell.robot.world_from_base.translation.vector)),
        }
    }

    /// The targets of a cell by name, world frame: `pick` (the TCP at the pick pose),
    /// then `drop <bin id>` for each bin.
    pub fn cell_targets(cell: &Cell) -> Vec<(String, Point3<f64>)> {
        let mut out = vec![(
            "pick".to_string(),
            Point3::from(cell.pick_pose_world().translation.vector),
        )];
        out.extend(
            cell.bins
                .iter()
                .map(|b| (format!("drop {}", b.id), b.drop_point_world())),
        );
        out
    }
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
    /// Every label as placed (the same in the PNG and the SVG).
    pub labels: Vec<LabelBox>,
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

/// What a plot's first pass leaves for the second: the labels and the pixel area they
/// must stay in.
pub(crate) struct PlotLabels {
    pub pending: Vec<Pending>,
    pub area: PxRect,
}

/// A text's size (px) at `size` px in the bundled font (call after [`register_font`]).
pub fn text_size(text: &str, size: u32) -> (i32, i32) {
    (FAMILY, size)
        .into_font()
        .box_size(text)
        .map(|(w, h)| (w as i32, h as i32))
        .unwrap_or((
            text.chars().count() as i32 * size as i32 * 6 / 10,
            size as i32,
        ))
}

/// Renders a plot in two passes ([`super::labels`]): `draw` draws everything but the
/// labels and returns them; they are placed on the bitmap's free pixels and drawn at
/// the same positions on the PNG and the SVG.
pub(crate) fn render_sized(
    name: &str,
    (w, h): (u32, u32),
    draw: impl Fn(
        DrawingArea<BitMapBackend<'_>, Shift>,
    ) -> Result<PlotLabels, Box<dyn std::error::Error>>,
    draw_svg: impl Fn(
        DrawingArea<SVGBackend<'_>, Shift>,
    ) -> Result<PlotLabels, Box<dyn std::error::Error>>,
) -> Result<Plot, PlotError> {
    register_font();
    let err = |e: Box<dyn std::error::Error>| PlotError {
        plot: name.to_string(),
        message: e.to_string(),
    };
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    let labels = {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        draw(root).map_err(err)?
    };
    let spots = super::labels::place(&rgb, w, h, labels.area, &labels.pending, &text_size);
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        super::labels::draw(&root, &labels.pending, &spots).map_err(|e| err(e.into()))?;
        root.present().map_err(|e| err(e.into()))?;
    }
    let img = image::RgbImage::from_raw(w, h, rgb).ok_or_else(|| PlotError {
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
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        draw_svg(root.clone()).map_err(err)?;
        super::labels::draw(&root, &labels.pending, &spots).map_err(|e| err(e.into()))?;
        root.present().map_err(|e| err(e.into()))?;
    }
    Ok(Plot {
        name: name.to_string(),
        png,
        svg,
        labels: super::labels::boxes(&labels.pending, &spots),
    })
}

fn render(
    name: &str,
    draw: impl Fn(
        DrawingArea<BitMapBackend<'_>, Shift>,
    ) -> Result<PlotLabels, Box<dyn std::error::Error>>,
    draw_svg: impl Fn(
        DrawingArea<SVGBackend<'_>, Shift>,
    ) -> Result<PlotLabels, Box<dyn std::error::Error>>,
) -> Result<Plot, PlotError> {
    render_sized(name, (W, H), draw, draw_svg)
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
) -> Result<PlotLabels, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (main, side) = root.split_horizontally(W - SIDE_W);
    let (xr, yr) = (axis_range(grid, view.h), axis_range(grid, view.v));
    let mut chart = ChartBuilder::on(&main)
        .caption(view.title, (FAMILY, 20))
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
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(230, 230, 230))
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
    chart.draw_series(proj.iter().enumerate().filter(|(_, r)| **r).map(|(n, _)| {
        let (a, b) = ((n % nh) as f64, (n / nh) as f64);
        Rectangle::new(
            [
                (oh + a * s, ov + b * s),
                (oh + (a + 1.0) * s, ov + (b + 1.0) * s),
            ],
            rgb(REACHABLE_RGB).filled(),
        )
    }))?;
    let pending = draw_scene(&mut chart, scene, view.h, view.v)?;
    draw_legend(
        &side,
        SectionData::Occupancy(occ),
        false,
        SectionPlane::Z(0.0),
        false,
    )?;
    let (px_x, px_y) = chart.plotting_area().get_pixel_range();
    Ok(PlotLabels {
        pending,
        area: [px_x.start, px_y.start, px_x.end, px_y.end],
    })
}

/// Outlines and targets of a view, drawn; their labels returned for placement.
fn draw_scene<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    scene: &PlotScene,
    h: usize,
    v: usize,
) -> Result<Vec<Pending>, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let coord = chart.as_coord_spec().clone();
    let to_px = |x: f64, y: f64| coord.translate(&(x, y));
    let mut pending = Vec::new();
    for (label, lo, hi) in &scene.outlines {
        chart.draw_series(std::iter::once(Rectangle::new(
            [(lo[h], lo[v]), (hi[h], hi[v])],
            BLACK.stroke_width(2),
        )))?;
        if !label.is_empty() {
            let (a, b) = (to_px(lo[h], hi[v]), to_px(hi[h], lo[v]));
            pending.push(Pending {
                text: label.clone(),
                own: [
                    a.0.min(b.0),
                    a.1.min(b.1),
                    a.0.max(b.0) + 1,
                    a.1.max(b.1) + 1,
                ],
                colour: BLACK,
                size: 14,
            });
        }
    }
    for (label, p) in &scene.targets {
        chart.draw_series(std::iter::once(Cross::new(
            (p[h], p[v]),
            7,
            RGBColor(210, 30, 30).stroke_width(3),
        )))?;
        let c = to_px(p[h], p[v]);
        pending.push(Pending {
            text: label.clone(),
            own: [c.0 - 9, c.1 - 9, c.0 + 10, c.1 + 10],
            colour: RGBColor(160, 0, 0),
            size: 14,
        });
    }
    Ok(pending)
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

/// A section plane: which world axis it is normal to and where it cuts (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SectionPlane {
    /// Horizontal, at height z (an x–y section).
    Z(f64),
    /// Vertical x–z section at this y.
    Y(f64),
    /// Vertical y–z section at this x.
    X(f64),
}

impl SectionPlane {
    /// (horizontal axis, vertical axis, normal axis) of the picture.
    fn axes(self) -> (usize, usize, usize, f64) {
        match self {
            SectionPlane::Z(z) => (0, 1, 2, z),
            SectionPlane::Y(y) => (0, 2, 1, y),
            SectionPlane::X(x) => (1, 2, 0, x),
        }
    }
}

/// What a section shows per voxel.
#[derive(Clone, Copy, Debug)]
pub enum SectionData<'a> {
    /// The reachability index (viridis, [`reach_colour`]).
    Index(&'a ReachMap),
    /// Reachable or not (one colour).
    Occupancy(&'a [bool]),
    /// Lost / kept / gained ([`CLASS_COLOURS`]).
    Classes(&'a [Option<ReachClass>]),
}

const REACHABLE_RGB: [u8; 3] = [110, 170, 230];
const SIDE_W: u32 = 190;

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

fn draw_section<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    grid: &VoxelGrid,
    data: SectionData<'_>,
    plane: SectionPlane,
    layer: usize,
    title: &str,
    scene: &PlotScene,
) -> Result<PlotLabels, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (main, side) = root.split_horizontally(W - SIDE_W);
    let (h, v, n, _) = plane.axes();
    let mut chart = ChartBuilder::on(&main)
        .caption(title, (FAMILY, 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(axis_range(grid, h), axis_range(grid, v))?;
    chart
        .configure_mesh()
        .x_desc(AXIS[h])
        .y_desc(AXIS[v])
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(230, 230, 230))
        .draw()?;
    let s = grid.voxel_m;
    let (oh, ov) = (grid.origin_m[h], grid.origin_m[v]);
    let (nh, nv) = (grid.dims[h], grid.dims[v]);
    let cells = (0..nv).flat_map(|b| (0..nh).map(move |a| (a, b)));
    chart.draw_series(cells.filter_map(|(a, b)| {
        let mut ijk = [0; 3];
        ijk[h] = a;
        ijk[v] = b;
        ijk[n] = layer;
        let colour = voxel_colour(data, grid.index(ijk[0], ijk[1], ijk[2]))?;
        let (x, y) = (oh + a as f64 * s, ov + b as f64 * s);
        Some(Rectangle::new(
            [(x, y), (x + s, y + s)],
            rgb(colour).filled(),
        ))
    }))?;
    let layer_c = grid.origin_m[n] + (layer as f64 + 0.5) * s;
    let coord = chart.as_coord_spec().clone();
    let to_px = |x: f64, y: f64| coord.translate(&(x, y));
    let (px_x, px_y) = chart.plotting_area().get_pixel_range();
    let area = [px_x.start, px_y.start, px_x.end, px_y.end];
    let mut labels = Vec::new();
    // Fixtures the plane cuts, outlined with their cut extents.
    for (label, lo, hi) in &scene.outlines {
        if !(lo[n] <= layer_c + 0.5 * s && hi[n] >= layer_c - 0.5 * s) {
            continue;
        }
        chart.draw_series(std::iter::once(Rectangle::new(
            [(lo[h], lo[v]), (hi[h], hi[v])],
            BLACK.stroke_width(2),
        )))?;
        let (a, b) = (to_px(lo[h], hi[v]), to_px(hi[h], lo[v]));
        if !label.is_empty() {
            labels.push(Pending {
                text: label.clone(),
                own: [
                    a.0.min(b.0),
                    a.1.min(b.1),
                    a.0.max(b.0) + 1,
                    a.1.max(b.1) + 1,
                ],
                colour: BLACK,
                size: 14,
            });
        }
    }
    // The base axis: a dashed line in vertical sections, a ring in horizontal ones.
    let base_legend = draw_base_axis(
        &mut chart,
        scene,
        plane,
        layer_c,
        s,
        (ov, ov + nv as f64 * s),
    )?;
    // Targets within the section's layer.
    for (label, p) in &scene.targets {
        if (p[n] - layer_c).abs() > 0.5 * s + 1e-9 {
            continue;
        }
        chart.draw_series(std::iter::once(Cross::new(
            (p[h], p[v]),
            7,
            RGBColor(210, 30, 30).stroke_width(3),
        )))?;
        let c = to_px(p[h], p[v]);
        labels.push(Pending {
            text: label.clone(),
            own: [c.0 - 9, c.1 - 9, c.0 + 10, c.1 + 10],
            colour: RGBColor(160, 0, 0),
            size: 14,
        });
    }
    draw_legend(&side, data, base_legend, plane, true)?;
    Ok(PlotLabels {
        pending: labels,
        area,
    })
}

/// The base axis: a ring in horizontal sections, a dashed line (over `v_range`, m) in
/// vertical ones whose voxel layer (centred at `layer_c`, `voxel_m` thick) holds it;
/// `true` when drawn.
fn draw_base_axis<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    scene: &PlotScene,
    plane: SectionPlane,
    layer_c: f64,
    voxel_m: f64,
    v_range: (f64, f64),
) -> Result<bool, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let (h, v, n, _) = plane.axes();
    let mut base_legend = false;
    if let Some(base) = scene.base_world {
        if matches!(plane, SectionPlane::Z(_)) {
            chart.draw_series(std::iter::once(Circle::new(
                (base[h], base[v]),
                6,
                BLACK.stroke_width(2),
            )))?;
            base_legend = true;
        } else if (base[n] - layer_c).abs() <= 0.5 * voxel_m + 1e-9 {
            let (y0, y1) = v_range;
            chart.draw_series(DashedLineSeries::new(
                [(base[h], y0), (base[h], y1)],
                8,
                5,
                BLACK.stroke_width(2),
            ))?;
            base_legend = true;
        }
    }
    Ok(base_legend)
}

/// The colour of voxel `idx` in `data`; `None` where nothing is drawn.
fn voxel_colour(data: SectionData<'_>, idx: usize) -> Option<[u8; 3]> {
    match data {
        SectionData::Index(map) => {
            let r = map.voxels[idx].reach_index;
            (r > 0.0).then(|| reach_colour(r))
        }
        SectionData::Occupancy(occ) => occ[idx].then_some(REACHABLE_RGB),
        SectionData::Classes(c) => c[idx].map(|c| CLASS_COLOURS[c.index()]),
    }
}

/// The reach index colour bar at the top of the legend panel.
fn draw_index_bar<DB: DrawingBackend>(side: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (bar, _) = side.split_vertically(380);
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(50)
        .margin_bottom(20)
        .margin_right(100)
        .margin_left(12)
        .y_label_area_size(0)
        .right_y_label_area_size(45)
        .caption("reach index", (FAMILY, 14))
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
    cb.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .disable_y_mesh()
        .y_labels(6)
        .label_style((FAMILY, 13))
        .draw()?;
    cb.draw_series((0..100).map(|n| {
        let (a, b) = (n as f64 / 100.0, (n + 1) as f64 / 100.0);
        Rectangle::new([(0.0, a), (1.0, b)], rgb(reach_colour(a as f32)).filled())
    }))?;
    Ok(())
}

/// Draws a legend swatch at a pixel position of the legend panel.
type Swatch<'a, DB> = dyn Fn(&DrawingArea<DB, Shift>, i32, i32) -> DrawResult + 'a;

/// The legend, in its own panel right of the data.
fn draw_legend<DB: DrawingBackend>(
    side: &DrawingArea<DB, Shift>,
    data: SectionData<'_>,
    base: bool,
    plane: SectionPlane,
    cut: bool,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let font = (FAMILY, 14).into_font();
    let mut y = 70;
    let x = 12;
    let entry = |side: &DrawingArea<DB, Shift>,
                 y: &mut i32,
                 swatch: &Swatch<'_, DB>,
                 text: &str|
     -> DrawResult {
        swatch(side, x, *y)?;
        side.draw(&Text::new(text.to_string(), (x + 26, *y - 7), font.clone()))?;
        *y += 26;
        Ok(())
    };
    match data {
        SectionData::Index(_) => {
            draw_index_bar(side)?;
            y = 410;
        }
        SectionData::Occupancy(_) => {
            entry(
                side,
                &mut y,
                &|s, x, y| {
                    s.draw(&Rectangle::new(
                        [(x, y - 7), (x + 16, y + 7)],
                        rgb(REACHABLE_RGB).filled(),
                    ))
                    .map_err(Into::into)
                },
                "reachable",
            )?;
        }
        SectionData::Classes(_) => {
            for c in ReachClass::ALL {
                entry(
                    side,
                    &mut y,
                    &|s, x, y| {
                        s.draw(&Rectangle::new(
                            [(x, y - 7), (x + 16, y + 7)],
                            rgb(CLASS_COLOURS[c.index()]).filled(),
                        ))
                        .map_err(Into::into)
                    },
                    c.label(),
                )?;
            }
        }
    }
    entry(
        side,
        &mut y,
        &|s, x, y| {
            s.draw(&Cross::new(
                (x + 8, y),
                6,
                RGBColor(210, 30, 30).stroke_width(3),
            ))
            .map_err(Into::into)
        },
        "target",
    )?;
    entry(
        side,
        &mut y,
        &|s, x, y| {
            s.draw(&Rectangle::new(
                [(x, y - 7), (x + 16, y + 7)],
                BLACK.stroke_width(2),
            ))
            .map_err(Into::into)
        },
        if cut { "fixture (cut)" } else { "fixture" },
    )?;
    if base {
        let horizontal = matches!(plane, SectionPlane::Z(_));
        entry(
            side,
            &mut y,
            &|s, x, y| {
                if horizontal {
                    s.draw(&Circle::new((x + 8, y), 6, BLACK.stroke_width(2)))
                        .map_err(Into::into)
                } else {
                    s.draw(&PathElement::new(
                        vec![(x + 8, y - 9), (x + 8, y + 9)],
                        BLACK.stroke_width(2),
                    ))
                    .map_err(Into::into)
                }
            },
            "base axis",
        )?;
    }
    Ok(())
}

/// A section of the grid: the voxel layer containing the plane, coloured by `data`,
/// with the fixtures the plane cuts outlined, the targets in the layer marked, the
/// robot base axis drawn, labels placed clear of each other and of the outlines, and
/// the legend in a panel outside the data. `None` when the plane misses the grid.
pub fn section(
    grid: &VoxelGrid,
    data: SectionData<'_>,
    plane: SectionPlane,
    name: &str,
    what: &str,
    scene: &PlotScene,
) -> Result<Option<Plot>, PlotError> {
    let (_, _, n, at) = plane.axes();
    let l = ((at - grid.origin_m[n]) / grid.voxel_m).floor();
    if !(l >= 0.0 && (l as usize) < grid.dims[n]) {
        return Ok(None);
    }
    let layer = l as usize;
    let c = grid.origin_m[n] + (layer as f64 + 0.5) * grid.voxel_m;
    let title = format!("{what}, section at {} = {c:.3} m", ["x", "y", "z"][n]);
    render(
        name,
        |root| draw_section(root, grid, data, plane, layer, &title, scene),
        |root| draw_section(root, grid, data, plane, layer, &title, scene),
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
    ) -> Result<PlotLabels, Box<dyn std::error::Error>>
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
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(230, 230, 230))
            .draw()?;
        chart.draw_series(counts.iter().enumerate().map(|(k, c)| {
            let x0 = start_s + k as f64 * width_s;
            Rectangle::new(
                [(x0, 0.0), (x0 + width_s, *c as f64)],
                RGBColor(70, 110, 180).filled(),
            )
        }))?;
        let mut pending = Vec::new();
        if mean_s > 0.0 {
            // The mean line stops short of the top, where its label goes.
            chart.draw_series(LineSeries::new(
                [(mean_s, 0.0), (mean_s, y_hi / 1.15)],
                RGBColor(200, 40, 40).stroke_width(2),
            ))?;
            let top = chart.as_coord_spec().translate(&(mean_s, y_hi / 1.15));
            pending.push(Pending {
                text: format!("mean {mean_s:.2} s"),
                own: [top.0 - 2, top.1 - 2, top.0 + 3, top.1 + 3],
                colour: RGBColor(200, 40, 40),
                size: 14,
            });
        }
        let (px_x, px_y) = chart.plotting_area().get_pixel_range();
        Ok(PlotLabels {
            pending,
            area: [px_x.start, px_y.start, px_x.end, px_y.end],
        })
    }
    render(
        name,
        |root| draw(root, title, start_s, width_s, counts, mean_s),
        |root| draw(root, title, start_s, width_s, counts, mean_s),
    )
}

/// Edge of the voxels of [`pick_height_section`] (m).
pub const SECTION_VOXEL_M: f64 = 0.03;
/// Tool-down yaws tried per voxel by [`pick_height_section`].
pub const SECTION_YAWS: usize = 8;

/// The reachability section at pick height with the targets (`verify --html`): one
/// voxel layer through the pick point, the tool pointing down at [`SECTION_YAWS`] yaws
/// (the pick-and-drop orientation; the colour is the share of them reached without
/// collision), the fixtures the plane cuts outlined. `None` when the plane misses the
/// grid.
pub fn pick_height_section(cell: &Cell) -> Result<Option<Plot>, PlotError> {
    use crate::workspace::{Cone, OrientationSet, compute_reach_map, map_grid};
    let fail = |e: &dyn std::fmt::Display| PlotError {
        plot: "reach_pick_height".into(),
        message: e.to_string(),
    };
    let col = CollisionModel::new(cell).map_err(|e| fail(&e))?;
    let z = cell.pick_pose_world().translation.vector.z;
    let full = map_grid(
        &col,
        &cell.tool.flange_from_tcp,
        cell.floor_z_m,
        SECTION_VOXEL_M,
    );
    let grid = VoxelGrid {
        origin_m: Point3::new(full.origin_m.x, full.origin_m.y, z - 0.5 * SECTION_VOXEL_M),
        voxel_m: SECTION_VOXEL_M,
        dims: [full.dims[0], full.dims[1], 1],
    };
    let orientations = OrientationSet {
        directions: 1,
        rolls: SECTION_YAWS,
        cone: Some(Cone::tool_down(0.0, &cell.targets.world_from_tcp_down)),
    };
    let map = compute_reach_map(
        &col,
        &cell.tool.flange_from_tcp,
        &cell.targets.world_from_tcp_down,
        grid.clone(),
        orientations,
        &|_| {},
    )
    .map_err(|e| fail(&e))?;
    let scene = PlotScene::from_cell(cell, &col);
    section(
        &grid,
        SectionData::Index(&map),
        SectionPlane::Z(z),
        "reach_pick_height",
        "Tool-down reach",
        &scene,
    )
}
