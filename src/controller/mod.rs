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
//!
//! A scenario's `[controller]` table is a [`ControllerConfig`], built by
//! [`ControllerConfig::build`] in `config.rs`: a new controller is one new file implementing
//! [`Controller`] plus its variant and constructor there.

mod chain;
mod config;
mod interaction;
mod io_linearization;
mod replay;
mod task_space;
mod twist;

pub use chain::{optimal_reach, ChainArm, ChainGains};
pub use config::{ControllerConfig, PlatformLawKind};
pub use interaction::{report_reach, ArmLawKind, Interaction, InteractionGains, PlatformLaw};
pub use io_linearization::{IoLinearization, IoLinearizationGains};
pub use replay::Replay;
pub use task_space::{TaskSpace, TaskSpaceGains, Weighting};
pub use twist::{Twist, TwistCommand, TwistGains};

use crate::log::Signal;
use crate::plant::Sensed;
use crate::trajectory::Desired;
use nalgebra::DVector;
use thiserror::Error;

/// Why a controller cannot produce torques.
#[derive(Debug, Error, PartialEq)]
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
        which: &'static str,
        /// Its smallest singular value.
        sigma: f64,
        /// The configuration with names.
        configuration: String,
    },
    /// The controller does not fit the robot.
    #[error("{0}")]
    Unsuitable(String),
    /// A value became NaN or infinite.
    #[error("at t = {time:.4} s the controller's {what} is not finite at {configuration}")]
    NotFinite {
        /// Simulated time, s.
        time: f64,
        /// Which quantity.
        what: &'static str,
        /// The configuration with names.
        configuration: String,
    },
}

/// A feedback controller.
pub trait Controller {
    /// Torques on the reduced coordinates (the plant's `reduced_names` order) for the sensed
    /// state and the desired end-effector point; `period` is the control period (s), over which
    /// internal states (adaptive estimates) are integrated.
    fn control(
        &mut self,
        sensed: &Sensed,
        desired: &Desired,
        period: f64,
    ) -> Result<DVector<f64>, ControlError>;
    /// The controller's own log signals, with their kinds.
    fn signals(&self) -> Vec<Signal> {
        Vec::new()
    }
    /// Appends the values of [`Controller::signals`] after the last call to
    /// [`Controller::control`] to `out`, in that order.
    fn signal_values(&self, out: &mut Vec<f64>) {
        let _ = out;
    }
}

pub(crate) use crate::log::named_values as configuration;

/// The end-effector frame of `model`, or the error that `controller` needs an arm.
pub(crate) fn end_effector(
    model: &crate::model::Model,
    controller: &str,
) -> Result<usize, ControlError> {
    model.end_effector.ok_or_else(|| {
        ControlError::Unsuitable(format!(
            "{} has no arm, so no end effector for the {controller}",
            model.name
        ))
    })
}

/// Conditioning below which a Jacobian counts as singular: σ_min < SINGULAR_RATIO · σ_max.
pub const SINGULAR_RATIO: f64 = 1e-3;

/// Solves `J x = b` for a square `J`: exactly when its smallest singular value is at least
/// [`SINGULAR_RATIO`] times its largest, by damped least squares `(JᵀJ + λ²I)⁻¹ Jᵀ b` when
/// `damping` λ > 0, and returns the smallest singular value as the error otherwise.
pub(crate) fn solve_square(
    j: &nalgebra::DMatrix<f64>,
    b: &DVector<f64>,
    damping: f64,
) -> Result<DVector<f64>, f64> {
    let singular_values = j.clone().svd(false, false).singular_values;
    let sigma = singular_values.min();
    if sigma >= SINGULAR_RATIO * singular_values.max() && sigma > 0.0 {
        if let Some(x) = j.clone().lu().solve(b) {
            return Ok(x);
        }
    }
    if damping > 0.0 {
        let n = j.ncols();
        let a = j.transpose() * j + nalgebra::DMatrix::identity(n, n) * (damping * damping);
        if let Some(x) = a.cholesky().map(|c| c.solve(&(j.transpose() * b))) {
            return Ok(x);
        }
    }
    Err(sigma)
}
