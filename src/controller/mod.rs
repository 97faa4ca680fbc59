//! Controllers: sensed state and desired trajectory point → torques on the reduced
//! coordinates. A controller keeps its own nominal model (built from the same or another URDF),
//! never the plant's internals.
//!
//! - [`IoLinearization`]: Chapter 3's input-output linearization of the end effector
//!   (3.33)–(3.41), for any robot with two wheels and one arm joint.
//! - [`Interaction`]: Chapter 4's interaction controller, Slotine–Li robust adaptive control of
//!   the arm (the report's closed form for a yaw–pitch–pitch arm, the general model's regressor
//!   for any chain in `chain.rs`) plus nonlinear PD control of the platform's look-ahead point.
//! - [`TaskSpace`]: Chapter 3's law for any arm: the end-effector position (and orientation)
//!   through the whole robot's `J S`, redundancy resolved by a weighted pseudo-inverse with a
//!   posture and joint-limit task in its null space.
//! - [`Twist`]: the baseline for any robot: the platform tracks a commanded twist (v, ω), every
//!   other joint holds its posture.
//! - [`Replay`]: a recorded torque history, open loop.
//! - [`StabilityGuard`]: around any of the trajectory controllers, slows the task when the
//!   predicted tip-over margin nears a floor (`stability_margin`).
//!
//! A scenario's `[controller]` table is a [`ControllerConfig`], built by
//! [`ControllerConfig::build`] in `config.rs`: a new controller is one new file implementing
//! [`Controller`] plus its variant and constructor there.

mod chain;
mod config;
mod interaction;
mod io_linearization;
mod replay;
mod stability_guard;
mod task_space;
mod twist;

pub use chain::{optimal_reach, ChainArm, ChainGains};
pub use config::{ControllerConfig, PlatformLawKind};
pub use interaction::{report_reach, ArmLawKind, Interaction, InteractionGains, PlatformLaw};
pub use io_linearization::{IoLinearization, IoLinearizationGains};
pub use replay::Replay;
pub use stability_guard::{StabilityGuard, HALT_HEADROOM, TASK_RATE_FILTER};
pub use task_space::{TaskSpace, TaskSpaceGains, Weighting};
pub use twist::{Twist, TwistCommand, TwistGains};

use crate::log::{RowSink, SchemaBuilder};
use crate::sensing::Sensed;
use crate::trajectory::Desired;
use nalgebra::{DVector, Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use thiserror::Error;

/// Why a controller cannot produce torques. It is serialized into `summary.json` (tagged by
/// `error`) when it stops a run.
#[derive(Clone, Debug, Error, PartialEq, Serialize, Deserialize)]
#[serde(tag = "error", rename_all = "snake_case")]
pub enum ControlError {
    /// A Jacobian became (near) singular.
    #[error(
        "at t = {time:.4} s the {which} is singular (smallest singular value {sigma:.3e}, below 1e-3 of the largest) at {configuration}; \
         the report's controller divides by it. Give the controller a damping λ > 0 for a \
         damped least-squares inverse, or change the trajectory"
    )]
    Singular {
        /// Simulated time, s.
        time: f64,
        /// Which matrix.
        which: Cow<'static, str>,
        /// Its smallest singular value.
        sigma: f64,
        /// The configuration with names.
        configuration: String,
    },
    /// The controller does not fit the robot.
    #[error("{reason}")]
    Unsuitable {
        /// Why, with what to change.
        reason: String,
    },
    /// A value became NaN or infinite.
    #[error("at t = {time:.4} s the controller's {what} is not finite at {configuration}")]
    NotFinite {
        /// Simulated time, s.
        time: f64,
        /// Which quantity.
        what: Cow<'static, str>,
        /// The configuration with names.
        configuration: String,
    },
}

/// A feedback controller.
pub trait Controller {
    /// Torques on the reduced coordinates (the plant's `reduced_names` order) for the sensed
    /// state and the desired end-effector point, written into `torques` (one per reduced rate,
    /// `sensed.nu.len()`); `period` is the control period (s), over which internal states
    /// (adaptive estimates) are integrated. The closed loop calls this every control step with
    /// the same `torques`: the shipped controllers allocate nothing here.
    fn control_into(
        &mut self,
        sensed: &Sensed,
        desired: &Desired,
        period: f64,
        torques: &mut DVector<f64>,
    ) -> Result<(), ControlError>;
    /// The interface its command for reduced coordinate `j` is in (effort unless it says
    /// otherwise): a run refuses a controller whose commands a joint's drivetrain does not
    /// take (`[actuators]`, [`crate::drivetrain::CommandInterface`]).
    fn command_interface(&self, j: usize) -> crate::drivetrain::CommandInterface {
        let _ = j;
        crate::drivetrain::CommandInterface::Effort
    }
    /// [`Controller::control_into`] into a new vector.
    fn control(
        &mut self,
        sensed: &Sensed,
        desired: &Desired,
        period: f64,
    ) -> Result<DVector<f64>, ControlError> {
        let mut torques = DVector::zeros(sensed.nu.len());
        self.control_into(sensed, desired, period, &mut torques)?;
        Ok(torques)
    }
    /// Declares the controller's own log signals on `schema` and keeps their handles for
    /// [`Controller::write_signals`].
    fn declare_signals(&mut self, schema: &mut SchemaBuilder) {
        let _ = schema;
    }
    /// Writes the values of the declared signals after the last call to
    /// [`Controller::control_into`] into `row`.
    fn write_signals(&self, row: &mut RowSink) {
        let _ = row;
    }
    /// What the controller tracks (the end effector unless it says otherwise): the summary's
    /// headline metric follows it.
    fn tracks(&self) -> crate::log::Tracking {
        crate::log::Tracking::EndEffector
    }
    /// The task's clock for the next control step: on time unless the controller slows its
    /// task ([`StabilityGuard`]). The closed loop evaluates the trajectory at `t − delay`, its
    /// rates scaled by `rate` and `rate_change` ([`TaskClock`]).
    fn task_clock(&self) -> TaskClock {
        TaskClock::ON_TIME
    }
    /// What the controller chose for this run that its user should know (a limit it derived
    /// and why), one sentence each: the summary's `controller_notes`.
    fn notes(&self) -> Vec<String> {
        Vec::new()
    }
}

/// Where a task is on its trajectory's time line: `delay` seconds behind the clock, its time
/// running at `rate` `s = dτ/dt` (changing at `rate_change` `s'`, 1/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskClock {
    /// How far the task is behind the clock, s.
    pub delay: f64,
    /// `s`, in [0, 1].
    pub rate: f64,
    /// `s'`, 1/s.
    pub rate_change: f64,
}

impl TaskClock {
    /// The trajectory on time.
    pub const ON_TIME: TaskClock = TaskClock {
        delay: 0.0,
        rate: 1.0,
        rate_change: 0.0,
    };
}

pub(crate) use crate::log::named_values as configuration;

/// Declares the three components `u_x, u_y, u_z` of an outer-loop acceleration command.
pub(crate) fn declare_command(schema: &mut SchemaBuilder) -> crate::log::SignalRange {
    use crate::log::{Axis, Signal, SignalKind};
    schema.declare_range(Axis::ALL.map(|axis| {
        Signal::new(
            format!("u_{}", axis.name()),
            "m/s^2",
            SignalKind::Command { axis },
        )
    }))
}

/// The end-effector frame of `model`, or the error that `controller` needs an arm.
pub(crate) fn end_effector(
    model: &crate::model::Model,
    controller: &str,
) -> Result<usize, ControlError> {
    model.end_effector.ok_or_else(|| ControlError::Unsuitable {
        reason: format!(
            "{} has no arm, so no end effector for the {controller}",
            model.name
        ),
    })
}

/// Conditioning below which a Jacobian counts as singular: σ_min < SINGULAR_RATIO · σ_max.
pub const SINGULAR_RATIO: f64 = 1e-3;

/// Whether a matrix of three rows whose singular values multiply to `product` (`|det J|` for a
/// square `J`, `√det(J Jᵀ)` otherwise) and square to `frobenius_squared` in sum (`‖J‖_F²`) is
/// certainly well conditioned, σ_min ≥ [`SINGULAR_RATIO`] σ_max: since σ_max ≤ ‖J‖_F and
/// σ_min ≥ σ1 σ2 σ3 / σ_max², σ_min / σ_max ≥ product / ‖J‖_F³. `false` leaves the decision to an
/// SVD; `true` is never wrong, so the test only skips work.
pub(crate) fn clearly_well_conditioned(product: f64, frobenius_squared: f64) -> bool {
    product > 0.0 && product >= SINGULAR_RATIO * frobenius_squared * frobenius_squared.sqrt()
}

/// A factored 3 × 3 Jacobian, to solve `J x = b` on the stack: LU when it is well conditioned
/// (σ_min ≥ [`SINGULAR_RATIO`] σ_max), damped least squares `(JᵀJ + λ²I)⁻¹ Jᵀ b` when `damping`
/// λ > 0; otherwise the smallest singular value σ_min is the error.
pub(crate) enum Factored3 {
    Exact(nalgebra::LU<f64, nalgebra::U3, nalgebra::U3>),
    Damped(nalgebra::Cholesky<f64, nalgebra::U3>, Matrix3<f64>),
}

impl Factored3 {
    /// Factors `j` once; the error is the smallest singular value. The conditioning test needs
    /// an SVD only when [`clearly_well_conditioned`] cannot decide it.
    pub(crate) fn new(j: &Matrix3<f64>, damping: f64) -> Result<Self, f64> {
        if clearly_well_conditioned(j.determinant().abs(), j.norm_squared()) {
            return Ok(Self::Exact(j.lu()));
        }
        let singular_values = j.svd_unordered(false, false).singular_values;
        let sigma = singular_values.min();
        if sigma >= SINGULAR_RATIO * singular_values.max() && sigma > 0.0 {
            return Ok(Self::Exact(j.lu()));
        }
        if damping > 0.0 {
            let a = j.transpose() * j + Matrix3::identity() * (damping * damping);
            if let Some(c) = a.cholesky() {
                return Ok(Self::Damped(c, j.transpose()));
            }
        }
        Err(sigma)
    }

    pub(crate) fn solve(&self, b: &Vector3<f64>) -> Vector3<f64> {
        match self {
            Self::Exact(lu) => lu.solve(b).unwrap_or_else(Vector3::zeros),
            Self::Damped(c, jt) => c.solve(&(jt * b)),
        }
    }
}

#[cfg(test)]
mod conditioning_tests {
    use super::{clearly_well_conditioned, Factored3, SINGULAR_RATIO};
    use nalgebra::{Matrix3, Matrix3x4, Rotation3, Vector3};

    #[test]
    fn the_cheap_conditioning_bound_is_never_wrong() {
        // Matrices of known singular values (rotations around a diagonal of σ1 ≥ … spread over
        // nine decades), square and of three rows by four columns.
        let mut state = 0x2545_F491_4F6C_DD1D_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut decided, mut comfortable) = (0, 0);
        for _ in 0..20_000 {
            let mut axis = || Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 6.0;
            let (u, v) = (
                Rotation3::from_scaled_axis(axis()),
                Rotation3::from_scaled_axis(axis()),
            );
            let sigma = Vector3::new(1.0, 10f64.powf(-4.5 * next()), 10f64.powf(-9.0 * next()));
            let j: Matrix3<f64> = u.matrix() * Matrix3::from_diagonal(&sigma) * v.matrix();
            let ratio = sigma.min() / sigma.max();
            let truly_well = ratio >= SINGULAR_RATIO;
            let clear = clearly_well_conditioned(j.determinant().abs(), j.norm_squared());
            if clear {
                assert!(truly_well, "the bound passed a ratio of {ratio:e}");
            }
            if ratio >= 0.1 {
                comfortable += 1;
                decided += usize::from(clear);
            }
            // The factorization decides exactly as the SVD does.
            assert_eq!(
                Factored3::new(&j, 0.0).is_ok(),
                truly_well || (ratio - SINGULAR_RATIO).abs() < 1e-9,
                "ratio {ratio:e}"
            );
            // Three rows, four columns: the product of the singular values is √det(J Jᵀ).
            let mut wide = Matrix3x4::zeros();
            wide.fixed_columns_mut::<3>(0).copy_from(&j);
            let g = wide * wide.transpose();
            if clearly_well_conditioned(g.determinant().max(0.0).sqrt(), g.trace()) {
                assert!(truly_well, "the bound passed a ratio of {ratio:e} (3 × 4)");
            }
        }
        // It spares the SVD whenever the singular values are within a factor of ten (the
        // report's arm in its workspace), and needs it only nearer the threshold.
        assert!(
            comfortable > 100 && decided == comfortable,
            "decided {decided} of {comfortable}"
        );
    }
}
