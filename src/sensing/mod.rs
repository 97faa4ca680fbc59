//! What a controller reads: [`Sensed`], and with a scenario's `[sensors]` table the sensor
//! models between the plant and the controller ([`Sensors`]; docs/sensors.md). It sits below
//! both, so that a controller sees the sensed state without importing the plants.
//!
//! - **Encoders** on the wheels and joints: a joint's angle read as whole counts,
//!   `q̃ = ⌊q / Δ⌋ Δ` with `Δ = 2π / counts per revolution` (per metre on a prismatic joint),
//!   its rate the difference of two readings over the control period (optionally low-passed:
//!   `rate_filter`), as a motor driver's velocity estimate is.
//! - **Wheel odometry** (`odometry.rs`): the platform pose integrated from the wheel encoders,
//!   which drifts from the truth where the wheels slide.
//! - **An IMU** (`imu.rs`): yaw rate and specific force with noise, bias and bias drift, from a
//!   seeded stream.
//!
//! The truth is logged beside what was sensed (`sensed_<coordinate>`, `imu_*` columns); the
//! controller reads the sensed state (`controller_reads = "sensed"`, the default with a
//! `[sensors]` table) or the truth (`"true"`).

mod imu;
mod odometry;

pub use imu::{ImuConfig, ImuReading};

use crate::log::{Axis, RowSink, SchemaBuilder, SignalKind, SignalRange};
use crate::model::{JointModel, Model, FIRST_JOINT};
use imu::Imu;
use nalgebra::{DVector, Vector2, Vector3};
use odometry::Odometry;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What the sensors of a plant report, as on the real robot: wheel encoder and arm joint angles
/// and rates, and the platform pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensed {
    /// Simulated time, s.
    pub time: f64,
    /// Generalized coordinates (platform pose `base_x, base_y, base_yaw`, then joint angles), in
    /// the order of the plant's `coordinate_names`.
    pub q: DVector<f64>,
    /// Full velocities (platform world-frame x', y', yaw rate, then joint rates).
    pub v: DVector<f64>,
    /// Reduced rates ν (wheel and arm joint rates), in the order of `reduced_names`.
    pub nu: DVector<f64>,
}

impl Sensed {
    /// A zero state sized for `model`, to be filled by [`crate::plant::Plant::sense_into`].
    pub fn zeros(model: &Model) -> Self {
        Self {
            time: 0.0,
            q: DVector::zeros(model.nv()),
            v: DVector::zeros(model.nv()),
            nu: DVector::zeros(model.nu()),
        }
    }
}

/// Which state the controller reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StateSource {
    /// What the sensors report (the default with a `[sensors]` table).
    #[default]
    Sensed,
    /// The plant's exact state (the sensors are logged, not read).
    True,
}

/// A scenario's `[sensors]` table.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorsConfig {
    /// The seed of every noisy sensor's stream (default 0).
    #[serde(default)]
    pub seed: u64,
    /// What the controller reads.
    #[serde(default)]
    pub controller_reads: StateSource,
    /// Time constant of a first-order low-pass on the encoders' rates, s (0: the raw
    /// difference of two readings).
    #[serde(default)]
    pub rate_filter: f64,
    /// Encoder counts per revolution (per metre on a prismatic joint), by joint name or role
    /// (`wheels`, `arm`); a joint without one reads exactly.
    #[serde(default)]
    pub encoders: BTreeMap<String, f64>,
    /// The IMU on the platform, if any.
    #[serde(default)]
    pub imu: Option<ImuConfig>,
}

impl SensorsConfig {
    /// Checks the table against `model`: every encoder key a joint or a role, every count
    /// positive, the IMU's values finite; the message names the entry and what to give.
    pub fn check(&self, model: &Model) -> Result<(), String> {
        if !(self.rate_filter.is_finite() && self.rate_filter >= 0.0) {
            return Err(format!(
                "[sensors] rate_filter = {}: give a time constant in s ≥ 0 (0: none)",
                self.rate_filter
            ));
        }
        self.resolutions(model).map(|_| ())?;
        if let Some(imu) = &self.imu {
            imu.check().map_err(|(field, value)| {
                format!("[sensors.imu] {field} = {value}: give a finite value (≥ 0 for a noise)")
            })?;
        }
        Ok(())
    }

    /// The count of each coordinate's encoder (none: exact), a joint's own entry over its
    /// role's.
    fn resolutions(&self, model: &Model) -> Result<Vec<Option<f64>>, String> {
        let mut out: Vec<(Option<f64>, bool)> = vec![(None, false); model.nv()];
        for (key, &counts) in &self.encoders {
            if !(counts.is_finite() && counts > 0.0) {
                return Err(format!(
                    "[sensors.encoders] {key} = {counts}: give the counts per revolution (per \
                     metre on a prismatic joint), > 0"
                ));
            }
            let (coordinates, own) = model.joints_named(key).map_err(|tail| {
                format!("[sensors.encoders] {key}: no joint or role of that name{tail}")
            })?;
            for c in coordinates {
                if own || !out[c].1 {
                    out[c] = (Some(counts), own);
                }
            }
        }
        Ok(out.into_iter().map(|(counts, _)| counts).collect())
    }
}

/// The signals the sensors log.
#[derive(Clone, Debug)]
struct SensorSignals {
    coordinates: SignalRange,
    rates: SignalRange,
    imu: Option<SignalRange>,
}

/// The sensors of a run: what they read at each control step, from the plant's truth.
#[derive(Clone, Debug)]
pub struct Sensors {
    reads: StateSource,
    /// The quantum of each coordinate's encoder (none: exact).
    quantum: Vec<Option<f64>>,
    rate_filter: f64,
    period: f64,
    odometry: Odometry,
    imu: Option<Imu>,
    /// Each coordinate as its encoder read it at the last reading.
    last_q: Option<DVector<f64>>,
    /// The root frame's world velocity at the last reading (for the accelerometer).
    last_velocity: Option<Vector2<f64>>,
    gravity: Vector3<f64>,
    base_from_wheels: nalgebra::Matrix3x2<f64>,
    reduced_coordinates: Vec<usize>,
    out: Sensed,
    signals: Option<SensorSignals>,
}

impl Sensors {
    /// The sensors of `config` on `model`, read every `period` s (the control period). The
    /// configuration is checked by [`SensorsConfig::check`]; an entry it would refuse is left
    /// out here.
    pub fn new(config: &SensorsConfig, model: &Model, period: f64) -> Self {
        let counts = config
            .resolutions(model)
            .unwrap_or_else(|_| vec![None; model.nv()]);
        let quantum = counts
            .iter()
            .enumerate()
            .map(|(c, n)| {
                n.map(|n| match model.bodies[c].joint {
                    JointModel::Revolute(_) => std::f64::consts::TAU / n,
                    JointModel::Prismatic(_) => 1.0 / n,
                })
            })
            .collect();
        Self {
            reads: config.controller_reads,
            quantum,
            rate_filter: config.rate_filter,
            period,
            odometry: Odometry::new(model, [0.0; 3]),
            imu: config.imu.as_ref().map(|i| Imu::new(i, config.seed)),
            last_q: None,
            last_velocity: None,
            gravity: model.gravity,
            base_from_wheels: model.base_from_wheels,
            reduced_coordinates: model.reduced_coordinates.clone(),
            out: Sensed::zeros(model),
            signals: None,
        }
    }

    /// What the controller reads for the plant's state `truth`: the sensed state, or the truth.
    pub fn view<'a>(&'a self, truth: &'a Sensed) -> &'a Sensed {
        match self.reads {
            StateSource::Sensed => &self.out,
            StateSource::True => truth,
        }
    }

    /// The last reading (whatever the controller reads).
    pub fn sensed(&self) -> &Sensed {
        &self.out
    }

    /// The IMU's last reading, if there is an IMU.
    pub fn imu(&self) -> Option<ImuReading> {
        self.imu.as_ref().map(|i| i.reading)
    }

    /// Reads the sensors at the plant's state `truth`.
    pub fn read(&mut self, truth: &Sensed) {
        let out = &mut self.out;
        out.time = truth.time;
        // Encoders: whole counts.
        for (c, quantum) in self.quantum.iter().enumerate().skip(FIRST_JOINT) {
            out.q[c] = match quantum {
                Some(d) => (truth.q[c] / d).floor() * d,
                None => truth.q[c],
            };
        }
        // Odometry from the wheels' encoders, from the true pose at the first reading.
        let [right, left] = self.odometry.wheels();
        if self.last_q.is_none() {
            self.odometry.pose = [truth.q[0], truth.q[1], truth.q[2]];
        }
        self.odometry
            .update(Vector2::new(out.q[right], out.q[left]));
        out.q
            .rows_mut(0, FIRST_JOINT)
            .copy_from_slice(&self.odometry.pose);
        // Rates: the difference of two readings (the truth's at the first), low-passed.
        match &mut self.last_q {
            None => {
                out.v.copy_from(&truth.v);
                self.last_q = Some(out.q.clone());
            }
            Some(last) => {
                let gain = self.period / (self.rate_filter + self.period);
                for c in FIRST_JOINT..out.q.len() {
                    let raw = (out.q[c] - last[c]) / self.period;
                    out.v[c] += gain * (raw - out.v[c]);
                }
                last.copy_from(&out.q);
            }
        }
        for (j, &c) in self.reduced_coordinates.iter().enumerate() {
            out.nu[j] = out.v[c];
        }
        // The platform's twist from the sensed wheel rates, in the world.
        let twist = self.base_from_wheels * Vector2::new(out.nu[0], out.nu[1]);
        let (sin, cos) = out.q[2].sin_cos();
        out.v[0] = cos * twist[0] - sin * twist[1];
        out.v[1] = sin * twist[0] + cos * twist[1];
        out.v[2] = twist[2];
        self.read_imu(truth);
    }

    fn read_imu(&mut self, truth: &Sensed) {
        let velocity = Vector2::new(truth.v[0], truth.v[1]);
        let acceleration = match self.last_velocity.replace(velocity) {
            Some(last) => (velocity - last) / self.period,
            None => Vector2::zeros(),
        };
        let Some(imu) = &mut self.imu else {
            return;
        };
        let (sin, cos) = truth.q[2].sin_cos();
        let force = Vector3::new(acceleration.x, acceleration.y, 0.0) - self.gravity;
        let body = [
            cos * force.x + sin * force.y,
            -sin * force.x + cos * force.y,
            force.z,
        ];
        imu.sample(truth.v[2], body, self.period);
    }

    /// Declares the sensed coordinates and rates (`sensed_<coordinate>`, `sensed_<c>_rate`) and
    /// the IMU's signals (`imu_gyro_z`, `imu_accel_x`, `_y`, `_z`).
    pub fn declare(&mut self, schema: &mut SchemaBuilder, model: &Model) {
        let names = &model.coordinate_names;
        let coordinates = schema.declare_range(names.iter().enumerate().map(|(c, name)| {
            crate::log::Signal::new(
                format!("sensed_{name}"),
                model.units(c).position,
                SignalKind::Sensed {
                    coordinate: name.clone(),
                    rate: false,
                },
            )
        }));
        let rates = schema.declare_range(names.iter().enumerate().map(|(c, name)| {
            crate::log::Signal::new(
                format!("sensed_{name}_rate"),
                model.units(c).rate,
                SignalKind::Sensed {
                    coordinate: name.clone(),
                    rate: true,
                },
            )
        }));
        let imu = self.imu.is_some().then(|| {
            schema.declare_range(
                [
                    ("imu_gyro_z", "rad/s", Axis::Z, true),
                    ("imu_accel_x", "m/s^2", Axis::X, false),
                    ("imu_accel_y", "m/s^2", Axis::Y, false),
                    ("imu_accel_z", "m/s^2", Axis::Z, false),
                ]
                .map(|(name, unit, axis, angular)| {
                    crate::log::Signal::new(name, unit, SignalKind::Imu { axis, angular })
                }),
            )
        });
        self.signals = Some(SensorSignals {
            coordinates,
            rates,
            imu,
        });
    }

    /// Writes the last reading.
    pub fn write(&self, row: &mut RowSink) {
        let Some(s) = &self.signals else {
            return;
        };
        row.write_range(s.coordinates, self.out.q.iter().copied());
        row.write_range(s.rates, self.out.v.iter().copied());
        if let (Some(range), Some(imu)) = (s.imu, &self.imu) {
            let r = imu.reading;
            row.write_range(range, [r.gyro_z, r.accel[0], r.accel[1], r.accel[2]]);
        }
    }
}
