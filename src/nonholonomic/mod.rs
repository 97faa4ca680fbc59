//! The nonholonomic reduction: rolling without slipping of the two driven wheels.
//!
//! Constraint `A(q) q' = 0` (the report's (3.5)–(3.6) and the derivative of (3.4), for any wheel
//! placement): three rows, no lateral velocity at the axle midpoint P_w, and each wheel centre
//! moving forward at `±r φ'`. A basis `S(q)` of its null space gives `q' = S(q) ν` with
//! `ν = (φ'_r, φ'_l, arm rates…, other joint rates…)`, the report's `q_u'`. The reduced dynamics
//! (the report's (3.22)) are
//!
//! `Sᵀ M S ν' + Sᵀ (M S' ν + h) = Sᵀ τ`.
//!
//! `S(q)` depends on the heading only: the platform velocity in its own frame is `K φ'`
//! ([`Model::base_from_wheels`]), turned into the world by the yaw.

use crate::model::{rnea, Data, Model};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

fn yaw_rotation(yaw: f64) -> Matrix3<f64> {
    let (s, c) = yaw.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The constraint matrix `A(q)`, 3 × nv: rows lateral (axle midpoint), right wheel
/// longitudinal, left wheel longitudinal.
pub fn constraint_matrix(model: &Model, q: &DVector<f64>) -> DMatrix<f64> {
    let mut a = DMatrix::zeros(3, model.nv());
    let r = yaw_rotation(q[2]);
    let axle = r * model.axle_direction;
    let forward = axle.cross(&Vector3::z());
    let mid = 0.5 * (model.wheels[0].center + model.wheels[1].center);
    let mut put = |row: usize, direction: &Vector3<f64>, point_root: &Vector3<f64>| {
        let lever = Vector3::z().cross(&(r * point_root)).dot(direction);
        a[(row, 0)] = direction.x;
        a[(row, 1)] = direction.y;
        a[(row, 2)] = lever;
    };
    put(0, &axle, &mid);
    put(1, &forward, &model.wheels[0].center);
    put(2, &forward, &model.wheels[1].center);
    for (k, w) in model.wheels.iter().enumerate() {
        a[(k + 1, w.coordinate)] = -w.forward_sign * w.radius;
    }
    a
}

/// Writes `S(q)` (nv × nν, rows = coordinates) into `s`.
pub fn constraint_basis_into(model: &Model, q: &DVector<f64>, s: &mut DMatrix<f64>) {
    s.fill(0.0);
    let base = yaw_rotation(q[2]) * model.base_from_wheels;
    for r in 0..3 {
        for c in 0..2 {
            s[(r, c)] = base[(r, c)];
        }
    }
    for (i, m) in model.reduced_map.iter().enumerate() {
        if m.column != usize::MAX {
            s[(i + 3, m.column)] = m.factor;
        }
    }
}

/// The basis `S(q)` of the allowed velocities, nv × nν.
pub fn constraint_basis(model: &Model, q: &DVector<f64>) -> DMatrix<f64> {
    let mut s = DMatrix::zeros(model.nv(), model.nu());
    constraint_basis_into(model, q, &mut s);
    s
}

/// Writes `S'(q, ν) ν` into `out` (only the base rows are non-zero: `S` depends on the yaw).
pub fn basis_derivative_times_nu_into(model: &Model, q: &DVector<f64>, nu: &DVector<f64>, out: &mut DVector<f64>) {
    out.fill(0.0);
    let body = model.base_from_wheels * nalgebra::Vector2::new(nu[0], nu[1]);
    let yaw_rate = body.z;
    let (s, c) = q[2].sin_cos();
    // d/dt R(ψ) = ψ' [[−s, −c, 0], [c, −s, 0], [0, 0, 0]].
    out[0] = yaw_rate * (-s * body.x - c * body.y);
    out[1] = yaw_rate * (c * body.x - s * body.y);
}

/// Writes the full velocity `v = S(q) ν` into `v`.
pub fn velocity_from_reduced_into(model: &Model, q: &DVector<f64>, nu: &DVector<f64>, v: &mut DVector<f64>) {
    let body = model.base_from_wheels * nalgebra::Vector2::new(nu[0], nu[1]);
    let world = yaw_rotation(q[2]) * body;
    v[0] = world.x;
    v[1] = world.y;
    v[2] = world.z;
    for (i, m) in model.reduced_map.iter().enumerate() {
        v[i + 3] = if m.column == usize::MAX { 0.0 } else { m.factor * nu[m.column] };
    }
}

/// The reduced rates `ν` of a full velocity (read off the wheel and joint coordinates; the
/// caller checks the constraint with [`constraint_matrix`]).
pub fn reduced_from_velocity(model: &Model, v: &DVector<f64>) -> DVector<f64> {
    DVector::from_iterator(model.nu(), model.reduced_coordinates.iter().map(|&c| v[c]))
}

/// Scratch space for the reduced dynamics.
#[derive(Clone, Debug)]
pub struct ReducedData {
    /// `S(q)`, nv × nν.
    pub basis: DMatrix<f64>,
    /// `M S`, nv × nν.
    pub mass_times_basis: DMatrix<f64>,
    /// `Sᵀ M S`, nν × nν.
    pub mass_matrix: DMatrix<f64>,
    /// `Sᵀ (M S' ν + h)`, nν.
    pub bias: DVector<f64>,
    /// `v = S ν`.
    pub velocity: DVector<f64>,
    /// `S' ν`.
    pub basis_rate: DVector<f64>,
}

impl ReducedData {
    /// Scratch space sized for `model`.
    pub fn new(model: &Model) -> Self {
        let (n, m) = (model.nv(), model.nu());
        Self {
            basis: DMatrix::zeros(n, m),
            mass_times_basis: DMatrix::zeros(n, m),
            mass_matrix: DMatrix::zeros(m, m),
            bias: DVector::zeros(m),
            velocity: DVector::zeros(n),
            basis_rate: DVector::zeros(n),
        }
    }
}

/// The reduced dynamics at `(q, ν)`: `reduced.mass_matrix = Sᵀ M S` and
/// `reduced.bias = Sᵀ (M S' ν + h(q, S ν))`, so that `mass_matrix ν' + bias = Sᵀ τ`.
/// `M S' ν + h` is one RNEA call with `v = S ν` and `a = S' ν`.
pub fn reduced_dynamics(model: &Model, data: &mut Data, reduced: &mut ReducedData, q: &DVector<f64>, nu: &DVector<f64>) {
    constraint_basis_into(model, q, &mut reduced.basis);
    velocity_from_reduced_into(model, q, nu, &mut reduced.velocity);
    basis_derivative_times_nu_into(model, q, nu, &mut reduced.basis_rate);
    let m = crate::model::crba(model, data, q);
    reduced.mass_times_basis.gemm(1.0, m, &reduced.basis, 0.0);
    reduced
        .mass_matrix
        .gemm_tr(1.0, &reduced.basis, &reduced.mass_times_basis, 0.0);
    let h = rnea(model, data, q, &reduced.velocity, &reduced.basis_rate);
    reduced.bias.gemv_tr(1.0, &reduced.basis, h, 0.0);
}

/// Solves `a x = b` in place for a symmetric positive-definite `a` (Cholesky, no allocation;
/// `a` is overwritten by its factor, `b` by the solution). Returns `false` if `a` is not
/// positive definite.
pub fn cholesky_solve_in_place(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    let n = a.nrows();
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[(i, k)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[(k, i)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    true
}
