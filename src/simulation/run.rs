//! The simulation loop: the only code that knows both a plant and a controller.
//!
//! Each control period: sense → divergence check → desired point → controller → torque checks
//! → apply → the plant steps of one control period ([`super::Timing`]). One log row is written
//! per control step, at the time the torques are computed. The log is deterministic: the same scenario gives bit-identical rows
//! on one machine.

use super::failure::RunFailure;
use super::recorder::Recorder;
use super::summary::{RunInfo, Summary};
use crate::controller::Controller;
use crate::log::{
    named_values, Axis, JointRole, Log, RowSink, Schema, SchemaBuilder, Signal, SignalId,
    SignalKind, SignalRange,
};
use crate::model::{JointModel, Model, FIRST_JOINT, STANDARD_GRAVITY};
use crate::plant::{Plant, Sensed};
use crate::trajectory::{Desired, Trajectory};
use nalgebra::DVector;

/// Per-joint torque limits and where they come from.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueLimits {
    /// Largest allowed |τ| of each reduced coordinate, in the plant's reduced order (N m or N;
    /// infinite: no limit).
    pub limits: Vec<f64>,
    /// Where they were given (`the scenario's torque_limit`, `the URDF's effort limit`).
    pub origin: String,
}

/// Bounds past which a run counts as diverged, derived from the robot's size, mass and
/// gravity (see [`DivergenceBounds::for_model`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DivergenceBounds {
    /// Largest platform speed and prismatic joint rate, m/s.
    pub speed: f64,
    /// Largest |torque|, N m or N.
    pub torque: f64,
    /// Largest |rate| of each generalized coordinate: `speed` for the base position and
    /// prismatic joints, `speed` over the wheel radius for the yaw and revolute joints.
    pub rates: Vec<f64>,
    /// How the bounds were derived, for the message.
    pub derivation: String,
}

impl DivergenceBounds {
    /// With L the robot's size ([`Model::characteristic_length`]), m its mass, r its smallest
    /// wheel radius and g' = max(g, 9.81): speed `100 √(g' L)`, angular rate that speed over
    /// r, torque `1000 m g' L`. Real runs stay orders of magnitude inside them (the report's
    /// robot: about 340 m/s, 4600 rad/s, 1.3e6 N m); a run that leaves them has blown up.
    pub fn for_model(model: &Model) -> Self {
        let length = model.characteristic_length();
        let g = (-model.gravity.z).abs().max(STANDARD_GRAVITY);
        let radius = model.wheels[0].radius.min(model.wheels[1].radius);
        let speed = 100.0 * (g * length).sqrt();
        let torque = 1e3 * model.total_mass() * g * length;
        let rates = model
            .bodies
            .iter()
            .map(|b| match b.joint {
                JointModel::Prismatic(_) => speed,
                JointModel::Revolute(_) => speed / radius,
            })
            .collect();
        Self {
            speed,
            torque,
            rates,
            derivation: format!(
                "bounds from the robot's size L = {length:.3} m, mass {:.3} kg and wheel radius \
                 {radius:.4} m: speed 100 √(g L) = {speed:.1} m/s, rate {:.1} rad/s, torque \
                 1000 m g L = {torque:.3e} N m",
                model.total_mass(),
                speed / radius
            ),
        }
    }
}

/// How to run: everything the loop needs besides the plant, the controller and the trajectory.
#[derive(Clone, Debug)]
pub struct RunConfig {
    /// Scenario name (logs, summary, progress).
    pub name: String,
    /// Simulated time, s: the run covers the whole control periods that fit in it.
    pub duration: f64,
    /// The plant step and the plant steps per control period (the plant must step by this
    /// plant step; a run on a plant of another step stops before it starts).
    pub timing: super::timing::Timing,
    /// Torque limits (a run that needs more stops with an error), if any.
    pub torque_limits: Option<TorqueLimits>,
    /// Divergence bounds.
    pub divergence: DivergenceBounds,
    /// The role of each generalized coordinate, in the plant's coordinate order.
    pub coordinate_roles: Vec<JointRole>,
    /// The plant and what distinguishes it, for titles (`rapier plant, μ = 0.8`).
    pub plant_label: String,
    /// Show a progress bar on a terminal.
    pub progress: bool,
    /// The scenario file, recorded in the summary.
    pub scenario_file: Option<String>,
    /// The plant's settings, recorded in the summary.
    pub plant_settings: Option<crate::plant::PlantRunSettings>,
    /// Where the robot was loaded from, recorded in the summary (figures and animations load
    /// it again from there).
    pub robot: Option<crate::description::RobotSource>,
    /// The robot as loaded (its URDF text, merged roles and resolved meshes), kept in the run
    /// folder (`robot.urdf`, `robot.json`) so that readers never load it from its files again.
    pub provenance: Option<std::sync::Arc<crate::description::Provenance>>,
    /// Run even where the log's estimated size passes the stated budget (docs/cli.md,
    /// "Limits"; `--allow-large`).
    pub allow_large: bool,
    /// Stream the log to this CSV file as it is made instead of holding it in memory (memory
    /// stays flat however long the run; the summary is then computed by reading it back).
    pub stream: Option<std::path::PathBuf>,
    /// Log every this many control steps (1: every one; the last step is always logged). The
    /// summary covers the logged rows.
    pub log_every: usize,
    /// Keep no log at all, only the summary of every control step (for sweeps): no row is
    /// formatted, stored or written.
    pub summary_only: bool,
    /// What the model monitor checks and what a violation does (see [`super::monitor`]).
    pub monitor: super::monitor::MonitorConfig,
}

impl RunConfig {
    /// A run of `duration` seconds of the robot `model` at `timing`, with its URDF effort
    /// limits and divergence bounds, without progress display.
    pub fn new(name: &str, model: &Model, timing: super::timing::Timing, duration: f64) -> Self {
        Self {
            name: name.to_string(),
            duration,
            timing,
            torque_limits: effort_limits(model),
            divergence: DivergenceBounds::for_model(model),
            coordinate_roles: coordinate_roles(model),
            plant_label: String::new(),
            progress: false,
            scenario_file: None,
            plant_settings: None,
            robot: None,
            provenance: None,
            allow_large: false,
            stream: None,
            log_every: 1,
            summary_only: false,
            monitor: super::monitor::MonitorConfig::default(),
        }
    }
}

/// The URDF effort limits of the reduced coordinates, if any joint has one.
pub fn effort_limits(model: &Model) -> Option<TorqueLimits> {
    let limits: Vec<f64> = model
        .reduced_coordinates
        .iter()
        .map(|&c| model.effort_limits[c])
        .collect();
    limits.iter().any(|l| l.is_finite()).then(|| TorqueLimits {
        limits,
        origin: "the URDF's effort limit".to_string(),
    })
}

/// The role of each generalized coordinate of `model`.
pub fn coordinate_roles(model: &Model) -> Vec<JointRole> {
    (0..model.nv())
        .map(|c| {
            if c < FIRST_JOINT {
                JointRole::Base
            } else if model.wheels.iter().any(|w| w.coordinate == c) {
                JointRole::Wheel
            } else if model.arm.contains(&c) {
                JointRole::Arm
            } else {
                JointRole::Other
            }
        })
        .collect()
}

/// The outcome of a run: the log so far, its schema, and the metrics (with why it stopped
/// early, if it did).
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// The log (its columns only, when it was streamed to `log_file`).
    pub log: Log,
    /// The file the log was streamed to, if it was.
    pub log_file: Option<std::path::PathBuf>,
    /// What each column of the log is.
    pub schema: Schema,
    /// The metrics.
    pub summary: Summary,
    /// The robot as the run loaded it (written beside the log as `robot.urdf`, `robot.json`).
    pub provenance: Option<std::sync::Arc<crate::description::Provenance>>,
}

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
        monitor: &mut super::monitor::Monitor,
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
        let prismatic = |name: &str| {
            model
                .coordinate_index(name)
                .is_some_and(|i| matches!(model.bodies[i].joint, JointModel::Prismatic(_)))
        };
        let unit = |name: &str| if prismatic(name) { "m" } else { "rad" };
        let rate_unit = |name: &str| if prismatic(name) { "m/s" } else { "rad/s" };
        let torque_unit = |name: &str| if prismatic(name) { "N" } else { "N m" };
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
        monitor.declare(&mut schema, plant);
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

    /// The loop's own signals of a control step into `row`, then the controller's and the
    /// plant's.
    fn write(
        &self,
        row: &mut RowSink,
        plant: &mut dyn Plant,
        controller: &dyn Controller,
        sensed: &Sensed,
        tau: &DVector<f64>,
        desired: &Desired,
    ) {
        let ee = plant.end_effector_position().unwrap_or_default();
        row.write(self.time, sensed.time);
        row.write_range(self.coordinates, sensed.q.iter().copied());
        row.write_range(self.rates, sensed.v.iter().copied());
        row.write_range(self.torques, tau.iter().copied());
        row.write_range(self.end_effector, ee.iter().copied());
        row.write_range(self.desired, desired.position.iter().copied());
        row.write_range(self.error, (ee - desired.position).iter().copied());
        controller.write_signals(row);
        plant.write_signals(row);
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

/// Why a sensed state has diverged at time `t`, if it has (a rate beyond the run's
/// divergence bounds, or not finite). Every control step of [`run`] checks it first.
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
    let (signals, schema) = LoopSignals::declare(
        plant,
        controller,
        &mut step.monitor,
        &config.coordinate_roles,
    );
    let info = run_info(config, plant, controller.tracks());
    let mut recorder = match Recorder::open(config, plant, schema, info) {
        Ok(recorder) => recorder,
        Err(failed) => return *failed,
    };
    let steps = recorder.steps;
    // The sensed state and the torques live in buffers reused every control step.
    let mut sensed = Sensed::zeros(plant.model());
    let mut tau = DVector::zeros(plant.model().nu());
    let mut progress = Progress::new(config, steps, plant.name());
    let mut failure = None;
    for k in 0..=steps {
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
        if let Err(e) = controller.control_into(&sensed, &desired, period, &mut tau) {
            failure = Some(RunFailure::from_control(t, e));
            break;
        }
        let row = recorder.start_row();
        signals.write(row, plant, controller, &sensed, &tau, &desired);
        // The torques of the next step are set before the monitor reads the ground reaction
        // (the planar plants compute it from the accelerations these torques give); the last
        // step's are logged, not applied.
        let actuation = step.actuate(plant, config, &sensed, &tau, k < steps);
        step.monitor.write(row);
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
    recorder.finish(failure, step.monitor.violations, delay, sensed.time)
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

/// What a run's summary records of its setting: the scenario, the plant and its timing.
pub(super) fn run_info(
    config: &RunConfig,
    plant: &dyn Plant,
    tracking: crate::log::Tracking,
) -> RunInfo {
    RunInfo {
        scenario: config.name.clone(),
        scenario_file: config.scenario_file.clone(),
        plant_settings: config.plant_settings.clone(),
        robot: config.robot.clone(),
        plant: plant.name().to_string(),
        plant_label: config.plant_label.clone(),
        control_period: config.timing.control_period(),
        plant_step: config.timing.plant_step(),
        tracking,
    }
}

/// Why the torques of this step end the run: beyond the divergence bound, or beyond a limit
/// (`tau` in the order of `reduced`, the state `q` for the message).
pub fn torque_failure(
    config: &RunConfig,
    reduced: &[String],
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
            unit: "N m".to_string(),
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
        origin: limits.origin.clone(),
        configuration: named_values(coordinates, q),
    })
}
