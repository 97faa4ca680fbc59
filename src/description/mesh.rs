//! Mesh files of collision elements: `package://`, `file://` and relative paths resolved, STL
//! (binary and ASCII), COLLADA and OBJ read (by the `mesh-loader` crate) into a point cloud in
//! the collision frame.
//!
//! Resolution of `package://NAME/rest`, in this order:
//! 1. the folders given by the caller (`--package-path`, `package_path` in the sidecar), each
//!    taken as a package folder itself, as a folder holding `NAME/`, or searched up to four levels
//!    down for a `package.xml` whose `<name>` is NAME;
//! 2. the URDF's folder and its ancestors, looking for a `package.xml` naming NAME (a URDF in
//!    `my_robot_description/urdf/` finds `my_robot_description/package.xml`);
//! 3. every folder of the `ROS_PACKAGE_PATH` environment variable, as in 1.
//!
//! A file in another format is recorded, noted, and left without geometry, so it cannot give a
//! wheel radius or a Rapier collider.

use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Why a mesh cannot be used: its name resolves to no file, or the file is not a mesh mobman
/// can read (the sentence says which and what to do).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{reason}")]
pub struct MeshError {
    /// What is wrong.
    pub reason: String,
}

impl From<String> for MeshError {
    fn from(reason: String) -> Self {
        Self { reason }
    }
}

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

/// Every package (`package.xml` and its `<name>`) below `folder`, up to `depth` levels, into
/// `found` (a name found before keeps its folder).
fn packages_below(folder: &Path, depth: usize, found: &mut Vec<(String, PathBuf)>) {
    if let Some(name) = package_name(&folder.join("package.xml")) {
        if !found.iter().any(|(n, _)| *n == name) {
            found.push((name, folder.to_path_buf()));
        }
    }
    if depth == 0 {
        return;
    }
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    let mut children: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
        .map(|e| e.path())
        .collect();
    children.sort();
    for child in children {
        packages_below(&child, depth - 1, found);
    }
}

/// The packages that `package://NAME` (and xacro's `$(find NAME)`) can name from a file in
/// `urdf_folder`, by name, in the order [`resolve`] searches: the caller's folders, the
/// file's folder and its ancestors, the other packages beside the outermost of those (a
/// workspace's `src/`), then `ROS_PACKAGE_PATH`.
pub fn package_folders(urdf_folder: &Path, packages: &PackagePaths) -> Vec<(String, PathBuf)> {
    let mut found = Vec::new();
    for folder in &packages.folders {
        let folder = std::path::absolute(folder).unwrap_or_else(|_| folder.clone());
        packages_below(&folder, PACKAGE_SEARCH_DEPTH, &mut found);
    }
    let mut outermost = None;
    for ancestor in urdf_folder.ancestors() {
        if let Some(name) = package_name(&ancestor.join("package.xml")) {
            if !found.iter().any(|(n, _)| *n == name) {
                found.push((name, ancestor.to_path_buf()));
            }
            outermost = Some(ancestor);
        }
    }
    if let Some(workspace) = outermost.and_then(Path::parent) {
        packages_below(workspace, 2, &mut found);
    }
    if let Some(paths) = std::env::var_os("ROS_PACKAGE_PATH") {
        for folder in std::env::split_paths(&paths) {
            packages_below(&folder, PACKAGE_SEARCH_DEPTH, &mut found);
        }
    }
    found
}

/// Resolves a mesh file name as written in a URDF into a path, or says why it cannot.
pub fn resolve(
    filename: &str,
    urdf_folder: &Path,
    packages: &PackagePaths,
) -> Result<PathBuf, MeshError> {
    resolve_path(filename, urdf_folder, packages).map_err(MeshError::from)
}

fn resolve_path(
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
        // A package's file stays inside its package: `package://pkg/../../etc/x` is refused.
        let inside = std::path::Path::new(relative).components().all(|c| {
            matches!(
                c,
                std::path::Component::Normal(_) | std::path::Component::CurDir
            )
        });
        if !inside {
            return Err(format!(
                "package://{name}/{relative} leaves its package (a '..', or an absolute path): \
                 name a file inside the package, or give the mesh by file:// or a relative path"
            ));
        }
        let path = package.join(relative);
        return match regular_file(&path) {
            Ok(()) => Ok(path),
            Err(why) => Err(format!(
                "package '{name}' is {} but {relative} there {why}",
                package.display()
            )),
        };
    }
    match filename.strip_prefix("file://") {
        Some(absolute) => {
            let path = PathBuf::from(absolute);
            regular_file(&path)
                .map(|()| path.clone())
                .map_err(|why| format!("{} {why}", path.display()))
        }
        // A name relative to the URDF's folder: said as written, with the folder after it.
        None => {
            let path = urdf_folder.join(filename);
            regular_file(&path)
                .map(|()| path.clone())
                .map_err(|why| format!("{filename} {why} (in {})", urdf_folder.display()))
        }
    }
}

/// Whether `path` is a regular file (a link to one is followed), or what it is instead.
fn regular_file(path: &Path) -> Result<(), &'static str> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => Ok(()),
        Ok(_) => Err("is not a regular file (a folder, a device or a pipe)"),
        Err(_) => Err("does not exist"),
    }
}

/// Checks a COLLADA file's counts, strides, offsets and indices against its own size before
/// the mesh reader sees it: the reader allocates what a `count` says (a `<triangles
/// count="4000000000">` in a file of 1 kB would abort the process on a 48 GB allocation) and
/// indexes what a `<p>` says. Each number it checks needs at least one byte of the file per
/// unit, so a number beyond the file's length can only be a lie.
pub fn check_collada(text: &str) -> Result<(), MeshError> {
    collada_problem(text).map_err(MeshError::from)
}

fn collada_problem(text: &str) -> Result<(), String> {
    let length = text.len() as u64;
    let options = roxmltree::ParsingOptions {
        allow_dtd: false,
        ..roxmltree::ParsingOptions::default()
    };
    let doc = roxmltree::Document::parse_with_options(text, options)
        .map_err(|e| format!("is not well-formed XML: {e}"))?;
    let largest_count = check_counts(&doc, length)?;
    check_primitives(&doc, length, largest_count)
}

/// An element's attribute `name` as a non-negative whole number, if it has one.
fn attribute_number(node: roxmltree::Node<'_, '_>, name: &str) -> Result<Option<u64>, String> {
    match node.attribute(name) {
        None => Ok(None),
        Some(v) => v.trim().parse::<u64>().map(Some).map_err(|_| {
            format!(
                "<{} {name}=\"{v}\"> is not a non-negative whole number",
                node.tag_name().name()
            )
        }),
    }
}

/// The refusal of a number beyond what a file of `length` bytes can hold.
fn beyond(
    node: roxmltree::Node<'_, '_>,
    what: &str,
    value: u64,
    limit: u64,
    length: u64,
) -> String {
    format!(
        "<{}> has {what} = {value}, more than this {length}-byte file can hold (at most \
         {limit}): the file is damaged or crafted",
        node.tag_name().name()
    )
}

/// Every element's `count`, `stride`, `offset` and `set` within the file; returns the largest
/// count of any array or accessor (what an index may reach).
fn check_counts(doc: &roxmltree::Document<'_>, length: u64) -> Result<u64, String> {
    let mut largest_count = 0u64;
    for node in doc.descendants().filter(roxmltree::Node::is_element) {
        if let Some(count) = attribute_number(node, "count")? {
            if count > length {
                return Err(beyond(node, "count", count, length, length));
            }
            largest_count = largest_count.max(count);
            if let Some(stride) = attribute_number(node, "stride")? {
                if stride > MAX_COLLADA_STRIDE || count.saturating_mul(stride.max(1)) > length {
                    let product = count.saturating_mul(stride);
                    return Err(beyond(node, "count × stride", product, length, length));
                }
            }
        }
        if let Some(offset) = attribute_number(node, "offset")? {
            if offset > MAX_COLLADA_OFFSET {
                return Err(beyond(node, "offset", offset, MAX_COLLADA_OFFSET, length));
            }
        }
        if let Some(set) = attribute_number(node, "set")? {
            if set > MAX_COLLADA_OFFSET {
                return Err(beyond(node, "set", set, MAX_COLLADA_OFFSET, length));
            }
        }
    }
    Ok(largest_count)
}

/// A primitive's indices: `count` primitives of `inputs` (its largest offset + 1) indices
/// each; every index and vertex count within the file.
fn check_primitives(
    doc: &roxmltree::Document<'_>,
    length: u64,
    largest_count: u64,
) -> Result<(), String> {
    for node in doc.descendants().filter(roxmltree::Node::is_element) {
        let name = node.tag_name().name();
        if !matches!(
            name,
            "triangles"
                | "polylist"
                | "polygons"
                | "lines"
                | "linestrips"
                | "trifans"
                | "tristrips"
        ) {
            continue;
        }
        let count = attribute_number(node, "count")?.unwrap_or(0);
        let inputs = node
            .children()
            .filter(|c| c.has_tag_name("input"))
            .map(|c| attribute_number(c, "offset").map(|o| o.unwrap_or(0)))
            .try_fold(0u64, |m, o| o.map(|o| m.max(o)))?
            + 1;
        let per = match name {
            "triangles" => 3,
            "lines" => 2,
            _ => 1,
        };
        let indices = count.saturating_mul(per).saturating_mul(inputs);
        if indices > length {
            let what = "count × corners × inputs";
            return Err(beyond(node, what, indices, length, length));
        }
        let mut vertices = 0u64;
        for child in node.children().filter(roxmltree::Node::is_element) {
            let values = child.text().unwrap_or("").split_ascii_whitespace();
            match child.tag_name().name() {
                "vcount" => {
                    for v in values {
                        let v: u64 = v.parse().map_err(|_| {
                            format!("<vcount> holds '{v}', not a non-negative whole number")
                        })?;
                        vertices = vertices.saturating_add(v);
                        if vertices.saturating_mul(inputs) > length {
                            let what = "vertices × inputs";
                            return Err(beyond(child, what, vertices, length, length));
                        }
                    }
                }
                "p" => {
                    for v in values {
                        // Negative indices are the reader's to refuse; huge ones are ours.
                        if let Ok(v) = v.parse::<u64>() {
                            if v >= largest_count.max(1) {
                                return Err(format!(
                                    "<p> holds the index {v}, beyond every array of the file \
                                     (the largest has {largest_count} values): the file is \
                                     damaged or crafted"
                                ));
                            }
                        }
                    }
                }
                _ => {}
            }
        }
    }
    Ok(())
}

/// The largest accessor stride a COLLADA file may give (a vertex of position, normal, two
/// texture coordinates and colours is about 16 values).
const MAX_COLLADA_STRIDE: u64 = 1024;
/// The largest input offset or set a COLLADA file may give.
const MAX_COLLADA_OFFSET: u64 = 64;

/// The mesh formats read: STL (binary and ASCII), COLLADA and Wavefront OBJ, by extension.
pub const MESH_FORMATS: [&str; 3] = ["stl", "dae", "obj"];

/// A triangle mesh: distinct vertices and triangles indexing them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Distinct vertices, in the file's units (see [`read_mesh`]).
    pub vertices: Vec<Vector3<f64>>,
    /// Triangles, counter-clockwise as the file has them, as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// The distinct vertices of a mesh file (STL, COLLADA `.dae` or OBJ, read by the `mesh-loader`
/// crate), in metres where the format says its unit (COLLADA's `<unit meter>` and its nodes'
/// transforms are applied; STL and OBJ carry no unit: the file's numbers, as URDF tools take
/// them). COLLADA's `up_axis` is not applied (URDF meshes are conventionally Z-up).
pub fn read_mesh(path: &Path) -> Result<Vec<Vector3<f64>>, MeshError> {
    read_triangles(path).map(|m| m.vertices)
}

/// [`read_mesh`] with the triangles: vertices welded where their coordinates are equal bit for
/// bit (STL repeats each vertex in every triangle that has it), triangles as indices.
pub fn read_triangles(path: &Path) -> Result<TriangleMesh, MeshError> {
    triangles_of(path).map_err(MeshError::from)
}

fn triangles_of(path: &Path) -> Result<TriangleMesh, String> {
    let known = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| MESH_FORMATS.iter().any(|f| e.eq_ignore_ascii_case(f)));
    if !known {
        return Err(format!(
            "{} is not a mesh format mobman reads (STL, COLLADA .dae, OBJ); convert it, or give \
             the link a primitive collision",
            path.display()
        ));
    }
    let at = |e: &dyn std::fmt::Display| format!("cannot read {}: {e}", path.display());
    use crate::safety::files::{read_bytes, MAX_MESH_BYTES};
    let bytes = read_bytes(path, MAX_MESH_BYTES, "a mesh").map_err(|e| at(&e))?;
    if bytes.is_empty() {
        return Err(format!(
            "{} is empty (0 bytes): export the mesh again, or give the link a primitive collision",
            path.display()
        ));
    }
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("dae"))
    {
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            at(&format!(
                "it is not UTF-8 text (at byte {})",
                e.valid_up_to()
            ))
        })?;
        collada_problem(text).map_err(|e| at(&e))?;
    }
    // The files a mesh names (an OBJ's material library) are read within the same bounds; a
    // panic of the reader on a damaged file is caught and said.
    let scene = crate::safety::guard::catch(|| {
        mesh_loader::Loader::default()
            .merge_meshes(true)
            .load_from_slice_with_reader(&bytes, path, |p| {
                read_bytes(p, MAX_MESH_BYTES, "a mesh's material file")
            })
    })
    .map_err(|panic| {
        at(&format!(
            "the mesh reader failed on it ({panic}): the file is damaged"
        ))
    })?
    .map_err(|e| at(&e))?;
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut mesh = TriangleMesh::default();
    for m in &scene.meshes {
        let mut local = Vec::with_capacity(m.vertices.len());
        for v in &m.vertices {
            let p = Vector3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]));
            if !p.iter().all(|c| c.is_finite()) {
                return Err(format!(
                    "{} has a vertex that is not finite ({}, {}, {})",
                    path.display(),
                    p.x,
                    p.y,
                    p.z
                ));
            }
            let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
            let next = mesh.vertices.len() as u32;
            let k = *index.entry(key).or_insert_with(|| {
                mesh.vertices.push(p);
                next
            });
            local.push(k);
        }
        for f in &m.faces {
            let corner = |i: u32| local.get(i as usize).copied();
            if let (Some(a), Some(b), Some(c)) = (corner(f[0]), corner(f[1]), corner(f[2])) {
                if a != b && b != c && a != c {
                    mesh.triangles.push([a, b, c]);
                }
            }
        }
    }
    if mesh.vertices.is_empty() {
        return Err(format!("{} has no triangles", path.display()));
    }
    Ok(mesh)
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
    fn stl_binary_and_ascii_obj_and_collada_give_the_same_vertices() {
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
        let obj = dir.path().join("t.obj");
        std::fs::write(
            &obj,
            "o t\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
        )
        .unwrap();
        // COLLADA in millimetres: the unit is applied.
        let dae = dir.path().join("t.dae");
        std::fs::write(&dae, TETRAHEDRON_DAE_MM).unwrap();
        let sorted = |mut v: Vec<Vector3<f64>>| {
            v.sort_by(|a, b| a.iter().partial_cmp(b.iter()).unwrap());
            v
        };
        let a = sorted(read_mesh(&binary).unwrap());
        assert_eq!(a.len(), 4, "12 corners, 4 distinct");
        assert_eq!(sorted(read_mesh(&ascii_path).unwrap()), a);
        assert_eq!(sorted(read_mesh(&obj).unwrap()), a);
        let d = sorted(read_mesh(&dae).unwrap());
        assert_eq!(d.len(), 4);
        for (p, q) in d.iter().zip(&a) {
            assert!((p - q).norm() < 1e-6, "{p} against {q}");
        }
    }

    /// The tetrahedron with one of its numbers replaced (`field`: which; `value`: by what).
    fn tetrahedron_with(field: usize, value: u64) -> String {
        let value = value.to_string();
        let replaced = [
            (
                "<float_array id=\"t-positions-array\" count=\"12\">",
                format!("<float_array id=\"t-positions-array\" count=\"{value}\">"),
            ),
            (
                "accessor source=\"#t-positions-array\" count=\"4\"",
                format!("accessor source=\"#t-positions-array\" count=\"{value}\""),
            ),
            ("stride=\"3\"", format!("stride=\"{value}\"")),
            (
                "<triangles count=\"4\">",
                format!("<triangles count=\"{value}\">"),
            ),
            ("offset=\"0\"", format!("offset=\"{value}\"")),
            ("<p>0 2 1 ", format!("<p>{value} 2 1 ")),
        ];
        let (from, to) = &replaced[field % replaced.len()];
        TETRAHEDRON_DAE_MM.replacen(from, to, 1)
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// Any count, stride, offset or index, up to 2⁶⁴: an error or a mesh, never a panic or
        /// an abort, in bounded memory (the file is a few hundred bytes).
        #[test]
        fn hostile_collada_numbers_are_errors_not_aborts(
            field in 0usize..6,
            value in proptest::prop_oneof![0u64..64, 1u64 << 31..1u64 << 33, proptest::prelude::any::<u64>()],
        ) {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("t.dae");
            std::fs::write(&path, tetrahedron_with(field, value)).unwrap();
            match read_mesh(&path) {
                Ok(points) => proptest::prop_assert!(points.len() <= 4),
                Err(e) => proptest::prop_assert!(e.reason.contains("t.dae"), "{}", e),
            }
        }
    }

    #[test]
    fn the_papers_collada_probes_are_refused_with_the_number() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.dae");
        for (field, value, what) in [
            (3, 4_000_000_000, "count"),
            (0, 4_000_000_000, "count"),
            (1, 3_000_000_000, "count"),
            (2, 4_000_000_000, "stride"),
            (4, 3_000_000_000, "offset"),
            (5, 4_000_000_000, "index 4000000000"),
        ] {
            std::fs::write(&path, tetrahedron_with(field, value)).unwrap();
            let e = read_mesh(&path).unwrap_err().reason;
            assert!(e.contains(what) && e.contains("damaged or crafted"), "{e}");
        }
        std::fs::write(&path, tetrahedron_with(3, 4)).unwrap();
        assert_eq!(
            read_mesh(&path).unwrap().len(),
            4,
            "the untouched file still reads"
        );
    }

    /// A unit tetrahedron written in millimetres (`<unit meter="0.001">`, coordinates 1000).
    const TETRAHEDRON_DAE_MM: &str = r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="millimeter" meter="0.001"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="t-mesh" name="t">
      <mesh>
        <source id="t-positions">
          <float_array id="t-positions-array" count="12">0 0 0 1000 0 0 0 1000 0 0 0 1000</float_array>
          <technique_common>
            <accessor source="#t-positions-array" count="4" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="t-vertices"><input semantic="POSITION" source="#t-positions"/></vertices>
        <triangles count="4">
          <input semantic="VERTEX" source="#t-vertices" offset="0"/>
          <p>0 2 1 0 1 3 0 3 2 1 2 3</p>
        </triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="Scene" name="Scene">
      <node id="t" name="t"><instance_geometry url="#t-mesh"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#Scene"/></scene>
</COLLADA>
"##;

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Whatever the bytes, a mesh file of any of the three formats reads or is an error:
        /// never a panic.
        #[test]
        fn garbage_mesh_files_are_errors_not_panics(
            bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..400),
            format in 0usize..3,
            text_like in proptest::prelude::any::<bool>(),
        ) {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join(format!("m.{}", MESH_FORMATS[format]));
            // Half the cases are printable, to reach the text parsers' insides.
            let bytes: Vec<u8> = if text_like {
                let alphabet = b"v f 0123456789.-e\nfacet vertex outer loop <>/=\"";
                bytes.iter().map(|b| alphabet[*b as usize % alphabet.len()]).collect()
            } else {
                bytes
            };
            std::fs::write(&path, &bytes).unwrap();
            let _ = read_mesh(&path);
        }
    }

    #[test]
    fn truncated_empty_and_unknown_files_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.stl");
        std::fs::write(&path, [0xffu8; 90]).unwrap();
        let message = read_mesh(&path).unwrap_err().reason;
        assert!(message.contains("bad.stl"), "{message}");
        std::fs::write(&path, "solid x\nendsolid x\n").unwrap();
        assert!(read_mesh(&path)
            .unwrap_err()
            .reason
            .contains("no triangles"));
        std::fs::write(&path, "").unwrap();
        let empty = read_mesh(&path).unwrap_err().reason;
        assert!(
            empty.contains("bad.stl is empty (0 bytes)"),
            "an empty file is called empty: {empty}"
        );
        let ply = dir.path().join("m.ply");
        std::fs::write(&ply, "ply\n").unwrap();
        assert!(read_mesh(&ply)
            .unwrap_err()
            .reason
            .contains("not a mesh format"));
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
        let missing = resolve(url, &elsewhere, &PackagePaths::default())
            .unwrap_err()
            .reason;
        assert!(missing.contains("--package-path"), "{missing}");
        let no_file = resolve(
            "package://my_robot_description/meshes/wheel.stl",
            &pkg.join("urdf"),
            &PackagePaths::default(),
        )
        .unwrap_err()
        .reason;
        assert!(
            no_file.contains("meshes/wheel.stl there does not exist"),
            "{no_file}"
        );
    }
}
