//! Ray-cast rendering of a [`Scene`] through a [`PinholeCamera`].
//!
//! Shading is flat: each face gets `rgb · (ambient + (1 − ambient) · max(0, n·l))`,
//! then the whole frame is scaled by `brightness`, Gaussian noise is added and the
//! result is rounded to 8 bits. Colours are mixed directly in sRGB values (no gamma).
//!
//! Anti-aliasing is adaptive: rays are cast through every pixel *corner*; a pixel
//! whose four corners see the same face has exactly that face's colour (flat
//! shading), every other pixel is supersampled with `n × n` rays on a regular grid.
//! Detail thinner than a pixel that no corner sees can be missed.
//!
//! Culling: each item's world AABB is projected to a screen rectangle once per frame;
//! a ray tests only the items whose rectangle contains it. Rows are traced in
//! parallel (rayon); every pixel is a pure function of its coordinates, and the noise of
//! row j comes from stream j of one seeded ChaCha8 generator, so the output is the same
//! for any thread count.

use image::RgbImage;
use parry3d_f64::query::Ray;
use parry3d_f64::shape::SharedShape;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;

use crate::math::{
    Matrix3, PVec, Point3, Vector3, point_to_parry, to_parry, vec_from_parry, vec_to_parry,
};

use super::{PinholeCamera, Scene, VisionError};

/// How to render.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Rays per pixel edge on pixels that straddle an edge: 1 = one ray through each
    /// pixel centre (no anti-aliasing), `n ≥ 2` = adaptive `n × n` supersampling.
    pub supersample: u32,
    /// Global brightness factor applied after shading (1 = nominal).
    pub brightness: f64,
    /// Standard deviation of the Gaussian noise added to every channel (grey levels).
    pub noise_sigma: f64,
    /// Direction towards the light in the world (need not be unit length).
    pub light_dir_world: Vector3<f64>,
    /// Ambient fraction of the shading, in [0, 1].
    pub ambient: f64,
    /// Seed of the noise stream.
    pub seed: u64,
    /// Colour of rays that hit nothing (sRGB).
    pub background_rgb: [u8; 3],
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            supersample: 4,
            brightness: 1.0,
            noise_sigma: 0.0,
            light_dir_world: Vector3::new(0.3, 0.2, 1.0),
            ambient: 0.25,
            seed: 0,
            background_rgb: [0, 0, 0],
        }
    }
}

/// How an item's geometry is intersected.
enum Geometry {
    /// A cuboid centred on the item origin with these half extents, traced by
    /// [`ray_cuboid`] (parry's slab test, operation for operation, so the hits are
    /// bit-identical to parry's).
    Cuboid { half_m: [f64; 3] },
    /// Any other shape, through parry's generic ray cast.
    Shape(SharedShape),
}

/// One scene item prepared for tracing.
struct Prepared {
    geometry: Geometry,
    /// The camera centre in the item frame (every ray starts there).
    origin_item: PVec,
    /// `item_from_world` rotation, to turn ray directions into the item frame.
    item_from_world: Matrix3<f64>,
    /// `world_from_item` rotation, to turn the hit normal back.
    world_from_item: Matrix3<f64>,
    rgb: [f32; 3],
    /// Screen rectangle `[u_min, v_min, u_max, v_max]` (px), conservative.
    rect_px: [f64; 4],
    /// A lower bound on any ray's time of impact with the item (m): the distance from
    /// the camera centre to the item's world AABB, loosened by [`LOWER_BOUND_SLACK_M`].
    min_toi_m: f64,
}

/// Slack subtracted from the camera-to-AABB distance, so that rounding in the ray casts
/// (or parry's iterative tolerances for non-cuboid shapes) can never put a hit nearer
/// than the bound (m).
const LOWER_BOUND_SLACK_M: f64 = 1e-4;

/// What a ray saw: the item index (`u32::MAX` for nothing) and the shaded colour.
#[derive(Clone, Copy)]
struct Sample {
    item: u32,
    rgb: [f32; 3],
}

struct Tracer<'a> {
    camera: &'a PinholeCamera,
    items: Vec<Prepared>,
    /// Every item is a cuboid, so candidates may be tried nearest-bound first (the
    /// cuboid test does not depend on the current best time of impact).
    all_cuboids: bool,
    light_world: Vector3<f64>,
    ambient: f64,
    background: [f32; 3],
}

/// Where a ray enters a cuboid: exactly parry 0.31's `clip_aabb_line` followed by its
/// `ray_aabb` with `solid = true` (same operations in the same order, so the time of
/// impact is bit-identical), without the dynamic dispatch. Returns the time of impact
/// and the hit side: `±(axis + 1)` as in parry, `0` when the ray starts inside (zero
/// normal), or `DIAGONAL` when the ray enters through an edge or corner (the normal is
/// then `−dir`).
#[inline]
fn ray_cuboid(half_m: &[f64; 3], origin: &PVec, dir: &PVec, max_toi: f64) -> Option<(f64, i8)> {
    let o = [origin.x, origin.y, origin.z];
    let d = [dir.x, dir.y, dir.z];
    let mut tmax = f64::MAX;
    let mut tmin = -tmax;
    let mut near_side = 0i8;
    let mut near_diag = false;
    for i in 0..3 {
        let (mins, maxs) = (-half_m[i], half_m[i]);
        if d[i] == 0.0 {
            if o[i] < mins || o[i] > maxs {
                return None;
            }
        } else {
            let denom = 1.0 / d[i];
            let mut near = (mins - o[i]) * denom;
            let mut far = (maxs - o[i]) * denom;
            let flip = near > far;
            if flip {
                std::mem::swap(&mut near, &mut far);
            }
            if near > tmin {
                tmin = near;
                near_side = if flip { -(i as i8 + 1) } else { i as i8 + 1 };
                near_diag = false;
            } else if near == tmin {
                near_diag = true;
            }
            if far < tmax {
                tmax = far;
            }
            if tmax < 0.0 || tmin > tmax {
                return None;
            }
        }
    }
    if !near_diag && near_side == 0 {
        // Direction zero or NaN: a hit (at 0, no normal) only from inside.
        let inside = (0..3).all(|i| o[i] >= -half_m[i] && o[i] <= half_m[i]);
        return (inside && 0.0 <= max_toi).then_some((0.0, 0));
    }
    if tmin < 0.0 {
        // Solid: a ray starting inside hits at 0 with a zero normal.
        Some((0.0, 0))
    } else if tmin <= max_toi {
        Some((tmin, if near_diag { DIAGONAL } else { near_side }))
    } else {
        None
    }
}

/// Side code of [`ray_cuboid`] for a hit through an edge or a corner.
const DIAGONAL: i8 = i8::MAX;

/// The item-frame normal parry reports for a [`ray_cuboid`] hit side.
#[inline]
fn cuboid_normal(side: i8, dir: &PVec) -> PVec {
    match side {
        0 => PVec::ZERO,
        DIAGONAL => -dir.normalize(),
        s => {
            let mut n = PVec::ZERO;
            if s < 0 {
                n[(-s - 1) as usize] = 1.0;
            } else {
                n[(s - 1) as usize] = -1.0;
            }
            n
        }
    }
}

impl Tracer<'_> {
    /// Indices of the items whose screen rectangle overlaps the rows `[v0, v1]`: in
    /// index order, or nearest lower bound first when every item is a cuboid.
    fn candidates(&self, v0_px: f64, v1_px: f64) -> Vec<u32> {
        let mut c: Vec<u32> = (0..self.items.len() as u32)
            .filter(|&k| {
                let r = &self.items[k as usize].rect_px;
                r[1] <= v1_px && r[3] >= v0_px
            })
            .collect();
        if self.all_cuboids {
            c.sort_by(|&a, &b| {
                let (ia, ib) = (&self.items[a as usize], &self.items[b as usize]);
                ia.min_toi_m.total_cmp(&ib.min_toi_m).then(a.cmp(&b))
            });
        }
        c
    }

    /// The nearest hit, ties going to the lowest item index: the same item, time of
    /// impact and normal as casting against every item in index order and keeping
    /// strictly nearer hits. Items whose lower bound is beyond the best hit so far are
    /// skipped (when the candidates are sorted by bound, so is everything after them).
    fn trace(&self, candidates: &[u32], u_px: f64, v_px: f64) -> Sample {
        let wray = self.camera.ray(u_px, v_px);
        let mut best_toi = f64::MAX;
        let mut best: Option<(u32, Vector3<f64>)> = None;
        for &k in candidates {
            let item = &self.items[k as usize];
            if item.min_toi_m > best_toi {
                if self.all_cuboids {
                    break;
                }
                continue;
            }
            let r = &item.rect_px;
            if u_px < r[0] || u_px > r[2] || v_px < r[1] || v_px > r[3] {
                continue;
            }
            let dir_item = vec_to_parry(&(item.item_from_world * wray.dir_world));
            let beats =
                |toi: f64| toi < best_toi || (toi == best_toi && best.is_some_and(|(b, _)| k < b));
            match &item.geometry {
                Geometry::Cuboid { half_m } => {
                    if let Some((toi, side)) =
                        ray_cuboid(half_m, &item.origin_item, &dir_item, best_toi)
                        && beats(toi)
                    {
                        best_toi = toi;
                        let n_item = cuboid_normal(side, &dir_item);
                        best = Some((k, item.world_from_item * vec_from_parry(n_item)));
                    }
                }
                Geometry::Shape(shape) => {
                    let ray = Ray::new(item.origin_item, dir_item);
                    if let Some(hit) = shape.cast_local_ray_and_get_normal(&ray, best_toi, true)
                        && beats(hit.time_of_impact)
                    {
                        best_toi = hit.time_of_impact;
                        best = Some((k, item.world_from_item * vec_from_parry(hit.normal)));
                    }
                }
            }
        }
        match best {
            None => Sample {
                item: u32::MAX,
                rgb: self.background,
            },
            Some((k, mut n_world)) => {
                if n_world.dot(&wray.dir_world) > 0.0 {
                    n_world = -n_world;
                }
                let lambert = n_world.dot(&self.light_world).max(0.0);
                let shade = (self.ambient + (1.0 - self.ambient) * lambert) as f32;
                let c = self.items[k as usize].rgb;
                Sample {
                    item: k,
                    rgb: [c[0] * shade, c[1] * shade, c[2] * shade],
                }
            }
        }
    }
}

/// Conservative screen rectangle of a world AABB; `None` when it cannot be seen.
///
/// The part of the box in front of the near plane `z = NEAR_M` (camera frame) is the
/// convex hull of the corners in front of it and of the points where the box's edges
/// cross it, so the projections of those points bound the box's image.
fn screen_rect(camera: &PinholeCamera, mins: Vector3<f64>, maxs: Vector3<f64>) -> Option<[f64; 4]> {
    const NEAR_M: f64 = 1e-3;
    let corners: Vec<Point3<f64>> = (0..8)
        .map(|k| {
            let p_world = Point3::new(
                if k & 1 == 0 { mins.x } else { maxs.x },
                if k & 2 == 0 { mins.y } else { maxs.y },
                if k & 4 == 0 { mins.z } else { maxs.z },
            );
            camera.world_from_camera.inverse_transform_point(&p_world)
        })
        .collect();
    let mut points: Vec<Point3<f64>> = corners.iter().filter(|p| p.z >= NEAR_M).copied().collect();
    if points.is_empty() {
        return None;
    }
    for a in 0..8usize {
        for bit in [1usize, 2, 4] {
            let b = a | bit;
            let (pa, pb) = (corners[a], corners[b]);
            if b != a && (pa.z - NEAR_M) * (pb.z - NEAR_M) < 0.0 {
                let t = (NEAR_M - pa.z) / (pb.z - pa.z);
                points.push(pa + (pb - pa) * t);
            }
        }
    }
    let mut rect = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for p in &points {
        let [u, v] = camera.project_camera(&Point3::new(p.x, p.y, p.z.max(NEAR_M)))?;
        rect = [
            rect[0].min(u),
            rect[1].min(v),
            rect[2].max(u),
            rect[3].max(v),
        ];
    }
    let (w, h) = (camera.width_px as f64, camera.height_px as f64);
    let rect = [rect[0] - 1.0, rect[1] - 1.0, rect[2] + 1.0, rect[3] + 1.0];
    (rect[2] >= 0.0 && rect[3] >= 0.0 && rect[0] <= w && rect[1] <= h).then_some(rect)
}

/// Renders `scene` as seen by `camera`.
pub fn render(
    scene: &Scene,
    camera: &PinholeCamera,
    options: &RenderOptions,
) -> Result<RgbImage, VisionError> {
    if let Some(u) = scene.unbuilt.first() {
        return Err(VisionError::UnrenderableItem {
            name: u.name.clone(),
            reason: u.reason.clone(),
        });
    }
    let o = options;
    if o.supersample == 0 || o.supersample > 16 {
        return Err(VisionError::BadRenderOption {
            name: "supersample",
            value: o.supersample as f64,
            allowed: "1..=16",
        });
    }
    if !(o.brightness.is_finite() && o.brightness >= 0.0) {
        return Err(VisionError::BadRenderOption {
            name: "brightness",
            value: o.brightness,
            allowed: "a finite factor ≥ 0",
        });
    }
    if !(o.noise_sigma.is_finite() && o.noise_sigma >= 0.0) {
        return Err(VisionError::BadRenderOption {
            name: "noise_sigma",
            value: o.noise_sigma,
            allowed: "a finite value ≥ 0 (grey levels)",
        });
    }
    if !(0.0..=1.0).contains(&o.ambient) {
        return Err(VisionError::BadRenderOption {
            name: "ambient",
            value: o.ambient,
            allowed: "0..=1",
        });
    }
    let light_norm = o.light_dir_world.norm();
    if !(light_norm.is_finite() && light_norm > 0.0) {
        return Err(VisionError::BadRenderOption {
            name: "light_dir_world",
            value: light_norm,
            allowed: "a non-zero finite vector",
        });
    }
    let origin_camera_world = Point3::from(camera.world_from_camera.translation.vector);
    let items: Vec<Prepared> = scene
        .items
        .iter()
        .filter_map(|item| {
            let pose = to_parry(&item.world_from_item);
            let aabb = item.shape.compute_aabb(&pose);
            let (mins, maxs) = (vec_from_parry(aabb.mins), vec_from_parry(aabb.maxs));
            let rect_px = screen_rect(camera, mins, maxs)?;
            let gap = (mins - origin_camera_world.coords)
                .sup(&(origin_camera_world.coords - maxs))
                .sup(&Vector3::zeros());
            let world_from_item = *item.world_from_item.rotation.to_rotation_matrix().matrix();
            let geometry = match item.shape.as_cuboid() {
                Some(c) => Geometry::Cuboid {
                    half_m: [c.half_extents.x, c.half_extents.y, c.half_extents.z],
                },
                None => Geometry::Shape(item.shape.clone()),
            };
            Some(Prepared {
                geometry,
                origin_item: point_to_parry(
                    &item
                        .world_from_item
                        .inverse_transform_point(&origin_camera_world),
                ),
                item_from_world: world_from_item.transpose(),
                world_from_item,
                rgb: item.rgb.map(f32::from),
                rect_px,
                min_toi_m: gap.norm() - LOWER_BOUND_SLACK_M,
            })
        })
        .collect();
    let tracer = Tracer {
        camera,
        all_cuboids: items
            .iter()
            .all(|p| matches!(p.geometry, Geometry::Cuboid { .. })),
        items,
        light_world: o.light_dir_world / light_norm,
        ambient: o.ambient,
        background: o.background_rgb.map(f32::from),
    };
    let (w, h) = (camera.width_px as usize, camera.height_px as usize);
    let mut linear = vec![[0f32; 3]; w * h];
    let n = o.supersample as usize;
    if n == 1 {
        linear.par_chunks_mut(w).enumerate().for_each(|(j, row)| {
            let cand = tracer.candidates(j as f64, j as f64 + 1.0);
            for (i, px) in row.iter_mut().enumerate() {
                *px = tracer.trace(&cand, i as f64 + 0.5, j as f64 + 0.5).rgb;
            }
        });
    } else {
        let corners: Vec<Vec<Sample>> = (0..=h)
            .into_par_iter()
            .map(|j| {
                let cand = tracer.candidates(j as f64, j as f64);
                (0..=w)
                    .map(|i| tracer.trace(&cand, i as f64, j as f64))
                    .collect()
            })
            .collect();
        let inv_n = 1.0 / n as f64;
        let inv_nn = 1.0 / (n * n) as f32;
        linear.par_chunks_mut(w).enumerate().for_each(|(j, row)| {
            let cand = tracer.candidates(j as f64, j as f64 + 1.0);
            let (top, bottom) = (&corners[j], &corners[j + 1]);
            for (i, px) in row.iter_mut().enumerate() {
                let c = [top[i], top[i + 1], bottom[i], bottom[i + 1]];
                let uniform = c.iter().all(|s| s.item == c[0].item && s.rgb == c[0].rgb);
                if uniform {
                    *px = c[0].rgb;
                    continue;
                }
                let mut acc = [0f32; 3];
                for b in 0..n {
                    let v = j as f64 + (b as f64 + 0.5) * inv_n;
                    for a in 0..n {
                        let u = i as f64 + (a as f64 + 0.5) * inv_n;
                        let s = tracer.trace(&cand, u, v).rgb;
                        acc[0] += s[0];
                        acc[1] += s[1];
                        acc[2] += s[2];
                    }
                }
                *px = acc.map(|x| x * inv_nn);
            }
        });
    }
    let noise = (o.noise_sigma > 0.0)
        .then(|| Normal::new(0.0f32, o.noise_sigma as f32))
        .transpose()
        .map_err(|_| VisionError::BadRenderOption {
            name: "noise_sigma",
            value: o.noise_sigma,
            allowed: "a finite value ≥ 0 (grey levels)",
        })?;
    let brightness = o.brightness as f32;
    let mut out = RgbImage::new(camera.width_px, camera.height_px);
    // Row j draws its noise from stream j of the seeded generator: the same bytes for
    // any thread count.
    out.par_chunks_mut(3 * w)
        .zip(linear.par_chunks(w))
        .enumerate()
        .for_each(|(j, (row, lin))| {
            let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
            rng.set_stream(j as u64);
            for (px, l) in row.chunks_exact_mut(3).zip(lin) {
                for (out_ch, &x) in px.iter_mut().zip(l) {
                    let mut x = x * brightness;
                    if let Some(noise) = &noise {
                        x += noise.sample(&mut rng);
                    }
                    *out_ch = x.round().clamp(0.0, 255.0) as u8;
                }
            }
        });
    Ok(out)
}
