//! Vision benchmarks on the built-in cell's camera (256×128): render a frame with three
//! cubes near the stop point (alone, and with the robot's tool 15 cm over the stop
//! point, filling much of the frame), and detect all three colours in it.
//! Targets: render ≤ 5 ms (with or without the robot), detect ≤ 100 µs.
//!
//! And one frame of `simulate --video` at its default 640×360: the whole cell from the
//! video camera, the robot over the stop point, three cubes, the caption bar, without
//! GIF encoding. Target ≤ 20 ms on 2 cores.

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
    // The robot with its tool 15 cm over the stop point, tool down.
    let robot = celldesign::collision::CollisionModel::new(&cell).unwrap();
    let stop = cell.conveyor.stop_point_world();
    let world_from_tcp = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::from(stop.coords + nalgebra::Vector3::z() * 0.2),
        cell.targets.world_from_tcp_down,
    );
    let base_from_tcp = cell.robot.world_from_base.inverse() * world_from_tcp;
    let sols = celldesign::kinematics::ik_analytic_tcp(
        &cell.robot,
        &base_from_tcp,
        &cell.tool.flange_from_tcp,
        0.0,
    )
    .unwrap();
    let q = celldesign::kinematics::nearest_solution(
        &sols,
        &cell.robot.limits,
        &cell.targets.home,
        &[1.0; 6],
    )
    .unwrap()
    .q;
    let mut with_robot = scene.clone();
    with_robot.push_robot(&robot, &q);
    c.bench_function("render_256x128_aa4_robot", |b| {
        b.iter(|| render(black_box(&with_robot), &camera, &RenderOptions::default()).unwrap())
    });
    let video = celldesign::report::VideoRenderer::new(&cell, 640, 360).unwrap();
    let frame = celldesign::sim::SimFrame {
        time_s: 12.0,
        q,
        cubes: cubes
            .iter()
            .enumerate()
            .map(|(id, c)| celldesign::sim::CubeView {
                id,
                color: c.color,
                world_from_cube: c.world_from_part(),
                status: celldesign::sim::CubeStatus::OnBelt,
            })
            .collect(),
        produced: 3,
        sorted: 0,
        in_gripper: 0,
    };
    c.bench_function("video_frame_640x360", |b| {
        b.iter(|| video.render(black_box(&frame)).unwrap())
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
