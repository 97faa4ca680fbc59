//! The slip plant (the report's Chapter 5): the platform free in the plane, each driven wheel
//! spinning as its own coordinate, the arm coupled through the full rigid-body model, and
//! Dugoff tyre forces at each wheel's contact point:
//!
//! `M(q) v' + h(q, v) = B τ + Σ_k J_c,k(q)ᵀ F_k`
//!
//! with `J_c,k` the Jacobian of wheel k's material point at the contact (3 × nv, world axes) and
//! `F_k` its horizontal tyre force. There is no rolling constraint: `q` and `v` are the full
//! model's coordinates and velocities (the planar base's three virtual joints, every joint), and
//! mimic joints follow their masters through a constant basis `v = P w` (w: base rates and the
//! reduced rates ν), so the equations solved are `Pᵀ M P w' = Pᵀ (B τ + Σ J_cᵀ F − h)`.
//!
//! **Tyre forces** (Dugoff, Fancher and Segel 1970; docs/ERRATA.md): with the slip ratio
//! κ = (r ω − V_x) / max(|V_x|, r |ω|) and the slip angle tan α = V_y / |V_x|,
//! `F_x0 = C_x κ / (1 + κ)`, `F_y0 = −C_y tan α / (1 + κ)`, `λ = μ F_z / (2 |F_0|)`,
//! `f(λ) = λ (2 − λ)` for λ < 1 and 1 otherwise, `F = f(λ) F_0`, so `|F| ≤ μ F_z` always.
//!
//! **Regularisation at low speed: a tyre relaxation length**, as vehicle simulators do
//! (Pacejka, *Tire and Vehicle Dynamics*, ch. 7). Slip is undefined at standstill and
//! `∂F/∂v_slip = C/|V|` is unbounded as the speed falls, so the slip is not read off the
//! velocities but carried as the deflection `u = (u_x, u_y)` of the contact patch against the
//! wheel, a spring of stiffness `k = C/σ` (σ the relaxation length) with carcass damping c:
//!
//! `u_x' = −v_sx − (V_ref / σ) u_x`, `u_y' = −v_sy − (|V_x| / σ) u_y`,
//! `F_lin = k u + c u'`, κ' = F_lin,x / C_x, tan α' = −F_lin,y / C_y,
//!
//! with `v_s` the contact point's slip velocity and `V_ref = max(|V_x|, r|ω|)`. In steady state
//! `F_lin` is exactly `(C_x κ, −C_y tan α)`, so the force is Dugoff's; at standstill the
//! deflection integrates the slip velocity, a damped spring that holds a robot at rest and
//! starts it from rest without a division by zero. While the patch slides, the deflection is
//! kept below the value whose linear force is 20 μ F_z (where Dugoff's force is 98.8 % of
//! μ F_z), as a brush model's deflection is bounded by sliding.
//!
//! **Normal loads** come from the robot's mass distribution with its posture and accelerations:
//! the vertical force and the two horizontal moments that the ground must exert for the motion
//! (the world's wrench on the base from RNEA at the state with the previous step's
//! accelerations) are shared among the supports, the two wheel contacts and each caster's lowest
//! point. Three supports are statically determinate; with more the loads are those of
//! equal-stiffness supports under a rigid platform (the least-norm solution). A support that
//! would pull is reported in the `load_*` signal as negative: the robot would tip.
//! Casters are frictionless.

use super::{
    ContactReading, ContactSignals, GroundReaction, Plant, PlantError, PlantKind, Sensed, Supports,
};
use crate::log::{named_values, RowSink, SchemaBuilder, SignalId, SignalKind, SlipDirection};
use crate::model::{
    forward_kinematics, kinematics, kinetic_energy, potential_energy, product_by_columns, rnea,
    Data, JointModel, Model, FIRST_JOINT, PLATFORM_BODY,
};
use crate::nonholonomic::{
    cholesky_solve_in_place, reduced_from_velocity_into, velocity_from_reduced_into,
};
use nalgebra::{DMatrix, DVector, Vector3};
use serde::Deserialize;
use std::borrow::Cow;

/// Settings of the slip plant (a scenario's `[slip]` table; a run's summary records them).
#[derive(Clone, Debug, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SlipSettings {
    /// Longitudinal slip stiffness C_x, N (per unit slip ratio); none: `load_stiffness` times
    /// each wheel's static load.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cx: Option<f64>,
    /// Cornering stiffness C_y, N/rad; none: `load_stiffness` times each wheel's static load.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cy: Option<f64>,
    /// κ of the tyre derived from the robot: `C = κ F_z` per wheel, with `F_z` its static load
    /// at the initial configuration (the unilateral split of the weight over the supports).
    pub load_stiffness: f64,
    /// Tyre–ground friction coefficient μ.
    pub mu: f64,
    /// Relaxation length σ, m (`None`: the wheel radius).
    pub relaxation_length: Option<f64>,
    /// Damping ratio of the carcass spring against half the robot's mass (1: critical).
    pub damping_ratio: f64,
}

/// κ of the default tyre, `C = κ F_z` per unit slip: the slip stiffness of a tyre scales with
/// its load, and ten times the load is the low end of what pneumatic tyres measure (their
/// normalised longitudinal and cornering stiffnesses are of the order of 10 to 20 per unit slip
/// or per radian), taken for the small rubber wheels of mobile robots.
pub const DEFAULT_LOAD_STIFFNESS: f64 = 10.0;

/// The most RK4 substeps the slip plant takes per step to keep a stiff tyre stable; a tyre that
/// needs more is refused with a tyre and a step that pass.
pub const MAX_RK4_SUBSTEPS: usize = 1000;

impl Default for SlipSettings {
    /// A tyre derived from the robot: `C_x = C_y = 10 F_z` per wheel, μ = 0.8, relaxation
    /// length the wheel radius, a critically damped carcass.
    fn default() -> Self {
        Self {
            cx: None,
            cy: None,
            load_stiffness: DEFAULT_LOAD_STIFFNESS,
            mu: 0.8,
            relaxation_length: None,
            damping_ratio: 1.0,
        }
    }
}

impl SlipSettings {
    /// The report's Chapter 5 tyre: C_x = C_y = 40034, μ = 0.8 (relaxation length the wheel
    /// radius and a critically damped carcass: mobman's choices). The report's scenarios give it
    /// in their `[slip]` tables.
    pub fn report() -> Self {
        Self {
            cx: Some(40034.0),
            cy: Some(40034.0),
            ..Self::default()
        }
    }

    /// `Ok` if every setting is in range, else the first that is not.
    pub fn check(&self) -> Result<(), PlantError> {
        let bad = |setting, value: f64, fix| {
            Err(PlantError::Setting {
                plant: "slip".into(),
                setting: Cow::Borrowed(setting),
                value: value.to_string(),
                fix: Cow::Borrowed(fix),
            })
        };
        for (setting, value) in [("cx", self.cx), ("cy", self.cy)] {
            if let Some(value) = value {
                if !(value > 0.0 && value.is_finite()) {
                    return bad(setting, value, "give a positive slip stiffness in N");
                }
            }
        }
        if !(self.load_stiffness > 0.0 && self.load_stiffness.is_finite()) {
            return bad(
                "load_stiffness",
                self.load_stiffness,
                "give a positive κ (slip stiffness per newton of load)",
            );
        }
        if !(self.mu >= 0.0 && self.mu.is_finite()) {
            return bad("mu", self.mu, "give μ ≥ 0");
        }
        if let Some(s) = self.relaxation_length {
            if !(s > 0.0 && s.is_finite()) {
                return bad("relaxation_length", s, "give a positive length in m");
            }
        }
        if !(self.damping_ratio >= 0.0 && self.damping_ratio.is_finite()) {
            return bad("damping_ratio", self.damping_ratio, "give a ratio ≥ 0");
        }
        Ok(())
    }
}

/// Speed below which the reported slip ratio and angle divide by this speed instead (m/s):
/// they are undefined at standstill. Reporting only; the forces come from the deflections.
const REPORTING_SPEED: f64 = 1e-2;

/// Deflections are bounded where their linear force reaches this many μ F_z.
const DEFLECTION_LIMIT: f64 = 20.0;

/// One driven wheel of the slip plant.
#[derive(Clone, Debug)]
struct TyreWheel {
    /// Coordinate (and body) of the wheel joint.
    coordinate: usize,
    /// A frame on the wheel body (for its Jacobian).
    frame: usize,
    /// Wheel centre in the wheel body frame.
    center_in_body: Vector3<f64>,
    radius: f64,
    /// +1 when a positive wheel rate rolls the wheel forward.
    forward_sign: f64,
    /// Slip stiffness C, N per unit slip (longitudinal, lateral).
    slip_stiffness: [f64; 2],
    /// Carcass stiffness k = C/σ, N/m (longitudinal, lateral).
    stiffness: [f64; 2],
    /// Carcass damping c, N s/m.
    damping: [f64; 2],
}

/// What the tyre model gives for one wheel at one state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TyreState {
    /// Normal load, N.
    pub load: f64,
    /// Slip velocity of the contact point along the wheel's heading and along its axle, m/s.
    pub slip_velocity: [f64; 2],
    /// Slip ratio κ = (r ω − V_x) / max(|V_x|, r |ω|, 1 cm/s).
    pub slip_ratio: f64,
    /// Slip angle atan(V_y / max(|V_x|, 1 cm/s)), rad.
    pub slip_angle: f64,
    /// Tyre force along the heading and along the axle, N.
    pub force: [f64; 2],
    /// Whether part of the patch slides (Dugoff's λ < 1).
    pub sliding: bool,
    /// Rate of the deflection state (longitudinal, lateral), m/s.
    deflection_rate: [f64; 2],
    /// Power of the tyre force on the contact point, F · v_c, W.
    power: f64,
}

/// The handles of a tyre's signals: the contact signals of every contact plant, then its slip
/// ratio and angle and its force components.
#[derive(Clone, Copy, Debug)]
struct TyreSignals {
    contact: ContactSignals,
    slip_ratio: SignalId,
    slip_angle: SignalId,
    force_longitudinal: SignalId,
    force_lateral: SignalId,
}

impl TyreSignals {
    fn declare(schema: &mut SchemaBuilder, wheel: &str) -> Self {
        let w = || wheel.to_string();
        Self {
            contact: ContactSignals::declare(schema, wheel),
            slip_ratio: schema.declare(
                format!("slip_ratio_{wheel}"),
                "1",
                SignalKind::WheelSlipRatio { wheel: w() },
            ),
            slip_angle: schema.declare(
                format!("slip_angle_{wheel}"),
                "rad",
                SignalKind::WheelSlipAngle { wheel: w() },
            ),
            force_longitudinal: schema.declare(
                format!("force_long_{wheel}"),
                "N",
                SignalKind::TyreForce {
                    wheel: w(),
                    direction: SlipDirection::Longitudinal,
                },
            ),
            force_lateral: schema.declare(
                format!("force_lat_{wheel}"),
                "N",
                SignalKind::TyreForce {
                    wheel: w(),
                    direction: SlipDirection::Lateral,
                },
            ),
        }
    }

    fn write(&self, row: &mut RowSink, t: &TyreState) {
        self.contact.write(
            row,
            &ContactReading {
                load: t.load,
                slip_longitudinal: t.slip_velocity[0],
                slip_lateral: t.slip_velocity[1],
                sliding: t.sliding,
            },
        );
        row.write(self.slip_ratio, t.slip_ratio);
        row.write(self.slip_angle, t.slip_angle);
        row.write(self.force_longitudinal, t.force[0]);
        row.write(self.force_lateral, t.force[1]);
    }
}

/// The slip plant.
pub struct Slip {
    /// The handles of each tyre's signals, once declared.
    tyre_signals: Vec<TyreSignals>,
    model: Model,
    data: Data,
    settings: SlipSettings,
    wheels: Vec<TyreWheel>,
    /// Caster support points in the platform frame (x, y).
    casters: Vec<Vector3<f64>>,
    /// `v = P w`, nv × (3 + nν).
    basis: DMatrix<f64>,
    /// Whether `P` is the identity (no mimic joints).
    mimic_free: bool,
    /// RK4 substeps per plant step (a stiff tyre needs more than one) and their signal
    /// (`slip_substeps`).
    rk4_substeps: usize,
    rk4_substeps_signal: Option<crate::log::SignalId>,
    time: f64,
    /// Steps taken since the start (the time is their number times the step).
    steps: u64,
    step: f64,
    torques: DVector<f64>,
    state: State,
    /// Accelerations of the last step's first stage, for the load transfer.
    last_acceleration: DVector<f64>,
    /// `Pᵀ` (for robots with mimic joints).
    basis_transpose: DMatrix<f64>,
    /// The step's intermediates, reused: a step allocates nothing.
    work: SlipWork,
    /// Whether `work.rates[0]` holds the rates of the current state and torques (computed for
    /// the ground reaction), so the next step reuses them.
    first_stage_ready: bool,
    /// The supports (wheels, then casters) and scratch for the ground reaction.
    supports: Supports,
    reaction_v: DVector<f64>,
    reaction_a: DVector<f64>,
}

/// The slip plant's scratch space: the Runge–Kutta stages and everything a rate evaluation
/// computes on the way.
#[derive(Default)]
struct SlipWork {
    /// The stage state and the four stage rates.
    stage: State,
    rates: [Rate; 4],
    /// The tyre states of the last rate evaluation.
    tyres: Vec<TyreState>,
    /// `v = P w`, the tyre forces' generalized force, the right-hand side and the matrix of the
    /// free dynamics.
    v: DVector<f64>,
    generalized: DVector<f64>,
    rhs: DVector<f64>,
    m_free: DMatrix<f64>,
    /// `Pᵀ M` (mimic joints).
    pt_m: DMatrix<f64>,
    /// Support points, the 3 × N load-sharing matrix and the loads.
    points: Vec<Vector3<f64>>,
    shares: DMatrix<f64>,
    loads: Vec<f64>,
    /// The support points relative to the base origin (x, y), for a split with lifting
    /// supports, and its scratch.
    flat: Vec<nalgebra::Vector2<f64>>,
    split: crate::stability::SplitScratch,
}

/// The integrated state: coordinates, free rates, tyre deflections, works.
#[derive(Clone, Debug, Default)]
struct State {
    q: DVector<f64>,
    w: DVector<f64>,
    deflection: Vec<[f64; 2]>,
    work: [f64; 2],
}

/// Its time derivative.
#[derive(Clone, Debug, Default)]
struct Rate {
    q: DVector<f64>,
    w: DVector<f64>,
    deflection: Vec<[f64; 2]>,
    work: [f64; 2],
}

impl State {
    /// `out := self + h · rate` (of the same sizes).
    fn advanced_into(&self, rate: &Rate, h: f64, out: &mut State) {
        for ((o, x), r) in out.q.iter_mut().zip(self.q.iter()).zip(rate.q.iter()) {
            *o = x + r * h;
        }
        for ((o, x), r) in out.w.iter_mut().zip(self.w.iter()).zip(rate.w.iter()) {
            *o = x + r * h;
        }
        for ((o, u), d) in out
            .deflection
            .iter_mut()
            .zip(&self.deflection)
            .zip(&rate.deflection)
        {
            *o = [u[0] + h * d[0], u[1] + h * d[1]];
        }
        out.work = [
            self.work[0] + h * rate.work[0],
            self.work[1] + h * rate.work[1],
        ];
    }

    /// `self += h · rate`.
    fn advance(&mut self, rate: &Rate, h: f64) {
        for (x, r) in self.q.iter_mut().zip(rate.q.iter()) {
            *x += r * h;
        }
        for (x, r) in self.w.iter_mut().zip(rate.w.iter()) {
            *x += r * h;
        }
        for (u, d) in self.deflection.iter_mut().zip(&rate.deflection) {
            *u = [u[0] + h * d[0], u[1] + h * d[1]];
        }
        self.work = [
            self.work[0] + h * rate.work[0],
            self.work[1] + h * rate.work[1],
        ];
    }
}

impl Rate {
    /// A zero rate of `state`'s sizes.
    fn zeros_like(state: &State) -> Self {
        Self {
            q: DVector::zeros(state.q.len()),
            w: DVector::zeros(state.w.len()),
            deflection: vec![[0.0; 2]; state.deflection.len()],
            work: [0.0; 2],
        }
    }
}

/// Dugoff's force from the linear force `F_lin = (C_x κ, −C_y tan α)` of the transient slip:
/// `F_0 = F_lin / (1 + κ)`, `λ = μ F_z / (2 |F_0|)`, `F = f(λ) F_0`. Returns the force and λ.
pub fn dugoff(linear: [f64; 2], cx: f64, mu: f64, load: f64) -> ([f64; 2], f64) {
    let kappa = linear[0] / cx;
    // κ ≥ −1 for a real slip ratio; a transient overshoot keeps the direction of F_0, and as
    // 1 + κ → 0 the force tends to μ F_z in that direction whatever the denominator.
    let denominator = (1.0 + kappa).max(1e-3);
    let f0 = [linear[0] / denominator, linear[1] / denominator];
    let magnitude = (f0[0] * f0[0] + f0[1] * f0[1]).sqrt();
    if magnitude == 0.0 {
        return ([0.0, 0.0], f64::INFINITY);
    }
    let lambda = mu * load.max(0.0) / (2.0 * magnitude);
    let scale = if lambda < 1.0 {
        lambda * (2.0 - lambda)
    } else {
        1.0
    };
    ([f0[0] * scale, f0[1] * scale], lambda)
}

impl Slip {
    /// Builds the slip plant of `description`'s robot (whose model is `model`) at `q0` with
    /// reduced rates `nu0` (velocities `S(q0) ν0`, rolling: no slip at t = 0).
    pub fn new(setup: &super::PlantSetup, settings: &SlipSettings) -> Result<Self, PlantError> {
        let (model, q0, nu0, step) = (setup.model.clone(), setup.q0, setup.nu0, setup.step);
        super::check_start(&model, q0, nu0, step)?;
        settings.check()?;
        let mut data = Data::new(&model);
        let static_loads = Self::static_loads(setup);
        let wheels = Self::wheels(&model, &mut data, settings, &static_loads)?;
        let rk4_substeps = Self::rk4_substeps_for(&model, &wheels, step)?;
        let casters = setup.description.caster_support_points();
        if casters.is_empty() {
            return Err(PlantError::Engine {
                reason: format!(
                "the slip plant needs a support off the axle line to share the normal loads, and \
                 {} has no caster; name one (the casters role) or declare one (supports = [{{ \
                 link, xyz, radius }}] in the sidecar or the scenario's [robot.roles])",
                model.name
            ),
            });
        }
        let basis = Self::free_basis(&model);
        let mimic_free = basis.is_identity(0.0);
        let mut v0 = DVector::zeros(model.nv());
        velocity_from_reduced_into(&model, q0, nu0, &mut v0);
        let mut w0 = DVector::zeros(FIRST_JOINT + model.nu());
        for i in 0..FIRST_JOINT {
            w0[i] = v0[i];
        }
        for (k, value) in nu0.iter().enumerate() {
            w0[FIRST_JOINT + k] = *value;
        }
        let n_wheels = wheels.len();
        let state = State {
            q: q0.clone(),
            w: w0,
            deflection: vec![[0.0; 2]; n_wheels],
            work: [0.0; 2],
        };
        let (nv, nw, supports) = (model.nv(), state.w.len(), n_wheels + casters.len());
        let work = SlipWork {
            stage: state.clone(),
            rates: std::array::from_fn(|_| Rate::zeros_like(&state)),
            tyres: Vec::with_capacity(n_wheels),
            v: DVector::zeros(nv),
            generalized: DVector::zeros(nv),
            rhs: DVector::zeros(nv),
            m_free: DMatrix::zeros(nw, nw),
            pt_m: DMatrix::zeros(nw, nv),
            points: Vec::with_capacity(supports),
            shares: DMatrix::zeros(3, supports),
            loads: Vec::with_capacity(supports),
            flat: Vec::with_capacity(supports),
            split: Default::default(),
        };
        let plant = Self {
            tyre_signals: Vec::new(),
            last_acceleration: DVector::zeros(model.nv()),
            torques: DVector::zeros(model.nu()),
            state,
            basis_transpose: basis.transpose(),
            work,
            first_stage_ready: false,
            supports: Supports::of(setup.description, &model),
            reaction_v: DVector::zeros(model.nv()),
            reaction_a: DVector::zeros(model.nv()),
            basis,
            mimic_free,
            casters,
            wheels,
            settings: settings.clone(),
            rk4_substeps,
            rk4_substeps_signal: None,
            time: 0.0,
            steps: 0,
            step,
            data,
            model,
        };
        Ok(plant)
    }

    /// Each support's load with the robot at rest at its initial configuration (wheels first),
    /// N: the unilateral split of its weight.
    fn static_loads(setup: &super::PlantSetup) -> Vec<f64> {
        let model = setup.model;
        let supports = Supports::of(setup.description, model);
        let zeros = DVector::zeros(model.nv());
        let mut reaction = GroundReaction::default();
        crate::stability::planar_ground_reaction(
            model,
            &mut Data::new(model),
            &supports,
            (setup.q0, &zeros, &zeros),
            (&mut Vec::new(), &mut Default::default()),
            &mut reaction,
        );
        reaction.loads
    }

    fn wheels(
        model: &Model,
        data: &mut Data,
        settings: &SlipSettings,
        static_loads: &[f64],
    ) -> Result<Vec<TyreWheel>, PlantError> {
        let weight = -model.gravity.z * model.total_mass();
        let share = weight / static_loads.len().max(1) as f64;
        forward_kinematics(model, data, &model.neutral());
        let root = data.world[PLATFORM_BODY];
        let half_mass = 0.5 * model.total_mass();
        model
            .wheels
            .iter()
            .enumerate()
            .map(|(i, w)| {
                // A wheel the robot does not stand on at rest (it leans on its casters) gets the
                // mean share of the weight instead of no tyre.
                let load = static_loads
                    .get(i)
                    .copied()
                    .filter(|f| *f > 0.0)
                    .unwrap_or(share);
                let derived = settings.load_stiffness * load;
                let slip_stiffness = [
                    settings.cx.unwrap_or(derived),
                    settings.cy.unwrap_or(derived),
                ];
                let frame = model
                    .frames
                    .iter()
                    .position(|f| f.body == w.coordinate)
                    .ok_or_else(|| PlantError::Engine {
                        reason: format!("wheel {} has no link frame", w.name),
                    })?;
                let body = data.world[w.coordinate];
                let center_in_body = body
                    .inverse()
                    .transform_point(&root.transform_point(&w.center));
                let sigma = settings.relaxation_length.unwrap_or(w.radius);
                let stiffness = slip_stiffness.map(|c| c / sigma);
                let damping =
                    stiffness.map(|k| 2.0 * settings.damping_ratio * (k * half_mass).sqrt());
                Ok(TyreWheel {
                    coordinate: w.coordinate,
                    frame,
                    center_in_body,
                    radius: w.radius,
                    forward_sign: w.forward_sign,
                    slip_stiffness,
                    stiffness,
                    damping,
                })
            })
            .collect()
    }

    /// The RK4 substeps a step needs for its stiffest tyre: the wheel's spin against its
    /// carcass spring is an oscillator of `ω = √(k / m_w)` with a damping rate `c / m_w`
    /// (`m_w = I_w / r²`, the wheel's inertia about its axle seen at the contact), and RK4 is
    /// stable only while both times the (sub)step stay below about 2.5: `n = ⌈rate · h / 2.5⌉`.
    /// Light wheels on a stiff tyre (the report's, made for a 100 kg class robot, on a 1 kg
    /// robot) need tens; more than [`MAX_RK4_SUBSTEPS`] is refused with a tyre and a step that
    /// pass.
    fn rk4_substeps_for(
        model: &Model,
        wheels: &[TyreWheel],
        step: f64,
    ) -> Result<usize, PlantError> {
        const LIMIT: f64 = 2.5;
        let mut substeps = 1;
        for w in wheels {
            let body = &model.bodies[w.coordinate];
            let JointModel::Revolute(axis) = body.joint else {
                continue;
            };
            let inertia = axis.dot(&(body.inertia.rotational * axis.into_inner()));
            let m_w = inertia / (w.radius * w.radius);
            if m_w.is_nan() || m_w <= 0.0 {
                continue;
            }
            let k = w.stiffness[0].max(w.stiffness[1]);
            let c = w.damping[0].max(w.damping[1]);
            let rate = (k / m_w).sqrt().max(c / m_w);
            let needed = (rate * step / LIMIT).ceil();
            if needed > MAX_RK4_SUBSTEPS as f64 {
                let wheel = &model.coordinate_names[w.coordinate];
                let scale = (LIMIT * MAX_RK4_SUBSTEPS as f64 / (rate * step)).powi(2);
                return Err(PlantError::Engine { reason: format!(
                    "the slip plant's tyre is too stiff for wheel {wheel} at a {step} s step: its \
                     spin against the carcass spring (k = {k:.3e} N/m, c = {c:.3e} N s/m) on a wheel \
                     of {inertia:.3e} kg m² has a rate of {rate:.3e} 1/s, and RK4 would need \
                     {needed} RK4 substeps (at most {MAX_RK4_SUBSTEPS}). Give the [slip] table cx and \
                     cy below {:.3e} N (or leave them out for a tyre derived from the robot), or a \
                     plant_step below {:.3e} s",
                    w.slip_stiffness[0].max(w.slip_stiffness[1]) * scale,
                    LIMIT * MAX_RK4_SUBSTEPS as f64 / rate
                ) });
            }
            substeps = substeps.max(needed.max(1.0) as usize);
        }
        Ok(substeps)
    }

    /// The RK4 substeps each plant step takes (1 unless a stiff tyre needs more).
    pub fn rk4_substeps(&self) -> usize {
        self.rk4_substeps
    }

    /// `P`: identity on the base rows, each joint row the reduced column that drives it.
    fn free_basis(model: &Model) -> DMatrix<f64> {
        let mut p = DMatrix::zeros(model.nv(), FIRST_JOINT + model.nu());
        for i in 0..FIRST_JOINT {
            p[(i, i)] = 1.0;
        }
        for (i, m) in model.reduced_map.iter().enumerate() {
            if let Some(column) = m.column {
                p[(FIRST_JOINT + i, FIRST_JOINT + column)] = m.factor;
            }
        }
        p
    }

    /// The normal loads of the wheels (in order) and the casters at (q, v) with accelerations
    /// `a`, into `work.loads`: the ground's vertical force and horizontal moments about the
    /// base origin shared by equal-stiffness supports (statically determinate for three).
    fn normal_loads_into(&mut self, q: &DVector<f64>, v: &DVector<f64>, work: &mut SlipWork) {
        let wrench = {
            rnea(&self.model, &mut self.data, q, v, &self.last_acceleration);
            self.data.forces[0]
        };
        // Body 0 (the base's x joint) sits at (x, 0, 0) on the ground with world axes: its
        // spatial force from the world is [n; f] about that point.
        let origin = Vector3::new(q[0], 0.0, 0.0);
        self.support_points_into(q, &mut work.points);
        let points = &work.points;
        let (n_x, n_y, f_z) = (wrench[0], wrench[1], wrench[5]);
        let a = &mut work.shares;
        for (k, point) in points.iter().enumerate() {
            let r = point - origin;
            a[(0, k)] = 1.0;
            a[(1, k)] = r.y;
            a[(2, k)] = -r.x;
        }
        let b = nalgebra::Vector3::new(f_z, n_x, n_y);
        // A Aᵀ and Aᵀ x, summed in the order of the matrix products they replace.
        let mut aat = nalgebra::Matrix3::zeros();
        for row in 0..3 {
            for col in 0..3 {
                aat[(row, col)] = a[(row, 0)] * a[(col, 0)];
                for k in 1..points.len() {
                    aat[(row, col)] += a[(row, k)] * a[(col, k)];
                }
            }
        }
        work.loads.clear();
        match aat.cholesky() {
            Some(c) => {
                let x = c.solve(&b);
                work.loads.extend(
                    (0..points.len())
                        .map(|k| a[(0, k)] * x[0] + a[(1, k)] * x[1] + a[(2, k)] * x[2]),
                );
            }
            None => work
                .loads
                .extend(std::iter::repeat_n(f_z / points.len() as f64, points.len())),
        }
        if work.loads.iter().any(|f| *f < 0.0) {
            // A support would pull: it lifts, the others carry the wrench (or, past the
            // polygon, the nearest wrench they can: the robot tips).
            work.flat.clear();
            work.flat.extend(points.iter().map(|p| (p - origin).xy()));
            crate::stability::split_lifting(
                &work.flat,
                [f_z, n_x, n_y],
                &mut work.loads,
                &mut work.split,
            );
        }
    }

    /// World contact points of the wheels (under their centres), then the casters' support
    /// points, into `points`.
    fn support_points_into(&mut self, q: &DVector<f64>, points: &mut Vec<Vector3<f64>>) {
        let k = kinematics(&self.model, &mut self.data, q);
        points.clear();
        points.extend(self.wheels.iter().map(|w| {
            let c = k.body_pose(w.coordinate).transform_point(&w.center_in_body);
            Vector3::new(c.x, c.y, 0.0)
        }));
        let root = *k.body_pose(PLATFORM_BODY);
        points.extend(self.casters.iter().map(|c| {
            let p = root.transform_point(&Vector3::new(c.x, c.y, -root.translation.z));
            Vector3::new(p.x, p.y, 0.0)
        }));
    }

    /// The tyre state of each wheel at `state` (velocities `work.v = P w`) into `work.tyres`,
    /// and the generalized force `Σ J_cᵀ F` of the tyre forces into `work.generalized`.
    fn tyre_forces_into(&mut self, state: &State, work: &mut SlipWork) {
        let q = &state.q;
        let v = std::mem::take(&mut work.v);
        self.normal_loads_into(q, &v, work);
        let (yaw_s, yaw_c) = q[PLATFORM_BODY].sin_cos();
        let axle_root = self.model.axle_direction;
        let axle = Vector3::new(
            yaw_c * axle_root.x - yaw_s * axle_root.y,
            yaw_s * axle_root.x + yaw_c * axle_root.y,
            0.0,
        );
        let forward = axle.cross(&Vector3::z());
        let generalized = &mut work.generalized;
        generalized.fill(0.0);
        work.tyres.clear();
        let loads = &work.loads;
        let mu = self.settings.mu;
        let mut kin = kinematics(&self.model, &mut self.data, q);
        for (k, w) in self.wheels.iter().enumerate() {
            let center = kin
                .body_pose(w.coordinate)
                .transform_point(&w.center_in_body);
            let contact = center - Vector3::new(0.0, 0.0, w.radius);
            let j = kin.frame_jacobian_at(w.frame, &contact).rows(0, 3);
            let mut v_contact = Vector3::zeros();
            v_contact.gemv(1.0, &j, &v, 0.0);
            let spin = w.forward_sign * v[w.coordinate];
            // The contact point's slip velocity; the wheel centre moves at it plus r ω.
            let v_slip = [v_contact.dot(&forward), v_contact.dot(&axle)];
            let v_x = v_slip[0] + w.radius * spin;
            let v_y = v_slip[1];
            let v_ref = v_x.abs().max(w.radius * spin.abs());
            let sigma = w.slip_stiffness[0] / w.stiffness[0];
            let u = state.deflection[k];
            let mut rate = [
                -v_slip[0] - v_ref / sigma * u[0],
                -v_slip[1] - v_x.abs() / sigma * u[1],
            ];
            let linear = [
                w.stiffness[0] * u[0] + w.damping[0] * rate[0],
                w.stiffness[1] * u[1] + w.damping[1] * rate[1],
            ];
            let (force, lambda) = dugoff(linear, w.slip_stiffness[0], mu, loads[k]);
            // Sliding bounds the deflection (a brush model's patch slides instead of stretching).
            let limit = DEFLECTION_LIMIT * mu * loads[k].max(0.0);
            let spring = (w.stiffness[0] * u[0]).hypot(w.stiffness[1] * u[1]);
            if spring > limit {
                for i in 0..2 {
                    if rate[i] * u[i] > 0.0 {
                        rate[i] = -v_ref / sigma * u[i];
                    }
                }
            }
            let world_force = forward * force[0] + axle * force[1];
            // Σ J_cᵀ F, each entry summed over the three rows as the product with Jᵀ does.
            for (i, g) in generalized.iter_mut().enumerate() {
                *g += j[(0, i)] * world_force[0]
                    + j[(1, i)] * world_force[1]
                    + j[(2, i)] * world_force[2];
            }
            work.tyres.push(TyreState {
                load: loads[k],
                slip_velocity: v_slip,
                slip_ratio: (w.radius * spin - v_x) / v_ref.max(REPORTING_SPEED),
                slip_angle: v_y.atan2(v_x.abs().max(REPORTING_SPEED)),
                force,
                sliding: lambda < 1.0,
                deflection_rate: rate,
                power: world_force.dot(&v_contact),
            });
        }
        work.v = v;
    }

    /// Time derivative of `state` with the held torques into `out`; the tyre states it used
    /// are left in `work.tyres`.
    fn rate_into(
        &mut self,
        state: &State,
        out: &mut Rate,
        work: &mut SlipWork,
    ) -> Result<(), PlantError> {
        let q = &state.q;
        self.basis.mul_to(&state.w, &mut work.v);
        self.tyre_forces_into(state, work);
        let v = &work.v;
        for (d, t) in out.deflection.iter_mut().zip(&work.tyres) {
            *d = t.deflection_rate;
        }
        let tyre_power = work.tyres.iter().map(|t| t.power).sum();
        // Joint torques on the reduced coordinates and the dynamics in the free rates w:
        // Pᵀ M P w' = Pᵀ (Σ J_cᵀ F − h − r) + [0; τ], r the joints' <dynamics> resistance.
        // Without mimic joints P is the identity and M, h are used as they are.
        let h = crate::model::bias(&self.model, &mut self.data, q, v);
        let rhs = &mut work.rhs;
        for ((r, g), h) in rhs.iter_mut().zip(work.generalized.iter()).zip(h.iter()) {
            *r = g - h;
        }
        for i in FIRST_JOINT..v.len() {
            rhs[i] -= self.model.joint_resistance(i, v[i]);
        }
        let m = crate::model::crba(&self.model, &mut self.data, q);
        let free_rhs = &mut out.w;
        if self.mimic_free {
            work.m_free.copy_from(m);
            free_rhs.copy_from(rhs);
        } else {
            self.basis_transpose.mul_to(rhs, free_rhs);
            // Pᵀ M P, column by column (no heap packing buffer).
            product_by_columns(&mut work.pt_m, &self.basis_transpose, m);
            product_by_columns(&mut work.m_free, &work.pt_m, &self.basis);
        }
        for (k, tau) in self.torques.iter().enumerate() {
            free_rhs[FIRST_JOINT + k] += tau;
        }
        if !cholesky_solve_in_place(&mut work.m_free, free_rhs) {
            return Err(PlantError::Singular {
                time: self.time,
                q: named_values(&self.model.coordinate_names, q),
            });
        }
        let torque_power = (0..self.model.nu())
            .map(|k| self.torques[k] * state.w[FIRST_JOINT + k])
            .sum::<f64>();
        out.q.copy_from(v);
        out.work = [torque_power, tyre_power];
        Ok(())
    }

    /// Advances one classical RK4 step with the torques held.
    fn rk4(&mut self) -> Result<(), PlantError> {
        let h = self.step;
        let mut work = std::mem::take(&mut self.work);
        let sub = h / self.rk4_substeps as f64;
        let result = (0..self.rk4_substeps).try_for_each(|_| self.rk4_with(sub, &mut work));
        self.work = work;
        result?;
        // t = k h exactly, not a running sum that gathers rounding.
        self.steps += 1;
        self.time = self.steps as f64 * h;
        let finite = self
            .state
            .q
            .iter()
            .chain(self.state.w.iter())
            .all(|x| x.is_finite());
        if finite {
            Ok(())
        } else {
            Err(PlantError::NotFinite {
                time: self.time,
                what: "slip plant state".into(),
                values: named_values(&self.model.coordinate_names, &self.state.q),
            })
        }
    }

    /// The four stages and the update of the state, on the scratch `work` (the state is left
    /// as it was if a stage fails).
    fn rk4_with(&mut self, h: f64, work: &mut SlipWork) -> Result<(), PlantError> {
        let mut s0 = std::mem::take(&mut self.state);
        let mut stage = std::mem::take(&mut work.stage);
        let mut rates = std::mem::take(&mut work.rates);
        let mut result = if std::mem::take(&mut self.first_stage_ready) {
            Ok(())
        } else {
            self.rate_into(&s0, &mut rates[0], work)
        };
        for (k, fraction) in [(1, 0.5), (2, 0.5), (3, 1.0)] {
            if result.is_err() {
                break;
            }
            s0.advanced_into(&rates[k - 1], fraction * h, &mut stage);
            result = self.rate_into(&stage, &mut rates[k], work);
        }
        if result.is_ok() {
            for (k, weight) in rates.iter().zip([1.0, 2.0, 2.0, 1.0]) {
                s0.advance(k, weight * h / 6.0);
            }
            self.basis.mul_to(&rates[0].w, &mut self.last_acceleration);
        }
        self.state = s0;
        work.stage = stage;
        work.rates = rates;
        result
    }

    /// Full velocities `v = P w`.
    pub fn velocity(&self) -> DVector<f64> {
        &self.basis * &self.state.w
    }

    /// Total mechanical energy of the robot (kinetic + gravitational), J.
    pub fn energy(&mut self) -> f64 {
        let v = self.velocity();
        let q = self.state.q.clone();
        kinetic_energy(&self.model, &mut self.data, &q, &v)
            + potential_energy(&self.model, &mut self.data, &q)
    }

    /// Work of the joint torques and of the tyre forces on the robot since t = 0, J (each the
    /// integral of its power, integrated with the state).
    pub fn work(&self) -> [f64; 2] {
        self.state.work
    }

    /// The tyre states at the current state (right, left).
    pub fn tyres_now(&mut self) -> Vec<TyreState> {
        self.current_tyres();
        self.work.tyres.clone()
    }

    /// The tyre states at the current state, into `self.work.tyres`.
    fn current_tyres(&mut self) {
        let mut work = std::mem::take(&mut self.work);
        let state = std::mem::take(&mut self.state);
        self.basis.mul_to(&state.w, &mut work.v);
        self.tyre_forces_into(&state, &mut work);
        self.state = state;
        self.work = work;
    }

    /// Normal loads at the current state: the wheels (right, left), then the casters, N.
    pub fn loads(&mut self) -> Vec<f64> {
        let mut work = std::mem::take(&mut self.work);
        let (q, v) = (self.state.q.clone(), self.velocity());
        self.normal_loads_into(&q, &v, &mut work);
        let loads = work.loads.clone();
        self.work = work;
        loads
    }
}

impl Plant for Slip {
    fn name(&self) -> &str {
        PlantKind::Slip.name()
    }
    fn model(&self) -> &Model {
        &self.model
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn step_size(&self) -> f64 {
        self.step
    }
    fn sense_into(&self, sensed: &mut Sensed) {
        sensed.time = self.time;
        sensed.q.copy_from(&self.state.q);
        self.basis.mul_to(&self.state.w, &mut sensed.v);
        reduced_from_velocity_into(&self.model, &sensed.v, &mut sensed.nu);
    }
    fn set_torques(&mut self, torques: &[f64]) -> Result<(), PlantError> {
        super::check_torques(self.time, torques, &self.model.reduced_names)?;
        // Bit for bit (a −0 torque is not a +0 one for the cached stage).
        if self
            .torques
            .iter()
            .zip(torques)
            .any(|(a, b)| a.to_bits() != b.to_bits())
        {
            self.first_stage_ready = false;
        }
        self.torques.copy_from_slice(torques);
        Ok(())
    }
    fn step(&mut self) -> Result<(), PlantError> {
        self.rk4()
    }
    fn end_effector_position(&mut self) -> Option<Vector3<f64>> {
        let frame = self.model.end_effector?;
        Some(
            kinematics(&self.model, &mut self.data, &self.state.q)
                .frame_pose(frame)
                .translation,
        )
    }
    fn declare_signals(&mut self, schema: &mut SchemaBuilder) {
        self.tyre_signals = self
            .model
            .wheels
            .iter()
            .map(|w| TyreSignals::declare(schema, &w.name))
            .collect();
        self.rk4_substeps_signal =
            Some(schema.declare("slip_substeps", "1", crate::log::SignalKind::Internal));
    }
    fn supports(&self) -> Option<&Supports> {
        Some(&self.supports)
    }
    /// The reaction at the accelerations of the current state and torques: the first stage of
    /// the next step, computed here and reused there (bit for bit the same step). Its loads
    /// are the split of that exact wrench; the tyres' loads use the last step's accelerations
    /// (see the module's notes).
    fn ground_reaction_into(&mut self, out: &mut GroundReaction) -> bool {
        if !self.first_stage_ready {
            let mut work = std::mem::take(&mut self.work);
            let state = std::mem::take(&mut self.state);
            let mut first = std::mem::take(&mut work.rates[0]);
            let result = self.rate_into(&state, &mut first, &mut work);
            work.rates[0] = first;
            self.state = state;
            self.work = work;
            if result.is_err() {
                return false;
            }
            self.first_stage_ready = true;
        }
        self.basis.mul_to(&self.state.w, &mut self.reaction_v);
        self.basis
            .mul_to(&self.work.rates[0].w, &mut self.reaction_a);
        let mut flat = std::mem::take(&mut self.work.flat);
        let mut split = std::mem::take(&mut self.work.split);
        crate::stability::planar_ground_reaction(
            &self.model,
            &mut self.data,
            &self.supports,
            (&self.state.q, &self.reaction_v, &self.reaction_a),
            (&mut flat, &mut split),
            out,
        );
        self.work.flat = flat;
        self.work.split = split;
        true
    }
    fn write_signals(&mut self, row: &mut RowSink) {
        self.current_tyres();
        for (handles, tyre) in self.tyre_signals.iter().zip(&self.work.tyres) {
            handles.write(row, tyre);
        }
        if let Some(id) = self.rk4_substeps_signal {
            row.write(id, self.rk4_substeps as f64);
        }
    }
}
