//! A regular voxel grid over the robot's reach, in the world frame.

use crate::math::{Point3, Vector3};

/// Axis-aligned voxel grid: voxel `(i, j, k)` has its centre at
/// `origin + (i + ½, j + ½, k + ½) · voxel_m`.
#[derive(Clone, Debug, PartialEq)]
pub struct VoxelGrid {
    /// Minimum corner of voxel (0, 0, 0) in the world (m).
    pub origin_m: Point3<f64>,
    /// Edge length of a voxel (m).
    pub voxel_m: f64,
    /// Number of voxels along x, y, z.
    pub dims: [usize; 3],
}

impl VoxelGrid {
    /// The grid of cubes of edge `voxel_m` that covers the box `[min, max]`.
    pub fn covering(min_m: Point3<f64>, max_m: Point3<f64>, voxel_m: f64) -> Self {
        let ext: Vector3<f64> = max_m - min_m;
        let dims = [0, 1, 2].map(|a| ((ext[a] / voxel_m).ceil() as usize).max(1));
        Self {
            origin_m: min_m,
            voxel_m,
            dims,
        }
    }

    /// Total number of voxels.
    pub fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// `true` for a grid without voxels.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Linear index of `(i, j, k)`; x fastest.
    #[inline]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.dims[1] + j) * self.dims[0] + i
    }

    /// `(i, j, k)` of a linear index.
    #[inline]
    pub fn coords(&self, idx: usize) -> [usize; 3] {
        let i = idx % self.dims[0];
        let j = (idx / self.dims[0]) % self.dims[1];
        let k = idx / (self.dims[0] * self.dims[1]);
        [i, j, k]
    }

    /// Centre of voxel `(i, j, k)` (m, world).
    #[inline]
    pub fn center(&self, i: usize, j: usize, k: usize) -> Point3<f64> {
        self.origin_m + Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * self.voxel_m
    }

    /// The voxel that contains a point, if inside the grid.
    pub fn voxel_of(&self, p: &Point3<f64>) -> Option<[usize; 3]> {
        let rel = (p - self.origin_m) / self.voxel_m;
        let mut out = [0; 3];
        for a in 0..3 {
            let f = rel[a].floor();
            if !(f >= 0.0 && (f as usize) < self.dims[a]) {
                return None;
            }
            out[a] = f as usize;
        }
        Some(out)
    }

    /// Volume of one voxel (m³).
    pub fn voxel_volume_m3(&self) -> f64 {
        self.voxel_m.powi(3)
    }
}
