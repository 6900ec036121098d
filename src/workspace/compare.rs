//! Comparing two reachability maps of the same grid: which voxels a layout change
//! loses, keeps and gains.

use super::grid::VoxelGrid;
use super::reach_map::ReachMap;
use crate::math::{Point3, Vector3};

/// What happened to a voxel between map A (before) and map B (after).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ReachClass {
    /// Reachable in A, not in B.
    Lost,
    /// Reachable in both.
    Kept,
    /// Reachable in B, not in A.
    Gained,
}

impl ReachClass {
    /// The three classes, in the order of [`ReachClass::index`].
    pub const ALL: [ReachClass; 3] = [ReachClass::Lost, ReachClass::Kept, ReachClass::Gained];

    /// 0 lost, 1 kept, 2 gained (the PLY `class` property).
    pub fn index(self) -> usize {
        self as usize
    }

    /// `lost`, `kept` or `gained`.
    pub fn label(self) -> &'static str {
        ["lost", "kept", "gained"][self.index()]
    }
}

/// The two maps' grids differ, so they cannot be compared voxel by voxel.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the maps have different grids ({a:?} vs {b:?}); compute both on one grid")]
pub struct GridMismatch {
    /// Grid of A.
    pub a: VoxelGrid,
    /// Grid of B.
    pub b: VoxelGrid,
}

/// Per-voxel classes of a comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct ReachComparison {
    /// The common grid.
    pub grid: VoxelGrid,
    /// `None` where neither map reaches, `grid.index` order.
    pub classes: Vec<Option<ReachClass>>,
    /// Voxels per class, [`ReachClass::index`] order.
    pub counts: [usize; 3],
}

impl ReachComparison {
    /// Classifies every voxel (reachable = reachability index above 0).
    pub fn new(a: &ReachMap, b: &ReachMap) -> Result<Self, GridMismatch> {
        if a.grid != b.grid {
            return Err(GridMismatch {
                a: a.grid.clone(),
                b: b.grid.clone(),
            });
        }
        let mut counts = [0; 3];
        let classes = a
            .voxels
            .iter()
            .zip(&b.voxels)
            .map(|(va, vb)| {
                let c = match (va.reach_index > 0.0, vb.reach_index > 0.0) {
                    (true, false) => Some(ReachClass::Lost),
                    (true, true) => Some(ReachClass::Kept),
                    (false, true) => Some(ReachClass::Gained),
                    (false, false) => None,
                };
                if let Some(c) = c {
                    counts[c.index()] += 1;
                }
                c
            })
            .collect();
        Ok(Self {
            grid: a.grid.clone(),
            classes,
            counts,
        })
    }

    /// Occupancy of one class.
    pub fn occupancy(&self, class: ReachClass) -> Vec<bool> {
        self.classes.iter().map(|c| *c == Some(class)).collect()
    }

    /// Volume of one class (m³).
    pub fn volume_m3(&self, class: ReachClass) -> f64 {
        self.counts[class.index()] as f64 * self.grid.voxel_volume_m3()
    }

    /// The centroid of the lost and gained voxels' centres (world, m), where the
    /// difference is; `None` when nothing changed.
    pub fn change_centroid(&self) -> Option<Point3<f64>> {
        let changed: Vec<Point3<f64>> = self
            .classes
            .iter()
            .enumerate()
            .filter(|(_, c)| matches!(c, Some(ReachClass::Lost | ReachClass::Gained)))
            .map(|(idx, _)| {
                let [i, j, k] = self.grid.coords(idx);
                self.grid.center(i, j, k)
            })
            .collect();
        if changed.is_empty() {
            return None;
        }
        let n = changed.len() as f64;
        let m = changed.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / n;
        Some(Point3::from(m))
    }
}

/// The reachability index of each named target in both maps: A's targets at A's
/// positions (world, m) in map `a`, B's at B's in map `b`, names in A's order then B's
/// new ones; `None` where a cell has no such target or it lies outside the grid.
pub fn target_indices(
    a: &ReachMap,
    targets_a: &[(String, Point3<f64>)],
    b: &ReachMap,
    targets_b: &[(String, Point3<f64>)],
) -> Vec<(String, Option<f32>, Option<f32>)> {
    let mut names: Vec<String> = targets_a.iter().map(|t| t.0.clone()).collect();
    for (n, _) in targets_b {
        if !names.contains(n) {
            names.push(n.clone());
        }
    }
    let index = |map: &ReachMap, list: &[(String, Point3<f64>)], n: &str| {
        list.iter()
            .find(|t| t.0 == n)
            .and_then(|t| map.at(&t.1))
            .map(|v| v.reach_index)
    };
    names
        .iter()
        .map(|n| (n.clone(), index(a, targets_a, n), index(b, targets_b, n)))
        .collect()
}
