//! A permanent-magnet DC motor behind a gear (docs/drivetrains.md, "The motor").
//!
//! With `K_t` the torque constant (in SI units also the back-EMF constant), `R` the winding
//! resistance, `N` the gear ratio and `q'` the joint's rate, the winding carries
//!
//! `V = R i + K_t N q'`  (the inductance's `L di/dt` is left out: a gearmotor's electrical time
//! constant `L / R`, 0.1–1 ms, is below the plant step, so the current settles within a step)
//!
//! and the joint feels `τ = g i` with `g = η N K_t` while the motor drives the joint (`i q' ≥ 0`)
//! and `g = N K_t / η_b` while the joint drives the motor. The driver holds the current at what
//! the command asks, `i* = τ* / g`, within the current limit `|i| ≤ I` and what the supply can
//! push through the back-EMF, `(−V_s − K_t N q') / R ≤ i ≤ (V_s − K_t N q') / R`. At the
//! voltage limit the joint torque is the torque–speed line
//!
//! `τ = g (±V_s − K_t N q') / R`, a torque `± g V_s / R` and a damping `g K_t N / R`,
//!
//! which the plants integrate implicitly (the damping of a small gearmotor is stiff against
//! a light wheel's inertia: the TurtleBot3's XL430 gives 0.23 N m s/rad against 1.6e-5 kg m²).

use serde::{Deserialize, Serialize};

/// A DC motor's data sheet (the `motor` table of an `[actuators]` entry).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DcMotor {
    /// Torque constant `K_t` at the motor, N m/A (equal to the back-EMF constant in V s/rad).
    pub torque_constant: f64,
    /// Winding resistance `R`, Ω.
    pub resistance: f64,
    /// Supply voltage `V_s` the driver switches, V.
    pub supply_voltage: f64,
    /// The driver's current limit `I`, A; left out, the URDF's `<limit effort>` through the gear
    /// (`effort / (η N K_t)`), else the stall current `V_s / R` alone bounds it.
    #[serde(default, with = "crate::log::extended::option")]
    pub current_limit: Option<f64>,
    /// The winding's inductance `L`, H (default 0): where its time constant `L / R` is at
    /// least the plant step, the current follows `L di/dt = V − R i − K_t N q'`
    /// ([`DcMotor::drive_inductive`]); below it the current settles within a step.
    #[serde(default)]
    pub inductance: f64,
}

/// The gear between a motor and its joint: ratio `N`, efficiency driving `η` and back-driven
/// `η_b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Gear {
    pub ratio: f64,
    pub efficiency: f64,
    pub backdrive_efficiency: f64,
}

impl Gear {
    /// The joint torque per ampere of a motor of torque constant `k` carrying `current` at the
    /// joint rate `rate`: `η N K_t` while the motor drives the joint (`i q' ≥ 0`), `N K_t / η_b`
    /// while the joint drives the motor.
    fn torque_per_ampere(&self, k: f64, current: f64, rate: f64) -> f64 {
        if current * rate >= 0.0 {
            self.efficiency * self.ratio * k
        } else {
            self.ratio * k / self.backdrive_efficiency
        }
    }
}

/// Bits of [`super::Saturation`]: the limit a joint's drive is at.
pub(crate) const CURRENT: u8 = 1;
/// At the supply voltage.
pub(crate) const VOLTAGE: u8 = 2;

/// The drive of one plant step: the joint torque `offset − damping q'⁺` (the damping integrated
/// implicitly by the plant), and the motor's current, voltage and limits at the step's start.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct MotorDrive {
    pub offset: f64,
    pub damping: f64,
    pub current: f64,
    pub voltage: f64,
    pub saturation: u8,
}

impl DcMotor {
    /// `Err((field, value, fix))` for a value out of range.
    pub(crate) fn check(&self) -> Result<(), (&'static str, f64, &'static str)> {
        for (field, value) in [
            ("torque_constant", self.torque_constant),
            ("resistance", self.resistance),
            ("supply_voltage", self.supply_voltage),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err((field, value, "give the data sheet's value, finite and > 0"));
            }
        }
        if !(self.inductance.is_finite() && self.inductance >= 0.0) {
            return Err((
                "inductance",
                self.inductance,
                "give the winding's inductance in H, ≥ 0",
            ));
        }
        if let Some(i) = self.current_limit {
            if i.is_nan() || i <= 0.0 {
                return Err(("current_limit", i, "give a current in A > 0 (inf: none)"));
            }
        }
        Ok(())
    }

    /// The winding's electrical time constant `L / R`, s.
    pub fn electrical_time_constant(&self) -> f64 {
        self.inductance / self.resistance
    }

    /// Whether the winding's inductance matters at the plant step `h`: `L / R ≥ h`.
    pub fn inductive_at(&self, h: f64) -> bool {
        self.inductance > 0.0 && self.electrical_time_constant() >= h
    }

    /// The drive of one plant step `h` of a motor whose winding's time constant `τ_e = L / R`
    /// matters at the step, from the winding's current `current` at the step's start. The
    /// driver drives the current to the desired torque's (within the current limit) as fast as
    /// its supply allows: over the step, at the step's start rate, the winding follows
    /// `i(t) = i_∞ + (i₀ − i_∞) e^(−t/τ_e)` with `i_∞ = (V − K_t N q') / R`, and the driver
    /// applies the `V` that ends the step at the target, within `±V_s`. The joint gets the
    /// step's mean current's torque, explicitly. Returns the drive and the current at the
    /// step's end.
    pub(crate) fn drive_inductive(
        &self,
        gear: Gear,
        (desired_offset, desired_damping): (f64, f64),
        (rate, current): (f64, f64),
        h: f64,
    ) -> (MotorDrive, f64) {
        let (n, k) = (gear.ratio, self.torque_constant);
        let gain = |i: f64| gear.torque_per_ampere(k, i, rate);
        let desired = desired_offset - desired_damping * rate;
        let limit = self.current_limit.unwrap_or(f64::INFINITY);
        let mut saturation = 0;
        let mut target = desired / gain(desired);
        if target.abs() > limit {
            target = target.clamp(-limit, limit);
            saturation |= CURRENT;
        }
        let tau_e = self.electrical_time_constant();
        let decay = (-h / tau_e).exp();
        let emf = k * n * rate;
        let mut steady = (target - current * decay) / (1.0 - decay);
        let mut voltage = self.resistance * steady + emf;
        if voltage.abs() > self.supply_voltage {
            voltage = voltage.clamp(-self.supply_voltage, self.supply_voltage);
            steady = (voltage - emf) / self.resistance;
            saturation |= VOLTAGE;
        }
        let end = steady + (current - steady) * decay;
        let mean = steady + (current - steady) * (tau_e / h) * (1.0 - decay);
        let drive = MotorDrive {
            offset: gain(mean) * mean,
            damping: 0.0,
            current,
            voltage,
            saturation,
        };
        (drive, end)
    }

    /// The no-load speed at the joint, `V_s / (K_t N)`, rad/s.
    pub fn no_load_speed(&self, gear_ratio: f64) -> f64 {
        self.supply_voltage / (self.torque_constant * gear_ratio)
    }

    /// The drive for a desired joint torque `desired_offset − desired_damping q'⁺` at the joint
    /// rate `rate` (the step's start, where the limits are decided): the desired torque while
    /// its current is within both limits, else the limit's (module documentation).
    pub(crate) fn drive(
        &self,
        gear: Gear,
        (desired_offset, desired_damping): (f64, f64),
        rate: f64,
    ) -> MotorDrive {
        let (n, k) = (gear.ratio, self.torque_constant);
        let gain = |current: f64| gear.torque_per_ampere(k, current, rate);
        let desired = desired_offset - desired_damping * rate;
        let wanted = desired / gain(desired);
        let emf = k * n * rate;
        let limit = self.current_limit.unwrap_or(f64::INFINITY);
        let (high, low) = (
            (self.supply_voltage - emf) / self.resistance,
            (-self.supply_voltage - emf) / self.resistance,
        );
        let at_voltage = |sign: f64, current: f64| {
            let g = gain(current);
            MotorDrive {
                offset: sign * g * self.supply_voltage / self.resistance,
                damping: g * k * n / self.resistance,
                current,
                voltage: sign * self.supply_voltage,
                saturation: VOLTAGE,
            }
        };
        let at_current = |current: f64| MotorDrive {
            offset: gain(current) * current,
            damping: 0.0,
            current,
            voltage: self.resistance * current + emf,
            saturation: CURRENT,
        };
        if wanted > high.min(limit) {
            if high <= limit {
                at_voltage(1.0, high)
            } else {
                at_current(limit)
            }
        } else if wanted < low.max(-limit) {
            if low >= -limit {
                at_voltage(-1.0, low)
            } else {
                at_current(-limit)
            }
        } else {
            MotorDrive {
                offset: desired_offset,
                damping: desired_damping,
                current: wanted,
                voltage: self.resistance * wanted + emf,
                saturation: 0,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gear(ratio: f64, efficiency: f64, backdrive_efficiency: f64) -> Gear {
        Gear {
            ratio,
            efficiency,
            backdrive_efficiency,
        }
    }

    fn motor() -> DcMotor {
        DcMotor {
            torque_constant: 0.02,
            resistance: 2.0,
            supply_voltage: 12.0,
            current_limit: Some(3.0),
            inductance: 0.0,
        }
    }

    #[test]
    fn an_inductive_winding_reaches_its_current_as_its_exponential_says() {
        let m = DcMotor {
            inductance: 0.02,
            current_limit: None,
            ..motor()
        };
        assert!(m.inductive_at(1e-3) && !motor().inductive_at(1e-3));
        // At rest, a small target is reached in one step (the driver picks the voltage).
        let (d, end) = m.drive_inductive(gear(10.0, 1.0, 1.0), (0.1, 0.0), (0.0, 0.0), 1e-3);
        assert!((end - 0.1 / (10.0 * 0.02)).abs() < 1e-12 && d.saturation == 0);
        // A large one is limited by the supply: i(h) = (V/R)(1 − e^(−h R/L)).
        let (d, end) = m.drive_inductive(gear(10.0, 1.0, 1.0), (100.0, 0.0), (0.0, 0.0), 1e-3);
        let expected = 12.0 / 2.0 * (1.0 - (-1e-3 * 2.0 / 0.02_f64).exp());
        assert!((end - expected).abs() < 1e-12 && d.saturation == VOLTAGE);
        assert_eq!(d.voltage, 12.0);
    }

    #[test]
    fn the_voltage_limit_is_the_torque_speed_line() {
        let m = motor();
        let gear = gear(10.0, 1.0, 1.0);
        // At rest the stall current 6 A passes the 3 A limit: the current limit binds.
        let d = m.drive(gear, (100.0, 0.0), 0.0);
        assert_eq!(d.saturation, CURRENT);
        assert!((d.offset - 10.0 * 0.02 * 3.0).abs() < 1e-12);
        // Near the no-load speed 60 rad/s the supply binds: τ = N K (V − K N q') / R.
        let rate = 50.0;
        let d = m.drive(gear, (100.0, 0.0), rate);
        assert_eq!(d.saturation, VOLTAGE);
        let line = 10.0 * 0.02 * (12.0 - 0.02 * 10.0 * rate) / 2.0;
        assert!((d.offset - d.damping * rate - line).abs() < 1e-12);
        assert!((d.voltage - 12.0).abs() < 1e-12);
        assert!((d.current - (12.0 - 0.02 * 10.0 * rate) / 2.0).abs() < 1e-12);
        assert!((m.no_load_speed(10.0) - 60.0).abs() < 1e-12);
    }

    #[test]
    fn within_its_limits_the_motor_gives_the_desired_torque_and_loses_through_the_gear() {
        let m = motor();
        let d = m.drive(gear(10.0, 0.8, 0.5), (0.2, 0.01), 5.0);
        assert_eq!(d.saturation, 0);
        assert_eq!((d.offset, d.damping), (0.2, 0.01));
        // Driving: τ = η N K i.
        assert!((d.current - 0.15 / (0.8 * 10.0 * 0.02)).abs() < 1e-12);
        // Back-driven (braking a joint that turns forward): τ = N K i / η_b.
        let d = m.drive(gear(10.0, 0.8, 0.5), (-0.2, 0.0), 5.0);
        assert!((d.current - -0.2 * 0.5 / (10.0 * 0.02)).abs() < 1e-12);
        assert!((d.voltage - (2.0 * d.current + 0.02 * 10.0 * 5.0)).abs() < 1e-12);
    }
}
