//! Scenario files (TOML): robot, controller and gains, trajectory, initial state, timing.
//! Unknown or misspelt keys are rejected with the key, the file and the line.

use crate::controller::{
    ControlError, Controller, Interaction, InteractionGains, IoLinearization, IoLinearizationGains,
};
use crate::description::{Description, DescriptionError, RoleOverrides};
use crate::model::Model;
use crate::report::chapter4::{ArmParameters, PARAMETER_COUNT};
use crate::trajectory::Trajectory;
use nalgebra::{DVector, Vector2, Vector3};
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
}

fn default_blend() -> f64 {
    1.0
}

fn standard_gravity() -> f64 {
    crate::model::STANDARD_GRAVITY
}

/// `[controller]`: which controller and its gains.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerConfig {
    /// Chapter 3's input-output linearization.
    IoLinearization {
        /// K1 (diagonal).
        k1: [f64; 3],
        /// K2 (diagonal).
        k2: [f64; 3],
        /// Damped least-squares λ near singularities (0: stop with an error).
        #[serde(default)]
        damping: f64,
    },
    /// Chapter 4's interaction controller.
    Interaction {
        /// Platform K_p (diagonal).
        kp: [f64; 2],
        /// Platform K_d (diagonal).
        kd: [f64; 2],
        /// Λ (diagonal).
        lambda: [f64; 3],
        /// Arm K_D (diagonal).
        kd_arm: [f64; 3],
        /// Γ for the report's eight parameters.
        gamma: [f64; 8],
        /// Γ for the two axial-inertia parameters (default 0: not adapted).
        #[serde(default)]
        gamma_axial: [f64; 2],
        /// σ0 of the σ-modification.
        sigma0: f64,
        /// a0 of the σ-modification (default: 2 |a|).
        a0: Option<f64>,
        /// â(0) = estimate_scale · a.
        estimate_scale: f64,
        /// Seconds the platform holds still at the start.
        hold: f64,
        /// Seconds over which the set point moves from the hold point to below the end effector.
        #[serde(default = "default_blend")]
        blend: f64,
        /// Look-ahead distance p (default: from the optimal posture).
        look_ahead: Option<f64>,
        /// Damped least-squares λ near singular J_m (0: stop with an error).
        #[serde(default)]
        damping: f64,
    },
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
}

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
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
    /// The desired end-effector trajectory (world frame).
    pub trajectory: Trajectory,
    /// The initial state.
    pub initial: InitialConfig,
    /// Timing and limits.
    pub simulation: SimulationConfig,
    /// Contact and solver settings of the Rapier plant (defaults: `RapierSettings::default()`).
    #[serde(default)]
    pub rapier: crate::plant::RapierSettings,
}

/// A loaded, checked scenario with its models.
pub struct Scenario {
    /// The scenario file path.
    pub file: String,
    /// Its contents.
    pub config: ScenarioFile,
    /// The plant's description.
    pub description: Description,
    /// The plant's model.
    pub plant_model: Model,
    /// The controller's nominal model.
    pub controller_model: Model,
    /// Initial coordinates.
    pub q0: DVector<f64>,
    /// Initial reduced rates.
    pub nu0: DVector<f64>,
    /// Plant steps per control period.
    pub substeps: usize,
}

fn closest(name: &str, names: &[String]) -> String {
    crate::description::roles::closest(name, names.iter().map(String::as_str))
}

impl Scenario {
    /// Reads and checks a scenario file; URDF paths are relative to its folder.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            file: file.clone(),
            source,
        })?;
        let config: ScenarioFile = toml::from_str(&text).map_err(|e| ScenarioError::Parse {
            file: file.clone(),
            message: crate::description::roles::sidecar_message(&text, &e),
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_config(config, &file, dir)
    }

    /// Checks a parsed scenario; `dir` resolves relative URDF paths.
    pub fn from_config(
        config: ScenarioFile,
        file: &str,
        dir: &Path,
    ) -> Result<Self, ScenarioError> {
        let invalid = |message: String| ScenarioError::Invalid {
            file: file.to_string(),
            message,
        };
        let s = &config.simulation;
        for (key, value) in [
            ("duration", s.duration),
            ("control_period", s.control_period),
            ("plant_step", s.plant_step),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(invalid(format!(
                    "[simulation] {key} = {value}: give a positive time in seconds"
                )));
            }
        }
        let ratio = s.control_period / s.plant_step;
        let substeps = ratio.round() as usize;
        if substeps == 0 || (ratio - substeps as f64).abs() > 1e-6 {
            return Err(invalid(format!(
                "[simulation] control_period = {} s is not a whole multiple of plant_step = {} s",
                s.control_period, s.plant_step
            )));
        }
        if let Some(limit) = s.torque_limit {
            if limit.is_nan() || limit <= 0.0 {
                return Err(invalid(format!(
                    "[simulation] torque_limit = {limit}: give a positive torque in N m"
                )));
            }
        }
        if !config.trajectory.is_finite() {
            return Err(invalid(
                "[trajectory] has a value that is not a finite number".to_string(),
            ));
        }
        if !(config.robot.gravity.is_finite() && config.robot.gravity >= 0.0) {
            return Err(invalid(format!(
                "[robot] gravity = {}: give g in m/s²",
                config.robot.gravity
            )));
        }
        let load = |p: &PathBuf| {
            Description::from_urdf_file_with(dir.join(p), &RoleOverrides::default()).map_err(
                |source| ScenarioError::Robot {
                    file: file.to_string(),
                    source,
                },
            )
        };
        let description = load(&config.robot.urdf)?;
        let plant_model = Model::with_gravity(&description, config.robot.gravity);
        let controller_model = match &config.robot.controller_urdf {
            Some(p) => Model::with_gravity(&load(p)?, config.robot.gravity),
            None => plant_model.clone(),
        };
        if controller_model.coordinate_names != plant_model.coordinate_names
            || controller_model.reduced_names != plant_model.reduced_names
        {
            return Err(invalid(format!(
                "[robot] controller_urdf must describe the same joints as urdf (the controller's \
                 model may differ in masses and lengths only): coordinates {} against {}",
                controller_model.coordinate_names.join(", "),
                plant_model.coordinate_names.join(", ")
            )));
        }
        let mut q0 = plant_model.neutral();
        let base = config.initial.base;
        if base.iter().any(|b| !b.is_finite()) {
            return Err(invalid(
                "[initial] base has a value that is not finite".to_string(),
            ));
        }
        q0[0] = base[0];
        q0[1] = base[1];
        q0[2] = base[2];
        for (name, &value) in &config.initial.joints {
            let Some(c) = plant_model.coordinate_index(name).filter(|&c| c >= 3) else {
                return Err(invalid(format!(
                    "[initial] joints names '{name}', which is not a movable joint of the robot{}",
                    closest(name, &plant_model.coordinate_names[3..])
                )));
            };
            if !value.is_finite() {
                return Err(invalid(format!(
                    "[initial] joints.{name} = {value} is not finite"
                )));
            }
            q0[c] = value;
        }
        // Mimic joints follow their masters.
        for (i, m) in plant_model.reduced_map.iter().enumerate() {
            if m.column != usize::MAX && (m.factor != 1.0 || m.offset != 0.0) {
                let master = plant_model.reduced_coordinates[m.column];
                q0[i + 3] = m.factor * q0[master] + m.offset;
            }
        }
        let mut nu0 = DVector::zeros(plant_model.nu());
        for (name, &value) in &config.initial.rates {
            let Some(k) = plant_model.reduced_names.iter().position(|n| n == name) else {
                return Err(invalid(format!(
                    "[initial] rates names '{name}', which is not a reduced coordinate ({}){}",
                    plant_model.reduced_names.join(", "),
                    closest(name, &plant_model.reduced_names)
                )));
            };
            nu0[k] = value;
        }
        let scenario = Self {
            file: file.to_string(),
            config,
            description,
            plant_model,
            controller_model,
            q0,
            nu0,
            substeps,
        };
        // Build the controller once now, so that a controller that does not fit fails at load.
        scenario.controller()?;
        Ok(scenario)
    }

    /// Names of the arm joints.
    pub fn arm_names(&self) -> Vec<String> {
        let m = &self.plant_model;
        m.arm
            .iter()
            .map(|&c| m.coordinate_names[c].clone())
            .collect()
    }

    /// A fresh controller with its nominal model.
    pub fn controller(&self) -> Result<Box<dyn Controller>, ScenarioError> {
        let model = self.controller_model.clone();
        let wrap = |source| ScenarioError::Controller {
            file: self.file.clone(),
            source,
        };
        Ok(match &self.config.controller {
            ControllerConfig::IoLinearization { k1, k2, damping } => Box::new(
                IoLinearization::new(
                    model,
                    IoLinearizationGains {
                        k1: Vector3::from(*k1),
                        k2: Vector3::from(*k2),
                        damping: *damping,
                    },
                )
                .map_err(wrap)?,
            ),
            ControllerConfig::Interaction {
                kp,
                kd,
                lambda,
                kd_arm,
                gamma,
                gamma_axial,
                sigma0,
                a0,
                estimate_scale,
                hold,
                blend,
                look_ahead,
                damping,
            } => {
                let mut g = [0.0; PARAMETER_COUNT];
                g[..8].copy_from_slice(gamma);
                g[8..].copy_from_slice(gamma_axial);
                Box::new(
                    Interaction::new(
                        model,
                        InteractionGains {
                            kp: Vector2::from(*kp),
                            kd: Vector2::from(*kd),
                            lambda: Vector3::from(*lambda),
                            kd_arm: Vector3::from(*kd_arm),
                            gamma: ArmParameters::from_column_slice(&g),
                            sigma0: *sigma0,
                            a0: *a0,
                            estimate_scale: *estimate_scale,
                            hold: *hold,
                            blend: *blend,
                            look_ahead: *look_ahead,
                            damping: *damping,
                        },
                    )
                    .map_err(wrap)?,
                )
            }
        })
    }
}
