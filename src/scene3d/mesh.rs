//! Triangle meshes of the primitives the scene is made of: boxes, cylinders, capsules,
//! spheres, cones and STL triangles, with per-vertex normals, in their own frame (m).

use std::f64::consts::{PI, TAU};

use crate::math::{Iso3, Point3, Vector3};

/// Segments around a cylinder or capsule.
pub const ROUND_SEGMENTS: usize = 24;
/// Latitude bands of each hemispherical capsule cap (and half of a sphere's).
pub const CAP_BANDS: usize = 6;

/// An indexed triangle mesh with one normal (and optionally one colour) per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions (m).
    pub positions: Vec<Point3<f64>>,
    /// Unit normals, one per vertex.
    pub normals: Vec<Vector3<f64>>,
    /// Linear RGB colours in [0, 1], one per vertex, or empty.
    pub colors: Vec<[f32; 3]>,
    /// Counter-clockwise triangles (seen from outside), as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Whether the mesh has no triangle.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    fn vertex(&mut self, p: Point3<f64>, n: Vector3<f64>) -> u32 {
        self.positions.push(p);
        self.normals.push(n);
        (self.positions.len() - 1) as u32
    }

    /// Adds a triangle unless it has no area (the poles of a capsule's caps).
    fn triangle(&mut self, t: [u32; 3]) {
        let [a, b, c] = t.map(|i| self.positions[i as usize]);
        if (b - a).cross(&(c - a)).norm_squared() > 1e-24 {
            self.triangles.push(t);
        }
    }

    /// Appends `other`, moved by `self_from_other`.
    pub fn append(&mut self, other: &TriMesh, self_from_other: &Iso3) {
        let base = self.positions.len() as u32;
        self.positions
            .extend(other.positions.iter().map(|p| self_from_other * p));
        self.normals
            .extend(other.normals.iter().map(|n| self_from_other * n));
        self.colors.extend_from_slice(&other.colors);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }

    /// A box centred on the origin with half extents `h` (m): 24 vertices, flat faces.
    pub fn cuboid(h: &Vector3<f64>) -> Self {
        let mut m = Self::default();
        for axis in 0..3 {
            for sign in [1.0, -1.0] {
                let mut n = Vector3::zeros();
                n[axis] = sign;
                // Two tangents u × v = n.
                let (ua, va) = ((axis + 1) % 3, (axis + 2) % 3);
                let mut u = Vector3::zeros();
                let mut v = Vector3::zeros();
                u[ua] = 1.0;
                v[va] = sign;
                let c = n.component_mul(h);
                let (du, dv) = (u.component_mul(h), v.component_mul(h));
                let k = m.vertex(Point3::from(c - du - dv), n);
                m.vertex(Point3::from(c + du - dv), n);
                m.vertex(Point3::from(c + du + dv), n);
                m.vertex(Point3::from(c - du + dv), n);
                m.triangles.push([k, k + 1, k + 2]);
                m.triangles.push([k, k + 2, k + 3]);
            }
        }
        m
    }

    /// A cylinder on the z axis from `z0_m` to `z1_m` (m), radius `radius_m`, closed by
    /// two flat caps.
    pub fn cylinder_z(radius_m: f64, z0_m: f64, z1_m: f64) -> Self {
        let mut m = Self::default();
        let n = ROUND_SEGMENTS;
        let ring = |k: usize| {
            let a = TAU * k as f64 / n as f64;
            Vector3::new(a.cos(), a.sin(), 0.0)
        };
        let side = m.positions.len() as u32;
        for k in 0..=n {
            let r = ring(k);
            m.vertex(Point3::new(radius_m * r.x, radius_m * r.y, z0_m), r);
            m.vertex(Point3::new(radius_m * r.x, radius_m * r.y, z1_m), r);
        }
        for k in 0..n as u32 {
            let (a, b) = (side + 2 * k, side + 2 * k + 2);
            m.triangles.push([a, b, b + 1]);
            m.triangles.push([a, b + 1, a + 1]);
        }
        for (z, up) in [(z0_m, -1.0), (z1_m, 1.0)] {
            let nz = Vector3::new(0.0, 0.0, up);
            let c = m.vertex(Point3::new(0.0, 0.0, z), nz);
            for k in 0..=n {
                let r = ring(k);
                m.vertex(Point3::new(radius_m * r.x, radius_m * r.y, z), nz);
            }
            for k in 0..n as u32 {
                let (a, b) = (c + 1 + k, c + 2 + k);
                if up > 0.0 {
                    m.triangles.push([c, a, b]);
                } else {
                    m.triangles.push([c, b, a]);
                }
            }
        }
        m
    }

    /// A cylinder on the z axis centred on the origin, half height `half_height_m`.
    pub fn cylinder_centered(radius_m: f64, half_height_m: f64) -> Self {
        Self::cylinder_z(radius_m, -half_height_m, half_height_m)
    }

    /// A capsule around the segment `a`–`b` (m) of radius `radius_m`: a tube and two
    /// hemispheres, smooth normals. A zero-length segment gives a sphere.
    pub fn capsule(a: &Point3<f64>, b: &Point3<f64>, radius_m: f64) -> Self {
        let axis = b - a;
        let len_m = axis.norm();
        let z = if len_m > 1e-12 {
            axis / len_m
        } else {
            Vector3::z()
        };
        let reference = if z.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let x = (reference - z * z.dot(&reference)).normalize();
        let y = z.cross(&x);
        let n = ROUND_SEGMENTS;
        // Rings from the bottom pole (latitude −π/2 at a) to the top pole (b).
        let mut rings: Vec<(f64, f64)> = Vec::new(); // (latitude, centre offset along z)
        for i in 0..=CAP_BANDS {
            rings.push((-0.5 * PI + 0.5 * PI * i as f64 / CAP_BANDS as f64, 0.0));
        }
        for i in 0..=CAP_BANDS {
            rings.push((0.5 * PI * i as f64 / CAP_BANDS as f64, len_m));
        }
        let mut m = Self::default();
        for &(lat, off) in &rings {
            let (s, c) = lat.sin_cos();
            for k in 0..=n {
                let lon = TAU * k as f64 / n as f64;
                let nrm = x * (c * lon.cos()) + y * (c * lon.sin()) + z * s;
                m.vertex(a + z * off + nrm * radius_m, nrm);
            }
        }
        let w = (n + 1) as u32;
        for r in 0..rings.len() as u32 - 1 {
            for k in 0..n as u32 {
                let (p, q) = (r * w + k, (r + 1) * w + k);
                m.triangle([p, p + 1, q + 1]);
                m.triangle([p, q + 1, q]);
            }
        }
        m
    }

    /// A sphere of radius `radius_m` centred on the origin.
    pub fn sphere(radius_m: f64) -> Self {
        Self::capsule(&Point3::origin(), &Point3::origin(), radius_m)
    }

    /// A cone on the z axis: base disc of radius `radius_m` at `z = 0`, apex at
    /// `z = height_m`.
    pub fn cone_z(radius_m: f64, height_m: f64) -> Self {
        let mut m = Self::default();
        let n = ROUND_SEGMENTS;
        let slope = radius_m / height_m;
        for k in 0..n {
            let (a0, a1) = (TAU * k as f64 / n as f64, TAU * (k + 1) as f64 / n as f64);
            let am = 0.5 * (a0 + a1);
            let nrm = |a: f64| Vector3::new(a.cos(), a.sin(), slope).normalize();
            let p0 = m.vertex(
                Point3::new(radius_m * a0.cos(), radius_m * a0.sin(), 0.0),
                nrm(a0),
            );
            let p1 = m.vertex(
                Point3::new(radius_m * a1.cos(), radius_m * a1.sin(), 0.0),
                nrm(a1),
            );
            let apex = m.vertex(Point3::new(0.0, 0.0, height_m), nrm(am));
            m.triangles.push([p0, p1, apex]);
        }
        let down = -Vector3::z();
        let c = m.vertex(Point3::origin(), down);
        for k in 0..=n {
            let a = TAU * k as f64 / n as f64;
            m.vertex(
                Point3::new(radius_m * a.cos(), radius_m * a.sin(), 0.0),
                down,
            );
        }
        for k in 0..n as u32 {
            m.triangles.push([c, c + 2 + k, c + 1 + k]);
        }
        m
    }

    /// Triangles as read from an STL file: flat shaded (three vertices per triangle,
    /// each with its face normal). Degenerate triangles are skipped.
    pub fn flat(vertices_m: &[Point3<f64>], triangles: &[[u32; 3]]) -> Self {
        let mut m = Self::default();
        for t in triangles {
            let [a, b, c] = t.map(|i| vertices_m.get(i as usize).copied());
            let (Some(a), Some(b), Some(c)) = (a, b, c) else {
                continue;
            };
            let n = (b - a).cross(&(c - a));
            let norm = n.norm();
            if !(norm > 0.0 && norm.is_finite()) {
                continue;
            }
            let n = n / norm;
            let k = m.vertex(a, n);
            m.vertex(b, n);
            m.vertex(c, n);
            m.triangles.push([k, k + 1, k + 2]);
        }
        m
    }
}

/// Line segments (glTF mode `LINES`): a wireframe such as the camera's view frustum.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LineMesh {
    /// Vertex positions (m).
    pub positions: Vec<Point3<f64>>,
    /// Segments as vertex index pairs.
    pub segments: Vec<[u32; 2]>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Volume by the divergence theorem, and whether every normal points out of the
    /// triangle's side (the winding is outward).
    fn volume_and_outward(m: &TriMesh) -> (f64, bool) {
        let mut vol = 0.0;
        let mut outward = true;
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions[i as usize].coords);
            vol += a.dot(&b.cross(&c)) / 6.0;
            let face = (b - a).cross(&(c - a));
            if face.norm() > 1e-12 {
                let n = m.normals[t[0] as usize];
                outward &= face.dot(&n) > 0.0;
            }
        }
        (vol, outward)
    }

    #[test]
    fn closed_primitives_have_their_volume_and_face_outward() {
        let h = Vector3::new(0.1, 0.2, 0.3);
        let (v, out) = volume_and_outward(&TriMesh::cuboid(&h));
        assert!((v - 8.0 * 0.1 * 0.2 * 0.3).abs() < 1e-12 && out, "{v}");
        // A 24-gon prism: area n/2·r²·sin(2π/n).
        let n = ROUND_SEGMENTS as f64;
        let poly = 0.5 * n * (TAU / n).sin();
        let (v, out) = volume_and_outward(&TriMesh::cylinder_z(0.1, -0.2, 0.3));
        assert!((v - poly * 0.01 * 0.5).abs() < 1e-12 && out, "{v}");
        let (v, out) = volume_and_outward(&TriMesh::capsule(
            &Point3::new(0.1, 0.0, 0.0),
            &Point3::new(0.1, 0.5, 0.2),
            0.05,
        ));
        let exact = PI * 0.0025 * (0.25f64 + 0.04).sqrt() + 4.0 / 3.0 * PI * 0.05f64.powi(3);
        assert!(out && (v / exact - 1.0).abs() < 0.03, "{v} vs {exact}");
        let (v, out) = volume_and_outward(&TriMesh::cone_z(0.1, 0.3));
        assert!(out && (v - poly * 0.01 * 0.3 / 3.0).abs() < 1e-12, "{v}");
    }
}
