//! Collision meshes: STL (binary or ASCII) read into vertices with bounded work.
//!
//! The file size is checked before anything is read, the triangle count before any
//! triangle is parsed, so a huge or lying file costs at most [`MeshLimits`].

use std::io::Read;
use std::path::Path;

use crate::math::Point3;

use super::error::MeshProblem;

/// The most a collision mesh may cost to read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeshLimits {
    /// File size budget (bytes).
    pub max_bytes: u64,
    /// Triangle budget.
    pub max_triangles: u64,
}

impl Default for MeshLimits {
    /// 128 MiB and one million triangles: ROS-Industrial collision meshes have a few
    /// thousand; a visual mesh mistaken for a collision mesh may have millions.
    fn default() -> Self {
        Self {
            max_bytes: 128 << 20,
            max_triangles: 1_000_000,
        }
    }
}

/// Every triangle corner of the STL file at `path` (three per triangle, in file
/// order), scaled per axis by `scale`.
pub fn read_stl_vertices(
    path: &Path,
    scale: [f64; 3],
    limits: &MeshLimits,
) -> Result<Vec<Point3<f64>>, MeshProblem> {
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if extension != "stl" {
        return Err(MeshProblem::Format { extension });
    }
    let file = std::fs::File::open(path).map_err(MeshProblem::Io)?;
    let size_bytes = file.metadata().map_err(MeshProblem::Io)?.len();
    if size_bytes > limits.max_bytes {
        return Err(MeshProblem::TooLarge {
            size_bytes,
            max_bytes: limits.max_bytes,
        });
    }
    let mut bytes = Vec::with_capacity(usize::try_from(size_bytes).unwrap_or(0));
    file.take(limits.max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(MeshProblem::Io)?;
    if bytes.len() as u64 > limits.max_bytes {
        return Err(MeshProblem::TooLarge {
            size_bytes: bytes.len() as u64,
            max_bytes: limits.max_bytes,
        });
    }
    let raw = parse_stl(&bytes, limits)?;
    if raw.is_empty() {
        return Err(MeshProblem::Empty);
    }
    if raw.iter().flatten().any(|v| !v.is_finite()) {
        return Err(MeshProblem::NotFinite);
    }
    Ok(raw
        .into_iter()
        .map(|v| Point3::new(v[0] * scale[0], v[1] * scale[1], v[2] * scale[2]))
        .collect())
}

fn parse_stl(bytes: &[u8], limits: &MeshLimits) -> Result<Vec<[f64; 3]>, MeshProblem> {
    if bytes.len() >= 84 {
        let n = u64::from(u32::from_le_bytes([
            bytes[80], bytes[81], bytes[82], bytes[83],
        ]));
        if 84 + 50 * n == bytes.len() as u64 {
            if n > limits.max_triangles {
                return Err(MeshProblem::TooManyTriangles {
                    triangles: n,
                    max_triangles: limits.max_triangles,
                });
            }
            return Ok(binary(&bytes[84..]));
        }
    }
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(0);
    if bytes[start..].starts_with(b"solid") {
        let text = std::str::from_utf8(bytes).map_err(|_| MeshProblem::Malformed {
            reason: "starts with `solid` but is not ASCII text".into(),
        })?;
        return ascii(text, limits);
    }
    let claimed = if bytes.len() >= 84 {
        format!(
            "the binary header says {} triangles, which needs {} bytes, the file has {}",
            u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]),
            84 + 50
                * u64::from(u32::from_le_bytes([
                    bytes[80], bytes[81], bytes[82], bytes[83]
                ])),
            bytes.len()
        )
    } else {
        format!("{} bytes, shorter than a binary STL header", bytes.len())
    };
    Err(MeshProblem::Malformed {
        reason: format!("not ASCII (no leading `solid`) and not binary: {claimed}"),
    })
}

fn binary(body: &[u8]) -> Vec<[f64; 3]> {
    let f = |b: &[u8]| f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    let mut out = Vec::with_capacity(body.len() / 50 * 3);
    for tri in body.chunks_exact(50) {
        for k in 0..3 {
            let o = 12 + 12 * k;
            out.push([f(&tri[o..]), f(&tri[o + 4..]), f(&tri[o + 8..])]);
        }
    }
    out
}

fn ascii(text: &str, limits: &MeshLimits) -> Result<Vec<[f64; 3]>, MeshProblem> {
    let mut out = Vec::new();
    let mut tokens = text.split_ascii_whitespace();
    while let Some(t) = tokens.next() {
        if t != "vertex" {
            continue;
        }
        let mut v = [0.0; 3];
        for slot in &mut v {
            *slot = tokens
                .next()
                .and_then(|s| s.parse::<f64>().ok())
                .ok_or_else(|| MeshProblem::Malformed {
                    reason: format!("vertex {} does not have three numbers", out.len() + 1),
                })?;
        }
        out.push(v);
        if out.len() as u64 > 3 * limits.max_triangles {
            return Err(MeshProblem::TooManyTriangles {
                triangles: (out.len() as u64).div_ceil(3),
                max_triangles: limits.max_triangles,
            });
        }
    }
    if out.len() % 3 != 0 {
        return Err(MeshProblem::Malformed {
            reason: format!("{} vertices, not three per facet", out.len()),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    fn binary_stl(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            b.extend_from_slice(&[0u8; 12]);
            for v in t {
                for c in v {
                    b.extend_from_slice(&c.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0u8; 2]);
        }
        b
    }

    #[test]
    fn binary_and_ascii_read_the_same_triangle_scaled() {
        let dir = tempfile::tempdir().unwrap();
        let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.5]];
        let b = write(dir.path(), "t.STL", &binary_stl(&[tri]));
        let a = write(
            dir.path(),
            "a.stl",
            b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 2 0.5\nendloop\nendfacet\nendsolid t\n",
        );
        let limits = MeshLimits::default();
        let vb = read_stl_vertices(&b, [0.001; 3], &limits).unwrap();
        let va = read_stl_vertices(&a, [0.001; 3], &limits).unwrap();
        assert_eq!(vb.len(), 3);
        assert_eq!(vb, va);
        assert!((vb[2] - Point3::new(0.0, 0.002, 0.0005)).norm() < 1e-12);
    }

    #[test]
    fn budgets_and_bad_files_are_named_problems() {
        let dir = tempfile::tempdir().unwrap();
        let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let many = write(dir.path(), "many.stl", &binary_stl(&[tri; 10]));
        let small = MeshLimits {
            max_bytes: 1 << 20,
            max_triangles: 5,
        };
        let e = read_stl_vertices(&many, [1.0; 3], &small).unwrap_err();
        assert!(
            matches!(e, MeshProblem::TooManyTriangles { triangles: 10, .. }),
            "{e}"
        );
        let tiny = MeshLimits {
            max_bytes: 100,
            max_triangles: 5,
        };
        let e = read_stl_vertices(&many, [1.0; 3], &tiny).unwrap_err();
        assert!(
            matches!(e, MeshProblem::TooLarge { max_bytes: 100, .. }),
            "{e}"
        );
        let mut lying = binary_stl(&[tri]);
        lying[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
        let lying = write(dir.path(), "lying.stl", &lying);
        let e = read_stl_vertices(&lying, [1.0; 3], &MeshLimits::default()).unwrap_err();
        assert!(matches!(e, MeshProblem::Malformed { .. }), "{e}");
        let dae = write(dir.path(), "m.dae", b"<COLLADA/>");
        let e = read_stl_vertices(&dae, [1.0; 3], &MeshLimits::default()).unwrap_err();
        assert!(
            matches!(e, MeshProblem::Format { ref extension } if extension == "dae"),
            "{e}"
        );
        let e = read_stl_vertices(
            &dir.path().join("none.stl"),
            [1.0; 3],
            &MeshLimits::default(),
        )
        .unwrap_err();
        assert!(matches!(e, MeshProblem::Io(_)), "{e}");
        let empty = write(dir.path(), "e.stl", b"solid e\nendsolid e\n");
        let e = read_stl_vertices(&empty, [1.0; 3], &MeshLimits::default()).unwrap_err();
        assert!(matches!(e, MeshProblem::Empty), "{e}");
    }
}
