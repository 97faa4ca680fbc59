//! Robot descriptions: a URDF parsed, checked and given the roles of a differential-drive mobile
//! manipulator (driven wheels, casters, arm, end effector).
//!
//! [`Description::from_urdf_file`] reads a URDF; [`roles::RoleOverrides`] names roles that detection
//! cannot decide (from command-line flags or a `<robot>.mobman.toml` sidecar file next to the URDF).

mod error;
pub mod mesh;
pub mod roles;
mod urdf;
pub mod xacro;

pub use error::DescriptionError;
pub use roles::{Named, RoleOrigin, RoleOverrides, RoleSource, RoleTable, Roles, Wheel};

/// Where a robot was loaded from: its URDF and the roles named for it, everything
/// [`Description::from_urdf_file_with`] needs to load it again as it was (a run records it).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotSource {
    /// The URDF file.
    pub urdf: std::path::PathBuf,
    /// The roles named for it (by a scenario's `[robot.roles]` and the command line).
    pub roles: RoleOverrides,
}

impl RobotSource {
    /// Loads the robot again.
    pub fn load(&self) -> Result<Description, DescriptionError> {
        Description::from_urdf_file_with(&self.urdf, &self.roles)
    }
}

/// How a robot was loaded, enough to load it again without its files' folder and without
/// running anything: the URDF text as parsed (a `.xacro` already expanded), the roles as merged
/// from the sidecar file and the caller, and the file each mesh name resolved to. A run folder
/// keeps it (`robot.urdf` and `robot.json`), and every reader of the folder loads the robot
/// from it ([`Description::from_provenance`]), never expanding a `.xacro` again.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Provenance {
    /// The file it was read from.
    pub source: String,
    /// The URDF text parsed (not serialized: `robot.urdf` holds it).
    #[serde(skip)]
    pub urdf: std::sync::Arc<str>,
    /// The roles, merged.
    pub roles: RoleOverrides,
    /// Each mesh file name as written in the URDF, and the file it resolved to.
    pub meshes: std::collections::BTreeMap<String, std::path::PathBuf>,
}

use crate::spatial::{Placement, RigidInertia};
use nalgebra::{Unit, Vector3};
use std::sync::Arc;

/// A collision primitive of a link.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A box with full side lengths (x, y, z).
    Box {
        /// Side lengths, m.
        size: Vector3<f64>,
    },
    /// A cylinder along the local z axis.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length, m.
        length: f64,
    },
    /// A capsule along the local z axis.
    Capsule {
        /// Radius, m.
        radius: f64,
        /// Length of the cylindrical part, m.
        length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// A mesh file.
    Mesh {
        /// The mesh file name as written in the URDF.
        filename: String,
        /// Scale factors.
        scale: Vector3<f64>,
        /// Its distinct vertices in the collision frame, scaled (read from STL files), or why
        /// there are none (unresolved path, unsupported format, not loaded from a string).
        points: Result<Arc<Vec<Vector3<f64>>>, String>,
        /// Its triangles, as indices into `points` (empty when the mesh was not read).
        triangles: Arc<Vec<[u32; 3]>>,
    },
}

impl Shape {
    /// Points on the surface of the shape in its own frame, enough for its projected outline
    /// and its bounding box (corners of a box, rings of 16 around cylinders, capsules and
    /// spheres, a mesh's vertices); none for a mesh that could not be read.
    pub fn surface_points(&self) -> Vec<Vector3<f64>> {
        let mut local = Vec::new();
        let ring = |r: f64, z: f64, out: &mut Vec<Vector3<f64>>| {
            for k in 0..16 {
                let a = std::f64::consts::TAU * k as f64 / 16.0;
                out.push(Vector3::new(r * a.cos(), r * a.sin(), z));
            }
        };
        match self {
            &Shape::Box { size } => {
                for sx in [-0.5, 0.5] {
                    for sy in [-0.5, 0.5] {
                        for sz in [-0.5, 0.5] {
                            local.push(Vector3::new(sx * size.x, sy * size.y, sz * size.z));
                        }
                    }
                }
            }
            &Shape::Cylinder { radius, length } => {
                ring(radius, -0.5 * length, &mut local);
                ring(radius, 0.5 * length, &mut local);
            }
            &Shape::Capsule { radius, length } => {
                for z in [
                    -0.5 * length - radius,
                    -0.5 * length,
                    0.5 * length,
                    0.5 * length + radius,
                ] {
                    let r = if z.abs() > 0.5 * length {
                        0.3 * radius
                    } else {
                        radius
                    };
                    ring(r, z, &mut local);
                }
            }
            &Shape::Sphere { radius } => {
                ring(radius, 0.0, &mut local);
                for k in 0..16 {
                    let a = std::f64::consts::TAU * k as f64 / 16.0;
                    local.push(Vector3::new(radius * a.cos(), 0.0, radius * a.sin()));
                    local.push(Vector3::new(0.0, radius * a.cos(), radius * a.sin()));
                }
            }
            Shape::Mesh {
                points: Ok(points), ..
            } => local.extend(points.iter()),
            Shape::Mesh { .. } => {}
        }
        local
    }
}

/// A visual element: a shape at a pose in the link frame, with its material's colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// Pose of the shape frame in the link frame.
    pub origin: Placement,
    /// The shape (a mesh's triangles are read as a collision mesh's are).
    pub shape: Shape,
    /// The material's colour, RGBA in 0–1, if the URDF gives one (inline or by name).
    pub rgba: Option<[f64; 4]>,
}

/// A collision element: a shape at a pose in the link frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    /// Pose of the shape frame in the link frame.
    pub origin: Placement,
    /// The shape.
    pub shape: Shape,
}

/// A URDF link.
#[derive(Clone, Debug)]
pub struct Link {
    /// The link name.
    pub name: String,
    /// Inertia about the link frame origin, link axes (zero when the link has no `<inertial>`).
    pub inertia: RigidInertia,
    /// Collision elements.
    pub collisions: Vec<Collision>,
    /// Visual elements (what the 3D view draws; the plants use the collisions only).
    pub visuals: Vec<Visual>,
}

/// The type of a joint, with its axis (unit, in the joint frame) where it has one.
#[derive(Clone, Debug, PartialEq)]
pub enum JointKind {
    /// No relative motion.
    Fixed,
    /// Rotation about `axis` between limits.
    Revolute {
        /// Unit axis in the joint frame.
        axis: Unit<Vector3<f64>>,
        /// Lower limit, rad.
        lower: f64,
        /// Upper limit, rad.
        upper: f64,
    },
    /// Unlimited rotation about `axis`.
    Continuous {
        /// Unit axis in the joint frame.
        axis: Unit<Vector3<f64>>,
    },
    /// Translation along `axis` between limits.
    Prismatic {
        /// Unit axis in the joint frame.
        axis: Unit<Vector3<f64>>,
        /// Lower limit, m.
        lower: f64,
        /// Upper limit, m.
        upper: f64,
    },
}

impl JointKind {
    /// The joint axis, if the joint moves.
    pub fn axis(&self) -> Option<Unit<Vector3<f64>>> {
        match self {
            JointKind::Fixed => None,
            JointKind::Revolute { axis, .. }
            | JointKind::Continuous { axis }
            | JointKind::Prismatic { axis, .. } => Some(*axis),
        }
    }

    /// Whether the joint moves.
    pub fn is_movable(&self) -> bool {
        !matches!(self, JointKind::Fixed)
    }

    /// The URDF type name.
    pub fn type_name(&self) -> &'static str {
        match self {
            JointKind::Fixed => "fixed",
            JointKind::Revolute { .. } => "revolute",
            JointKind::Continuous { .. } => "continuous",
            JointKind::Prismatic { .. } => "prismatic",
        }
    }
}

/// `<mimic joint multiplier offset>`: `q = multiplier · q_master + offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mimic {
    /// The joint followed.
    pub joint: String,
    /// Multiplier (URDF default 1).
    pub multiplier: f64,
    /// Offset (URDF default 0).
    pub offset: f64,
}

/// A URDF joint.
#[derive(Clone, Debug)]
pub struct Joint {
    /// The joint name.
    pub name: String,
    /// Type and axis.
    pub kind: JointKind,
    /// Index of the parent link in [`Description::links`].
    pub parent: usize,
    /// Index of the child link in [`Description::links`].
    pub child: usize,
    /// Pose of the joint frame (= child link frame at zero displacement) in the parent link frame.
    pub origin: Placement,
    /// `<limit effort>`, N m or N (infinite when not given).
    pub effort_limit: f64,
    /// `<limit velocity>`, rad/s or m/s (infinite when not given).
    pub velocity_limit: f64,
    /// `<dynamics damping>` (recorded; not used by the analytic model).
    pub damping: f64,
    /// `<dynamics friction>` (recorded; not used by the analytic model).
    pub friction: f64,
    /// `<mimic>`, if any.
    pub mimic: Option<Mimic>,
}

/// What a [`Note`] is about: what `mobman check` and Python read without parsing its text.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NoteKind {
    /// A non-physical inertia made physical by the smallest change (`--repair-inertia`).
    InertiaRepair,
    /// A link that moves without mass given a small bead of mass.
    MassGiven,
    /// A mesh that was not drawn or not used, and why.
    Mesh,
    /// A role loading chose or was given (wheels, casters, arm, end effector).
    Role,
    /// A `<transmission>` whose gear ratio could not be used.
    Transmission,
}

/// One thing loading decided, repaired or could not use: its kind and its sentence.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Note {
    /// What it is about.
    pub kind: NoteKind,
    /// The sentence `mobman inspect` prints.
    pub text: String,
}

impl Note {
    /// A note of `kind` saying `text`.
    pub fn new(kind: NoteKind, text: impl Into<String>) -> Self {
        Self {
            kind,
            text: text.into(),
        }
    }

    /// Whether loading changed the robot's mass properties (an inertia repaired, a mass given).
    pub fn is_mass_repair(&self) -> bool {
        matches!(self.kind, NoteKind::InertiaRepair | NoteKind::MassGiven)
    }
}

impl std::fmt::Display for Note {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

/// A parsed and checked URDF, with the roles of a differential-drive mobile manipulator.
#[derive(Clone, Debug)]
pub struct Description {
    /// Where it came from (a file path, or `<string>`).
    pub source: String,
    /// `<robot name>`.
    pub robot_name: String,
    /// Links in document order.
    pub links: Vec<Link>,
    /// Joints in document order.
    pub joints: Vec<Joint>,
    /// Index of the root link.
    pub root: usize,
    /// The roles: wheels, casters, arm, end effector.
    pub roles: Roles,
    /// What loading decided or repaired and what it could not use, one sentence each (meshes
    /// not read, inertias repaired, roles detection chose); `mobman inspect` prints them.
    pub notes: Vec<Note>,
    /// How it was loaded, to load it again as it was (a run folder keeps it).
    pub provenance: Provenance,
    /// The gear ratio of each joint a URDF `<transmission>` drives alone (its
    /// `<mechanicalReduction>`, as a magnitude), by joint name: what a scenario's `[actuators]`
    /// entry takes when it gives no `gear_ratio`.
    pub transmissions: std::collections::BTreeMap<String, f64>,
}

/// Whether the caller or the sidecar asked for inertia repair.
fn repair_requested(overrides: &RoleOverrides) -> bool {
    overrides.repair_inertia.as_ref().is_some_and(|n| n.value)
}

/// Reads the geometry of every mesh collision (STL, COLLADA, OBJ), resolving `package://` paths; a mesh
/// that cannot be read keeps the reason and gets a note.
fn load_meshes(
    tree: &mut urdf::Tree,
    resolve: &dyn Fn(&str) -> Result<std::path::PathBuf, mesh::MeshError>,
) -> std::collections::BTreeMap<String, std::path::PathBuf> {
    let mut resolved = std::collections::BTreeMap::new();
    // Links whose meshes were not used, per reason (a missing package is one note, not one per link).
    let mut unused: Vec<(String, Vec<String>)> = Vec::new();
    // Links whose visual meshes were not read (drawn from their collisions instead).
    let mut undrawn: Vec<(String, Vec<String>)> = Vec::new();
    for link in &mut tree.links {
        let name = link.name.clone();
        let shapes = link
            .collisions
            .iter_mut()
            .map(|c| (&mut c.shape, false))
            .chain(link.visuals.iter_mut().map(|v| (&mut v.shape, true)));
        for (shape, visual) in shapes {
            let Shape::Mesh {
                filename,
                scale,
                points,
                triangles,
            } = shape
            else {
                continue;
            };
            let mut found = None;
            let loaded = resolve(filename).and_then(|path| {
                resolved.insert(filename.clone(), path.clone());
                found = Some(path.display().to_string());
                mesh::read_triangles(&path)
            });
            match loaded {
                Ok(m) => {
                    *points = Ok(Arc::new(
                        m.vertices.iter().map(|v| v.component_mul(scale)).collect(),
                    ));
                    *triangles = Arc::new(m.triangles);
                }
                Err(mesh::MeshError { reason: original }) => {
                    // The reason without the file's name (the names are listed after it), so
                    // that links sharing one reason are one note: the resolved path where it
                    // was found, else the name as the URDF writes it.
                    let named = found.as_deref().unwrap_or(filename.as_str());
                    let why = original.replace(named, "the file");
                    let entry = format!("{name} ({filename})");
                    let list = if visual { &mut undrawn } else { &mut unused };
                    match list.iter_mut().find(|(w, _)| *w == why) {
                        Some((_, links)) => links.push(entry),
                        None => list.push((why, vec![entry])),
                    }
                    *points = Err(original);
                }
            }
        }
    }
    for (why, links) in undrawn {
        tree.notes.push(Note::new(
            NoteKind::Mesh,
            format!(
                "visual meshes not drawn (the 3D view draws those links' collisions) of links {}: \
             {why}",
                links.join(", ")
            ),
        ));
    }
    for (why, links) in unused {
        tree.notes.push(Note::new(NoteKind::Mesh, format!(
            "collision meshes not used (no Rapier collider, no radius, no outline) of links {}: {why}",
            links.join(", ")
        )));
    }
    resolved
}

impl Description {
    /// Reads and checks a URDF file, detecting the roles (and reading `<stem>.mobman.toml` next to
    /// it, if present, for roles named there).
    ///
    /// # Example
    ///
    /// ```
    /// use mobman::description::Description;
    ///
    /// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch4.urdf");
    /// let d = Description::from_urdf_file(urdf)?;
    /// assert_eq!(d.joints[d.roles.right_wheel.joint].name, "right_wheel_joint");
    /// assert_eq!(d.roles.arm.len(), 3);
    /// assert!((d.roles.right_wheel.radius - 0.075).abs() < 1e-12);
    /// # Ok::<(), mobman::description::DescriptionError>(())
    /// ```
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Self, DescriptionError> {
        Self::from_urdf_file_with(path, &RoleOverrides::default())
    }

    /// As [`Description::from_urdf_file`], with roles named by the caller (these take precedence
    /// over the sidecar file, which takes precedence over detection).
    pub fn from_urdf_file_with(
        path: impl AsRef<std::path::Path>,
        overrides: &RoleOverrides,
    ) -> Result<Self, DescriptionError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let sidecar_path = roles::sidecar_path(path);
        let mut merged = roles::RoleOverrides::from_sidecar(&sidecar_path)?.unwrap_or_default();
        merged.merge_from(overrides);
        // A missing file is that, whatever its name; an existing xacro file is expanded.
        let is_xacro = path.extension().is_some_and(|e| e == "xacro");
        let text = if is_xacro && path.exists() {
            xacro::expand(path, &merged.xacro_args, &merged.package_paths)?
        } else {
            crate::safety::files::read_input(path, "a URDF").map_err(|source| {
                DescriptionError::Io {
                    file: file.clone(),
                    source,
                }
            })?
        };
        let mut tree = urdf::parse(&text, &file, repair_requested(&merged))?;
        let folder = path.parent().unwrap_or(std::path::Path::new("."));
        let packages = merged.package_paths.clone();
        let meshes = load_meshes(&mut tree, &|name| mesh::resolve(name, folder, &packages));
        let absolute = |p: std::path::PathBuf| std::fs::canonicalize(&p).unwrap_or(p);
        let provenance = Provenance {
            source: std::fs::canonicalize(path)
                .map_or_else(|_| file.clone(), |p| p.display().to_string()),
            urdf: text.into(),
            roles: merged.clone(),
            meshes: meshes.into_iter().map(|(k, v)| (k, absolute(v))).collect(),
        };
        let mut description =
            Self::finish(tree, file, &merged, &sidecar_path.display().to_string())?;
        description.provenance = provenance;
        Ok(description)
    }

    /// The robot as `provenance` recorded it (a run folder's `robot.urdf` and `robot.json`):
    /// its text parsed with its merged roles, each mesh read from the file it resolved to when
    /// the run loaded it. Nothing is expanded or searched: a mesh the record does not name is
    /// left without geometry, with a note. `source` names it in messages.
    pub fn from_provenance(
        provenance: &Provenance,
        source: &str,
    ) -> Result<Self, DescriptionError> {
        let roles = &provenance.roles;
        let mut tree = urdf::parse(&provenance.urdf, source, repair_requested(roles))?;
        load_meshes(&mut tree, &|name| {
            provenance
                .meshes
                .get(name)
                .cloned()
                .ok_or_else(|| format!("the run's record names no file for the mesh {name}").into())
        });
        let mut description = Self::finish(tree, source.to_string(), roles, "robot.json")?;
        description.provenance = provenance.clone();
        Ok(description)
    }

    /// Parses a URDF given as a string (`source` names it in messages).
    pub fn from_urdf_str(
        text: &str,
        source: &str,
        overrides: &RoleOverrides,
    ) -> Result<Self, DescriptionError> {
        let tree = urdf::parse(text, source, repair_requested(overrides))?;
        let mut description = Self::finish(
            tree,
            source.to_string(),
            overrides,
            "a <robot>.mobman.toml file next to the URDF",
        )?;
        description.provenance = Provenance {
            source: source.to_string(),
            urdf: text.into(),
            roles: overrides.clone(),
            meshes: Default::default(),
        };
        Ok(description)
    }

    fn finish(
        tree: urdf::Tree,
        source: String,
        overrides: &RoleOverrides,
        sidecar: &str,
    ) -> Result<Self, DescriptionError> {
        let mut description = Description {
            source,
            robot_name: tree.robot_name,
            links: tree.links,
            joints: tree.joints,
            root: tree.root,
            roles: Roles::default(),
            notes: tree.notes,
            provenance: Provenance::default(),
            transmissions: tree.transmissions,
        };
        let (roles, role_notes) = roles::assign(&description, overrides, sidecar)?;
        description.roles = roles;
        let role_notes = role_notes.into_iter().map(|t| Note::new(NoteKind::Role, t));
        description.notes.extend(role_notes);
        let repaired = urdf::check_inertias(&mut description, repair_requested(overrides))?;
        description.notes.extend(repaired);
        Ok(description)
    }

    /// Index of the joint with this name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Index of the link with this name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// The joint whose child is `link`, if any (none for the root).
    pub fn parent_joint(&self, link: usize) -> Option<usize> {
        self.joints.iter().position(|j| j.child == link)
    }

    /// Joints whose parent is `link`, in document order.
    pub fn child_joints(&self, link: usize) -> impl Iterator<Item = usize> + '_ {
        self.joints
            .iter()
            .enumerate()
            .filter(move |(_, j)| j.parent == link)
            .map(|(i, _)| i)
    }

    /// Pose of every link frame in the root link frame with every joint at zero.
    pub fn zero_poses(&self) -> Vec<Placement> {
        let mut poses = vec![Placement::identity(); self.links.len()];
        for link in self.topological_links() {
            if let Some(j) = self.parent_joint(link) {
                let joint = &self.joints[j];
                poses[link] = poses[joint.parent].compose(&joint.origin);
            }
        }
        poses
    }

    /// Links ordered parents before children, depth first in document order.
    pub fn topological_links(&self) -> Vec<usize> {
        let mut order = Vec::with_capacity(self.links.len());
        let mut stack = vec![self.root];
        while let Some(link) = stack.pop() {
            order.push(link);
            let children: Vec<usize> = self
                .child_joints(link)
                .map(|j| self.joints[j].child)
                .collect();
            stack.extend(children.into_iter().rev());
        }
        order
    }

    /// Whether `ancestor` is on the path from the root to `link` (a link is its own ancestor).
    pub fn is_ancestor(&self, ancestor: usize, link: usize) -> bool {
        let mut current = link;
        loop {
            if current == ancestor {
                return true;
            }
            match self.parent_joint(current) {
                Some(j) => current = self.joints[j].parent,
                None => return false,
            }
        }
    }

    /// The joints on the path from the root to `link`, root first.
    pub fn path_joints(&self, link: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut current = link;
        while let Some(j) = self.parent_joint(current) {
            path.push(j);
            current = self.joints[j].parent;
        }
        path.reverse();
        path
    }

    /// The link that `link` is rigidly attached to through fixed joints (itself if its parent
    /// joint moves, the root for links fixed to the root).
    pub fn rigid_owner(&self, link: usize) -> usize {
        let mut current = link;
        while let Some(j) = self.parent_joint(current) {
            if self.joints[j].kind.is_movable() && !self.roles.locked_joints.contains(&j) {
                return current;
            }
            current = self.joints[j].parent;
        }
        current
    }

    /// The support points of the casters in the root link frame, on the ground: the centre of
    /// each caster's lowest collision shape at the zero configuration, or, for a mesh (a base
    /// whose mesh holds the casters), every vertex within 2 mm of its lowest point, at least
    /// 1 cm apart.
    pub fn caster_support_points(&self) -> Vec<Vector3<f64>> {
        self.caster_supports().into_iter().map(|(_, p)| p).collect()
    }

    /// [`Description::caster_support_points`] with their names: the caster link's, or
    /// `<link>.<k>` (k from 1) for the several points of one mesh; then the declared supports
    /// (`<link>.support<k>`, below their balls' centres).
    pub fn caster_supports(&self) -> Vec<(String, Vector3<f64>)> {
        let poses = self.zero_poses();
        let mut supports: Vec<(String, Vector3<f64>)> = Vec::new();
        for &link in &self.roles.casters {
            let name = &self.links[link].name;
            let lowest = self.links[link]
                .collisions
                .iter()
                .map(|c| poses[link].compose(&c.origin))
                .min_by(|a, b| a.translation.z.total_cmp(&b.translation.z));
            let Some(pose) = lowest else {
                continue;
            };
            let mesh_points: Option<Vec<Vector3<f64>>> = self.links[link]
                .collisions
                .iter()
                .find_map(|c| match &c.shape {
                    Shape::Mesh {
                        points: Ok(points), ..
                    } => {
                        let pose = poses[link].compose(&c.origin);
                        Some(points.iter().map(|p| pose.transform_point(p)).collect())
                    }
                    _ => None,
                });
            match mesh_points {
                Some(points) => {
                    let low = points.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
                    let mut own: Vec<Vector3<f64>> = Vec::new();
                    for p in points.iter().filter(|p| p.z <= low + 2e-3) {
                        if supports
                            .iter()
                            .map(|(_, s)| s)
                            .chain(&own)
                            .all(|s| (s.xy() - p.xy()).norm() >= 1e-2)
                        {
                            own.push(Vector3::new(p.x, p.y, 0.0));
                        }
                    }
                    let several = own.len() > 1;
                    for (k, p) in own.into_iter().enumerate() {
                        let label = if several {
                            format!("{name}.{}", k + 1)
                        } else {
                            name.clone()
                        };
                        supports.push((label, p));
                    }
                }
                None => {
                    let p = pose.translation;
                    supports.push((name.clone(), Vector3::new(p.x, p.y, 0.0)));
                }
            }
        }
        for s in &self.roles.supports {
            let p = poses[s.link].transform_point(&s.center);
            supports.push((s.name.clone(), Vector3::new(p.x, p.y, 0.0)));
        }
        supports
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.inertia.mass).sum()
    }
}
