//! How to run: the [`RunConfig`] the loop and every step read (its timing, limits, bounds,
//! outputs and monitor), with the torque limits and divergence bounds derived from the robot.

use crate::log::JointRole;
use crate::model::{JointModel, Model, FIRST_JOINT, STANDARD_GRAVITY};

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
    /// The actuators driving the joints (a scenario's `[actuators]`), recorded in the summary.
    pub actuators: Vec<crate::drivetrain::AppliedActuator>,
    /// The sensors between the plant and the controller (a scenario's `[sensors]`; none: the
    /// controller reads the plant's exact state), recorded in the summary.
    pub sensors: Option<crate::sensing::SensorsConfig>,
    /// The ground (a scenario's `[terrain]`; none: the flat plane), recorded in the summary.
    pub terrain: Option<crate::terrain::TerrainConfig>,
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
    /// Also stream the log to this Parquet file (`[simulation] parquet`), a row group at a time.
    pub parquet_stream: Option<std::path::PathBuf>,
    /// Log every this many control steps (1: every one; the last step is always logged). The
    /// summary covers the logged rows.
    pub log_every: usize,
    /// Keep no log at all, only the summary of every control step (for sweeps): no row is
    /// formatted, stored or written.
    pub summary_only: bool,
    /// What the model monitor checks and what a violation does (see [`super::monitor`]).
    pub monitor: super::monitor::MonitorConfig,
    /// What produced the run, recorded in its summary (a scenario's runs).
    pub manifest: Option<super::Manifest>,
    /// Told of every logged row as it is made (`mobman run --live`'s stream).
    pub observer: Option<RowObserverHandle>,
}

/// Something told of a run's rows as they are made: a live stream to a viewer.
pub trait RowObserver: Send {
    /// A run on `plant` starts, its log's columns `columns`.
    fn start(&mut self, plant: &str, columns: &[String]);
    /// One logged row (its values in the columns' order).
    fn row(&mut self, row: &[f64]);
}

/// A shared [`RowObserver`] (several plants of one run tell the same one in turn).
#[derive(Clone)]
pub struct RowObserverHandle(pub std::sync::Arc<std::sync::Mutex<dyn RowObserver>>);

impl RowObserverHandle {
    /// Runs `f` on the observer (a poisoned lock is the observer's panic: it is skipped).
    pub fn with(&self, f: impl FnOnce(&mut dyn RowObserver)) {
        if let Ok(mut o) = self.0.lock() {
            f(&mut *o);
        }
    }
}

impl std::fmt::Debug for RowObserverHandle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("RowObserverHandle")
    }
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
            actuators: Vec::new(),
            sensors: None,
            terrain: None,
            robot: None,
            provenance: None,
            allow_large: false,
            stream: None,
            parquet_stream: None,
            log_every: 1,
            summary_only: false,
            monitor: super::monitor::MonitorConfig::default(),
            manifest: None,
            observer: None,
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
