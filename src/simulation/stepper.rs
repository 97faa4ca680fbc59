//! A plant stepped from outside, one control period at a time, with torques the caller gives:
//! the stages of [`super::step`] (the divergence check, the torque check, the model monitor,
//! the drivetrain and sensors), without a controller or a log. Python's `mobman.Simulation`
//! wraps one; a [`super::batch::Batch`] steps many.

use super::step::ControlStep;
use super::{RunConfig, RunFailure, Scenario};
use crate::plant::{Plant, PlantKind};
use crate::sensing::Sensed;
use nalgebra::DVector;

/// One plant of a scenario, stepped with given torques as `mobman run`'s loop steps it.
pub struct Stepper {
    plant: Box<dyn Plant>,
    kind: PlantKind,
    config: RunConfig,
    step: ControlStep,
    sensed: Sensed,
    tau: DVector<f64>,
    failure: Option<RunFailure>,
}

impl Stepper {
    /// The scenario's `kind` plant at its initial state, sensed.
    pub fn new(scenario: &Scenario, kind: PlantKind) -> Result<Self, super::ScenarioError> {
        let plant = scenario.plant(kind)?;
        let config = scenario.run_config(kind, false);
        let step = ControlStep::new(plant.as_ref(), &config);
        let sensed = Sensed::zeros(plant.model());
        let tau = DVector::zeros(plant.model().nu());
        let mut stepper = Self {
            plant,
            kind,
            config,
            step,
            sensed,
            tau,
            failure: None,
        };
        stepper.refresh();
        Ok(stepper)
    }

    /// The plant's kind.
    pub fn kind(&self) -> PlantKind {
        self.kind
    }

    /// The plant.
    pub fn plant(&self) -> &dyn Plant {
        self.plant.as_ref()
    }

    /// The plant, mutably (for its signals).
    pub fn plant_mut(&mut self) -> &mut dyn Plant {
        self.plant.as_mut()
    }

    /// The run's settings (timing, limits, the monitor's).
    pub fn config(&self) -> &RunConfig {
        &self.config
    }

    /// The stages of the step, with the monitor, drivetrain and sensors they carry.
    pub fn control_step(&self) -> &ControlStep {
        &self.step
    }

    /// As [`Stepper::control_step`], mutably.
    pub fn control_step_mut(&mut self) -> &mut ControlStep {
        &mut self.step
    }

    /// The plant and the stages of the step at once (to declare the monitor's and the
    /// drivetrain's signals, which need both).
    pub fn parts_mut(&mut self) -> (&dyn Plant, &mut ControlStep) {
        (self.plant.as_ref(), &mut self.step)
    }

    /// The plant's state as last sensed ([`Stepper::refresh`]).
    pub fn sensed(&self) -> &Sensed {
        &self.sensed
    }

    /// What a controller reads of [`Stepper::sensed`]: the sensors' reading (`[sensors]`), or
    /// the truth without sensors.
    pub fn controller_view(&self) -> &Sensed {
        self.step.view(&self.sensed)
    }

    /// Senses the plant's state now into [`Stepper::sensed`].
    pub fn refresh(&mut self) {
        self.plant.sense_into(&mut self.sensed);
    }

    /// The reduced torques (or commands, through a drivetrain) the next step holds.
    pub fn torques(&self) -> &DVector<f64> {
        &self.tau
    }

    /// As [`Stepper::torques`], to set them in place.
    pub fn torques_mut(&mut self) -> &mut DVector<f64> {
        &mut self.tau
    }

    /// The failure that stopped it, if one did (it then steps no more).
    pub fn failure(&self) -> Option<&RunFailure> {
        self.failure.as_ref()
    }

    /// One control period with [`Stepper::torques`] held, through the stages `mobman run`'s
    /// loop runs: sense and the divergence check, the torque check and actuation with the
    /// monitor's observation, the verdict, the plant steps. A failure stops the stepper: it is
    /// kept and returned again by every later call. [`Stepper::sensed`] is left as the step's
    /// start sensed it: [`Stepper::refresh`] reads the state after it.
    pub fn advance(&mut self) -> Result<(), RunFailure> {
        if let Some(f) = &self.failure {
            return Err(f.clone());
        }
        let result = self.advance_once();
        if let Err(f) = &result {
            self.failure = Some(f.clone());
        }
        result
    }

    fn advance_once(&mut self) -> Result<(), RunFailure> {
        let t = self
            .step
            .sense(self.plant.as_ref(), &self.config, &mut self.sensed)?;
        let actuation = self.step.actuate(
            self.plant.as_mut(),
            &self.config,
            &self.sensed,
            &self.tau,
            true,
        );
        self.step.verdict(actuation, &self.sensed)?;
        self.step.integrate(self.plant.as_mut(), t)
    }
}
