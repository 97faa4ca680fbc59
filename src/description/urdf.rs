//! URDF text → checked kinematic tree (urdf-rs does the XML; this module checks what it found).

use super::{
    Collision, Description, DescriptionError, Joint, JointKind, Link, Mimic, Shape, Visual,
};
use crate::spatial::{Placement, RigidInertia};
use nalgebra::{Matrix3, SymmetricEigen, Unit, Vector3};
use std::collections::HashMap;

/// A parsed URDF tree before roles are assigned.
pub(super) struct Tree {
    pub robot_name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    pub root: usize,
    pub notes: Vec<super::Note>,
    pub transmissions: std::collections::BTreeMap<String, f64>,
}

fn finite(
    file: &str,
    element: impl Fn() -> String,
    values: &[f64],
) -> Result<(), DescriptionError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(DescriptionError::NotFinite {
            file: file.to_string(),
            element: element(),
            value,
        }),
        None => Ok(()),
    }
}

fn placement(
    file: &str,
    element: impl Fn() -> String,
    pose: &urdf_rs::Pose,
) -> Result<Placement, DescriptionError> {
    finite(file, &element, &pose.xyz.0)?;
    finite(file, &element, &pose.rpy.0)?;
    Ok(Placement::from_xyz_rpy(pose.xyz.0, pose.rpy.0))
}

fn shape(geometry: &urdf_rs::Geometry) -> Shape {
    match geometry {
        urdf_rs::Geometry::Box { size } => Shape::Box {
            size: Vector3::from(size.0),
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => Shape::Mesh {
            filename: filename.clone(),
            scale: scale.map_or(Vector3::new(1.0, 1.0, 1.0), |s| Vector3::from(s.0)),
            points: Err("not loaded".to_string()),
            triangles: Default::default(),
        },
    }
}

/// Deepest element nesting a URDF may have (a real one nests about five deep). The XML reader
/// recurses per level, so a deeper file is refused before it reaches it (fuzzing found a stack
/// overflow at 3000 levels).
pub const MAX_NESTING: usize = 64;

/// The deepest element nesting of an XML text (comments, declarations and quoted attribute
/// values skipped; a malformed text gives a lower bound, the parser reports the rest).
fn nesting_depth(text: &str) -> usize {
    let bytes = text.as_bytes();
    let (mut depth, mut deepest, mut i) = (0usize, 0usize, 0usize);
    while let Some(offset) = bytes[i..].iter().position(|&b| b == b'<') {
        i += offset + 1;
        let rest = &text[i..];
        if rest.starts_with("!--") {
            i += rest.find("-->").map_or(rest.len(), |e| e + 3);
            continue;
        }
        let closing = rest.starts_with('/');
        let special = rest.starts_with('?') || rest.starts_with('!');
        // Find the tag's end outside quotes.
        let mut quote = None;
        let mut end = rest.len();
        for (k, c) in rest.char_indices() {
            match (quote, c) {
                (None, '"' | '\'') => quote = Some(c),
                (Some(q), c) if c == q => quote = None,
                (None, '>') => {
                    end = k;
                    break;
                }
                _ => {}
            }
        }
        let self_closing = rest[..end].ends_with('/');
        if closing {
            depth = depth.saturating_sub(1);
        } else if !special && !self_closing {
            depth += 1;
            deepest = deepest.max(depth);
        }
        i += end.min(rest.len());
    }
    deepest
}

/// Parses URDF text and checks the tree structure (names, links, cycles, joint types, numbers).
pub(super) fn parse(text: &str, file: &str, repair: bool) -> Result<Tree, DescriptionError> {
    let robot = read_robot(text, file)?;
    let mut notes = Vec::new();
    let mut link_index = HashMap::new();
    let mut links = Vec::with_capacity(robot.links.len());
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.clone(), i).is_some() {
            return Err(DescriptionError::DuplicateName {
                file: file.to_string(),
                element: "link",
                name: l.name.clone(),
            });
        }
        links.push(link_of(l, &robot.materials, file, repair, &mut notes)?);
    }
    let (joints, parent_of) = joints_of(&robot, file, &link_index)?;
    let root = root_of(file, &links, &joints, &parent_of)?;
    check_mimics(file, &joints)?;
    let transmissions = transmissions(text, &mut notes);
    Ok(Tree {
        robot_name: robot.name,
        links,
        joints,
        root,
        notes,
        transmissions,
    })
}

/// The gear ratio of each joint that a `<transmission>` drives alone: its
/// `<mechanicalReduction>` (in the transmission or in its `<actuator>`, ROS 1 and ROS 2
/// spellings alike), as a magnitude (a negative one reverses the direction, which a gear's
/// reflected inertia does not see). A transmission of several joints, or one whose reduction is
/// no positive finite number, is left out with a note. (urdf-rs does not read transmissions, so
/// they are read from the text, whose nesting [`read_robot`] has bounded.)
fn transmissions(
    text: &str,
    notes: &mut Vec<super::Note>,
) -> std::collections::BTreeMap<String, f64> {
    let mut out = std::collections::BTreeMap::new();
    let options = roxmltree::ParsingOptions {
        allow_dtd: false,
        ..roxmltree::ParsingOptions::default()
    };
    let Ok(doc) = roxmltree::Document::parse_with_options(text, options) else {
        return out;
    };
    let element = |n: &roxmltree::Node, name: &str| n.is_element() && n.tag_name().name() == name;
    for t in doc.descendants().filter(|n| element(n, "transmission")) {
        let name = t.attribute("name").unwrap_or("?");
        let joints: Vec<&str> = t
            .children()
            .filter(|n| element(n, "joint"))
            .filter_map(|n| n.attribute("name"))
            .collect();
        let reduction = t
            .descendants()
            .find(|n| element(n, "mechanicalReduction"))
            .and_then(|n| n.text())
            .map(|s| s.trim().parse::<f64>());
        let note = |why: String| super::Note::new(super::NoteKind::Transmission, why);
        match (joints.as_slice(), reduction) {
            ([joint], Some(Ok(n))) if n.is_finite() && n != 0.0 => {
                out.insert(joint.to_string(), n.abs());
            }
            ([_], None) => {}
            ([joint], _) => notes.push(note(format!(
                "transmission '{name}' of joint '{joint}': its <mechanicalReduction> is no \
                 nonzero number, so it gives no gear ratio"
            ))),
            (several, Some(_)) if several.len() > 1 => notes.push(note(format!(
                "transmission '{name}' drives {} joints: no single gear ratio is taken from it",
                several.len()
            ))),
            _ => {}
        }
    }
    out
}

/// The URDF's `<robot>` as urdf-rs reads it, refused if its elements nest deeper than
/// [`MAX_NESTING`] (before the reader could exhaust the stack) or it has no link.
fn read_robot(text: &str, file: &str) -> Result<urdf_rs::Robot, DescriptionError> {
    let depth = nesting_depth(text);
    if depth > MAX_NESTING {
        return Err(DescriptionError::Malformed {
            file: file.to_string(),
            message: format!(
                "elements are nested {depth} deep (at most {MAX_NESTING}; a URDF's elements nest \
                 about five deep)"
            ),
        });
    }
    let robot = urdf_rs::read_from_string(text).map_err(|e| DescriptionError::Malformed {
        file: file.to_string(),
        message: e.to_string(),
    })?;
    if robot.links.is_empty() {
        return Err(DescriptionError::Malformed {
            file: file.to_string(),
            message: "the <robot> has no <link>".to_string(),
        });
    }
    Ok(robot)
}

/// One `<link>`: its inertia checked (repaired with `repair`, noted in `notes`) and taken
/// about the link origin, its collisions and its visuals with their colours (`materials`: the
/// robot's named ones).
fn link_of(
    l: &urdf_rs::Link,
    materials: &[urdf_rs::Material],
    file: &str,
    repair: bool,
    notes: &mut Vec<super::Note>,
) -> Result<Link, DescriptionError> {
    let where_inertial = || format!("link '{}' <inertial>", l.name);
    let inertial = &l.inertial;
    let it = &inertial.inertia;
    finite(
        file,
        where_inertial,
        &[
            inertial.mass.value,
            it.ixx,
            it.ixy,
            it.ixz,
            it.iyy,
            it.iyz,
            it.izz,
        ],
    )?;
    if inertial.mass.value < 0.0 {
        return Err(DescriptionError::NegativeMass {
            file: file.to_string(),
            link: l.name.clone(),
            mass: inertial.mass.value,
        });
    }
    let frame = placement(file, where_inertial, &inertial.origin)?;
    let tensor = Matrix3::new(
        it.ixx, it.ixy, it.ixz, it.ixy, it.iyy, it.iyz, it.ixz, it.iyz, it.izz,
    );
    let tensor = match check_tensor(file, &l.name, inertial.mass.value, &tensor, false) {
        Err(_) if repair => {
            let (fixed, note) = repair_tensor(inertial.mass.value, &tensor, false);
            notes.push(super::Note::new(
                super::NoteKind::InertiaRepair,
                format!("link '{}' <inertia>: {note}", l.name),
            ));
            fixed
        }
        other => other.map(|()| tensor)?,
    };
    // Inertia about the link origin, link axes: the inertial frame may be rotated.
    let about_com = frame.rotation * tensor * frame.rotation.transpose();
    let inertia = RigidInertia::from_com(inertial.mass.value, frame.translation, about_com);
    let mut collisions = Vec::new();
    for c in &l.collision {
        let origin = placement(file, || format!("link '{}' <collision>", l.name), &c.origin)?;
        collisions.push(Collision {
            origin,
            shape: shape(&c.geometry),
        });
    }
    let mut visuals = Vec::new();
    for v in &l.visual {
        let origin = placement(file, || format!("link '{}' <visual>", l.name), &v.origin)?;
        let named = |m: &urdf_rs::Material| {
            m.color.as_ref().map(|c| c.rgba.0).or_else(|| {
                materials
                    .iter()
                    .find(|r| r.name == m.name)
                    .and_then(|r| r.color.as_ref().map(|c| c.rgba.0))
            })
        };
        let rgba = v
            .material
            .as_ref()
            .and_then(named)
            .filter(|c| c.iter().all(|x| x.is_finite()));
        visuals.push(Visual {
            origin,
            shape: shape(&v.geometry),
            rgba: rgba.map(|c| c.map(|x| x.clamp(0.0, 1.0))),
        });
    }
    Ok(Link {
        name: l.name.clone(),
        inertia,
        collisions,
        visuals,
    })
}

/// The joints, their links looked up in `link_index`, and each child link's parent joint
/// (a link with two parents refused).
fn joints_of(
    robot: &urdf_rs::Robot,
    file: &str,
    link_index: &HashMap<String, usize>,
) -> Result<(Vec<Joint>, HashMap<usize, usize>), DescriptionError> {
    let mut joints = Vec::with_capacity(robot.joints.len());
    let mut joint_names = HashMap::new();
    let mut parent_of: HashMap<usize, usize> = HashMap::new();
    for (ji, j) in robot.joints.iter().enumerate() {
        if joint_names.insert(j.name.clone(), ji).is_some() {
            return Err(DescriptionError::DuplicateName {
                file: file.to_string(),
                element: "joint",
                name: j.name.clone(),
            });
        }
        let find = |name: &str, role: &'static str| {
            link_index
                .get(name)
                .copied()
                .ok_or_else(|| DescriptionError::MissingLink {
                    file: file.to_string(),
                    joint: j.name.clone(),
                    role,
                    link: name.to_string(),
                })
        };
        let parent = find(&j.parent.link, "parent")?;
        let child = find(&j.child.link, "child")?;
        if let Some(previous) = parent_of.insert(child, ji) {
            return Err(DescriptionError::TwoParents {
                file: file.to_string(),
                link: j.child.link.clone(),
                first: robot.joints[previous].name.clone(),
                second: j.name.clone(),
            });
        }
        joints.push(joint_of(j, file, parent, child)?);
    }
    Ok((joints, parent_of))
}

/// One `<joint>` between the links `parent` and `child`: its kind, axis, limits, dynamics and
/// mimic.
fn joint_of(
    j: &urdf_rs::Joint,
    file: &str,
    parent: usize,
    child: usize,
) -> Result<Joint, DescriptionError> {
    let origin = placement(file, || format!("joint '{}' <origin>", j.name), &j.origin)?;
    finite(file, || format!("joint '{}' <axis>", j.name), &j.axis.xyz.0)?;
    let axis = || {
        let a = Vector3::from(j.axis.xyz.0);
        Unit::try_new(a, 1e-12).ok_or_else(|| DescriptionError::ZeroAxis {
            file: file.to_string(),
            joint: j.name.clone(),
        })
    };
    let kind = match j.joint_type {
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        urdf_rs::JointType::Revolute => JointKind::Revolute {
            axis: axis()?,
            lower: j.limit.lower,
            upper: j.limit.upper,
        },
        urdf_rs::JointType::Continuous => JointKind::Continuous { axis: axis()? },
        urdf_rs::JointType::Prismatic => JointKind::Prismatic {
            axis: axis()?,
            lower: j.limit.lower,
            upper: j.limit.upper,
        },
        ref other => {
            return Err(DescriptionError::UnsupportedJoint {
                file: file.to_string(),
                joint: j.name.clone(),
                kind: format!("{other:?}").to_lowercase(),
            })
        }
    };
    let positive_or_inf = |v: f64| if v > 0.0 { v } else { f64::INFINITY };
    Ok(Joint {
        name: j.name.clone(),
        kind,
        parent,
        child,
        origin,
        effort_limit: positive_or_inf(j.limit.effort),
        velocity_limit: positive_or_inf(j.limit.velocity),
        damping: j.dynamics.as_ref().map_or(0.0, |d| d.damping),
        friction: j.dynamics.as_ref().map_or(0.0, |d| d.friction),
        mimic: j.mimic.as_ref().map(|m| Mimic {
            joint: m.joint.clone(),
            multiplier: m.multiplier.unwrap_or(1.0),
            offset: m.offset.unwrap_or(0.0),
        }),
    })
}

/// Exactly one root, and no cycles (every link reaches the root).
fn root_of(
    file: &str,
    links: &[Link],
    joints: &[Joint],
    parent_of: &HashMap<usize, usize>,
) -> Result<usize, DescriptionError> {
    let roots: Vec<usize> = (0..links.len())
        .filter(|i| !parent_of.contains_key(i))
        .collect();
    let root = match roots.as_slice() {
        [root] => *root,
        [] => {
            let start = *parent_of.keys().min().unwrap_or(&0);
            return Err(cycle_error(file, links, joints, parent_of, start));
        }
        many => {
            // Links off the tree: either a forest or a cycle hanging from nowhere.
            let names: Vec<&str> = many.iter().map(|&i| links[i].name.as_str()).collect();
            return Err(DescriptionError::Root {
                file: file.to_string(),
                message: format!(
                    "the links {} have no parent joint; a URDF has exactly one root link, so join \
                     the others to the tree",
                    names.join(", ")
                ),
            });
        }
    };
    for start in 0..links.len() {
        let mut seen = 0;
        let mut current = start;
        while let Some(&j) = parent_of.get(&current) {
            current = joints[j].parent;
            seen += 1;
            if seen > links.len() {
                return Err(cycle_error(file, links, joints, parent_of, start));
            }
        }
    }
    Ok(root)
}

/// Every mimic joint follows a movable joint other than itself, by finite numbers.
fn check_mimics(file: &str, joints: &[Joint]) -> Result<(), DescriptionError> {
    for j in joints {
        if let Some(m) = &j.mimic {
            let bad = |reason: &str| DescriptionError::BadMimic {
                file: file.to_string(),
                joint: j.name.clone(),
                master: m.joint.clone(),
                reason: reason.to_string(),
            };
            let master = joints.iter().find(|k| k.name == m.joint);
            match master {
                None => return Err(bad("no joint has that name")),
                Some(k) if k.name == j.name => return Err(bad("a joint cannot mimic itself")),
                Some(k) if !k.kind.is_movable() => return Err(bad("that joint is fixed")),
                Some(_) if !j.kind.is_movable() => return Err(bad("a fixed joint cannot mimic")),
                Some(_) => {}
            }
            finite(
                file,
                || format!("joint '{}' <mimic>", j.name),
                &[m.multiplier, m.offset],
            )?;
        }
    }
    Ok(())
}

fn cycle_error(
    file: &str,
    links: &[Link],
    joints: &[Joint],
    parent_of: &HashMap<usize, usize>,
    start: usize,
) -> DescriptionError {
    let mut path = vec![start];
    let mut current = start;
    while let Some(&j) = parent_of.get(&current) {
        current = joints[j].parent;
        if let Some(pos) = path.iter().position(|&l| l == current) {
            let names: Vec<&str> = path[pos..]
                .iter()
                .map(|&l| links[l].name.as_str())
                .collect();
            return DescriptionError::Cycle {
                file: file.to_string(),
                links: names.join(" → "),
            };
        }
        path.push(current);
    }
    DescriptionError::Cycle {
        file: file.to_string(),
        links: links[start].name.clone(),
    }
}

/// Checks an inertia tensor about the centre of mass: symmetric positive semi-definite with
/// principal moments obeying the triangle inequality (`strict`: positive definite).
fn check_tensor(
    file: &str,
    link: &str,
    mass: f64,
    tensor: &Matrix3<f64>,
    strict: bool,
) -> Result<(), DescriptionError> {
    if mass == 0.0 && tensor.iter().all(|&v| v == 0.0) {
        return Ok(());
    }
    let eigen = SymmetricEigen::new(*tensor);
    let mut p = [
        eigen.eigenvalues[0],
        eigen.eigenvalues[1],
        eigen.eigenvalues[2],
    ];
    p.sort_by(f64::total_cmp);
    let scale = p[2].abs().max(f64::MIN_POSITIVE);
    let tol = 1e-9 * scale;
    let bad = |reason: String| DescriptionError::NonPhysicalInertia {
        file: file.to_string(),
        link: link.to_string(),
        reason,
    };
    let moments = format!(
        "principal moments {:.6e}, {:.6e}, {:.6e} kg m²",
        p[0], p[1], p[2]
    );
    if strict && p[0] <= tol {
        return Err(bad(format!(
            "the inertia about the centre of mass of the moving body is not positive definite \
             ({moments}); give every axis a positive moment"
        )));
    }
    if p[0] < -tol {
        return Err(bad(format!("a principal moment is negative ({moments})")));
    }
    if p[0] + p[1] < p[2] - tol {
        return Err(bad(format!(
            "the principal moments break the triangle inequality I1 + I2 ≥ I3 ({moments}); no \
             mass distribution has them"
        )));
    }
    Ok(())
}

/// Principal moments and axes of a symmetric tensor, moments ascending.
fn principal(tensor: &Matrix3<f64>) -> ([f64; 3], Matrix3<f64>) {
    let eigen = SymmetricEigen::new(*tensor);
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let moments = order.map(|k| eigen.eigenvalues[k]);
    let axes = Matrix3::from_columns(&order.map(|k| eigen.eigenvectors.column(k).into_owned()));
    (moments, axes)
}

/// The smallest change of an inertia tensor (about the centre of mass) that makes it physical:
/// in its principal axes, a moment below the floor `max(1e-3 I_max, m · (1 mm)²)` (`strict`) or
/// below zero is raised to it, then a broken triangle inequality `I1 + I2 ≥ I3` is closed by
/// raising `I1` and `I2` by half the deficit each. Returns the tensor and a note with the
/// moments before and after.
pub(super) fn repair_tensor(
    mass: f64,
    tensor: &Matrix3<f64>,
    strict: bool,
) -> (Matrix3<f64>, String) {
    let symmetric = 0.5 * (tensor + tensor.transpose());
    let (before, axes) = principal(&symmetric);
    let floor = (1e-3 * before[2].max(0.0)).max(mass * 1e-6);
    let mut p = before;
    for m in &mut p {
        if *m < 0.0 || (strict && *m < floor) {
            *m = floor;
        }
    }
    let deficit = p[2] - p[0] - p[1];
    if deficit > 0.0 {
        p[0] += 0.5 * deficit;
        p[1] += 0.5 * deficit;
    }
    let fixed = axes * Matrix3::from_diagonal(&Vector3::from(p)) * axes.transpose();
    let note = format!(
        "inertia repaired: principal moments ({:.3e}, {:.3e}, {:.3e}) → ({:.3e}, {:.3e}, \
         {:.3e}) kg m² (mass {mass} kg), the smallest change that makes it physical",
        before[0], before[1], before[2], p[0], p[1], p[2]
    );
    (fixed, note)
}

/// Checks every body that moves, after fixed joints (and locked caster joints) are merged: a
/// positive mass and a positive-definite, physical inertia. With `repair`, a body that fails is
/// changed as little as makes it pass instead (a massless body gets 10⁻⁴ of the robot's mass as
/// a 1 cm bead at its frame origin; a tensor is changed by [`repair_tensor`]): the change goes
/// into the body's own link and a note per body is returned.
pub(super) fn check_inertias(
    description: &mut Description,
    repair: bool,
) -> Result<Vec<super::Note>, DescriptionError> {
    let mut notes = Vec::new();
    let total_mass = description.total_mass();
    let poses = description.zero_poses();
    let mut composite: HashMap<usize, RigidInertia> = HashMap::new();
    for (i, link) in description.links.iter().enumerate() {
        let owner = description.rigid_owner(i);
        let relative = poses[owner].inverse().compose(&poses[i]);
        let entry = composite.entry(owner).or_default();
        *entry = entry.add(&link.inertia.to_parent(&relative));
    }
    let mut owners: Vec<usize> = composite.keys().copied().collect();
    owners.sort_unstable();
    for owner in owners {
        let mut inertia = composite[&owner];
        let (joint, name) = match description.parent_joint(owner) {
            Some(j) => (
                description.joints[j].name.clone(),
                description.links[owner].name.clone(),
            ),
            None => (
                "the platform's planar motion".to_string(),
                description.links[owner].name.clone(),
            ),
        };
        if inertia.mass <= 0.0 {
            if !repair || total_mass.is_nan() || total_mass <= 0.0 {
                return Err(DescriptionError::NonPositiveMass {
                    file: description.source.clone(),
                    link: name,
                    joint,
                    mass: inertia.mass,
                });
            }
            let mass = 1e-4 * total_mass;
            let bead =
                RigidInertia::from_com(mass, Vector3::zeros(), Matrix3::identity() * mass * 1e-4);
            description.links[owner].inertia = description.links[owner].inertia.add(&bead);
            inertia = inertia.add(&bead);
            notes.push(super::Note::new(
                super::NoteKind::MassGiven,
                format!(
                    "link '{name}' moves (joint '{joint}') without mass: given {mass:.3e} kg (10⁻⁴ \
                     of the robot's) as a 1 cm bead at its frame origin"
                ),
            ));
        }
        let about_com = inertia.inertia_about_com();
        if let Err(e) = check_tensor(&description.source, &name, inertia.mass, &about_com, true) {
            if !repair {
                return Err(e);
            }
            let (fixed, note) = repair_tensor(inertia.mass, &about_com, true);
            let delta = RigidInertia {
                mass: 0.0,
                first_moment: Vector3::zeros(),
                rotational: fixed - about_com,
            };
            description.links[owner].inertia = description.links[owner].inertia.add(&delta);
            notes.push(super::Note::new(
                super::NoteKind::InertiaRepair,
                format!("link '{name}' (with the links fixed to it): {note}"),
            ));
        }
    }
    Ok(notes)
}
