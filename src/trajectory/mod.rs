//! Desired end-effector trajectories with exact first and second derivatives.
//!
//! A [`Trajectory`] gives each world axis (x, y, z) as a sum of [`Term`]s: constants, ramps
//! (lines), sinusoids and arcs (an arc adds a circle's cosine to x and sine to y). Every report
//! trajectory is such a sum, e.g. Chapter 4 Sim. I is `x = 1.0528 + t/10`, `y = 0`,
//! `z = 0.5125 + 0.1 sin(πt/6)`.

mod sampled;

pub use sampled::{SampledPath, SampledPathError};

use nalgebra::Vector3;
use serde::Deserialize;

/// One additive term of a trajectory axis.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Term {
    /// `value`.
    Constant {
        /// m.
        value: f64,
    },
    /// `rate · t` (a line when combined with a constant).
    Ramp {
        /// m/s.
        rate: f64,
    },
    /// `amplitude · sin(frequency · t + phase)`.
    Sine {
        /// m.
        amplitude: f64,
        /// rad/s.
        frequency: f64,
        /// rad.
        #[serde(default)]
        phase: f64,
    },
    /// `amplitude · cos(frequency · t + phase)`.
    Cosine {
        /// m.
        amplitude: f64,
        /// rad/s.
        frequency: f64,
        /// rad.
        #[serde(default)]
        phase: f64,
    },
}

impl Term {
    /// `value` (m).
    pub fn constant(value: f64) -> Self {
        Term::Constant { value }
    }

    /// `rate · t` (m/s).
    pub fn ramp(rate: f64) -> Self {
        Term::Ramp { rate }
    }

    /// `amplitude · sin(frequency · t)` (m, rad/s).
    pub fn sine(amplitude: f64, frequency: f64) -> Self {
        Term::Sine {
            amplitude,
            frequency,
            phase: 0.0,
        }
    }

    /// Value, first and second time derivative at `t`.
    pub fn evaluate(&self, t: f64) -> (f64, f64, f64) {
        match *self {
            Term::Constant { value } => (value, 0.0, 0.0),
            Term::Ramp { rate } => (rate * t, rate, 0.0),
            Term::Sine {
                amplitude: a,
                frequency: w,
                phase,
            } => {
                let (s, c) = (w * t + phase).sin_cos();
                (a * s, a * w * c, -a * w * w * s)
            }
            Term::Cosine {
                amplitude: a,
                frequency: w,
                phase,
            } => {
                let (s, c) = (w * t + phase).sin_cos();
                (a * c, -a * w * s, -a * w * w * c)
            }
        }
    }
}

/// A horizontal circular arc: adds `radius · cos(rate · t + start)` to x and
/// `radius · sin(rate · t + start)` to y (counter-clockwise for a positive rate).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Arc {
    /// m.
    pub radius: f64,
    /// Angular rate, rad/s.
    pub rate: f64,
    /// Start angle, rad.
    #[serde(default)]
    pub start: f64,
}

/// Desired position, velocity and acceleration at one instant (world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Desired {
    /// Position, m.
    pub position: Vector3<f64>,
    /// Velocity, m/s.
    pub velocity: Vector3<f64>,
    /// Acceleration, m/s².
    pub acceleration: Vector3<f64>,
}

/// A trajectory: per-axis sums of terms, plus arcs.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Trajectory {
    /// Terms of the x coordinate, summed.
    #[serde(default)]
    pub x: Vec<Term>,
    /// Terms of the y coordinate, summed.
    #[serde(default)]
    pub y: Vec<Term>,
    /// Terms of the z coordinate, summed.
    #[serde(default)]
    pub z: Vec<Term>,
    /// Horizontal circles, each added to x and y.
    #[serde(default)]
    pub arc: Vec<Arc>,
    /// Points to pass through at given times, added to the terms: a quintic (minimum-jerk)
    /// segment between consecutive points, at rest at each (so the path is C² and stops at
    /// every point); before the first point it holds the first, after the last the last.
    #[serde(default)]
    pub waypoints: Vec<Waypoint>,
    /// A CSV file of sampled points (columns `t, x, y, z`; relative to the scenario file), added
    /// to the terms as a clamped cubic spline ([`SampledPath`]); a scenario reads it into
    /// [`Trajectory::samples`].
    #[serde(default)]
    pub csv: Option<std::path::PathBuf>,
    /// The points of [`Trajectory::csv`], once read.
    #[serde(skip)]
    pub samples: Option<SampledPath>,
    /// Whether the trajectory is relative to the end effector's initial position (a scenario
    /// adds that position as [`Trajectory::origin`]).
    #[serde(default)]
    pub relative: bool,
    /// A constant added to every point (the initial end-effector position of a relative
    /// trajectory; zero otherwise).
    #[serde(skip)]
    pub origin: Vector3<f64>,
}

/// A point a trajectory passes through at time `t`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Time, s.
    pub t: f64,
    /// Position, m.
    pub x: f64,
    /// Position, m.
    pub y: f64,
    /// Position, m.
    pub z: f64,
}

/// The minimum-jerk blend `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` on `τ ∈ [0, 1]` with its first and second
/// derivatives in τ: zero rate and acceleration at both ends.
fn minimum_jerk(tau: f64) -> (f64, f64, f64) {
    let (t2, t3) = (tau * tau, tau * tau * tau);
    (
        t3 * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 * (1.0 - tau) * (1.0 - tau),
        60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau),
    )
}

impl Trajectory {
    /// The same path run `s` times faster: every rate and frequency times `s` (so the point
    /// reached at time t / s is the one the original reaches at t).
    pub fn scale_speed(&mut self, s: f64) {
        for term in self.x.iter_mut().chain(&mut self.y).chain(&mut self.z) {
            match term {
                Term::Constant { .. } => {}
                Term::Ramp { rate } => *rate *= s,
                Term::Sine { frequency, .. } | Term::Cosine { frequency, .. } => *frequency *= s,
            }
        }
        for arc in &mut self.arc {
            arc.rate *= s;
        }
        for w in &mut self.waypoints {
            w.t /= s;
        }
        if let Some(path) = &mut self.samples {
            path.scale_speed(s);
        }
    }

    /// A trajectory of per-axis sums (no arcs).
    pub fn new(x: Vec<Term>, y: Vec<Term>, z: Vec<Term>) -> Self {
        Self {
            x,
            y,
            z,
            ..Self::default()
        }
    }

    /// The desired point at time `t`.
    pub fn at(&self, t: f64) -> Desired {
        let mut d = Desired {
            position: self.origin,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
        };
        let point = |w: &Waypoint| Vector3::new(w.x, w.y, w.z);
        match self.waypoints.as_slice() {
            [] => {}
            [first, ..] if t <= first.t => d.position += point(first),
            [.., last] if t >= last.t => d.position += point(last),
            points => {
                let k = points.partition_point(|w| w.t <= t).max(1) - 1;
                let (a, b) = (&points[k], &points[k + 1]);
                let span = b.t - a.t;
                let (s, ds, dds) = minimum_jerk((t - a.t) / span);
                let step = point(b) - point(a);
                d.position += point(a) + step * s;
                d.velocity += step * (ds / span);
                d.acceleration += step * (dds / (span * span));
            }
        }
        for (axis, terms) in [&self.x, &self.y, &self.z].into_iter().enumerate() {
            for term in terms {
                let (p, v, a) = term.evaluate(t);
                d.position[axis] += p;
                d.velocity[axis] += v;
                d.acceleration[axis] += a;
            }
        }
        for arc in &self.arc {
            let x = Term::Cosine {
                amplitude: arc.radius,
                frequency: arc.rate,
                phase: arc.start,
            };
            let y = Term::Sine {
                amplitude: arc.radius,
                frequency: arc.rate,
                phase: arc.start,
            };
            for (axis, term) in [(0, x), (1, y)] {
                let (p, v, a) = term.evaluate(t);
                d.position[axis] += p;
                d.velocity[axis] += v;
                d.acceleration[axis] += a;
            }
        }
        if let Some(path) = &self.samples {
            let (p, v, a) = path.at(t);
            d.position += p;
            d.velocity += v;
            d.acceleration += a;
        }
        d
    }

    /// The first value that is not a finite number, named (`x term 2 (sine): amplitude = NaN`),
    /// if there is one.
    pub fn first_not_finite(&self) -> Option<String> {
        for (axis, terms) in [("x", &self.x), ("y", &self.y), ("z", &self.z)] {
            for (k, term) in terms.iter().enumerate() {
                let fields: Vec<(&str, f64)> = match *term {
                    Term::Constant { value } => vec![("value", value)],
                    Term::Ramp { rate } => vec![("rate", rate)],
                    Term::Sine {
                        amplitude,
                        frequency,
                        phase,
                    }
                    | Term::Cosine {
                        amplitude,
                        frequency,
                        phase,
                    } => vec![
                        ("amplitude", amplitude),
                        ("frequency", frequency),
                        ("phase", phase),
                    ],
                };
                let kind = match term {
                    Term::Constant { .. } => "constant",
                    Term::Ramp { .. } => "ramp",
                    Term::Sine { .. } => "sine",
                    Term::Cosine { .. } => "cosine",
                };
                if let Some((name, value)) = fields.iter().find(|(_, v)| !v.is_finite()) {
                    return Some(format!("{axis} term {} ({kind}): {name} = {value}", k + 1));
                }
            }
        }
        for (k, a) in self.arc.iter().enumerate() {
            for (name, value) in [("radius", a.radius), ("rate", a.rate), ("start", a.start)] {
                if !value.is_finite() {
                    return Some(format!("arc {}: {name} = {value}", k + 1));
                }
            }
        }
        for (k, w) in self.waypoints.iter().enumerate() {
            for (name, value) in [("t", w.t), ("x", w.x), ("y", w.y), ("z", w.z)] {
                if !value.is_finite() {
                    return Some(format!("waypoint {}: {name} = {value}", k + 1));
                }
            }
        }
        None
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.first_not_finite().is_none()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report_ch3_iii() -> Trajectory {
        // (3 + sin t, 3 + cos t, 0.3 + 0.1 sin(πt/2))
        let pi = std::f64::consts::PI;
        Trajectory {
            x: vec![
                Term::Constant { value: 3.0 },
                Term::Sine {
                    amplitude: 1.0,
                    frequency: 1.0,
                    phase: 0.0,
                },
            ],
            y: vec![
                Term::Constant { value: 3.0 },
                Term::Cosine {
                    amplitude: 1.0,
                    frequency: 1.0,
                    phase: 0.0,
                },
            ],
            z: vec![
                Term::Constant { value: 0.3 },
                Term::Sine {
                    amplitude: 0.1,
                    frequency: pi / 2.0,
                    phase: 0.0,
                },
            ],
            arc: vec![Arc {
                radius: 0.2,
                rate: -0.7,
                start: 0.3,
            }],
            ..Trajectory::default()
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let trajectory = report_ch3_iii();
        let h = 1e-5;
        for k in 0..50 {
            let t = 0.37 * k as f64;
            let d = trajectory.at(t);
            let (p, m) = (trajectory.at(t + h), trajectory.at(t - h));
            let v = (p.position - m.position) / (2.0 * h);
            let a = (p.velocity - m.velocity) / (2.0 * h);
            assert!((v - d.velocity).norm() < 1e-8, "velocity at {t}");
            assert!((a - d.acceleration).norm() < 1e-8, "acceleration at {t}");
            let a2 = (p.position - 2.0 * d.position + m.position) / (h * h);
            assert!(
                (a2 - d.acceleration).norm() < 1e-4,
                "second difference at {t}"
            );
        }
    }

    #[test]
    fn values_are_the_report_formulas() {
        let d = report_ch3_iii().at(1.2);
        let t: f64 = 1.2;
        let arc_x = 0.2 * (-0.7 * t + 0.3).cos();
        let arc_y = 0.2 * (-0.7 * t + 0.3).sin();
        assert!((d.position.x - (3.0 + t.sin() + arc_x)).abs() < 1e-15);
        assert!((d.position.y - (3.0 + t.cos() + arc_y)).abs() < 1e-15);
        assert!(
            (d.position.z - (0.3 + 0.1 * (std::f64::consts::PI * t / 2.0).sin())).abs() < 1e-15
        );
    }
}
