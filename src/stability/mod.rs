//! Support and tip-over stability: the support polygon, the split of the ground's reaction over
//! the supports, the centre of pressure and the force-angle stability measure.
//!
//! Every plant reports the ground's reaction on the robot as a [`GroundReaction`]: the support
//! points (wheel contacts, caster supports), their normal loads, the net ground force and its
//! moment about the centre of mass. [`assess`] turns it into a [`Stability`]:
//!
//! - the **centre of pressure** (on flat ground the zero-moment point), `(−M_y, M_x) / F_z` of
//!   the ground's wrench about a point on the ground, and its distance inside the support
//!   polygon;
//! - the **force-angle stability measure** of Papadopoulos and Rey (ICRA 1996; Vehicle System
//!   Dynamics 33, 2000). With the support polygon's vertices `p_i` counter-clockwise from
//!   above, each edge is a tip-over axis `â_i = (p_(i+1) − p_i) / |·|`. Of the net force `f_r`
//!   and moment `n_r` acting on the centre of mass c *besides* the ground's (gravity, the
//!   d'Alembert inertial force; by the momentum balance `f_r = −F_ground`, `n_r = −N_ground`
//!   about c):
//!   `l_i = (1 − â âᵀ)(p_i − c)` (the axis normal from c), `f_i = (1 − â âᵀ) f_r`,
//!   `n_i = â âᵀ n_r`, the equivalent force `f_i* = f_i + (l̂_i × n_i) / |l_i|`,
//!   its angle to the axis normal `θ_i = σ_i arccos(f̂_i* · l̂_i)`, `σ_i = +1` when `f_i*` turns
//!   the robot back about the axis (`(f̂_i* × l̂_i) · â_i < 0`), and the distance of its line
//!   of action from c, `d_i = −l_i + (l_i · f̂_i*) f̂_i*`. The measure is
//!   `β = min_i θ_i |d_i| |f_i*|` (N m). It is positive while the robot stands, zero when the
//!   resultant passes through a tip-over axis, negative when it tips about it; `θ_i` has the same
//!   sign as the moment of `f_r, n_r` about the axis, so β crosses zero exactly when the centre
//!   of pressure crosses that edge. At rest on level ground `θ_i = atan(s_i / h)` and
//!   `β_i = m g s_i θ_i` (s_i the distance of c's projection from the edge, h its height).
//!
//! The robot tips when β < 0: in the planar plants the supports would have to pull
//! ([`loads::split`] says `Infeasible`); in Rapier a support loses contact and the platform
//! turns about the edge.

pub mod loads;
pub mod polygon;
mod reaction;

pub use loads::{split, split_lifting, split_with, Split, SplitScratch};
pub use polygon::{convex_hull, convex_hull_into, distance_inside, nearest_point};
pub use reaction::planar_ground_reaction;

use crate::description::Description;
use crate::model::Model;
use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// The robot's supports on the ground: the two driven wheels' contact points (below their
/// centres), then the casters' support points ([`crate::description::Description::caster_supports`]),
/// in the platform frame, with their names. Every plant reports its ground reaction on these,
/// so that the three plants name the same supports and edges.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Supports {
    /// Their names (`wheel_right_joint`, `caster_link`, `base_link.2`).
    pub names: Vec<String>,
    /// Their ground points in the platform (root link) frame (x, y).
    pub points: Vec<Vector2<f64>>,
}

impl Supports {
    /// The supports of the robot `description` describes (whose model is `model`).
    pub fn of(description: &Description, model: &Model) -> Self {
        let mut supports = Self::default();
        for w in &model.wheels {
            supports.names.push(w.name.clone());
            supports.points.push(w.center.xy());
        }
        for (name, p) in description.caster_supports() {
            supports.names.push(name);
            supports.points.push(p.xy());
        }
        supports
    }

    /// Their world points on the ground for the platform pose `(x, y, yaw)`, into `out`.
    pub fn world_points_into(&self, pose: [f64; 3], out: &mut Vec<Vector3<f64>>) {
        let (s, c) = pose[2].sin_cos();
        out.clear();
        out.extend(self.points.iter().map(|p| {
            Vector3::new(
                pose[0] + c * p.x - s * p.y,
                pose[1] + s * p.x + c * p.y,
                0.0,
            )
        }));
    }
}

/// The ground's reaction on the robot at one instant, as a plant reports it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GroundReaction {
    /// Each support's ground contact point in the world, m (on the ground, z = 0), in the order
    /// of the plant's support names.
    pub points: Vec<Vector3<f64>>,
    /// Each support's normal load, N (never negative).
    pub loads: Vec<f64>,
    /// The net force of the ground on the robot, world frame, N.
    pub force: Vector3<f64>,
    /// The net moment of the ground on the robot about its centre of mass, world frame, N m.
    pub moment: Vector3<f64>,
    /// The robot's centre of mass, world frame, m.
    pub center_of_mass: Vector3<f64>,
    /// Whether the supports' pushing loads could not give the ground's wrench (planar plants:
    /// a support would have to pull).
    pub infeasible: bool,
    /// Whether the reaction comes from contacts that can separate (Rapier), rather than from a
    /// model that holds the platform on the ground (the analytic and slip plants).
    pub contact: bool,
    /// The platform's roll about its x axis, rad (zero in the planar plants).
    pub roll: f64,
    /// The platform's pitch about its y axis, rad (zero in the planar plants).
    pub pitch: f64,
    /// The platform's z axis in the world (+z in the planar plants).
    pub up: Vector3<f64>,
    /// The force along its rolling direction each driven wheel needs from the ground, N (the
    /// no-slip plant's, from its equations of motion; empty where the plant does not say).
    pub wheel_traction: Vec<f64>,
}

/// The tip-over stability of one instant.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stability {
    /// The force-angle measure β, N m (negative: tipping).
    pub margin: f64,
    /// The angle θ of the critical edge, rad.
    pub angle: f64,
    /// The critical edge: the indices of its two supports (counter-clockwise).
    pub edge: [usize; 2],
    /// The centre of pressure, world x and y, m.
    pub center_of_pressure: [f64; 2],
    /// Its signed distance inside the support polygon, m (negative: outside).
    pub pressure_margin: f64,
}

/// The force-angle measure of the net force `f_r` and moment `n_r` (about `c`) acting on the
/// centre of mass `c` besides the supports, about the counter-clockwise polygon `hull` of
/// `points` (world, on the ground): `(β, θ, edge k)` of the critical edge. `None` without a
/// polygon.
pub fn force_angle(
    points: &[Vector3<f64>],
    hull: &[usize],
    c: &Vector3<f64>,
    f_r: &Vector3<f64>,
    n_r: &Vector3<f64>,
) -> Option<(f64, f64, usize)> {
    if hull.len() < 3 {
        return None;
    }
    let mut best: Option<(f64, f64, usize)> = None;
    for k in 0..hull.len() {
        let (p, q) = (points[hull[k]], points[hull[(k + 1) % hull.len()]]);
        let axis = (q - p).normalize();
        let project = |v: &Vector3<f64>| v - axis * axis.dot(v);
        let l = project(&(p - c));
        let l_norm = l.norm();
        let f_i = project(f_r);
        let n_i = axis * axis.dot(n_r);
        let f_star = if l_norm > 0.0 {
            f_i + (l / l_norm).cross(&n_i) / l_norm
        } else {
            f_i
        };
        let f_norm = f_star.norm();
        let (theta, d) = if f_norm > 0.0 && l_norm > 0.0 {
            let f_hat = f_star / f_norm;
            let cosine = (f_hat.dot(&l) / l_norm).clamp(-1.0, 1.0);
            let sign = if f_hat.cross(&(l / l_norm)).dot(&axis) < 0.0 {
                1.0
            } else {
                -1.0
            };
            let d = -l + f_hat * l.dot(&f_hat);
            (sign * cosine.acos(), d.norm())
        } else {
            (0.0, 0.0)
        };
        let beta = theta * d * f_norm;
        if best.is_none_or(|(b, ..)| beta < b) {
            best = Some((beta, theta, k));
        }
    }
    best
}

/// The stability of a ground reaction: its centre of pressure and force-angle measure about
/// the support polygon of its points. `None` when the supports are collinear (no polygon).
pub fn assess(reaction: &GroundReaction) -> Option<Stability> {
    Assessor::default().assess(reaction)
}

/// [`assess`] with its scratch space kept: no allocation once it has seen as many supports.
#[derive(Clone, Debug, Default)]
pub struct Assessor {
    flat: Vec<Vector2<f64>>,
    order: Vec<usize>,
    hull: Vec<usize>,
}

impl Assessor {
    /// The stability of `reaction` (see [`assess`]).
    pub fn assess(&mut self, reaction: &GroundReaction) -> Option<Stability> {
        self.flat.clear();
        self.flat.extend(reaction.points.iter().map(|p| p.xy()));
        convex_hull_into(&self.flat, &mut self.order, &mut self.hull);
        let hull = &self.hull;
        if hull.len() < 3 {
            return None;
        }
        let c = reaction.center_of_mass;
        let f_r = -reaction.force;
        let n_r = -reaction.moment;
        let (margin, angle, k) = force_angle(&reaction.points, hull, &c, &f_r, &n_r)?;
        // The ground's moment about the point of the ground below c: N_c + (c − o) × F.
        let below = Vector3::new(c.x, c.y, 0.0);
        let about_ground = reaction.moment + (c - below).cross(&reaction.force);
        let f_z = reaction.force.z;
        let cop = if f_z > 0.0 {
            Vector2::new(
                below.x - about_ground.y / f_z,
                below.y + about_ground.x / f_z,
            )
        } else {
            c.xy()
        };
        let pressure_margin = distance_inside(&self.flat, hull, &cop).map_or(0.0, |(d, _)| d);
        Some(Stability {
            margin,
            angle,
            edge: [hull[k], hull[(k + 1) % hull.len()]],
            center_of_pressure: [cop.x, cop.y],
            pressure_margin: if f_z > 0.0 { pressure_margin } else { 0.0 },
        })
    }
}

/// The rotation of the platform about a horizontal tip-over axis `axis` (unit, world), rad:
/// positive when the platform's z axis `up` (world) leans over to the axis's right, the
/// outside of a counter-clockwise polygon's edge.
pub fn tilt_about(axis: &Vector3<f64>, up: &Vector3<f64>) -> f64 {
    let inward = Vector3::z().cross(axis);
    (-up.dot(&inward)).clamp(-1.0, 1.0).asin()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box robot at rest on four supports at (±a, ±b), its centre of mass at (cx, cy, h).
    fn resting_box(a: f64, b: f64, com: Vector3<f64>, weight: f64) -> GroundReaction {
        let points = vec![
            Vector3::new(a, b, 0.0),
            Vector3::new(-a, b, 0.0),
            Vector3::new(-a, -b, 0.0),
            Vector3::new(a, -b, 0.0),
        ];
        let flat: Vec<Vector2<f64>> = points.iter().map(|p| p.xy()).collect();
        let mut loads = Vec::new();
        split(&flat, [weight, weight * com.y, -weight * com.x], &mut loads);
        // The ground pushes up by the weight below the centre of mass: its line of action
        // passes through c, no moment about it.
        GroundReaction {
            wheel_traction: Vec::new(),
            points,
            loads,
            force: Vector3::new(0.0, 0.0, weight),
            moment: Vector3::zeros(),
            center_of_mass: com,
            ..GroundReaction::default()
        }
    }

    #[test]
    fn the_force_angle_measure_of_a_resting_box_is_the_hand_computed_one() {
        let (a, b, h, weight) = (0.4, 0.25, 0.6, 98.0);
        let com = Vector3::new(0.1, -0.05, h);
        let s = assess(&resting_box(a, b, com, weight)).unwrap();
        let distances = [a - com.x, b - com.y, a + com.x, b + com.y];
        let expected = distances
            .iter()
            .map(|s| weight * s * (s / h).atan())
            .fold(f64::INFINITY, f64::min);
        assert!(
            (s.margin - expected).abs() < 1e-12,
            "{} against {expected}",
            s.margin
        );
        assert!(
            (s.angle - (0.2_f64 / h).atan()).abs() < 1e-12,
            "{}",
            s.angle
        );
        // The critical edge is y = −b (s = 0.2), from (−a, −b) to (a, −b): supports 2 and 3.
        assert_eq!(s.edge, [2, 3]);
        assert!((s.center_of_pressure[0] - 0.1).abs() < 1e-12);
        assert!((s.center_of_pressure[1] + 0.05).abs() < 1e-12);
        assert!((s.pressure_margin - 0.2).abs() < 1e-12);
    }

    #[test]
    fn an_accelerating_box_tips_when_its_pressure_centre_crosses_the_edge() {
        // Decelerating at d: the inertial force m d pushes c forward at height h; the ground's
        // horizontal force is −m d. The front edge x = a tips when d = g (a − cx) / h.
        let (a, b, h, m, g) = (0.3, 0.3, 0.5, 10.0, 9.81);
        let com = Vector3::new(0.0, 0.0, h);
        let critical = g * a / h;
        for (d, tips) in [(0.9 * critical, false), (1.1 * critical, true)] {
            let mut r = resting_box(a, b, com, m * g);
            r.force = Vector3::new(-m * d, 0.0, m * g);
            // The ground's forces act at z = 0 through the centre of pressure: about c their
            // moment is (p − c) × F with p = (x_p, 0, 0), x_p = h d / g.
            let p = Vector3::new(h * d / g, 0.0, 0.0);
            r.moment = (p - com).cross(&r.force);
            let s = assess(&r).unwrap();
            assert_eq!(s.margin < 0.0, tips, "d = {d}: {s:?}");
            assert_eq!(s.pressure_margin < 0.0, tips);
            assert!((s.center_of_pressure[0] - p.x).abs() < 1e-12);
            assert_eq!(s.edge, [3, 0], "the front edge");
        }
    }

    #[test]
    fn tilt_about_an_edge_is_positive_when_leaning_outward() {
        // The front edge of a counter-clockwise polygon runs along +y; outward is +x.
        let axis = Vector3::y();
        let leaning_forward = Vector3::new(0.1_f64.sin(), 0.0, 0.1_f64.cos());
        assert!((tilt_about(&axis, &leaning_forward) - 0.1).abs() < 1e-12);
        assert!((tilt_about(&axis, &Vector3::z())).abs() < 1e-15);
    }
}
