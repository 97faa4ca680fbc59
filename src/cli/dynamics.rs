//! `mobman dynamics`: M(q), h(q, v), g(q), S(q) and the reduced dynamics at one state, as one
//! JSON object.

use super::CliError;
use crate::model::{bias, crba, gravity, Data, Model};
use crate::nonholonomic::{checked_reduced_rates, constraint_basis, reduced_dynamics, ReducedData};
use nalgebra::{DMatrix, DVector};
use serde_json::{json, Value};

fn rows(m: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| json!((0..m.ncols()).map(|j| m[(i, j)]).collect::<Vec<_>>()))
            .collect(),
    )
}

fn vector(v: &DVector<f64>) -> Value {
    json!(v.iter().copied().collect::<Vec<_>>())
}

pub(super) fn sized(
    what: &str,
    values: &[f64],
    names: &[String],
) -> Result<DVector<f64>, CliError> {
    if values.len() != names.len() {
        return Err(CliError::Argument(format!(
            "--{what} has {} values, the model needs {}: {}",
            values.len(),
            names.len(),
            names.join(", ")
        )));
    }
    if let Some((i, x)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(CliError::Argument(format!(
            "--{what}: {} = {x} is not finite",
            names[i]
        )));
    }
    Ok(DVector::from_column_slice(values))
}

/// `mobman dynamics`: the JSON object of the dynamics at one state.
pub fn dynamics(
    model: &Model,
    q: Option<&[f64]>,
    v: Option<&[f64]>,
    nu: Option<&[f64]>,
) -> Result<Value, CliError> {
    let q = match q {
        Some(q) => sized("q", q, &model.coordinate_names)?,
        None => model.neutral(),
    };
    let s = constraint_basis(model, &q);
    let (v, nu) = match (v, nu) {
        (Some(v), _) => {
            let v = sized("v", v, &model.coordinate_names)?;
            let nu = checked_reduced_rates(model, &q, &v)?;
            (v, nu)
        }
        (None, Some(nu)) => {
            let nu = sized("nu", nu, &model.reduced_names)?;
            (&s * &nu, nu)
        }
        (None, None) => (DVector::zeros(model.nv()), DVector::zeros(model.nu())),
    };
    let mut data = Data::new(model);
    let mut reduced = ReducedData::new(model);
    let m = crba(model, &mut data, &q).clone();
    let h = bias(model, &mut data, &q, &v).clone();
    let g = gravity(model, &mut data, &q).clone();
    reduced_dynamics(model, &mut data, &mut reduced, &q, &nu);
    Ok(json!({
        "coordinates": model.coordinate_names,
        "q": vector(&q),
        "v": vector(&v),
        "mass_matrix": rows(&m),
        "bias": vector(&h),
        "gravity": vector(&g),
        "constraint_basis": rows(&s),
        "reduced_coordinates": model.reduced_names,
        "nu": vector(&nu),
        "reduced_mass_matrix": rows(&reduced.mass_matrix),
        "reduced_bias": vector(&reduced.bias),
        "gravity_acceleration": -model.gravity.z,
    }))
}
