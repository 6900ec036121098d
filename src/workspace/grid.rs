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

    /// Memory (MB) a workspace run over this grid needs: `per_voxel_bytes` of results per
    /// voxel, the occupancy and the mesher's padded grid and lattice index, plus
    /// `extra_bytes` that do not scale with the grid (the orientation list).
    pub fn estimate_memory_mb(&self, per_voxel_bytes: u64, extra_bytes: u64) -> u64 {
        (self.len() as u64)
            .saturating_mul(per_voxel_bytes + 1 + 1 + 4)
            .saturating_add(extra_bytes)
            / (1 << 20)
            + 16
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

impl VoxelGrid {
    /// The smallest grid on this grid's lattice (same voxel size, origin shifted by whole
    /// voxels) that covers both grids' boxes: two maps computed on it compare voxel by
    /// voxel, and this grid's voxel centres stay where they were.
    pub fn union_aligned(&self, other: &VoxelGrid) -> VoxelGrid {
        let v = self.voxel_m;
        let mut origin = self.origin_m;
        let mut dims = [0; 3];
        for a in 0..3 {
            let lo = self.origin_m[a].min(other.origin_m[a]);
            let hi = (self.origin_m[a] + self.dims[a] as f64 * v)
                .max(other.origin_m[a] + other.dims[a] as f64 * other.voxel_m);
            let shift = ((self.origin_m[a] - lo) / v - 1e-9).ceil().max(0.0);
            origin[a] = self.origin_m[a] - shift * v;
            dims[a] = (((hi - origin[a]) / v - 1e-9).ceil() as usize).max(1);
        }
        VoxelGrid {
            origin_m: origin,
            voxel_m: v,
            dims,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn union_keeps_the_lattice_and_covers_both() {
        let a = VoxelGrid {
            origin_m: Point3::new(-1.0, -1.0, 0.0),
            voxel_m: 0.1,
            dims: [20, 20, 10],
        };
        let b = VoxelGrid {
            origin_m: Point3::new(-0.55, -1.23, 0.0),
            voxel_m: 0.1,
            dims: [30, 5, 12],
        };
        let u = a.union_aligned(&b);
        // Same lattice: a's voxel centres are centres of u.
        let c = a.center(3, 4, 5);
        let [i, j, k] = u.voxel_of(&c).unwrap();
        assert!((u.center(i, j, k) - c).norm() < 1e-12);
        for g in [&a, &b] {
            for corner in [
                g.origin_m,
                g.origin_m
                    + Vector3::new(g.dims[0] as f64, g.dims[1] as f64, g.dims[2] as f64)
                        * g.voxel_m
                        * (1.0 - 1e-9),
            ] {
                assert!(u.voxel_of(&corner).is_some(), "{corner:?} outside {u:?}");
            }
        }
        assert_eq!(u.dims, [35, 23, 12]);
        assert_eq!(a.union_aligned(&a), a);
    }
}
