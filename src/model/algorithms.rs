//! Rigid-body algorithms on a [`Model`] with scratch space in [`Data`]. Each computes what it
//! needs from `q` (no hidden "call forward kinematics first") and returns a reference into `data`.
//! No heap allocation happens inside any of them.

use super::{Data, Model};
use crate::spatial::{cross_force, cross_motion, linear, spatial, Placement};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};

/// Forward kinematics: `X_λ(i),i(q)` into `data.placements` and `X_W,i(q)` into `data.world`.
pub fn forward_kinematics<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &DVector<f64>,
) -> &'a [Placement] {
    for (i, body) in model.bodies.iter().enumerate() {
        let x = body.tree_placement.compose(&body.joint.placement(q[i]));
        data.placements[i] = x;
        data.world[i] = match body.parent {
            Some(p) => data.world[p].compose(&x),
            None => x,
        };
    }
    &data.world
}

fn update_placements(model: &Model, data: &mut Data, q: &DVector<f64>) {
    for (i, body) in model.bodies.iter().enumerate() {
        data.placements[i] = body.tree_placement.compose(&body.joint.placement(q[i]));
    }
}

/// The body poses of one configuration `q`, for algorithms that reuse them (Pinocchio's
/// "call forward kinematics first", made a type): a `Kinematics` exists only after
/// [`kinematics`] has computed `X_λ(i),i(q)` and `X_W,i(q)` into its `Data`, and it holds the
/// `Data` borrowed, so nothing can change those poses while it lives. Its methods then run
/// RNEA, CRBA and frame Jacobians at that `q` without recomputing the placements.
///
/// # Example
///
/// ```
/// use mobman::description::Description;
/// use mobman::model::{kinematics, rnea, Data, Model};
///
/// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch4.urdf");
/// let model = Model::new(&Description::from_urdf_file(urdf)?);
/// let mut data = Data::new(&model);
/// let (q, v, a) = (model.neutral(), model.neutral(), model.neutral());
/// let mut k = kinematics(&model, &mut data, &q);
/// let tau = k.rnea(&v, &a, true).clone();
/// let ee = model.end_effector.expect("the report's robot has an arm");
/// let p = k.frame_pose(ee).translation;
/// let jacobian = k.frame_jacobian_at(ee, &p).clone();
/// assert_eq!(jacobian.ncols(), model.nv());
/// assert_eq!(tau, rnea(&model, &mut Data::new(&model), &q, &v, &a).clone());
/// # Ok::<(), mobman::description::DescriptionError>(())
/// ```
pub struct Kinematics<'a> {
    placements: Placements<'a>,
}

/// The joint placements `X_λ(i),i(q)` of one configuration, for RNEA and CRBA at that `q`
/// without the world poses (the cheaper half of [`Kinematics`], as the reduced dynamics uses
/// it). Exists only after [`placements`] has computed them, and holds the `Data` borrowed.
pub struct Placements<'a> {
    model: &'a Model,
    data: &'a mut Data,
}

/// The joint placements at `q`, kept for reuse: see [`Placements`].
pub fn placements<'a>(model: &'a Model, data: &'a mut Data, q: &DVector<f64>) -> Placements<'a> {
    update_placements(model, data, q);
    Placements { model, data }
}

impl Placements<'_> {
    /// [`rnea`] at this `q` (with or without gravity).
    pub fn rnea(
        &mut self,
        v: &DVector<f64>,
        a: &DVector<f64>,
        with_gravity: bool,
    ) -> &DVector<f64> {
        rnea_from_placements(self.model, self.data, v, a, with_gravity)
    }

    /// [`crba`] at this `q`.
    pub fn crba(&mut self) -> &DMatrix<f64> {
        crba_from_placements(self.model, self.data)
    }

    /// The model and the scratch space, for the algorithms of sibling modules (the regressors)
    /// that run on these placements.
    pub(super) fn parts(&mut self) -> (&Model, &mut Data) {
        (self.model, self.data)
    }
}

/// Forward kinematics at `q`, kept for reuse: see [`Kinematics`].
pub fn kinematics<'a>(model: &'a Model, data: &'a mut Data, q: &DVector<f64>) -> Kinematics<'a> {
    forward_kinematics(model, data, q);
    Kinematics {
        placements: Placements { model, data },
    }
}

impl<'a> Kinematics<'a> {
    /// World pose of body `i`, `X_W,i(q)`.
    pub fn body_pose(&self, i: usize) -> &Placement {
        &self.placements.data.world[i]
    }

    /// World pose of a frame, `X_WF(q)`.
    pub fn frame_pose(&self, frame: usize) -> Placement {
        let f = &self.placements.model.frames[frame];
        self.placements.data.world[f.body].compose(&f.placement)
    }

    /// [`rnea`] at this `q` (with or without gravity).
    pub fn rnea(
        &mut self,
        v: &DVector<f64>,
        a: &DVector<f64>,
        with_gravity: bool,
    ) -> &DVector<f64> {
        self.placements.rnea(v, a, with_gravity)
    }

    /// [`crba`] at this `q`.
    pub fn crba(&mut self) -> &DMatrix<f64> {
        self.placements.crba()
    }

    /// The joint placements of this pass, for the algorithms that need only them (RNEA, CRBA,
    /// the regressors of [`crate::model::regressor`]) without recomputing them.
    pub fn placements(&mut self) -> &mut Placements<'a> {
        &mut self.placements
    }

    /// The Jacobian of the world point `p` attached to `frame`'s body (rows `[linear; angular]`,
    /// world axes): [`frame_jacobian`] when `p` is the frame origin.
    pub fn frame_jacobian_at(&mut self, frame: usize, p: &Vector3<f64>) -> &DMatrix<f64> {
        frame_jacobian_from_world(self.placements.model, self.placements.data, frame, p)
    }
}

/// Recursive Newton–Euler: the generalized forces `τ = M(q) a + C(q, v) v + g(q)` (Featherstone,
/// *Rigid Body Dynamics Algorithms*, Table 5.1; gravity as a fictitious base acceleration −g).
///
/// # Example
///
/// CRBA and RNEA agree: column j of `M(q)` is `RNEA(q, 0, e_j) − g(q)`.
///
/// ```
/// use mobman::description::Description;
/// use mobman::model::{crba, gravity, rnea, Data, Model};
/// use nalgebra::DVector;
///
/// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch4.urdf");
/// let model = Model::new(&Description::from_urdf_file(urdf)?);
/// let mut data = Data::new(&model);
/// let q = DVector::from_fn(model.nv(), |i, _| 0.1 * i as f64);
/// let m = crba(&model, &mut data, &q).clone();
/// let g = gravity(&model, &mut data, &q).clone();
/// let (zero, e3) = (DVector::zeros(model.nv()), DVector::from_fn(model.nv(), |i, _| f64::from(i == 3)));
/// let column = rnea(&model, &mut data, &q, &zero, &e3) - &g;
/// assert!((column - m.column(3)).norm() < 1e-12);
/// # Ok::<(), mobman::description::DescriptionError>(())
/// ```
pub fn rnea<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
) -> &'a DVector<f64> {
    rnea_with_gravity(model, data, q, v, a, true)
}

/// RNEA with or without gravity.
pub fn rnea_with_gravity<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
    with_gravity: bool,
) -> &'a DVector<f64> {
    update_placements(model, data, q);
    rnea_from_placements(model, data, v, a, with_gravity)
}

/// RNEA on the placements already in `data` (see [`Kinematics::rnea`]).
fn rnea_from_placements<'a>(
    model: &Model,
    data: &'a mut Data,
    v: &DVector<f64>,
    a: &DVector<f64>,
    with_gravity: bool,
) -> &'a DVector<f64> {
    let g = if with_gravity {
        model.gravity
    } else {
        Vector3::zeros()
    };
    let a_world = spatial(&Vector3::zeros(), &(-g));
    for (i, body) in model.bodies.iter().enumerate() {
        let x = &data.placements[i];
        let s = body.joint.motion_subspace();
        let v_joint = s * v[i];
        let (v_parent, a_parent) = match body.parent {
            Some(p) => (data.velocities[p], data.accelerations[p]),
            None => (Vector6::zeros(), a_world),
        };
        let vi = x.motion_to_child(&v_parent) + v_joint;
        let ai = x.motion_to_child(&a_parent) + s * a[i] + cross_motion(&vi, &v_joint);
        data.velocities[i] = vi;
        data.accelerations[i] = ai;
        data.forces[i] = body.inertia.apply(&ai) + cross_force(&vi, &body.inertia.apply(&vi));
    }
    for i in (0..model.bodies.len()).rev() {
        let body = &model.bodies[i];
        data.tau[i] = body.joint.motion_subspace().dot(&data.forces[i]);
        // A rotor's reflected inertia, spinning with the coordinate (the model's armature).
        if model.armature[i] != 0.0 {
            data.tau[i] += model.armature[i] * a[i];
        }
        if let Some(p) = body.parent {
            let f = data.placements[i].force_to_parent(&data.forces[i]);
            data.forces[p] += f;
        }
    }
    &data.tau
}

/// Composite rigid body algorithm: the joint-space mass matrix `M(q)` (Featherstone Table 6.2);
/// see [`rnea`] for an example that checks one against the other.
pub fn crba<'a>(model: &Model, data: &'a mut Data, q: &DVector<f64>) -> &'a DMatrix<f64> {
    update_placements(model, data, q);
    crba_from_placements(model, data)
}

/// CRBA on the placements already in `data` (see [`Kinematics::crba`]).
fn crba_from_placements<'a>(model: &Model, data: &'a mut Data) -> &'a DMatrix<f64> {
    for (i, body) in model.bodies.iter().enumerate() {
        data.composite[i] = body.inertia;
    }
    for i in (0..model.bodies.len()).rev() {
        if let Some(p) = model.bodies[i].parent {
            let c = data.composite[i].to_parent(&data.placements[i]);
            data.composite[p] = data.composite[p].add(&c);
        }
    }
    for i in 0..model.bodies.len() {
        let mut f = data.composite[i].apply(&model.bodies[i].joint.motion_subspace());
        data.mass_matrix[(i, i)] = model.bodies[i].joint.motion_subspace().dot(&f);
        if model.armature[i] != 0.0 {
            data.mass_matrix[(i, i)] += model.armature[i];
        }
        let mut j = i;
        while let Some(p) = model.bodies[j].parent {
            f = data.placements[j].force_to_parent(&f);
            j = p;
            let mij = model.bodies[j].joint.motion_subspace().dot(&f);
            data.mass_matrix[(i, j)] = mij;
            data.mass_matrix[(j, i)] = mij;
        }
    }
    &data.mass_matrix
}

/// The bias forces `h(q, v) = C(q, v) v + g(q)` (RNEA with zero acceleration).
pub fn bias<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> &'a DVector<f64> {
    let mut zero = std::mem::take(&mut data.work[0]);
    zero.fill(0.0);
    rnea(model, data, q, v, &zero);
    data.work[0] = zero;
    &data.tau
}

/// The gravity forces `g(q)` (RNEA with zero velocity and acceleration).
pub fn gravity<'a>(model: &Model, data: &'a mut Data, q: &DVector<f64>) -> &'a DVector<f64> {
    let mut zero = std::mem::take(&mut data.work[0]);
    zero.fill(0.0);
    rnea(model, data, q, &zero, &zero);
    data.work[0] = zero;
    &data.tau
}

/// The Coriolis matrix `C(q, v)` built from Christoffel symbols of the first kind,
/// `C_ij = Σ_k ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) v_k`, so that `M' − 2C` is skew-symmetric.
/// Computed exactly by polarization of RNEA without gravity, `b(u) = C(q, u) u`: since
/// `C(q, v) w` is the symmetric bilinear Christoffel form, `C(q, v) e_j = ½ (b(v + e_j) − b(v) − b(e_j))`.
pub fn coriolis_matrix<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> &'a DMatrix<f64> {
    let n = model.nv();
    let mut zero = std::mem::take(&mut data.work[0]);
    let mut b_v = std::mem::take(&mut data.work[1]);
    let mut u = std::mem::take(&mut data.work[2]);
    zero.fill(0.0);
    rnea_with_gravity(model, data, q, v, &zero, false);
    b_v.copy_from(&data.tau);
    for j in 0..n {
        u.fill(0.0);
        u[j] = 1.0;
        rnea_with_gravity(model, data, q, &u, &zero, false);
        for i in 0..n {
            data.coriolis[(i, j)] = -0.5 * (data.tau[i] + b_v[i]);
        }
        u.copy_from(v);
        u[j] += 1.0;
        rnea_with_gravity(model, data, q, &u, &zero, false);
        for i in 0..n {
            data.coriolis[(i, j)] += 0.5 * data.tau[i];
        }
    }
    data.work[0] = zero;
    data.work[1] = b_v;
    data.work[2] = u;
    &data.coriolis
}

/// Pose of a frame in the world, `X_WF(q)`.
pub fn frame_placement(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    frame: usize,
) -> Placement {
    forward_kinematics(model, data, q);
    let f = &model.frames[frame];
    data.world[f.body].compose(&f.placement)
}

/// Jacobian of a frame, 6 × nv, rows `[linear; angular]`: the velocity of the frame origin and
/// the angular velocity of the frame, both in world axes (Pinocchio's `LOCAL_WORLD_ALIGNED`):
/// `[p'_WF; ω_WF] = J(q) v`.
pub fn frame_jacobian<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &DVector<f64>,
    frame: usize,
) -> &'a DMatrix<f64> {
    let p = frame_placement(model, data, q, frame).translation;
    frame_jacobian_from_world(model, data, frame, &p)
}

/// [`frame_jacobian`] on the body poses already in `data.world`, at the world point `p`
/// attached to the frame's body (see [`Kinematics::frame_jacobian_at`]).
fn frame_jacobian_from_world<'a>(
    model: &Model,
    data: &'a mut Data,
    frame: usize,
    p: &Vector3<f64>,
) -> &'a DMatrix<f64> {
    data.jacobian.fill(0.0);
    let mut body = Some(model.frames[frame].body);
    while let Some(i) = body {
        let x = &data.world[i];
        let s = model.bodies[i].joint.motion_subspace();
        // The joint's motion in world axes, referred to the frame origin p.
        let w = x.rotation * Vector3::new(s[0], s[1], s[2]);
        let v_origin = x.rotation * linear(&s) + x.translation.cross(&w);
        let v_p = v_origin + w.cross(p);
        for r in 0..3 {
            data.jacobian[(r, i)] = v_p[r];
            data.jacobian[(r + 3, i)] = w[r];
        }
        body = model.bodies[i].parent;
    }
    &data.jacobian
}

/// Kinetic energy `½ Σ vᵢᵀ Iᵢ vᵢ` summed over the bodies (independent of the mass matrix).
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &DVector<f64>, v: &DVector<f64>) -> f64 {
    let mut zero = std::mem::take(&mut data.work[0]);
    zero.fill(0.0);
    rnea_with_gravity(model, data, q, v, &zero, false);
    data.work[0] = zero;
    model
        .bodies
        .iter()
        .zip(&data.velocities)
        .map(|(b, v)| b.inertia.kinetic_energy(v))
        .sum()
}

/// Potential energy of gravity, `−Σ mᵢ g · c_i` (zero at the ground).
pub fn potential_energy(model: &Model, data: &mut Data, q: &DVector<f64>) -> f64 {
    forward_kinematics(model, data, q);
    model
        .bodies
        .iter()
        .zip(&data.world)
        .map(|(b, x)| -b.inertia.mass * model.gravity.dot(&x.transform_point(&b.inertia.com())))
        .sum()
}

/// Centre of mass of the whole robot in the world.
pub fn center_of_mass(model: &Model, data: &mut Data, q: &DVector<f64>) -> Vector3<f64> {
    forward_kinematics(model, data, q);
    center_of_mass_of_poses(model, &data.world)
}

/// Centre of mass of the whole robot with its bodies at the world poses `world` (those of
/// [`forward_kinematics`] or [`kinematics`]).
pub fn center_of_mass_of_poses(model: &Model, world: &[Placement]) -> Vector3<f64> {
    let mut moment = Vector3::zeros();
    for (b, x) in model.bodies.iter().zip(world) {
        moment += x.transform_point(&b.inertia.com()) * b.inertia.mass;
    }
    moment / model.total_mass()
}

/// The whole robot's moment of inertia about the line through `point` along the unit `axis`
/// (world frame), its joints locked, with its bodies at the world poses `world` (those of
/// [`forward_kinematics`]), kg m²: each body's own inertia about its centre of mass along the
/// axis plus its mass times its centre's squared distance from the line (parallel axes).
pub fn inertia_about_line(
    model: &Model,
    world: &[Placement],
    point: &Vector3<f64>,
    axis: &Vector3<f64>,
) -> f64 {
    model
        .bodies
        .iter()
        .zip(world)
        .map(|(b, x)| {
            let (m, c) = (b.inertia.mass, b.inertia.com());
            let own = b.inertia.rotational
                - m * (c.norm_squared() * nalgebra::Matrix3::identity() - c * c.transpose());
            let u = x.rotation.transpose() * axis;
            let distance = axis.cross(&(x.transform_point(&c) - point)).norm_squared();
            u.dot(&(own * u)) + m * distance
        })
        .sum()
}

/// Classical (not spatial) linear acceleration of a frame origin in world axes for the motion
/// `(q, v, a)`, gravity excluded: `p''_WF = J(q) a + J'(q, v) v`. With `a = 0` it is the
/// velocity-product term `J' v`. From the RNEA forward pass: for a point `r` of body b,
/// `p'' = R_WB (a_lin + α × r + ω × (v_lin + ω × r))` with the body's spatial velocity `[ω; v_lin]`
/// and spatial acceleration `[α; a_lin]`.
pub fn frame_classical_acceleration(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
    frame: usize,
) -> Vector3<f64> {
    frame_accelerations(model, data, q, v, a, frame).0
}

/// The classical linear acceleration of a frame origin ([`frame_classical_acceleration`]) and
/// the angular acceleration of the frame, both in world axes: `[p''; ω'] = J a + J' v`. The
/// angular part is `R_WB α` (a body's angular acceleration is the same in any frame attached
/// to it, since `ω × ω = 0`).
pub fn frame_accelerations(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
    frame: usize,
) -> (Vector3<f64>, Vector3<f64>) {
    rnea_with_gravity(model, data, q, v, a, false);
    forward_kinematics(model, data, q);
    let f = &model.frames[frame];
    let r = f.placement.translation;
    let (vel, acc) = (data.velocities[f.body], data.accelerations[f.body]);
    let w = crate::spatial::angular(&vel);
    let alpha = crate::spatial::angular(&acc);
    let point_velocity = linear(&vel) + w.cross(&r);
    let body = linear(&acc) + alpha.cross(&r) + w.cross(&point_velocity);
    let rotation = data.world[f.body].rotation;
    (rotation * body, rotation * alpha)
}

/// `out = a b`, one matrix-vector product per column of `b`: the same arithmetic nalgebra uses
/// for small products, without the heap packing buffer its large-matrix kernel allocates.
pub fn product_by_columns<SA, SB>(
    out: &mut nalgebra::DMatrix<f64>,
    a: &nalgebra::Matrix<f64, nalgebra::Dyn, nalgebra::Dyn, SA>,
    b: &nalgebra::Matrix<f64, nalgebra::Dyn, nalgebra::Dyn, SB>,
) where
    SA: nalgebra::Storage<f64, nalgebra::Dyn, nalgebra::Dyn>,
    SB: nalgebra::Storage<f64, nalgebra::Dyn, nalgebra::Dyn>,
{
    for c in 0..b.ncols() {
        out.column_mut(c).gemv(1.0, a, &b.column(c), 0.0);
    }
}
