//! `mobman check`: a plausibility report to read before trusting a simulation of a robot.
//! Warnings with numbers, never refusals (a description that loads is simulated as written).
//!
//! What it checks:
//! - **Inertia against geometry**: each link's rotational inertia about its centre of mass
//!   against that of a solid box of the link's mass filling its collision geometry's bounding
//!   box. A thin shell has up to 1.7 times the solid box's trace; more than [`INERTIA_HIGH`]
//!   times, or less than [`INERTIA_LOW`] times, is flagged.
//! - **Loads at rest**: the normal loads of the wheels and the casters with the robot in its
//!   zero configuration, shared by equal-stiffness supports that push and never pull
//!   ([`crate::stability::split`], as every plant reports them): a centre of mass outside the
//!   supports (it tips), a wheel carrying less than [`WHEEL_SHARE_LOW`] of the weight (no
//!   traction), wheels more than [`WHEEL_IMBALANCE`] apart.
//! - **Tip-over margin**: the distance of the centre of mass's ground projection inside the
//!   support polygon (wheel contacts and caster supports) and the force-angle stability measure
//!   at rest ([`crate::stability`]; the same number a plant logs as `stability_margin` for a
//!   robot at rest), with the arm in its zero configuration and its first joint, when it turns
//!   about the vertical, at 0°, 90°, 180° and 270°. Supports on one line (no caster) have no
//!   polygon: said in words.
//! - **Effort limits against gravity**: the torque gravity alone asks of each joint in those
//!   postures against its `<limit effort>`.
//! - **Casters that miss the ground**: each caster's lowest collision point at the zero
//!   configuration against the ground plane the wheels define. More than [`CASTER_GAP`] above
//!   (or below) it, the contact plant pitches the platform by about gap / (distance from the
//!   axle) until the caster touches (or lifts the wheels' share of the load), while the
//!   analytic and slip plants hold the platform level on the plane.
//! - **`<dynamics>` and limits**: a damping time constant `M_ii / d` below 1 ms (stiff at the
//!   usual step), Coulomb friction at or above the effort limit (the joint cannot move), joints
//!   without an effort limit.

use crate::description::Description;
use crate::model::{center_of_mass, crba, gravity, Data, JointModel, Model, FIRST_JOINT};
use crate::nonholonomic::constraint_basis;
use crate::stability::{assess, split, GroundReaction, Split, Supports};
use nalgebra::{DVector, Vector2, Vector3};
use serde::Serialize;

/// How far a wheel's radius may differ from what its visual mesh shows before `check` warns, m.
pub const WHEEL_RADIUS_DISAGREEMENT: f64 = 2e-3;
/// Largest plausible ratio of a link's inertia trace to its solid bounding box's.
pub const INERTIA_HIGH: f64 = 3.0;
/// Smallest plausible ratio of a link's inertia trace to its solid bounding box's.
pub const INERTIA_LOW: f64 = 0.01;
/// Smallest share of the weight a driven wheel should carry at rest.
pub const WHEEL_SHARE_LOW: f64 = 0.1;
/// Largest relative difference of the two wheel loads at rest.
pub const WHEEL_IMBALANCE: f64 = 0.2;
/// Largest distance of a caster's lowest point from the wheels' ground plane at rest, m.
pub const CASTER_GAP: f64 = 1e-4;

/// One posture's tip-over margin (none of its numbers without a support polygon).
#[derive(Clone, Debug, Serialize)]
pub struct TipOver {
    /// The posture.
    pub posture: String,
    /// Distance of the centre of mass's ground projection inside the support polygon, m
    /// (negative: outside, the robot tips).
    pub margin: Option<f64>,
    /// The force-angle stability measure at rest, N m (negative: it tips).
    pub force_angle: Option<f64>,
    /// Its angle, rad.
    pub angle: Option<f64>,
    /// The critical edge's two supports.
    pub edge: Option<[String; 2]>,
}

/// The report of `mobman check`.
#[derive(Clone, Debug, Serialize)]
pub struct CheckReport {
    /// Robot name.
    pub robot: String,
    /// The URDF.
    pub file: String,
    /// Total mass, kg.
    pub mass: f64,
    /// Normal loads at rest: right wheel, left wheel, then each caster support, N (never
    /// negative: a support that would pull lifts).
    pub loads: Vec<(String, f64)>,
    /// Why there is no support polygon, if there is none.
    pub no_polygon: Option<String>,
    /// Tip-over margins.
    pub tip_over: Vec<TipOver>,
    /// Casters whose lowest point is more than [`CASTER_GAP`] off the wheels' ground plane.
    pub caster_gaps: Vec<CasterGap>,
    /// Everything suspicious, one sentence each with its numbers.
    pub warnings: Vec<String>,
}

/// A caster that misses the wheels' ground plane at the zero configuration.
#[derive(Clone, Debug, Serialize)]
pub struct CasterGap {
    /// The caster link, the platform's link, the declared support, or the nearest link.
    pub caster: String,
    /// Which kind of support it is.
    pub kind: SupportKind,
    /// Height of its lowest point above the plane, m (negative: below it).
    pub gap: f64,
    /// The pitch a contact plant settles at, `|gap| / |x_caster − x_axle|`, rad (none for a
    /// caster on the axle line).
    pub pitch: Option<f64>,
}

/// What a [`CasterGap`] is off the wheels' plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SupportKind {
    /// A caster link.
    Caster,
    /// The platform's own collision (casters inside a base mesh).
    Base,
    /// A support declared in the sidecar, the scenario or by `--support`.
    Declared,
    /// Not a support: with nothing but the wheels on the plane, the link that comes nearest it.
    Nearest,
    /// Not a support: beside the casters, a link just above the plane that the platform touches
    /// when it pitches a little (a second caster drawn a few millimetres up).
    Near,
}

/// Casters whose lowest point is off the wheels' ground plane at the zero configuration.
///
/// The pitch a contact plant settles at is about `|gap| / |x_caster − x_axle|` (small angles,
/// the platform turning about the axle until the caster touches; `x_caster` is the lowest
/// shape's centre). Measured on `tests/data/realistic_mm.urdf`, whose box caster ends 0.49 mm
/// above the plane, centred 0.081 m behind the axle: predicted 6.1 mrad, Rapier settles at 5.1
/// mrad (the box rests on its rear edge, 0.096 m behind). That tilt made a computed-torque twist
/// controller, whose nominal model has the platform level, drive 5 % fast on Rapier.
pub fn caster_gaps(d: &Description) -> Vec<CasterGap> {
    let poses = d.zero_poses();
    let axle_x = 0.5 * (d.roles.right_wheel.center.x + d.roles.left_wheel.center.x);
    let mut gaps = Vec::new();
    // Declared supports: a ball of its radius at its centre.
    for s in &d.roles.supports {
        let center = poses[s.link].transform_point(&s.center);
        let gap = center.z - s.radius - d.roles.ground_height;
        if gap.abs() > CASTER_GAP {
            let lever = (center.x - axle_x).abs();
            gaps.push(CasterGap {
                caster: s.name.clone(),
                kind: SupportKind::Declared,
                gap,
                pitch: (lever > 1e-3).then(|| gap.abs() / lever),
            });
        }
    }
    for &link in &d.roles.casters {
        // The platform's own collision (casters inside a base mesh) counts by its lowest point
        // too, as a caster link's does.
        let lowest = d.links[link]
            .collisions
            .iter()
            .filter_map(|c| {
                let pose = poses[link].compose(&c.origin);
                crate::description::roles::lowest_point(&c.shape, &pose)
                    .map(|z| (z, pose.translation.x))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let Some((z, x)) = lowest else {
            continue;
        };
        let gap = z - d.roles.ground_height;
        if gap.abs() <= CASTER_GAP {
            continue;
        }
        let lever = (x - axle_x).abs();
        gaps.push(CasterGap {
            caster: d.links[link].name.clone(),
            kind: if link == d.root {
                SupportKind::Base
            } else {
                SupportKind::Caster
            },
            gap,
            pitch: (lever > 1e-3).then(|| gap.abs() / lever),
        });
    }
    if d.roles.casters.is_empty() && d.roles.supports.is_empty() {
        gaps.extend(nearest_to_the_plane(d, &poses, axle_x));
    } else if let Some(near) = nearest_to_the_plane(d, &poses, axle_x) {
        // Beside the supports: a link the platform would touch at a small pitch.
        let detected = crate::description::roles::GROUND_CONTACT_TOLERANCE;
        if near.gap > detected && near.pitch.is_some_and(|p| p < NEAR_SUPPORT_PITCH) {
            gaps.push(CasterGap {
                kind: SupportKind::Near,
                ..near
            });
        }
    }
    gaps
}

/// The pitch below which a link just above the wheels' plane, beside the supports, is
/// reported: the platform touches it on a braking stop or a bump, rad.
pub const NEAR_SUPPORT_PITCH: f64 = 0.05;

/// With nothing but the wheels on their plane: the lowest point of any other link's collision
/// at the zero configuration, if it is within [`NEAREST_SUPPORT`] above the plane (a caster the
/// wheel radius or a base mesh misses by a few millimetres: the contact plant rocks onto it).
fn nearest_to_the_plane(
    d: &Description,
    poses: &[crate::spatial::Placement],
    axle_x: f64,
) -> Option<CasterGap> {
    let wheels = [
        d.joints[d.roles.right_wheel.joint].child,
        d.joints[d.roles.left_wheel.joint].child,
    ];
    let mut nearest: Option<(f64, f64, usize)> = None;
    for (link, l) in d.links.iter().enumerate() {
        let wheel = wheels.iter().any(|&w| d.is_ancestor(w, link));
        if wheel || d.roles.casters.contains(&link) || d.roles.flush_platform.contains(&link) {
            continue;
        }
        for c in &l.collisions {
            let pose = poses[link].compose(&c.origin);
            if let Some(z) = crate::description::roles::lowest_point(&c.shape, &pose) {
                if nearest.is_none_or(|(best, _, _)| z < best) {
                    nearest = Some((z, pose.translation.x, link));
                }
            }
        }
    }
    let (z, x, link) = nearest?;
    let gap = z - d.roles.ground_height;
    let lever = (x - axle_x).abs();
    (gap > CASTER_GAP && gap <= NEAREST_SUPPORT).then(|| CasterGap {
        caster: d.links[link].name.clone(),
        kind: SupportKind::Nearest,
        gap,
        pitch: (lever > 1e-3).then(|| gap / lever),
    })
}

/// How far above the wheels' plane the nearest other link is reported when nothing else
/// touches it, m.
pub const NEAREST_SUPPORT: f64 = 0.03;

/// Each driven wheel's radius as loading read it, against how far the wheel's visual meshes
/// reach from its axis: a difference beyond [`WHEEL_RADIUS_DISAGREEMENT`] is a warning naming
/// both and the role to set (a box-shaped collision mesh, a rim drawn thicker than it rolls).
fn wheel_radius_warnings(d: &Description, warnings: &mut Vec<String>) {
    let poses = d.zero_poses();
    for wheel in [&d.roles.right_wheel, &d.roles.left_wheel] {
        let joint = &d.joints[wheel.joint];
        let axis = wheel.axis.normalize();
        let axis_point = poses[joint.child].translation;
        let mut visual: Option<f64> = None;
        for v in &d.links[joint.child].visuals {
            let crate::description::Shape::Mesh {
                points: Ok(points), ..
            } = &v.shape
            else {
                continue;
            };
            let pose = poses[joint.child].compose(&v.origin);
            for p in points.iter() {
                let r = pose.transform_point(p) - axis_point;
                let radial = (r - axis * axis.dot(&r)).norm();
                visual = Some(visual.map_or(radial, |v: f64| v.max(radial)));
            }
        }
        if let Some(visual) = visual {
            if (visual - wheel.radius).abs() > WHEEL_RADIUS_DISAGREEMENT {
                warnings.push(format!(
                    "wheel {}: its radius is read as {:.4} m, but its visual mesh reaches {:.4} \
                     m from the axis: if {:.4} m is not the radius it rolls on, name it \
                     (--wheel-radius, or wheel_radius in [robot.roles] or the sidecar)",
                    joint.name, wheel.radius, visual, wheel.radius
                ));
            }
        }
    }
}

fn caster_gap_warnings(gaps: &[CasterGap], warnings: &mut Vec<String>) {
    for g in gaps {
        let pitch = g
            .pitch
            .map_or(String::new(), |p| format!(" by about {:.1} mrad", 1e3 * p));
        let (side, effect) = if g.gap > 0.0 {
            ("above", "the contact (Rapier) plant pitches the platform")
        } else {
            (
                "below",
                "the contact (Rapier) plant lifts the platform on it and pitches it",
            )
        };
        let mm = 1e3 * g.gap.abs();
        if g.kind == SupportKind::Nearest {
            warnings.push(format!(
                "nothing but the wheels reaches their ground plane: the nearest other link, \
                 '{}', is {mm:.2} mm above it at the zero configuration; the contact (Rapier) \
                 plant tips the platform onto it{pitch}, while the analytic and slip plants hold \
                 it level on the wheels alone. Name the casters or declare the supports, or \
                 check the wheel radius (a wrong radius lifts the platform)",
                g.caster
            ));
            continue;
        }
        if g.kind == SupportKind::Near {
            warnings.push(format!(
                "'{}' is {mm:.2} mm above the wheels' ground plane at the zero configuration and \
                 is no support: the platform touches it when it pitches{pitch} (a braking stop, \
                 a bump), and the contact (Rapier) plant then rests on it while the analytic and \
                 slip plants know only the casters. If it is a caster, move its collision onto \
                 the plane or name it among the casters",
                g.caster
            ));
            continue;
        }
        let what = match g.kind {
            SupportKind::Caster => "caster",
            SupportKind::Base => "the platform's own collision (a support)",
            SupportKind::Declared | SupportKind::Nearest | SupportKind::Near => "declared support",
        };
        warnings.push(format!(
            "{what} '{}': its lowest point is {mm:.2} mm {side} the ground plane of the wheels at \
             the zero configuration; {effect}{pitch} until it rests on the floor, while the \
             analytic and slip plants hold the platform level, so the plants disagree by that \
             tilt (a model-based controller's arm and wheels feel it). Move its collision so \
             that it ends on the plane",
            g.caster
        ));
    }
}

fn inertia_warnings(d: &Description, warnings: &mut Vec<String>) {
    for link in &d.links {
        let mass = link.inertia.mass;
        let points: Vec<Vector3<f64>> = link
            .collisions
            .iter()
            .flat_map(|c| {
                c.shape
                    .surface_points()
                    .into_iter()
                    .map(move |p| c.origin.transform_point(&p))
            })
            .collect();
        if mass <= 0.0 || points.is_empty() {
            continue;
        }
        let (mut lo, mut hi) = (points[0], points[0]);
        for p in &points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let e = hi - lo;
        let solid = mass / 12.0 * 2.0 * (e.x * e.x + e.y * e.y + e.z * e.z);
        if solid <= 0.0 {
            continue;
        }
        let ratio = link.inertia.inertia_about_com().trace() / solid;
        if !(INERTIA_LOW..=INERTIA_HIGH).contains(&ratio) {
            warnings.push(format!(
                "link '{}': its inertia (trace {:.3e} kg m²) is {ratio:.3} times that of a solid \
                 box of its {mass} kg filling its collision geometry ({:.3} × {:.3} × {:.3} m); \
                 plausible is {INERTIA_LOW} to {INERTIA_HIGH}: check the <inertia> (units, \
                 about the centre of mass) or the mass",
                link.name,
                link.inertia.inertia_about_com().trace(),
                e.x,
                e.y,
                e.z
            ));
        }
    }
}

/// Checks the URDF at `path` with the roles `overrides` (`mobman check`): a non-physical
/// inertia or mass is a finding here, not a refusal: the robot is checked as `repair_inertia`
/// would load it, and the first warning says what loading refuses and what the repair changed.
/// Any other load error is returned.
pub fn check_file(
    path: &std::path::Path,
    overrides: &crate::description::RoleOverrides,
) -> Result<CheckReport, crate::description::DescriptionError> {
    use crate::description::DescriptionError as E;
    let (description, refused) = match Description::from_urdf_file_with(path, overrides) {
        Ok(d) => (d, None),
        Err(e @ (E::NonPhysicalInertia { .. } | E::NonPositiveMass { .. })) => {
            let mut repaired = overrides.clone();
            repaired.repair_inertia = Some(crate::description::roles::Named {
                value: true,
                origin: crate::description::roles::RoleOrigin::Caller("mobman check".into()),
            });
            (
                Description::from_urdf_file_with(path, &repaired)?,
                Some(e.to_string()),
            )
        }
        Err(e) => return Err(e),
    };
    let mut report = check(&description);
    if let Some(refusal) = refused {
        let repairs: Vec<&str> = description
            .notes
            .iter()
            .filter(|n| n.is_mass_repair())
            .map(|n| n.text.as_str())
            .collect();
        report.warnings.insert(
            0,
            format!(
                "loading refuses this URDF: {refusal}. Checked as --repair-inertia loads it: {}",
                repairs.join("; ")
            ),
        );
    }
    Ok(report)
}

/// Checks a description (and its model with standard gravity).
pub fn check(d: &Description) -> CheckReport {
    let model = Model::new(d);
    let mut data = Data::new(&model);
    let mut warnings = Vec::new();
    inertia_warnings(d, &mut warnings);
    wheel_radius_warnings(d, &mut warnings);
    let caster_gaps = caster_gaps(d);
    caster_gap_warnings(&caster_gaps, &mut warnings);
    if !d.roles.flush_platform.is_empty() {
        let names: Vec<&str> = d
            .roles
            .flush_platform
            .iter()
            .map(|&l| d.links[l].name.as_str())
            .collect();
        warnings.push(format!(
            "the platform's collision ({}) reaches the wheels' ground plane, but casters carry \
             the robot: it is taken as drawn flush with the floor and is no support in any \
             plant. If the real robot rests on it, name it among the casters",
            names.join(", ")
        ));
    }
    let supports = Supports::of(d, &model);
    let (loads, no_polygon) = rest_loads(&model, &mut data, &supports, &mut warnings);
    let postures = postures(&model, &mut data);
    let tip_over = posture_checks(&model, &mut data, &supports, &postures, &mut warnings);
    joint_warnings(&model, &mut data, &mut warnings);
    CheckReport {
        robot: d.robot_name.clone(),
        file: d.source.clone(),
        mass: model.total_mass(),
        loads,
        no_polygon,
        tip_over,
        caster_gaps,
        warnings,
    }
}

/// The supports' loads at rest (the wheel contacts and the casters' support points, in the
/// root frame) and, without a support polygon, why; warnings for a centre of mass outside
/// them, a wheel with little load, unequal wheel loads.
fn rest_loads(
    model: &Model,
    data: &mut Data,
    supports: &Supports,
    warnings: &mut Vec<String>,
) -> (Vec<(String, f64)>, Option<String>) {
    let points = &supports.points;
    let weight = model.total_mass() * crate::model::STANDARD_GRAVITY;
    let q0 = model.neutral();
    let com = center_of_mass(model, data, &q0);
    let mut shares = Vec::new();
    let outcome = split(
        points,
        [weight, weight * com.y, -weight * com.x],
        &mut shares,
    );
    let loads: Vec<(String, f64)> = supports
        .names
        .iter()
        .cloned()
        .zip(shares.iter().copied())
        .collect();
    let no_polygon = (crate::stability::convex_hull(points).len() < 3).then(|| {
        format!(
            "no support polygon: the supports ({}) are on one line, so the robot balances on \
             them (the analytic and slip plants hold the platform level; Rapier lets it fall). \
             Name a caster (--casters or the sidecar), or declare the supports of a base whose \
             casters exist only in its meshes",
            supports.names.join(", ")
        )
    });
    if let Some(text) = &no_polygon {
        warnings.push(text.clone());
        return (loads, no_polygon);
    }
    if outcome == Split::Infeasible {
        warnings.push(format!(
            "at rest the centre of mass ({:.3}, {:.3}) m is outside the supports: no support \
             can push it back, the robot tips",
            com.x, com.y
        ));
    }
    let (right, left) = (shares[0], shares[1]);
    for (name, load) in [(&supports.names[0], right), (&supports.names[1], left)] {
        if load < WHEEL_SHARE_LOW * weight {
            warnings.push(format!(
                "driven wheel {name} carries {load:.2} N at rest, {:.1} % of the weight \
                 (below {:.0} %): little traction, it will slip",
                100.0 * load / weight,
                100.0 * WHEEL_SHARE_LOW
            ));
        }
    }
    let imbalance = (right - left).abs() / (0.5 * (right + left)).max(f64::MIN_POSITIVE);
    if imbalance > WHEEL_IMBALANCE {
        warnings.push(format!(
            "the wheel loads at rest differ by {:.0} % ({right:.2} N and {left:.2} N): \
             the platform pulls to one side under equal torques",
            100.0 * imbalance
        ));
    }
    (loads, no_polygon)
}

/// The postures checked: the arm at zero, and its first joint that turns about the vertical
/// (a shoulder pan, after a torso) at four headings.
fn postures(model: &Model, data: &mut Data) -> Vec<(String, DVector<f64>)> {
    let q0 = model.neutral();
    let mut postures = vec![("zero configuration".to_string(), q0.clone())];
    let kinematics = crate::model::kinematics(model, data, &q0);
    let pan = model
        .arm
        .iter()
        .copied()
        .find(|&c| match model.bodies[c].joint {
            JointModel::Revolute(axis) => {
                (kinematics.body_pose(c).rotation * axis.into_inner())
                    .z
                    .abs()
                    > 0.99
            }
            JointModel::Prismatic(_) => false,
        });
    if let Some(pan) = pan {
        for quarter in 1..4 {
            let mut q = q0.clone();
            q[pan] = f64::from(quarter) * std::f64::consts::FRAC_PI_2;
            postures.push((
                format!("{} at {}°", model.coordinate_names[pan], 90 * quarter),
                q,
            ));
        }
    }
    postures
}

/// Each posture's stability at rest, with warnings for a posture that tips and for gravity
/// asking more than a joint's effort limit.
fn posture_checks(
    model: &Model,
    data: &mut Data,
    supports: &Supports,
    postures: &[(String, DVector<f64>)],
    warnings: &mut Vec<String>,
) -> Vec<TipOver> {
    let mut tip_over = Vec::new();
    for (name, q) in postures {
        let stability = resting_stability(model, data, supports, q);
        let margin = stability.map(|(margin, _)| margin);
        if let Some(margin) = margin.filter(|m| *m < 0.0) {
            warnings.push(format!(
                "with {name} the centre of mass is {:.3} m outside the support polygon: the \
                 robot tips over at rest",
                -margin
            ));
        }
        tip_over.push(TipOver {
            posture: name.clone(),
            margin,
            force_angle: stability.map(|(_, s)| s.margin),
            angle: stability.map(|(_, s)| s.angle),
            edge: stability.map(|(_, s)| s.edge.map(|k| supports.names[k].clone())),
        });
        let g = gravity(model, data, q).clone();
        let s = constraint_basis(model, q);
        let reduced = s.transpose() * g;
        for (k, &c) in model.reduced_coordinates.iter().enumerate() {
            let limit = model.effort_limits[c];
            if reduced[k].abs() > limit {
                let unit = model.units(c).effort;
                warnings.push(format!(
                    "with {name} gravity alone asks {:.2} {unit} of {}, beyond its effort limit \
                     {limit} {unit}: it cannot hold the posture",
                    reduced[k].abs(),
                    model.coordinate_names[c]
                ));
            }
        }
    }
    tip_over
}

/// `<dynamics>` and `<limit>`: damping too stiff for a 1 ms step, friction at or above the
/// effort limit, driven joints without an effort limit.
fn joint_warnings(model: &Model, data: &mut Data, warnings: &mut Vec<String>) {
    let q0 = model.neutral();
    let m = crba(model, data, &q0).clone();
    let mut unlimited = Vec::new();
    for i in FIRST_JOINT..model.nv() {
        let name = &model.coordinate_names[i];
        let damping = model.joint_damping[i];
        if damping > 0.0 && m[(i, i)] / damping < 1e-3 {
            let units = model.units(i);
            warnings.push(format!(
                "joint {name}: damping {damping} against an inertia of {:.3e} gives a time \
                 constant of {:.2e} s, below a 1 ms step: stiff. Every plant integrates it \
                 implicitly, so it is stable at any step, but it dominates the joint: {damping} \
                 {} at 1 {}; check that it is meant",
                m[(i, i)],
                m[(i, i)] / damping,
                units.effort,
                units.rate
            ));
        }
        let friction = model.joint_friction[i];
        if friction > 0.0 && friction >= model.effort_limits[i] {
            let unit = model.units(i).effort;
            warnings.push(format!(
                "joint {name}: its Coulomb friction {friction} {unit} is at or above its effort \
                 limit {} {unit}: it cannot move",
                model.effort_limits[i]
            ));
        }
        if model.effort_limits[i].is_infinite() && model.reduced_column(i).is_some() {
            unlimited.push(name.clone());
        }
    }
    if !unlimited.is_empty() {
        warnings.push(format!(
            "no <limit effort> (unlimited torque in every plant): {}",
            unlimited.join(", ")
        ));
    }
}

/// The stability of the robot at rest in posture `q` (the model's gravity: on a `[terrain]`
/// grade, tilted in the plane's frame; a model of standard gravity where it has none), the
/// platform where `q` puts it: the centre of mass's distance inside the support polygon (m;
/// its shadow along gravity) and the force-angle assessment of the ground holding its weight. At rest the ground's force
/// is `F = −m g` and its moment about the origin `c × F`; the supports' normal loads split that
/// moment's x and y parts (the tangential forces, on the ground, add only to its z part).
/// `None` without a polygon.
pub fn resting_stability(
    model: &Model,
    data: &mut Data,
    supports: &Supports,
    q: &nalgebra::DVector<f64>,
) -> Option<(f64, crate::stability::Stability)> {
    let c = center_of_mass(model, data, q);
    let g = if model.gravity.norm() > 0.0 {
        model.gravity
    } else {
        Vector3::new(0.0, 0.0, -crate::model::STANDARD_GRAVITY)
    };
    let force = -model.total_mass() * g;
    let about_origin = c.cross(&force);
    let mut reaction = GroundReaction {
        wheel_traction: Vec::new(),
        force,
        center_of_mass: c,
        up: Vector3::z(),
        ..GroundReaction::default()
    };
    supports.world_points_into([q[0], q[1], q[2]], &mut reaction.points);
    let flat: Vec<Vector2<f64>> = reaction.points.iter().map(|p| p.xy()).collect();
    split(
        &flat,
        [force.z, about_origin.x, about_origin.y],
        &mut reaction.loads,
    );
    let s = assess(&reaction)?;
    let hull = crate::stability::convex_hull(&flat);
    // The centre of mass seen along gravity: on a grade its shadow on the plane moves downhill.
    let shadow = if g.z != 0.0 { c - g * (c.z / g.z) } else { c };
    let (margin, _) = crate::stability::distance_inside(&flat, &hull, &shadow.xy())?;
    Some((margin, s))
}

impl CheckReport {
    /// The report as text.
    pub fn text(&self) -> String {
        let mut out = format!(
            "check {} ({}), {:.3} kg\n",
            self.robot, self.file, self.mass
        );
        out += "  loads at rest [N]:";
        for (name, load) in &self.loads {
            out += &format!(" {name} {load:.2};");
        }
        match &self.no_polygon {
            Some(_) => out += "\n  tip-over margin: none, the supports are on one line\n",
            None => {
                out += "\n  tip-over margin (centre of mass inside the polygon, force-angle measure):\n";
                for t in &self.tip_over {
                    if let (Some(m), Some(b), Some(a), Some(e)) =
                        (t.margin, t.force_angle, t.angle, &t.edge)
                    {
                        out += &format!(
                            "    {}: {m:.3} m, {b:.3} N m (θ = {:.1}°, edge {} – {})\n",
                            t.posture,
                            a.to_degrees(),
                            e[0],
                            e[1]
                        );
                    }
                }
            }
        }
        if self.warnings.is_empty() {
            out += "  no warnings\n";
        } else {
            out += &format!("  {} warning(s):\n", self.warnings.len());
            for w in &self.warnings {
                out += &format!("  - {w}\n");
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_robot_without_a_caster_has_no_polygon_said_in_words() {
        let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch4.urdf");
        let overrides = crate::description::RoleOverrides {
            casters: Some(crate::description::roles::Named {
                value: Vec::new(),
                origin: crate::description::roles::RoleOrigin::Caller("test".into()),
            }),
            ..Default::default()
        };
        let d = Description::from_urdf_file_with(urdf, &overrides).unwrap();
        let report = check(&d);
        assert!(report.no_polygon.is_some());
        assert!(report.tip_over.iter().all(|t| t.margin.is_none()));
        assert!(
            report.text().contains("supports are on one line"),
            "{}",
            report.text()
        );
        assert!(!report.text().contains("inf"), "{}", report.text());
    }
}
