//! The layout from above: one cell (`verify --html`), or two (`optimize`: before in
//! grey outline, after in colour). Bins are filled in their colour, the conveyor in
//! light grey, obstacles and the camera mount hatched in a neutral grey, the robot base
//! dark, its reach a dashed ring; the pick is a red cross and each drop a dot in its
//! bin's colour. Labels are placed on the picture's free pixels
//! ([`crate::report::labels`]), the legend sits in a panel beside the plot; the PNG and
//! the SVG are the same picture.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::collision::{BodyKind, cell_bodies};
use crate::math::Point3;
use crate::model::{Cell, PartColor};
use crate::report::{FAMILY, Pending, Plot, PlotError, PlotLabels, render_sized};

/// Size of `optimize`'s before/after picture (px).
pub const BEFORE_AFTER_PX: (u32, u32) = (900, 800);

/// Width of the legend panel (px).
const LEGEND_W: u32 = 170;

/// What a fixture is drawn as.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Style {
    Bin(PartColor),
    Conveyor,
    Hatched,
}

/// One floor-plane outline: closed polygon, label, style.
#[derive(Clone, Debug)]
struct Shape {
    pts: Vec<(f64, f64)>,
    label: String,
    style: Style,
}

/// Outer corners of a bin in the floor plane.
fn bin_corners(b: &crate::model::Bin) -> Vec<(f64, f64)> {
    let hx = 0.5 * b.inner_size_m[0] + b.wall_thickness_m;
    let hy = 0.5 * b.inner_size_m[1] + b.wall_thickness_m;
    [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy), (-hx, -hy)]
        .iter()
        .map(|(x, y)| {
            let p = b.world_from_bin * Point3::new(*x, *y, 0.0);
            (p.x, p.y)
        })
        .collect()
}

/// The colour of a part colour in every layout picture.
fn part_rgb(c: PartColor) -> RGBColor {
    match c {
        PartColor::Red => RGBColor(214, 39, 40),
        PartColor::Green => RGBColor(44, 160, 44),
        PartColor::Blue => RGBColor(31, 119, 180),
    }
}

/// Floor-plane outlines of a layout: bins as rotated rectangles, everything else as
/// the AABB of its collision bodies (one per fixture).
fn outlines(cell: &Cell) -> Vec<Shape> {
    let mut out: Vec<Shape> = cell
        .bins
        .iter()
        .map(|b| Shape {
            pts: bin_corners(b),
            label: format!("bin {}", b.id),
            style: Style::Bin(b.color),
        })
        .collect();
    let mut boxes: Vec<(String, Style, [f64; 4])> = Vec::new();
    for body in cell_bodies(cell).unwrap_or_default() {
        let (label, style) = match &body.kind {
            BodyKind::Floor | BodyKind::Bin(_) => continue,
            BodyKind::Conveyor => ("conveyor".to_string(), Style::Conveyor),
            BodyKind::Camera => ("camera".to_string(), Style::Hatched),
            BodyKind::Obstacle(id) => (id.clone(), Style::Hatched),
        };
        let (lo, hi) = body.aabb_world();
        match boxes.iter_mut().find(|(l, _, _)| *l == label) {
            Some((_, _, b)) => {
                *b = [
                    b[0].min(lo.x),
                    b[1].min(lo.y),
                    b[2].max(hi.x),
                    b[3].max(hi.y),
                ];
            }
            None => boxes.push((label, style, [lo.x, lo.y, hi.x, hi.y])),
        }
    }
    for (label, style, [x0, y0, x1, y1]) in boxes {
        out.push(Shape {
            pts: vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)],
            label,
            style,
        });
    }
    // The conveyor under everything, the fixtures standing over it next, bins on top.
    out.sort_by_key(|s| match s.style {
        Style::Conveyor => 0,
        Style::Hatched => 1,
        Style::Bin(_) => 2,
    });
    out
}

/// `optimize`'s picture: [`layout_plot`] at [`BEFORE_AFTER_PX`], as PNG.
pub fn top_view(before: &Cell, after: &Cell, title: &str) -> Result<Vec<u8>, PlotError> {
    layout_plot(before, after, title, BEFORE_AFTER_PX).map(|p| p.png)
}

/// The layout from above at `size` px: `after` in colour, `before` in grey outline when
/// it differs (one layout has no before/after legend).
pub fn layout_plot(
    before: &Cell,
    after: &Cell,
    title: &str,
    size: (u32, u32),
) -> Result<Plot, PlotError> {
    let single = before == after;
    let a = outlines(before);
    let b = outlines(after);
    let base = after.robot.world_from_base.translation.vector;
    let reach_m = after.robot.max_reach_m(&after.tool.flange_from_tcp);
    let (mut x0, mut y0, mut x1, mut y1) = (
        base.x - reach_m,
        base.y - reach_m,
        base.x + reach_m,
        base.y + reach_m,
    );
    for s in a.iter().chain(&b) {
        for (x, y) in &s.pts {
            x0 = x0.min(*x);
            y0 = y0.min(*y);
            x1 = x1.max(*x);
            y1 = y1.max(*y);
        }
    }
    // Equal scale on both axes: the plotting area is about (w − legend − 100) ×
    // (h − 105) px (margins, axis labels and caption).
    let (w, h) = size;
    let area_w = f64::from(w - LEGEND_W) - 100.0;
    let area_h = f64::from(h) - 105.0;
    let pad = 0.08 * (x1 - x0).max(y1 - y0);
    let m_per_px = ((x1 - x0 + 2.0 * pad) / area_w).max((y1 - y0 + 2.0 * pad) / area_h);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let xr = cx - 0.5 * area_w * m_per_px..cx + 0.5 * area_w * m_per_px;
    let yr = cy - 0.5 * area_h * m_per_px..cy + 0.5 * area_h * m_per_px;
    let scene = LayoutScene {
        before: if single { Vec::new() } else { a },
        after: b,
        before_pick: (!single).then(|| {
            let p = before.conveyor.stop_point_world();
            (p.x, p.y)
        }),
        pick: {
            let p = after.conveyor.stop_point_world();
            (p.x, p.y)
        },
        drops: after
            .bins
            .iter()
            .map(|b| {
                let p = b.drop_point_world();
                ((p.x, p.y), b.color)
            })
            .collect(),
        base: (base.x, base.y),
        base_radius_m: after.robot.links.base_radius_m,
        reach_m,
        single,
    };
    render_sized(
        "layout",
        size,
        |root| draw_layout(root, &scene, title, xr.clone(), yr.clone()),
        |root| draw_layout(root, &scene, title, xr.clone(), yr.clone()),
    )
}

struct LayoutScene {
    before: Vec<Shape>,
    after: Vec<Shape>,
    before_pick: Option<(f64, f64)>,
    pick: (f64, f64),
    drops: Vec<((f64, f64), PartColor)>,
    base: (f64, f64),
    base_radius_m: f64,
    reach_m: f64,
    single: bool,
}

const GREY: RGBColor = RGBColor(150, 150, 150);
const HATCH: RGBColor = RGBColor(110, 110, 110);
const CONVEYOR_FILL: RGBColor = RGBColor(214, 214, 214);
const PICK: RGBColor = RGBColor(200, 20, 20);

/// Diagonal hatch lines (45°, every 7 px) clipped to a pixel rectangle.
fn hatch_lines(r: [i32; 4]) -> Vec<[(i32, i32); 2]> {
    let mut out = Vec::new();
    let mut c = r[0] + r[1];
    while c <= r[2] + r[3] {
        let xs = r[0].max(c - r[3]);
        let xe = r[2].min(c - r[1]);
        if xs < xe {
            out.push([(xs, c - xs), (xe, c - xe)]);
        }
        c += 7;
    }
    out
}

fn draw_layout<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    scene: &LayoutScene,
    title: &str,
    xr: std::ops::Range<f64>,
    yr: std::ops::Range<f64>,
) -> Result<PlotLabels, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (w, _) = root.dim_in_pixel();
    let (main, side) = root.split_horizontally(w - LEGEND_W);
    let mut chart = ChartBuilder::on(&main)
        .caption(title, (FAMILY, 18))
        .margin(12)
        .x_label_area_size(38)
        .y_label_area_size(52)
        .build_cartesian_2d(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .max_light_lines(1)
        .light_line_style(RGBColor(244, 244, 244))
        .bold_line_style(RGBColor(232, 232, 232))
        .draw()?;
    let coord = chart.as_coord_spec().clone();
    let px = |p: (f64, f64)| coord.translate(&p);
    let px_box = |pts: &[(f64, f64)]| {
        let (mut r0, mut r1, mut r2, mut r3) = (i32::MAX, i32::MAX, i32::MIN, i32::MIN);
        for p in pts {
            let q = px(*p);
            r0 = r0.min(q.0);
            r1 = r1.min(q.1);
            r2 = r2.max(q.0);
            r3 = r3.max(q.1);
        }
        [r0, r1, r2 + 1, r3 + 1]
    };
    let mut pending = Vec::new();
    // The reach ring first, under everything.
    chart.draw_series(DashedLineSeries::new(
        reach_ring(scene),
        9,
        6,
        RGBColor(90, 90, 160).stroke_width(2),
    ))?;
    // Before: grey outlines.
    for s in &scene.before {
        chart.draw_series(std::iter::once(PathElement::new(
            s.pts.clone(),
            GREY.stroke_width(2),
        )))?;
    }
    if let Some(p) = scene.before_pick {
        chart.draw_series(std::iter::once(Cross::new(p, 6, GREY.stroke_width(2))))?;
    }
    // After (or the one layout): filled, hatched, outlined.
    for s in &scene.after {
        let r = px_box(&s.pts);
        draw_shape(&mut chart, &main, s, r)?;
        pending.push(Pending {
            text: s.label.clone(),
            own: r,
            colour: match s.style {
                Style::Bin(c) => part_rgb(c),
                _ => RGBColor(40, 40, 40),
            },
            size: 14,
        });
    }
    // The robot base.
    let b0 = px(scene.base);
    let b1 = px((scene.base.0 + scene.base_radius_m, scene.base.1));
    let rb = (b1.0 - b0.0).max(4);
    main.draw(&Circle::new(b0, rb, RGBColor(70, 70, 70).filled()))?;
    pending.push(Pending {
        text: "robot".into(),
        own: [b0.0 - rb, b0.1 - rb, b0.0 + rb + 1, b0.1 + rb + 1],
        colour: RGBColor(40, 40, 40),
        size: 14,
    });
    // Drops and the pick.
    for (p, c) in &scene.drops {
        let q = px(*p);
        main.draw(&Circle::new(q, 5, part_rgb(*c).filled()))?;
        main.draw(&Circle::new(q, 5, BLACK.stroke_width(1)))?;
    }
    let pk = px(scene.pick);
    main.draw(&Cross::new(pk, 7, PICK.stroke_width(3)))?;
    pending.push(Pending {
        text: "pick".into(),
        own: [pk.0 - 9, pk.1 - 9, pk.0 + 10, pk.1 + 10],
        colour: PICK,
        size: 14,
    });
    // The ring's label, at its upper-left (45° from the top, clear of the conveyor).
    let t = 0.75 * std::f64::consts::PI;
    let rp = px((
        scene.base.0 + scene.reach_m * t.cos(),
        scene.base.1 + scene.reach_m * t.sin(),
    ));
    pending.push(Pending {
        text: format!("reach {:.2} m", scene.reach_m),
        own: [rp.0 - 3, rp.1 - 3, rp.0 + 4, rp.1 + 4],
        colour: RGBColor(60, 60, 140),
        size: 14,
    });
    draw_layout_legend(&side, scene)?;
    let (px_x, px_y) = chart.plotting_area().get_pixel_range();
    Ok(PlotLabels {
        pending,
        area: [px_x.start, px_y.start, px_x.end, px_y.end],
    })
}

/// The reach ring about the robot base (world x, y in m), closed, 120 segments.
fn reach_ring(scene: &LayoutScene) -> Vec<(f64, f64)> {
    (0..=120)
        .map(|k| {
            let t = std::f64::consts::TAU * f64::from(k) / 120.0;
            (
                scene.base.0 + scene.reach_m * t.cos(),
                scene.base.1 + scene.reach_m * t.sin(),
            )
        })
        .collect()
}

/// One shape of the layout in its style: a bin filled in its colour, the conveyor
/// grey, an obstacle hatched within its pixel box `r`.
fn draw_shape<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    main: &DrawingArea<DB, Shift>,
    s: &Shape,
    r: [i32; 4],
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    match s.style {
        Style::Bin(c) => {
            let col = part_rgb(c);
            chart.draw_series(std::iter::once(Polygon::new(
                s.pts.clone(),
                col.mix(0.45).filled(),
            )))?;
            chart.draw_series(std::iter::once(PathElement::new(
                s.pts.clone(),
                col.stroke_width(2),
            )))?;
        }
        Style::Conveyor => {
            chart.draw_series(std::iter::once(Polygon::new(
                s.pts.clone(),
                CONVEYOR_FILL.filled(),
            )))?;
            chart.draw_series(std::iter::once(PathElement::new(
                s.pts.clone(),
                RGBColor(80, 80, 80).stroke_width(1),
            )))?;
        }
        Style::Hatched => {
            main.draw(&Rectangle::new(
                [(r[0], r[1]), (r[2] - 1, r[3] - 1)],
                WHITE.filled(),
            ))?;
            for l in hatch_lines([r[0], r[1], r[2] - 1, r[3] - 1]) {
                main.draw(&PathElement::new(l.to_vec(), HATCH.stroke_width(1)))?;
            }
            chart.draw_series(std::iter::once(PathElement::new(
                s.pts.clone(),
                RGBColor(60, 60, 60).stroke_width(2),
            )))?;
        }
    }
    Ok(())
}

/// The legend panel: one swatch per kind of thing drawn.
fn draw_layout_legend<DB: DrawingBackend>(
    side: &DrawingArea<DB, Shift>,
    scene: &LayoutScene,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let font = (FAMILY, 14).into_font();
    let x = 10;
    let mut y = 60;
    let text = |s: &DrawingArea<DB, Shift>,
                y: &mut i32,
                t: &str|
     -> Result<(), Box<dyn std::error::Error>> {
        s.draw(&Text::new(t.to_string(), (x + 26, *y - 8), font.clone()))?;
        *y += 24;
        Ok(())
    };
    let mut colours: Vec<PartColor> = scene.drops.iter().map(|(_, c)| *c).collect();
    colours.sort_by_key(|c| PartColor::ALL.iter().position(|a| a == c));
    colours.dedup();
    for c in colours {
        side.draw(&Rectangle::new(
            [(x, y - 7), (x + 18, y + 7)],
            part_rgb(c).mix(0.45).filled(),
        ))?;
        side.draw(&Rectangle::new(
            [(x, y - 7), (x + 18, y + 7)],
            part_rgb(c).stroke_width(2),
        ))?;
        text(side, &mut y, &format!("bin ({})", c.name()))?;
    }
    side.draw(&Rectangle::new(
        [(x, y - 7), (x + 18, y + 7)],
        CONVEYOR_FILL.filled(),
    ))?;
    side.draw(&Rectangle::new(
        [(x, y - 7), (x + 18, y + 7)],
        RGBColor(80, 80, 80).stroke_width(1),
    ))?;
    text(side, &mut y, "conveyor")?;
    for l in hatch_lines([x, y - 7, x + 18, y + 7]) {
        side.draw(&PathElement::new(l.to_vec(), HATCH.stroke_width(1)))?;
    }
    side.draw(&Rectangle::new(
        [(x, y - 7), (x + 18, y + 7)],
        RGBColor(60, 60, 60).stroke_width(2),
    ))?;
    text(side, &mut y, "obstacle, camera")?;
    side.draw(&Circle::new((x + 9, y), 7, RGBColor(70, 70, 70).filled()))?;
    text(side, &mut y, "robot base")?;
    side.draw(&PathElement::new(
        vec![(x, y), (x + 7, y)],
        RGBColor(90, 90, 160).stroke_width(2),
    ))?;
    side.draw(&PathElement::new(
        vec![(x + 11, y), (x + 18, y)],
        RGBColor(90, 90, 160).stroke_width(2),
    ))?;
    text(side, &mut y, "max. reach")?;
    side.draw(&Cross::new((x + 9, y), 6, PICK.stroke_width(3)))?;
    text(side, &mut y, "pick")?;
    side.draw(&Circle::new(
        (x + 9, y),
        5,
        RGBColor(120, 120, 120).filled(),
    ))?;
    side.draw(&Circle::new((x + 9, y), 5, BLACK.stroke_width(1)))?;
    text(side, &mut y, "drop")?;
    if !scene.single {
        side.draw(&PathElement::new(
            vec![(x, y), (x + 18, y)],
            GREY.stroke_width(2),
        ))?;
        text(side, &mut y, "before")?;
        side.draw(&PathElement::new(
            vec![(x, y), (x + 18, y)],
            RGBColor(31, 119, 180).stroke_width(3),
        ))?;
        text(side, &mut y, "after (in colour)")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_layout_has_no_before_and_after_legend() {
        let cell = crate::spec::default_cell();
        let mut moved = cell.clone();
        moved.bins[0].world_from_bin.translation.vector.x += 0.1;
        // One layout has no "before" label in its SVG; two have.
        let one = layout_plot(&cell, &cell, "t", BEFORE_AFTER_PX).unwrap();
        let two = layout_plot(&cell, &moved, "t", BEFORE_AFTER_PX).unwrap();
        assert!(!one.svg.contains("before"));
        assert!(two.svg.contains("before"));
        for p in [&one, &two] {
            assert_eq!(&p.png[1..4], b"PNG");
        }
    }

    #[test]
    fn hatch_stays_inside_its_box() {
        for l in hatch_lines([10, 20, 50, 40]) {
            for (x, y) in l {
                assert!((10..=50).contains(&x) && (20..=40).contains(&y), "{x} {y}");
            }
        }
    }
}
