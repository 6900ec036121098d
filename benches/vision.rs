//! Vision benchmarks on the built-in cell's camera (256×128): render a frame with three
//! cubes near the stop point, and detect all three colours in it.
//! Targets: render ≤ 5 ms, detect ≤ 100 µs.

use std::hint::black_box;

use celldesign::model::PartColor;
use celldesign::vision::*;
use criterion::{Criterion, criterion_group, criterion_main};

fn bench_vision(c: &mut Criterion) {
    let cell = celldesign::spec::default_cell();
    let cubes = CubePose::near_stop(
        &cell,
        &[
            (PartColor::Red, 0.0, 0.0, 12.0),
            (PartColor::Green, -0.04, -0.12, -25.0),
            (PartColor::Blue, 0.05, -0.22, 40.0),
        ],
    );
    let scene = Scene::from_cell(&cell, &cubes);
    let camera = PinholeCamera::from_camera(&cell.camera).unwrap();
    let noisy = RenderOptions {
        noise_sigma: 4.0,
        seed: 7,
        ..RenderOptions::default()
    };
    c.bench_function("render_256x128_aa4", |b| {
        b.iter(|| render(black_box(&scene), &camera, &RenderOptions::default()).unwrap())
    });
    c.bench_function("render_256x128_aa4_noise", |b| {
        b.iter(|| render(black_box(&scene), &camera, &noisy).unwrap())
    });
    let image = render(&scene, &camera, &noisy).unwrap();
    let locator = CubeLocator::from_cell(&cell).unwrap();
    let config = DetectorConfig::from_params(&cell.vision, locator.expected_top_area_px());
    let mut detector = Detector::new(config).unwrap();
    assert_eq!(detector.detect(&image, &[]).unwrap().len(), 3);
    c.bench_function("detect_3_colours_256x128", |b| {
        b.iter(|| detector.detect(black_box(&image), &[]).unwrap())
    });
}

criterion_group!(benches, bench_vision);
criterion_main!(benches);
