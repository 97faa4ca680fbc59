//! Plants: what a controller drives. Every plant implements [`Plant`]; the simulation loop is
//! the only code that knows both a plant and a controller.
//!
//! - [`Analytic`]: the Lagrange–d'Alembert reduced dynamics (ideal rolling without slipping).
//! - [`Rapier`]: a Rapier multibody on a ground plane, held by wheel–ground friction contacts.

mod analytic;
mod rapier;

pub use analytic::{Analytic, PlantError};
pub use rapier::{Rapier, RapierSettings, SLIDING_SPEED};

use nalgebra::{DVector, Vector3};

/// `Ok` if a vector has the length the model needs, else a [`PlantError::Length`] naming the entries.
pub(crate) fn check_length(
    what: &'static str,
    got: usize,
    names: &[String],
) -> Result<(), PlantError> {
    if got == names.len() {
        Ok(())
    } else {
        Err(PlantError::Length {
            what,
            got,
            expected: names.len(),
            names: names.join(", "),
        })
    }
}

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

/// A plant driven by joint torques.
pub trait Plant {
    /// A short name for logs (`analytic`, `rapier`).
    fn name(&self) -> &'static str;
    /// Names of the generalized coordinates.
    fn coordinate_names(&self) -> &[String];
    /// Names of the reduced coordinates, the order of the torques.
    fn reduced_names(&self) -> &[String];
    /// Simulated time, s.
    fn time(&self) -> f64;
    /// Integration step, s.
    fn step_size(&self) -> f64;
    /// The sensed state.
    fn sense(&self) -> Sensed;
    /// Sets the torques on the reduced coordinates (N m), held until changed.
    fn set_torques(&mut self, torques: &[f64]) -> Result<(), PlantError>;
    /// Advances one step.
    fn step(&mut self) -> Result<(), PlantError>;
    /// Actual end-effector position in the world (the truth, not a sensor), if there is an arm.
    fn end_effector_position(&mut self) -> Option<Vector3<f64>>;
    /// Names of plant-specific log signals (wheel loads and slip for a contact plant).
    fn signal_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// Values of the plant-specific signals, in the order of [`Plant::signal_names`].
    fn signals(&mut self) -> Vec<f64> {
        Vec::new()
    }
}

impl Plant for Analytic {
    fn name(&self) -> &'static str {
        "analytic"
    }
    fn coordinate_names(&self) -> &[String] {
        &self.model().coordinate_names
    }
    fn reduced_names(&self) -> &[String] {
        &self.model().reduced_names
    }
    fn time(&self) -> f64 {
        Analytic::time(self)
    }
    fn step_size(&self) -> f64 {
        Analytic::step_size(self)
    }
    fn sense(&self) -> Sensed {
        Sensed {
            time: Analytic::time(self),
            q: self.q().clone(),
            v: self.v(),
            nu: Analytic::nu(self).clone(),
        }
    }
    fn set_torques(&mut self, torques: &[f64]) -> Result<(), PlantError> {
        Analytic::set_torques(self, torques)
    }
    fn step(&mut self) -> Result<(), PlantError> {
        Analytic::step(self)
    }
    fn end_effector_position(&mut self) -> Option<Vector3<f64>> {
        Analytic::end_effector_position(self)
    }
}
