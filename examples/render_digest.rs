//! Prints a digest of rendered frames, to check that renderer changes keep output identical.
use celldesign::math::{Iso3, Vector3};
use celldesign::model::PartColor;
use celldesign::vision::*;
use parry3d_f64::shape::SharedShape;
use std::fmt::Write;

/// FNV-1a, 64 bit: a hash that is the same on every platform and Rust version (std's
/// `DefaultHasher` is not), so the digest can be a snapshot (tests/snapshot.rs).
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

fn main() {
    print!("{}", digest());
}

/// One line per rendered frame with its hash, then the hash of all frames.
pub fn digest() -> String {
    let mut out = String::new();
    let cell = celldesign::spec::default_cell();
    let stop = cell.conveyor.stop_point_world();
    let cubes = CubePose::near_stop(
        &cell,
        &[
            (PartColor::Red, 0.0, 0.0, 12.0),
            (PartColor::Green, -0.04, -0.12, -25.0),
            (PartColor::Blue, 0.05, -0.22, 40.0),
            (PartColor::Red, 0.1, 0.1, 0.0),
        ],
    );
    let mut scene = Scene::from_cell(&cell, &cubes);
    let camera = PinholeCamera::from_camera(&cell.camera).unwrap();
    let base = scene.clone();
    scene.push(
        "cyl",
        SharedShape::cylinder(0.05, 0.03),
        Iso3::translation(stop.x - 0.1, stop.y + 0.05, stop.z + 0.05)
            * Iso3::rotation(Vector3::new(0.3, 0.2, 0.1)),
        [200, 100, 50],
    );
    scene.push(
        "ball",
        SharedShape::ball(0.03),
        Iso3::translation(stop.x + 0.12, stop.y - 0.05, stop.z + 0.05),
        [20, 100, 200],
    );
    scene.push_box(
        "tilted",
        Iso3::translation(stop.x - 0.15, stop.y - 0.1, stop.z + 0.04)
            * Iso3::rotation(Vector3::new(0.5, -0.3, 0.9)),
        Vector3::new(0.02, 0.03, 0.01),
        [240, 240, 20],
    );
    // Camera inside a box.
    let mut inside = base.clone();
    inside.push_box(
        "around-camera",
        camera.world_from_camera,
        Vector3::new(0.01, 0.01, 0.01),
        [10, 200, 10],
    );
    let mut total = Fnv::new();
    for (name, sc) in [("base", &base), ("extra", &scene), ("inside", &inside)] {
        for (ss, noise) in [(4, 0.0), (4, 4.0), (1, 0.0), (3, 2.0)] {
            let o = RenderOptions {
                supersample: ss,
                noise_sigma: noise,
                seed: 7,
                ..RenderOptions::default()
            };
            let img = render(sc, &camera, &o).unwrap();
            let mut h = Fnv::new();
            h.write(img.as_raw());
            total.write(img.as_raw());
            writeln!(out, "{name} ss{ss} noise{noise}: {:016x}", h.0).unwrap();
        }
    }
    writeln!(out, "total {:016x}", total.0).unwrap();
    out
}
