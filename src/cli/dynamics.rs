//! `mobman dynamics`: the dynamics at one state ([`crate::reports::evaluate`]) as one JSON
//! object.

use super::CliError;
use crate::model::Model;
use crate::reports::{evaluate, Rates};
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
    let rates = match (v, nu) {
        (Some(v), _) => Rates::Full(sized("v", v, &model.coordinate_names)?),
        (None, Some(nu)) => Rates::Reduced(sized("nu", nu, &model.reduced_names)?),
        (None, None) => Rates::Rest,
    };
    let d = evaluate(model, q, rates)?;
    Ok(json!({
        "coordinates": model.coordinate_names,
        "q": vector(&d.q),
        "v": vector(&d.v),
        "mass_matrix": rows(&d.mass_matrix),
        "bias": vector(&d.bias),
        "gravity": vector(&d.gravity),
        "constraint_basis": rows(&d.constraint_basis),
        "reduced_coordinates": model.reduced_names,
        "nu": vector(&d.nu),
        "reduced_mass_matrix": rows(&d.reduced_mass_matrix),
        "reduced_bias": vector(&d.reduced_bias),
        "gravity_acceleration": -model.gravity.z,
        "armature": model.armature,
    }))
}
