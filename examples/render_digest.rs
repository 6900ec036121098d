//! Prints a digest of rendered frames, to check that renderer changes keep output identical.
use celldesign::math::{Iso3, Vector3};
use celldesign::model::PartColor;
use celldesign::vision::*;
use parry3d_f64::shape::SharedShape;
use std::hash::{Hash, Hasher};

fn main() {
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
    let mut total = std::collections::hash_map::DefaultHasher::new();
    for (name, sc) in [("base", &base), ("extra", &scene), ("inside", &inside)] {
        for (ss, noise) in [(4, 0.0), (4, 4.0), (1, 0.0), (3, 2.0)] {
            let o = RenderOptions {
                supersample: ss,
                noise_sigma: noise,
                seed: 7,
                ..RenderOptions::default()
            };
            let img = render(sc, &camera, &o).unwrap();
            let mut h = std::collections::hash_map::DefaultHasher::new();
            img.as_raw().hash(&mut h);
            img.as_raw().hash(&mut total);
            println!("{name} ss{ss} noise{noise}: {:016x}", h.finish());
            if name == "extra" && ss == 4 && noise == 0.0 {
                img.save("/tmp/extra.png").unwrap();
            }
        }
    }
    println!("total {:016x}", total.finish());
}
