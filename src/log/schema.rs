//! The signal schema: every log column with its unit and meaning.

use super::FileError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A Cartesian axis of the world (or of the frame a signal names).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

impl Axis {
    /// The three axes in order.
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    /// `x`, `y` or `z`.
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }

    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// What a coordinate or torque belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointRole {
    /// The planar base pose (`base_x`, `base_y`, `base_yaw`).
    Base,
    /// A driven wheel.
    Wheel,
    /// An arm joint.
    Arm,
    /// Any other joint (gripper fingers, a head, a torso outside the arm).
    Other,
}

/// Direction of a wheel's contact-point slip velocity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlipDirection {
    /// Along the wheel's rolling direction (forward, axle × z).
    Longitudinal,
    /// Along the axle.
    Lateral,
}

/// The meaning of a log column. The first group is written by the simulation loop for every
/// run; controllers and plants declare the others for their own signals.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SignalKind {
    /// Simulated time.
    Time,
    /// A generalized coordinate (named by the column).
    Coordinate {
        /// What it belongs to.
        role: JointRole,
    },
    /// The rate of a generalized coordinate.
    Rate {
        /// The coordinate's name.
        coordinate: String,
        /// What it belongs to.
        role: JointRole,
    },
    /// The torque (or force) commanded on a reduced coordinate.
    Torque {
        /// The joint's name.
        joint: String,
        /// What it belongs to.
        role: JointRole,
    },
    /// The actual end-effector position (world).
    EndEffector {
        /// Axis.
        axis: Axis,
    },
    /// The desired end-effector position (world).
    EndEffectorDesired {
        /// Axis.
        axis: Axis,
    },
    /// Actual minus desired end-effector position (world).
    EndEffectorError {
        /// Axis.
        axis: Axis,
    },
    /// A component of a controller's outer-loop command (for example an acceleration).
    Command {
        /// Axis.
        axis: Axis,
    },
    /// A point a controller steers in the world's horizontal plane (a platform look-ahead point).
    SteeredPoint {
        /// Axis.
        axis: Axis,
    },
    /// Where that steered point should be.
    SetPoint {
        /// Axis.
        axis: Axis,
    },
    /// A tracking error in a controller's own frame.
    ControllerError {
        /// Axis.
        axis: Axis,
    },
    /// A scalar internal state of a controller (an adaptation rate, a switching signal).
    Internal,
    /// An estimate of a model parameter, with the value the nominal model gives it.
    Estimate {
        /// 1-based index in the parameter vector.
        index: usize,
        /// The nominal (true, for a matched model) value.
        nominal: f64,
    },
    /// Normal load on a wheel's contact.
    WheelLoad {
        /// The wheel joint.
        wheel: String,
    },
    /// Slip velocity of a wheel's contact point.
    WheelSlip {
        /// The wheel joint.
        wheel: String,
        /// Direction.
        direction: SlipDirection,
    },
    /// 1 while a wheel slides, else 0.
    WheelSliding {
        /// The wheel joint.
        wheel: String,
    },
    /// A wheel's slip ratio κ = (r ω − V_x) / max(|V_x|, r |ω|).
    WheelSlipRatio {
        /// The wheel joint.
        wheel: String,
    },
    /// A wheel's slip angle atan(V_y / |V_x|).
    WheelSlipAngle {
        /// The wheel joint.
        wheel: String,
    },
    /// A tyre force component.
    TyreForce {
        /// The wheel joint.
        wheel: String,
        /// Direction.
        direction: SlipDirection,
    },
    /// The platform's twist in its own frame: forward speed or yaw rate, commanded or as the
    /// wheel encoders give it.
    PlatformTwist {
        /// Commanded (true) or measured.
        desired: bool,
        /// Yaw rate (true) or forward speed.
        angular: bool,
    },
    /// The force-angle tip-over stability measure β, N m (negative: tipping).
    StabilityMargin,
    /// The force-angle θ of the critical tip-over edge, rad.
    StabilityAngle,
    /// One end of the critical tip-over edge, as an index into `supports`.
    TipEdge {
        /// Which end (0: the edge's start, 1: its end, counter-clockwise from above).
        end: usize,
        /// The supports' names, in the order the index counts.
        supports: Vec<String>,
    },
    /// The centre of pressure (zero-moment point) of the ground's reaction, world frame, m.
    CenterOfPressure {
        /// Axis (x or y).
        axis: Axis,
    },
    /// The centre of pressure's distance inside the support polygon, m (negative: outside).
    PressureMargin,
    /// The platform's roll about its x axis (true) or pitch about its y axis, rad.
    BaseTilt {
        /// Roll (true) or pitch.
        roll: bool,
    },
    /// The height of the platform's root frame above the ground, m (the contact plant, whose
    /// platform is free in space; the planar plants keep it at the URDF's base height).
    BaseHeight,
    /// A support's normal load from the ground, N.
    SupportLoad {
        /// The support (a wheel joint, a caster link, `<link>.<k>`).
        support: String,
    },
    /// A coordinate (or its rate) as the sensors read it (a scenario's `[sensors]`: encoders,
    /// odometry), beside the truth.
    Sensed {
        /// The coordinate.
        coordinate: String,
        /// Its rate (true) or itself.
        rate: bool,
    },
    /// An IMU reading on the platform: the gyro's yaw rate or the accelerometer's specific force.
    Imu {
        /// The axis (platform frame).
        axis: Axis,
        /// The gyro (true) or the accelerometer.
        angular: bool,
    },
    /// A quantity of a joint's drivetrain (a scenario's `[actuators]`): the command it takes,
    /// its motor's current or voltage, or which limits it is at (the joint torque it gives is
    /// the loop's `tau_<joint>`).
    Drive {
        /// The joint.
        joint: String,
        /// Which quantity.
        quantity: DriveQuantity,
    },
}

/// What a drivetrain signal ([`SignalKind::Drive`]) measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveQuantity {
    /// The controller's command, in the joint's interface's unit (a torque, a rate, a
    /// position).
    Command,
    /// The motor's winding current, A.
    Current,
    /// The voltage across the motor's terminals, V.
    Voltage,
    /// The limits reached, as bits: 1 current (or effort), 2 voltage, 4 velocity.
    Saturation,
}

/// What a run's controller tracks, so that its summary leads with the metric that means
/// something for it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tracking {
    /// The desired end-effector point (the report's controllers, task space).
    #[default]
    EndEffector,
    /// A commanded platform twist (forward speed and yaw rate).
    PlatformTwist,
    /// Nothing: torques replayed or held open loop.
    Nothing,
}

/// One log column: its name (the CSV header), unit and meaning.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Signal {
    /// The column name.
    pub name: String,
    /// SI unit (`m`, `rad`, `N m`, `1`, …; for coordinates, `m or rad`).
    pub unit: String,
    /// What it is.
    #[serde(flatten)]
    pub kind: SignalKind,
}

impl Signal {
    /// A signal.
    pub fn new(name: impl Into<String>, unit: &str, kind: SignalKind) -> Self {
        Self {
            name: name.into(),
            unit: unit.to_string(),
            kind,
        }
    }
}

/// Every column of a log, in order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Schema {
    /// The columns.
    pub signals: Vec<Signal>,
}

impl Schema {
    /// The column names in order.
    pub fn names(&self) -> Vec<String> {
        self.signals.iter().map(|s| s.name.clone()).collect()
    }

    /// Index and signal of every column whose kind satisfies `pick`.
    pub fn find<'a>(
        &'a self,
        pick: impl Fn(&SignalKind) -> bool + 'a,
    ) -> impl Iterator<Item = (usize, &'a Signal)> + 'a {
        self.signals
            .iter()
            .enumerate()
            .filter(move |(_, s)| pick(&s.kind))
    }

    /// Index of the first column of exactly this kind.
    pub fn index_of(&self, kind: &SignalKind) -> Option<usize> {
        self.signals.iter().position(|s| &s.kind == kind)
    }

    /// Index of a column by name.
    pub fn index_of_name(&self, name: &str) -> Option<usize> {
        self.signals.iter().position(|s| s.name == name)
    }

    /// Names of the joints whose torques have this role, in log order.
    pub fn torque_joints(&self, role: JointRole) -> Vec<String> {
        self.signals
            .iter()
            .filter_map(|s| match &s.kind {
                SignalKind::Torque { joint, role: r } if *r == role => Some(joint.clone()),
                _ => None,
            })
            .collect()
    }

    /// The wheels that have slip signals, in log order.
    pub fn slipping_wheels(&self) -> Vec<String> {
        self.signals
            .iter()
            .filter_map(|s| match &s.kind {
                SignalKind::WheelSlip {
                    wheel,
                    direction: SlipDirection::Longitudinal,
                } => Some(wheel.clone()),
                _ => None,
            })
            .collect()
    }

    /// Writes the schema as JSON (`signals.json`).
    pub fn write_json(&self, path: &Path) -> Result<(), FileError> {
        let json = serde_json::to_string_pretty(self).map_err(|e| FileError::new(path, e))?;
        super::write_atomic(path, (json + "\n").as_bytes())
    }

    /// Reads a schema written by [`Schema::write_json`].
    pub fn read_json(path: &Path) -> Result<Self, FileError> {
        let text = crate::safety::files::read_input(path, "a signal schema")
            .map_err(|e| FileError::new(path, e))?;
        serde_json::from_str(&text).map_err(|e| FileError::new(path, e))
    }
}
