//! The split of the driven wheels' lateral friction in the warm start that Rapier keeps between
//! steps (docs/plants.md, "The wheels' lateral squeeze").
//!
//! Both wheels of a differential drive resist the same sideways motion of the axle, so for
//! rigid contacts only the sum of their lateral friction forces is determined, not its split:
//! `f_right + f_left` is fixed by the dynamics, `f_right − f_left` (the two wheels squeezing or
//! spreading the axle) moves nothing. Rapier's projected Gauss–Seidel solver starts every step
//! from the last one's impulses and keeps whatever split the transients of the first steps
//! left: the published TurtleBot3 Burger settles with its wheels squeezing each other at
//! 0.48 N, a tenth of their load. That does no harm while the axles are exactly horizontal; a
//! wheel axle tilted in the platform (the URDF's `rpy="-1.57 0 0"`, 0.8 mrad) on a platform
//! that pitches (on a caster above the wheels' plane) has a small component `a_x` along the
//! heading, the squeeze then needs `a_x f` of longitudinal friction at each wheel to leave the
//! free wheel unloaded about its axle, in opposite directions at the two wheels: a yaw couple,
//! and the robot turns on the spot at rest. Compliant contacts (a tyre, MuJoCo's and Drake's
//! regularized solvers) share the lateral force in proportion to their stiffness instead.
//!
//! [`relax_lateral_squeeze`] sets the warm start's split after every step to the loads' split,
//! `f_k = (f_right + f_left) N_k / (N_right + N_left)` (the split of two tyres of cornering
//! stiffness proportional to load at the same slip angle; equal loads share equally, and a
//! share never leaves a wheel's friction cone when the sum fits both), keeping the sum and
//! every other component. The solver then converges from there.

use rapier3d_f64::prelude::*;

/// How the Rapier plant splits the warm start of the two driven wheels' lateral friction
/// (a scenario's `[rapier] wheel_lateral_split`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LateralSplit {
    /// In proportion to the wheels' loads, after every step (default).
    #[default]
    Load,
    /// As Rapier's solver left it (Rapier 0.36.1; for comparisons).
    Solver,
}

/// The lateral forces `lateral` of two wheels carrying `loads`, shared in proportion to the
/// loads with their sum kept: `f_k = (f_0 + f_1) N_k / (N_0 + N_1)`. `None` when the wheels
/// carry no load between them (nothing to share).
pub fn split_by_load(lateral: [f64; 2], loads: [f64; 2]) -> Option<[f64; 2]> {
    let total_load = loads[0] + loads[1];
    let loaded = total_load > 0.0 && loads.iter().all(|n| *n >= 0.0);
    if !loaded {
        return None;
    }
    let sum = lateral[0] + lateral[1];
    Some(loads.map(|n| sum * n / total_load))
}

/// One wheel's contact with the ground as the warm start holds it: the normal impulse, the
/// lateral tangent impulse (along `axle` in the contact's tangent plane, in the convention of
/// force on the wheel) and its number of points.
fn warm_start(
    narrow_phase: &mut NarrowPhase,
    wheel: ColliderHandle,
    ground: ColliderHandle,
    axle: Vector,
) -> Option<(f64, f64, usize)> {
    let pair = narrow_phase.contact_pair_mut(wheel, ground)?;
    let sign = if pair.collider1 == wheel { 1.0 } else { -1.0 };
    let (mut load, mut lateral, mut points) = (0.0, 0.0, 0);
    for manifold in pair.solver_manifolds_mut() {
        let direction = lateral_direction(axle, manifold.data.normal)?;
        for point in &manifold.points {
            load += point.data.warmstart_impulse;
            lateral += sign * point.data.warmstart_tangent_world.dot(direction);
            points += 1;
        }
    }
    (points > 0).then_some((load, lateral, points))
}

/// The axle's direction in the tangent plane of a contact of normal `normal`.
fn lateral_direction(axle: Vector, normal: Vector) -> Option<Vector> {
    let tangential = axle - normal * axle.dot(normal);
    let length = tangential.length();
    (length > 1e-6).then(|| tangential / length)
}

/// Sets the lateral part of the two wheels' warm-start friction to its split by load
/// ([`split_by_load`]); `axle` is the wheels' axle direction in the world. A wheel off the
/// ground leaves the warm start as it is.
pub(super) fn relax_lateral_squeeze(
    narrow_phase: &mut NarrowPhase,
    wheels: [ColliderHandle; 2],
    ground: ColliderHandle,
    axle: Vector,
) {
    let (Some(right), Some(left)) = (
        warm_start(narrow_phase, wheels[0], ground, axle),
        warm_start(narrow_phase, wheels[1], ground, axle),
    ) else {
        return;
    };
    let Some(shares) = split_by_load([right.1, left.1], [right.0, left.0]) else {
        return;
    };
    for (k, (wheel, held)) in wheels.into_iter().zip([right, left]).enumerate() {
        let change = (shares[k] - held.1) / held.2 as f64;
        let Some(pair) = narrow_phase.contact_pair_mut(wheel, ground) else {
            continue;
        };
        let sign = if pair.collider1 == wheel { 1.0 } else { -1.0 };
        for manifold in pair.solver_manifolds_mut() {
            let Some(direction) = lateral_direction(axle, manifold.data.normal) else {
                continue;
            };
            for point in &mut manifold.points {
                point.data.warmstart_tangent_world += direction * (sign * change);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_split_keeps_the_sum_and_follows_the_loads() {
        let shares = split_by_load([0.48, -0.47], [4.7, 4.7]).unwrap();
        assert!((shares[0] - 0.005).abs() < 1e-15 && (shares[1] - 0.005).abs() < 1e-15);
        let shares = split_by_load([0.3, 0.1], [1.0, 3.0]).unwrap();
        assert!((shares[0] - 0.1).abs() < 1e-15 && (shares[1] - 0.3).abs() < 1e-15);
        assert_eq!(split_by_load([1.0, 1.0], [0.0, 0.0]), None);
        assert_eq!(split_by_load([1.0, 1.0], [f64::NAN, 1.0]), None);
    }

    #[test]
    fn the_lateral_direction_lies_in_the_contact_plane() {
        let d = lateral_direction(Vector::new(0.0, 1.0, 0.01), Vector::Z).unwrap();
        assert!((d - Vector::Y).length() < 1e-15);
        assert_eq!(lateral_direction(Vector::Z, Vector::Z), None);
    }
}
