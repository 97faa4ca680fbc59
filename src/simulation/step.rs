//! One control step, written once: the stages every loop that drives a plant runs, in this
//! order, whoever computes the torques (the scenario's controller in [`super::run()`], which
//! `mobman run`, `replay` and `step --plant` use; a Python controller in `mobman.Simulation`).
//!
//! Named after MuJoCo's split of `mj_step` into `mj_step1` (position and velocity stages) and
//! `mj_step2` (forces and integration), with the checks mobman adds between them:
//!
//! 1. [`ControlStep::sense`]: the plant's state into the sensed buffer, and the divergence
//!    check on it (a rate beyond the bounds derived from the robot: [`super::DivergenceBounds`]);
//! 2. the torques are computed by the caller (the controller, or given);
//! 3. [`ControlStep::actuate`]: the torque check ([`super::torque_failure`]); unless it fails
//!    (or the caller holds the last step), the torques are set on the plant (through the
//!    drivetrain, if the scenario's `[actuators]` give one: then the commands are each joint's
//!    interface's, and the drive of the first plant step is set) and the model monitor
//!    observes the ground reaction they give;
//! 4. the caller writes its log row (the row of a failing step is kept);
//! 5. [`ControlStep::verdict`]: the torque check's failure, the plant's refusal, the model
//!    monitor's violation, or a sustained saturation of a drivetrain, in that order;
//! 6. [`ControlStep::integrate`]: the plant steps of one control period (the drivetrain's
//!    drive evaluated again at the start of each).

use super::monitor::{Monitor, OnModelViolation};
use super::{RunConfig, RunFailure};
use crate::drivetrain::{Drivetrain, JointSaturation};
use crate::log::{named_values, RowSink, SchemaBuilder};
use crate::plant::{Plant, PlantError};
use crate::sensing::Sensed;
use crate::sensing::Sensors;
use nalgebra::DVector;

/// The stages of a control step on one plant, with the state they carry between steps: the
/// names the checks report and the model monitor.
pub struct ControlStep {
    coordinate_names: Vec<String>,
    reduced_names: Vec<String>,
    /// The effort unit of each reduced coordinate (`N m`, or `N` for a prismatic joint).
    effort_units: Vec<&'static str>,
    /// Plant steps per control period.
    plant_steps: usize,
    /// The model monitor: whether the plant's model still holds (see [`super::monitor`]).
    pub monitor: Monitor,
    /// The drivetrain between the commands and the plant (none: the commands are the torques).
    drive: Option<Drivetrain>,
    /// The state at a plant step's start, for the drivetrain (scratch).
    drive_state: Sensed,
    /// The commands with the driven joints' left out, for the torque check (scratch).
    checked: DVector<f64>,
    /// The torques applied at the step's start, the drive's on the driven joints (scratch).
    applied: DVector<f64>,
    /// The sensors between the plant and the controller (none: the controller reads the truth).
    sensors: Option<Sensors>,
}

/// What [`ControlStep::actuate`] found, for [`ControlStep::verdict`] once the row is written.
#[derive(Debug)]
#[must_use = "the verdict of the step decides whether the run goes on"]
pub struct Actuation {
    torque_stop: Option<RunFailure>,
    applied: Result<(), PlantError>,
}

impl ControlStep {
    /// The stages for `plant` run as `config` says (its monitor settings, its plant steps per
    /// control period).
    pub fn new(plant: &dyn Plant, config: &RunConfig) -> Self {
        let model = plant.model();
        let drive = Drivetrain::new(&config.actuators, model, config.timing.plant_step());
        Self {
            drive,
            drive_state: Sensed::zeros(model),
            checked: DVector::zeros(model.nu()),
            applied: DVector::zeros(model.nu()),
            sensors: (config.sensors.as_ref())
                .map(|s| Sensors::new(s, model, config.timing.control_period())),
            coordinate_names: plant.coordinate_names().to_vec(),
            reduced_names: plant.reduced_names().to_vec(),
            effort_units: (plant.model().reduced_coordinates.iter())
                .map(|&c| plant.model().units(c).effort)
                .collect(),
            plant_steps: config.timing.steps_per_period(),
            monitor: Monitor::new(
                plant,
                config.monitor.clone(),
                super::summary::settle_time_of(config.plant_settings.as_ref()),
            ),
        }
    }

    /// Declares the signals of the monitor and of the drivetrain.
    pub fn declare(&mut self, schema: &mut SchemaBuilder, plant: &dyn Plant) {
        self.monitor.declare(schema, plant);
        if let Some(drive) = &mut self.drive {
            drive.declare(schema, plant.model());
        }
        if let Some(sensors) = &mut self.sensors {
            sensors.declare(schema, plant.model());
        }
    }

    /// Writes the signals of the monitor and of the drivetrain (the drive of the control
    /// step's first plant step).
    pub fn write(&self, row: &mut RowSink) {
        self.monitor.write(row);
        if let Some(drive) = &self.drive {
            drive.write(row);
        }
        if let Some(sensors) = &self.sensors {
            sensors.write(row);
        }
    }

    /// The sensors, if the run has them.
    pub fn sensors(&self) -> Option<&Sensors> {
        self.sensors.as_ref()
    }

    /// What the controller reads for the plant's state `truth` (stage 1's): the sensors'
    /// reading, or the truth itself.
    pub fn view<'a>(&'a self, truth: &'a Sensed) -> &'a Sensed {
        match &self.sensors {
            Some(sensors) => sensors.view(truth),
            None => truth,
        }
    }

    /// The torques stage 3 applied for the commands `tau`: `tau` itself, or with a drivetrain
    /// its drive's joint torques at the step's start rate on the driven joints.
    pub fn applied_torques<'a>(&'a mut self, tau: &'a DVector<f64>) -> &'a DVector<f64> {
        let Some(drive) = &self.drive else {
            return tau;
        };
        self.applied.copy_from(tau);
        drive.joint_torques_into(&mut self.applied);
        &self.applied
    }

    /// Declares the drivetrain's signals alone (a Python simulation reads them apart from the
    /// monitor's).
    pub fn declare_drive(&mut self, schema: &mut SchemaBuilder, plant: &dyn Plant) {
        if let Some(drive) = &mut self.drive {
            drive.declare(schema, plant.model());
        }
    }

    /// Writes the drivetrain's signals alone.
    pub fn write_drive(&self, row: &mut RowSink) {
        if let Some(drive) = &self.drive {
            drive.write(row);
        }
    }

    /// The drivetrain, if the run has one.
    pub fn drivetrain(&self) -> Option<&Drivetrain> {
        self.drive.as_ref()
    }

    /// How long each driven joint was at each limit (empty without a drivetrain).
    pub fn saturation(&self) -> Vec<JointSaturation> {
        self.drive
            .as_ref()
            .map_or(Vec::new(), Drivetrain::saturation)
    }

    /// Refuses a controller that commands a driven joint through another interface than its
    /// drivetrain takes (before the first step).
    pub fn check_interfaces(
        &self,
        controller: &dyn crate::controller::Controller,
    ) -> Result<(), RunFailure> {
        let Some(drive) = &self.drive else {
            return Ok(());
        };
        for (j, joint) in self.reduced_names.iter().enumerate() {
            let (commanded, taken) = (controller.command_interface(j), drive.interface(j));
            if commanded != taken {
                return Err(RunFailure::InterfaceMismatch {
                    t: 0.0,
                    joint: joint.clone(),
                    controller: commanded,
                    drivetrain: taken,
                });
            }
        }
        Ok(())
    }

    /// Stage 1: the plant's state into `sensed` (the truth), refused if a rate diverged, and
    /// the sensors read at it (what the controller reads: [`Self::view`]). Returns its time.
    pub fn sense(
        &mut self,
        plant: &dyn Plant,
        config: &RunConfig,
        sensed: &mut Sensed,
    ) -> Result<f64, RunFailure> {
        plant.sense_into(sensed);
        if let Some(diverged) = diverged_state(config, &self.coordinate_names, sensed) {
            return Err(diverged);
        }
        if let Some(sensors) = &mut self.sensors {
            sensors.read(sensed);
        }
        Ok(sensed.time)
    }

    /// Stage 3: the torques `tau` checked against their limits and, unless they pass one or
    /// `apply` is false (the last step of a run, whose torques are logged but not applied), set
    /// on the plant; the monitor then observes the plant (its ground reaction follows from
    /// these torques).
    pub fn actuate(
        &mut self,
        plant: &mut dyn Plant,
        config: &RunConfig,
        sensed: &Sensed,
        tau: &DVector<f64>,
        apply: bool,
    ) -> Actuation {
        // A driven joint's command is its interface's, bounded by its drivetrain: not a torque
        // to check as one.
        let checked = match &self.drive {
            Some(drive) => {
                self.checked.copy_from(tau);
                for (j, c) in self.checked.iter_mut().enumerate() {
                    if drive.drives(j) {
                        *c = 0.0;
                    }
                }
                &self.checked
            }
            None => tau,
        };
        let torque_stop = torque_failure(
            config,
            (&self.reduced_names, &self.effort_units),
            &self.coordinate_names,
            &sensed.q,
            checked,
            sensed.time,
        );
        // The drive is evaluated for the log even on the last step, whose torques are not
        // applied.
        if let (None, Some(drive)) = (&torque_stop, &mut self.drive) {
            drive.command(tau);
            drive.drive(sensed);
        }
        let applied = match (&torque_stop, &self.drive) {
            (None, Some(drive)) if apply => set_drive(plant, drive),
            (None, None) if apply => plant.set_torques(tau.as_slice()),
            _ => Ok(()),
        };
        if applied.is_ok() {
            self.monitor.observe(plant);
        }
        Actuation {
            torque_stop,
            applied,
        }
    }

    /// Stage 5: whether the step may go on: the torque limit passed, the plant's refusal of the
    /// torques, or the model monitor's violation at `sensed`, in that order.
    pub fn verdict(&mut self, actuation: Actuation, sensed: &Sensed) -> Result<(), RunFailure> {
        if let Some(stop) = actuation.torque_stop {
            return Err(stop);
        }
        if let Err(error) = actuation.applied {
            return Err(RunFailure::Plant {
                t: sensed.time,
                error,
            });
        }
        if let Some(violation) = self.monitor.check(sensed) {
            return Err(violation);
        }
        let Some(drive) = &self.drive else {
            return Ok(());
        };
        let violation = |s: crate::drivetrain::SustainedSaturation| RunFailure::Saturated {
            t: sensed.time,
            joint: s.joint.to_string(),
            limits: s.limits.names().join(" and "),
            since: s.since,
            allowed: s.allowed,
        };
        match self.monitor.on_violation() {
            OnModelViolation::Stop => match drive.sustained(sensed.time).next() {
                Some(s) => Err(violation(s)),
                None => Ok(()),
            },
            // Recorded once per joint.
            OnModelViolation::Warn => {
                for s in drive.sustained(sensed.time) {
                    let recorded = self.monitor.violations.iter().any(
                        |v| matches!(v, RunFailure::Saturated { joint, .. } if joint == s.joint),
                    );
                    if !recorded {
                        self.monitor.violations.push(violation(s));
                    }
                }
                Ok(())
            }
        }
    }

    /// Stage 6: the plant steps of one control period (the failure is dated `t`, the step's
    /// start).
    pub fn integrate(&mut self, plant: &mut dyn Plant, t: f64) -> Result<(), RunFailure> {
        let failed = |error| RunFailure::Plant { t, error };
        let Some(drive) = &mut self.drive else {
            return match (0..self.plant_steps).find_map(|_| plant.step().err()) {
                Some(error) => Err(failed(error)),
                None => Ok(()),
            };
        };
        for k in 0..self.plant_steps {
            // The first plant step's drive was set with the commands (stage 3).
            if k > 0 {
                plant.sense_into(&mut self.drive_state);
                drive.drive(&self.drive_state);
                set_drive(plant, drive).map_err(failed)?;
            }
            plant.step().map_err(failed)?;
        }
        Ok(())
    }
}

/// Sets the drivetrain's last drive on `plant`: its torques and its implicit damping.
fn set_drive(plant: &mut dyn Plant, drive: &Drivetrain) -> Result<(), PlantError> {
    plant.set_torques(drive.torques())?;
    plant.set_drive_damping(drive.damping())
}

/// Why a sensed state has diverged at time `t`, if it has (a rate beyond the run's
/// divergence bounds, or not finite). Every control step of [`super::run()`] checks it first.
pub fn diverged_state(config: &RunConfig, names: &[String], sensed: &Sensed) -> Option<RunFailure> {
    let b = &config.divergence;
    sensed.v.iter().enumerate().find_map(|(i, &x)| {
        let bound = b.rates.get(i).copied().unwrap_or(b.speed);
        let unit = if bound == b.speed { "m/s" } else { "rad/s" };
        (!x.is_finite() || x.abs() > bound).then(|| RunFailure::Diverged {
            t: sensed.time,
            quantity: format!("{}_rate", names[i]),
            value: x,
            bound,
            unit: unit.to_string(),
            derivation: b.derivation.clone(),
            configuration: named_values(names, &sensed.q),
        })
    })
}

/// Why the torques of this step end the run: beyond the divergence bound, or beyond a limit
/// (`tau` in the order of `reduced`, whose effort `units` the message gives; the state `q` for
/// the message).
pub fn torque_failure(
    config: &RunConfig,
    (reduced, units): (&[String], &[&str]),
    coordinates: &[String],
    q: &nalgebra::DVector<f64>,
    tau: &nalgebra::DVector<f64>,
    t: f64,
) -> Option<RunFailure> {
    let bound = config.divergence.torque;
    if let Some((i, &value)) = tau.iter().enumerate().find(|(_, x)| x.abs() > bound) {
        return Some(RunFailure::Diverged {
            t,
            quantity: format!("tau_{}", reduced[i]),
            value,
            bound,
            unit: units.get(i).copied().unwrap_or("N m").to_string(),
            derivation: config.divergence.derivation.clone(),
            configuration: named_values(coordinates, q),
        });
    }
    let limits = config.torque_limits.as_ref()?;
    let (i, &value) = tau
        .iter()
        .enumerate()
        .find(|(i, x)| x.abs() > limits.limits.get(*i).copied().unwrap_or(f64::INFINITY))?;
    Some(RunFailure::TorqueLimit {
        t,
        joint: reduced[i].clone(),
        value,
        limit: limits.limits[i],
        unit: super::failure::EffortUnit::of(units.get(i).copied().unwrap_or("N m")),
        origin: limits.origin.clone(),
        configuration: named_values(coordinates, q),
    })
}
