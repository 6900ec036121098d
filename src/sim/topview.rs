//! A top view of the cell (orthographic, looking down the world z axis) for `--frames`.

use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_filled_circle_mut, draw_filled_rect_mut, draw_polygon_mut};
use imageproc::point::Point;
use imageproc::rect::Rect;

use crate::math::{Iso3, Point3};
use crate::model::Cell;

use super::perception::CubeState;

/// Pixels per metre of the top view.
const PX_PER_M: f64 = 150.0;

/// Renders the cell from above: belt, bins, robot base, cubes and the TCP.
pub fn render_top_view(cell: &Cell, cubes: &[CubeState], world_from_tcp: &Iso3) -> RgbImage {
    // World window: covers the bins and the whole belt.
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    let mut grow = |p: Point3<f64>| {
        lo[0] = lo[0].min(p.x);
        lo[1] = lo[1].min(p.y);
        hi[0] = hi[0].max(p.x);
        hi[1] = hi[1].max(p.y);
    };
    let c = &cell.conveyor;
    for (x, y) in [(0.0, -0.5), (0.0, 0.5), (1.0, -0.5), (1.0, 0.5)] {
        grow(c.world_from_conveyor * Point3::new(x * c.length_m, y * c.width_m, 0.0));
    }
    for b in &cell.bins {
        for (x, y) in [(-0.5, -0.5), (0.5, 0.5)] {
            grow(b.world_from_bin * Point3::new(x * b.inner_size_m[0], y * b.inner_size_m[1], 0.0));
        }
    }
    grow(Point3::from(cell.robot.world_from_base.translation.vector));
    let margin = 0.15;
    let (x0, y1) = (lo[0] - margin, hi[1] + margin);
    let w = ((hi[0] - lo[0] + 2.0 * margin) * PX_PER_M).ceil() as u32;
    let h = ((hi[1] - lo[1] + 2.0 * margin) * PX_PER_M).ceil() as u32;
    let px = |p: Point3<f64>| -> Point<i32> {
        Point::new(
            ((p.x - x0) * PX_PER_M).round() as i32,
            ((y1 - p.y) * PX_PER_M).round() as i32,
        )
    };
    let mut img = RgbImage::from_pixel(w.max(1), h.max(1), Rgb([235, 235, 235]));
    let quad = |img: &mut RgbImage, frame: &Iso3, hx: f64, hy: f64, color: Rgb<u8>| {
        let pts: Vec<Point<i32>> = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
            .iter()
            .map(|(x, y)| px(frame * Point3::new(*x, *y, 0.0)))
            .collect();
        if pts.first() != pts.last() && pts.iter().skip(1).any(|p| *p != pts[0]) {
            draw_polygon_mut(img, &pts, color);
        }
    };
    let belt_centre = c.world_from_conveyor * Iso3::translation(0.5 * c.length_m, 0.0, 0.0);
    quad(
        &mut img,
        &belt_centre,
        0.5 * c.length_m,
        0.5 * c.width_m,
        Rgb([70, 70, 70]),
    );
    for b in &cell.bins {
        let [r, g, bl] = b.color.rgb();
        let light = Rgb([
            ((r as u16 + 255) / 2) as u8,
            ((g as u16 + 255) / 2) as u8,
            ((bl as u16 + 255) / 2) as u8,
        ]);
        quad(
            &mut img,
            &b.world_from_bin,
            0.5 * b.inner_size_m[0],
            0.5 * b.inner_size_m[1],
            light,
        );
    }
    let base = px(Point3::from(cell.robot.world_from_base.translation.vector));
    draw_filled_circle_mut(
        &mut img,
        (base.x, base.y),
        (0.1 * PX_PER_M) as i32,
        Rgb([40, 90, 160]),
    );
    let half = 0.5 * cell.producer.cube_size_m;
    for cube in cubes {
        quad(
            &mut img,
            &cube.world_from_cube,
            half,
            half,
            Rgb(cube.color.rgb()),
        );
    }
    let tcp = px(Point3::from(world_from_tcp.translation.vector));
    draw_filled_rect_mut(
        &mut img,
        Rect::at(tcp.x - 4, tcp.y - 1).of_size(9, 3),
        Rgb([0, 0, 0]),
    );
    draw_filled_rect_mut(
        &mut img,
        Rect::at(tcp.x - 1, tcp.y - 4).of_size(3, 9),
        Rgb([0, 0, 0]),
    );
    img
}
