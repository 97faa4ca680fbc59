//! `mobman pose`: the configuration given on the command line, for [`crate::reports::PoseReport`].

use super::CliError;
use crate::model::Model;
use nalgebra::DVector;

/// The configuration `q` given on the command line (all zero if none), checked against the model.
pub(super) fn configuration(model: &Model, q: Option<&[f64]>) -> Result<DVector<f64>, CliError> {
    match q {
        Some(q) => super::dynamics::sized("q", q, &model.coordinate_names),
        None => Ok(model.neutral()),
    }
}
