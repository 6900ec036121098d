//! CPU-time measurement of the vision bench workload, robust to other processes on
//! the machine: `cargo run --release --example vision_cpu [detect|render] [frames]`
//! (e.g. `valgrind --tool=callgrind target/release/examples/vision_cpu detect 101`
//! minus a run with 1 frame gives load-independent instructions per frame).
//!
//! - detect: one thread, `N` frames; reports the min and median wall time per frame
//!   (the min is what an unloaded core does) and the thread's on-CPU time per frame from
//!   `/proc/thread-self/schedstat` (time the scheduler actually ran it).
//! - render: process CPU time (utime + stime from `/proc/self/stat`) per frame, with the
//!   default rayon pool and with one thread, plus min / median wall time.

use std::time::Instant;

use celldesign::model::PartColor;
use celldesign::vision::*;

fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

fn process_cpu_s() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name; utime and stime are fields 14, 15.
    let rest = s.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11).and_then(|x| x.parse().ok()).unwrap_or(0.0)
        + f.get(12).and_then(|x| x.parse().ok()).unwrap_or(0.0);
    ticks / 100.0
}

fn stats(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[0], v[v.len() / 2])
}

fn main() {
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
    let image = render(&scene, &camera, &noisy).unwrap();
    let locator = CubeLocator::from_cell(&cell).unwrap();
    let config = DetectorConfig::from_params(&cell.vision, locator.expected_top_area_px());
    let mut detector = Detector::new(config).unwrap();
    assert_eq!(detector.detect(&image, &[]).unwrap().len(), 3);

    let only = std::env::args().nth(1).unwrap_or_default();
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|a| a.parse().ok())
        .unwrap_or(if only == "render" { 1 } else { 20_000 });
    let mut wall = Vec::with_capacity(n);
    let cpu0 = thread_cpu_ns();
    for _ in 0..n {
        let t = Instant::now();
        std::hint::black_box(detector.detect(std::hint::black_box(&image), &[]).unwrap());
        wall.push(t.elapsed().as_secs_f64() * 1e6);
    }
    let cpu_us = (thread_cpu_ns() - cpu0) as f64 / 1e3 / n as f64;
    let (min, med) = stats(wall);
    println!("detect: min {min:.1} µs, median {med:.1} µs, thread CPU {cpu_us:.1} µs/frame");

    if only == "detect" {
        return;
    }
    for (label, threads) in [("render (all threads)", 0), ("render (1 thread)", 1)] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for (what, options) in [
            ("aa4", RenderOptions::default()),
            ("aa4+noise", noisy.clone()),
        ] {
            let m = 200;
            let mut wall = Vec::with_capacity(m);
            let cpu0 = process_cpu_s();
            pool.install(|| {
                for _ in 0..m {
                    let t = Instant::now();
                    std::hint::black_box(render(&scene, &camera, &options).unwrap());
                    wall.push(t.elapsed().as_secs_f64() * 1e3);
                }
            });
            let cpu_ms = (process_cpu_s() - cpu0) * 1e3 / m as f64;
            let (min, med) = stats(wall);
            println!(
                "{label} {what}: min {min:.2} ms, median {med:.2} ms, process CPU {cpu_ms:.2} ms/frame"
            );
        }
    }
}
