//! Where in a bin each release goes: a pattern of cube-sized cells over the bin's inner
//! floor, the same for the simulation's controller and for `verify`'s capacity.

use std::collections::BTreeMap;

use crate::math::Vector3;

/// Per bin id, release offsets in the bin's frame (m, relative to its drop point), in
/// the order the controller takes them: the cells of [`drop_offset_m`]'s pattern that a
/// layout's certified moves reach.
pub type BinCells = BTreeMap<String, Vec<Vector3<f64>>>;

/// How many releases one round of [`drop_offset_m`]'s pattern takes: the `n × n`
/// grid, then the `(n − 1) × (n − 1)` staggered layer over its gaps.
pub fn drop_pattern_len(inner_size_m: [f64; 2], cube_size_m: f64) -> usize {
    let (nx, ny) = drop_grid(inner_size_m, cube_size_m);
    nx * ny + nx.saturating_sub(1) * ny.saturating_sub(1)
}

/// Cells of the release grid along x and y: cube-sized cells with ≥ 20 % gaps.
pub fn drop_grid(inner_size_m: [f64; 2], cube_size_m: f64) -> (usize, usize) {
    let n_of = |w: f64| ((w / (1.2 * cube_size_m)).floor() as usize).max(1);
    (n_of(inner_size_m[0]), n_of(inner_size_m[1]))
}

/// Where the `k`-th cube released over a bin goes, relative to the bin's drop point
/// in the bin frame (m): first the cells of an `n × n` grid that fills the bin's inner
/// floor with cube-sized cells and ≥ 20 % gaps, then the `(n − 1) × (n − 1)` points
/// midway between them (a staggered layer: each cube lands across the cubes below,
/// where it would otherwise stand square on one), each visited with a stride coprime
/// to its size so consecutive releases land apart; then the pattern repeats.
///
/// A 3×3 pattern filled its nine cells after nine cubes and the tenth landed on a
/// cube. With the square grid alone a 300 s run (29 cubes into one bin) built columns
/// five cubes high against the bin's wall, and a cube falling onto one bounced over
/// the wall (vacuum, seed 2).
pub fn drop_offset_m(inner_size_m: [f64; 2], cube_size_m: f64, k: usize) -> Vector3<f64> {
    let clear_m = 0.01;
    let usable = |w: f64| (w - cube_size_m - 2.0 * clear_m).max(0.0);
    let (nx, ny) = drop_grid(inner_size_m, cube_size_m);
    let at = |i: f64, n: usize, w: f64| {
        if n == 1 {
            0.0
        } else {
            -0.5 * usable(w) + usable(w) * i / (n - 1) as f64
        }
    };
    let visit = |k: usize, cells: usize| {
        let stride = (1..=cells)
            .rev()
            .find(|s| *s <= cells / 2 + 1 && gcd(*s, cells) == 1)
            .unwrap_or(1);
        (k * stride) % cells
    };
    let square = nx * ny;
    let k = k % drop_pattern_len(inner_size_m, cube_size_m);
    let (fx, fy) = if k < square {
        let c = visit(k, square);
        ((c % nx) as f64, (c / nx) as f64)
    } else {
        let (mx, my) = (nx - 1, ny - 1);
        let c = visit(k - square, mx * my);
        ((c % mx) as f64 + 0.5, (c / mx) as f64 + 0.5)
    };
    Vector3::new(
        at(fx, nx, inner_size_m[0]),
        at(fy, ny, inner_size_m[1]),
        0.0,
    )
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn releases_fill_a_bin_grid_before_reusing_a_cell() {
        // 0.3 m bin, 60 mm cubes: a 4 × 4 grid, 73.3 mm pitch, cells inside the walls.
        let offsets: Vec<Vector3<f64>> = (0..16)
            .map(|k| drop_offset_m([0.3, 0.3], 0.06, k))
            .collect();
        for (a, p) in offsets.iter().enumerate() {
            assert!(p.x.abs() + 0.03 <= 0.15 - 0.01 + 1e-12, "{p}");
            assert!(p.y.abs() + 0.03 <= 0.15 - 0.01 + 1e-12, "{p}");
            for q in &offsets[a + 1..] {
                assert!((p - q).norm() > 0.072, "cells {p} and {q} overlap");
            }
        }
        // Then the staggered layer: 3 × 3 points midway between the grid's cells.
        assert_eq!(drop_pattern_len([0.3, 0.3], 0.06), 25);
        let staggered: Vec<Vector3<f64>> = (16..25)
            .map(|k| drop_offset_m([0.3, 0.3], 0.06, k))
            .collect();
        for (a, p) in staggered.iter().enumerate() {
            let nearest = offsets
                .iter()
                .map(|q| (p - q).norm())
                .fold(f64::MAX, f64::min);
            assert!(
                (nearest - 0.11 / 3.0 * 2f64.sqrt()).abs() < 1e-9,
                "{p}: {nearest}"
            );
            for q in &staggered[a + 1..] {
                assert!((p - q).norm() > 0.072, "points {p} and {q} overlap");
            }
        }
        assert_eq!(drop_offset_m([0.3, 0.3], 0.06, 25), offsets[0]);
        // Consecutive releases are not neighbours.
        assert!((offsets[1] - offsets[0]).norm() > 0.1);
        assert_eq!(drop_offset_m([0.05, 0.05], 0.06, 3), Vector3::zeros());
    }
}
