//! An IMU on the platform (docs/sensors.md, "IMU"): a yaw-rate gyro and a three-axis
//! accelerometer at the platform's root frame, each with white noise, a bias and a bias that
//! drifts as a random walk, sampled once per control period `T`:
//!
//! `y = x + b + σ / √T · n`,  `b⁺ = b + σ_b √T · n'`,  `n, n' ~ N(0, 1)`
//!
//! (`σ` the noise density, unit/√Hz; `σ_b` the bias random walk, unit/√s). The gyro's `x` is the
//! platform's yaw rate; the accelerometer's is the specific force `Rᵀ (a − g)` in the platform
//! frame, `a` the root frame's acceleration over the last control period (the difference of its
//! velocity), `g` gravity: at rest it reads `+g` up. Every draw comes from one ChaCha8 stream
//! seeded by the scenario's `[sensors] seed`, so a run is reproducible bit for bit.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// The IMU's data sheet (`[sensors.imu]`); every value defaults to 0 (an exact sensor).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ImuConfig {
    /// The gyro's noise density, rad/s/√Hz.
    #[serde(default)]
    pub gyro_noise: f64,
    /// The gyro's bias at the start, rad/s.
    #[serde(default)]
    pub gyro_bias: f64,
    /// The gyro bias's random walk, rad/s/√s.
    #[serde(default)]
    pub gyro_bias_walk: f64,
    /// The accelerometer's noise density, m/s²/√Hz.
    #[serde(default)]
    pub accel_noise: f64,
    /// The accelerometer's bias at the start, m/s² (platform x, y, z).
    #[serde(default)]
    pub accel_bias: [f64; 3],
    /// The accelerometer bias's random walk, m/s²/√s.
    #[serde(default)]
    pub accel_bias_walk: f64,
}

impl ImuConfig {
    /// `Err((field, value))` for a value that is not finite, or a density below 0.
    pub(crate) fn check(&self) -> Result<(), (&'static str, f64)> {
        for (field, value, signed) in [
            ("gyro_noise", self.gyro_noise, false),
            ("gyro_bias", self.gyro_bias, true),
            ("gyro_bias_walk", self.gyro_bias_walk, false),
            ("accel_noise", self.accel_noise, false),
            ("accel_bias_walk", self.accel_bias_walk, false),
            ("accel_bias", self.accel_bias[0], true),
            ("accel_bias", self.accel_bias[1], true),
            ("accel_bias", self.accel_bias[2], true),
        ] {
            if !value.is_finite() || (!signed && value < 0.0) {
                return Err((field, value));
            }
        }
        Ok(())
    }
}

/// One IMU reading: the yaw rate (rad/s) and the specific force in the platform frame (m/s²).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImuReading {
    /// Yaw rate, rad/s.
    pub gyro_z: f64,
    /// Specific force, platform frame, m/s².
    pub accel: [f64; 3],
}

/// The IMU's state: its biases and its random stream.
#[derive(Clone, Debug)]
pub(crate) struct Imu {
    config: ImuConfig,
    gyro_bias: f64,
    accel_bias: [f64; 3],
    rng: ChaCha8Rng,
    pub(crate) reading: ImuReading,
}

impl Imu {
    pub(crate) fn new(config: &ImuConfig, seed: u64) -> Self {
        Self {
            gyro_bias: config.gyro_bias,
            accel_bias: config.accel_bias,
            config: config.clone(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            reading: ImuReading::default(),
        }
    }

    fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }

    /// A reading of the true yaw rate `yaw_rate` and specific force `specific_force` (platform
    /// frame), sampled at period `period`; the biases then drift.
    pub(crate) fn sample(&mut self, yaw_rate: f64, specific_force: [f64; 3], period: f64) {
        let (root, c) = (period.sqrt(), &self.config);
        let (gyro_white, accel_white) = (c.gyro_noise / root, c.accel_noise / root);
        let (gyro_walk, accel_walk) = (c.gyro_bias_walk * root, c.accel_bias_walk * root);
        let gyro = yaw_rate + self.gyro_bias + gyro_white * self.normal();
        let mut accel = [0.0; 3];
        for (k, a) in accel.iter_mut().enumerate() {
            *a = specific_force[k] + self.accel_bias[k] + accel_white * self.normal();
        }
        self.gyro_bias += gyro_walk * self.normal();
        for k in 0..3 {
            self.accel_bias[k] += accel_walk * self.normal();
        }
        self.reading = ImuReading {
            gyro_z: gyro,
            accel,
        };
    }
}
