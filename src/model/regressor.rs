//! Inertial-parameter regressors: the dynamics written as `Y π`, linear in ten parameters per
//! body (Atkeson, An and Hollerbach's identification form; Slotine and Li's adaptive form).
//!
//! A body's parameters, about its frame origin in its own axes, are
//! `π_i = [m, h_x, h_y, h_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz]` (`h = m c`, `I` about the
//! origin): exactly the fields of [`RigidInertia`], so `π` of a model is read off its bodies.
//! The body force of RNEA, `f_i = I_i a_i + v_i ×* I_i v_i`, is linear in `π_i`; its 6 × 10
//! regressor carried up the tree with the force transforms gives the rows of every ancestor.

use super::{placements, Data, Model, Placements};
use crate::spatial::{cross_force, RigidInertia};
use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, Vector3, Vector6};

/// Inertial parameters per body.
pub const BODY_PARAMETERS: usize = 10;

/// `π_i` of a body: `[m, h_x, h_y, h_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz]`.
pub fn body_parameters(inertia: &RigidInertia) -> [f64; BODY_PARAMETERS] {
    let (h, i) = (inertia.first_moment, inertia.rotational);
    [
        inertia.mass,
        h.x,
        h.y,
        h.z,
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)],
    ]
}

/// The rigid inertia of parameters `p` (the inverse of [`body_parameters`]; any values, also
/// non-physical ones, as an adaptive estimate may hold).
pub fn inertia_from_parameters(p: &[f64]) -> RigidInertia {
    RigidInertia {
        mass: p[0],
        first_moment: Vector3::new(p[1], p[2], p[3]),
        rotational: Matrix3::new(p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9]),
    }
}

/// `π` of the whole model, body after body (10 nv entries; the virtual base bodies are zero).
pub fn model_parameters(model: &Model) -> DVector<f64> {
    let mut pi = DVector::zeros(BODY_PARAMETERS * model.nv());
    for (i, body) in model.bodies.iter().enumerate() {
        let p = body_parameters(&body.inertia);
        pi.rows_mut(BODY_PARAMETERS * i, BODY_PARAMETERS)
            .copy_from_slice(&p);
    }
    pi
}

/// The 6 × 10 regressor of a body force `I(π) a + v ×* (I(π) v)`.
fn force_regressor(a: &Vector6<f64>, v: &Vector6<f64>) -> SMatrix<f64, 6, BODY_PARAMETERS> {
    let mut k = SMatrix::<f64, 6, BODY_PARAMETERS>::zeros();
    let mut unit = [0.0; BODY_PARAMETERS];
    for j in 0..BODY_PARAMETERS {
        unit[j] = 1.0;
        let inertia = inertia_from_parameters(&unit);
        unit[j] = 0.0;
        k.set_column(j, &(inertia.apply(a) + cross_force(v, &inertia.apply(v))));
    }
    k
}

/// The RNEA regressor: `Y(q, v, a) π = RNEA(q, v, a)` for every `π` (gravity included when
/// `with_gravity`), nv × 10 nv, the columns of body `i` at `10 i`.
pub fn rnea_regressor(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
    with_gravity: bool,
) -> DMatrix<f64> {
    let n = model.nv();
    let mut y = DMatrix::zeros(n, BODY_PARAMETERS * n);
    rnea_regressor_into(model, data, q, v, a, with_gravity, &mut y);
    y
}

/// [`rnea_regressor`] into `y` (nv × 10 nv), without allocating.
pub fn rnea_regressor_into(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
    with_gravity: bool,
    y: &mut DMatrix<f64>,
) {
    placements(model, data, q).rnea_regressor_into(v, a, with_gravity, y);
}

/// The Slotine–Li regressor: `Y(q, v, v_r, a_r) π = M(q) a_r + C(q, v) v_r + g(q)` with the
/// Christoffel `C` (so that `M' − 2C` is skew, as the adaptive law's proof needs). `C(q, v) v_r`
/// is the polarized bias, `¼ [b(v + v_r) − b(v − v_r)]` with `b(u) = C(q, u) u` (RNEA without
/// gravity at zero acceleration), exact since `C(q, v) w` is symmetric and bilinear in `(v, w)`.
pub fn slotine_li_regressor(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    v_r: &DVector<f64>,
    a_r: &DVector<f64>,
) -> DMatrix<f64> {
    let mut work = RegressorWork::new(model);
    let mut y = DMatrix::zeros(model.nv(), BODY_PARAMETERS * model.nv());
    slotine_li_regressor_into(model, data, q, v, v_r, a_r, &mut work, &mut y);
    y
}

/// Scratch space of [`slotine_li_regressor_into`].
#[derive(Clone, Debug)]
pub struct RegressorWork {
    zero: DVector<f64>,
    velocity: DVector<f64>,
    plus: DMatrix<f64>,
    minus: DMatrix<f64>,
}

impl RegressorWork {
    /// Room for the regressors of `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nv();
        Self {
            zero: DVector::zeros(n),
            velocity: DVector::zeros(n),
            plus: DMatrix::zeros(n, BODY_PARAMETERS * n),
            minus: DMatrix::zeros(n, BODY_PARAMETERS * n),
        }
    }
}

/// [`slotine_li_regressor`] into `y` (nv × 10 nv) on the scratch `work`, without allocating.
#[allow(clippy::too_many_arguments)]
pub fn slotine_li_regressor_into(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
    v_r: &DVector<f64>,
    a_r: &DVector<f64>,
    work: &mut RegressorWork,
    y: &mut DMatrix<f64>,
) {
    placements(model, data, q).slotine_li_regressor_into(v, v_r, a_r, work, y);
}

/// The regressors at the configuration of these placements (the joint placements are not
/// recomputed: a controller that has run forward kinematics for its step reuses them, through
/// [`Kinematics::placements`](super::Kinematics::placements)).
impl Placements<'_> {
    /// [`rnea_regressor_into`] at this `q`.
    pub fn rnea_regressor_into(
        &mut self,
        v: &DVector<f64>,
        a: &DVector<f64>,
        with_gravity: bool,
        y: &mut DMatrix<f64>,
    ) {
        // The forward pass of RNEA: each body's velocity and acceleration.
        self.rnea(v, a, with_gravity);
        let (model, data) = self.parts();
        let n = model.nv();
        y.fill(0.0);
        for i in 0..n {
            let mut f = force_regressor(&data.accelerations[i], &data.velocities[i]);
            let mut j = i;
            loop {
                let s = model.bodies[j].joint.motion_subspace();
                for c in 0..BODY_PARAMETERS {
                    y[(j, BODY_PARAMETERS * i + c)] = s.dot(&f.column(c));
                }
                let Some(parent) = model.bodies[j].parent else {
                    break;
                };
                for c in 0..BODY_PARAMETERS {
                    let column: Vector6<f64> = f.column(c).into_owned();
                    f.set_column(c, &data.placements[j].force_to_parent(&column));
                }
                j = parent;
            }
        }
    }

    /// [`slotine_li_regressor_into`] at this `q`.
    pub fn slotine_li_regressor_into(
        &mut self,
        v: &DVector<f64>,
        v_r: &DVector<f64>,
        a_r: &DVector<f64>,
        work: &mut RegressorWork,
        y: &mut DMatrix<f64>,
    ) {
        self.rnea_regressor_into(&work.zero, a_r, true, y);
        work.velocity.copy_from(v);
        work.velocity += v_r;
        self.rnea_regressor_into(&work.velocity, &work.zero, false, &mut work.plus);
        work.velocity.copy_from(v);
        work.velocity -= v_r;
        self.rnea_regressor_into(&work.velocity, &work.zero, false, &mut work.minus);
        for ((out, plus), minus) in y.iter_mut().zip(work.plus.iter()).zip(work.minus.iter()) {
            *out += (plus - minus) * 0.25;
        }
    }
}
