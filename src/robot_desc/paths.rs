//! Mesh file names: `package://NAME/rest`, `file://`, and paths relative to the URDF.

use std::path::{Path, PathBuf};

/// Where a mesh `filename` points.
///
/// - `package://NAME/rest` is `DIR/NAME/rest` for the first `DIR` of `package_dirs`
///   where that file exists; `Err(NAME/rest)` when there is none.
/// - `file:///abs/path` is the path after `file://`.
/// - Anything else is a path, relative to `urdf_dir` unless absolute.
pub fn resolve_mesh_uri(
    uri: &str,
    urdf_dir: &Path,
    package_dirs: &[PathBuf],
) -> Result<PathBuf, PathBuf> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let package_path = PathBuf::from(rest);
        return package_dirs
            .iter()
            .map(|d| d.join(&package_path))
            .find(|p| p.is_file())
            .ok_or(package_path);
    }
    let path = uri.strip_prefix("file://").unwrap_or(uri);
    Ok(urdf_dir.join(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_package_dir_with_the_file_wins_and_relative_paths_follow_the_urdf() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        for d in [&a, &b] {
            std::fs::create_dir_all(d.join("pkg/meshes")).unwrap();
        }
        std::fs::write(b.join("pkg/meshes/m.stl"), b"x").unwrap();
        let dirs = vec![a.clone(), b.clone()];
        let urdf_dir = dir.path().join("urdf");
        assert_eq!(
            resolve_mesh_uri("package://pkg/meshes/m.stl", &urdf_dir, &dirs),
            Ok(b.join("pkg/meshes/m.stl"))
        );
        std::fs::write(a.join("pkg/meshes/m.stl"), b"x").unwrap();
        assert_eq!(
            resolve_mesh_uri("package://pkg/meshes/m.stl", &urdf_dir, &dirs),
            Ok(a.join("pkg/meshes/m.stl"))
        );
        assert_eq!(
            resolve_mesh_uri("package://nope/m.stl", &urdf_dir, &dirs),
            Err(PathBuf::from("nope/m.stl"))
        );
        assert_eq!(
            resolve_mesh_uri("meshes/x.stl", &urdf_dir, &dirs),
            Ok(urdf_dir.join("meshes/x.stl"))
        );
        assert_eq!(
            resolve_mesh_uri("file:///abs/x.stl", &urdf_dir, &dirs),
            Ok(PathBuf::from("/abs/x.stl"))
        );
    }
}
