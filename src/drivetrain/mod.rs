//! What drives each joint between the controller's command and the joint: a scenario's
//! `[actuators]` table (docs/scenarios.md, "Actuators"; docs/drivetrains.md for the models).
//!
//! - **The gearbox**: a joint driven through a gear of ratio `N` by a rotor of inertia
//!   `J_rotor` sees the rotor's inertia reflected through the gear, `N² J_rotor`, on its own
//!   coordinate (the rotor turns `N` times as fast, so its kinetic energy is
//!   `½ J_rotor (N q')² = ½ (N² J_rotor) q'²`), and the gear's own Coulomb friction and viscous
//!   damping at the output add to the joint's `<dynamics>`. The reflected inertia enters the
//!   model's armature ([`Model::armature`], on the mass matrix's diagonal: CRBA and RNEA), so
//!   every plant and, unless `nominal_rotor_inertia = false`, the controllers' nominal model
//!   carry it; the gear's friction and damping are integrated as every joint's are
//!   (`plant::JointResistance`, Rapier's implicit damping and friction motor).
//! - **The DC motor** behind the gear ([`DcMotor`], `motor.rs`): torque constant `K_t`, winding
//!   resistance `R`, supply voltage `V_s` and current limit, giving the torque–speed line
//!   `τ = η N K_t (V − K_t N q') / R`; the gear's efficiency `η` when the motor drives the joint
//!   and its back-drive efficiency when the joint drives the motor.
//! - **The command interface** ([`CommandInterface`]) and the **motor driver's loop**
//!   (`driver.rs`): effort (current control), velocity (a PI) or position (a PID), as
//!   ros2_control names them; [`Drivetrain`] (`drive.rs`) runs them at every plant step and
//!   gives each plant a joint torque and an implicit damping (the back-EMF's, the loop's rate
//!   gain), so that a stiff small gearmotor is stable at any step.
//!
//! ```toml
//! [actuators]
//! nominal_rotor_inertia = true   # the controllers' model knows the rotors (default)
//! sustained_saturation = 0.5     # s at a current or voltage limit that is a model violation
//! [actuators.wheels]             # a role (`wheels`, `arm`) or a joint's name
//! gear_ratio = 258.5             # default: the URDF <transmission>'s <mechanicalReduction>
//! rotor_inertia = 1.0e-7         # kg m², at the motor
//! friction = 0.05                # N m at the joint (default 0)
//! damping = 0.0                  # N m s/rad at the joint (default 0)
//! efficiency = 0.9               # the gear's, driving (default 1)
//! interface = "velocity"         # "effort" (default), "velocity" or "position"
//! [actuators.wheels.motor]
//! torque_constant = 0.0107       # N m/A at the motor (the back-EMF constant, V s/rad)
//! resistance = 8.3               # Ω
//! supply_voltage = 12.0          # V
//! current_limit = 1.4            # A (default: the URDF effort limit's current)
//! [actuators.wheels.driver]
//! bandwidth = 20.0               # Hz: the default gains' (or give kp, ki, kd)
//! ```

mod drive;
mod driver;
mod motor;

pub use drive::{Drivetrain, JointSaturation, Saturation, SustainedSaturation};
pub use driver::{DriverGains, DEFAULT_BANDWIDTH};
pub use motor::DcMotor;

use crate::description::Description;
use crate::model::Model;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What a joint's controller commands through its drivetrain (ros2_control's command
/// interfaces).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CommandInterface {
    /// A joint torque (or force), N m or N: through the motor's current control.
    #[default]
    Effort,
    /// A joint rate, rad/s or m/s: the driver's PI on the rate.
    Velocity,
    /// A joint position, rad or m: the driver's PID on the position.
    Position,
}

impl std::fmt::Display for CommandInterface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl CommandInterface {
    /// The name a scenario gives it.
    pub fn name(self) -> &'static str {
        match self {
            CommandInterface::Effort => "effort",
            CommandInterface::Velocity => "velocity",
            CommandInterface::Position => "position",
        }
    }
}

/// What drives a joint (one entry of `[actuators]`): a gear, and behind it an ideal torque
/// source or a DC motor, commanded through an interface.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    /// Gear ratio `N`: rotor turns per joint turn (> 0); left out, the `<mechanicalReduction>`
    /// of the URDF `<transmission>` that drives the joint, else 1 when nothing needs it (no
    /// rotor and no motor). As applied (the summary's), always given.
    #[serde(default)]
    pub gear_ratio: Option<f64>,
    /// The rotor's inertia about its axis, at the motor, kg m² (≥ 0); reflected as `N² J`.
    #[serde(default)]
    pub rotor_inertia: f64,
    /// The gear's Coulomb friction at the joint, N m or N (≥ 0).
    #[serde(default)]
    pub friction: f64,
    /// The gear's viscous damping at the joint, N m s/rad or N s/m (≥ 0).
    #[serde(default)]
    pub damping: f64,
    /// The gear's efficiency when the motor drives the joint, `τ_joint = η N τ_motor`
    /// (0 < η ≤ 1, default 1).
    #[serde(default)]
    pub efficiency: Option<f64>,
    /// The gear's efficiency when the joint drives the motor (braking, back-driven),
    /// `N τ_motor = η_b τ_joint` (0 < η_b ≤ 1; default: `efficiency`).
    #[serde(default)]
    pub backdrive_efficiency: Option<f64>,
    /// What the controller commands (default effort).
    #[serde(default)]
    pub interface: CommandInterface,
    /// The DC motor behind the gear (none: an ideal torque source, bounded by the URDF's
    /// effort limit when a velocity or position loop drives it).
    #[serde(default)]
    pub motor: Option<DcMotor>,
    /// The driver's loop gains for a velocity or position interface (default: derived from the
    /// joint's inertia at the start and [`DEFAULT_BANDWIDTH`]).
    #[serde(default)]
    pub driver: Option<DriverGains>,
    /// The joint's rate limit, rad/s or m/s: a velocity command is clamped to it and a rate
    /// beyond it is a saturation event. As applied, the URDF's `<limit velocity>` when not
    /// given (infinite: none).
    #[serde(default, with = "crate::log::extended::option")]
    pub velocity_limit: Option<f64>,
}

impl Actuator {
    /// The rotor's inertia reflected to the joint, `N² J_rotor`.
    pub fn reflected_inertia(&self) -> f64 {
        let n = self.gear_ratio.unwrap_or(0.0);
        n * n * self.rotor_inertia
    }

    /// The gear's efficiency driving, `η` (1 unless given).
    pub fn efficiency(&self) -> f64 {
        self.efficiency.unwrap_or(1.0)
    }

    /// The gear's efficiency back-driven, `η_b` (the driving one unless given).
    pub fn backdrive_efficiency(&self) -> f64 {
        self.backdrive_efficiency.unwrap_or(self.efficiency())
    }

    /// Whether the entry changes how the command reaches the joint (a motor or a loop): then a
    /// [`Drivetrain`] runs it at every plant step; a gearbox alone changes only the model.
    pub fn drives(&self) -> bool {
        self.motor.is_some() || self.interface != CommandInterface::Effort
    }

    /// The largest joint torque the drivetrain can give at rest, N m or N: the motor's current
    /// limit (or its stall current `V_s / R`, whichever is smaller) through the gear, `η N K_t
    /// i`; infinite without a motor.
    pub fn peak_torque(&self) -> f64 {
        match &self.motor {
            Some(m) => {
                let stall = m.supply_voltage / m.resistance;
                let current = m.current_limit.map_or(stall, |i| i.min(stall));
                self.efficiency() * self.gear_ratio.unwrap_or(1.0) * m.torque_constant * current
            }
            None => f64::INFINITY,
        }
    }
}

/// A scenario's `[actuators]` table: an actuator per joint or role.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct ActuatorsConfig {
    /// Whether the controllers' nominal model carries the rotors' reflected inertia (default
    /// true: a controller knows its motors, as a real robot's does from its data sheets).
    #[serde(default = "default_true")]
    pub nominal_rotor_inertia: bool,
    /// How long, s, a joint may stay at its current or voltage limit before that is a model
    /// violation (`[simulation] on_model_violation` says whether it stops the run; default
    /// 0.5 s, `inf`: never).
    #[serde(default = "default_sustained", with = "crate::log::extended")]
    pub sustained_saturation: f64,
    /// The actuators, by joint name or role (`wheels`: both driven wheels; `arm`: every arm
    /// joint); a joint's own entry wins over its role's.
    #[serde(flatten)]
    pub actuators: BTreeMap<String, Actuator>,
}

impl Default for ActuatorsConfig {
    fn default() -> Self {
        Self {
            nominal_rotor_inertia: true,
            sustained_saturation: default_sustained(),
            actuators: BTreeMap::new(),
        }
    }
}

fn default_true() -> bool {
    true
}

/// How long a joint may stay at a current or voltage limit before that counts, by default, s.
pub const DEFAULT_SUSTAINED_SATURATION: f64 = 0.5;

fn default_sustained() -> f64 {
    DEFAULT_SUSTAINED_SATURATION
}

/// One joint's actuator as applied: what the summary records.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct AppliedActuator {
    /// The joint.
    pub joint: String,
    /// The `[actuators]` entry it came from (the joint's name or a role).
    pub from: String,
    /// Where its gear ratio came from.
    pub gear_ratio_from: GearRatioSource,
    /// The actuator, with every default filled in (the gear ratio, the motor's current limit,
    /// the driver's gains, the velocity limit).
    pub actuator: Actuator,
    /// `N² J_rotor` on the joint's coordinate, kg m² or kg.
    pub reflected_inertia: f64,
    /// Where the motor's current limit came from, if there is a motor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_limit_from: Option<LimitSource>,
    /// How long a saturation may last before it is a model violation, s (the table's).
    #[serde(default = "default_sustained", with = "crate::log::extended")]
    pub sustained_saturation: f64,
}

/// Where a gear ratio came from (the summary's `gear_ratio_from`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum GearRatioSource {
    /// The scenario's `[actuators]` entry gave it.
    Scenario,
    /// The `<mechanicalReduction>` of the URDF `<transmission>` that drives the joint.
    UrdfTransmission,
    /// Nothing gave one and nothing needs one (no rotor, no motor): 1.
    Direct,
}

/// Where a motor's limit came from.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum LimitSource {
    /// The scenario gave it.
    Scenario,
    /// The URDF's `<limit effort>` through the gear, `effort / (η N K_t)`.
    UrdfEffort,
    /// Neither: the motor's stall current `V_s / R` bounds it.
    Stall,
}

/// An `[actuators]` entry that cannot be applied.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ActuatorError {
    /// The key is neither a joint of the robot nor a role.
    #[error("[actuators.{key}]: no joint or role of that name{tail}")]
    UnknownJoint {
        /// The key.
        key: String,
        /// The closest joint, if any, and what to give ([`Model::joints_named`]).
        tail: String,
    },
    /// A value out of its range.
    #[error("[actuators.{key}] {field} = {value}: {fix}")]
    Invalid {
        /// The key.
        key: String,
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What to give.
        fix: &'static str,
    },
    /// A role with no joint in this robot.
    #[error("[actuators.{key}]: this robot has no {key} joint to drive; remove the entry")]
    EmptyRole {
        /// The role.
        key: String,
    },
    /// No gear ratio in the entry and no `<transmission>` for the joint, where one is needed.
    #[error(
        "[actuators.{key}]: no gear_ratio, and the URDF has no <transmission> with a \
         <mechanicalReduction> for joint '{joint}'; give gear_ratio"
    )]
    NoGearRatio {
        /// The key.
        key: String,
        /// The joint.
        joint: String,
    },
    /// A position interface on a joint that has no position to hold (a wheel is continuous,
    /// which is fine; a mimic follower is not driven).
    #[error(
        "[actuators.{key}]: joint '{joint}' is not a reduced coordinate (a mimic follower \
         moves with its leader): drive its leader instead"
    )]
    NotDriven {
        /// The key.
        key: String,
        /// The joint.
        joint: String,
    },
}

impl ActuatorsConfig {
    /// The table's own settings (every other key is a joint's or a role's actuator).
    pub const SETTINGS: [&'static str; 2] = ["nominal_rotor_inertia", "sustained_saturation"];

    /// Whether the table gives no actuator (then nothing changes, bit for bit).
    pub fn is_empty(&self) -> bool {
        self.actuators.is_empty()
    }

    /// Checks every entry against `model` and returns the actuator of each joint it drives, in
    /// coordinate order, every default filled in from `description` (a missing `gear_ratio`
    /// from its `<transmission>`, a motor's current limit from its `<limit effort>`, the
    /// velocity limit from its `<limit velocity>`). The drivers' default gains need the
    /// joint's inertia: [`resolve_driver_gains`] fills them once the start is known.
    pub fn resolve(
        &self,
        model: &Model,
        description: &Description,
    ) -> Result<Vec<(usize, AppliedActuator)>, ActuatorError> {
        if self.sustained_saturation.is_nan() || self.sustained_saturation <= 0.0 {
            return Err(ActuatorError::Invalid {
                key: "sustained_saturation".into(),
                field: "sustained_saturation",
                value: self.sustained_saturation,
                fix: "give a duration in seconds > 0 (inf: never a violation)",
            });
        }
        let mut by_coordinate: BTreeMap<usize, (bool, String, Actuator)> = BTreeMap::new();
        for (key, actuator) in &self.actuators {
            check(key, actuator)?;
            let (coordinates, own) =
                model
                    .joints_named(key)
                    .map_err(|tail| ActuatorError::UnknownJoint {
                        key: key.clone(),
                        tail,
                    })?;
            if coordinates.is_empty() {
                return Err(ActuatorError::EmptyRole { key: key.clone() });
            }
            for c in coordinates {
                let replaces = match by_coordinate.get(&c) {
                    Some((was_own, _, _)) => own && !was_own,
                    None => true,
                };
                if replaces {
                    by_coordinate.insert(c, (own, key.clone(), actuator.clone()));
                }
            }
        }
        by_coordinate
            .into_iter()
            .map(|(c, (_, from, actuator))| {
                self.applied(model, description, c, from, actuator)
                    .map(|a| (c, a))
            })
            .collect()
    }

    /// One joint's actuator with its defaults filled in.
    fn applied(
        &self,
        model: &Model,
        description: &Description,
        c: usize,
        from: String,
        mut actuator: Actuator,
    ) -> Result<AppliedActuator, ActuatorError> {
        let joint = model.coordinate_names[c].clone();
        if actuator.drives() && !model.reduced_coordinates.contains(&c) {
            return Err(ActuatorError::NotDriven { key: from, joint });
        }
        let needs_ratio = actuator.rotor_inertia > 0.0 || actuator.motor.is_some();
        let gear_ratio_from = match actuator.gear_ratio {
            Some(_) => GearRatioSource::Scenario,
            None => match description.transmissions.get(&joint).copied() {
                Some(n) => {
                    actuator.gear_ratio = Some(n);
                    GearRatioSource::UrdfTransmission
                }
                None if !needs_ratio => {
                    actuator.gear_ratio = Some(1.0);
                    GearRatioSource::Direct
                }
                None => return Err(ActuatorError::NoGearRatio { key: from, joint }),
            },
        };
        let urdf_joint = description.joints.iter().find(|j| j.name == joint);
        if actuator.velocity_limit.is_none() {
            actuator.velocity_limit = Some(urdf_joint.map_or(f64::INFINITY, |j| j.velocity_limit));
        }
        let n = actuator.gear_ratio.unwrap_or(1.0);
        let eta = actuator.efficiency();
        let current_limit_from = actuator.motor.as_mut().map(|motor| {
            if motor.current_limit.is_some() {
                return LimitSource::Scenario;
            }
            let effort = model.effort_limits[c];
            if effort.is_finite() {
                motor.current_limit = Some(effort / (eta * n * motor.torque_constant));
                LimitSource::UrdfEffort
            } else {
                LimitSource::Stall
            }
        });
        let reflected_inertia = actuator.reflected_inertia();
        Ok(AppliedActuator {
            joint,
            from,
            gear_ratio_from,
            actuator,
            reflected_inertia,
            current_limit_from,
            sustained_saturation: self.sustained_saturation,
        })
    }
}

fn check(key: &str, a: &Actuator) -> Result<(), ActuatorError> {
    let bad = |field, value: f64, fix| {
        Err(ActuatorError::Invalid {
            key: key.to_string(),
            field,
            value,
            fix,
        })
    };
    if let Some(n) = a.gear_ratio {
        if !(n.is_finite() && n > 0.0) {
            return bad(
                "gear_ratio",
                n,
                "give the rotor's turns per joint turn, > 0",
            );
        }
    }
    for (field, value) in [
        ("rotor_inertia", a.rotor_inertia),
        ("friction", a.friction),
        ("damping", a.damping),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return bad(field, value, "give a finite value ≥ 0");
        }
    }
    for (field, value) in [
        ("efficiency", a.efficiency),
        ("backdrive_efficiency", a.backdrive_efficiency),
    ] {
        if let Some(e) = value {
            if !(e > 0.0 && e <= 1.0) {
                return bad(field, e, "give a fraction in (0, 1]");
            }
        }
    }
    if let Some(v) = a.velocity_limit {
        if v.is_nan() || v <= 0.0 {
            return bad("velocity_limit", v, "give a rate > 0 (inf: none)");
        }
    }
    if let Some(motor) = &a.motor {
        motor
            .check()
            .map_err(|(field, value, fix)| ActuatorError::Invalid {
                key: format!("{key}.motor"),
                field,
                value,
                fix,
            })?;
    }
    if let Some(driver) = &a.driver {
        driver
            .check()
            .map_err(|(field, value, fix)| ActuatorError::Invalid {
                key: format!("{key}.driver"),
                field,
                value,
                fix,
            })?;
    }
    Ok(())
}

/// Applies `actuators` (from [`ActuatorsConfig::resolve`]) to `model`: each joint's armature
/// gains its rotor's reflected inertia and its friction and damping the gear's; a motor's peak
/// joint torque ([`Actuator::peak_torque`]) becomes the joint's effort limit where it is
/// smaller (the controllers derive their limits from it). With `rotor_inertia = false` not the
/// armature (a nominal model that does not know the rotors).
pub fn apply(model: &mut Model, actuators: &[(usize, AppliedActuator)], rotor_inertia: bool) {
    for (c, applied) in actuators {
        let a = &applied.actuator;
        if rotor_inertia && applied.reflected_inertia > 0.0 {
            model.armature[*c] += applied.reflected_inertia;
        }
        if a.friction > 0.0 {
            model.joint_friction[*c] += a.friction;
        }
        if a.damping > 0.0 {
            model.joint_damping[*c] += a.damping;
        }
        let peak = a.peak_torque();
        if peak < model.effort_limits[*c] {
            model.effort_limits[*c] = peak;
        }
    }
}

/// Fills the default gains of every velocity or position driver in `actuators` from the
/// joint's inertia in `model` at `q` (the diagonal of the reduced mass matrix, with the
/// armature): [`DriverGains::derived`].
pub fn resolve_driver_gains(
    actuators: &mut [(usize, AppliedActuator)],
    model: &Model,
    q: &nalgebra::DVector<f64>,
) {
    if !actuators
        .iter()
        .any(|(_, a)| a.actuator.interface != CommandInterface::Effort)
    {
        return;
    }
    let inertia = reduced_inertia(model, q);
    for (c, applied) in actuators.iter_mut() {
        let a = &mut applied.actuator;
        if a.interface == CommandInterface::Effort {
            continue;
        }
        let Some(j) = model.reduced_coordinates.iter().position(|r| r == c) else {
            continue;
        };
        let given = a.driver.clone().unwrap_or_default();
        a.driver = Some(given.derived(a.interface, inertia[j]));
    }
}

/// The diagonal of the reduced mass matrix `M_ν(q)` (each reduced coordinate's inertia with
/// the others held), kg m² or kg.
pub fn reduced_inertia(model: &Model, q: &nalgebra::DVector<f64>) -> Vec<f64> {
    let mut data = crate::model::Data::new(model);
    let mut reduced = crate::nonholonomic::ReducedData::new(model);
    let nu = nalgebra::DVector::zeros(model.nu());
    crate::nonholonomic::reduced_dynamics(model, &mut data, &mut reduced, q, &nu);
    (0..model.nu())
        .map(|j| reduced.mass_matrix[(j, j)])
        .collect()
}
