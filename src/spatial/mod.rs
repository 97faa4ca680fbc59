//! Spatial (6D) algebra in Featherstone's convention, specialised for speed.
//!
//! A spatial motion vector is `[ω; v]` (angular first), a spatial force `[n; f]`, both expressed
//! in some body frame at that frame's origin. A [`Placement`] is the pose of a child frame C in a
//! parent frame P (`X_PC`: `p_P = rotation · p_C + translation`); it transforms motions and forces
//! between the two frames without building 6×6 matrices.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3, Vector6};

/// Skew-symmetric matrix `[a]×` such that `[a]× b = a × b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Angular part of a spatial vector.
#[inline]
pub fn angular(m: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(m[0], m[1], m[2])
}

/// Linear part of a spatial vector.
#[inline]
pub fn linear(m: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(m[3], m[4], m[5])
}

/// Builds a spatial vector from its angular and linear parts.
#[inline]
pub fn spatial(angular: &Vector3<f64>, linear: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(
        angular.x, angular.y, angular.z, linear.x, linear.y, linear.z,
    )
}

/// Spatial cross product for motions, `v ×ₘ m` (Featherstone's `crm(v) m`).
#[inline]
pub fn cross_motion(v: &Vector6<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let (w, vl) = (angular(v), linear(v));
    let (mw, ml) = (angular(m), linear(m));
    spatial(&w.cross(&mw), &(w.cross(&ml) + vl.cross(&mw)))
}

/// Spatial cross product for forces, `v ×_f f` (Featherstone's `crf(v) f`).
#[inline]
pub fn cross_force(v: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (w, vl) = (angular(v), linear(v));
    let (n, fl) = (angular(f), linear(f));
    spatial(&(w.cross(&n) + vl.cross(&fl)), &w.cross(&fl))
}

/// Pose of a child frame in a parent frame, `X_PC`: `p_P = rotation · p_C + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Orientation of the child frame in the parent frame, `R_PC`.
    pub rotation: Matrix3<f64>,
    /// Position of the child origin in the parent frame, `p_PC`.
    pub translation: Vector3<f64>,
}

impl Default for Placement {
    fn default() -> Self {
        Self::identity()
    }
}

impl Placement {
    /// The identity placement.
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A placement from a rotation matrix and a translation.
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// A pure translation.
    pub fn from_translation(translation: Vector3<f64>) -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation,
        }
    }

    /// URDF `<origin xyz rpy>`: `R = Rz(yaw) Ry(pitch) Rx(roll)` (fixed axes X, Y, Z).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let rotation = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner();
        Self::new(rotation, Vector3::new(xyz[0], xyz[1], xyz[2]))
    }

    /// A rotation by `angle` about the unit `axis`.
    pub fn from_axis_angle(axis: &Unit<Vector3<f64>>, angle: f64) -> Self {
        Self::new(
            Rotation3::from_axis_angle(axis, angle).into_inner(),
            Vector3::zeros(),
        )
    }

    /// Composition `X_AC = X_AB · X_BC` (`self` is `X_AB`).
    #[inline]
    pub fn compose(&self, other: &Placement) -> Placement {
        Placement {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// The inverse placement, `X_CP`.
    pub fn inverse(&self) -> Placement {
        let rt = self.rotation.transpose();
        Placement {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// Maps a point given in the child frame into the parent frame.
    #[inline]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// A motion given in the parent frame, expressed in the child frame:
    /// `ω_C = Rᵀ ω_P`, `v_C = Rᵀ (v_P + ω_P × p)`.
    #[inline]
    pub fn motion_to_child(&self, m: &Vector6<f64>) -> Vector6<f64> {
        let w = angular(m);
        let v = linear(m) + w.cross(&self.translation);
        spatial(&self.rotation.tr_mul(&w), &self.rotation.tr_mul(&v))
    }

    /// A motion given in the child frame, expressed in the parent frame:
    /// `ω_P = R ω_C`, `v_P = R v_C + p × ω_P`.
    #[inline]
    pub fn motion_to_parent(&self, m: &Vector6<f64>) -> Vector6<f64> {
        let w = self.rotation * angular(m);
        let v = self.rotation * linear(m) + self.translation.cross(&w);
        spatial(&w, &v)
    }

    /// A force given in the child frame, expressed in the parent frame:
    /// `f_P = R f_C`, `n_P = R n_C + p × f_P`.
    #[inline]
    pub fn force_to_parent(&self, f: &Vector6<f64>) -> Vector6<f64> {
        let fl = self.rotation * linear(f);
        let n = self.rotation * angular(f) + self.translation.cross(&fl);
        spatial(&n, &fl)
    }
}

/// Rigid-body spatial inertia about a frame origin, in that frame:
/// mass `m`, first moment `h = m c` and rotational inertia `I_O` about the origin.
/// Applied to a motion `[ω; v]` it gives the momentum `[I_O ω + h × v; m v − h × ω]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInertia {
    /// Mass, kg.
    pub mass: f64,
    /// First mass moment `m c`, kg m.
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin, kg m².
    pub rotational: Matrix3<f64>,
}

impl Default for RigidInertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl RigidInertia {
    /// The inertia of nothing (a massless frame).
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }

    /// From mass, centre of mass `c` and rotational inertia about the centre of mass, all in
    /// the body frame: `I_O = I_c − m [c]×[c]×` (parallel axis theorem).
    pub fn from_com(mass: f64, com: Vector3<f64>, inertia_about_com: Matrix3<f64>) -> Self {
        let c = skew(&com);
        Self {
            mass,
            first_moment: com * mass,
            rotational: inertia_about_com - c * c * mass,
        }
    }

    /// Centre of mass in the body frame (origin for a massless body).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// Rotational inertia about the centre of mass, body axes.
    pub fn inertia_about_com(&self) -> Matrix3<f64> {
        if self.mass > 0.0 {
            let c = skew(&self.com());
            self.rotational + c * c * self.mass
        } else {
            self.rotational
        }
    }

    /// Momentum of the body moving with the spatial velocity `v`: `I v`.
    #[inline]
    pub fn apply(&self, v: &Vector6<f64>) -> Vector6<f64> {
        let (w, vl) = (angular(v), linear(v));
        spatial(
            &(self.rotational * w + self.first_moment.cross(&vl)),
            &(vl * self.mass - self.first_moment.cross(&w)),
        )
    }

    /// This inertia (given in the child frame) expressed in the parent frame of `x` (`X_PC`):
    /// `h_P = R h + m p` and `I_P = R I_O Rᵀ − [h']×[p]× − [p]×[h']× − m [p]×[p]×` with
    /// `h' = R h`, evaluated with `[a]×[b]× = b aᵀ − (a·b) 1`.
    #[inline]
    pub fn to_parent(&self, x: &Placement) -> RigidInertia {
        let r = &x.rotation;
        let p = &x.translation;
        let h_rot = r * self.first_moment;
        let i_rot = r * self.rotational * r.transpose();
        let hp = h_rot.dot(p);
        let pp = p.dot(p);
        let mut rotational =
            i_rot - (p * h_rot.transpose() + h_rot * p.transpose() + p * p.transpose() * self.mass);
        let diagonal = 2.0 * hp + self.mass * pp;
        rotational[(0, 0)] += diagonal;
        rotational[(1, 1)] += diagonal;
        rotational[(2, 2)] += diagonal;
        RigidInertia {
            mass: self.mass,
            first_moment: h_rot + p * self.mass,
            rotational,
        }
    }

    /// Sum of two inertias given in the same frame.
    #[inline]
    pub fn add(&self, other: &RigidInertia) -> RigidInertia {
        RigidInertia {
            mass: self.mass + other.mass,
            first_moment: self.first_moment + other.first_moment,
            rotational: self.rotational + other.rotational,
        }
    }

    /// Kinetic energy `½ vᵀ I v` of the body moving with spatial velocity `v`.
    pub fn kinetic_energy(&self, v: &Vector6<f64>) -> f64 {
        0.5 * v.dot(&self.apply(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::Matrix6;

    fn motion_matrix(x: &Placement) -> Matrix6<f64> {
        // Featherstone's ᶜX_P = [E 0; −E[p]× E] with E = Rᵀ.
        let e = x.rotation.transpose();
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        m.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(-e * skew(&x.translation)));
        m
    }

    fn inertia_matrix(i: &RigidInertia) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        let h = skew(&i.first_moment);
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&i.rotational);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&h);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&h.transpose());
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * i.mass));
        m
    }

    fn sample() -> (Placement, RigidInertia) {
        let x = Placement::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -1.1, 2.0]);
        let i = RigidInertia::from_com(
            2.5,
            Vector3::new(0.1, 0.2, -0.3),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.4, -0.03, 0.02, -0.03, 0.5),
        );
        (x, i)
    }

    #[test]
    fn transforms_match_six_by_six_matrices() {
        let (x, _) = sample();
        let m = Vector6::new(0.1, -0.7, 0.3, 1.2, 0.4, -0.5);
        let xm = motion_matrix(&x);
        assert_relative_eq!(x.motion_to_child(&m), xm * m, epsilon = 1e-14);
        assert_relative_eq!(
            x.motion_to_parent(&x.motion_to_child(&m)),
            m,
            epsilon = 1e-14
        );
        // X*ᵀ = Xᵀ for forces towards the parent.
        assert_relative_eq!(x.force_to_parent(&m), xm.transpose() * m, epsilon = 1e-14);
    }

    #[test]
    fn inertia_transform_is_congruence() {
        let (x, i) = sample();
        let xm = motion_matrix(&x);
        let expected = xm.transpose() * inertia_matrix(&i) * xm;
        assert_relative_eq!(inertia_matrix(&i.to_parent(&x)), expected, epsilon = 1e-13);
    }

    #[test]
    fn cross_products_are_adjoints() {
        let v = Vector6::new(0.3, -0.2, 0.9, 0.5, 0.1, -0.4);
        let m = Vector6::new(-0.6, 0.4, 0.2, 0.3, -0.8, 0.7);
        let f = Vector6::new(0.2, 0.5, -0.1, 0.9, 0.3, 0.6);
        // crf(v) = −crm(v)ᵀ, so fᵀ (v ×ₘ m) = −(v ×_f f)ᵀ m.
        assert_relative_eq!(
            f.dot(&cross_motion(&v, &m)),
            -cross_force(&v, &f).dot(&m),
            epsilon = 1e-14
        );
    }

    #[test]
    fn com_round_trip() {
        let (_, i) = sample();
        assert_relative_eq!(i.com(), Vector3::new(0.1, 0.2, -0.3), epsilon = 1e-14);
        assert_relative_eq!(
            i.inertia_about_com(),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.4, -0.03, 0.02, -0.03, 0.5),
            epsilon = 1e-14
        );
    }
}
