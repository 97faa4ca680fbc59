//! Conversions between mobman's placements and vectors and Rapier's.

use crate::spatial::Placement;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::{Pose, Vector};

/// A placement as an isometry.
pub(super) fn to_iso(p: &Placement) -> Isometry3<f64> {
    let rotation = UnitQuaternion::from_matrix(&p.rotation);
    Isometry3::from_parts(Translation3::from(p.translation), rotation)
}

/// A placement as Rapier's pose.
pub(super) fn to_pose(p: &Placement) -> Pose {
    to_iso(p).into()
}

/// A vector as Rapier's.
pub(super) fn vec3(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}
