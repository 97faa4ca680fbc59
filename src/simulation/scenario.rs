//! Scenario files (TOML): robot, controller and gains, trajectory, initial state, timing.
//! Unknown or misspelt keys are rejected with the key, the file and the line.

use super::config::{effort_limits, RunConfig, TorqueLimits};
use super::recorder::RunOutcome;
use super::run::run;
use super::timing::Timing;
use crate::controller::{ControlError, Controller, ControllerConfig, Replay};
use crate::description::roles::{RoleOrigin, RoleTable};
use crate::description::{Description, DescriptionError, RobotSource, RoleOverrides};
use crate::log::Log;
use crate::model::{Model, FIRST_JOINT};
use crate::plant::{build_plant, Plant, PlantError, PlantKind, PlantSettings, PlantSetup};
use crate::trajectory::Trajectory;
use nalgebra::DVector;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// What is wrong with a scenario.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read the scenario: {source}")]
    Io {
        /// The scenario file.
        file: String,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The TOML is malformed, or a key is unknown or has the wrong type.
    #[error("{file}: {message}")]
    Parse {
        /// The scenario file.
        file: String,
        /// Line, column and what is wrong.
        message: String,
    },
    /// A key set from outside the file (`--set`, Python's overrides) cannot be set.
    #[error("{file}: {source}")]
    Override {
        /// The scenario file.
        file: String,
        /// Why.
        source: super::overrides::OverrideError,
    },
    /// A value is out of range.
    #[error("{file}: {message}")]
    Invalid {
        /// The scenario file.
        file: String,
        /// What is wrong and what to do.
        message: String,
    },
    /// The robot description could not be loaded.
    #[error("{file}: {source}")]
    Robot {
        /// The scenario file.
        file: String,
        /// The description error.
        source: DescriptionError,
    },
    /// The controller does not fit the robot.
    #[error("{file}: {source}")]
    Controller {
        /// The scenario file.
        file: String,
        /// Why.
        source: ControlError,
    },
    /// A log to replay is unusable, or the output folder cannot be made.
    #[error(transparent)]
    Log(#[from] crate::log::FileError),
    /// A plant cannot be built from the scenario's robot and settings.
    #[error("{file}: {source}")]
    Plant {
        /// The scenario file.
        file: String,
        /// Why.
        source: PlantError,
    },
}

/// `[robot]`: the plant's URDF and, optionally, a different nominal URDF for the controller.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// URDF of the plant, relative to the scenario file.
    pub urdf: PathBuf,
    /// URDF of the controller's nominal model (default: the plant's), for deliberate mismatch.
    pub controller_urdf: Option<PathBuf>,
    /// Gravity, m/s² (the report uses 9.8).
    #[serde(default = "standard_gravity")]
    pub gravity: f64,
    /// Roles named for both URDFs (as in a sidecar file's `[roles]`; they win over the sidecar).
    #[serde(default)]
    pub roles: RoleTable,
    /// A point mass, kg, at the end effector of the plant's robot only: a payload the
    /// controller's model does not know (as `mobman sweep`'s payload axis, and for a batch's
    /// randomization: `robot.payload`). Default 0.
    #[serde(default)]
    pub payload: f64,
}

fn standard_gravity() -> f64 {
    crate::model::STANDARD_GRAVITY
}

/// `[initial]`: the state at t = 0 (at rest unless `rates` says otherwise).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialConfig {
    /// Platform pose `[base_x, base_y, base_yaw]` (m, m, rad).
    pub base: [f64; 3],
    /// Joint angles by URDF joint name (rad or m); unnamed joints start at 0.
    #[serde(default)]
    pub joints: BTreeMap<String, f64>,
    /// Reduced rates ν by name (rad/s); unnamed rates start at 0.
    #[serde(default)]
    pub rates: BTreeMap<String, f64>,
}

/// `[simulation]`: timing and limits.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationConfig {
    /// Simulated time, s.
    pub duration: f64,
    /// Control period, s (a whole multiple of `plant_step`).
    pub control_period: f64,
    /// Plant integration step, s.
    pub plant_step: f64,
    /// Largest allowed |torque| on any joint, N m: a run that needs more stops with an error.
    pub torque_limit: Option<f64>,
    /// Log a row every this many seconds (a whole multiple of `control_period`; default: every
    /// control step). The summary covers the logged rows.
    pub log_period: Option<f64>,
    /// Also write the log as `log.parquet` beside `log.csv` (default false; docs/cli.md).
    #[serde(default)]
    pub parquet: bool,
    /// What a model violation (tip-over, wheel lift-off, joint limit, ground contact) does:
    /// `"stop"` (the default) ends the run with it as the failure, `"warn"` records it in the
    /// summary and goes on.
    #[serde(default)]
    pub on_model_violation: super::monitor::OnModelViolation,
}

impl SimulationConfig {
    /// The keys of `[simulation]`, as a scenario spells them (what an override may name bare;
    /// a test holds it to the struct's fields).
    pub const KEYS: [&'static str; 7] = [
        "duration",
        "control_period",
        "plant_step",
        "torque_limit",
        "log_period",
        "parquet",
        "on_model_violation",
    ];
}

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize)]
pub struct ScenarioFile {
    /// Short name (used in logs and plots).
    pub name: String,
    /// What the scenario reproduces.
    #[serde(default)]
    pub description: String,
    /// The robot.
    pub robot: RobotConfig,
    /// The controller.
    pub controller: ControllerConfig,
    /// The desired end-effector trajectory (world frame; optional: empty, the origin, for
    /// controllers that do not track one).
    #[serde(default)]
    pub trajectory: Trajectory,
    /// The initial state.
    pub initial: InitialConfig,
    /// Timing and limits.
    pub simulation: SimulationConfig,
    /// What drives each joint (optional: none, ideal torques at the joints).
    #[serde(default)]
    pub actuators: crate::drivetrain::ActuatorsConfig,
    /// What the controller reads (optional: none, the plant's exact state).
    #[serde(default)]
    pub sensors: Option<crate::sensing::SensorsConfig>,
    /// The ground (optional: none, the flat plane z = 0).
    #[serde(default)]
    pub terrain: Option<crate::terrain::TerrainConfig>,
    /// Every plant's settings, each from its table (`[rapier]`, `[slip]`), all optional
    /// (defaults: `RapierSettings::default()`, a tyre derived from the robot, `SlipSettings::default()`). Filled by
    /// [`ScenarioFile::parse`], which reads them from the file directly (so that their errors
    /// keep their lines).
    #[serde(skip)]
    pub plants: PlantSettings,
    /// Every other top-level key: the plants' tables, read by `parse`, or a key that is no
    /// scenario's, refused with its line (serde's `deny_unknown_fields` does not combine with
    /// `flatten`).
    #[serde(flatten)]
    tables: BTreeMap<String, toml::Value>,
    /// The deprecated keys the file gives (still read as their new names): what the command
    /// line prints as notes and Python raises as `DeprecationWarning`s.
    #[serde(skip)]
    pub deprecations: Vec<Deprecation>,
}

/// Why a scenario's text is not a scenario: the TOML is malformed, or a key is unknown or has
/// the wrong type. Worded for the user, with its line and what to write.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{message}")]
pub struct ParseError {
    /// Line, column, what is wrong and what to do.
    pub message: String,
}

/// A scenario key that was renamed: the file's old key is still read as the new one, and a
/// note says so.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, Error)]
#[error(
    "[{table}] {key} is deprecated: write {replacement} (the same setting: {meaning}); the old \
     key is still read"
)]
pub struct Deprecation {
    /// Its table (`rapier`).
    pub table: &'static str,
    /// The old key (`substeps`).
    pub key: &'static str,
    /// The key to write instead (`solver_substeps`).
    pub replacement: &'static str,
    /// What the setting is.
    pub meaning: &'static str,
}

impl Deprecation {
    /// Every renamed key (docs/DESIGN.md, "Three kinds of step").
    pub const ALL: [Deprecation; 1] = [Deprecation {
        table: "rapier",
        key: "substeps",
        replacement: "solver_substeps",
        meaning: "Rapier's solver substeps per plant step, not the plant steps per control \
                  period, which are [simulation] control_period / plant_step",
    }];
}

impl ScenarioFile {
    /// The top-level keys of a scenario file besides the plants' tables.
    const KEYS: [&'static str; 10] = [
        "name",
        "description",
        "robot",
        "controller",
        "trajectory",
        "initial",
        "simulation",
        "actuators",
        "sensors",
        "terrain",
    ];

    /// Parses a scenario file's text (the one way to read one: it fills the plants' settings
    /// and notes the deprecated keys it still reads); an error is worded for the user, with
    /// its line.
    pub fn parse(text: &str) -> Result<Self, ParseError> {
        let message = |e: toml::de::Error| ParseError {
            message: crate::diagnostics::toml_message(text, &e),
        };
        // An unknown top-level key first, named with the closest real one: a misspelt table
        // (`[simulaton]`) would otherwise be reported as the real one missing.
        let top: toml::Table = toml::from_str(text).map_err(message)?;
        let plants = PlantSettings::table_names();
        let known = |k: &String| Self::KEYS.contains(&k.as_str()) || plants.contains(k);
        if let Some(key) = top.keys().find(|k| !known(k)) {
            let mut names: Vec<&str> = Self::KEYS.to_vec();
            names.extend(plants.iter().map(String::as_str));
            return Err(ParseError {
                message: crate::diagnostics::unknown_key_message(text, key, &names),
            });
        }
        // In `[actuators]`, every table is a joint's or a role's actuator: a key that holds no
        // table is a setting, and a misspelt one is named with the real one (serde would say it
        // is no actuator).
        if let Some(actuators) = top.get("actuators").and_then(toml::Value::as_table) {
            let settings = crate::drivetrain::ActuatorsConfig::SETTINGS;
            if let Some(key) = actuators
                .iter()
                .find(|(k, v)| !v.is_table() && !settings.contains(&k.as_str()))
                .map(|(k, _)| k)
            {
                return Err(ParseError {
                    message: crate::diagnostics::unknown_key_message(text, key, &settings),
                });
            }
        }
        let mut config: ScenarioFile = toml::from_str(text).map_err(message)?;
        config.plants = toml::from_str(text).map_err(message)?;
        config.deprecations = Deprecation::ALL
            .into_iter()
            .filter(|d| {
                let table = config.tables.get(d.table).and_then(toml::Value::as_table);
                table.is_some_and(|t| t.contains_key(d.key))
            })
            .collect();
        Ok(config)
    }

    /// Every plant's settings from the scenario's plant tables.
    pub fn plant_settings(&self) -> PlantSettings {
        self.plants.clone()
    }
}

/// A loaded, checked scenario with its models.
#[derive(Clone)]
pub struct Scenario {
    /// The scenario file path.
    pub file: String,
    /// Its contents.
    pub config: ScenarioFile,
    /// The plant's description.
    pub description: Description,
    /// Where it was loaded from, with the roles named for it.
    pub robot: RobotSource,
    /// The plant's model.
    pub plant_model: Model,
    /// The controller's nominal model.
    pub controller_model: Model,
    /// Initial coordinates.
    pub q0: DVector<f64>,
    /// Initial reduced rates.
    pub nu0: DVector<f64>,
    /// The plant step and the plant steps per control period, from `[simulation]`
    /// (derived once here; change them with [`Scenario::set_plant_step`]).
    pub timing: Timing,
    /// Run even where the log's estimated size passes the stated budget (docs/cli.md,
    /// "Limits"): `--allow-large` on the command line, `allow_large=True` in Python.
    pub allow_large: bool,
    /// The actuators of `[actuators]` as applied to the plant's model (and, unless
    /// `nominal_rotor_inertia = false`, their rotor inertia to the controller's), recorded in
    /// every run's summary.
    pub actuators: Vec<crate::drivetrain::AppliedActuator>,
    /// The ground of `[terrain]`, built (its heightfield loaded); none: the flat plane.
    pub terrain: Option<std::sync::Arc<crate::terrain::Terrain>>,
    /// The file it was loaded from, its hash and what was set from outside it (none: made in
    /// code), for the run's manifest.
    pub origin: Option<super::ScenarioOrigin>,
    /// Told of every logged row of its runs (`mobman run --live`).
    pub observer: Option<super::config::RowObserverHandle>,
}

/// A sampled driver's period must be a whole number of plant steps.
fn check_driver_rates(
    applied: &[(usize, crate::drivetrain::AppliedActuator)],
    timing: &Timing,
) -> Result<(), String> {
    let h = timing.plant_step();
    for (_, a) in applied {
        let Some(rate) = a.actuator.driver.as_ref().and_then(|d| d.rate) else {
            continue;
        };
        let steps = 1.0 / (rate * h);
        if (steps - steps.round()).abs() > 1e-6 * steps || steps.round() < 1.0 {
            return Err(format!(
                "[actuators.{}.driver] rate = {rate} Hz: its period {:.6} s is not a whole \
                 number of {h} s plant steps; give a rate that divides {:.1} Hz",
                a.from,
                1.0 / rate,
                1.0 / h
            ));
        }
    }
    Ok(())
}

fn closest(name: &str, names: &[String]) -> String {
    crate::diagnostics::closest(name, names.iter().map(String::as_str))
}

impl Scenario {
    /// Reads and checks a scenario file; URDF paths are relative to its folder.
    ///
    /// # Example
    ///
    /// ```
    /// use mobman::plant::PlantKind;
    /// use mobman::simulation::Scenario;
    ///
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/ch3_sim2.toml");
    /// let scenario = Scenario::load(path)?;
    /// let outcome = scenario.run(PlantKind::Analytic, false)?;
    /// assert_eq!(outcome.summary.failure, None);
    /// assert!(outcome.summary.convergence_time_1mm.expect("converges") < 3.0);
    /// # Ok::<(), mobman::simulation::ScenarioError>(())
    /// ```
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        Self::load_with(path, &RoleOverrides::default())
    }

    /// As [`Scenario::load`], with roles named by the caller (they win over the scenario's
    /// `[robot.roles]`, which wins over the URDF's sidecar file).
    pub fn load_with(path: impl AsRef<Path>, roles: &RoleOverrides) -> Result<Self, ScenarioError> {
        Ok(Self::load_overridden(path, roles, &[])?.0)
    }

    /// As [`Scenario::load_with`], with keys set from outside the file (`mobman run --set`,
    /// Python's overrides: [`super::overrides`]). Returns the text as loaded, overrides
    /// applied, too.
    pub fn load_overridden(
        path: impl AsRef<Path>,
        roles: &RoleOverrides,
        overrides: &[super::overrides::Override],
    ) -> Result<(Self, String), ScenarioError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let original = crate::safety::files::read_input(path, "a scenario").map_err(|source| {
            ScenarioError::Io {
                file: file.clone(),
                source,
            }
        })?;
        let mut text = original.clone();
        if !overrides.is_empty() {
            text = super::overrides::apply(&text, overrides, &SimulationConfig::KEYS).map_err(
                |source| ScenarioError::Override {
                    file: file.clone(),
                    source,
                },
            )?;
        }
        let config = ScenarioFile::parse(&text).map_err(|e| ScenarioError::Parse {
            file: file.clone(),
            message: if overrides.is_empty() {
                e.message
            } else {
                format!("{} (in the file with the overrides applied)", e.message)
            },
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut scenario = Self::from_config_with(config, &file, dir, roles)?;
        scenario.origin = Some(super::ScenarioOrigin {
            file: std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()),
            sha256: super::manifest::sha256_hex(original.as_bytes()),
            overrides: (overrides.iter())
                .map(|o| format!("{}={}", o.key, o.value))
                .collect(),
            roles: roles.clone(),
        });
        Ok((scenario, text))
    }

    /// Checks a parsed scenario; `dir` resolves relative URDF paths.
    pub fn from_config(
        config: ScenarioFile,
        file: &str,
        dir: &Path,
    ) -> Result<Self, ScenarioError> {
        Self::from_config_with(config, file, dir, &RoleOverrides::default())
    }

    /// As [`Scenario::from_config`], with roles named by the caller.
    pub fn from_config_with(
        mut config: ScenarioFile,
        file: &str,
        dir: &Path,
        roles: &RoleOverrides,
    ) -> Result<Self, ScenarioError> {
        let invalid = |message: String| ScenarioError::Invalid {
            file: file.to_string(),
            message,
        };
        let timing = check_simulation(&config.simulation).map_err(invalid)?;
        if let Some(what) = config.trajectory.first_not_finite() {
            return Err(invalid(format!(
                "[trajectory] {what}: give a finite number"
            )));
        }
        if !(config.robot.gravity.is_finite() && config.robot.gravity >= 0.0) {
            return Err(invalid(format!(
                "[robot] gravity = {}: give g in m/s²",
                config.robot.gravity
            )));
        }
        let (description, robot, mut plant_model, mut controller_model) =
            load_models(&config, file, dir, roles)?;
        let payload = config.robot.payload;
        if !(payload.is_finite() && payload >= 0.0) {
            return Err(invalid(format!(
                "[robot] payload = {payload}: give a mass ≥ 0 in kg"
            )));
        }
        if payload > 0.0 {
            let Some(frame) = plant_model.end_effector else {
                return Err(invalid(format!(
                    "[robot] payload = {payload}: the robot has no end effector to carry it \
                     (name one in [robot] roles, as in roles = {{ end_effector = \"tool\" }})"
                )));
            };
            plant_model.add_point_mass(frame, payload);
        }
        // On an inclined plane both models work in the plane's frame, gravity tilted in it.
        let mut terrain = None;
        if let Some(table) = &config.terrain {
            let plants = &config.plants;
            let default_mu = plants.rapier.friction.min(plants.slip.mu);
            let built = crate::terrain::Terrain::build(table, dir, default_mu).map_err(invalid)?;
            table.apply(&mut plant_model);
            table.apply(&mut controller_model);
            terrain = Some(std::sync::Arc::new(built));
        }
        let mut applied = Vec::new();
        if !config.actuators.is_empty() {
            applied = config
                .actuators
                .resolve(&plant_model, &description)
                .map_err(|e| invalid(e.to_string()))?;
            check_driver_rates(&applied, &timing).map_err(invalid)?;
            crate::drivetrain::apply(&mut plant_model, &applied, true);
            // The controller's robot has the plant's coordinates (`load_models` checks it), so
            // the same coordinates carry the same actuators.
            let rotor_inertia = config.actuators.nominal_rotor_inertia;
            crate::drivetrain::apply(&mut controller_model, &applied, rotor_inertia);
        }
        if let Some(sensors) = &config.sensors {
            sensors.check(&plant_model).map_err(invalid)?;
        }
        let (q0, nu0) = initial_state(&config.initial, &plant_model).map_err(invalid)?;
        // The drivers' default gains from the joints' inertia where the robot starts.
        crate::drivetrain::resolve_driver_gains(&mut applied, &plant_model, &q0);
        let actuators = applied.into_iter().map(|(_, a)| a).collect();
        prepare_trajectory(&mut config.trajectory, dir, &plant_model, &q0).map_err(invalid)?;
        Ok(Self {
            file: file.to_string(),
            config,
            description,
            robot,
            plant_model,
            controller_model,
            q0,
            nu0,
            timing,
            allow_large: false,
            actuators,
            terrain,
            origin: None,
            observer: None,
        })
    }

    /// Adds a payload of `mass` kg at the end effector of the plant's model (the controller's
    /// nominal model does not know it: a deliberate mismatch).
    pub fn add_payload(&mut self, mass: f64) {
        if let Some(frame) = self.plant_model.end_effector {
            self.plant_model.add_point_mass(frame, mass);
        }
    }

    /// Names of the arm joints.
    pub fn arm_names(&self) -> Vec<String> {
        let m = &self.plant_model;
        m.arm
            .iter()
            .map(|&c| m.coordinate_names[c].clone())
            .collect()
    }

    /// The plant's label for tables and figures: its settings' (`rapier plant, μ = 0.8`), the
    /// `[terrain]`'s μ in place of the plant's own where it gives one, and the number of
    /// friction regions.
    pub fn plant_label(&self, kind: PlantKind) -> String {
        let mut settings = self.config.plant_settings();
        let Some(terrain) = &self.terrain else {
            return settings.label(kind);
        };
        if let Some(mu) = terrain.config.mu {
            settings.set_friction(mu);
        }
        let mut label = settings.label(kind);
        let regions = terrain.config.regions.len();
        if regions > 0 && kind != PlantKind::Analytic {
            label.push_str(&format!(
                " ({regions} friction region{})",
                if regions == 1 { "" } else { "s" }
            ));
        }
        label
    }

    /// The wheel–ground friction coefficient the scenario's contact plants share: the smaller
    /// of `[rapier] friction` and `[slip] mu` (the controllers' traction bound).
    /// With a `[terrain]`, the lowest μ anywhere on its friction map.
    pub fn ground_friction(&self) -> f64 {
        if let Some(terrain) = &self.terrain {
            return terrain.lowest_mu();
        }
        let plants = &self.config.plants;
        plants.rapier.friction.min(plants.slip.mu)
    }

    /// A fresh controller with its nominal model (an error if it does not fit the robot).
    pub fn controller(&self) -> Result<Box<dyn Controller>, ScenarioError> {
        self.config
            .controller
            .build(
                self.controller_model.clone(),
                &crate::stability::Supports::of(&self.description, &self.controller_model),
                self.ground_friction(),
            )
            .map_err(|source| ScenarioError::Controller {
                file: self.file.clone(),
                source,
            })
    }

    /// Steps the plant by `plant_step` seconds at the same control period (a finer plant step
    /// under the same controller, as `examples/coriolis_accuracy.rs` does): the scenario's
    /// `[simulation] plant_step` and its [`Timing`] change together.
    pub fn set_plant_step(&mut self, plant_step: f64) -> Result<(), ScenarioError> {
        let timing = Timing::from_periods(self.config.simulation.control_period, plant_step)
            .map_err(|e| ScenarioError::Invalid {
                file: self.file.clone(),
                message: format!("[simulation] {e}"),
            })?;
        self.config.simulation.plant_step = plant_step;
        self.timing = timing;
        Ok(())
    }

    /// The plant of this kind at the scenario's initial state, with its settings.
    pub fn plant(&self, kind: PlantKind) -> Result<Box<dyn Plant>, ScenarioError> {
        let setup = PlantSetup {
            description: &self.description,
            model: &self.plant_model,
            q0: &self.q0,
            nu0: &self.nu0,
            step: self.timing.plant_step(),
            terrain: self.terrain.as_ref(),
        };
        build_plant(kind, &setup, &self.config.plant_settings()).map_err(|source| {
            ScenarioError::Plant {
                file: self.file.clone(),
                source,
            }
        })
    }

    /// The torque limits of a run: the scenario's `torque_limit` on every joint, else the
    /// URDF's effort limits.
    pub fn torque_limits(&self) -> Option<TorqueLimits> {
        match self.config.simulation.torque_limit {
            Some(limit) => Some(TorqueLimits {
                limits: vec![limit; self.plant_model.nu()],
                origin: "the scenario's torque_limit".to_string(),
            }),
            None => effort_limits(&self.plant_model),
        }
    }

    /// How the loop runs this scenario on the plant `kind`.
    pub fn run_config(&self, kind: PlantKind, progress: bool) -> RunConfig {
        let mut config = RunConfig::new(
            &self.config.name,
            &self.plant_model,
            self.timing,
            self.config.simulation.duration,
        );
        let sim = &self.config.simulation;
        config.log_every = sim
            .log_period
            .map_or(1, |p| (p / sim.control_period).round().max(1.0) as usize);
        config.torque_limits = self.torque_limits();
        config.plant_label = self.plant_label(kind);
        config.plant_settings = Some(self.config.plant_settings().of(kind));
        config.actuators = self.actuators.clone();
        config.sensors = self.config.sensors.clone();
        config.terrain = self.config.terrain.clone();
        config.progress = progress;
        config.scenario_file = Some(
            std::fs::canonicalize(&self.file)
                .map_or_else(|_| self.file.clone(), |p| p.display().to_string()),
        );
        let absolute = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
        config.robot = Some(RobotSource {
            urdf: absolute(&self.robot.urdf),
            roles: self.robot.roles.clone(),
        });
        config.provenance = Some(std::sync::Arc::new(self.description.provenance.clone()));
        config.allow_large = self.allow_large;
        config.manifest = Some(self.manifest(kind));
        config.observer = self.observer.clone();
        config.monitor = super::monitor::MonitorConfig {
            // With a [terrain] table the planar plants check their traction and supports on it.
            terrain: self.terrain.clone(),
            on_violation: sim.on_model_violation,
            links: super::monitor::LinkGeometry::of(&self.description, &self.plant_model),
        };
        config
    }

    /// The manifest of a run of this scenario on `kind` (docs/reproducibility.md).
    pub fn manifest(&self, kind: PlantKind) -> super::Manifest {
        let mut seeds = std::collections::BTreeMap::new();
        if let Some(sensors) = &self.config.sensors {
            seeds.insert("sensors".to_string(), sensors.seed);
        }
        let generated = (self.config.terrain.as_ref())
            .and_then(|t| t.heightfield.as_ref())
            .and_then(|h| h.generate.as_ref());
        if let Some(rough) = generated {
            seeds.insert("terrain".to_string(), rough.seed);
        }
        super::Manifest::new(
            self.origin.clone(),
            &self.description.provenance.urdf,
            seeds,
            kind,
        )
    }

    /// Runs the scenario's controller on the plant `kind`. The run itself never fails: a run
    /// that stops early keeps its log and says why in `summary.failure`.
    pub fn run(&self, kind: PlantKind, progress: bool) -> Result<RunOutcome, ScenarioError> {
        let mut controller = self.controller()?;
        let mut plant = self.plant(kind)?;
        Ok(run(
            plant.as_mut(),
            controller.as_mut(),
            &self.config.trajectory,
            &self.run_config(kind, progress),
        ))
    }

    /// [`Scenario::run`] keeping no log, only the summary of every control step (what a sweep
    /// needs): nothing is formatted, stored or written per step.
    pub fn run_summary(&self, kind: PlantKind) -> Result<RunOutcome, ScenarioError> {
        let mut controller = self.controller()?;
        let mut plant = self.plant(kind)?;
        let mut config = self.run_config(kind, false);
        config.summary_only = true;
        Ok(run(
            plant.as_mut(),
            controller.as_mut(),
            &self.config.trajectory,
            &config,
        ))
    }

    /// [`Scenario::run`] with the log streamed into `dir/log.csv` as it is made (the outcome's
    /// log holds its columns only): memory stays flat however long the run.
    pub fn run_into(
        &self,
        kind: PlantKind,
        progress: bool,
        dir: &Path,
    ) -> Result<RunOutcome, ScenarioError> {
        std::fs::create_dir_all(dir).map_err(|e| {
            crate::log::FileError::new(dir, format!("cannot create the output folder: {e}"))
        })?;
        let mut controller = self.controller()?;
        let mut plant = self.plant(kind)?;
        let mut config = self.run_config(kind, progress);
        config.stream = Some(dir.join("log.csv"));
        if self.config.simulation.parquet {
            config.parquet_stream = Some(dir.join(crate::log::parquet::LOG_PARQUET));
        }
        Ok(run(
            plant.as_mut(),
            controller.as_mut(),
            &self.config.trajectory,
            &config,
        ))
    }

    /// Replays the torques of `log` (its `t` and `tau_<joint>` columns; `log_file` names it)
    /// open loop on the plant `kind` from the scenario's initial state, for `duration` seconds
    /// (at most the log's length). The scenario's controller is not built.
    pub fn replay(
        &self,
        log: &Log,
        log_file: &str,
        kind: PlantKind,
        duration: f64,
    ) -> Result<RunOutcome, ScenarioError> {
        let mut plant = self.plant(kind)?;
        // A joint whose drivetrain takes rates or positions replays its recorded commands.
        let interfaces: Vec<_> = (plant.reduced_names().iter())
            .map(|name| {
                (self.actuators.iter())
                    .find(|a| &a.joint == name)
                    .map_or(crate::drivetrain::CommandInterface::Effort, |a| {
                        a.actuator.interface
                    })
            })
            .collect();
        let mut controller =
            Replay::from_log_with(log, plant.reduced_names(), &interfaces, log_file)
                .map_err(ScenarioError::Log)?;
        let last = log
            .column("t")
            .and_then(|t| t.last().copied())
            .unwrap_or(0.0);
        let mut config = self.run_config(kind, false);
        config.name = format!("{} (replay)", self.config.name);
        config.duration = duration.min(last);
        config.torque_limits = None;
        Ok(run(
            plant.as_mut(),
            &mut controller,
            &self.config.trajectory,
            &config,
        ))
    }
}

/// `[simulation]` checked: positive times, a control period that is a whole number of plant
/// steps and no longer than the run, within the step budget, a whole log period, a positive
/// torque limit. Returns the timing.
fn check_simulation(s: &SimulationConfig) -> Result<Timing, String> {
    for (key, value) in [
        ("duration", s.duration),
        ("control_period", s.control_period),
        ("plant_step", s.plant_step),
    ] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(format!(
                "[simulation] {key} = {value}: give a positive time in seconds"
            ));
        }
    }
    let timing = Timing::from_periods(s.control_period, s.plant_step)
        .map_err(|e| format!("[simulation] {e}"))?;
    if s.control_period > s.duration * (1.0 + 1e-9) {
        return Err(format!(
            "[simulation] control_period = {} s is longer than duration = {} s: the run would \
             have no control step; give a duration of at least one control period",
            s.control_period, s.duration
        ));
    }
    if crate::safety::budget::control_steps(s.duration, s.control_period).is_none() {
        return Err(format!(
            "[simulation] duration = {} s at control_period = {} s is {:.3e} control steps, \
             over the limit of {:.0e} a run may take (docs/cli.md, Limits): shorten the \
             duration or lengthen the control period",
            s.duration,
            s.control_period,
            s.duration / s.control_period,
            crate::safety::budget::MAX_CONTROL_STEPS as f64
        ));
    }
    if let Some(log_period) = s.log_period {
        let ratio = log_period / s.control_period;
        if !(log_period > 0.0 && log_period.is_finite())
            || (ratio - ratio.round()).abs() > 1e-6
            || ratio.round() < 1.0
        {
            return Err(format!(
                "[simulation] log_period = {log_period} s is not a whole multiple of \
                 control_period = {} s",
                s.control_period
            ));
        }
    }
    if let Some(limit) = s.torque_limit {
        if limit.is_nan() || limit <= 0.0 {
            return Err(format!(
                "[simulation] torque_limit = {limit}: give a positive torque in N m"
            ));
        }
    }
    Ok(timing)
}

/// The plant's description and where it came from, the plant's model and the controller's
/// nominal one (the same joints, masses and lengths that may differ).
fn load_models(
    config: &ScenarioFile,
    file: &str,
    dir: &Path,
    roles: &RoleOverrides,
) -> Result<(Description, RobotSource, Model, Model), ScenarioError> {
    let mut named = config.robot.roles.overrides(&RoleOrigin::Table {
        file: file.to_string(),
        table: "robot.roles".into(),
    });
    named.merge_from(roles);
    let load = |p: &PathBuf| {
        Description::from_urdf_file_with(dir.join(p), &named).map_err(|source| {
            ScenarioError::Robot {
                file: file.to_string(),
                source,
            }
        })
    };
    let description = load(&config.robot.urdf)?;
    let robot = RobotSource {
        urdf: dir.join(&config.robot.urdf),
        roles: named.clone(),
    };
    let plant_model = Model::with_gravity(&description, config.robot.gravity);
    let controller_model = match &config.robot.controller_urdf {
        Some(p) => Model::with_gravity(&load(p)?, config.robot.gravity),
        None => plant_model.clone(),
    };
    if controller_model.coordinate_names != plant_model.coordinate_names
        || controller_model.reduced_names != plant_model.reduced_names
    {
        return Err(ScenarioError::Invalid {
            file: file.to_string(),
            message: format!(
                "[robot] controller_urdf must describe the same joints as urdf (the controller's \
                 model may differ in masses and lengths only): coordinates {} against {}",
                controller_model.coordinate_names.join(", "),
                plant_model.coordinate_names.join(", ")
            ),
        });
    }
    Ok((description, robot, plant_model, controller_model))
}

/// `[initial]`: the coordinates `q0` (the base pose, the named joints, mimic joints following)
/// and the reduced rates `nu0`.
fn initial_state(
    initial: &InitialConfig,
    model: &Model,
) -> Result<(DVector<f64>, DVector<f64>), String> {
    let mut q0 = model.neutral();
    let base = initial.base;
    if base.iter().any(|b| !b.is_finite()) {
        return Err("[initial] base has a value that is not finite".to_string());
    }
    q0[0] = base[0];
    q0[1] = base[1];
    q0[2] = base[2];
    for (name, &value) in &initial.joints {
        let Some(c) = model.coordinate_index(name).filter(|&c| c >= FIRST_JOINT) else {
            return Err(format!(
                "[initial] joints names '{name}', which is not a movable joint of the robot{}",
                closest(name, &model.coordinate_names[FIRST_JOINT..])
            ));
        };
        if !value.is_finite() {
            return Err(format!("[initial] joints.{name} = {value} is not finite"));
        }
        q0[c] = value;
    }
    model.apply_mimic(&mut q0);
    let mut nu0 = DVector::zeros(model.nu());
    for (name, &value) in &initial.rates {
        let Some(k) = model.reduced_names.iter().position(|n| n == name) else {
            return Err(format!(
                "[initial] rates names '{name}', which is not a reduced coordinate ({}){}",
                model.reduced_names.join(", "),
                closest(name, &model.reduced_names)
            ));
        };
        nu0[k] = value;
    }
    Ok((q0, nu0))
}

/// `[trajectory]` made ready: waypoints in increasing time, its CSV path read, a relative
/// path's origin at the end effector's start `q0`.
fn prepare_trajectory(
    trajectory: &mut Trajectory,
    dir: &Path,
    model: &Model,
    q0: &DVector<f64>,
) -> Result<(), String> {
    let times: Vec<f64> = trajectory.waypoints.iter().map(|w| w.t).collect();
    if let Some(k) = (1..times.len()).find(|&k| times[k] <= times[k - 1]) {
        return Err(format!(
            "[trajectory] waypoints: waypoint {} is at t = {}, not after waypoint {} at t = {}: \
             give the waypoints in increasing time",
            k + 1,
            times[k],
            k,
            times[k - 1]
        ));
    }
    if let Some(csv) = &trajectory.csv {
        let path = dir.join(csv);
        let samples = crate::trajectory::SampledPath::from_csv(&path)
            .map_err(|e| format!("[trajectory] csv: {e}"))?;
        trajectory.samples = Some(samples);
    }
    if trajectory.relative {
        let Some(frame) = model.end_effector else {
            return Err(
                "[trajectory] relative = true, but the robot has no end effector to be \
                 relative to: name one (the end_effector role) or give absolute positions"
                    .to_string(),
            );
        };
        let mut data = crate::model::Data::new(model);
        trajectory.origin = crate::model::frame_placement(model, &mut data, q0, frame).translation;
    }
    Ok(())
}
