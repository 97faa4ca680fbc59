//! Roles of a differential-drive mobile manipulator: which joints are the driven wheels, which
//! links are casters, which joints form the arm and which link is its end effector.
//!
//! Detection rules (each can be overridden by name, see [`RoleOverrides`]):
//! - **Driven wheels**: continuous joints whose parent is rigidly part of the platform (the root
//!   link and everything fixed to it), whose axis is horizontal within 0.02 (|a_z| ≤ 0.02, so that
//!   `rpy = 1.57` passes) and whose child carries a sphere or a cylinder along the joint axis; the
//!   radius is that shape's. Exactly one coaxial pair must qualify; the left wheel is the one with
//!   the larger y in the root frame.
//! - **Casters**: links other than the wheels, at most two movable joints from the platform, whose
//!   collision shapes reach the ground plane of the wheels (within 2 mm) at the zero configuration.
//!   Movable joints on the way to a caster (swivels, caster wheels) are *locked*: the analytic
//!   model treats them as fixed, since casters are passive supports that carry load and do not
//!   change the no-slip dynamics.
//! - **Arm**: the remaining movable joints, not counting mimic joints. The arm is the longest
//!   chain common to every branch that contains such joints; trailing gripper joints (mimicked
//!   by another joint, or named `*finger*`/`*gripper*`) are not part of it. The end effector is the
//!   deepest link that only the arm joints move; among equally deep links one named like
//!   `tool`, `tcp`, `ee`, `end_effector` or `grasp` wins, otherwise the last arm link.
//! - **Other joints**: movable joints in none of these roles (gripper fingers, a pan-tilt head).
//!   They stay coordinates of the model; mimic joints follow their master.

use super::{Description, DescriptionError, JointKind, Shape};
use crate::diagnostics::{closest, toml_message};
use crate::spatial::Placement;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Largest |z| of a unit axis still taken as horizontal.
pub const HORIZONTAL_AXIS_TOLERANCE: f64 = 0.02;
/// Largest angle (rad) between two wheel axes still taken as coaxial.
pub const COAXIAL_ANGLE_TOLERANCE: f64 = 0.02;
/// Largest distance (m) of a wheel centre from the other wheel's axis line.
pub const COAXIAL_OFFSET_TOLERANCE: f64 = 2e-3;
/// Largest height (m) above the ground plane at which a collision shape counts as a support.
pub const GROUND_CONTACT_TOLERANCE: f64 = 2e-3;

/// Where a role came from.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum RoleSource {
    /// Found by the detection rules.
    #[default]
    Detected,
    /// Named by the user, where it says (a flag, a table in a file, a caller).
    Named(RoleOrigin),
}

impl std::fmt::Display for RoleSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RoleSource::Detected => write!(f, "detected"),
            RoleSource::Named(origin) => write!(f, "named in {origin}"),
        }
    }
}

/// A driven wheel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Wheel {
    /// Index of the wheel joint in [`Description::joints`].
    pub joint: usize,
    /// Rolling radius, m.
    pub radius: f64,
    /// Wheel centre in the root link frame (zero configuration).
    pub center: Vector3<f64>,
    /// Joint axis in the root link frame (its URDF direction: positive rotation about it).
    pub axis: Vector3<f64>,
}

/// The roles of a description.
#[derive(Clone, Debug, Default)]
pub struct Roles {
    /// The right driven wheel (the report's q1).
    pub right_wheel: Wheel,
    /// The left driven wheel (the report's q2).
    pub left_wheel: Wheel,
    /// Where the right wheel came from.
    pub right_wheel_source: RoleSource,
    /// Where the left wheel came from.
    pub left_wheel_source: RoleSource,
    /// Where the wheel radius came from.
    pub radius_source: RoleSource,
    /// Height of the ground plane in the root link frame (negative when the root is above it).
    pub ground_height: f64,
    /// Caster (passive support) links.
    pub casters: Vec<usize>,
    /// Where the casters came from.
    pub casters_source: RoleSource,
    /// Movable joints locked (treated as fixed) by the analytic model: caster swivels and wheels.
    pub locked_joints: Vec<usize>,
    /// The arm joints, from the platform to the end effector.
    pub arm: Vec<usize>,
    /// The end-effector link, if there is an arm.
    pub end_effector: Option<usize>,
    /// Where the end effector came from.
    pub end_effector_source: RoleSource,
    /// Movable joints in no other role (not locked, not mimic): gripper fingers and the like.
    pub other_joints: Vec<usize>,
    /// Supports declared for casters that exist only in meshes or not at all.
    pub supports: Vec<Support>,
}

/// A declared support, resolved: a frictionless ball on a link fixed to the platform.
#[derive(Clone, Debug, PartialEq)]
pub struct Support {
    /// Its name (`<link>.support<k>`, k from 1).
    pub name: String,
    /// The link it is on.
    pub link: usize,
    /// The ball's centre in the link frame, m.
    pub center: Vector3<f64>,
    /// The ball's radius, m.
    pub radius: f64,
}

/// A support as a sidecar or a scenario declares it:
/// `supports = [{ link = "base_link", xyz = [-0.2, 0.0, -0.03], radius = 0.02 }]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeclaredSupport {
    /// The link (fixed to the platform) that carries it.
    pub link: String,
    /// The centre of its ball in the link frame, m.
    pub xyz: [f64; 3],
    /// The ball's radius, m (its bottom should touch the ground).
    pub radius: f64,
}

/// A role value with where it came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Named<T> {
    /// The value.
    pub value: T,
    /// Where it was given (`--right-wheel`, `robot.mobman.toml`).
    pub origin: RoleOrigin,
}

/// Where a named role was given: what error messages and `inspect` say of it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RoleOrigin {
    /// A command-line flag (`--end-effector`).
    Flag(String),
    /// A table of roles in a file: a scenario's `[robot.roles]`, a sidecar file's `[roles]`.
    Table {
        /// The file.
        file: String,
        /// The table (`robot.roles`, `roles`).
        table: String,
    },
    /// A caller of the library (`Python roles`, `mobman check`).
    Caller(String),
}

impl RoleOrigin {
    /// Where the role `role` was given: `--end-effector`, `scenario.toml: [robot.roles]
    /// end_effector`, `robot.mobman.toml: [roles] end_effector`, `Python roles: end_effector`.
    pub fn of_role(&self, role: &str) -> String {
        match self {
            RoleOrigin::Flag(flag) => flag.clone(),
            RoleOrigin::Table { file, table } => format!("{file}: [{table}] {role}"),
            RoleOrigin::Caller(who) => format!("{who}: {role}"),
        }
    }
}

impl RoleOrigin {
    /// The folder paths in its table are relative to: the table's file's, else the current one.
    fn folder(&self) -> std::path::PathBuf {
        match self {
            RoleOrigin::Table { file, .. } => Path::new(file)
                .parent()
                .unwrap_or(Path::new("."))
                .to_path_buf(),
            RoleOrigin::Flag(_) | RoleOrigin::Caller(_) => std::path::PathBuf::from("."),
        }
    }
}

impl std::fmt::Display for RoleOrigin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RoleOrigin::Flag(flag) => f.write_str(flag),
            RoleOrigin::Table { file, table } => write!(f, "{file}: [{table}]"),
            RoleOrigin::Caller(who) => f.write_str(who),
        }
    }
}

/// Roles named by the user, overriding detection (recorded in a run's `summary.json`, so that
/// `animate` loads the robot as the run did).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RoleOverrides {
    /// Right wheel joint name.
    pub right_wheel: Option<Named<String>>,
    /// Left wheel joint name.
    pub left_wheel: Option<Named<String>>,
    /// Wheel radius, m (for wheels whose collision is a mesh).
    pub wheel_radius: Option<Named<f64>>,
    /// End-effector link name.
    pub end_effector: Option<Named<String>>,
    /// Caster link names (an empty list: no casters).
    pub casters: Option<Named<Vec<String>>>,
    /// Supports declared for casters that exist only in meshes or not at all.
    #[serde(default)]
    pub supports: Option<Named<Vec<DeclaredSupport>>>,
    /// Repair non-physical inertias instead of refusing them (`--repair-inertia`).
    pub repair_inertia: Option<Named<bool>>,
    /// Folders in which `package://` mesh paths are looked for first (`--package-path`).
    pub package_paths: super::mesh::PackagePaths,
    /// Arguments `name:=value` of a `.xacro` file's expansion (`--xacro-arg`).
    #[serde(default)]
    pub xacro_args: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SidecarFile {
    roles: RoleTable,
}

/// A `[roles]` table as a sidecar file or a scenario's `[robot.roles]` writes it: every key
/// optional, unknown keys rejected.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RoleTable {
    /// Right wheel joint name.
    pub right_wheel: Option<String>,
    /// Left wheel joint name.
    pub left_wheel: Option<String>,
    /// Wheel radius, m.
    pub wheel_radius: Option<f64>,
    /// End-effector link name.
    pub end_effector: Option<String>,
    /// Caster link names.
    pub casters: Option<Vec<String>>,
    /// Supports for casters that exist only in meshes or not at all: frictionless balls on
    /// links fixed to the platform.
    pub supports: Option<Vec<DeclaredSupport>>,
    /// Repair non-physical inertias (the smallest change that makes them physical, printed).
    pub repair_inertia: Option<bool>,
    /// Folders searched first for `package://` meshes (relative to the file's folder).
    pub package_path: Option<Vec<String>>,
    /// Arguments `name:=value` of a `.xacro` robot's expansion.
    pub xacro_args: Option<Vec<String>>,
}

impl RoleTable {
    /// The roles this table names, each with `origin` (where the table is) as its source.
    pub fn overrides(&self, origin: &RoleOrigin) -> RoleOverrides {
        let named = |value: &Option<String>| {
            value.clone().map(|value| Named {
                value,
                origin: origin.clone(),
            })
        };
        RoleOverrides {
            right_wheel: named(&self.right_wheel),
            left_wheel: named(&self.left_wheel),
            wheel_radius: self.wheel_radius.map(|value| Named {
                value,
                origin: origin.clone(),
            }),
            end_effector: named(&self.end_effector),
            casters: self.casters.clone().map(|value| Named {
                value,
                origin: origin.clone(),
            }),
            supports: self.supports.clone().map(|value| Named {
                value,
                origin: origin.clone(),
            }),
            repair_inertia: self.repair_inertia.map(|value| Named {
                value,
                origin: origin.clone(),
            }),
            package_paths: super::mesh::PackagePaths {
                folders: self
                    .package_path
                    .iter()
                    .flatten()
                    .map(|f| origin.folder().join(f))
                    .collect(),
            },
            xacro_args: self.xacro_args.clone().unwrap_or_default(),
        }
    }
}

/// The sidecar file of a URDF: `robot.urdf` → `robot.mobman.toml` in the same folder.
pub fn sidecar_path(urdf: &Path) -> PathBuf {
    let stem = urdf
        .file_stem()
        .map_or_else(|| "robot".into(), |s| s.to_string_lossy().into_owned());
    urdf.with_file_name(format!("{stem}.mobman.toml"))
}

impl RoleOverrides {
    /// Reads a sidecar file, if it exists:
    /// ```toml
    /// [roles]
    /// right_wheel = "wheel_right_joint"
    /// left_wheel = "wheel_left_joint"
    /// wheel_radius = 0.033          # only for mesh wheels
    /// end_effector = "tool0"
    /// casters = ["caster_back_link"]
    /// supports = [{ link = "base_link", xyz = [-0.2, 0.0, -0.03], radius = 0.02 }]
    /// ```
    pub fn from_sidecar(path: &Path) -> Result<Option<Self>, DescriptionError> {
        let file = path.display().to_string();
        let text = match crate::safety::files::read_input(path, "a roles sidecar") {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(source) => return Err(DescriptionError::Io { file, source }),
        };
        let parsed: SidecarFile = toml::from_str(&text).map_err(|e| DescriptionError::Sidecar {
            file: file.clone(),
            message: toml_message(&text, &e),
        })?;
        Ok(Some(parsed.roles.overrides(&RoleOrigin::Table {
            file,
            table: "roles".into(),
        })))
    }

    /// Takes every role that `other` names (`other` wins).
    pub fn merge_from(&mut self, other: &RoleOverrides) {
        if other.right_wheel.is_some() {
            self.right_wheel = other.right_wheel.clone();
        }
        if other.left_wheel.is_some() {
            self.left_wheel = other.left_wheel.clone();
        }
        if other.wheel_radius.is_some() {
            self.wheel_radius = other.wheel_radius.clone();
        }
        if other.end_effector.is_some() {
            self.end_effector = other.end_effector.clone();
        }
        if other.casters.is_some() {
            self.casters = other.casters.clone();
        }
        if other.supports.is_some() {
            self.supports = other.supports.clone();
        }
        if other.repair_inertia.is_some() {
            self.repair_inertia = other.repair_inertia.clone();
        }
        let mut folders = other.package_paths.folders.clone();
        folders.append(&mut self.package_paths.folders);
        self.package_paths.folders = folders;
        // Later arguments win in xacro: the caller's after the sidecar's.
        self.xacro_args.extend(other.xacro_args.iter().cloned());
    }
}

fn lookup_joint(
    d: &Description,
    role: &str,
    named: &Named<String>,
) -> Result<usize, DescriptionError> {
    d.joint_index(&named.value)
        .ok_or_else(|| DescriptionError::UnknownName {
            file: d.source.clone(),
            origin: named.origin.of_role(role),
            element: "joint",
            hint: closest(&named.value, d.joints.iter().map(|j| j.name.as_str())),
            name: named.value.clone(),
        })
}

fn lookup_link(
    d: &Description,
    role: &str,
    name: &str,
    origin: &RoleOrigin,
) -> Result<usize, DescriptionError> {
    d.link_index(name)
        .ok_or_else(|| DescriptionError::UnknownName {
            file: d.source.clone(),
            origin: origin.of_role(role),
            element: "link",
            hint: closest(name, d.links.iter().map(|l| l.name.as_str())),
            name: name.to_string(),
        })
}

/// Links rigidly attached (by fixed joints) to `link`, including itself.
fn rigid_group(d: &Description, link: usize) -> Vec<usize> {
    let mut group = vec![link];
    let mut i = 0;
    while i < group.len() {
        let l = group[i];
        for j in d.child_joints(l) {
            if !d.joints[j].kind.is_movable() {
                group.push(d.joints[j].child);
            }
        }
        i += 1;
    }
    group
}

/// The round collision of a wheel joint's child: (radius, centre in the root frame, which
/// shape gave it). A mesh gives the largest distance of its vertices from the joint axis and
/// the middle of their extent along it.
fn wheel_shape(
    d: &Description,
    poses: &[Placement],
    joint: usize,
    axis_root: &Vector3<f64>,
) -> Option<(f64, Vector3<f64>, String)> {
    let axis_point = poses[d.joints[joint].child].translation;
    let a = axis_root.normalize();
    for link in rigid_group(d, d.joints[joint].child) {
        for c in &d.links[link].collisions {
            let pose = poses[link].compose(&c.origin);
            match &c.shape {
                Shape::Sphere { radius } => {
                    return Some((*radius, pose.translation, "its sphere collision".into()))
                }
                Shape::Cylinder { radius, .. } => {
                    let cylinder_axis = pose.rotation.column(2).into_owned();
                    if cylinder_axis.dot(axis_root).abs() > 0.999 {
                        return Some((*radius, pose.translation, "its cylinder collision".into()));
                    }
                }
                Shape::Mesh {
                    filename,
                    points: Ok(points),
                    ..
                } => {
                    let (mut radius, mut low, mut high) =
                        (0.0_f64, f64::INFINITY, f64::NEG_INFINITY);
                    for p in points.iter() {
                        let r = pose.transform_point(p) - axis_point;
                        let along = a.dot(&r);
                        radius = radius.max((r - a * along).norm());
                        low = low.min(along);
                        high = high.max(along);
                    }
                    let center = axis_point + a * (0.5 * (low + high));
                    return Some((radius, center, format!("its mesh {filename}")));
                }
                _ => {}
            }
        }
    }
    None
}

/// Why a wheel link's meshes gave no radius (for the error message), if it has meshes.
fn mesh_problems(d: &Description, joint: usize) -> String {
    let mut out = String::new();
    for link in rigid_group(d, d.joints[joint].child) {
        for c in &d.links[link].collisions {
            if let Shape::Mesh {
                points: Err(why), ..
            } = &c.shape
            {
                out.push_str(&format!(" (its mesh could not be read: {why})"));
            }
        }
    }
    out
}

/// Lowest point (z in the root frame) of a collision shape at `pose`, `None` for a mesh
/// that could not be read.
pub(crate) fn lowest_point(shape: &Shape, pose: &Placement) -> Option<f64> {
    let r = &pose.rotation;
    let z = pose.translation.z;
    let rz = r.row(2).into_owned();
    match shape {
        &Shape::Sphere { radius } => Some(z - radius),
        &Shape::Box { size } => {
            Some(z - 0.5 * (rz[0].abs() * size.x + rz[1].abs() * size.y + rz[2].abs() * size.z))
        }
        &Shape::Cylinder { radius, length } => {
            let c = rz[2].abs();
            Some(z - 0.5 * length * c - radius * (1.0 - c * c).max(0.0).sqrt())
        }
        &Shape::Capsule { radius, length } => Some(z - 0.5 * length * rz[2].abs() - radius),
        Shape::Mesh { points, .. } => points.as_ref().ok().and_then(|points| {
            points
                .iter()
                .map(|p| pose.transform_point(p).z)
                .min_by(f64::total_cmp)
        }),
    }
}

#[derive(Clone)]
struct WheelCandidate {
    joint: usize,
    radius: f64,
    center: Vector3<f64>,
    axis: Vector3<f64>,
    /// Which shape gave the radius (or "named").
    radius_from: String,
}

fn wheel_candidate(
    d: &Description,
    poses: &[Placement],
    joint: usize,
    radius_override: Option<f64>,
) -> Result<WheelCandidate, String> {
    let j = &d.joints[joint];
    let axis = match j.kind {
        JointKind::Continuous { axis } | JointKind::Revolute { axis, .. } => axis,
        _ => {
            return Err(format!(
                "it is a {} joint, not a rotating one",
                j.kind.type_name()
            ))
        }
    };
    if d.rigid_owner(j.parent) != d.root {
        return Err(format!(
            "its parent link '{}' is not rigidly part of the platform (root link '{}')",
            d.links[j.parent].name, d.links[d.root].name
        ));
    }
    let pose = poses[j.child];
    let axis_root = pose.rotation * axis.into_inner();
    if axis_root.z.abs() > HORIZONTAL_AXIS_TOLERANCE {
        return Err(format!(
            "its axis in the root frame is ({:.4}, {:.4}, {:.4}), not horizontal",
            axis_root.x, axis_root.y, axis_root.z
        ));
    }
    let (radius, center, radius_from) =
        match (radius_override, wheel_shape(d, poses, joint, &axis_root)) {
            (Some(r), Some((_, c, _))) => (r, c, "named".to_string()),
            (Some(r), None) => (r, pose.translation, "named".to_string()),
            (None, Some(found)) => found,
            (None, None) => {
                return Err(format!(
                "its link has no sphere collision, no cylinder collision along the joint axis and \
                 no readable mesh from which to take the radius{}; name the wheel_radius role \
                 (in the sidecar file, in a scenario's [robot.roles] or on the command line)",
                mesh_problems(d, joint)
            ))
            }
        };
    if !(radius > 0.0 && radius.is_finite()) {
        return Err(format!("its radius {radius} is not positive"));
    }
    // The wheel centre is the point of the joint axis line nearest to the shape's centre.
    let a = axis_root.normalize();
    let center = pose.translation + a * a.dot(&(center - pose.translation));
    Ok(WheelCandidate {
        joint,
        radius,
        center,
        axis: axis_root,
        radius_from,
    })
}

/// Why two wheel candidates are not coaxial, or `None` if they are.
fn coaxial_problem(a: &WheelCandidate, b: &WheelCandidate) -> Option<String> {
    let (ua, ub) = (a.axis.normalize(), b.axis.normalize());
    let angle = ua.dot(&ub).abs().min(1.0).acos();
    if angle > COAXIAL_ANGLE_TOLERANCE {
        return Some(format!(
            "their axes differ by {:.2}° (at most {:.2}° allowed)",
            angle.to_degrees(),
            COAXIAL_ANGLE_TOLERANCE.to_degrees()
        ));
    }
    let d = b.center - a.center;
    if d.norm() < 1e-6 {
        return Some("their centres coincide".to_string());
    }
    let offset = (d - ua * ua.dot(&d)).norm();
    if offset > COAXIAL_OFFSET_TOLERANCE {
        return Some(format!(
            "the centre of one is {offset:.4} m off the axis line of the other (at most \
             {COAXIAL_OFFSET_TOLERANCE} m allowed)"
        ));
    }
    None
}

/// Assigns roles: detection, then whatever `overrides` names. Wheels first (they fix the
/// ground plane), then casters (which lock their joints), then the arm among what is left.
pub(super) fn assign(
    d: &Description,
    overrides: &RoleOverrides,
    sidecar: &str,
) -> Result<(Roles, Vec<String>), DescriptionError> {
    let poses = d.zero_poses();
    let pair = wheels(d, &poses, overrides, sidecar)?;
    let wheel_joints = [pair.right.joint, pair.left.joint];
    let (casters, casters_source) =
        casters(d, &poses, overrides, &wheel_joints, pair.ground_height)?;
    let locked_joints = locked_joints(d, &casters);
    let free = |j: usize| {
        d.joints[j].kind.is_movable()
            && d.joints[j].mimic.is_none()
            && !wheel_joints.contains(&j)
            && !locked_joints.contains(&j)
    };
    let (arm, end_effector, end_effector_source) =
        arm(d, overrides, sidecar, &free, &locked_joints)?;
    let other_joints: Vec<usize> = (0..d.joints.len())
        .filter(|&j| free(j) && !arm.contains(&j))
        .collect();
    let names = |joints: &[usize]| -> String {
        joints
            .iter()
            .map(|&j| d.joints[j].name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut notes = vec![format!(
        "driven wheels: right '{}' ({}), left '{}' ({}); radius {:.4} m from {}; track {:.4} m",
        d.joints[pair.right.joint].name,
        pair.right_source,
        d.joints[pair.left.joint].name,
        pair.left_source,
        pair.right.radius,
        pair.right.radius_from,
        (pair.left.center - pair.right.center).norm()
    )];
    let link_names = |links: &[usize]| -> String {
        links
            .iter()
            .map(|&l| d.links[l].name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    notes.push(match casters.as_slice() {
        [] => "no caster: nothing but the two wheels reaches the ground plane at the zero \
               configuration, so the platform rests on its wheels alone (the analytic plants do \
               not mind; on the Rapier plant it tips onto whatever touches first). Name the \
               casters if a link should carry load"
            .to_string(),
        list if list.contains(&d.root) => format!(
            "supports ({casters_source}): {} (the platform's own collision reaches the ground, \
             as casters inside a base mesh do: a frictionless support in the Rapier plant)",
            link_names(list)
        ),
        list => format!("casters ({casters_source}): {}", link_names(list)),
    });
    if !locked_joints.is_empty() {
        notes.push(format!(
            "locked (fixed in the analytic model, free in the Rapier plant): {}",
            names(&locked_joints)
        ));
    }
    match end_effector {
        Some(ee) => notes.push(format!(
            "arm: {} joint(s) {} to the end effector '{}' ({end_effector_source})",
            arm.len(),
            names(&arm),
            d.links[ee].name
        )),
        None => notes.push("no arm: no movable joint outside the wheels and casters".into()),
    }
    if !other_joints.is_empty() {
        notes.push(format!(
            "other joints (held at their initial position unless a scenario drives them): {}",
            names(&other_joints)
        ));
    }
    let mimics: Vec<usize> = (0..d.joints.len())
        .filter(|&j| d.joints[j].mimic.is_some())
        .collect();
    if !mimics.is_empty() {
        notes.push(format!(
            "mimic joints (follow their master): {}",
            names(&mimics)
        ));
    }
    let supports = declared_supports(d, overrides, &locked_joints)?;
    if !supports.is_empty() {
        notes.push(format!(
            "declared supports: {} (frictionless balls in the Rapier plant, support points in \
             the slip plant and in check)",
            supports
                .iter()
                .map(|s| format!("{} on '{}'", s.name, d.links[s.link].name))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let wheel = |c: &WheelCandidate| Wheel {
        joint: c.joint,
        radius: c.radius,
        center: c.center,
        axis: c.axis,
    };
    let roles = Roles {
        right_wheel: wheel(&pair.right),
        left_wheel: wheel(&pair.left),
        right_wheel_source: pair.right_source,
        left_wheel_source: pair.left_source,
        radius_source: pair.radius_source,
        ground_height: pair.ground_height,
        casters,
        casters_source,
        locked_joints,
        arm,
        end_effector,
        end_effector_source,
        other_joints,
        supports,
    };
    Ok((roles, notes))
}

/// The declared supports, each on a link that nothing but locked joints moves against the
/// platform.
fn declared_supports(
    d: &Description,
    overrides: &RoleOverrides,
    locked_joints: &[usize],
) -> Result<Vec<Support>, DescriptionError> {
    let Some(named) = &overrides.supports else {
        return Ok(Vec::new());
    };
    let origin = named.origin.of_role("supports");
    let mut supports = Vec::new();
    for (k, s) in named.value.iter().enumerate() {
        let link = lookup_link(d, "supports", &s.link, &named.origin)?;
        let bad = |reason: String| DescriptionError::BadSupport {
            origin: origin.clone(),
            link: s.link.clone(),
            reason,
        };
        if let Some(j) = d
            .path_joints(link)
            .into_iter()
            .find(|&j| d.joints[j].kind.is_movable() && !locked_joints.contains(&j))
        {
            return Err(bad(format!(
                "moves with joint '{}': a support must be fixed to the platform",
                d.joints[j].name
            )));
        }
        if !(s.radius > 0.0 && s.radius.is_finite()) || s.xyz.iter().any(|x| !x.is_finite()) {
            return Err(bad(format!(
                "needs a finite xyz and a radius > 0 (m), not xyz = {:?}, radius = {}",
                s.xyz, s.radius
            )));
        }
        supports.push(Support {
            name: format!("{}.support{}", s.link, k + 1),
            link,
            center: Vector3::from(s.xyz),
            radius: s.radius,
        });
    }
    Ok(supports)
}

/// The driven wheel pair, checked coaxial, right on −y, on one ground plane.
struct WheelPair {
    right: WheelCandidate,
    left: WheelCandidate,
    right_source: RoleSource,
    left_source: RoleSource,
    radius_source: RoleSource,
    ground_height: f64,
}

fn wheels(
    d: &Description,
    poses: &[Placement],
    overrides: &RoleOverrides,
    sidecar: &str,
) -> Result<WheelPair, DescriptionError> {
    let file = d.source.clone();
    let radius_override = overrides.wheel_radius.as_ref().map(|n| n.value);
    if let Some(r) = &overrides.wheel_radius {
        if !(r.value > 0.0 && r.value.is_finite()) {
            return Err(DescriptionError::Sidecar {
                file: r.origin.to_string(),
                message: format!(
                    "wheel_radius must be a positive length in metres, not {}",
                    r.value
                ),
            });
        }
    }
    let (right, left, right_source, left_source) =
        match (&overrides.right_wheel, &overrides.left_wheel) {
            (Some(r), Some(l)) => {
                let pick = |named: &Named<String>, role: &str| {
                    let joint = lookup_joint(d, role, named)?;
                    wheel_candidate(d, poses, joint, radius_override).map_err(|reason| {
                        DescriptionError::BadWheel {
                            file: file.clone(),
                            joint: named.value.clone(),
                            reason,
                        }
                    })
                };
                (
                    pick(r, "right_wheel")?,
                    pick(l, "left_wheel")?,
                    RoleSource::Named(r.origin.clone()),
                    RoleSource::Named(l.origin.clone()),
                )
            }
            (None, None) => {
                let (right, left) = detect_wheels(d, poses, radius_override, sidecar)?;
                (right, left, RoleSource::Detected, RoleSource::Detected)
            }
            (Some(n), None) | (None, Some(n)) => {
                return Err(DescriptionError::Sidecar {
                    file: n.origin.to_string(),
                    message: "name both right_wheel and left_wheel, or neither".to_string(),
                })
            }
        };
    if let Some(problem) = coaxial_problem(&right, &left) {
        return Err(DescriptionError::WheelsNotCoaxial {
            file,
            right: d.joints[right.joint].name.clone(),
            left: d.joints[left.joint].name.clone(),
            detail: problem,
        });
    }
    if right.center.y >= left.center.y && matches!(right_source, RoleSource::Named(_)) {
        return Err(DescriptionError::BadWheel {
            file,
            joint: d.joints[right.joint].name.clone(),
            reason: format!(
                "the right wheel must be on the −y side of the root frame (x forward, y left, as \
                 ROS REP 103), but it is at y = {:.4} m and the left wheel at y = {:.4} m; swap them",
                right.center.y, left.center.y
            ),
        });
    }
    let ground_right = right.center.z - right.radius;
    let ground_left = left.center.z - left.radius;
    if (ground_right - ground_left).abs() > GROUND_CONTACT_TOLERANCE {
        return Err(DescriptionError::BadWheel {
            file,
            joint: d.joints[left.joint].name.clone(),
            reason: format!(
                "the two wheels do not touch one ground plane: their lowest points are at z = \
                 {ground_right:.4} m and {ground_left:.4} m in the root frame"
            ),
        });
    }
    let radius_source = match &overrides.wheel_radius {
        Some(n) => RoleSource::Named(n.origin.clone()),
        None => RoleSource::Detected,
    };
    Ok(WheelPair {
        right,
        left,
        right_source,
        left_source,
        radius_source,
        ground_height: 0.5 * (ground_right + ground_left),
    })
}

/// The one coaxial pair of continuous, unmimicked wheel candidates (right, left).
fn detect_wheels(
    d: &Description,
    poses: &[Placement],
    radius_override: Option<f64>,
    sidecar: &str,
) -> Result<(WheelCandidate, WheelCandidate), DescriptionError> {
    let file = d.source.clone();
    let mut candidates: Vec<WheelCandidate> = Vec::new();
    let mut refused: Vec<String> = Vec::new();
    for (i, j) in d.joints.iter().enumerate() {
        if !matches!(j.kind, JointKind::Continuous { .. }) || j.mimic.is_some() {
            continue;
        }
        match wheel_candidate(d, poses, i, radius_override) {
            Ok(c) => candidates.push(c),
            Err(why) => refused.push(format!("{}: {why}", j.name)),
        }
    }
    let mut pairs = Vec::new();
    for i in 0..candidates.len() {
        for k in i + 1..candidates.len() {
            if coaxial_problem(&candidates[i], &candidates[k]).is_none() {
                pairs.push((i, k));
            }
        }
    }
    let name = |c: &WheelCandidate| d.joints[c.joint].name.clone();
    match pairs.as_slice() {
        [(i, k)] => {
            let (a, b) = (&candidates[*i], &candidates[*k]);
            Ok(if a.center.y < b.center.y {
                (a.clone(), b.clone())
            } else {
                (b.clone(), a.clone())
            })
        }
        [] if candidates.len() == 2 => Err(DescriptionError::WheelsNotCoaxial {
            file,
            right: name(&candidates[0]),
            left: name(&candidates[1]),
            detail: coaxial_problem(&candidates[0], &candidates[1]).unwrap_or_default(),
        }),
        [] => {
            let detail = if candidates.is_empty() && refused.is_empty() {
                "no joint qualifies (there is no continuous joint)".to_string()
            } else if candidates.is_empty() {
                format!("no joint qualifies ({})", refused.join("; "))
            } else {
                let names: Vec<String> = candidates.iter().map(name).collect();
                format!("the candidates {} form no coaxial pair", names.join(", "))
            };
            Err(DescriptionError::NoWheelPair {
                file,
                detail,
                sidecar: sidecar.to_string(),
            })
        }
        many => {
            let list: Vec<String> = many
                .iter()
                .map(|(i, k)| format!("{} + {}", name(&candidates[*i]), name(&candidates[*k])))
                .collect();
            Err(DescriptionError::SeveralWheelPairs {
                file,
                pairs: list.join("; "),
                sidecar: sidecar.to_string(),
            })
        }
    }
}

/// The caster links: named, or every link outside the wheels at most two movable joints from
/// the platform whose collision shapes reach the ground plane.
fn casters(
    d: &Description,
    poses: &[Placement],
    overrides: &RoleOverrides,
    wheel_joints: &[usize; 2],
    ground_height: f64,
) -> Result<(Vec<usize>, RoleSource), DescriptionError> {
    if let Some(named) = &overrides.casters {
        let mut links = Vec::new();
        for name in &named.value {
            links.push(lookup_link(d, "casters", name, &named.origin)?);
        }
        return Ok((links, RoleSource::Named(named.origin.clone())));
    }
    let in_wheel = |link: usize| {
        wheel_joints
            .iter()
            .any(|&w| d.is_ancestor(d.joints[w].child, link))
    };
    let links = (0..d.links.len())
        .filter(|&i| !in_wheel(i))
        .filter(|&i| {
            d.path_joints(i)
                .iter()
                .filter(|&&j| d.joints[j].kind.is_movable())
                .count()
                <= 2
        })
        .filter(|&i| {
            d.links[i].collisions.iter().any(|c| {
                lowest_point(&c.shape, &poses[i].compose(&c.origin))
                    .is_some_and(|z| z <= ground_height + GROUND_CONTACT_TOLERANCE)
            })
        })
        .collect();
    Ok((links, RoleSource::Detected))
}

/// The movable joints on the way to each caster (swivels, caster wheels), locked.
fn locked_joints(d: &Description, casters: &[usize]) -> Vec<usize> {
    let mut locked: Vec<usize> = Vec::new();
    for &c in casters {
        for j in d.path_joints(c) {
            if d.joints[j].kind.is_movable() && !locked.contains(&j) {
                locked.push(j);
            }
        }
    }
    locked.sort_unstable();
    locked
}

/// The arm joints and the end effector with its source: from the named end effector, or the
/// longest chain of free joints common to every branch, trailing gripper joints left out.
fn arm(
    d: &Description,
    overrides: &RoleOverrides,
    sidecar: &str,
    free: &dyn Fn(usize) -> bool,
    locked_joints: &[usize],
) -> Result<(Vec<usize>, Option<usize>, RoleSource), DescriptionError> {
    let file = d.source.clone();
    let free_path = |link: usize| -> Vec<usize> {
        d.path_joints(link)
            .into_iter()
            .filter(|&j| free(j))
            .collect()
    };
    let movable_path = |link: usize| -> Vec<usize> {
        d.path_joints(link)
            .into_iter()
            .filter(|&j| d.joints[j].kind.is_movable() && !locked_joints.contains(&j))
            .collect()
    };
    if let Some(named) = &overrides.end_effector {
        let ee = lookup_link(d, "end_effector", &named.value, &named.origin)?;
        if let Some(&j) = movable_path(ee).iter().find(|&&j| !free(j)) {
            return Err(DescriptionError::AmbiguousArm {
                file,
                detail: format!(
                    "the end effector '{}' is moved by joint '{}', which is a wheel, a caster \
                     or a mimic joint",
                    named.value, d.joints[j].name
                ),
                sidecar: sidecar.to_string(),
            });
        }
        return Ok((
            free_path(ee),
            Some(ee),
            RoleSource::Named(named.origin.clone()),
        ));
    }
    let mimicked: Vec<&str> = d
        .joints
        .iter()
        .filter_map(|j| j.mimic.as_ref().map(|m| m.joint.as_str()))
        .collect();
    let is_gripper = |j: usize| {
        let name = d.joints[j].name.to_lowercase();
        mimicked.contains(&d.joints[j].name.as_str())
            || name.contains("finger")
            || name.contains("gripper")
    };
    // One candidate chain per leaf link: its free joints, trailing gripper joints left out.
    let mut chains: Vec<Vec<usize>> = Vec::new();
    for leaf in (0..d.links.len()).filter(|&l| d.child_joints(l).next().is_none()) {
        let mut chain = free_path(leaf);
        while chain.len() > 1 && chain.last().is_some_and(|&j| is_gripper(j)) {
            chain.pop();
        }
        if !chain.is_empty() && !chains.contains(&chain) {
            chains.push(chain);
        }
    }
    // The arm is the longest candidate (others are prefixes of it or shorter branches: a head, a
    // torso-mounted sensor); two longest candidates that differ are ambiguous.
    let longest = chains.iter().map(Vec::len).max().unwrap_or(0);
    let top_chains: Vec<&Vec<usize>> = chains.iter().filter(|c| c.len() == longest).collect();
    if top_chains.len() > 1 {
        let ends: Vec<String> = top_chains
            .iter()
            .filter_map(|c| c.last().map(|&j| d.joints[j].name.clone()))
            .collect();
        return Err(DescriptionError::AmbiguousArm {
            file,
            detail: format!(
                "{} chains of {longest} movable joints end at joints {}, so the arm is not one \
                 chain",
                top_chains.len(),
                ends.join(", ")
            ),
            sidecar: sidecar.to_string(),
        });
    }
    let chain: Vec<usize> = top_chains.first().map(|c| (*c).clone()).unwrap_or_default();
    let Some(&last) = chain.last() else {
        return Ok((Vec::new(), None, RoleSource::Detected));
    };
    let depth = |l: usize| d.path_joints(l).len();
    let candidates: Vec<usize> = (0..d.links.len())
        .filter(|&l| movable_path(l) == chain)
        .collect();
    let deepest = candidates.iter().map(|&l| depth(l)).max().unwrap_or(0);
    let top: Vec<usize> = candidates
        .into_iter()
        .filter(|&l| depth(l) == deepest)
        .collect();
    let named_like = |l: &&usize| {
        let n = d.links[**l].name.to_lowercase();
        ["tool", "tcp", "ee", "end_effector", "grasp"]
            .iter()
            .any(|k| n.contains(k))
    };
    let ee = match top.as_slice() {
        [only] => *only,
        many => many
            .iter()
            .find(named_like)
            .copied()
            .unwrap_or(d.joints[last].child),
    };
    Ok((chain, Some(ee), RoleSource::Detected))
}
