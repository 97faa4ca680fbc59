//! The ground's reaction on a robot whose platform is held on the ground (the analytic and the
//! slip plant, and a controller's prediction on its nominal model).

use super::{split_with, GroundReaction, Split, SplitScratch, Supports};
use crate::model::{center_of_mass_of_poses, kinematics, Data, Model};
use nalgebra::{DVector, Vector2, Vector3};

/// The ground reaction of a planar plant (the analytic and the slip plant) at `(q, v)` with the
/// accelerations `a` it integrates, into `out`: the ground's wrench on the platform is the
/// force the base's virtual joints transmit in the full model's inverse dynamics (exact: every
/// other force on the robot is gravity, which RNEA includes); its vertical force and tilting
/// moments are split over the supports by [`super::loads::split`] (no support pulls).
pub fn planar_ground_reaction(
    model: &Model,
    data: &mut Data,
    supports: &Supports,
    (q, v, a): (&DVector<f64>, &DVector<f64>, &DVector<f64>),
    (flat, scratch): (&mut Vec<Vector2<f64>>, &mut SplitScratch),
    out: &mut GroundReaction,
) {
    // One pass of forward kinematics for the inverse dynamics and the centre of mass.
    kinematics(model, data, q).rnea(v, a, true);
    let com = center_of_mass_of_poses(model, &data.world);
    // Body 0 (the base's x joint) sits at (x, 0, 0) on the ground with world axes: the
    // spatial force the world exerts through it is [n; f] about that point.
    let wrench = data.forces[0];
    let origin = Vector3::new(q[0], 0.0, 0.0);
    let n_origin = Vector3::new(wrench[0], wrench[1], wrench[2]);
    let force = Vector3::new(wrench[3], wrench[4], wrench[5]);
    supports.world_points_into([q[0], q[1], q[2]], &mut out.points);
    flat.clear();
    flat.extend(out.points.iter().map(|p| (p - origin).xy()));
    let split = split_with(
        flat,
        [force.z, n_origin.x, n_origin.y],
        &mut out.loads,
        scratch,
    );
    out.infeasible = split == Split::Infeasible;
    out.contact = false;
    out.force = force;
    out.moment = n_origin + (origin - com).cross(&force);
    out.center_of_mass = com;
    out.roll = 0.0;
    out.pitch = 0.0;
    out.up = Vector3::z();
}
