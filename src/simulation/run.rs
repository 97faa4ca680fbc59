//! The simulation loop: the only code that knows both a plant and a controller.
//!
//! Each control period: sense → divergence check → desired point → controller → torque checks
//! → apply → the plant steps of one control period ([`super::Timing`]). One log row is written
//! per control step, at the time the torques are computed. The log is deterministic: the same scenario gives bit-identical rows
//! on one machine.

use super::config::RunConfig;
use super::failure::RunFailure;
use super::recorder::{run_info, Recorder, RunOutcome};
use crate::controller::Controller;
use crate::log::{
    Axis, JointRole, RowSink, Schema, SchemaBuilder, Signal, SignalId, SignalKind, SignalRange,
};
use crate::plant::{Plant, Sensed};
use crate::trajectory::{Desired, Trajectory};
use nalgebra::DVector;

/// The handles of the loop's own signals: time, coordinates, rates, torques, end effector
/// (actual, desired, error).
struct LoopSignals {
    time: SignalId,
    coordinates: SignalRange,
    rates: SignalRange,
    torques: SignalRange,
    end_effector: SignalRange,
    desired: SignalRange,
    error: SignalRange,
}

impl LoopSignals {
    /// Declares the loop's signals, then lets the controller and the plant declare theirs: the
    /// run's schema.
    fn declare(
        plant: &mut dyn Plant,
        controller: &mut dyn Controller,
        step: &mut super::step::ControlStep,
        roles: &[JointRole],
    ) -> (Self, Schema) {
        let coordinates = plant.coordinate_names().to_vec();
        let role_of = |name: &str| {
            coordinates
                .iter()
                .position(|c| c == name)
                .and_then(|i| roles.get(i).copied())
                .unwrap_or(JointRole::Other)
        };
        // Each coordinate's own unit: metres for the base's x, y and prismatic joints, radians
        // for the yaw and revolute joints (and their rates and torques alike).
        let model = plant.model();
        let unit = |name: &str| model.units_of(name).position;
        let rate_unit = |name: &str| model.units_of(name).rate;
        let torque_unit = |name: &str| model.units_of(name).effort;
        let mut schema = SchemaBuilder::new();
        let time = schema.declare("t", "s", SignalKind::Time);
        let coordinate_signals = schema.declare_range(coordinates.iter().map(|c| {
            let role = role_of(c);
            Signal::new(c.clone(), unit(c), SignalKind::Coordinate { role })
        }));
        let rates = schema.declare_range(coordinates.iter().map(|c| {
            Signal::new(
                format!("{c}_rate"),
                rate_unit(c),
                SignalKind::Rate {
                    coordinate: c.clone(),
                    role: role_of(c),
                },
            )
        }));
        let torques = schema.declare_range(plant.reduced_names().iter().map(|joint| {
            Signal::new(
                format!("tau_{joint}"),
                torque_unit(joint),
                SignalKind::Torque {
                    joint: joint.clone(),
                    role: role_of(joint),
                },
            )
        }));
        let mut axes = |prefix: &str, kind: fn(Axis) -> SignalKind| {
            schema.declare_range(
                Axis::ALL
                    .map(|axis| Signal::new(format!("{prefix}_{}", axis.name()), "m", kind(axis))),
            )
        };
        let end_effector = axes("ee", |axis| SignalKind::EndEffector { axis });
        let desired = axes("ee_des", |axis| SignalKind::EndEffectorDesired { axis });
        let error = axes("ee_err", |axis| SignalKind::EndEffectorError { axis });
        controller.declare_signals(&mut schema);
        plant.declare_signals(&mut schema);
        step.declare(&mut schema, plant);
        let handles = Self {
            time,
            coordinates: coordinate_signals,
            rates,
            torques,
            end_effector,
            desired,
            error,
        };
        (handles, schema.finish())
    }

    /// The loop's own signals of a control step into `row` (but the torques:
    /// [`Self::write_torques`]), then the controller's and the plant's.
    fn write(
        &self,
        row: &mut RowSink,
        plant: &mut dyn Plant,
        controller: &dyn Controller,
        sensed: &Sensed,
        desired: &Desired,
    ) {
        let ee = plant.end_effector_position().unwrap_or_default();
        row.write(self.time, sensed.time);
        row.write_range(self.coordinates, sensed.q.iter().copied());
        row.write_range(self.rates, sensed.v.iter().copied());
        row.write_range(self.end_effector, ee.iter().copied());
        row.write_range(self.desired, desired.position.iter().copied());
        row.write_range(self.error, (ee - desired.position).iter().copied());
        controller.write_signals(row);
        plant.write_signals(row);
    }

    /// The torques the step applies (the commands, or a drivetrain's drive of them).
    fn write_torques(&self, row: &mut RowSink, tau: &DVector<f64>) {
        row.write_range(self.torques, tau.iter().copied());
    }
}

/// A run's progress: a bar on a terminal, else a line every few seconds (a batch job's log).
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    lines: ProgressLines,
}

impl Progress {
    fn new(config: &RunConfig, steps: usize, plant: &str) -> Self {
        let bar = progress_bar(config, steps, plant);
        let lines = ProgressLines::new(config, plant, bar.is_none());
        Self { bar, lines }
    }

    /// At control step `k`, time `t`.
    fn report(&mut self, k: usize, t: f64) {
        self.lines.report(t);
        if let Some(bar) = &self.bar {
            if k % 100 == 0 {
                bar.set_position(k as u64);
            }
        }
    }

    fn finish(self) {
        if let Some(bar) = self.bar {
            bar.finish_and_clear();
        }
    }
}

fn progress_bar(config: &RunConfig, steps: usize, plant: &str) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !config.progress || config.duration <= 1.0 || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(steps as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} control steps ({eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(format!("{} on {plant}", config.name));
    Some(bar)
}

/// Progress as a line every few seconds of wall time, for long runs whose standard error is
/// not a terminal (a batch job's log), where the progress bar does not show.
struct ProgressLines {
    active: bool,
    last: std::time::Instant,
    name: String,
    duration: f64,
}

impl ProgressLines {
    fn new(config: &RunConfig, plant: &str, no_bar: bool) -> Self {
        use std::io::IsTerminal;
        Self {
            active: config.progress && no_bar && !std::io::stderr().is_terminal(),
            last: std::time::Instant::now(),
            name: format!("{} on {plant}", config.name),
            duration: config.duration,
        }
    }

    fn report(&mut self, t: f64) {
        if self.active && self.last.elapsed().as_secs_f64() >= 5.0 {
            self.last = std::time::Instant::now();
            eprintln!("{}: t = {t:.2} of {:.2} s", self.name, self.duration);
        }
    }
}

/// Runs a controller on a plant along a trajectory. Never panics on a failure of the run: the
/// log up to the failure is kept and the reason is in `summary.failure`.
///
/// # Example
///
/// ```
/// use mobman::controller::{IoLinearization, IoLinearizationGains};
/// use mobman::description::Description;
/// use mobman::model::Model;
/// use mobman::plant::Analytic;
/// use mobman::simulation::{run, RunConfig, Timing};
/// use mobman::trajectory::{Term, Trajectory};
/// use nalgebra::DVector;
///
/// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch3.urdf");
/// let model = Model::with_gravity(&Description::from_urdf_file(urdf)?, 9.8);
/// let mut q0 = model.neutral();
/// q0[model.arm[0]] = 0.3;
/// let mut plant = Analytic::new(model.clone(), q0, DVector::zeros(model.nu()), 1e-3)?;
/// let mut controller = IoLinearization::new(model.clone(), IoLinearizationGains::default())?;
/// // Hold the end effector at a point ahead: the error decays as e'' + 10 e' + 25 e = 0.
/// let c = |v| vec![Term::constant(v)];
/// let trajectory = Trajectory::new(c(0.45), c(0.0), c(0.35));
/// let config = RunConfig::new("hold", &model, Timing::every_step(1e-3)?, 4.0);
/// let outcome = run(&mut plant, &mut controller, &trajectory, &config);
/// assert_eq!(outcome.summary.failure, None);
/// assert!(outcome.summary.final_error < 1e-4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn run(
    plant: &mut dyn Plant,
    controller: &mut dyn Controller,
    trajectory: &Trajectory,
    config: &RunConfig,
) -> RunOutcome {
    let period = config.timing.control_period();
    let mut step = super::step::ControlStep::new(plant, config);
    let (signals, schema) =
        LoopSignals::declare(plant, controller, &mut step, &config.coordinate_roles);
    let info = run_info(config, plant, controller.tracks());
    let mut recorder = match Recorder::open(config, plant, schema, info) {
        Ok(recorder) => recorder,
        Err(failed) => return *failed,
    };
    let mut failure = step.check_interfaces(controller).err();
    let steps = recorder.steps;
    // The sensed state and the torques live in buffers reused every control step.
    let mut sensed = Sensed::zeros(plant.model());
    let mut tau = DVector::zeros(plant.model().nu());
    let mut progress = Progress::new(config, steps, plant.name());
    for k in 0..=steps {
        if failure.is_some() {
            break;
        }
        // The stages of super::step, with the controller between sensing and actuation and
        // the log row between actuation and the verdict (the row of a failing step is kept).
        let t = match step.sense(plant, config, &mut sensed) {
            Ok(t) => t,
            Err(diverged) => {
                failure = Some(diverged);
                break;
            }
        };
        if super::interrupt::interrupted() {
            failure = Some(RunFailure::Interrupted { t });
            break;
        }
        progress.report(k, t);
        // The task's clock: the trajectory on time, unless the controller slows its task (its
        // delay stays exactly 0 while it runs at full rate).
        let desired = task_point(trajectory, t, controller.task_clock());
        if let Err(e) = controller.control_into(step.view(&sensed), &desired, period, &mut tau) {
            failure = Some(RunFailure::from_control(t, e));
            break;
        }
        let row = recorder.start_row();
        signals.write(row, plant, controller, &sensed, &desired);
        // The torques of the next step are set before the monitor reads the ground reaction
        // (the planar plants compute it from the accelerations these torques give); the last
        // step's are logged, not applied.
        let actuation = step.actuate(plant, config, &sensed, &tau, k < steps);
        signals.write_torques(row, step.applied_torques(&tau));
        step.write(row);
        if let Err(e) = recorder.keep_row(k, t) {
            failure = Some(e);
            break;
        }
        if let Err(stop) = step.verdict(actuation, &sensed) {
            failure = Some(stop);
            break;
        }
        if k == steps {
            break;
        }
        if let Err(error) = step.integrate(plant, t) {
            failure = Some(error);
            break;
        }
    }
    progress.finish();
    let delay = controller.task_clock().delay;
    let saturation = step.saturation();
    let mut outcome = recorder.finish(failure, step.monitor.violations, delay, sensed.time);
    outcome.summary.controller_notes = controller.notes();
    outcome.summary.saturation = saturation;
    outcome
}

/// The reference at the clock's time `t` for a task on `clock`: at the task's time
/// `τ = t − delay`, `y_d(τ)`, `s dy/dτ`, `s² d²y/dτ² + s' dy/dτ` (the chain rule); the
/// trajectory's own point when on time.
pub fn task_point(trajectory: &Trajectory, t: f64, clock: crate::controller::TaskClock) -> Desired {
    let crate::controller::TaskClock {
        delay,
        rate: s,
        rate_change: s_dot,
    } = clock;
    let mut desired = trajectory.at(t - delay);
    if s != 1.0 || s_dot != 0.0 {
        let (v, a) = (desired.velocity, desired.acceleration);
        desired.velocity = v * s;
        desired.acceleration = a * (s * s) + v * s_dot;
    }
    desired
}
