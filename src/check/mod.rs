//! `mobman check`: a plausibility report to read before trusting a simulation of a robot.
//! Warnings with numbers, never refusals (a description that loads is simulated as written).
//!
//! What it checks:
//! - **Inertia against geometry**: each link's rotational inertia about its centre of mass
//!   against that of a solid box of the link's mass filling its collision geometry's bounding
//!   box. A thin shell has up to 1.7 times the solid box's trace; more than [`INERTIA_HIGH`]
//!   times, or less than [`INERTIA_LOW`] times, is flagged.
//! - **Loads at rest**: the normal loads of the wheels and the casters with the robot in its
//!   zero configuration, shared by equal-stiffness supports (the least-norm solution, as the slip
//!   plant does): a negative load (it tips), a wheel carrying less than [`WHEEL_SHARE_LOW`] of the
//!   weight (no traction), wheels more than [`WHEEL_IMBALANCE`] apart.
//! - **Tip-over margin**: the distance of the centre of mass's ground projection inside the
//!   support polygon (wheel contacts and caster supports), with the arm in its zero configuration
//!   and its first joint, when it turns about the vertical, at 0°, 90°, 180° and 270°.
//! - **Effort limits against gravity**: the torque gravity alone asks of each joint in those
//!   postures against its `<limit effort>`.
//! - **`<dynamics>` and limits**: a damping time constant `M_ii / d` below 1 ms (stiff at the
//!   usual step), Coulomb friction at or above the effort limit (the joint cannot move), joints
//!   without an effort limit.

use crate::description::Description;
use crate::model::{center_of_mass, crba, gravity, Data, JointModel, Model, FIRST_JOINT};
use crate::nonholonomic::constraint_basis;
use nalgebra::{DMatrix, DVector, Vector2, Vector3};
use serde::Serialize;

/// Largest plausible ratio of a link's inertia trace to its solid bounding box's.
pub const INERTIA_HIGH: f64 = 3.0;
/// Smallest plausible ratio of a link's inertia trace to its solid bounding box's.
pub const INERTIA_LOW: f64 = 0.01;
/// Smallest share of the weight a driven wheel should carry at rest.
pub const WHEEL_SHARE_LOW: f64 = 0.1;
/// Largest relative difference of the two wheel loads at rest.
pub const WHEEL_IMBALANCE: f64 = 0.2;

/// One posture's tip-over margin.
#[derive(Clone, Debug, Serialize)]
pub struct TipOver {
    /// The posture.
    pub posture: String,
    /// Distance of the centre of mass's ground projection inside the support polygon, m
    /// (negative: outside, the robot tips).
    pub margin: f64,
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
    /// Normal loads at rest: right wheel, left wheel, then each support point, N.
    pub loads: Vec<(String, f64)>,
    /// Tip-over margins.
    pub tip_over: Vec<TipOver>,
    /// Everything suspicious, one sentence each with its numbers.
    pub warnings: Vec<String>,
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

/// Normal loads of the supports `points` (ground-plane x, y in the root frame) carrying the
/// weight `w` at the centre of mass `c`: the least-norm solution of `Σ f = w`, `Σ f x = w c_x`,
/// `Σ f y = w c_y`.
fn support_loads(points: &[Vector2<f64>], c: &Vector2<f64>, w: f64) -> Option<DVector<f64>> {
    let n = points.len();
    let a = DMatrix::from_fn(3, n, |r, k| match r {
        0 => 1.0,
        1 => points[k].x,
        _ => points[k].y,
    });
    let b = DVector::from_column_slice(&[w, w * c.x, w * c.y]);
    let gram = &a * a.transpose();
    Some(a.transpose() * gram.try_inverse()? * b)
}

/// Signed distance of `p` inside the convex hull of `points` (negative outside).
fn margin_inside(points: &[Vector2<f64>], p: &Vector2<f64>) -> f64 {
    // Gift wrapping is plenty for a handful of supports.
    let mut hull: Vec<Vector2<f64>> = Vec::new();
    let Some(start) = points
        .iter()
        .copied()
        .min_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)))
    else {
        return f64::NEG_INFINITY;
    };
    let mut current = start;
    loop {
        hull.push(current);
        let mut next = points[0];
        for &candidate in points {
            let cross = (next - current).perp(&(candidate - current));
            if next == current || cross < 0.0 {
                next = candidate;
            }
        }
        current = next;
        if current == start || hull.len() > points.len() {
            break;
        }
    }
    if hull.len() < 3 {
        return f64::NEG_INFINITY;
    }
    let mut margin = f64::INFINITY;
    for k in 0..hull.len() {
        let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
        let edge = b - a;
        // Counter-clockwise hull: the inside is on the left of each edge.
        let distance = edge.perp(&(p - a)) / edge.norm();
        margin = margin.min(distance);
    }
    margin
}

/// Checks a description (and its model with standard gravity).
pub fn check(d: &Description) -> CheckReport {
    let model = Model::new(d);
    let mut data = Data::new(&model);
    let mut warnings = Vec::new();
    inertia_warnings(d, &mut warnings);

    // Supports: the wheel contacts and the casters' support points, in the root frame.
    let mut supports: Vec<(String, Vector2<f64>)> = model
        .wheels
        .iter()
        .map(|w| (w.name.clone(), w.center.xy()))
        .collect();
    for (k, p) in d.caster_support_points().iter().enumerate() {
        supports.push((format!("support {}", k + 1), p.xy()));
    }
    let points: Vec<Vector2<f64>> = supports.iter().map(|(_, p)| *p).collect();
    let weight = model.total_mass() * crate::model::STANDARD_GRAVITY;
    let q0 = model.neutral();
    let com = center_of_mass(&model, &mut data, &q0);
    let mut loads = Vec::new();
    match support_loads(&points, &com.xy(), weight) {
        Some(f) => {
            for ((name, _), value) in supports.iter().zip(f.iter()) {
                loads.push((name.clone(), *value));
                if *value < 0.0 {
                    warnings.push(format!(
                        "at rest {name} would pull the ground ({value:.2} N): the centre of mass \
                         ({:.3}, {:.3}) m is outside the supports; the robot tips",
                        com.x, com.y
                    ));
                }
            }
            let (right, left) = (f[0], f[1]);
            for (name, load) in [(&supports[0].0, right), (&supports[1].0, left)] {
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
        }
        None => warnings.push(
            "the supports are on one line (no caster off the axle): the loads at rest are \
             indeterminate and the platform tips"
                .to_string(),
        ),
    }

    // Postures: the arm at zero, and its first joint that turns about the vertical (a
    // shoulder pan, after a torso) at four headings.
    let mut postures = vec![("zero configuration".to_string(), q0.clone())];
    let kinematics = crate::model::kinematics(&model, &mut data, &q0);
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
    let mut tip_over = Vec::new();
    for (name, q) in &postures {
        let c = center_of_mass(&model, &mut data, q);
        let margin = margin_inside(&points, &c.xy());
        if margin < 0.0 {
            warnings.push(format!(
                "with {name} the centre of mass is {:.3} m outside the support polygon: the \
                 robot tips over at rest",
                -margin
            ));
        }
        tip_over.push(TipOver {
            posture: name.clone(),
            margin,
        });
        let g = gravity(&model, &mut data, q).clone();
        let s = constraint_basis(&model, q);
        let reduced = s.transpose() * g;
        for (k, &c) in model.reduced_coordinates.iter().enumerate() {
            let limit = model.effort_limits[c];
            if reduced[k].abs() > limit {
                warnings.push(format!(
                    "with {name} gravity alone asks {:.2} of {}, beyond its effort limit {limit}: \
                     it cannot hold the posture",
                    reduced[k].abs(),
                    model.coordinate_names[c]
                ));
            }
        }
    }

    // <dynamics> and limits.
    let m = crba(&model, &mut data, &q0).clone();
    let mut unlimited = Vec::new();
    for i in FIRST_JOINT..model.nv() {
        let name = &model.coordinate_names[i];
        let damping = model.joint_damping[i];
        if damping > 0.0 && m[(i, i)] / damping < 1e-3 {
            warnings.push(format!(
                "joint {name}: damping {damping} against an inertia of {:.3e} gives a time \
                 constant of {:.2e} s, below a 1 ms step: stiff (the analytic plants need a \
                 smaller step)",
                m[(i, i)],
                m[(i, i)] / damping
            ));
        }
        let friction = model.joint_friction[i];
        if friction > 0.0 && friction >= model.effort_limits[i] {
            warnings.push(format!(
                "joint {name}: its Coulomb friction {friction} is at or above its effort limit \
                 {}: it cannot move",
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
    CheckReport {
        robot: d.robot_name.clone(),
        file: d.source.clone(),
        mass: model.total_mass(),
        loads,
        tip_over,
        warnings,
    }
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
        out += "\n  tip-over margin [m]:";
        for t in &self.tip_over {
            out += &format!(" {} {:.3};", t.posture, t.margin);
        }
        out += "\n";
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
    fn margins_and_loads_of_a_square() {
        let square = [
            Vector2::new(0.0, 0.0),
            Vector2::new(1.0, 0.0),
            Vector2::new(1.0, 1.0),
            Vector2::new(0.0, 1.0),
        ];
        assert!((margin_inside(&square, &Vector2::new(0.5, 0.5)) - 0.5).abs() < 1e-12);
        assert!((margin_inside(&square, &Vector2::new(0.5, 0.1)) - 0.1).abs() < 1e-12);
        assert!((margin_inside(&square, &Vector2::new(1.5, 0.5)) + 0.5).abs() < 1e-12);
        let f = support_loads(&square, &Vector2::new(0.5, 0.5), 4.0).unwrap();
        assert!(f.iter().all(|&x| (x - 1.0).abs() < 1e-12), "{f}");
        let line = [Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0)];
        assert!(support_loads(&line, &Vector2::new(0.5, 0.0), 1.0).is_none());
    }
}
