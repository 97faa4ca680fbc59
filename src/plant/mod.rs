//! Plants: what a controller drives. Every plant implements [`Plant`]; the simulation loop is
//! the only code that knows both a plant and a controller.
//!
//! - [`Analytic`]: the Lagrange–d'Alembert reduced dynamics (ideal rolling without slipping).
//! - [`Rapier`]: a Rapier multibody on a ground plane, held by wheel–ground friction contacts.
//! - [`Slip`]: the full model with the platform free in the plane and Dugoff tyre forces.
//!
//! Plants are chosen by [`PlantKind`] and built by [`build_plant`] in `registry.rs`: a new plant
//! is one new file implementing [`Plant`] plus its registration there (a variant, its settings,
//! its constructor).

mod analytic;
mod joint_resistance;
mod rapier;
mod registry;
mod slip;

/// What a plant's sensors report (defined below the plants, so that controllers need not import them).
pub use crate::sensing::Sensed;
pub use analytic::Analytic;
pub use joint_resistance::{JointResistance, ResistanceNotConverged};
pub use rapier::{
    CoriolisTreatment, JointFriction, LateralSplit, Rapier, RapierSettings, SLIDING_SPEED,
};
pub use registry::{build_plant, PlantKind, PlantRunSettings, PlantSettings, PlantSetup};
pub use slip::{dugoff, Slip, SlipSettings, TyreState, DEFAULT_LOAD_STIFFNESS, MAX_RK4_SUBSTEPS};

use crate::log::{RowSink, SchemaBuilder, SignalId, SignalKind};
use crate::model::Model;
pub use crate::stability::{GroundReaction, Supports};
use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use thiserror::Error;

/// Why a plant cannot be built or cannot go on. It is serialized into `summary.json` (tagged by
/// `error`) when it stops a run.
#[derive(Clone, Debug, Error, PartialEq, Serialize, Deserialize)]
#[serde(tag = "error", rename_all = "snake_case")]
pub enum PlantError {
    /// A vector has the wrong length.
    #[error("{what} has {got} entries, the model needs {expected} ({names})")]
    Length {
        /// Which vector.
        what: Cow<'static, str>,
        /// Its length.
        got: usize,
        /// The length needed.
        expected: usize,
        /// The names of the entries, in order.
        names: String,
    },
    /// The state or an input is not finite.
    #[error("at t = {time:.6} s the {what} is not finite: {values}")]
    NotFinite {
        /// Simulated time, s.
        time: f64,
        /// Which quantity.
        what: Cow<'static, str>,
        /// Its values with names.
        values: String,
    },
    /// The reduced mass matrix is not positive definite (a non-physical model).
    #[error("at t = {time:.6} s the reduced mass matrix is not positive definite at q = {q}")]
    Singular {
        /// Simulated time, s.
        time: f64,
        /// The configuration with names.
        q: String,
    },
    /// The joints' `<dynamics>` friction solve found no consistent set of sticking and sliding
    /// joints ([`JointResistance`]).
    #[error("{0}")]
    ResistanceNotConverged(ResistanceNotConverged),
    /// A plant setting is out of range.
    #[error("{plant} plant setting {setting} = {value} (the [{plant}] table): {fix}")]
    Setting {
        /// Which plant.
        plant: Cow<'static, str>,
        /// The setting's name.
        setting: Cow<'static, str>,
        /// Its value.
        value: String,
        /// What to give instead.
        fix: Cow<'static, str>,
    },
    /// The engine refused the robot (a joint, a body), with what it refused.
    #[error("{reason}")]
    Engine {
        /// What it refused.
        reason: String,
    },
    /// An open-loop integration's rates grew past the bounds derived from the robot (see
    /// `simulation::DivergenceBounds`).
    #[error(
        "the integration diverged at t = {time:.4} s: {quantity} = {value:.3e}, beyond \
         {bound:.3e} ({derivation}), at {configuration}; a torque this large on a body this \
         light is not physical: check the URDF's masses and the torques, or take a smaller step"
    )]
    Diverged {
        /// Simulated time, s.
        time: f64,
        /// The rate that diverged (`arm_pitch_rate`).
        quantity: String,
        /// Its value.
        value: f64,
        /// The bound it passed.
        bound: f64,
        /// How the bounds were derived.
        derivation: String,
        /// The configuration, `name=value, …`.
        configuration: String,
    },
    /// The plant cannot take what was asked of it.
    #[error("the {plant} plant cannot take {what}; {fix}")]
    Unsupported {
        /// Which plant.
        plant: String,
        /// What it cannot take.
        what: Cow<'static, str>,
        /// What to do.
        fix: Cow<'static, str>,
    },
    /// The time step is not positive.
    #[error("the time step must be positive and finite, not {step} s")]
    TimeStep {
        /// The step given, s.
        step: f64,
    },
}

/// `Ok` if a vector has the length the model needs, else a [`PlantError::Length`] naming the entries.
/// The checks every plant's constructor makes of its start: a positive, finite step, and `q`
/// and `nu` as long as the model's coordinates and reduced rates.
pub(crate) fn check_start(
    model: &Model,
    q: &DVector<f64>,
    nu: &DVector<f64>,
    step: f64,
) -> Result<(), PlantError> {
    if !(step > 0.0 && step.is_finite()) {
        return Err(PlantError::TimeStep { step });
    }
    check_length("q", q.len(), &model.coordinate_names)?;
    check_length("nu", nu.len(), &model.reduced_names)
}

pub(crate) fn check_length(
    what: &'static str,
    got: usize,
    names: &[String],
) -> Result<(), PlantError> {
    if got == names.len() {
        Ok(())
    } else {
        Err(PlantError::Length {
            what: what.into(),
            got,
            expected: names.len(),
            names: names.join(", "),
        })
    }
}

/// `Ok` if `torques` has one finite value per reduced coordinate of `names`, at time `time`.
pub(crate) fn check_torques(
    time: f64,
    torques: &[f64],
    names: &[String],
) -> Result<(), PlantError> {
    check_length("torque", torques.len(), names)?;
    if torques.iter().all(|t| t.is_finite()) {
        return Ok(());
    }
    Err(PlantError::NotFinite {
        time,
        what: "torque".into(),
        values: crate::log::named_values(names, &DVector::from_column_slice(torques)),
    })
}

/// `Ok` if `damping` has one finite value ≥ 0 per reduced coordinate of `names`.
pub(crate) fn check_damping(
    time: f64,
    damping: &[f64],
    names: &[String],
) -> Result<(), PlantError> {
    check_length("drive damping", damping.len(), names)?;
    if damping.iter().all(|d| d.is_finite() && *d >= 0.0) {
        return Ok(());
    }
    Err(PlantError::NotFinite {
        time,
        what: "drive damping (finite, ≥ 0)".into(),
        values: crate::log::named_values(names, &DVector::from_column_slice(damping)),
    })
}

/// What a contact plant knows of a wheel's contact after a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactReading {
    /// Normal load, N.
    pub load: f64,
    /// Slip velocity of the contact point along the heading, m/s.
    pub slip_longitudinal: f64,
    /// Slip velocity of the contact point along the axle, m/s.
    pub slip_lateral: f64,
    /// Whether the wheel slides.
    pub sliding: bool,
}

/// The handles of a wheel's four contact signals (`load_`, `slip_long_`, `slip_lat_`,
/// `sliding_<wheel>`), as every contact plant logs them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ContactSignals {
    load: SignalId,
    slip_longitudinal: SignalId,
    slip_lateral: SignalId,
    sliding: SignalId,
}

impl ContactSignals {
    /// Declares the contact signals of `wheel`.
    pub(crate) fn declare(schema: &mut SchemaBuilder, wheel: &str) -> Self {
        use crate::log::SlipDirection;
        let w = || wheel.to_string();
        let slip = |direction| SignalKind::WheelSlip {
            wheel: w(),
            direction,
        };
        Self {
            load: schema.declare(
                format!("load_{wheel}"),
                "N",
                SignalKind::WheelLoad { wheel: w() },
            ),
            slip_longitudinal: schema.declare(
                format!("slip_long_{wheel}"),
                "m/s",
                slip(SlipDirection::Longitudinal),
            ),
            slip_lateral: schema.declare(
                format!("slip_lat_{wheel}"),
                "m/s",
                slip(SlipDirection::Lateral),
            ),
            sliding: schema.declare(
                format!("sliding_{wheel}"),
                "1",
                SignalKind::WheelSliding { wheel: w() },
            ),
        }
    }

    /// Writes a reading.
    pub(crate) fn write(&self, row: &mut RowSink, c: &ContactReading) {
        row.write(self.load, c.load);
        row.write(self.slip_longitudinal, c.slip_longitudinal);
        row.write(self.slip_lateral, c.slip_lateral);
        row.write(self.sliding, f64::from(u8::from(c.sliding)));
    }
}

/// A plant driven by joint torques. `Send`, so that a batch of them steps across cores
/// ([`crate::simulation::batch`]).
pub trait Plant: Send {
    /// A short name for logs and folders (`analytic`, `rapier`; a plant of your own names
    /// itself).
    fn name(&self) -> &str;
    /// The model of the robot the plant simulates (its coordinates, names and geometry).
    fn model(&self) -> &Model;
    /// Names of the generalized coordinates.
    fn coordinate_names(&self) -> &[String] {
        &self.model().coordinate_names
    }
    /// Names of the reduced coordinates, the order of the torques.
    fn reduced_names(&self) -> &[String] {
        &self.model().reduced_names
    }
    /// Simulated time, s.
    fn time(&self) -> f64;
    /// Integration step, s.
    fn step_size(&self) -> f64;
    /// The sensed state, written into `sensed` (sized by [`Sensed::zeros`] for this plant's
    /// model): what the closed loop calls every step, without allocating.
    fn sense_into(&self, sensed: &mut Sensed);
    /// The sensed state as a new value ([`Plant::sense_into`] into a fresh [`Sensed`]).
    fn sense(&self) -> Sensed {
        let mut sensed = Sensed::zeros(self.model());
        self.sense_into(&mut sensed);
        sensed
    }
    /// Sets the torques on the reduced coordinates (N m), held until changed.
    fn set_torques(&mut self, torques: &[f64]) -> Result<(), PlantError>;
    /// Sets an extra viscous damping on each reduced coordinate's joint for the coming steps
    /// (N m s/rad or N s/m, ≥ 0, in the order of the torques): a drivetrain's back-EMF on the
    /// torque–speed line, or its driver's rate gain (`crate::drivetrain`), integrated
    /// implicitly as `<dynamics damping>` is, so that a stiff one is stable at any step. A
    /// plant that cannot refuses any non-zero damping.
    fn set_drive_damping(&mut self, damping: &[f64]) -> Result<(), PlantError> {
        if damping.iter().all(|d| *d == 0.0) {
            return Ok(());
        }
        Err(PlantError::Unsupported {
            plant: self.name().to_string(),
            what: "a drivetrain's damping (a motor at its voltage limit, a velocity loop)".into(),
            fix: "implement Plant::set_drive_damping, or drive it through effort interfaces \
                  without motors"
                .into(),
        })
    }
    /// Advances one step.
    fn step(&mut self) -> Result<(), PlantError>;
    /// Actual end-effector position in the world (the truth, not a sensor), if there is an arm.
    fn end_effector_position(&mut self) -> Option<Vector3<f64>>;
    /// Declares the plant's own log signals (wheel loads and slip for a contact plant) on
    /// `schema` and keeps their handles for [`Plant::write_signals`].
    fn declare_signals(&mut self, schema: &mut SchemaBuilder) {
        let _ = schema;
    }
    /// Writes the values of the declared signals after the last step into `row`.
    fn write_signals(&mut self, row: &mut RowSink) {
        let _ = row;
    }
    /// Whether the plant holds its wheels to the ground by a rolling constraint (the analytic
    /// plant): the friction that constraint needs is then checked against the ground's
    /// (`[terrain]`).
    fn rolls_without_slipping(&self) -> bool {
        false
    }
    /// Whether the plant has the terrain's obstacles and heightfield as geometry (Rapier);
    /// the planar plants' model is the plane, and their supports are checked against the
    /// raised ground instead.
    fn models_terrain(&self) -> bool {
        false
    }
    /// Whether the arm's links collide with the ground in this plant (then a link at the
    /// floor is physics, not a model violation).
    fn links_meet_the_ground(&self) -> bool {
        false
    }
    /// The robot's supports, in the order of [`GroundReaction::points`] (none: the plant
    /// reports no ground reaction).
    fn supports(&self) -> Option<&Supports> {
        None
    }
    /// The ground's reaction on the robot at the current state with the torques last set, into
    /// `out`; `false` if the plant does not know it. Called once per control step, after
    /// [`Plant::set_torques`] (planar plants reuse what they compute here in their next step).
    fn ground_reaction_into(&mut self, out: &mut GroundReaction) -> bool {
        let _ = out;
        false
    }
}
