//! The drivetrain of a run: each driven joint's driver loop and motor, evaluated at every
//! plant step between the controller's commands and the plant (docs/drivetrains.md).
//!
//! Each plant step the drive of joint `j` is a joint torque `τ_j = a_j − b_j q'_j⁺`: `a_j` set
//! as the joint's torque, `b_j` as an extra damping that the plant integrates implicitly (its
//! `set_drive_damping`), both decided at the step's start rate. A reduced coordinate without a
//! driving actuator passes its command through as the torque, bit for bit.

use super::driver::DriverLoop;
use super::motor::{DcMotor, Gear, MotorDrive, CURRENT, VOLTAGE};
use super::{AppliedActuator, CommandInterface};
use crate::log::{DriveQuantity, RowSink, SchemaBuilder, SignalId, SignalKind};
use crate::model::Model;
use crate::sensing::Sensed;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// Which limits a joint's drive is at (the log's `saturation_<joint>` bits).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Saturation(pub u8);

impl Saturation {
    /// At the current limit (or, without a motor, the effort limit).
    pub const CURRENT: u8 = CURRENT;
    /// At the supply voltage (on the torque–speed line).
    pub const VOLTAGE: u8 = VOLTAGE;
    /// At the velocity limit (a command clamped to it, or the rate beyond it).
    pub const VELOCITY: u8 = 4;

    /// The limit's name for messages: `current`, `voltage`, `velocity`.
    pub fn names(self) -> Vec<&'static str> {
        [
            (Self::CURRENT, "current"),
            (Self::VOLTAGE, "voltage"),
            (Self::VELOCITY, "velocity"),
        ]
        .into_iter()
        .filter(|(bit, _)| self.0 & bit != 0)
        .map(|(_, name)| name)
        .collect()
    }
}

/// How long one joint's drive was at each limit over a run (the summary's `saturation`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointSaturation {
    /// The joint.
    pub joint: String,
    /// Time at the current (or effort) limit, s.
    pub current: f64,
    /// Time at the supply voltage, s.
    pub voltage: f64,
    /// Time at the velocity limit, s.
    pub velocity: f64,
    /// When the drive first reached a limit, s.
    pub first: Option<f64>,
    /// The longest stretch at the current or voltage limit, s.
    pub longest: f64,
}

/// A sustained saturation: a joint at its current or voltage limit longer than allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct SustainedSaturation<'a> {
    /// The joint.
    pub joint: &'a str,
    /// The limits it is at.
    pub limits: Saturation,
    /// Since when, s.
    pub since: f64,
    /// The duration allowed, s.
    pub allowed: f64,
}

#[derive(Clone, Debug)]
struct DrivenJoint {
    reduced: usize,
    coordinate: usize,
    name: String,
    interface: CommandInterface,
    gear: Gear,
    motor: Option<DcMotor>,
    /// Without a motor, the bound of the loop's torque (the URDF effort limit).
    effort_limit: f64,
    velocity_limit: f64,
    driver: Option<DriverLoop>,
    sustained: f64,
    drive: MotorDrive,
    /// The joint torque at the step's start rate.
    torque: f64,
    /// The winding's current where its inductance matters at the step (its state), A.
    winding: f64,
    since: Option<f64>,
    stats: JointSaturation,
    signals: Option<[SignalId; 4]>,
}

/// The drivetrains of a plant's driven joints (those whose `[actuators]` entry has a motor or
/// a velocity or position interface).
#[derive(Clone, Debug)]
pub struct Drivetrain {
    joints: Vec<DrivenJoint>,
    commands: DVector<f64>,
    torques: Vec<f64>,
    damping: Vec<f64>,
    plant_step: f64,
    steps: u64,
}

impl Drivetrain {
    /// The drivetrain of `actuators` on `model` at plant step `plant_step`; `None` when no
    /// actuator drives (gearboxes alone change only the model). Gains left out are derived at
    /// the model's neutral configuration ([`super::resolve_driver_gains`] at the start is what
    /// a scenario does).
    pub fn new(actuators: &[AppliedActuator], model: &Model, plant_step: f64) -> Option<Self> {
        let mut inertia = None;
        let joints: Vec<DrivenJoint> = actuators
            .iter()
            .filter(|a| a.actuator.drives())
            .filter_map(|applied| {
                let a = &applied.actuator;
                let coordinate = model
                    .coordinate_names
                    .iter()
                    .position(|c| *c == applied.joint)?;
                let reduced = model
                    .reduced_coordinates
                    .iter()
                    .position(|&c| c == coordinate)?;
                let driver = (a.interface != CommandInterface::Effort).then(|| {
                    let gains = a.driver.clone().unwrap_or_default();
                    let gains = if gains.kp.is_some() && gains.ki.is_some() && gains.kd.is_some() {
                        gains
                    } else {
                        let j = inertia
                            .get_or_insert_with(|| super::reduced_inertia(model, &model.neutral()))
                            [reduced];
                        gains.derived(a.interface, j)
                    };
                    DriverLoop::new(a.interface, &gains, plant_step)
                });
                Some(DrivenJoint {
                    reduced,
                    coordinate,
                    name: applied.joint.clone(),
                    interface: a.interface,
                    gear: Gear {
                        ratio: a.gear_ratio.unwrap_or(1.0),
                        efficiency: a.efficiency(),
                        backdrive_efficiency: a.backdrive_efficiency(),
                    },
                    motor: a.motor.clone(),
                    effort_limit: model.effort_limits[coordinate],
                    velocity_limit: a.velocity_limit.unwrap_or(f64::INFINITY),
                    driver,
                    sustained: applied.sustained_saturation,
                    drive: MotorDrive::default(),
                    torque: 0.0,
                    winding: 0.0,
                    since: None,
                    stats: JointSaturation {
                        joint: applied.joint.clone(),
                        ..JointSaturation::default()
                    },
                    signals: None,
                })
            })
            .collect();
        if joints.is_empty() {
            return None;
        }
        Some(Self {
            joints,
            commands: DVector::zeros(model.nu()),
            torques: vec![0.0; model.nu()],
            damping: vec![0.0; model.nu()],
            plant_step,
            steps: 0,
        })
    }

    /// Whether reduced coordinate `j` is driven (its command is not a torque to check as one).
    pub fn drives(&self, j: usize) -> bool {
        self.joints.iter().any(|d| d.reduced == j)
    }

    /// The interface reduced coordinate `j` is commanded through.
    pub fn interface(&self, j: usize) -> CommandInterface {
        self.joints
            .iter()
            .find(|d| d.reduced == j)
            .map_or(CommandInterface::Effort, |d| d.interface)
    }

    /// Holds the controller's commands (one per reduced coordinate, each in its joint's
    /// interface) until the next call.
    pub fn command(&mut self, commands: &DVector<f64>) {
        self.commands.copy_from(commands);
    }

    /// The drive of the plant step starting at `state` (time, coordinates, reduced rates): the
    /// torques and damping to set ([`Self::torques`], [`Self::damping`]).
    pub fn drive(&mut self, state: &Sensed) {
        let h = self.plant_step;
        for (j, t) in self.torques.iter_mut().enumerate() {
            *t = self.commands[j];
        }
        let step = self.steps;
        for d in &mut self.joints {
            let rate = state.nu[d.reduced];
            let position = state.q[d.coordinate];
            let mut command = self.commands[d.reduced];
            let mut saturation = 0;
            if d.interface == CommandInterface::Velocity && command.abs() > d.velocity_limit {
                command = command.clamp(-d.velocity_limit, d.velocity_limit);
                saturation |= Saturation::VELOCITY;
            }
            if rate.abs() > d.velocity_limit {
                saturation |= Saturation::VELOCITY;
            }
            // The direction the last drive was held in at a limit, for the anti-windup.
            let held = if d.drive.saturation & (CURRENT | VOLTAGE) != 0 {
                d.torque.signum()
            } else {
                0.0
            };
            let desired = match &mut d.driver {
                Some(driver) => driver.desired(step, command, (position, rate), h, held),
                None => (command, 0.0),
            };
            d.drive = match &d.motor {
                Some(motor) if motor.inductive_at(h) => {
                    let (drive, end) = motor.drive_inductive(d.gear, desired, (rate, d.winding), h);
                    d.winding = end;
                    drive
                }
                Some(motor) => motor.drive(d.gear, desired, rate),
                None => bounded(desired, rate, d.effort_limit),
            };
            d.torque = d.drive.offset - d.drive.damping * rate;
            self.torques[d.reduced] = d.drive.offset;
            self.damping[d.reduced] = d.drive.damping;
            saturation |= d.drive.saturation;
            d.drive.saturation = saturation;
            d.account(state.time, h);
        }
        self.steps += 1;
    }

    /// Writes the driven joints' torques of the last [`Self::drive`] at the step's start rate
    /// (`a − b q'`) into `torques` (per reduced coordinate; the others are left).
    pub fn joint_torques_into(&self, torques: &mut DVector<f64>) {
        for d in &self.joints {
            torques[d.reduced] = d.torque;
        }
    }

    /// The torques to set for the last [`Self::drive`], per reduced coordinate (N m or N): the
    /// driven joints' `a` (their damping `b` apart, [`Self::damping`]), the others' commands.
    pub fn torques(&self) -> &[f64] {
        &self.torques
    }

    /// The extra damping of the last [`Self::drive`], per reduced coordinate (N m s/rad or
    /// N s/m), for the plant to integrate implicitly.
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }

    /// The joints at their current or voltage limit for longer than allowed at time `t`.
    pub fn sustained(&self, t: f64) -> impl Iterator<Item = SustainedSaturation<'_>> {
        self.joints.iter().filter_map(move |d| {
            let since = d.since?;
            (t - since + 0.5 * self.plant_step >= d.sustained).then(|| SustainedSaturation {
                joint: &d.name,
                limits: Saturation(d.drive.saturation),
                since,
                allowed: d.sustained,
            })
        })
    }

    /// How long each driven joint was at each limit.
    pub fn saturation(&self) -> Vec<JointSaturation> {
        self.joints.iter().map(|d| d.stats.clone()).collect()
    }

    /// Declares each driven joint's signals: `command_` (in its interface's unit), `current_`
    /// and `voltage_` (zero without a motor), `saturation_<joint>`. The loop's `tau_<joint>` is
    /// the drive's joint torque.
    pub fn declare(&mut self, schema: &mut SchemaBuilder, model: &Model) {
        for d in &mut self.joints {
            let units = model.units(d.coordinate);
            let command_unit = match d.interface {
                CommandInterface::Effort => units.effort,
                CommandInterface::Velocity => units.rate,
                CommandInterface::Position => units.position,
            };
            let kind = |quantity| SignalKind::Drive {
                joint: d.name.clone(),
                quantity,
            };
            d.signals = Some([
                schema.declare(
                    format!("command_{}", d.name),
                    command_unit,
                    kind(DriveQuantity::Command),
                ),
                schema.declare(
                    format!("current_{}", d.name),
                    "A",
                    kind(DriveQuantity::Current),
                ),
                schema.declare(
                    format!("voltage_{}", d.name),
                    "V",
                    kind(DriveQuantity::Voltage),
                ),
                schema.declare(
                    format!("saturation_{}", d.name),
                    "1",
                    kind(DriveQuantity::Saturation),
                ),
            ]);
        }
    }

    /// Writes the drive of the control step's first plant step.
    pub fn write(&self, row: &mut RowSink) {
        for d in &self.joints {
            if let Some([command, current, voltage, saturation]) = d.signals {
                row.write(command, self.commands[d.reduced]);
                row.write(current, d.drive.current);
                row.write(voltage, d.drive.voltage);
                row.write(saturation, f64::from(d.drive.saturation));
            }
        }
    }
}

impl DrivenJoint {
    /// Counts the step's limits into the joint's statistics.
    fn account(&mut self, t: f64, h: f64) {
        let s = self.drive.saturation;
        let stats = &mut self.stats;
        if s != 0 && stats.first.is_none() {
            stats.first = Some(t);
        }
        for (bit, total) in [
            (Saturation::CURRENT, &mut stats.current),
            (Saturation::VOLTAGE, &mut stats.voltage),
            (Saturation::VELOCITY, &mut stats.velocity),
        ] {
            if s & bit != 0 {
                *total += h;
            }
        }
        if s & (CURRENT | VOLTAGE) != 0 {
            let since = *self.since.get_or_insert(t);
            stats.longest = stats.longest.max(t + h - since);
        } else {
            self.since = None;
        }
    }
}

/// An ideal torque source's drive: the desired torque within `±limit` (the URDF's effort).
fn bounded((offset, damping): (f64, f64), rate: f64, limit: f64) -> MotorDrive {
    let desired = offset - damping * rate;
    if desired.abs() > limit {
        MotorDrive {
            offset: desired.clamp(-limit, limit),
            saturation: CURRENT,
            ..MotorDrive::default()
        }
    } else {
        MotorDrive {
            offset,
            damping,
            ..MotorDrive::default()
        }
    }
}
