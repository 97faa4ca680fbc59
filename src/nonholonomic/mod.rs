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

use crate::model::{placements, Data, Model, FIRST_JOINT};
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
        if let Some(column) = m.column {
            s[(i + FIRST_JOINT, column)] = m.factor;
        }
    }
}

/// The basis `S(q)` of the allowed velocities, nv × nν.
pub fn constraint_basis(model: &Model, q: &DVector<f64>) -> DMatrix<f64> {
    let mut s = DMatrix::zeros(model.nv(), model.nu());
    constraint_basis_into(model, q, &mut s);
    s
}

/// Writes `S'(q, ν) ν` into `out` given the full velocity `v = S(q) ν`: only the base rows are
/// non-zero, since `S` depends on the yaw alone and the platform velocity is constant in the
/// platform frame, so its world-frame rate is `ψ' ẑ × (x', y')`: `(−ψ' y', ψ' x')`.
pub fn basis_derivative_times_nu_into(v: &DVector<f64>, out: &mut DVector<f64>) {
    out.fill(0.0);
    out[0] = -v[2] * v[1];
    out[1] = v[2] * v[0];
}

/// Writes the full velocity `v = S(q) ν` into `v`.
pub fn velocity_from_reduced_into(
    model: &Model,
    q: &DVector<f64>,
    nu: &DVector<f64>,
    v: &mut DVector<f64>,
) {
    let body = model.base_from_wheels * nalgebra::Vector2::new(nu[0], nu[1]);
    let world = yaw_rotation(q[2]) * body;
    v[0] = world.x;
    v[1] = world.y;
    v[2] = world.z;
    for (i, m) in model.reduced_map.iter().enumerate() {
        v[i + FIRST_JOINT] = m.column.map_or(0.0, |column| m.factor * nu[column]);
    }
}

/// The reduced rates `ν` of a full velocity (read off the wheel and joint coordinates; the
/// caller checks the constraint with [`constraint_matrix`]).
pub fn reduced_from_velocity(model: &Model, v: &DVector<f64>) -> DVector<f64> {
    let mut nu = DVector::zeros(model.nu());
    reduced_from_velocity_into(model, v, &mut nu);
    nu
}

/// [`reduced_from_velocity`] into `nu` (of length `model.nu()`).
pub fn reduced_from_velocity_into(model: &Model, v: &DVector<f64>, nu: &mut DVector<f64>) {
    for (out, &c) in nu.iter_mut().zip(&model.reduced_coordinates) {
        *out = v[c];
    }
}

/// Scratch space for the reduced dynamics.
#[derive(Clone, Debug)]
pub struct ReducedData {
    /// `S(q)`, nv × nν.
    pub basis: DMatrix<f64>,
    /// `Sᵀ M S`, nν × nν.
    pub mass_matrix: DMatrix<f64>,
    /// `Sᵀ (M S' ν + h)`, nν.
    pub bias: DVector<f64>,
    /// `v = S ν`.
    pub velocity: DVector<f64>,
    /// `S' ν`.
    pub basis_rate: DVector<f64>,
    /// The non-zero entries of each column of `S`, `(row, value)`: the base rows and the wheel
    /// for the wheel columns, one joint (plus its mimic followers) for the others.
    columns: Vec<Vec<(usize, f64)>>,
}

impl ReducedData {
    /// Scratch space sized for `model`.
    pub fn new(model: &Model) -> Self {
        let (n, m) = (model.nv(), model.nu());
        let mut columns: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
        for column in columns.iter_mut().take(2) {
            column.extend([(0, 0.0), (1, 0.0), (2, 0.0)]);
        }
        for (i, map) in model.reduced_map.iter().enumerate() {
            if let Some(column) = map.column {
                columns[column].push((i + FIRST_JOINT, map.factor));
            }
        }
        Self {
            basis: DMatrix::zeros(n, m),
            mass_matrix: DMatrix::zeros(m, m),
            bias: DVector::zeros(m),
            velocity: DVector::zeros(n),
            basis_rate: DVector::zeros(n),
            columns,
        }
    }
}

/// The reduced dynamics at `(q, ν)`: `reduced.mass_matrix = Sᵀ M S` and
/// `reduced.bias = Sᵀ (M S' ν + h(q, S ν) + r(S ν))`, so that `mass_matrix ν' + bias = Sᵀ τ`,
/// where `r_i = d_i v_i + f_i tanh(v_i/ε)` is the joints' `<dynamics>` resistance
/// ([`Model::joint_resistance`]; zero for joints without it): the controllers' nominal model.
/// `M S' ν + h` is one RNEA call with `v = S ν` and `a = S' ν`; the products with `S` use its
/// sparsity (a few non-zeros per column).
pub fn reduced_dynamics(
    model: &Model,
    data: &mut Data,
    reduced: &mut ReducedData,
    q: &DVector<f64>,
    nu: &DVector<f64>,
) {
    reduced_dynamics_with(model, data, reduced, q, nu, true);
}

/// [`reduced_dynamics`] without the joints' `<dynamics>` resistance `r`: the rigid bodies
/// alone, `reduced.bias = Sᵀ (M S' ν + h(q, S ν))`. The plants integrate `r` implicitly over
/// each step instead (`plant::JointResistance`).
pub fn reduced_rigid_dynamics(
    model: &Model,
    data: &mut Data,
    reduced: &mut ReducedData,
    q: &DVector<f64>,
    nu: &DVector<f64>,
) {
    reduced_dynamics_with(model, data, reduced, q, nu, false);
}

fn reduced_dynamics_with(
    model: &Model,
    data: &mut Data,
    reduced: &mut ReducedData,
    q: &DVector<f64>,
    nu: &DVector<f64>,
    resistance: bool,
) {
    constraint_basis_into(model, q, &mut reduced.basis);
    for column in 0..2 {
        for row in 0..3 {
            reduced.columns[column][row].1 = reduced.basis[(row, column)];
        }
    }
    reduced.velocity.fill(0.0);
    for (column, entries) in reduced.columns.iter().enumerate() {
        for &(row, value) in entries {
            reduced.velocity[row] += value * nu[column];
        }
    }
    basis_derivative_times_nu_into(&reduced.velocity, &mut reduced.basis_rate);
    let mut placements = placements(model, data, q);
    let m = placements.crba();
    let columns = &reduced.columns;
    for (a, col_a) in columns.iter().enumerate() {
        for (b, col_b) in columns.iter().enumerate().skip(a) {
            let mut sum = 0.0;
            for &(i, si) in col_a {
                for &(j, sj) in col_b {
                    sum += si * m[(i, j)] * sj;
                }
            }
            reduced.mass_matrix[(a, b)] = sum;
            reduced.mass_matrix[(b, a)] = sum;
        }
    }
    let h = placements.rnea(&reduced.velocity, &reduced.basis_rate, true);
    let v = &reduced.velocity;
    for (a, col) in columns.iter().enumerate() {
        reduced.bias[a] = col
            .iter()
            .map(|&(i, si)| {
                if resistance {
                    si * (h[i] + model.joint_resistance(i, v[i]))
                } else {
                    si * h[i]
                }
            })
            .sum();
    }
}

/// Solves `a x = b` in place for a symmetric positive-definite `a` (Cholesky, no allocation;
/// `a` is overwritten by its factor, `b` by the solution). Returns `false` if `a` is not
/// positive definite.
pub fn cholesky_solve_in_place(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    if !cholesky_factor_in_place(a) {
        return false;
    }
    cholesky_substitute(a, b);
    true
}

/// Factors a symmetric positive-definite `a = L Lᵀ` in place: `L` in its lower triangle (the
/// upper one is left as it was). Returns `false` if `a` is not positive definite.
pub fn cholesky_factor_in_place(a: &mut DMatrix<f64>) -> bool {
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
    true
}

/// Solves `L Lᵀ x = b` in place, `L` the lower triangle of `factor` as
/// [`cholesky_factor_in_place`] leaves it.
pub fn cholesky_substitute(factor: &DMatrix<f64>, b: &mut DVector<f64>) {
    let n = factor.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= factor[(i, k)] * b[k];
        }
        b[i] = s / factor[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= factor[(k, i)] * b[k];
        }
        b[i] = s / factor[(i, i)];
    }
}

/// A full velocity that the rolling constraint does not allow.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "the velocity does not satisfy the rolling constraint: A(q) v = ({:.3e}, {:.3e}, {:.3e}) \
     (lateral, right wheel, left wheel; m/s), and {coordinate} differs by {residual:.3e} from \
     the velocity the wheel and joint rates allow; give the reduced rates ν instead, or v = S(q) ν",
    constraint[0], constraint[1], constraint[2]
)]
pub struct ConstraintViolation {
    /// `A(q) v`.
    pub constraint: [f64; 3],
    /// The coordinate whose velocity is furthest from `S(q) ν`.
    pub coordinate: String,
    /// By how much.
    pub residual: f64,
}

/// The reduced rates `ν` of a full velocity `v`, checked against the rolling constraint: `v`
/// must equal `S(q) ν` to 1e-9 of its size.
pub fn checked_reduced_rates(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<DVector<f64>, ConstraintViolation> {
    let nu = reduced_from_velocity(model, v);
    let residual = v - constraint_basis(model, q) * &nu;
    let (worst, size) =
        residual.iter().enumerate().fold(
            (0, 0.0),
            |b, (i, x)| if x.abs() > b.1 { (i, x.abs()) } else { b },
        );
    if size <= 1e-9 * v.abs().max().max(1.0) {
        return Ok(nu);
    }
    let a = constraint_matrix(model, q) * v;
    Err(ConstraintViolation {
        constraint: [a[0], a[1], a[2]],
        coordinate: model.coordinate_names[worst].clone(),
        residual: residual[worst],
    })
}
