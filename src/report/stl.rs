//! Binary STL export (stl_io), metres, world frame.

use crate::workspace::TriMesh;

/// The mesh as binary STL bytes. Normals are the right-handed face normals of the
/// counter-clockwise triangles (outward for meshes from
/// [`crate::workspace::boundary_mesh`]).
pub fn stl_bytes(mesh: &TriMesh) -> std::io::Result<Vec<u8>> {
    let tris = mesh.triangles.iter().map(|t| {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
        let n = (b - a).cross(&(c - a));
        let n = if n.norm() > 0.0 { n.normalize() } else { n };
        let v =
            |p: nalgebra::Point3<f64>| stl_io::Vertex::new([p.x as f32, p.y as f32, p.z as f32]);
        stl_io::Triangle {
            normal: stl_io::Normal::new([n.x as f32, n.y as f32, n.z as f32]),
            vertices: [v(a), v(b), v(c)],
        }
    });
    let mut out = Vec::with_capacity(84 + 50 * mesh.triangles.len());
    stl_io::write_stl(&mut out, tris)?;
    Ok(out)
}

/// Reads an STL file back into an indexed mesh (vertices welded by exact equality), for
/// checks and tests.
pub fn read_stl_mesh(bytes: &[u8]) -> std::io::Result<TriMesh> {
    let mut cursor = std::io::Cursor::new(bytes);
    let m = stl_io::read_stl(&mut cursor)?;
    Ok(TriMesh {
        vertices: m
            .vertices
            .iter()
            .map(|v| nalgebra::Point3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])))
            .collect(),
        triangles: m
            .faces
            .iter()
            .map(|f| f.vertices.map(|i| i as u32))
            .collect(),
    })
}
