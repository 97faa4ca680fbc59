//! The baseline controller for any robot: the platform tracks a commanded twist (v, ω), as
//! ros2_control's diff-drive controller takes velocity commands, while the arm and every other
//! joint hold their initial posture; both through the nominal reduced model (computed torque).
//!
//! With the commanded wheel rates φ'_d from the rolling kinematics (`K` of
//! [`Model::base_from_wheels`]: `(v, ω) = K_{x,θ} φ'`), the reduced accelerations asked are
//! `φ''_c = k_w (φ'_d − φ')` for the wheels and `q''_c = ω_n² (q_0 − q) − 2 ω_n q'` for every other
//! joint (critically damped at ω_n), and the torques `τ = M_r(q) ν''_c + b_r(q, ν)` of the
//! nominal reduced model, which include gravity compensation and the joints' `<dynamics>` (a
//! wheel's friction in the direction of its measured and commanded rates together, so that a
//! wheel held by stiction starts). Torques are saturated at the
//! URDF's effort limits, as the task-space controller's are (the loop's torque limit then never
//! stops the run; `twist_saturated` logs how many joints were saturated each step), and the
//! commanded twist ramps towards the script's at an acceleration limit `(a_max, α_max)`:
//! `max_acceleration` if given (`[inf, inf]`: the script's steps as they are), else derived from
//! the robot at its initial configuration. With `u_v = K⁻¹ (1, 0)` and `u_ω = K⁻¹ (0, 1)` the
//! wheel accelerations of a unit linear and angular acceleration, each joint i needs
//! `|(M_r)_(i,wheels) u|` per unit, and has `τ_max,i − |b_r,i(q_0)|` left after holding gravity;
//! the limit is half of the smallest ratio over the joints that can hold themselves:
//!
//! `a_max = ½ min_i (τ_max,i − |b_r,i|) / |(M_r u_v)_i|` (and α_max alike),
//!
//! the other half kept for the feedback. The forward limit also stays below half the static
//! tip-over acceleration: with the centre of mass at height `h` and `d` ahead of the support
//! polygon's rear edge and behind its front edge (the smaller, on the line through it along the
//! platform's x axis), an acceleration `a` moves the centre of pressure by `a h / g`, so
//!
//! `a_max ≤ ½ g d / h`,
//!
//! which a light robot without effort limits (whose effort bound is infinite) would pass at its
//! first stop. Both limits also stay below half of what each driven wheel's contact can carry:
//! wheel k, carrying `N_k` at rest (the unilateral split of the weight over the supports), gives
//! at most `μ N_k` of friction, and of its torque per unit acceleration `(M_r u)_k` the part
//! `J_k u_k` spins the wheel itself (`J_k` its inertia about the axle), so
//!
//! `a_max ≤ ½ μ N_k r / |(M_r u_v)_k − J_k (u_v)_k|` (and `α_max` alike with `u_ω`),
//!
//! `½ μ g N_k / (W / 2)` for a straight start of a symmetric robot. Beyond it the wheels slide,
//! the no-slip model stops holding, and a light wheel, no longer held by the ground, spins up
//! within a step: the bound that keeps light wheels' dynamics followable at the step. `μ` is
//! the scenario's wheel–ground friction (the smaller of `[rapier] friction` and `[slip] mu`).
//! The yaw limit keeps each wheel's contact within the forward one,
//! `α_max ≤ a_max / (b / 2)` with `b` the track, and below half the static tip-over yaw
//! acceleration: a yaw acceleration α about the axle's centre accelerates the centre of mass,
//! at `r` from it, by `α r` across `r`, so `α_max ≤ ½ g d_⊥ / (h r)` with `d_⊥` the distance
//! to the polygon's edge that way; the wheels' friction carries that sideways acceleration too
//! (frictionless casters carry none), so `α_max ≤ ½ μ g N_w / (W r)`. Logged as
//! `twist_accel_limit_v`, `twist_accel_limit_omega`; the summary's `controller_notes` say which
//! bound set the limit.

use super::{configuration, ControlError, Controller};
use crate::log::{RowSink, SchemaBuilder, Signal, SignalKind, SignalRange};
use crate::model::{Data, Model, FRICTION_VELOCITY};
use crate::nonholonomic::{reduced_dynamics, ReducedData};
use crate::sensing::Sensed;
use crate::trajectory::Desired;
use nalgebra::{DVector, Matrix2, Vector2, Vector3};
use serde::Deserialize;

/// One segment of a twist script: from time `t` on (until the next), the platform's forward
/// speed `v` (m/s) and yaw rate `omega` (rad/s).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TwistCommand {
    /// Start of the segment, s.
    pub t: f64,
    /// Forward speed, m/s.
    pub v: f64,
    /// Yaw rate, rad/s.
    #[serde(default)]
    pub omega: f64,
}

/// Gains of the twist controller.
#[derive(Clone, Debug, PartialEq)]
pub struct TwistGains {
    /// The twist script, by start time.
    pub script: Vec<TwistCommand>,
    /// Bandwidth of the wheel-rate loop k_w, 1/s.
    pub wheel_bandwidth: f64,
    /// Natural frequency ω_n of the posture hold, rad/s.
    pub posture_frequency: f64,
    /// Largest rate of change of the commanded twist, `[m/s², rad/s²]` (`inf`: the script's
    /// steps as they are; none: derived from the effort limits and the robot's inertia).
    pub max_acceleration: Option<[f64; 2]>,
    /// What the wheels are commanded: torques (effort, the default) or the ramped twist's
    /// wheel rates (velocity), for a drivetrain's velocity loop.
    pub wheel_interface: crate::drivetrain::CommandInterface,
}

impl Default for TwistGains {
    /// Standing still, wheel loop at 10/s, posture held at 5 rad/s.
    fn default() -> Self {
        Self {
            script: Vec::new(),
            wheel_bandwidth: 10.0,
            posture_frequency: 5.0,
            max_acceleration: None,
            wheel_interface: crate::drivetrain::CommandInterface::Effort,
        }
    }
}

/// The twist controller with its nominal model.
pub struct Twist {
    model: Model,
    data: Data,
    reduced: ReducedData,
    gains: TwistGains,
    /// `(v, ω)` per unit wheel rates, inverted.
    wheels_from_twist: Matrix2<f64>,
    posture: Option<DVector<f64>>,
    /// The reduced accelerations commanded (scratch).
    acceleration: DVector<f64>,
    command: Vector2<f64>,
    measured: Vector2<f64>,
    /// The time of the last command (for the acceleration limit) and the saturated joints.
    last_time: Option<f64>,
    /// The acceleration limit `(a_max, α_max)`, given or derived at the first step.
    limit: Option<Vector2<f64>>,
    /// Which bound set `limit`, for the summary.
    limit_note: Option<String>,
    /// The robot's supports, for the tip-over bound on the derived forward limit.
    supports: Option<crate::stability::Supports>,
    /// The wheel–ground friction coefficient, for the traction bound on the derived limit.
    ground_friction: Option<f64>,
    saturated: usize,
    /// Commanded and measured (v, ω), once declared, and the saturation count.
    twist_signals: SignalRange,
    saturation_signal: Option<crate::log::SignalId>,
    limit_signals: Option<[crate::log::SignalId; 2]>,
}

impl Twist {
    /// A controller on the nominal `model`; the script is sorted by time.
    pub fn new(model: Model, mut gains: TwistGains) -> Result<Self, ControlError> {
        let k = &model.base_from_wheels;
        let twist_from_wheels = Matrix2::new(k[(0, 0)], k[(0, 1)], k[(2, 0)], k[(2, 1)]);
        let wheels_from_twist =
            twist_from_wheels
                .try_inverse()
                .ok_or_else(|| ControlError::Unsuitable {
                    reason: format!(
                "{}: the wheels cannot command a forward speed and a yaw rate independently",
                model.name
            ),
                })?;
        for (name, value) in [
            ("wheel_bandwidth", gains.wheel_bandwidth),
            ("posture_frequency", gains.posture_frequency),
        ] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(ControlError::Unsuitable {
                    reason: format!(
                        "the twist controller's {name} = {value}: give a rate ≥ 0 in 1/s"
                    ),
                });
            }
        }
        if gains
            .script
            .iter()
            .any(|c| !(c.t.is_finite() && c.v.is_finite() && c.omega.is_finite()))
        {
            return Err(ControlError::Unsuitable {
                reason: "the twist script has a value that is not finite".to_string(),
            });
        }
        if let Some(a) = gains.max_acceleration {
            if !a.iter().all(|x| *x > 0.0) {
                return Err(ControlError::Unsuitable {
                    reason: format!(
                        "the twist controller's max_acceleration = {a:?}: give [m/s², rad/s²], \
                         both > 0 (inf for no limit), or leave it out to derive it from the robot"
                    ),
                });
            }
        }
        gains.script.sort_by(|a, b| a.t.total_cmp(&b.t));
        Ok(Self {
            twist_signals: SignalRange::default(),
            saturation_signal: None,
            limit_signals: None,
            last_time: None,
            limit: gains.max_acceleration.map(Vector2::from),
            limit_note: gains.max_acceleration.map(|a| {
                format!("acceleration limit {a:?} (m/s², rad/s²), as the scenario gives it")
            }),
            supports: None,
            ground_friction: None,
            saturated: 0,
            data: Data::new(&model),
            reduced: ReducedData::new(&model),
            gains,
            wheels_from_twist,
            posture: None,
            acceleration: DVector::zeros(model.nu()),
            command: Vector2::zeros(),
            measured: Vector2::zeros(),
            model,
        })
    }

    /// The controller with the robot's supports known: its derived forward acceleration limit
    /// then also stays below half the static tip-over acceleration (module documentation).
    pub fn with_supports(mut self, supports: crate::stability::Supports) -> Self {
        self.supports = Some(supports);
        self
    }

    /// The controller with the wheel–ground friction coefficient μ known: its derived forward
    /// acceleration limit then also stays below half the traction limit (module documentation).
    /// Needs the supports ([`Twist::with_supports`]) too.
    pub fn with_ground_friction(mut self, mu: f64) -> Self {
        self.ground_friction = (mu.is_finite() && mu > 0.0).then_some(mu);
        self
    }

    /// The acceleration limit `(a_max, α_max)` derived at `(q, ν)` (module documentation), and
    /// the sentence that says which bound set it.
    fn derived_limit(&mut self, q: &DVector<f64>, nu: &DVector<f64>) -> (Vector2<f64>, String) {
        // The traction bounds' data, when μ and the supports are known: μ, each driven wheel's
        // share of the weight at rest (the unilateral split over the supports), and its own
        // inertia about its axle (with whatever it carries), whose share of the wheel torque
        // spins the wheel and goes through no contact.
        let traction = match (self.ground_friction, self.supports.as_ref()) {
            (Some(mu), Some(supports)) => {
                wheel_shares_of_weight(&self.model, &mut self.data, q, supports).map(|shares| {
                    let full = crate::model::crba(&self.model, &mut self.data, q);
                    let spin = self
                        .model
                        .wheels
                        .each_ref()
                        .map(|w| full[(w.coordinate, w.coordinate)]);
                    (mu, shares, spin)
                })
            }
            _ => None,
        };
        let weight = self.model.total_mass() * self.model.gravity.norm();
        let grade = Grade::of(&self.model.gravity);
        reduced_dynamics(&self.model, &mut self.data, &mut self.reduced, q, nu);
        let m = &self.reduced.mass_matrix;
        let mut limit = [f64::INFINITY; 2];
        let mut by = [None::<usize>; 2];
        // The wheel whose contact set a limit, with its μ N r and its load N.
        let mut traction_by = [None::<(usize, f64, f64)>; 2];
        for (axis, unit) in [Vector2::x(), Vector2::y()].into_iter().enumerate() {
            let wheels = self.wheels_from_twist * unit;
            for (i, &c) in self.model.reduced_coordinates.iter().enumerate() {
                let per_unit = (m[(i, 0)] * wheels.x + m[(i, 1)] * wheels.y).abs();
                let left = self.model.effort_limits[c] - self.reduced.bias[i].abs();
                if per_unit > 0.0 && left > 0.0 && 0.5 * left / per_unit < limit[axis] {
                    limit[axis] = 0.5 * left / per_unit;
                    by[axis] = Some(c);
                    traction_by[axis] = None;
                }
                // A wheel whose contact must carry more than μ N: the torque through the
                // contact, r F = τ − J φ'', the wheel's torque less what spins the wheel itself.
                let wheel = self.model.wheels.iter().position(|w| w.coordinate == c);
                if let (Some(k), Some((mu, shares, spin))) = (wheel, traction) {
                    let signed = m[(i, 0)] * wheels.x + m[(i, 1)] * wheels.y;
                    let contact = (signed - spin[k] * wheels[k]).abs();
                    let load = shares[k] * weight * grade.cos;
                    // On a grade the wheels also hold the weight's part along the ground (in
                    // proportion to their loads, facing any way): what is left accelerates.
                    let held = shares[k] / (shares[0] + shares[1]) * weight * grade.sin;
                    let carried = (mu * load - held).max(0.0) * self.model.wheels[k].radius;
                    if contact > 0.0 && 0.5 * carried / contact < limit[axis] {
                        limit[axis] = 0.5 * carried / contact;
                        traction_by[axis] = Some((k, carried, load));
                    }
                }
            }
        }
        let traction_note = |axis: usize, model: &Model| {
            let mu = traction.map_or(0.0, |t| t.0);
            traction_by[axis].map(|(k, carried, load)| {
                format!(
                    "half what {}'s contact can carry, μ N r = {carried:.3} N m of the torque that \
                     does not spin the wheel itself, its static load N = {load:.1} N at μ = {mu}",
                    model.coordinate_names[model.wheels[k].coordinate],
                )
            })
        };
        let effort = |axis: usize| match by[axis] {
            Some(c) => format!(
                "half what {}'s effort limit leaves",
                self.model.coordinate_names[c]
            ),
            None => "no effort limit".to_string(),
        };
        let mut forward = format!(
            "{:.3} m/s² ({})",
            limit[0],
            traction_note(0, &self.model).unwrap_or_else(|| effort(0))
        );
        if let Some(tip) = self
            .supports
            .as_ref()
            .and_then(|s| tip_acceleration(&self.model, &mut self.data, q, s, Vector2::x()))
        {
            if 0.5 * tip.acceleration < limit[0] {
                limit[0] = 0.5 * tip.acceleration;
                forward = format!(
                    "{:.3} m/s² (half the static tip-over acceleration g d / h = {:.3} m/s², the \
                     centre of mass {:.1} mm from the support polygon's {} edge at {:.1} mm \
                     height; {})",
                    limit[0],
                    tip.acceleration,
                    tip.distance * 1e3,
                    tip.edge,
                    tip.height * 1e3,
                    effort(0)
                );
            }
        }
        // No wheel's contact accelerates faster in a turn than the forward limit allows.
        let mut yaw = traction_note(1, &self.model).unwrap_or_else(|| effort(1));
        let half_track = 0.5 * (self.model.wheels[0].center - self.model.wheels[1].center).norm();
        if limit[0].is_finite() && half_track > 0.0 && limit[0] / half_track < limit[1] {
            limit[1] = limit[0] / half_track;
            yaw = format!(
                "the forward limit at each wheel, a_max / (track / 2) with a {:.1} mm track",
                2e3 * half_track
            );
        }
        // A yaw acceleration α about the axle's centre accelerates the centre of mass by α r
        // across its arm r: half the static tip-over acceleration that way bounds α too.
        let center = 0.5 * (self.model.wheels[0].center + self.model.wheels[1].center);
        let arm = platform_center_of_mass(&self.model, &mut self.data, q).xy() - center.xy();
        if arm.norm() > 0.0 {
            let across = Vector2::new(-arm.y, arm.x) / arm.norm();
            if let Some(tip) = self
                .supports
                .as_ref()
                .and_then(|s| tip_acceleration(&self.model, &mut self.data, q, s, across))
            {
                let bound = 0.5 * tip.acceleration / arm.norm();
                if bound < limit[1] {
                    limit[1] = bound;
                    yaw = format!(
                        "half the static tip-over yaw acceleration g d / (h r) = {:.3} rad/s², \
                         the centre of mass {:.1} mm from the support polygon's edge across its \
                         {:.1} mm arm from the axle's centre, at {:.1} mm height",
                        2.0 * bound,
                        tip.distance * 1e3,
                        arm.norm() * 1e3,
                        tip.height * 1e3
                    );
                }
            }
        }
        // The wheels' friction also carries the centre of mass's sideways acceleration α r in a
        // yaw acceleration (the casters carry none): half the traction limit that way bounds α.
        if let (Some((mu, shares, _)), true) = (traction, arm.norm() > 0.0) {
            let share = shares[0] + shares[1];
            let bound = 0.5 * mu * self.model.gravity.norm() * share / arm.norm();
            if bound < limit[1] {
                limit[1] = bound;
                yaw = format!(
                    "half the traction limit μ g N_w / (W r) = {:.3} rad/s² on the centre of \
                     mass's sideways acceleration, its arm r = {:.1} mm from the axle's centre, \
                     the driven wheels carrying {:.1} % of the weight at μ = {}",
                    2.0 * bound,
                    arm.norm() * 1e3,
                    share * 100.0,
                    mu
                );
            }
        }
        let note = format!(
            "twist ramp: forward acceleration limited to {forward}; yaw acceleration to {:.3} \
             rad/s² ({yaw}); set [controller] max_acceleration to choose them",
            limit[1],
        );
        (Vector2::from(limit), note)
    }

    /// The acceleration limit `(a_max, α_max)` in use (given, or derived at the first step).
    pub fn acceleration_limit(&self) -> Option<[f64; 2]> {
        self.limit.map(|l| [l.x, l.y])
    }

    /// The commanded twist `(v, ω)` at time `t` (zero before the first segment).
    pub fn command_at(&self, t: f64) -> Vector2<f64> {
        self.gains
            .script
            .iter()
            .rev()
            .find(|c| c.t <= t + 1e-12)
            .map_or(Vector2::zeros(), |c| Vector2::new(c.v, c.omega))
    }
}

impl Controller for Twist {
    fn control_into(
        &mut self,
        sensed: &Sensed,
        _desired: &Desired,
        _period: f64,
        tau: &mut DVector<f64>,
    ) -> Result<(), ControlError> {
        let (q, nu) = (&sensed.q, &sensed.nu);
        let target = self.command_at(sensed.time);
        if self.limit.is_none() {
            let (limit, note) = self.derived_limit(q, nu);
            self.limit = Some(limit);
            self.limit_note = Some(note);
        }
        let limit = self.limit.unwrap_or_else(|| Vector2::repeat(f64::INFINITY));
        self.command = match self.last_time {
            _ if limit.iter().all(|a| a.is_infinite()) => target,
            Some(last) => {
                let dt = sensed.time - last;
                let step =
                    |c: f64, goal: f64, limit: f64| c + (goal - c).clamp(-limit * dt, limit * dt);
                Vector2::new(
                    step(self.command.x, target.x, limit.x),
                    step(self.command.y, target.y, limit.y),
                )
            }
            None => Vector2::zeros(),
        };
        self.last_time = Some(sensed.time);
        let posture = self.posture.get_or_insert_with(|| {
            DVector::from_iterator(
                self.model.nu(),
                self.model.reduced_coordinates.iter().map(|&c| q[c]),
            )
        });
        let wheel_rates = self.wheels_from_twist * self.command;
        let k = &self.model.base_from_wheels;
        self.measured = Vector2::new(
            k[(0, 0)] * nu[0] + k[(0, 1)] * nu[1],
            k[(2, 0)] * nu[0] + k[(2, 1)] * nu[1],
        );
        let (kw, wn) = (self.gains.wheel_bandwidth, self.gains.posture_frequency);
        let nu_ddot = &mut self.acceleration;
        for i in 0..self.model.nu() {
            nu_ddot[i] = if i < 2 {
                kw * (wheel_rates[i] - nu[i])
            } else {
                let c = self.model.reduced_coordinates[i];
                wn * wn * (posture[i] - q[c]) - 2.0 * wn * nu[i]
            };
        }
        reduced_dynamics(&self.model, &mut self.data, &mut self.reduced, q, nu);
        // The wheels' nominal friction in the direction of the measured and the commanded rate
        // together, `f tanh((φ' + φ'_d)/ε)`: at a standstill `f tanh(φ'/ε)` is zero and a wheel
        // that sticks would never start; while it turns, the measured rate is the friction's.
        for (i, commanded) in wheel_rates.iter().enumerate() {
            let c = self.model.reduced_coordinates[i];
            let friction = self.model.joint_friction[c];
            if friction > 0.0 {
                self.reduced.bias[i] += friction
                    * (((nu[i] + commanded) / FRICTION_VELOCITY).tanh()
                        - (nu[i] / FRICTION_VELOCITY).tanh());
            }
        }
        // τ = M_ν ν'' + h_ν
        self.reduced.mass_matrix.mul_to(nu_ddot, tau);
        *tau += &self.reduced.bias;
        if tau.iter().any(|t| !t.is_finite()) {
            return Err(ControlError::NotFinite {
                time: sensed.time,
                what: "torque".into(),
                configuration: configuration(&self.model.coordinate_names, q),
            });
        }
        // Saturated at the effort limits (as the task-space controller does).
        self.saturated = 0;
        let velocity = self.gains.wheel_interface == crate::drivetrain::CommandInterface::Velocity;
        for (i, (t, &c)) in tau
            .iter_mut()
            .zip(&self.model.reduced_coordinates)
            .enumerate()
        {
            // Through velocity interfaces the wheels take their rates: their drivetrain's loop
            // and limits make the torque.
            if velocity && i < 2 {
                *t = wheel_rates[i];
                continue;
            }
            let limit = self.model.effort_limits[c];
            if t.abs() > limit {
                *t = t.clamp(-limit, limit);
                self.saturated += 1;
            }
        }
        Ok(())
    }

    fn declare_signals(&mut self, schema: &mut SchemaBuilder) {
        let twist = |name: &str, unit: &str, desired, angular| {
            Signal::new(name, unit, SignalKind::PlatformTwist { desired, angular })
        };
        self.twist_signals = schema.declare_range([
            twist("twist_v_des", "m/s", true, false),
            twist("twist_omega_des", "rad/s", true, true),
            twist("twist_v", "m/s", false, false),
            twist("twist_omega", "rad/s", false, true),
        ]);
        self.saturation_signal = Some(schema.declare("twist_saturated", "1", SignalKind::Internal));
        self.limit_signals = Some([
            schema.declare("twist_accel_limit_v", "m/s^2", SignalKind::Internal),
            schema.declare("twist_accel_limit_omega", "rad/s^2", SignalKind::Internal),
        ]);
    }

    fn tracks(&self) -> crate::log::Tracking {
        crate::log::Tracking::PlatformTwist
    }

    fn command_interface(&self, j: usize) -> crate::drivetrain::CommandInterface {
        if j < 2 {
            self.gains.wheel_interface
        } else {
            crate::drivetrain::CommandInterface::Effort
        }
    }

    fn notes(&self) -> Vec<String> {
        self.limit_note.iter().cloned().collect()
    }

    fn write_signals(&self, row: &mut RowSink) {
        row.write_range(
            self.twist_signals,
            [
                self.command.x,
                self.command.y,
                self.measured.x,
                self.measured.y,
            ],
        );
        if let Some(id) = self.saturation_signal {
            row.write(id, self.saturated as f64);
        }
        if let (Some([v, w]), Some(limit)) = (self.limit_signals, self.limit) {
            row.write(v, limit.x);
            row.write(w, limit.y);
        }
    }
}

/// The static tip-over acceleration of a robot at rest in posture `q` on `supports` along a
/// direction of the platform frame: the acceleration of the centre of mass, either way along
/// it, that moves the centre of pressure from below the centre of mass to the support
/// polygon's edge (the nearer, on the line through it along that direction), `a = g d / h`.
struct TipAcceleration {
    acceleration: f64,
    /// The centre of mass's distance from that edge, m.
    distance: f64,
    /// Its height above the ground, m.
    height: f64,
    /// `front` or `rear` along the direction.
    edge: &'static str,
}

/// The centre of mass in the platform frame (x forward, y left, from the platform origin) and
/// its height.
fn platform_center_of_mass(model: &Model, data: &mut Data, q: &DVector<f64>) -> Vector3<f64> {
    let com = crate::model::center_of_mass(model, data, q);
    let (s, c) = q[crate::model::PLATFORM_BODY].sin_cos();
    let (dx, dy) = (com.x - q[0], com.y - q[1]);
    Vector3::new(c * dx + s * dy, -s * dx + c * dy, com.z)
}

/// The share of the weight each driven wheel (the first two supports) carries at rest in posture
/// `q`: the unilateral split of the weight over the supports ([`crate::stability::loads`]).
/// `None` if the robot cannot stand on them.
/// The ground's slope as gravity in the plane's frame gives it (`[terrain] grade`): the
/// parts of the weight along (`sin α`) and into (`cos α`) the ground.
struct Grade {
    sin: f64,
    cos: f64,
}

impl Grade {
    fn of(gravity: &nalgebra::Vector3<f64>) -> Self {
        let g = gravity.norm();
        if gravity.x == 0.0 && gravity.y == 0.0 || g == 0.0 {
            return Self { sin: 0.0, cos: 1.0 };
        }
        Self {
            sin: gravity.xy().norm() / g,
            cos: -gravity.z / g,
        }
    }
}

fn wheel_shares_of_weight(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    supports: &crate::stability::Supports,
) -> Option<[f64; 2]> {
    if supports.points.len() < 2 {
        return None;
    }
    let com = platform_center_of_mass(model, data, q);
    let mut loads = Vec::with_capacity(supports.points.len());
    let split = crate::stability::loads::split(&supports.points, [1.0, com.y, -com.x], &mut loads);
    (split != crate::stability::loads::Split::Infeasible).then(|| [loads[0], loads[1]])
}

fn tip_acceleration(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    supports: &crate::stability::Supports,
    direction: Vector2<f64>,
) -> Option<TipAcceleration> {
    let hull: Vec<Vector2<f64>> = crate::stability::convex_hull(&supports.points)
        .into_iter()
        .map(|i| supports.points[i])
        .collect();
    if hull.len() < 3 {
        return None;
    }
    let com = platform_center_of_mass(model, data, q);
    let p = com.xy();
    // The line p + t u meets each edge a + s (b − a), s in [0, 1], at t = (a − p) × e / (u × e).
    let cross = |a: Vector2<f64>, b: Vector2<f64>| a.x * b.y - a.y * b.x;
    let (mut to_front, mut to_rear) = (f64::INFINITY, f64::INFINITY);
    for k in 0..hull.len() {
        let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
        let e = b - a;
        let denominator = cross(direction, e);
        if denominator == 0.0 {
            continue;
        }
        let along = cross(a - p, direction) / denominator;
        if !(0.0..=1.0).contains(&along) {
            continue;
        }
        let t = cross(a - p, e) / denominator;
        if t >= 0.0 {
            to_front = to_front.min(t);
        } else {
            to_rear = to_rear.min(-t);
        }
    }
    if !(to_front > 0.0 && to_rear > 0.0 && to_front.is_finite() && to_rear.is_finite())
        || com.z <= 0.0
    {
        return None;
    }
    let (distance, edge) = if to_front < to_rear {
        (to_front, "front")
    } else {
        (to_rear, "rear")
    };
    let g = model.gravity.norm();
    Some(TipAcceleration {
        acceleration: g * distance / com.z,
        distance,
        height: com.z,
        edge,
    })
}
