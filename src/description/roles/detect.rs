//! The detection rules of the module's notes: the driven wheel pair, the casters and the
//! joints they lock, the arm and its end effector.

use super::super::{Description, DescriptionError, JointKind, Shape};
use super::named::{lookup_joint, lookup_link};
use super::{
    Named, RoleOverrides, RoleSource, COAXIAL_ANGLE_TOLERANCE, COAXIAL_OFFSET_TOLERANCE,
    GROUND_CONTACT_TOLERANCE, HORIZONTAL_AXIS_TOLERANCE,
};
use crate::spatial::Placement;
use nalgebra::Vector3;

/// Links rigidly attached (by fixed joints) to `link`, including itself.
pub(super) fn rigid_group(d: &Description, link: usize) -> Vec<usize> {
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

/// How much farther a wheel mesh may reach from its axis somewhere than below it and still be
/// taken as round, m (a 32-sided rim of 0.1 m: 0.5 mm).
const NOT_ROUND: f64 = 2e-3;

/// The round collision of a wheel joint's child: (radius, centre in the root frame, which
/// shape gave it). A mesh gives the largest distance of its vertices from the joint axis (its
/// rim) and the middle of their extent along it; a mesh that is not round about the axis (a
/// box: its corners reach [`NOT_ROUND`] farther out than below the axis) gives how far it
/// reaches below the axis at the zero configuration, where it rests on the ground.
pub(super) fn wheel_shape(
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
                    // The rim: the mesh's farthest point from the axis, and how far it
                    // reaches below the axis towards the ground at the zero configuration.
                    let down = -(Vector3::z() - a * a.z);
                    let down = down.try_normalize(1e-9).unwrap_or(-Vector3::z());
                    let (mut radius, mut below, mut low, mut high) =
                        (0.0_f64, 0.0_f64, f64::INFINITY, f64::NEG_INFINITY);
                    for p in points.iter() {
                        let r = pose.transform_point(p) - axis_point;
                        let along = a.dot(&r);
                        let radial = r - a * along;
                        radius = radius.max(radial.norm());
                        below = below.max(radial.dot(&down));
                        low = low.min(along);
                        high = high.max(along);
                    }
                    let center = axis_point + a * (0.5 * (low + high));
                    // A round wheel reaches as far below its axis as anywhere (a tessellated
                    // rim of n sides to within R (1 − cos π/n)); a box-shaped collision does
                    // not: its corners are √2 farther out than the face it rests on. Such a
                    // wheel rolls on what is below its axis.
                    if radius - below > NOT_ROUND {
                        return Some((
                            below,
                            center,
                            format!(
                                "the lowest point of its mesh {filename} below the axis (the mesh \
                                 is not round: {radius:.4} m from the axis at its widest)"
                            ),
                        ));
                    }
                    return Some((radius, center, format!("its mesh {filename}")));
                }
                _ => {}
            }
        }
    }
    None
}

/// Why a wheel link's meshes gave no radius (for the error message), if it has meshes.
pub(super) fn mesh_problems(d: &Description, joint: usize) -> String {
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
pub(super) struct WheelCandidate {
    pub(super) joint: usize,
    pub(super) radius: f64,
    pub(super) center: Vector3<f64>,
    pub(super) axis: Vector3<f64>,
    /// Which shape gave the radius (or "named").
    pub(super) radius_from: String,
}

pub(super) fn wheel_candidate(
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
pub(super) fn coaxial_problem(a: &WheelCandidate, b: &WheelCandidate) -> Option<String> {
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

/// The driven wheel pair, checked coaxial, right on −y, on one ground plane.
pub(super) struct WheelPair {
    pub(super) right: WheelCandidate,
    pub(super) left: WheelCandidate,
    pub(super) right_source: RoleSource,
    pub(super) left_source: RoleSource,
    pub(super) radius_source: RoleSource,
    pub(super) ground_height: f64,
}

pub(super) fn wheels(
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
pub(super) fn detect_wheels(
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

/// The caster links and where they came from: named, or every link outside the wheels at most
/// two movable joints from the platform whose collision shapes reach the ground plane; and the
/// platform's own links that reach it too but are not supports, because casters of their own
/// carry the robot (a collision box drawn flush with the floor, as published robots have).
pub(super) fn casters(
    d: &Description,
    poses: &[Placement],
    overrides: &RoleOverrides,
    wheel_joints: &[usize; 2],
    ground_height: f64,
) -> Result<(Vec<usize>, RoleSource, Vec<usize>), DescriptionError> {
    if let Some(named) = &overrides.casters {
        let mut links = Vec::new();
        for name in &named.value {
            links.push(lookup_link(d, "casters", name, &named.origin)?);
        }
        return Ok((links, RoleSource::Named(named.origin.clone()), Vec::new()));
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
        .collect::<Vec<usize>>();
    // The platform's own geometry (its root link's) is a support only where nothing else is
    // (casters inside a base mesh); beside real casters it is a box drawn to the floor.
    let (flush, casters): (Vec<usize>, Vec<usize>) = links.iter().partition(|&&l| l == d.root);
    if casters.is_empty() {
        return Ok((links, RoleSource::Detected, Vec::new()));
    }
    Ok((casters, RoleSource::Detected, flush))
}

/// The movable joints on the way to each caster (swivels, caster wheels), locked.
pub(super) fn locked_joints(d: &Description, casters: &[usize]) -> Vec<usize> {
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
pub(super) fn arm(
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
