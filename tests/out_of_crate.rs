//! A plant and a controller written outside the crate, as a user would write their own, run
//! through the library's loop: no registry or enum of mobman's needs to know them.

use mobman::controller::{ControlError, Controller};
use mobman::description::Description;
use mobman::log::{RowSink, SchemaBuilder, SignalId, SignalKind};
use mobman::model::Model;
use mobman::nonholonomic::constraint_basis;
use mobman::plant::{Plant, PlantError, Sensed};
use mobman::simulation::{run, RunConfig, RunFailure, Timing};
use mobman::trajectory::{Desired, Trajectory};
use nalgebra::{DVector, Vector3};

/// Every reduced coordinate a unit-inertia double integrator, ν' = τ, the platform moved by the
/// rolling constraint q' = S(q) ν (explicit Euler).
struct UnitInertia {
    model: Model,
    q: DVector<f64>,
    nu: DVector<f64>,
    torques: DVector<f64>,
    time: f64,
    step: f64,
    energy: Option<SignalId>,
}

impl Plant for UnitInertia {
    fn name(&self) -> &str {
        "unit_inertia"
    }
    fn model(&self) -> &Model {
        &self.model
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn step_size(&self) -> f64 {
        self.step
    }
    fn sense_into(&self, sensed: &mut Sensed) {
        sensed.time = self.time;
        sensed.q.copy_from(&self.q);
        sensed
            .v
            .copy_from(&(constraint_basis(&self.model, &self.q) * &self.nu));
        sensed.nu.copy_from(&self.nu);
    }
    fn set_torques(&mut self, torques: &[f64]) -> Result<(), PlantError> {
        if torques.len() != self.torques.len() {
            return Err(PlantError::Length {
                what: "torque".into(),
                got: torques.len(),
                expected: self.torques.len(),
                names: self.model.reduced_names.join(", "),
            });
        }
        self.torques.copy_from_slice(torques);
        Ok(())
    }
    fn step(&mut self) -> Result<(), PlantError> {
        let v = constraint_basis(&self.model, &self.q) * &self.nu;
        self.q += v * self.step;
        self.nu += &self.torques * self.step;
        self.time += self.step;
        Ok(())
    }
    fn end_effector_position(&mut self) -> Option<Vector3<f64>> {
        None
    }
    fn declare_signals(&mut self, schema: &mut SchemaBuilder) {
        self.energy = Some(schema.declare("kinetic_energy", "J", SignalKind::Internal));
    }
    fn write_signals(&mut self, row: &mut RowSink) {
        if let Some(id) = self.energy {
            row.write(id, 0.5 * self.nu.norm_squared());
        }
    }
}

/// Drives every reduced rate to `target` with a proportional law, and gives up (a controller
/// error) once told to.
struct RateHold {
    target: f64,
    gain: f64,
    fail_after: f64,
    error: Option<SignalId>,
    last_error: f64,
}

impl Controller for RateHold {
    fn control_into(
        &mut self,
        sensed: &Sensed,
        _desired: &Desired,
        _period: f64,
        torques: &mut DVector<f64>,
    ) -> Result<(), ControlError> {
        if sensed.time > self.fail_after {
            return Err(ControlError::Unsuitable {
                reason: "told to stop".into(),
            });
        }
        self.last_error = self.target - sensed.nu[0];
        for (tau, nu) in torques.iter_mut().zip(sensed.nu.iter()) {
            *tau = self.gain * (self.target - nu);
        }
        Ok(())
    }
    fn declare_signals(&mut self, schema: &mut SchemaBuilder) {
        self.error = Some(schema.declare("rate_error", "rad/s", SignalKind::Internal));
    }
    fn write_signals(&self, row: &mut RowSink) {
        if let Some(id) = self.error {
            row.write(id, self.last_error);
        }
    }
}

/// The controller at every step of `plant`.
fn timing(plant: &UnitInertia) -> Timing {
    Timing::every_step(plant.step).expect("a positive step")
}

fn parts(fail_after: f64) -> (UnitInertia, RateHold, Model) {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch4.urdf");
    let model = Model::new(&Description::from_urdf_file(urdf).expect("loads"));
    let plant = UnitInertia {
        q: model.neutral(),
        nu: DVector::zeros(model.nu()),
        torques: DVector::zeros(model.nu()),
        time: 0.0,
        step: 1e-3,
        energy: None,
        model: model.clone(),
    };
    let controller = RateHold {
        target: 1.0,
        gain: 20.0,
        fail_after,
        error: None,
        last_error: 0.0,
    };
    (plant, controller, model)
}

#[test]
fn a_plant_and_a_controller_of_ones_own_run_through_the_librarys_loop() {
    let (mut plant, mut controller, model) = parts(f64::INFINITY);
    let mut config = RunConfig::new("own", &model, timing(&plant), 1.0);
    config.torque_limits = None;
    let outcome = run(&mut plant, &mut controller, &Trajectory::default(), &config);
    assert_eq!(outcome.summary.failure, None);
    assert_eq!(outcome.summary.plant, "unit_inertia");
    let rate_error = outcome
        .log
        .column("rate_error")
        .expect("the controller's signal");
    let energy = outcome
        .log
        .column("kinetic_energy")
        .expect("the plant's signal");
    // ν' = 20 (1 − ν): after 1 s the error is e^-20 of its start, within Euler's error.
    assert_eq!(rate_error[0], 1.0);
    assert!(rate_error.last().expect("rows").abs() < 1e-6);
    let n = model.nu() as f64;
    assert!((energy.last().expect("rows") - 0.5 * n).abs() < 1e-5);
    // The platform rolled: both wheels at the same rate drive it straight ahead.
    let x = outcome.log.column("base_x").expect("base_x");
    assert!(*x.last().expect("rows") > 0.0);
}

#[test]
fn an_own_controllers_error_is_a_typed_failure_with_its_time() {
    let (mut plant, mut controller, model) = parts(0.2505);
    let config = RunConfig::new("own", &model, timing(&plant), 1.0);
    let outcome = run(&mut plant, &mut controller, &Trajectory::default(), &config);
    match outcome.summary.failure {
        Some(RunFailure::Control {
            t,
            error: ControlError::Unsuitable { .. },
        }) => assert!((t - 0.251).abs() < 1e-9, "t = {t}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(outcome.log.rows.len(), 251);
}

#[test]
fn a_plant_that_steps_by_another_step_than_the_timing_is_refused_before_the_first_step() {
    let (mut plant, mut controller, model) = parts(f64::INFINITY);
    let timing = Timing::new(2e-3, 5).expect("a timing");
    let config = RunConfig::new("own", &model, timing, 1.0);
    let outcome = run(&mut plant, &mut controller, &Trajectory::default(), &config);
    match outcome.summary.failure {
        Some(RunFailure::TimingMismatch {
            plant_step,
            timing_step,
            ..
        }) => assert_eq!((plant_step, timing_step), (1e-3, 2e-3)),
        other => panic!("{other:?}"),
    }
    assert!(outcome.log.rows.is_empty());
    assert_eq!(plant.time, 0.0, "the plant never stepped");
}
