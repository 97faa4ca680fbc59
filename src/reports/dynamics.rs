//! M(q), h(q, v), g(q), S(q) and the reduced dynamics at one state (`mobman dynamics`,
//! Python's `Robot.dynamics`).

use crate::model::{bias, crba, gravity, Data, Model};
use crate::nonholonomic::{checked_reduced_rates, constraint_basis, reduced_dynamics, ReducedData};
use nalgebra::{DMatrix, DVector};

/// The rates of the state the dynamics are evaluated at.
#[derive(Clone, Debug, PartialEq)]
pub enum Rates {
    /// At rest.
    Rest,
    /// The full rates `v` (they must satisfy the rolling constraint).
    Full(DVector<f64>),
    /// The reduced rates `ν` (`v = S ν`).
    Reduced(DVector<f64>),
}

/// M(q), h(q, v), g(q), S(q) and the reduced dynamics at one state.
#[derive(Clone, Debug, PartialEq)]
pub struct DynamicsReport {
    /// The configuration.
    pub q: DVector<f64>,
    /// The full rates.
    pub v: DVector<f64>,
    /// The reduced rates.
    pub nu: DVector<f64>,
    /// M(q) (CRBA).
    pub mass_matrix: DMatrix<f64>,
    /// h(q, v) (RNEA with zero accelerations: Coriolis, centrifugal and gravity).
    pub bias: DVector<f64>,
    /// g(q).
    pub gravity: DVector<f64>,
    /// S(q), `v = S ν` with rolling.
    pub constraint_basis: DMatrix<f64>,
    /// Sᵀ M S.
    pub reduced_mass_matrix: DMatrix<f64>,
    /// Sᵀ (M S' ν + h).
    pub reduced_bias: DVector<f64>,
}

/// The dynamics of `model` at `q` with `rates` (full rates that break the rolling constraint
/// are refused with the constraint's residual).
pub fn evaluate(
    model: &Model,
    q: DVector<f64>,
    rates: Rates,
) -> Result<DynamicsReport, crate::nonholonomic::ConstraintViolation> {
    let s = constraint_basis(model, &q);
    let (v, nu) = match rates {
        Rates::Full(v) => {
            let nu = checked_reduced_rates(model, &q, &v)?;
            (v, nu)
        }
        Rates::Reduced(nu) => (&s * &nu, nu),
        Rates::Rest => (DVector::zeros(model.nv()), DVector::zeros(model.nu())),
    };
    let mut data = Data::new(model);
    let mut reduced = ReducedData::new(model);
    let mass_matrix = crba(model, &mut data, &q).clone();
    let bias = bias(model, &mut data, &q, &v).clone();
    let gravity = gravity(model, &mut data, &q).clone();
    reduced_dynamics(model, &mut data, &mut reduced, &q, &nu);
    Ok(DynamicsReport {
        q,
        v,
        nu,
        mass_matrix,
        bias,
        gravity,
        constraint_basis: s,
        reduced_mass_matrix: reduced.mass_matrix.clone(),
        reduced_bias: reduced.bias.clone(),
    })
}
