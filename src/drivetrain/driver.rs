//! The motor driver's loop on a velocity or position command (docs/drivetrains.md, "The
//! driver"): a PI on the joint rate, a PID on the joint position (derivative on the measured
//! rate, so a step in the command kicks nothing), whose output is the joint torque the current
//! control then makes.
//!
//! Without a `rate` the loop runs at every plant step as a continuous driver: its rate gain
//! (`kp` of the PI, `kd` of the PID) acts on the rate at the step's end, an implicit damping the
//! plants integrate as they integrate `<dynamics damping>` (stable at any gain, as a driver at
//! many kHz is). With a `rate` (Hz, a whole number of plant steps per period) it samples the
//! joint and holds its output between samples, as a slower driver does.
//!
//! Anti-windup by conditional integration: the integral does not grow while the drive is at a
//! limit in the direction the error pushes.

use super::CommandInterface;
use serde::{Deserialize, Serialize};

/// The loop's bandwidth by default, Hz: the gains' crossover.
pub const DEFAULT_BANDWIDTH: f64 = 20.0;

/// A driver's gains (the `driver` table of an `[actuators]` entry); what is left out is derived
/// from the joint's inertia `J` and the bandwidth `ω = 2π f` ([`DriverGains::derived`]).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DriverGains {
    /// Proportional gain: N m s/rad on a rate error (velocity), N m/rad on a position error.
    #[serde(default)]
    pub kp: Option<f64>,
    /// Integral gain: N m/rad (velocity), N m/(rad s) (position).
    #[serde(default)]
    pub ki: Option<f64>,
    /// Derivative gain on the measured rate (position only), N m s/rad.
    #[serde(default)]
    pub kd: Option<f64>,
    /// The bandwidth the default gains are derived for, Hz (default [`DEFAULT_BANDWIDTH`]).
    #[serde(default)]
    pub bandwidth: Option<f64>,
    /// The loop's rate, Hz (default: every plant step, continuous).
    #[serde(default)]
    pub rate: Option<f64>,
}

impl DriverGains {
    /// `Err((field, value, fix))` for a value out of range.
    pub(crate) fn check(&self) -> Result<(), (&'static str, f64, &'static str)> {
        for (field, value) in [("kp", self.kp), ("ki", self.ki), ("kd", self.kd)] {
            if let Some(v) = value {
                if !(v.is_finite() && v >= 0.0) {
                    return Err((field, v, "give a finite gain ≥ 0"));
                }
            }
        }
        for (field, value) in [("bandwidth", self.bandwidth), ("rate", self.rate)] {
            if let Some(v) = value {
                if !(v.is_finite() && v > 0.0) {
                    return Err((field, v, "give a frequency in Hz > 0"));
                }
            }
        }
        Ok(())
    }

    /// The gains with every one left out derived for a joint of inertia `inertia` (kg m² or
    /// kg) and the bandwidth `ω = 2π f`: velocity `kp = J ω`, `ki = kp ω / 4` (the PI's zero a
    /// quarter of the crossover); position `kp = J ω²`, `kd = 2 J ω` (critically damped),
    /// `ki = J ω³ / 10` (the PID's third pole well inside).
    pub fn derived(mut self, interface: CommandInterface, inertia: f64) -> Self {
        let f = *self.bandwidth.get_or_insert(DEFAULT_BANDWIDTH);
        let w = 2.0 * std::f64::consts::PI * f;
        let j = inertia.max(0.0);
        let (kp, ki, kd) = match interface {
            CommandInterface::Velocity => (j * w, j * w * w / 4.0, 0.0),
            CommandInterface::Position => (j * w * w, j * w * w * w / 10.0, 2.0 * j * w),
            CommandInterface::Effort => (0.0, 0.0, 0.0),
        };
        self.kp.get_or_insert(kp);
        self.ki.get_or_insert(ki);
        self.kd.get_or_insert(kd);
        self
    }
}

/// A driver's loop state: its gains, sampling and integral.
#[derive(Clone, Debug)]
pub(crate) struct DriverLoop {
    interface: CommandInterface,
    kp: f64,
    ki: f64,
    kd: f64,
    /// Plant steps per sample (none: continuous).
    every: Option<u64>,
    integral: f64,
    /// The held output of a sampled loop.
    held: f64,
}

impl DriverLoop {
    /// The loop of `gains` (derived already) at plant step `h`.
    pub(crate) fn new(interface: CommandInterface, gains: &DriverGains, h: f64) -> Self {
        Self {
            interface,
            kp: gains.kp.unwrap_or(0.0),
            ki: gains.ki.unwrap_or(0.0),
            kd: gains.kd.unwrap_or(0.0),
            every: gains
                .rate
                .map(|rate| ((1.0 / (rate * h)).round() as u64).max(1)),
            integral: 0.0,
            held: 0.0,
        }
    }

    /// The desired joint torque `(offset, damping)`, `τ* = offset − damping q'⁺`, at plant
    /// step `step` for the command `command` at position `position` and rate `rate`; the error
    /// integrated over `h` unless `held` (the drive at a limit in `held`'s direction).
    pub(crate) fn desired(
        &mut self,
        step: u64,
        command: f64,
        (position, rate): (f64, f64),
        h: f64,
        held: f64,
    ) -> (f64, f64) {
        let error = match self.interface {
            CommandInterface::Velocity => command - rate,
            CommandInterface::Position => command - position,
            CommandInterface::Effort => return (command, 0.0),
        };
        let (rate_gain, drive) = match self.interface {
            CommandInterface::Velocity => (self.kp, self.kp * command + self.ki * self.integral),
            _ => (self.kd, self.kp * error + self.ki * self.integral),
        };
        let out = match self.every {
            None => (drive, rate_gain),
            Some(every) => {
                if step % every == 0 {
                    self.held = drive - rate_gain * rate;
                }
                (self.held, 0.0)
            }
        };
        let period = self.every.map_or(h, |every| every as f64 * h);
        let sampling = self.every.is_none_or(|every| step % every == 0);
        if sampling && !(held != 0.0 && error * held > 0.0) {
            self.integral += error * period;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_derived_gains_place_the_loops_poles_as_documented() {
        let g = DriverGains::default().derived(CommandInterface::Velocity, 2.0);
        let w = 2.0 * std::f64::consts::PI * DEFAULT_BANDWIDTH;
        assert!((g.kp.unwrap() - 2.0 * w).abs() < 1e-12);
        // The PI's closed loop J s² + kp s + ki: both poles in the left half plane.
        let (kp, ki) = (g.kp.unwrap(), g.ki.unwrap());
        let disc = kp * kp - 4.0 * 2.0 * ki;
        assert!(disc >= 0.0 && kp > 0.0 && ki > 0.0);
        // A gain given is kept.
        let given = DriverGains {
            kp: Some(7.0),
            ..DriverGains::default()
        };
        assert_eq!(given.derived(CommandInterface::Position, 1.0).kp, Some(7.0));
    }

    #[test]
    fn a_sampled_loop_holds_its_output_and_a_held_drive_stops_the_integral() {
        let gains = DriverGains {
            kp: Some(1.0),
            ki: Some(10.0),
            kd: Some(0.0),
            bandwidth: None,
            rate: Some(250.0),
        };
        let mut l = DriverLoop::new(CommandInterface::Velocity, &gains, 1e-3);
        let first = l.desired(0, 2.0, (0.0, 0.0), 1e-3, 0.0);
        assert_eq!(first, (2.0, 0.0));
        // Held over the period's next three plant steps, whatever the rate does.
        assert_eq!(l.desired(1, 2.0, (0.0, 1.0), 1e-3, 0.0), first);
        assert!((l.integral - 2.0 * 4e-3).abs() < 1e-15);
        // At a limit in the error's direction, the integral stays.
        let mut c = DriverLoop::new(CommandInterface::Velocity, &DriverGains::default(), 1e-3);
        c.desired(0, 1.0, (0.0, 0.0), 1e-3, 1.0);
        assert_eq!(c.integral, 0.0);
    }
}
