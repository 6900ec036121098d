//! Vision benchmarks: render a 256×128 frame and detect all three colours in it.
//! Targets: render ≤ 5 ms, detect ≤ 100 µs.

use std::hint::black_box;

use celldesign::math::{Iso3, Point3, Vector3, iso_from_xyz_rpy};
use celldesign::model::PartColor;
use celldesign::vision::*;
use criterion::{Criterion, criterion_group, criterion_main};

/// A belt 0.75 m above the floor, three cubes near the stop point (0.6, 0.7), camera
/// 0.9 m above it looking down: the layout of the integration tests.
fn setup() -> (Scene, PinholeCamera) {
    let mut scene = Scene::new();
    let belt_z_m = 0.75;
    scene.push_box(
        "floor",
        Iso3::translation(0.0, 0.0, -0.005),
        Vector3::new(10.0, 10.0, 0.005),
        FLOOR_RGB,
    );
    scene.push_box(
        "belt",
        Iso3::translation(0.15, 0.7, belt_z_m - 0.015),
        Vector3::new(0.75, 0.2, 0.015),
        BELT_RGB,
    );
    for side in [-1.0, 1.0] {
        scene.push_box(
            "rail",
            Iso3::translation(0.15, 0.7 + side * 0.21, belt_z_m),
            Vector3::new(0.75, 0.01, 0.03),
            RAIL_RGB,
        );
    }
    for (k, (color, x_m, y_m, yaw_deg)) in [
        (PartColor::Red, 0.5, 0.65, 12.0),
        (PartColor::Green, 0.62, 0.76, -25.0),
        (PartColor::Blue, 0.78, 0.68, 40.0),
    ]
    .into_iter()
    .enumerate()
    {
        let _ = k;
        scene.push_cube(
            &CubePose {
                color,
                center_world: Point3::new(x_m, y_m, belt_z_m + 0.03),
                yaw_rad: f64::to_radians(yaw_deg),
            },
            0.06,
        );
    }
    let world_from_camera = iso_from_xyz_rpy([0.6, 0.7, 1.65], [std::f64::consts::PI, 0.0, 0.0]);
    let camera = PinholeCamera::new(world_from_camera, 256, 128, 60f64.to_radians()).unwrap();
    (scene, camera)
}

fn bench_vision(c: &mut Criterion) {
    let (scene, camera) = setup();
    let options = RenderOptions {
        noise_sigma: 4.0,
        seed: 7,
        ..RenderOptions::default()
    };
    c.bench_function("render_256x128_aa4_noise", |b| {
        b.iter(|| render(black_box(&scene), &camera, &options).unwrap())
    });
    let plain = RenderOptions::default();
    c.bench_function("render_256x128_aa4", |b| {
        b.iter(|| render(black_box(&scene), &camera, &plain).unwrap())
    });
    let image = render(&scene, &camera, &options).unwrap();
    let config = DetectorConfig {
        bright_threshold: 230,
        ranges: DetectorConfig::recommended_ranges(),
        expected_area_px: 250.0,
        min_area_fraction: 0.3,
        max_area_fraction: 4.0,
        top_face_fraction: 0.75,
    };
    let mut detector = Detector::new(config).unwrap();
    assert_eq!(detector.detect(&image, &[]).unwrap().len(), 3);
    c.bench_function("detect_3_colours_256x128", |b| {
        b.iter(|| detector.detect(black_box(&image), &[]).unwrap())
    });
}

criterion_group!(benches, bench_vision);
criterion_main!(benches);
