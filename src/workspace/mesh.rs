//! The boundary surface of a voxel set: closed, watertight, consistently oriented.
//!
//! Method (documented because CAD users will ask):
//! 1. **Well-composed repair.** A voxel set whose boundary is not a 2-manifold has
//!    "critical" 2×2 or 2×2×2 configurations: two voxels that touch only along an
//!    edge or only at a corner (or the complement). Each one is removed by adding the
//!    first empty voxel of the configuration (deterministic order), until none is left
//!    (Latecki's well-composed sets: their boundary is a manifold). The number of
//!    voxels added is reported; it is a small fraction on real workspaces.
//! 2. **Cuberille surface.** Every face between an occupied and an empty voxel becomes
//!    a quad (two triangles) wound counter-clockwise seen from outside; vertices sit on
//!    lattice corners and are shared, so every edge belongs to exactly two triangles.
//!    The enclosed volume is exactly (voxels after repair) × voxel volume.
//! 3. **Optional Taubin smoothing** (λ = 0.5, μ = −0.53) moves vertices only, so the
//!    topology — watertightness, orientation, genus — is unchanged; the volume shrinks
//!    by a fraction of a voxel layer.

use std::collections::HashMap;

use super::grid::VoxelGrid;
use crate::math::{Point3, Vector3};

/// An indexed triangle mesh in metres (world frame).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub vertices: Vec<Point3<f64>>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

/// What the surface extraction did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SurfaceStats {
    /// Occupied voxels given.
    pub voxels_in: usize,
    /// Voxels added by the well-composed repair.
    pub voxels_added: usize,
}

/// Topology and volume of a mesh, for tests and the command summary.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeshCheck {
    /// Vertices.
    pub vertices: usize,
    /// Distinct undirected edges.
    pub edges: usize,
    /// Triangles.
    pub triangles: usize,
    /// Edges used by a number of triangles other than two.
    pub bad_edges: usize,
    /// Edges whose two triangles traverse them in the same direction.
    pub misoriented_edges: usize,
    /// V − E + F.
    pub euler: i64,
    /// Signed enclosed volume (m³); positive for outward orientation.
    pub volume_m3: f64,
}

impl MeshCheck {
    /// Closed, every edge shared by exactly two triangles, consistently oriented, with
    /// positive volume.
    pub fn is_watertight(&self) -> bool {
        self.triangles > 0
            && self.bad_edges == 0
            && self.misoriented_edges == 0
            && self.volume_m3 > 0.0
    }
}

/// Checks a mesh's edges, orientation, Euler characteristic and volume.
pub fn check_mesh(mesh: &TriMesh) -> MeshCheck {
    // Directed edge counts keyed by (min, max) → (forward, backward).
    let mut edges: HashMap<(u32, u32), (u32, u32)> =
        HashMap::with_capacity(mesh.triangles.len() * 2);
    let mut volume = 0.0;
    for t in &mesh.triangles {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            let entry = edges.entry((a.min(b), a.max(b))).or_insert((0, 0));
            if a < b {
                entry.0 += 1;
            } else {
                entry.1 += 1;
            }
        }
        let [p0, p1, p2] = t.map(|i| mesh.vertices[i as usize].coords);
        volume += p0.dot(&p1.cross(&p2)) / 6.0;
    }
    let bad_edges = edges.values().filter(|(f, b)| f + b != 2).count();
    let misoriented_edges = edges
        .values()
        .filter(|(f, b)| f + b == 2 && *f != 1)
        .count();
    MeshCheck {
        vertices: mesh.vertices.len(),
        edges: edges.len(),
        triangles: mesh.triangles.len(),
        bad_edges,
        misoriented_edges,
        euler: mesh.vertices.len() as i64 - edges.len() as i64 + mesh.triangles.len() as i64,
        volume_m3: volume,
    }
}

/// Padded occupancy used during extraction: one empty layer around the grid.
struct Padded {
    n: [usize; 3],
    occ: Vec<bool>,
}

impl Padded {
    fn new(grid: &VoxelGrid, occupied: &[bool]) -> Self {
        let n = grid.dims.map(|d| d + 2);
        let mut occ = vec![false; n[0] * n[1] * n[2]];
        for k in 0..grid.dims[2] {
            for j in 0..grid.dims[1] {
                for i in 0..grid.dims[0] {
                    if occupied[grid.index(i, j, k)] {
                        occ[((k + 1) * n[1] + j + 1) * n[0] + i + 1] = true;
                    }
                }
            }
        }
        Self { n, occ }
    }

    #[inline]
    fn idx(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.n[1] + j) * self.n[0] + i
    }

    /// One pass over all 2×2×2 blocks; returns how many voxels were added.
    fn repair_pass(&mut self) -> usize {
        let mut added = 0;
        for k in 0..self.n[2] - 1 {
            for j in 0..self.n[1] - 1 {
                for i in 0..self.n[0] - 1 {
                    // Block corners, bit b = (dx, dy, dz) = (b & 1, b >> 1 & 1, b >> 2 & 1).
                    let at =
                        |b: usize| self.idx(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1));
                    let mut bits = 0u8;
                    for b in 0..8 {
                        if self.occ[at(b)] {
                            bits |= 1 << b;
                        }
                    }
                    if bits == 0 || bits == 0xff {
                        continue;
                    }
                    if let Some(fill) = critical_fill(bits) {
                        let idx = at(fill);
                        self.occ[idx] = true;
                        added += 1;
                    }
                }
            }
        }
        added
    }
}

/// If a 2×2×2 block pattern is critical, the corner to fill.
fn critical_fill(bits: u8) -> Option<usize> {
    let occ = |b: usize| bits & (1 << b) != 0;
    // The six faces of the block, each as its four corners in cyclic order.
    const FACES: [[usize; 4]; 6] = [
        [0, 1, 3, 2], // z = 0
        [4, 5, 7, 6], // z = 1
        [0, 1, 5, 4], // y = 0
        [2, 3, 7, 6], // y = 1
        [0, 2, 6, 4], // x = 0
        [1, 3, 7, 5], // x = 1
    ];
    for f in FACES {
        let o = f.map(occ);
        // Diagonal pair occupied, the other diagonal empty.
        if o[0] && o[2] && !o[1] && !o[3] {
            return Some(f[1]);
        }
        if o[1] && o[3] && !o[0] && !o[2] {
            return Some(f[0]);
        }
    }
    let count = bits.count_ones();
    for a in 0..4 {
        let b = 7 - a;
        if count == 2 && occ(a) && occ(b) {
            // Antipodal corners only: fill a corner next to `a`.
            return Some(a ^ 1);
        }
        if count == 6 && !occ(a) && !occ(b) {
            return Some(a);
        }
    }
    None
}

/// Builds the boundary mesh of the occupied voxels (`occupied[grid.index(i, j, k)]`).
/// `smoothing_iters` Taubin iterations follow (0 keeps the exact voxel surface).
pub fn boundary_mesh(
    grid: &VoxelGrid,
    occupied: &[bool],
    smoothing_iters: usize,
) -> (TriMesh, SurfaceStats) {
    assert_eq!(occupied.len(), grid.len(), "occupancy must match the grid");
    let mut pad = Padded::new(grid, occupied);
    let voxels_in = occupied.iter().filter(|&&o| o).count();
    let mut voxels_added = 0;
    loop {
        let added = pad.repair_pass();
        voxels_added += added;
        if added == 0 {
            break;
        }
    }
    let n = pad.n;
    // Lattice corner (ci, cj, ck) of the padded grid ↔ vertex id; corner c of padded
    // voxel c lies at world origin + (c − 1) · voxel.
    let lattice = [n[0] + 1, n[1] + 1, n[2] + 1];
    let mut vertex_id = vec![u32::MAX; lattice[0] * lattice[1] * lattice[2]];
    let mut mesh = TriMesh::default();
    let mut vertex = |mesh: &mut TriMesh, c: [usize; 3]| -> u32 {
        let li = (c[2] * lattice[1] + c[1]) * lattice[0] + c[0];
        if vertex_id[li] == u32::MAX {
            vertex_id[li] = mesh.vertices.len() as u32;
            mesh.vertices.push(
                grid.origin_m
                    + Vector3::new(c[0] as f64 - 1.0, c[1] as f64 - 1.0, c[2] as f64 - 1.0)
                        * grid.voxel_m,
            );
        }
        vertex_id[li]
    };
    for k in 1..n[2] - 1 {
        for j in 1..n[1] - 1 {
            for i in 1..n[0] - 1 {
                if !pad.occ[pad.idx(i, j, k)] {
                    continue;
                }
                for axis in 0..3 {
                    for positive in [false, true] {
                        let mut nb = [i, j, k];
                        if positive {
                            nb[axis] += 1;
                        } else {
                            nb[axis] -= 1;
                        }
                        if pad.occ[pad.idx(nb[0], nb[1], nb[2])] {
                            continue;
                        }
                        let quad = face_corners([i, j, k], axis, positive);
                        let ids = quad.map(|c| vertex(&mut mesh, c));
                        mesh.triangles.push([ids[0], ids[1], ids[2]]);
                        mesh.triangles.push([ids[0], ids[2], ids[3]]);
                    }
                }
            }
        }
    }
    if smoothing_iters > 0 {
        taubin_smooth(&mut mesh, smoothing_iters);
    }
    (
        mesh,
        SurfaceStats {
            voxels_in,
            voxels_added,
        },
    )
}

/// Lattice corners of the face of voxel `v` normal to `axis`, counter-clockwise seen
/// from the side the normal points to.
fn face_corners(v: [usize; 3], axis: usize, positive: bool) -> [[usize; 3]; 4] {
    let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut base = v;
    if positive {
        base[axis] += 1;
    }
    let corner = |du: usize, dw: usize| {
        let mut c = base;
        c[u] += du;
        c[w] += dw;
        c
    };
    // (u, w, axis) is right-handed, so u → w is counter-clockwise seen from +axis.
    if positive {
        [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)]
    } else {
        [corner(0, 0), corner(0, 1), corner(1, 1), corner(1, 0)]
    }
}

/// Taubin λ|μ smoothing with uniform weights; vertices move, topology stays.
fn taubin_smooth(mesh: &mut TriMesh, iters: usize) {
    let nv = mesh.vertices.len();
    let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for t in &mesh.triangles {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            nbrs[a as usize].push(b);
            nbrs[b as usize].push(a);
        }
    }
    for list in &mut nbrs {
        list.sort_unstable();
        list.dedup();
    }
    let mut next = mesh.vertices.clone();
    for _ in 0..iters {
        for factor in [0.5, -0.53] {
            for (v, list) in nbrs.iter().enumerate() {
                let mut avg = Vector3::zeros();
                for &n in list {
                    avg += mesh.vertices[n as usize].coords;
                }
                avg /= list.len() as f64;
                let p = mesh.vertices[v].coords;
                next[v] = Point3::from(p + (avg - p) * factor);
            }
            std::mem::swap(&mut mesh.vertices, &mut next);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> VoxelGrid {
        VoxelGrid {
            origin_m: Point3::origin(),
            voxel_m: 0.1,
            dims: [n, n, n],
        }
    }

    #[test]
    fn single_voxel_is_a_closed_cube() {
        let g = grid(1);
        let (m, s) = boundary_mesh(&g, &[true], 0);
        let c = check_mesh(&m);
        assert_eq!((c.vertices, c.edges, c.triangles), (8, 18, 12));
        assert_eq!(c.euler, 2);
        assert!(c.is_watertight(), "{c:?}");
        assert!((c.volume_m3 - 0.001).abs() < 1e-15);
        assert_eq!(s.voxels_added, 0);
    }

    #[test]
    fn edge_touching_voxels_are_repaired_into_a_manifold() {
        let g = grid(2);
        let mut occ = vec![false; 8];
        occ[g.index(0, 0, 0)] = true;
        occ[g.index(1, 1, 0)] = true;
        let (m, s) = boundary_mesh(&g, &occ, 0);
        let c = check_mesh(&m);
        assert!(c.is_watertight(), "{c:?}");
        assert_eq!(c.euler, 2);
        assert_eq!(s.voxels_added, 1);
        assert!((c.volume_m3 - 3.0 * 0.001).abs() < 1e-12);
    }

    #[test]
    fn corner_touching_voxels_are_repaired_into_a_manifold() {
        let g = grid(2);
        let mut occ = vec![false; 8];
        occ[g.index(0, 0, 0)] = true;
        occ[g.index(1, 1, 1)] = true;
        let (m, _) = boundary_mesh(&g, &occ, 0);
        let c = check_mesh(&m);
        assert!(c.is_watertight(), "{c:?}");
        assert_eq!(c.euler, 2);
    }

    #[test]
    fn hollow_shell_has_two_surfaces_and_smoothing_keeps_topology() {
        let n = 7;
        let g = grid(n);
        let mut occ = vec![false; g.len()];
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let inner = (2..5).contains(&i) && (2..5).contains(&j) && (2..5).contains(&k);
                    let outer = (1..6).contains(&i) && (1..6).contains(&j) && (1..6).contains(&k);
                    occ[g.index(i, j, k)] = outer && !inner;
                }
            }
        }
        let (m, s) = boundary_mesh(&g, &occ, 0);
        let c = check_mesh(&m);
        assert!(c.is_watertight(), "{c:?}");
        // Two spheres: χ = 4.
        assert_eq!(c.euler, 4);
        assert!((c.volume_m3 - (125.0 - 27.0) * 0.001).abs() < 1e-12);
        assert_eq!(s.voxels_added, 0);
        let (ms, _) = boundary_mesh(&g, &occ, 10);
        let cs = check_mesh(&ms);
        assert!(cs.is_watertight(), "{cs:?}");
        assert_eq!(cs.euler, 4);
        assert!(
            (cs.volume_m3 - c.volume_m3).abs() / c.volume_m3 < 0.25,
            "{} vs {}",
            cs.volume_m3,
            c.volume_m3
        );
    }

    #[test]
    fn random_voxel_sets_always_give_watertight_surfaces() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..30 {
            let g = grid(6);
            let occ: Vec<bool> = (0..g.len()).map(|_| rng.random_bool(0.4)).collect();
            let (m, s) = boundary_mesh(&g, &occ, 0);
            let c = check_mesh(&m);
            assert!(c.is_watertight(), "{c:?}");
            let vox = (s.voxels_in + s.voxels_added) as f64 * g.voxel_volume_m3();
            assert!((c.volume_m3 - vox).abs() < 1e-9, "{} vs {vox}", c.volume_m3);
        }
    }
}
