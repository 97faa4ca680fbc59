//! Mesh files of collision elements: `package://`, `file://` and relative paths resolved, STL
//! (binary and ASCII) read into a point cloud in the collision frame.
//!
//! Resolution of `package://NAME/rest`, in this order:
//! 1. the folders given by the caller (`--package-path`, `package_path` in the sidecar), each
//!    taken as a package folder itself, as a folder holding `NAME/`, or searched up to four levels
//!    down for a `package.xml` whose `<name>` is NAME;
//! 2. the URDF's folder and its ancestors, looking for a `package.xml` naming NAME (a URDF in
//!    `my_robot_description/urdf/` finds `my_robot_description/package.xml`);
//! 3. every folder of the `ROS_PACKAGE_PATH` environment variable, as in 1.
//!
//! Only STL is read: other formats (`.dae`, `.obj`) are recorded, noted, and left without
//! geometry, so they cannot give a wheel radius or a Rapier collider.

use nalgebra::Vector3;
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// How deep below a search folder a `package.xml` is looked for.
const PACKAGE_SEARCH_DEPTH: usize = 4;

/// Where to look for `package://` paths, besides the URDF's own folder.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PackagePaths {
    /// Folders named by the user, searched first.
    pub folders: Vec<PathBuf>,
}

/// The package name in a `package.xml` (its first `<name>` element).
fn package_name(package_xml: &Path) -> Option<String> {
    let text = std::fs::read_to_string(package_xml).ok()?;
    let start = text.find("<name>")? + "<name>".len();
    let end = text[start..].find("</name>")? + start;
    Some(text[start..end].trim().to_string())
}

/// A folder at or below `folder` (up to [`PACKAGE_SEARCH_DEPTH`] levels) that is the package
/// `name`: its `package.xml` names it, or (for the folder itself and its children) it is called
/// `name`.
fn find_package_below(folder: &Path, name: &str, depth: usize) -> Option<PathBuf> {
    if package_name(&folder.join("package.xml")).as_deref() == Some(name) {
        return Some(folder.to_path_buf());
    }
    if depth == 0 {
        return None;
    }
    let mut children: Vec<PathBuf> = std::fs::read_dir(folder)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    children.sort();
    if depth == PACKAGE_SEARCH_DEPTH {
        if let Some(named) = children
            .iter()
            .find(|c| c.file_name().is_some_and(|f| f == name))
        {
            return Some(named.clone());
        }
    }
    children
        .iter()
        .find_map(|c| find_package_below(c, name, depth - 1))
}

/// Resolves a mesh file name as written in a URDF into a path, or says why it cannot.
pub fn resolve(
    filename: &str,
    urdf_folder: &Path,
    packages: &PackagePaths,
) -> Result<PathBuf, String> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (name, relative) = rest.split_once('/').unwrap_or((rest, ""));
        let env_folders: Vec<PathBuf> = std::env::var_os("ROS_PACKAGE_PATH")
            .map(|v| std::env::split_paths(&v).collect())
            .unwrap_or_default();
        let from_user = packages
            .folders
            .iter()
            .find_map(|f| find_package_below(f, name, PACKAGE_SEARCH_DEPTH));
        let from_ancestors = || {
            urdf_folder
                .ancestors()
                .find(|a| package_name(&a.join("package.xml")).as_deref() == Some(name))
                .map(Path::to_path_buf)
        };
        let from_env = || {
            env_folders
                .iter()
                .find_map(|f| find_package_below(f, name, PACKAGE_SEARCH_DEPTH))
        };
        let package = from_user
            .or_else(from_ancestors)
            .or_else(from_env)
            .ok_or_else(|| {
                format!(
                    "package '{name}' was not found (searched {}the folders above the URDF for a \
                     package.xml naming it{}); give its folder with --package-path or \
                     `package_path` in the sidecar file",
                    if packages.folders.is_empty() {
                        String::new()
                    } else {
                        format!(
                            "{}, ",
                            packages
                                .folders
                                .iter()
                                .map(|f| f.display().to_string())
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    },
                    if env_folders.is_empty() {
                        ", and ROS_PACKAGE_PATH is not set"
                    } else {
                        " and ROS_PACKAGE_PATH"
                    }
                )
            })?;
        let path = package.join(relative);
        return if path.is_file() {
            Ok(path)
        } else {
            Err(format!(
                "package '{name}' is {} but it has no file {relative}",
                package.display()
            ))
        };
    }
    let path = match filename.strip_prefix("file://") {
        Some(absolute) => PathBuf::from(absolute),
        None => urdf_folder.join(filename),
    };
    if path.is_file() {
        Ok(path)
    } else {
        Err(format!("the file {} does not exist", path.display()))
    }
}

/// The distinct vertices of an STL file (binary or ASCII), in the file's units.
pub fn read_stl(path: &Path) -> Result<Vec<Vector3<f64>>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let binary_size = |n: usize| 84 + 50 * n;
    let binary = bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        bytes.len() == binary_size(n)
    };
    let vertices = if binary {
        let n = (bytes.len() - 84) / 50;
        let mut v = Vec::with_capacity(3 * n);
        for t in 0..n {
            let base = 84 + 50 * t + 12;
            for k in 0..3 {
                let at = |i: usize| {
                    let o = base + 12 * k + 4 * i;
                    f64::from(f32::from_le_bytes([
                        bytes[o],
                        bytes[o + 1],
                        bytes[o + 2],
                        bytes[o + 3],
                    ]))
                };
                v.push(Vector3::new(at(0), at(1), at(2)));
            }
        }
        v
    } else {
        let text = std::str::from_utf8(&bytes).map_err(|_| {
            format!(
                "{} is neither a binary STL (its size does not match its triangle count) nor \
                 an ASCII one",
                path.display()
            )
        })?;
        let mut v = Vec::new();
        for (number, line) in text.lines().enumerate() {
            let mut words = line.split_whitespace();
            if words.next() != Some("vertex") {
                continue;
            }
            let coords: Vec<f64> = words.filter_map(|w| w.parse().ok()).collect();
            if coords.len() != 3 {
                return Err(format!(
                    "{} line {}: a vertex needs three numbers",
                    path.display(),
                    number + 1
                ));
            }
            v.push(Vector3::new(coords[0], coords[1], coords[2]));
        }
        v
    };
    if vertices.is_empty() {
        return Err(format!("{} has no triangles", path.display()));
    }
    if let Some(bad) = vertices.iter().find(|p| !p.iter().all(|c| c.is_finite())) {
        return Err(format!(
            "{} has a vertex that is not finite ({}, {}, {})",
            path.display(),
            bad.x,
            bad.y,
            bad.z
        ));
    }
    let mut seen = HashSet::new();
    let mut distinct = Vec::new();
    for p in vertices {
        if seen.insert([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]) {
            distinct.push(p);
        }
    }
    Ok(distinct)
}

/// Writes a binary STL of `triangles` (for tests and the mesh generator).
pub fn write_binary_stl(path: &Path, triangles: &[[Vector3<f64>; 3]]) -> std::io::Result<()> {
    let mut bytes = vec![0u8; 80];
    bytes.extend((triangles.len() as u32).to_le_bytes());
    for t in triangles {
        let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
        let n = n.try_normalize(0.0).unwrap_or_else(Vector3::zeros);
        for v in std::iter::once(&n).chain(t.iter()) {
            for c in v.iter() {
                bytes.extend((*c as f32).to_le_bytes());
            }
        }
        bytes.extend([0u8; 2]);
    }
    std::fs::write(path, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetrahedron() -> Vec<[Vector3<f64>; 3]> {
        let p = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 0.0, 1.0),
        ];
        vec![
            [p[0], p[2], p[1]],
            [p[0], p[1], p[3]],
            [p[0], p[3], p[2]],
            [p[1], p[2], p[3]],
        ]
    }

    #[test]
    fn binary_and_ascii_stl_give_the_same_vertices() {
        let dir = tempfile::tempdir().unwrap();
        let binary = dir.path().join("t.stl");
        write_binary_stl(&binary, &tetrahedron()).unwrap();
        let mut ascii = String::from("solid t\n");
        for t in tetrahedron() {
            ascii.push_str("facet normal 0 0 0\nouter loop\n");
            for v in t {
                ascii.push_str(&format!("vertex {} {} {}\n", v.x, v.y, v.z));
            }
            ascii.push_str("endloop\nendfacet\n");
        }
        ascii.push_str("endsolid t\n");
        let ascii_path = dir.path().join("a.stl");
        std::fs::write(&ascii_path, ascii).unwrap();
        let a = read_stl(&binary).unwrap();
        let b = read_stl(&ascii_path).unwrap();
        assert_eq!(a.len(), 4, "12 corners, 4 distinct");
        assert_eq!(a, b);
    }

    #[test]
    fn truncated_and_empty_files_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.stl");
        std::fs::write(&path, [0xffu8; 90]).unwrap();
        assert!(read_stl(&path).unwrap_err().contains("neither a binary"));
        std::fs::write(&path, "solid x\nendsolid x\n").unwrap();
        assert!(read_stl(&path).unwrap_err().contains("no triangles"));
    }

    #[test]
    fn package_paths_resolve_through_package_xml() {
        let dir = tempfile::tempdir().unwrap();
        let pkg = dir.path().join("src").join("my_robot_description");
        std::fs::create_dir_all(pkg.join("urdf")).unwrap();
        std::fs::create_dir_all(pkg.join("meshes")).unwrap();
        std::fs::write(
            pkg.join("package.xml"),
            "<package><name>my_robot_description</name></package>",
        )
        .unwrap();
        std::fs::write(pkg.join("meshes/base.stl"), "x").unwrap();
        let url = "package://my_robot_description/meshes/base.stl";
        // From the URDF's folder upward.
        let found = resolve(url, &pkg.join("urdf"), &PackagePaths::default()).unwrap();
        assert_eq!(found, pkg.join("meshes/base.stl"));
        // From a workspace folder given by the user.
        let elsewhere = dir.path().join("elsewhere");
        std::fs::create_dir_all(&elsewhere).unwrap();
        let paths = PackagePaths {
            folders: vec![dir.path().to_path_buf()],
        };
        assert_eq!(resolve(url, &elsewhere, &paths).unwrap(), found);
        let missing = resolve(url, &elsewhere, &PackagePaths::default()).unwrap_err();
        assert!(missing.contains("--package-path"), "{missing}");
        let no_file = resolve(
            "package://my_robot_description/meshes/wheel.stl",
            &pkg.join("urdf"),
            &PackagePaths::default(),
        )
        .unwrap_err();
        assert!(
            no_file.contains("has no file meshes/wheel.stl"),
            "{no_file}"
        );
    }
}
