//! Prints every detection on a set of rendered frames, to compare detector versions.
use celldesign::math::Vector3;
use celldesign::model::PartColor;
use celldesign::vision::*;
use std::fmt::Write;

fn main() {
    print!("{}", digest());
}

/// One line per detection on 60 seeded frames.
pub fn digest() -> String {
    let mut out = String::new();
    let cell = celldesign::spec::default_cell();
    let stop = cell.conveyor.stop_point_world();
    let half_m = 0.5 * cell.producer.cube_size_m;
    let camera = PinholeCamera::from_camera(&cell.camera).unwrap();
    let locator = CubeLocator::from_cell(&cell).unwrap();
    let config = DetectorConfig::from_params(&cell.vision, locator.expected_top_area_px());
    let mut detector = Detector::new(config).unwrap();
    let mut seed = 1u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for frame in 0..60 {
        let n = 1 + frame % 5;
        let cubes: Vec<CubePose> = (0..n)
            .map(|k| CubePose {
                color: PartColor::ALL[(frame + k) % 3],
                center_world: stop + Vector3::new(0.4 * next() - 0.2, 0.5 * next() - 0.3, half_m),
                yaw_rad: 3.0 * next(),
            })
            .collect();
        let options = RenderOptions {
            noise_sigma: [0.0, 4.0, 8.0][frame % 3],
            brightness: [0.7, 1.0, 1.3][(frame / 3) % 3],
            seed: frame as u64,
            ..RenderOptions::default()
        };
        let image = render(&Scene::from_cell(&cell, &cubes), &camera, &options).unwrap();
        let colors: &[PartColor] = if frame % 7 == 3 {
            &[PartColor::Green]
        } else {
            &[]
        };
        for d in detector.detect(&image, colors).unwrap() {
            writeln!(
                out,
                "{frame} {:?} {:.12} {:.12} {} yaw {:.9}",
                d.color, d.centroid_px[0], d.centroid_px[1], d.area_px, d.yaw_rad
            )
            .unwrap();
        }
    }
    out
}
