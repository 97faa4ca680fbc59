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

mod detect;
mod named;

pub(crate) use detect::lowest_point;
use detect::{arm, casters, locked_joints, wheels, WheelCandidate};
use named::lookup_link;
pub use named::{sidecar_path, Named, RoleOrigin, RoleOverrides, RoleTable};

use super::{Description, DescriptionError};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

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
    /// Links of the platform whose collision reaches the ground plane but which are not
    /// supports, because detected casters carry the robot (a collision box drawn flush with the
    /// floor); no plant lets them touch the ground. Name them among the casters to make them
    /// supports.
    pub flush_platform: Vec<usize>,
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
    let (casters, casters_source, flush_platform) =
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
    let supports = declared_supports(d, overrides, &locked_joints)?;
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
        flush_platform,
        locked_joints,
        arm,
        end_effector,
        end_effector_source,
        other_joints,
        supports,
    };
    let notes = role_notes(d, &roles, &pair.right.radius_from);
    Ok((roles, notes))
}

/// What the roles are, one sentence each, for `mobman inspect` (`radius_from`: where the wheel
/// radius was read).
fn role_notes(d: &Description, roles: &Roles, radius_from: &str) -> Vec<String> {
    let names = |joints: &[usize]| -> String {
        joints
            .iter()
            .map(|&j| d.joints[j].name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let link_names = |links: &[usize]| -> String {
        links
            .iter()
            .map(|&l| d.links[l].name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (right, left) = (&roles.right_wheel, &roles.left_wheel);
    let mut notes = vec![format!(
        "driven wheels: right '{}' ({}), left '{}' ({}); radius {:.4} m from {}; track {:.4} m",
        d.joints[right.joint].name,
        roles.right_wheel_source,
        d.joints[left.joint].name,
        roles.left_wheel_source,
        right.radius,
        radius_from,
        (left.center - right.center).norm()
    )];
    let casters_source = &roles.casters_source;
    notes.push(match roles.casters.as_slice() {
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
    if !roles.flush_platform.is_empty() {
        notes.push(format!(
            "not supports: the platform's {} collision reaches the ground plane too, but the              casters carry the robot, so it is taken as drawn flush with the floor and touches              nothing in any plant (name it among the casters to make it a support)",
            link_names(&roles.flush_platform)
        ));
    }
    if !roles.locked_joints.is_empty() {
        notes.push(format!(
            "locked (fixed in the analytic model, free in the Rapier plant): {}",
            names(&roles.locked_joints)
        ));
    }
    match roles.end_effector {
        Some(ee) => notes.push(format!(
            "arm: {} joint(s) {} to the end effector '{}' ({})",
            roles.arm.len(),
            names(&roles.arm),
            d.links[ee].name,
            roles.end_effector_source
        )),
        None => notes.push("no arm: no movable joint outside the wheels and casters".into()),
    }
    if !roles.other_joints.is_empty() {
        notes.push(format!(
            "other joints (held at their initial position unless a scenario drives them): {}",
            names(&roles.other_joints)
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
    if !roles.supports.is_empty() {
        notes.push(format!(
            "declared supports: {} (frictionless balls in the Rapier plant, support points in \
             the slip plant and in check)",
            roles
                .supports
                .iter()
                .map(|s| format!("{} on '{}'", s.name, d.links[s.link].name))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    notes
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
