//! Roles named by the user: on the command line, in a scenario's `[robot.roles]`, in a sidecar
//! file or by a caller, each with where it came from ([`RoleOrigin`]).

use super::super::{Description, DescriptionError};
use super::DeclaredSupport;
use crate::diagnostics::{closest, toml_message};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
    pub package_paths: super::super::mesh::PackagePaths,
    /// Arguments `name:=value` of a `.xacro` file's expansion (`--xacro-arg`).
    #[serde(default)]
    pub xacro_args: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SidecarFile {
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
            package_paths: super::super::mesh::PackagePaths {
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

pub(super) fn lookup_joint(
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

pub(super) fn lookup_link(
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
