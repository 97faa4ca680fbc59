//! Chapter 3: input-output linearization of the end-effector position (3.33)–(3.41).
//!
//! With `y` the end-effector position and `y' = J_u ν` (`J_u = J S`, the Jacobian of the general
//! model times the constraint basis), the reduced dynamics `M_r ν' + b_r = τ` give
//! `y'' = J_u M_r⁻¹ (τ − b_r) + J_u' ν`. The law
//!
//! `τ = b_r + M_r J_u⁻¹ (u − J_u' ν)`,  `u = y_d'' − K1 (y' − y_d') − K2 (y − y_d)`
//!
//! makes every error channel `e'' + K1 e' + K2 e = 0` (critically damped at 5 rad/s for the report's
//! K1 = 10, K2 = 25). `M_r`, `b_r`, `J_u` and `J_u' ν` all come from the controller's nominal
//! general model, so the law works for any robot with two wheels and one arm joint. The heading
//! is the zero dynamics.

use super::{configuration, ControlError, Controller, Factored3};
use crate::log::{RowSink, SchemaBuilder, SignalRange};
use crate::model::{frame_classical_acceleration, frame_jacobian, frame_placement, Data, Model};
use crate::nonholonomic::{reduced_dynamics, ReducedData};
use crate::sensing::Sensed;
use crate::trajectory::Desired;
use nalgebra::{DVector, Matrix3, Vector3};

/// Gains of the input-output linearizing controller.
#[derive(Clone, Debug, PartialEq)]
pub struct IoLinearizationGains {
    /// Velocity gain K1 (diagonal), 1/s.
    pub k1: Vector3<f64>,
    /// Position gain K2 (diagonal), 1/s².
    pub k2: Vector3<f64>,
    /// Damping λ of the damped least-squares inverse used near singularities (0: stop with an
    /// error at a singularity, as the report's law would divide by zero).
    pub damping: f64,
}

impl Default for IoLinearizationGains {
    /// The report's gains, K1 = diag(10, 10, 10) and K2 = diag(25, 25, 25) (every error channel
    /// critically damped at 5 rad/s), no damping.
    fn default() -> Self {
        Self {
            k1: Vector3::repeat(10.0),
            k2: Vector3::repeat(25.0),
            damping: 0.0,
        }
    }
}

/// The Chapter 3 controller with its nominal model.
pub struct IoLinearization {
    model: Model,
    data: Data,
    reduced: ReducedData,
    gains: IoLinearizationGains,
    frame: usize,
    last_u: Vector3<f64>,
    command_signals: SignalRange,
}

impl IoLinearization {
    /// A controller on the nominal `model`, which must have exactly three reduced coordinates
    /// (two wheels and one arm joint) and an end effector.
    pub fn new(model: Model, gains: IoLinearizationGains) -> Result<Self, ControlError> {
        if model.nu() != 3 {
            return Err(ControlError::Unsuitable { reason: format!(
                "the input-output linearizing controller needs exactly three reduced coordinates \
                 (two wheels and one arm joint) to match the three end-effector outputs; {} has {} ({})",
                model.name,
                model.nu(),
                model.reduced_names.join(", ")
            ) });
        }
        let frame = super::end_effector(&model, "input-output linearizing controller")?;
        Ok(Self {
            data: Data::new(&model),
            reduced: ReducedData::new(&model),
            model,
            gains,
            frame,
            last_u: Vector3::zeros(),
            command_signals: SignalRange::default(),
        })
    }
}

impl Controller for IoLinearization {
    fn control_into(
        &mut self,
        sensed: &Sensed,
        desired: &Desired,
        _period: f64,
        tau: &mut DVector<f64>,
    ) -> Result<(), ControlError> {
        let (model, q, nu) = (&self.model, &sensed.q, &sensed.nu);
        reduced_dynamics(model, &mut self.data, &mut self.reduced, q, nu);
        let y = frame_placement(model, &mut self.data, q, self.frame).translation;
        // J_u = J_v S (3 × 3: the controller has three reduced coordinates).
        let j = frame_jacobian(model, &mut self.data, q, self.frame).rows(0, 3);
        let mut j_u = Matrix3::zeros();
        j_u.gemm(1.0, &j, &self.reduced.basis, 0.0);
        let y_dot = j_u * Vector3::new(nu[0], nu[1], nu[2]);
        // J_u' ν: the end-effector acceleration when ν' = 0, i.e. q'' = S' ν.
        let drift = frame_classical_acceleration(
            model,
            &mut self.data,
            q,
            &self.reduced.velocity,
            &self.reduced.basis_rate,
            self.frame,
        );
        let g = &self.gains;
        let e = y - desired.position;
        let e_dot = y_dot - desired.velocity;
        let u = desired.acceleration - g.k1.component_mul(&e_dot) - g.k2.component_mul(&e);
        self.last_u = u;
        // ν' = J_u⁻¹ (u − J_u' ν), τ = M_ν ν' + h_ν
        let inverse = Factored3::new(&j_u, g.damping).map_err(|sigma| ControlError::Singular {
            time: sensed.time,
            which: "end-effector Jacobian J S".into(),
            sigma,
            configuration: configuration(&model.coordinate_names, q),
        })?;
        let nu_dot = inverse.solve(&(u - drift));
        self.reduced.mass_matrix.mul_to(&nu_dot, tau);
        *tau += &self.reduced.bias;
        if tau.iter().any(|t| !t.is_finite()) {
            return Err(ControlError::NotFinite {
                time: sensed.time,
                what: "torque".into(),
                configuration: configuration(&model.coordinate_names, q),
            });
        }
        Ok(())
    }

    fn declare_signals(&mut self, schema: &mut SchemaBuilder) {
        self.command_signals = super::declare_command(schema);
    }

    fn write_signals(&self, row: &mut RowSink) {
        row.write_range(self.command_signals, self.last_u.iter().copied());
    }
}
