//! Label placement for every plot: labels go where the picture is empty.
//!
//! A plot is drawn in two passes. The first draws everything but the labels into the
//! bitmap; [`place`] then reads that bitmap as the truth of what is covered ("ink": any
//! pixel darker than the light mesh lines), and puts each label, in order, at the
//! nearest free spot around the thing it names: first right next to it, then at growing
//! distances in sixteen directions. A label never covers ink or a label placed before
//! it (a 2 px gap kept); one that had to move more than [`LEADER_PX`] away gets a thin
//! leader line back to what it names. The second pass draws the labels, on the bitmap
//! and, at the same pixel positions, on the SVG, so both carry the same picture.
//!
//! What was placed is returned as [`LabelBox`]es, with the ink of the unlabelled
//! picture under each, so a test can assert on the rendered picture itself.

use plotters::coord::Shift;
use plotters::prelude::*;

/// The font family every plot and label is drawn in (the bundled DejaVu Sans,
/// registered under this name by `register_font` in `plots.rs`).
pub(crate) const FAMILY: &str = "sans-serif";

/// A pixel rectangle `[x0, y0, x1, y1]` (x1, y1 exclusive).
pub type PxRect = [i32; 4];

/// A label moved farther than this (px) from what it names gets a leader line.
pub const LEADER_PX: i32 = 10;

/// The smallest label size plotters is given: 14, an em of 11.3 px at 1× (plotters
/// draws and writes text at `size / 1.24` px).
pub const MIN_TEXT_SIZE: u32 = 14;

/// A label as placed on a plot.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LabelBox {
    /// The text.
    pub text: String,
    /// Where it is (px).
    pub rect: PxRect,
    /// Font size as plotters takes it: the PNG's em is about `size_px / 1.24` px, and
    /// the SVG says `font-size = size_px / 1.24` (plotters' own factor).
    pub size_px: u32,
    /// Ink pixels of the unlabelled picture inside `rect`: 0 when the label covers
    /// nothing (fewer than 0 is impossible; more means no free spot was found).
    pub covered_px: u32,
    /// Whether a leader line joins it to what it names.
    pub leader: bool,
}

/// A label to place: its text, the pixel box of what it names, its colour and size.
#[derive(Clone, Debug)]
pub(crate) struct Pending {
    pub text: String,
    pub own: PxRect,
    pub colour: RGBColor,
    pub size: u32,
}

/// Where a pending label goes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Spot {
    pub rect: PxRect,
    pub leader: Option<((i32, i32), (i32, i32))>,
    pub covered_px: u32,
}

/// Whether a pixel counts as ink (anything darker than the light mesh lines).
fn is_ink(px: &[u8]) -> bool {
    px.iter().any(|&c| c < 225)
}

/// A summed-area table of the ink mask, for O(1) box counts.
struct Ink {
    w: usize,
    h: usize,
    sum: Vec<u32>,
}

impl Ink {
    fn of(rgb: &[u8], w: usize, h: usize) -> Self {
        let mut sum = vec![0u32; (w + 1) * (h + 1)];
        for y in 0..h {
            let mut row = 0u32;
            for x in 0..w {
                let i = 3 * (y * w + x);
                row += u32::from(is_ink(&rgb[i..i + 3]));
                sum[(y + 1) * (w + 1) + x + 1] = sum[y * (w + 1) + x + 1] + row;
            }
        }
        Self { w, h, sum }
    }

    /// Ink pixels in `r` (clipped to the picture).
    fn count(&self, r: PxRect) -> u32 {
        let cl = |v: i32, hi: usize| v.clamp(0, hi as i32) as usize;
        let (x0, y0, x1, y1) = (
            cl(r[0], self.w),
            cl(r[1], self.h),
            cl(r[2], self.w),
            cl(r[3], self.h),
        );
        if x1 <= x0 || y1 <= y0 {
            return 0;
        }
        let s = |x: usize, y: usize| self.sum[y * (self.w + 1) + x];
        s(x1, y1) + s(x0, y0) - s(x0, y1) - s(x1, y0)
    }
}

/// Do two rectangles share a pixel?
pub fn intersects(a: PxRect, b: PxRect) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

fn grow(r: PxRect, by: i32) -> PxRect {
    [r[0] - by, r[1] - by, r[2] + by, r[3] + by]
}

/// The point of `r` nearest to `p`.
fn nearest_in(r: PxRect, p: (i32, i32)) -> (i32, i32) {
    (p.0.clamp(r[0], r[2] - 1), p.1.clamp(r[1], r[3] - 1))
}

/// Places `labels` on the unlabelled picture `rgb` (`w` × `h`, RGB) inside `area`.
/// `measure` gives a text's (width, height) in px. Deterministic: same input, same
/// spots.
pub(crate) fn place(
    rgb: &[u8],
    w: u32,
    h: u32,
    area: PxRect,
    labels: &[Pending],
    measure: &dyn Fn(&str, u32) -> (i32, i32),
) -> Vec<Spot> {
    let ink = Ink::of(rgb, w as usize, h as usize);
    let mut placed: Vec<PxRect> = Vec::new();
    let mut out = Vec::with_capacity(labels.len());
    // Sixteen directions, starting right-above and going round.
    let dirs: Vec<(f64, f64)> = (0..16)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_4 - f64::from(k) * std::f64::consts::TAU / 16.0;
            (a.cos(), -a.sin())
        })
        .collect();
    for l in labels {
        // The whole line's height (the font size), so descenders and accents stay in.
        let (tw, th) = measure(&l.text, l.size);
        let th = th.max(l.size as i32);
        let own = l.own;
        let (cx, cy) = (
            0.5 * f64::from(own[0] + own[2]),
            0.5 * f64::from(own[1] + own[3]),
        );
        let (hw, hh) = (
            0.5 * f64::from(own[2] - own[0]),
            0.5 * f64::from(own[3] - own[1]),
        );
        let free_in = |r: PxRect, within: PxRect| {
            r[0] >= within[0]
                && r[1] >= within[1]
                && r[2] <= within[2]
                && r[3] <= within[3]
                && ink.count(grow(r, 2)) == 0
                && !placed.iter().any(|p| intersects(grow(r, 2), *p))
        };
        // Inside the plot first; where the data leaves no room there, anywhere on the
        // picture (its margins), with a leader line.
        let picture = [0, 0, w as i32, h as i32];
        let mut best: Option<PxRect> = None;
        'search: for (within, gap) in [
            3, 6, 10, 16, 24, 34, 46, 60, 78, 100, 130, 170, 220, 280, 350,
        ]
        .map(|g| (area, g))
        .into_iter()
        .chain(
            [
                3, 6, 10, 16, 24, 34, 46, 60, 78, 100, 130, 170, 220, 280, 350, 450, 600, 800,
            ]
            .map(|g| (picture, g)),
        ) {
            let free = |r: PxRect| free_in(r, within);
            for &(dx, dy) in &dirs {
                // The label's box just outside `own`, `gap` px away along (dx, dy).
                let ex = hw + 0.5 * f64::from(tw) + f64::from(gap);
                let ey = hh + 0.5 * f64::from(th) + f64::from(gap);
                // Scale the direction to the box-around-box boundary.
                let t = (ex / dx.abs().max(1e-9)).min(ey / dy.abs().max(1e-9));
                let (bx, by) = (cx + dx * t, cy + dy * t);
                let x0 = (bx - 0.5 * f64::from(tw)).round() as i32;
                let y0 = (by - 0.5 * f64::from(th)).round() as i32;
                let r = [x0, y0, x0 + tw, y0 + th];
                if free(r) {
                    best = Some(r);
                    break 'search;
                }
            }
        }
        // Nowhere free: right of what it names, and `covered_px` says so.
        let rect = best.unwrap_or([own[2] + 3, own[1] - th, own[2] + 3 + tw, own[1]]);
        let a = nearest_in(own, ((rect[0] + rect[2]) / 2, (rect[1] + rect[3]) / 2));
        let b = nearest_in(rect, a);
        let dist = (a.0 - b.0).abs().max((a.1 - b.1).abs());
        out.push(Spot {
            rect,
            leader: (dist > LEADER_PX).then_some((a, b)),
            covered_px: ink.count(rect),
        });
        placed.push(rect);
    }
    out
}

/// Draws placed labels (leader lines first, then the text at the top-left of its box).
pub(crate) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    labels: &[Pending],
    spots: &[Spot],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    for (l, s) in labels.iter().zip(spots) {
        if let Some((a, b)) = s.leader {
            root.draw(&PathElement::new(
                vec![a, b],
                RGBColor(90, 90, 90).stroke_width(1),
            ))?;
        }
        root.draw(&Text::new(
            l.text.clone(),
            (s.rect[0], s.rect[1]),
            (FAMILY, l.size).into_font().color(&l.colour),
        ))?;
    }
    Ok(())
}

/// The public record of placed labels.
pub(crate) fn boxes(labels: &[Pending], spots: &[Spot]) -> Vec<LabelBox> {
    labels
        .iter()
        .zip(spots)
        .map(|(l, s)| LabelBox {
            text: l.text.clone(),
            rect: s.rect,
            size_px: l.size,
            covered_px: s.covered_px,
            leader: s.leader.is_some(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blank(w: u32, h: u32) -> Vec<u8> {
        vec![255u8; (w * h * 3) as usize]
    }

    #[test]
    fn a_label_moves_off_ink_and_gets_a_leader() {
        let (w, h) = (200u32, 200u32);
        let mut rgb = blank(w, h);
        // A dark block 40..160 × 40..160 with the named point in its middle.
        for y in 40..160 {
            for x in 40..160 {
                let i = 3 * (y * w as usize + x);
                rgb[i..i + 3].copy_from_slice(&[0, 0, 200]);
            }
        }
        let labels = vec![Pending {
            text: "pick".into(),
            own: [96, 96, 104, 104],
            colour: BLACK,
            size: 13,
        }];
        let spots = place(&rgb, w, h, [0, 0, 200, 200], &labels, &|t, _| {
            (8 * t.len() as i32, 14)
        });
        let r = spots[0].rect;
        assert_eq!(spots[0].covered_px, 0, "{r:?}");
        assert!(!intersects(grow(r, 1), [40, 40, 160, 160]), "{r:?}");
        assert!(spots[0].leader.is_some());
    }

    #[test]
    fn crowded_labels_do_not_overlap() {
        let (w, h) = (300u32, 300u32);
        let rgb = blank(w, h);
        let labels: Vec<Pending> = (0..8)
            .map(|i| Pending {
                text: format!("drop {i}"),
                own: [140 + i, 140 + i, 146 + i, 146 + i],
                colour: BLACK,
                size: 13,
            })
            .collect();
        let spots = place(&rgb, w, h, [0, 0, 300, 300], &labels, &|t, _| {
            (8 * t.len() as i32, 14)
        });
        for (i, a) in spots.iter().enumerate() {
            for b in &spots[i + 1..] {
                assert!(!intersects(a.rect, b.rect), "{:?} {:?}", a.rect, b.rect);
            }
        }
    }
}
