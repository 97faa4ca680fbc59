//! What a plant's sensors report to a controller: [`Sensed`]. It sits below both, so that a
//! controller sees the sensed state without importing the plants.

use crate::model::Model;
use nalgebra::DVector;

/// What the sensors of a plant report, as on the real robot: wheel encoder and arm joint angles
/// and rates, and the platform pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensed {
    /// Simulated time, s.
    pub time: f64,
    /// Generalized coordinates (platform pose `base_x, base_y, base_yaw`, then joint angles), in
    /// the order of the plant's `coordinate_names`.
    pub q: DVector<f64>,
    /// Full velocities (platform world-frame x', y', yaw rate, then joint rates).
    pub v: DVector<f64>,
    /// Reduced rates ν (wheel and arm joint rates), in the order of `reduced_names`.
    pub nu: DVector<f64>,
}

impl Sensed {
    /// A zero state sized for `model`, to be filled by [`crate::plant::Plant::sense_into`].
    pub fn zeros(model: &Model) -> Self {
        Self {
            time: 0.0,
            q: DVector::zeros(model.nv()),
            v: DVector::zeros(model.nv()),
            nu: DVector::zeros(model.nu()),
        }
    }
}
