//! Pinhole intrinsics, projection and pixel rays.
//!
//! Conventions, used by the renderer and the detector alike:
//! - The optical frame (`camera`) has z along the view direction, x to the image
//!   right and y to the image bottom (OpenCV).
//! - Image coordinates `(u_px, v_px)` are *pixel-edge* coordinates: the top-left
//!   corner of the image is `(0, 0)`, pixel `(i, j)` covers `[i, i+1) × [j, j+1)` and
//!   its centre is `(i + 0.5, j + 0.5)`. Centroids reported by the detector are in
//!   these coordinates.
//! - `fx = fy = (width / 2) / tan(hfov / 2)` and the principal point is the image
//!   centre `(width / 2, height / 2)`; there is no skew and no lens distortion.

use crate::math::{Iso3, Point3, Vector3};
use crate::model::Camera;

use super::VisionError;

/// An ideal pinhole camera: pose plus intrinsics.
#[derive(Clone, Debug, PartialEq)]
pub struct PinholeCamera {
    /// Optical frame in the world.
    pub world_from_camera: Iso3,
    /// Image width (px).
    pub width_px: u32,
    /// Image height (px).
    pub height_px: u32,
    /// Focal length (px), equal in x and y.
    pub focal_px: f64,
    /// Principal point x (px, pixel-edge coordinates).
    pub cx_px: f64,
    /// Principal point y (px, pixel-edge coordinates).
    pub cy_px: f64,
}

/// A ray in the world frame: `p(t) = origin + t · dir`, `dir` a unit vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldRay {
    /// Start point (the camera centre).
    pub origin_world: Point3<f64>,
    /// Unit direction.
    pub dir_world: Vector3<f64>,
}

impl PinholeCamera {
    /// The pinhole model of a cell camera.
    pub fn from_camera(camera: &Camera) -> Result<Self, VisionError> {
        Self::new(
            camera.world_from_camera,
            camera.width_px,
            camera.height_px,
            camera.hfov_rad,
        )
    }

    /// A camera of the given size and horizontal field of view (rad, in (0, π)).
    pub fn new(
        world_from_camera: Iso3,
        width_px: u32,
        height_px: u32,
        hfov_rad: f64,
    ) -> Result<Self, VisionError> {
        if width_px == 0 || height_px == 0 {
            return Err(VisionError::BadImageSize {
                width_px,
                height_px,
            });
        }
        if !(hfov_rad > 0.0 && hfov_rad < std::f64::consts::PI) {
            return Err(VisionError::BadFov { hfov_rad });
        }
        Ok(Self {
            world_from_camera,
            width_px,
            height_px,
            focal_px: 0.5 * width_px as f64 / (0.5 * hfov_rad).tan(),
            cx_px: 0.5 * width_px as f64,
            cy_px: 0.5 * height_px as f64,
        })
    }

    /// Projects a point in the camera frame; `None` when it is not in front (z ≤ 0).
    #[inline]
    pub fn project_camera(&self, p_camera: &Point3<f64>) -> Option<[f64; 2]> {
        if p_camera.z <= 1e-12 {
            return None;
        }
        Some([
            self.cx_px + self.focal_px * p_camera.x / p_camera.z,
            self.cy_px + self.focal_px * p_camera.y / p_camera.z,
        ])
    }

    /// Projects a world point to pixel-edge coordinates `[u_px, v_px]`; `None` when it is
    /// behind the camera. The result may lie outside the image.
    #[inline]
    pub fn project(&self, p_world: &Point3<f64>) -> Option<[f64; 2]> {
        self.project_camera(&(self.world_from_camera.inverse_transform_point(p_world)))
    }

    /// Unnormalised direction of the ray through `(u_px, v_px)` in the camera frame
    /// (z component 1).
    #[inline]
    pub fn dir_camera(&self, u_px: f64, v_px: f64) -> Vector3<f64> {
        Vector3::new(
            (u_px - self.cx_px) / self.focal_px,
            (v_px - self.cy_px) / self.focal_px,
            1.0,
        )
    }

    /// The world ray through the image point `(u_px, v_px)`.
    #[inline]
    pub fn ray(&self, u_px: f64, v_px: f64) -> WorldRay {
        let dir_world = (self.world_from_camera * self.dir_camera(u_px, v_px)).normalize();
        WorldRay {
            origin_world: Point3::from(self.world_from_camera.translation.vector),
            dir_world,
        }
    }

    /// Where the ray through `(u_px, v_px)` meets the plane through `p_plane_world` with
    /// normal `n_world`; `None` when the ray is parallel to it or the plane is behind.
    pub fn intersect_plane(
        &self,
        u_px: f64,
        v_px: f64,
        p_plane_world: &Point3<f64>,
        n_world: &Vector3<f64>,
    ) -> Option<Point3<f64>> {
        let ray = self.ray(u_px, v_px);
        let denom = ray.dir_world.dot(n_world);
        if denom.abs() < 1e-12 {
            return None;
        }
        let t_m = (p_plane_world - ray.origin_world).dot(n_world) / denom;
        (t_m > 0.0).then(|| ray.origin_world + ray.dir_world * t_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::iso_from_xyz_rpy;

    fn down_camera() -> PinholeCamera {
        let world_from_camera =
            iso_from_xyz_rpy([0.2, -0.1, 1.5], [std::f64::consts::PI, 0.0, 0.3]);
        PinholeCamera::new(world_from_camera, 256, 128, 60f64.to_radians()).unwrap()
    }

    #[test]
    fn intrinsics_follow_the_documented_formula() {
        let cam = down_camera();
        let f = 128.0 / (30f64.to_radians()).tan();
        assert!((cam.focal_px - f).abs() < 1e-12);
        assert_eq!((cam.cx_px, cam.cy_px), (128.0, 64.0));
        // The optical axis hits the principal point.
        let p = cam.world_from_camera * Point3::new(0.0, 0.0, 2.0);
        let uv = cam.project(&p).unwrap();
        assert!((uv[0] - 128.0).abs() < 1e-9 && (uv[1] - 64.0).abs() < 1e-9);
        // The image's right edge is at half the horizontal FOV.
        let edge = cam.world_from_camera * Point3::new((30f64.to_radians()).tan(), 0.0, 1.0);
        assert!((cam.project(&edge).unwrap()[0] - 256.0).abs() < 1e-9);
    }

    #[test]
    fn ray_then_plane_inverts_projection() {
        let cam = down_camera();
        let p = Point3::new(0.31, -0.05, 0.83);
        let uv = cam.project(&p).unwrap();
        let back = cam
            .intersect_plane(uv[0], uv[1], &Point3::new(0.0, 0.0, 0.83), &Vector3::z())
            .unwrap();
        assert!((back - p).norm() < 1e-12, "{back} vs {p}");
        assert!(
            cam.project(&(cam.world_from_camera * Point3::new(0.0, 0.0, -1.0)))
                .is_none()
        );
    }

    #[test]
    fn bad_sizes_are_rejected() {
        assert!(matches!(
            PinholeCamera::new(Iso3::identity(), 0, 10, 1.0),
            Err(VisionError::BadImageSize { .. })
        ));
        assert!(matches!(
            PinholeCamera::new(Iso3::identity(), 10, 10, 4.0),
            Err(VisionError::BadFov { .. })
        ));
    }
}
