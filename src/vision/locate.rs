//! From detections to cube positions on the belt, and the choice of the cube to pick.
//!
//! The camera sees a cube's top face, so the centroid's ray is intersected with the
//! plane of the top faces (belt surface raised by one cube edge) — the seed's
//! "pyramid view" correction done exactly — and the centre is half an edge below,
//! along the belt normal.

use crate::math::{Point3, Vector3};
use crate::model::Cell;

use super::{Detection, PinholeCamera, VisionError, fold_yaw_rad};

/// Maps image detections to the world for one camera and belt.
#[derive(Clone, Debug, PartialEq)]
pub struct CubeLocator {
    /// The camera.
    pub camera: PinholeCamera,
    /// A point of the belt's top surface (world).
    pub belt_point_world: Point3<f64>,
    /// Unit normal of the belt surface, pointing up (world).
    pub belt_normal_world: Vector3<f64>,
    /// Cube edge length (m).
    pub cube_size_m: f64,
    /// Centre of a cube resting at the pick point (world): what selection aims for.
    pub pick_center_world: Point3<f64>,
}

/// A detection placed in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocatedCube {
    /// What the detector saw.
    pub detection: Detection,
    /// Centre of the cube in the world (m).
    pub center_world: Point3<f64>,
    /// Yaw about the belt normal, as the angle of a cube edge from the world x axis
    /// (rad), folded to [−π/4, π/4).
    pub yaw_world_rad: f64,
}

impl CubeLocator {
    /// The locator for a cell's camera, conveyor and cube size. The pick point is the
    /// stop point on the belt centre line.
    pub fn from_cell(cell: &Cell) -> Result<Self, VisionError> {
        let camera = PinholeCamera::from_camera(&cell.camera)?;
        let conv = &cell.conveyor;
        let belt_normal_world = conv.world_from_conveyor * Vector3::z();
        let s_m = cell.producer.cube_size_m;
        let pick_center_world = conv.stop_point_world() + belt_normal_world * (0.5 * s_m);
        let locator = Self {
            camera,
            belt_point_world: conv.world_from_conveyor * Point3::origin(),
            belt_normal_world,
            cube_size_m: s_m,
            pick_center_world,
        };
        locator.check_visible()?;
        Ok(locator)
    }

    fn check_visible(&self) -> Result<(), VisionError> {
        let top = self.pick_center_world + self.belt_normal_world * (0.5 * self.cube_size_m);
        let p_camera = self.camera.world_from_camera.inverse_transform_point(&top);
        if p_camera.z <= 0.0 {
            return Err(VisionError::PlaneNotVisible { top_z_m: top.z });
        }
        Ok(())
    }

    fn top_plane_point_world(&self) -> Point3<f64> {
        self.belt_point_world + self.belt_normal_world * self.cube_size_m
    }

    /// Expected area (px²) of the top face of an unrotated cube resting at the pick
    /// point: the projected square's polygon area.
    pub fn expected_top_area_px(&self) -> f64 {
        let n = self.belt_normal_world;
        // Two unit vectors spanning the belt plane.
        let e1 = (Vector3::x() - n * n.x)
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::y);
        let e2 = n.cross(&e1);
        let top = self.pick_center_world + n * (0.5 * self.cube_size_m);
        let h = 0.5 * self.cube_size_m;
        let corners: Vec<[f64; 2]> = [(-h, -h), (h, -h), (h, h), (-h, h)]
            .iter()
            .filter_map(|&(a, b)| self.camera.project(&(top + e1 * a + e2 * b)))
            .collect();
        if corners.len() < 4 {
            return 0.0;
        }
        let mut twice = 0.0;
        for k in 0..4 {
            let (p, q) = (corners[k], corners[(k + 1) % 4]);
            twice += p[0] * q[1] - q[0] * p[1];
        }
        0.5 * twice.abs()
    }

    /// The detection's cube in the world; `None` when its ray misses the top-face plane.
    pub fn locate(&self, detection: &Detection) -> Option<LocatedCube> {
        let [u, v] = detection.centroid_px;
        let plane = self.top_plane_point_world();
        let n = self.belt_normal_world;
        let top = self.camera.intersect_plane(u, v, &plane, &n)?;
        // A second image point one pixel along the edge direction gives the edge's
        // direction on the plane.
        let (sy, cy) = detection.yaw_rad.sin_cos();
        let along = self.camera.intersect_plane(u + cy, v + sy, &plane, &n)?;
        let d = along - top;
        Some(LocatedCube {
            detection: *detection,
            center_world: top - n * (0.5 * self.cube_size_m),
            yaw_world_rad: fold_yaw_rad(d.y.atan2(d.x)),
        })
    }

    /// Every detection placed in the world (those whose ray misses are dropped).
    pub fn locate_all(&self, detections: &[Detection]) -> Vec<LocatedCube> {
        detections.iter().filter_map(|d| self.locate(d)).collect()
    }

    /// The cube to pick: the one nearest the pick point in the world.
    pub fn select<'a>(&self, cubes: &'a [LocatedCube]) -> Option<&'a LocatedCube> {
        cubes.iter().min_by(|a, b| {
            let da = (a.center_world - self.pick_center_world).norm();
            let db = (b.center_world - self.pick_center_world).norm();
            da.total_cmp(&db)
        })
    }
}
