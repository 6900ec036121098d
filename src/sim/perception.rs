//! The controller's plug-in step: perception (camera → pick target). The IK is the
//! motion layer's ([`crate::motion::CellIk`]).

use crate::math::{Iso3, Point3, Vector3};
use crate::model::{Cell, HsvRange, PartColor, VisionParams};
use crate::vision::{
    CubeLocator, Detector, DetectorConfig, PartPose, PinholeCamera, RenderOptions, Scene,
    VisionError, render,
};

/// A cube as the simulation knows it, handed to perception to render from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubeState {
    /// Sequence number.
    pub id: usize,
    /// True colour.
    pub color: PartColor,
    /// Centre pose in the world.
    pub world_from_cube: Iso3,
}

/// What perception hands the controller: which bin, and where to grasp.
#[derive(Clone, Debug, PartialEq)]
pub struct PickTarget {
    /// The colour the detector saw (decides the bin).
    pub color: PartColor,
    /// Centre of the cube's top face in the world (m).
    pub top_world: Point3<f64>,
    /// Yaw of the cube about the world z axis, folded into (−π/4, π/4] (rad).
    pub yaw_rad: f64,
    /// The camera frame the target came from, when the perception renders one.
    pub frame: Option<image::RgbImage>,
}

/// The perception step: look at the stop point and choose the cube to pick.
pub trait Perception {
    /// `None` when nothing is detected.
    fn perceive(&mut self, cell: &Cell, cubes: &[CubeState]) -> Option<PickTarget>;
}

/// Folds a cube yaw into (−π/4, π/4]: a cube looks the same every quarter turn.
pub fn fold_quarter_turn(yaw_rad: f64) -> f64 {
    let q = std::f64::consts::FRAC_PI_2;
    let mut y = yaw_rad % q;
    if y > 0.5 * q {
        y -= q;
    } else if y <= -0.5 * q {
        y += q;
    }
    y
}

/// The cube's face that points up: its outward normal and an in-face axis, both in the
/// world frame (the cube's local axis nearest world z, and the next local axis).
pub fn top_face_axes(world_from_cube: &Iso3) -> (Vector3<f64>, Vector3<f64>) {
    let r = world_from_cube.rotation.to_rotation_matrix();
    let m = r.matrix();
    let mut best = (0, 0.0f64);
    for k in 0..3 {
        if m[(2, k)].abs() > best.1.abs() {
            best = (k, m[(2, k)]);
        }
    }
    let up = m.column(best.0).into_owned() * best.1.signum();
    let side = m.column((best.0 + 1) % 3).into_owned();
    (up, side)
}

/// OpenCV-scaled HSV (H 0–180, S, V 0–255) of an sRGB colour.
pub fn rgb_to_hsv_cv(rgb: [u8; 3]) -> (u8, u8, u8) {
    let [r, g, b] = rgb.map(f64::from);
    let v = r.max(g).max(b);
    let mn = r.min(g).min(b);
    let d = v - mn;
    let s = if v > 0.0 { 255.0 * d / v } else { 0.0 };
    let h_deg = if d == 0.0 {
        0.0
    } else if v == r {
        60.0 * (g - b) / d
    } else if v == g {
        120.0 + 60.0 * (b - r) / d
    } else {
        240.0 + 60.0 * (r - g) / d
    };
    let h_deg = if h_deg < 0.0 { h_deg + 360.0 } else { h_deg };
    (
        (h_deg / 2.0).round() as u8 % 180,
        s.round() as u8,
        v.round() as u8,
    )
}

/// The colour whose HSV range contains `rgb`, first in the cell's order.
pub fn classify_rgb(vision: &VisionParams, rgb: [u8; 3]) -> Option<PartColor> {
    let (h, s, v) = rgb_to_hsv_cv(rgb);
    vision
        .hsv
        .iter()
        .find(|(_, r): &&(PartColor, HsvRange)| r.contains(h, s, v))
        .map(|(c, _)| *c)
}

/// Perception from the simulation's own state: the cube nearest the pick point, its
/// colour classified by the cell's HSV ranges from its surface colour, exact position
/// and yaw. A reference for the camera pipeline, and the fallback when no camera is
/// configured.
#[derive(Clone, Debug, Default)]
pub struct TruthPerception;

impl Perception for TruthPerception {
    fn perceive(&mut self, cell: &Cell, cubes: &[CubeState]) -> Option<PickTarget> {
        let stop = cell.conveyor.stop_point_world();
        let half = 0.5 * cell.producer.cube_size_m;
        let view_m = 0.5 * cell.conveyor.width_m;
        let (cube, d) = cubes
            .iter()
            .map(|c| {
                let p = c.world_from_cube.translation.vector;
                (c, ((p.x - stop.x).powi(2) + (p.y - stop.y).powi(2)).sqrt())
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        if d > view_m {
            return None;
        }
        let color = classify_rgb(&cell.vision, cube.color.rgb())?;
        let (up, x_world) = top_face_axes(&cube.world_from_cube);
        let top = Point3::from(cube.world_from_cube.translation.vector + up * half);
        Some(PickTarget {
            color,
            top_world: top,
            yaw_rad: fold_quarter_turn(x_world.y.atan2(x_world.x)),
            frame: None,
        })
    }
}

/// The camera pipeline: render the camera's frame of the cell with the cubes near the
/// stop point, run the seed's detector, place the detections on the top-face plane and
/// select the cube nearest the pick point ([`crate::vision`]).
///
/// The cell's `[faults]` act here: pixel noise and exposure on the rendered frame, and
/// a calibration error between the camera that renders (the true one) and the camera
/// the locator back-projects with (the one perception believes in).
///
/// Cubes are rendered in their true pose, so a cube that leans or tipped over looks
/// as it lies; the locator still assumes a cube resting on a face (its top face in the
/// plane one edge above the belt), so such a cube's target is off and the grasp may
/// fail — the controller then rejects it ([`crate::sim::SimReport::rejected`]).
pub struct CameraPerception {
    camera: PinholeCamera,
    detector: Detector,
    locator: CubeLocator,
    options: RenderOptions,
    frames: u64,
}

impl CameraPerception {
    /// The pipeline for a cell's camera and vision parameters.
    /// Fails when part of the cell cannot be rendered (a mesh obstacle parry rejects),
    /// so frames are never silently drawn without it.
    pub fn new(cell: &Cell) -> Result<Self, VisionError> {
        if let Some(u) = Scene::from_cell(cell, &[]).unbuilt.first() {
            return Err(VisionError::UnrenderableItem {
                name: u.name.clone(),
                reason: u.reason.clone(),
            });
        }
        let camera = PinholeCamera::from_camera(&cell.camera)?;
        let f = &cell.faults;
        let mut believed = cell.clone();
        believed.camera.world_from_camera = cell.camera.world_from_camera * f.camera_error();
        let locator = CubeLocator::from_cell(&believed)?;
        let detector = Detector::new(DetectorConfig::from_params(
            &cell.vision,
            locator.expected_top_area_px(),
        ))?;
        Ok(Self {
            camera,
            detector,
            locator,
            options: RenderOptions {
                supersample: 2,
                noise_sigma: f.pixel_noise_sigma,
                brightness: f.exposure_scale,
                ..RenderOptions::default()
            },
            frames: 0,
        })
    }
}

impl Perception for CameraPerception {
    fn perceive(&mut self, cell: &Cell, cubes: &[CubeState]) -> Option<PickTarget> {
        let stop = cell.conveyor.stop_point_world();
        let view_m = cell.conveyor.length_m.min(1.0);
        let poses: Vec<PartPose> = cubes
            .iter()
            .filter(|c| (c.world_from_cube.translation.vector - stop.coords).norm() < view_m)
            .map(|c| PartPose {
                color: c.color,
                world_from_part: c.world_from_cube,
            })
            .collect();
        let scene = Scene::from_cell_with_parts(cell, &poses);
        self.options.seed = self.frames;
        self.frames += 1;
        // Cannot fail: the constructor checked that every cell item renders, and parts
        // are cuboids. A failure would surface as "nothing detected", counted as a
        // failed detection and retried, never as a silent pick.
        let image = render(&scene, &self.camera, &self.options).ok()?;
        let detections = self.detector.detect(&image, &PartColor::ALL).ok()?;
        let located = self.locator.locate_all(&detections);
        let chosen = self.locator.select(&located)?;
        let half = 0.5 * cell.producer.cube_size_m;
        Some(PickTarget {
            color: chosen.detection.color,
            top_world: chosen.center_world + Vector3::z() * half,
            yaw_rad: fold_quarter_turn(chosen.yaw_world_rad),
            frame: Some(image),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::default_cell;

    #[test]
    fn default_colours_classify_as_themselves() {
        let cell = default_cell();
        for c in PartColor::ALL {
            assert_eq!(classify_rgb(&cell.vision, c.rgb()), Some(c), "{c:?}");
        }
        assert_eq!(rgb_to_hsv_cv([255, 0, 0]), (0, 255, 255));
        assert_eq!(rgb_to_hsv_cv([0, 0, 255]), (120, 255, 255));
    }

    #[test]
    fn folding_keeps_a_quarter_turn() {
        let f = fold_quarter_turn(1.2);
        assert!((f - (1.2 - std::f64::consts::FRAC_PI_2)).abs() < 1e-12);
        assert!(fold_quarter_turn(0.3) == 0.3);
        assert!(fold_quarter_turn(-0.9) > -0.79);
    }
}
