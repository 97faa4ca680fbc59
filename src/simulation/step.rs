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
//!    (or the caller holds the last step), the torques are set on the plant and the model monitor
//!    observes the ground reaction they give;
//! 4. the caller writes its log row (the row of a failing step is kept);
//! 5. [`ControlStep::verdict`]: the torque check's failure, the plant's refusal, or the model
//!    monitor's violation, in that order;
//! 6. [`ControlStep::integrate`]: the plant steps of one control period.

use super::monitor::Monitor;
use super::{RunConfig, RunFailure};
use crate::log::named_values;
use crate::plant::{Plant, PlantError};
use crate::sensing::Sensed;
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
        Self {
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

    /// Stage 1: the plant's state into `sensed`, refused if a rate diverged. Returns its time.
    pub fn sense(
        &self,
        plant: &dyn Plant,
        config: &RunConfig,
        sensed: &mut Sensed,
    ) -> Result<f64, RunFailure> {
        plant.sense_into(sensed);
        match diverged_state(config, &self.coordinate_names, sensed) {
            Some(diverged) => Err(diverged),
            None => Ok(sensed.time),
        }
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
        let torque_stop = torque_failure(
            config,
            (&self.reduced_names, &self.effort_units),
            &self.coordinate_names,
            &sensed.q,
            tau,
            sensed.time,
        );
        let applied = if torque_stop.is_none() && apply {
            plant.set_torques(tau.as_slice())
        } else {
            Ok(())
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
        match self.monitor.check(sensed) {
            Some(violation) => Err(violation),
            None => Ok(()),
        }
    }

    /// Stage 6: the plant steps of one control period (the failure is dated `t`, the step's
    /// start).
    pub fn integrate(&self, plant: &mut dyn Plant, t: f64) -> Result<(), RunFailure> {
        match (0..self.plant_steps).find_map(|_| plant.step().err()) {
            Some(error) => Err(RunFailure::Plant { t, error }),
            None => Ok(()),
        }
    }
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
