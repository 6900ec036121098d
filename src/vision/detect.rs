//! The seed project's colour-cube detector, kept step for step and fixed.
//!
//! Per frame (all requested colours at once; each step says which seed step it is):
//! 1. **Bright mask** — pixels whose grey level `(299 R + 587 G + 114 B) / 1000` exceeds
//!    `bright_threshold` (seed: 230) belong to no colour (highlights, white parts).
//! 2. **Gaussian blur 3×3** — kernel `[1 2 1]ᵀ[1 2 1] / 16`, borders reflected like
//!    OpenCV's `BORDER_REFLECT_101`.
//! 3. **RGB → HSV** — OpenCV's 8-bit formula and fixed-point tables: H in 0–180,
//!    S and V in 0–255.
//! 4. **`inRange` per colour** — each colour's [`HsvRange`] (red wraps around hue 0);
//!    all colours in one pass, one bit per colour, through per-channel lookup tables.
//! 5. **Dilate 3×3** (rectangle) — closes pinholes from noise; done on the bit mask.
//! 6. **Contours** — 8-connected regions of the dilated mask (the region an outer
//!    contour encloses), one per blob and colour.
//! 7. **Moments → centroid** — over the blob's *top-face* pixels: undilated mask pixels
//!    whose V is at least `top_face_fraction` of the blob's 75th-percentile V. Side
//!    faces are the same hue but less lit and would pull the centroid outward (the
//!    seed's "pyramid view" error). The centroid is the pixel-centre mean in
//!    pixel-edge coordinates (pixel `(i, j)` has centre `(i + 0.5, j + 0.5)`), not
//!    truncated.
//! 8. **Area filter** — top-face area between `min_area_fraction` and
//!    `max_area_fraction` of the expected top-face area (the seed kept > 500 px, which
//!    silently drops cubes that look small).
//! 9. **Rotation** — the seed's `minAreaRect` angle, whose range differs between
//!    OpenCV versions, is replaced by the edge orientation of the blob: with Scharr
//!    gradients `g = gx + i·gy` of V, `Σ g⁴ / |g|²` has argument `4·yaw` for the four
//!    edges of a square (their normals differ by 90°), so `yaw = arg / 4` lands in
//!    (−45°, 45°] by construction and is then folded to [−45°, 45°). It is computed per
//!    blob, so every detection carries its own yaw.
//!
//! Image yaw is the angle of a cube edge measured from the image +x axis towards the
//! image +y axis (clockwise on screen, since y points down).

use image::RgbImage;

use crate::model::{HsvRange, PartColor, VisionParams};

use super::VisionError;

/// Highest number of colours one detector handles (one mask bit each).
const MAX_COLORS: usize = 4;
/// OpenCV's fixed-point shift for the HSV tables.
const HSV_SHIFT: u32 = 12;

/// Detector settings.
#[derive(Clone, Debug, PartialEq)]
pub struct DetectorConfig {
    /// Grey level above which a pixel is masked out (seed: 230).
    pub bright_threshold: u8,
    /// HSV range per colour (at most four colours).
    pub ranges: Vec<(PartColor, HsvRange)>,
    /// Expected area of a cube's top face in the image (px²).
    pub expected_area_px: f64,
    /// Smallest top-face area kept, as a fraction of `expected_area_px`.
    pub min_area_fraction: f64,
    /// Largest top-face area kept, as a fraction of `expected_area_px` (rejects bins
    /// and other large same-coloured objects).
    pub max_area_fraction: f64,
    /// A blob pixel belongs to the top face when its V is at least this fraction of the
    /// blob's 75th-percentile V.
    pub top_face_fraction: f64,
}

impl DetectorConfig {
    /// Settings from the cell's vision parameters and the expected top-face area (px²),
    /// e.g. [`super::CubeLocator::expected_top_area_px`]. The largest blob kept is four
    /// times the expected area; top-face pixels are those at ≥ 75 % of the blob's V.
    pub fn from_params(params: &VisionParams, expected_area_px: f64) -> Self {
        Self {
            bright_threshold: params.bright_threshold,
            ranges: params.hsv.clone(),
            expected_area_px,
            min_area_fraction: params.min_area_fraction,
            max_area_fraction: 4.0,
            top_face_fraction: 0.75,
        }
    }

    /// HSV ranges that fit the rendered [`PartColor::rgb`] colours under brightness
    /// 0.6–1.4 and moderate noise (OpenCV units; red wraps around 0).
    pub fn recommended_ranges() -> Vec<(PartColor, HsvRange)> {
        let r = |h_min, h_max| HsvRange {
            h_min,
            h_max,
            s_min: 100,
            s_max: 255,
            v_min: 40,
            v_max: 255,
        };
        vec![
            (PartColor::Red, r(170, 10)),
            (PartColor::Green, r(45, 85)),
            (PartColor::Blue, r(100, 130)),
        ]
    }

    fn validate(&self) -> Result<(), VisionError> {
        let bad = |name, value, allowed| {
            Err(VisionError::BadDetectorConfig {
                name,
                value,
                allowed,
            })
        };
        if self.ranges.len() > MAX_COLORS {
            return bad("ranges", self.ranges.len() as f64, "at most 4 colours");
        }
        if !(self.expected_area_px.is_finite() && self.expected_area_px > 0.0) {
            return bad(
                "expected_area_px",
                self.expected_area_px,
                "a finite area > 0",
            );
        }
        if !(self.min_area_fraction.is_finite() && self.min_area_fraction >= 0.0) {
            return bad(
                "min_area_fraction",
                self.min_area_fraction,
                "a finite value ≥ 0",
            );
        }
        if self.max_area_fraction.is_nan() || self.max_area_fraction < self.min_area_fraction {
            return bad(
                "max_area_fraction",
                self.max_area_fraction,
                "a value ≥ min_area_fraction",
            );
        }
        if !(0.0..=1.0).contains(&self.top_face_fraction) {
            return bad("top_face_fraction", self.top_face_fraction, "0..=1");
        }
        Ok(())
    }
}

/// One cube found in an image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    /// Its colour.
    pub color: PartColor,
    /// Top-face centroid `[u_px, v_px]` in pixel-edge coordinates.
    pub centroid_px: [f64; 2],
    /// Edge orientation in the image (rad), in [−π/4, π/4): from +x towards +y.
    pub yaw_rad: f64,
    /// Top-face area (px²).
    pub area_px: f64,
}

/// Folds an angle (rad) of a square's edge into [−π/4, π/4).
pub fn fold_yaw_rad(yaw_rad: f64) -> f64 {
    let q = std::f64::consts::FRAC_PI_2;
    let folded = (yaw_rad + 0.5 * q).rem_euclid(q) - 0.5 * q;
    if folded >= 0.5 * q {
        folded - q
    } else {
        folded
    }
}

/// The detector with its scratch buffers, reused between frames.
#[derive(Clone, Debug)]
pub struct Detector {
    config: DetectorConfig,
    /// Per hue (0–180), saturation and value: bit k set when colour k accepts it.
    h_lut: [u8; 256],
    s_lut: [u8; 256],
    v_lut: [u8; 256],
    sdiv: [i32; 256],
    hdiv: [i32; 256],
    width: usize,
    height: usize,
    /// V of the blurred image.
    v: Vec<u8>,
    /// Colour bits after `inRange` (low nibble).
    bits: Vec<u8>,
    /// Dilated bits (low nibble) and visited flags (high nibble).
    dil: Vec<u8>,
    tmp: Vec<u8>,
    vsum: Vec<u16>,
    stack: Vec<(u32, u32)>,
    /// Pixels `(x, y)` of the current blob.
    blob: Vec<(u32, u32)>,
}

impl Detector {
    /// A detector for the given settings.
    pub fn new(config: DetectorConfig) -> Result<Self, VisionError> {
        config.validate()?;
        let mut h_lut = [0u8; 256];
        let mut s_lut = [0u8; 256];
        let mut v_lut = [0u8; 256];
        for (k, (_, r)) in config.ranges.iter().enumerate() {
            let bit = 1u8 << k;
            for x in 0..=255u8 {
                let h_ok = if r.h_min <= r.h_max {
                    x >= r.h_min && x <= r.h_max
                } else {
                    x >= r.h_min || x <= r.h_max
                };
                if h_ok {
                    h_lut[x as usize] |= bit;
                }
                if x >= r.s_min && x <= r.s_max {
                    s_lut[x as usize] |= bit;
                }
                if x >= r.v_min && x <= r.v_max {
                    v_lut[x as usize] |= bit;
                }
            }
        }
        let mut sdiv = [0i32; 256];
        let mut hdiv = [0i32; 256];
        for i in 1..256 {
            sdiv[i] = ((255 << HSV_SHIFT) as f64 / i as f64).round() as i32;
            hdiv[i] = ((180 << HSV_SHIFT) as f64 / (6.0 * i as f64)).round() as i32;
        }
        Ok(Self {
            config,
            h_lut,
            s_lut,
            v_lut,
            sdiv,
            hdiv,
            width: 0,
            height: 0,
            v: Vec::new(),
            bits: Vec::new(),
            dil: Vec::new(),
            tmp: Vec::new(),
            vsum: Vec::new(),
            stack: Vec::new(),
            blob: Vec::new(),
        })
    }

    /// The settings.
    pub fn config(&self) -> &DetectorConfig {
        &self.config
    }

    /// OpenCV's 8-bit RGB → HSV (H 0–180).
    #[cfg(test)]
    fn hsv(&self, r: i32, g: i32, b: i32) -> (u8, u8, u8) {
        hsv_opencv(&self.sdiv, &self.hdiv, r, g, b)
    }
}

/// OpenCV's 8-bit RGB → HSV with its fixed-point division tables.
#[inline]
fn hsv_opencv(sdiv: &[i32; 256], hdiv: &[i32; 256], r: i32, g: i32, b: i32) -> (u8, u8, u8) {
    let v = r.max(g).max(b);
    let vmin = r.min(g).min(b);
    let diff = v - vmin;
    let half = 1 << (HSV_SHIFT - 1);
    let s = (diff * sdiv[v as usize] + half) >> HSV_SHIFT;
    let h = if v == r {
        g - b
    } else if v == g {
        b - r + 2 * diff
    } else {
        r - g + 4 * diff
    };
    let mut h = (h * hdiv[diff as usize] + half) >> HSV_SHIFT;
    if h < 0 {
        h += 180;
    }
    (h as u8, s as u8, v as u8)
}

impl Detector {
    /// Steps 1–5: bright mask, blur, HSV, per-colour ranges, dilation.
    fn masks(&mut self, image: &RgbImage) {
        let (w, h) = (self.width, self.height);
        let raw = image.as_raw();
        let reflect = |i: isize, n: usize| -> usize {
            if n == 1 {
                0
            } else if i < 0 {
                1
            } else if i as usize >= n {
                n - 2
            } else {
                i as usize
            }
        };
        let thr = self.config.bright_threshold as u32 * 1000;
        // No colour accepts S below this, so most background pixels skip the hue.
        let s_floor = self
            .config
            .ranges
            .iter()
            .map(|(_, r)| r.s_min as i32)
            .min()
            .unwrap_or(0);
        let mut blurred = std::mem::take(&mut self.tmp);
        blurred.resize(w * 3, 0);
        for y in 0..h {
            let ym = reflect(y as isize - 1, h);
            let yp = reflect(y as isize + 1, h);
            {
                let (r0, r1, r2) = (
                    &raw[ym * w * 3..(ym + 1) * w * 3],
                    &raw[y * w * 3..(y + 1) * w * 3],
                    &raw[yp * w * 3..(yp + 1) * w * 3],
                );
                for (((s, &a), &b), &c) in self.vsum.iter_mut().zip(r0).zip(r1).zip(r2) {
                    *s = a as u16 + 2 * b as u16 + c as u16;
                }
            }
            // Horizontal [1 2 1]: interior in one vectorisable pass, then the two ends.
            let vs = &self.vsum;
            if w >= 2 {
                for ((o, (&a, &b)), &c) in blurred[3..3 * w - 3]
                    .iter_mut()
                    .zip(vs.iter().zip(&vs[3..]))
                    .zip(&vs[6..])
                {
                    *o = ((a as u32 + 2 * b as u32 + c as u32 + 8) >> 4) as u8;
                }
                for c in 0..3 {
                    let (x0, x1) = (c, 3 * (w - 1) + c);
                    let (n0, n1) = (3 + c, 3 * (w - 2) + c);
                    blurred[x0] = ((2 * vs[n0] as u32 + 2 * vs[x0] as u32 + 8) >> 4) as u8;
                    blurred[x1] = ((2 * vs[n1] as u32 + 2 * vs[x1] as u32 + 8) >> 4) as u8;
                }
            } else {
                for c in 0..3 {
                    blurred[c] = ((4 * vs[c] as u32 + 8) >> 4) as u8;
                }
            }
            let row_raw = &raw[y * w * 3..(y + 1) * w * 3];
            let v_row = &mut self.v[y * w..(y + 1) * w];
            let bits_row = &mut self.bits[y * w..(y + 1) * w];
            for (((p, b), v_out), bits_out) in row_raw
                .chunks_exact(3)
                .zip(blurred.chunks_exact(3))
                .zip(v_row.iter_mut())
                .zip(bits_row.iter_mut())
            {
                let (r, g, bl) = (b[0] as i32, b[1] as i32, b[2] as i32);
                let v = r.max(g).max(bl);
                *v_out = v as u8;
                let diff = v - r.min(g).min(bl);
                let grey = 299 * p[0] as u32 + 587 * p[1] as u32 + 114 * p[2] as u32;
                *bits_out = if grey > thr || diff * 255 < s_floor * v - v {
                    0
                } else {
                    let (hh, ss, vv) = hsv_opencv(&self.sdiv, &self.hdiv, r, g, bl);
                    self.h_lut[hh as usize] & self.s_lut[ss as usize] & self.v_lut[vv as usize]
                };
            }
        }
        // Dilation with a 3×3 rectangle: horizontal OR, then vertical OR; outside is 0.
        blurred.resize(w * h, 0);
        let hor = &mut blurred;
        for (row, out) in self.bits.chunks_exact(w).zip(hor.chunks_exact_mut(w)) {
            out[0] = row[0] | row.get(1).copied().unwrap_or(0);
            if w >= 2 {
                out[w - 1] = row[w - 2] | row[w - 1];
                for ((o, &a), (&b, &c)) in out[1..w - 1]
                    .iter_mut()
                    .zip(row.iter())
                    .zip(row[1..].iter().zip(&row[2..]))
                {
                    *o = a | b | c;
                }
            }
        }
        for y in 0..h {
            let mid = &hor[y * w..(y + 1) * w];
            let out = &mut self.dil[y * w..(y + 1) * w];
            out.copy_from_slice(mid);
            if y > 0 {
                for (o, &u) in out.iter_mut().zip(&hor[(y - 1) * w..y * w]) {
                    *o |= u;
                }
            }
            if y + 1 < h {
                for (o, &d) in out.iter_mut().zip(&hor[(y + 1) * w..(y + 2) * w]) {
                    *o |= d;
                }
            }
        }
        self.tmp = blurred;
    }

    /// Finds the cubes of the requested colours (every configured colour when
    /// `colors` is empty). Detections come ordered by colour (in `config.ranges`
    /// order), then by the raster position of the blob's first pixel.
    pub fn detect(
        &mut self,
        image: &RgbImage,
        colors: &[PartColor],
    ) -> Result<Vec<Detection>, VisionError> {
        let (wu, hu) = image.dimensions();
        if wu == 0 || hu == 0 {
            return Err(VisionError::BadImageSize {
                width_px: wu,
                height_px: hu,
            });
        }
        let (w, h) = (wu as usize, hu as usize);
        if (w, h) != (self.width, self.height) {
            self.width = w;
            self.height = h;
            self.v = vec![0; w * h];
            self.bits = vec![0; w * h];
            self.dil = vec![0; w * h];
            self.tmp = vec![0; w * h];
            self.vsum = vec![0; w * 3];
        }
        self.masks(image);
        let active: u8 = self
            .config
            .ranges
            .iter()
            .enumerate()
            .filter(|(_, (c, _))| colors.is_empty() || colors.contains(c))
            .fold(0, |acc, (k, _)| acc | (1 << k));
        let min_area_px = self.config.min_area_fraction * self.config.expected_area_px;
        let max_area_px = self.config.max_area_fraction * self.config.expected_area_px;
        let mut found: Vec<(usize, usize, Detection)> = Vec::new();
        for start in 0..w * h {
            if start % 8 == 0
                && start + 8 <= w * h
                && u64::from_ne_bytes(self.dil[start..start + 8].try_into().unwrap_or([0; 8])) == 0
            {
                continue;
            }
            let d = self.dil[start];
            let todo = d & active & !(d >> 4);
            if todo == 0 {
                continue;
            }
            for k in 0..self.config.ranges.len() {
                let bit = 1u8 << k;
                if todo & bit == 0 {
                    continue;
                }
                self.flood(start, bit);
                if (self.blob.len() as f64) < min_area_px {
                    continue;
                }
                if let Some(det) = self.measure(k, bit, min_area_px, max_area_px) {
                    found.push((k, start, det));
                }
            }
        }
        found.sort_by_key(|(k, start, _)| (*k, *start));
        Ok(found.into_iter().map(|(_, _, d)| d).collect())
    }

    /// Step 6: collects the 8-connected blob of colour `bit` containing `start` into
    /// `self.blob`, marking it visited.
    fn flood(&mut self, start: usize, bit: u8) {
        let (w, h) = (self.width, self.height);
        let seen = bit << 4;
        self.blob.clear();
        self.stack.clear();
        self.stack.push(((start % w) as u32, (start / w) as u32));
        self.dil[start] |= seen;
        while let Some((x, y)) = self.stack.pop() {
            self.blob.push((x, y));
            let (x, y) = (x as usize, y as usize);
            let (x0, x1) = (x.saturating_sub(1), (x + 1).min(w - 1));
            let (y0, y1) = (y.saturating_sub(1), (y + 1).min(h - 1));
            for ny in y0..=y1 {
                let row = &mut self.dil[ny * w..(ny + 1) * w];
                for (nx, d) in row.iter_mut().enumerate().take(x1 + 1).skip(x0) {
                    if *d & bit != 0 && *d & seen == 0 {
                        *d |= seen;
                        self.stack.push((nx as u32, ny as u32));
                    }
                }
            }
        }
    }

    /// Steps 7–9 for the blob in `self.blob`.
    fn measure(&self, k: usize, bit: u8, min_area_px: f64, max_area_px: f64) -> Option<Detection> {
        let w = self.width;
        let mut hist = [0u32; 256];
        let mut n_raw = 0u32;
        for &(x, y) in &self.blob {
            let i = y as usize * w + x as usize;
            if self.bits[i] & bit != 0 {
                hist[self.v[i] as usize] += 1;
                n_raw += 1;
            }
        }
        if n_raw == 0 {
            return None;
        }
        // 75th-percentile V of the blob's own pixels.
        let target = n_raw - n_raw / 4;
        let mut acc = 0u32;
        let mut v_ref = 255usize;
        for (v, &n) in hist.iter().enumerate() {
            acc += n;
            if acc >= target {
                v_ref = v;
                break;
            }
        }
        let v_min = (self.config.top_face_fraction * v_ref as f64).ceil() as u8;
        let (mut n, mut sx, mut sy) = (0u64, 0u64, 0u64);
        for &(x, y) in &self.blob {
            let i = y as usize * w + x as usize;
            if self.bits[i] & bit != 0 && self.v[i] >= v_min {
                n += 1;
                sx += x as u64;
                sy += y as u64;
            }
        }
        let area_px = n as f64;
        if n == 0 || area_px < min_area_px || area_px > max_area_px {
            return None;
        }
        let centroid_px = [sx as f64 / n as f64 + 0.5, sy as f64 / n as f64 + 0.5];
        let yaw_rad = fold_yaw_rad(self.edge_yaw_rad());
        Some(Detection {
            color: self.config.ranges[k].0,
            centroid_px,
            yaw_rad,
            area_px,
        })
    }

    /// Step 9: `arg(Σ g⁴/|g|²) / 4` over the blob, with Scharr gradients of V. (Using
    /// only mask-edge pixels is faster but doubled the yaw error in tests.)
    fn edge_yaw_rad(&self) -> f64 {
        let (w, h) = (self.width, self.height);
        let v = &self.v;
        let (mut re, mut im) = (0f64, 0f64);
        for &(x, y) in &self.blob {
            let (x, y) = (x as usize, y as usize);
            let i = y * w + x;
            if x == 0 || y == 0 || x + 1 >= w || y + 1 >= h {
                continue;
            }
            let p = |dx: isize, dy: isize| -> f32 {
                v[(i as isize + dy * w as isize + dx) as usize] as f32
            };
            let gx = 3.0 * (p(1, -1) - p(-1, -1))
                + 10.0 * (p(1, 0) - p(-1, 0))
                + 3.0 * (p(1, 1) - p(-1, 1));
            let gy = 3.0 * (p(-1, 1) - p(-1, -1))
                + 10.0 * (p(0, 1) - p(0, -1))
                + 3.0 * (p(1, 1) - p(1, -1));
            let m2 = gx * gx + gy * gy;
            if m2 < 1.0 {
                continue;
            }
            // g² = (gx² − gy²) + i·2gxgy; g⁴ = (g²)²; weight |g|² e^{4iθ} = g⁴ / |g|².
            let (a, b) = (gx * gx - gy * gy, 2.0 * gx * gy);
            re += ((a * a - b * b) / m2) as f64;
            im += ((2.0 * a * b) / m2) as f64;
        }
        0.25 * im.atan2(re)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fold_lands_in_half_open_quarter() {
        let q = std::f64::consts::FRAC_PI_4;
        for (a, e) in [
            (0.1, 0.1),
            (q, -q),
            (-q, -q),
            (0.5 * std::f64::consts::PI + 0.2, 0.2),
            (-1.0, -1.0 + 2.0 * q),
        ] {
            assert!(
                (fold_yaw_rad(a) - e).abs() < 1e-12,
                "{a} → {} ≠ {e}",
                fold_yaw_rad(a)
            );
        }
    }

    #[test]
    fn hsv_matches_opencv_on_primaries() {
        let d = Detector::new(DetectorConfig {
            bright_threshold: 230,
            ranges: DetectorConfig::recommended_ranges(),
            expected_area_px: 100.0,
            min_area_fraction: 0.3,
            max_area_fraction: 4.0,
            top_face_fraction: 0.75,
        })
        .unwrap();
        // cv2.cvtColor on these BGR pixels gives (H, S, V):
        assert_eq!(d.hsv(255, 0, 0), (0, 255, 255));
        assert_eq!(d.hsv(0, 255, 0), (60, 255, 255));
        assert_eq!(d.hsv(0, 0, 255), (120, 255, 255));
        assert_eq!(d.hsv(255, 0, 10), (179, 255, 255));
        assert_eq!(d.hsv(128, 128, 128), (0, 0, 128));
        assert_eq!(d.hsv(200, 30, 30), (0, 217, 200));
    }
}
