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

mod build;
mod damper;
mod settings;
mod tyre;

use damper::CarcassDamper;
pub use settings::{SlipSettings, DEFAULT_LOAD_STIFFNESS, MAX_RK4_SUBSTEPS};
pub use tyre::{dugoff, TyreState};
use tyre::{TyreLaw, TyreSignals, TyreWheel, DEFLECTION_LIMIT, REPORTING_SPEED};

use super::{GroundReaction, JointResistance, Plant, PlantError, PlantKind, Sensed, Supports};
use crate::log::{named_values, RowSink, SchemaBuilder};
use crate::model::{
    kinematics, kinetic_energy, potential_energy, product_by_columns, rnea, Data, Model,
    FIRST_JOINT, PLATFORM_BODY,
};
use crate::nonholonomic::{cholesky_solve_in_place, reduced_from_velocity_into};
use nalgebra::{DMatrix, DVector, Vector3};

/// The slip plant.
pub struct Slip {
    /// The handles of each tyre's signals, once declared.
    tyre_signals: Vec<TyreSignals>,
    model: Model,
    data: Data,
    settings: SlipSettings,
    /// The ground's friction map (`[terrain]`): μ at each wheel's contact point.
    terrain: Option<std::sync::Arc<crate::terrain::Terrain>>,
    wheels: Vec<TyreWheel>,
    /// Caster support points in the platform frame (x, y).
    casters: Vec<Vector3<f64>>,
    /// `v = P w`, nv × (3 + nν).
    basis: DMatrix<f64>,
    /// Whether `P` is the identity (no mimic joints).
    mimic_free: bool,
    /// The joints' `<dynamics>` damping and friction, solved implicitly at each RK4 substep's
    /// first stage and held over the others (`None` when no joint has any).
    resistance: Option<JointResistance>,
    /// A drivetrain's damping on the reduced coordinates (`Plant::set_drive_damping`).
    drive_damping: Vec<f64>,
    /// RK4 substeps per plant step (a stiff tyre needs more than one) and their signal
    /// (`slip_substeps`).
    rk4_substeps: usize,
    rk4_substeps_signal: Option<crate::log::SignalId>,
    /// Whether the tyres' carcass damper is solved implicitly (light wheels: `damper.rs`).
    implicit_damper: bool,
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
    /// The implicit carcass damper's prediction and scratch.
    damper: CarcassDamper,
}

/// What a rate evaluation does with the joints' `<dynamics>` resistance.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Resistance {
    /// Solve it (a substep's first stage).
    Solve,
    /// Add the force of the last solve (the other stages).
    Hold,
    /// Leave it out (the implicit damper's explicit pass, which solves it itself).
    Skip,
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

impl Slip {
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
            let (mu, region) = self
                .terrain
                .as_ref()
                .map_or((mu, None), |t| t.region_or(contact.xy(), mu));
            let law = w.law_on(region);
            let j = kin.frame_jacobian_at(w.frame, &contact).rows(0, 3);
            let mut v_contact = Vector3::zeros();
            v_contact.gemv(1.0, &j, &v, 0.0);
            let spin = w.forward_sign * v[w.coordinate];
            // The contact point's slip velocity; the wheel centre moves at it plus r ω.
            let v_slip = [v_contact.dot(&forward), v_contact.dot(&axle)];
            let v_x = v_slip[0] + w.radius * spin;
            let v_y = v_slip[1];
            let v_ref = v_x.abs().max(w.radius * spin.abs());
            let sigma = law.slip_stiffness[0] / law.stiffness[0];
            let u = state.deflection[k];
            // With the implicit damper, the damper and the deflection take the slip velocity
            // predicted for the substep's end (damper.rs); the record pass notes the rows.
            let damper = &mut work.damper;
            if damper.record {
                damper.current[k] = v_slip;
                for (row, direction) in [forward, axle].iter().enumerate() {
                    for i in 0..v.len() {
                        damper.rows[(2 * k + row, i)] = direction[0] * j[(0, i)]
                            + direction[1] * j[(1, i)]
                            + direction[2] * j[(2, i)];
                    }
                }
            }
            let s = if damper.use_held {
                damper.held[k]
            } else {
                v_slip
            };
            let mut rate = [
                -s[0] - v_ref / sigma * u[0],
                -s[1] - v_x.abs() / sigma * u[1],
            ];
            let linear = [
                law.stiffness[0] * u[0] + law.damping[0] * rate[0],
                law.stiffness[1] * u[1] + law.damping[1] * rate[1],
            ];
            let (force, lambda) = dugoff(linear, law.slip_stiffness[0], mu, loads[k]);
            if damper.record {
                // Dugoff's force is the linear one scaled: by that much the damper acts.
                let magnitude = linear[0].hypot(linear[1]);
                let scale = if magnitude > 0.0 {
                    force[0].hypot(force[1]) / magnitude
                } else {
                    1.0
                };
                damper.damping[2 * k] = scale * law.damping[0];
                damper.damping[2 * k + 1] = scale * law.damping[1];
            }
            // Sliding bounds the deflection (a brush model's patch slides instead of stretching).
            let limit = DEFLECTION_LIMIT * mu * loads[k].max(0.0);
            let spring = (law.stiffness[0] * u[0]).hypot(law.stiffness[1] * u[1]);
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
    /// are left in `work.tyres`. At a substep's first stage the joints' resistance is solved
    /// (and held after); with the implicit damper, an explicit pass first gives the force that
    /// backward Euler on the damper and the joints together turns into the slip velocities the
    /// stages then hold (`damper.rs`).
    fn rate_into(
        &mut self,
        state: &State,
        out: &mut Rate,
        work: &mut SlipWork,
        first_stage: bool,
    ) -> Result<(), PlantError> {
        if !(self.implicit_damper && first_stage) {
            let resistance = if first_stage {
                Resistance::Solve
            } else {
                Resistance::Hold
            };
            return self.rate_core(state, out, work, resistance);
        }
        work.damper.use_held = false;
        work.damper.record = true;
        let explicit = self.rate_core(state, out, work, Resistance::Skip);
        work.damper.record = false;
        explicit?;
        let substep = self.step / self.rk4_substeps as f64;
        let basis = (!self.mimic_free).then_some(&self.basis);
        let SlipWork { damper, .. } = work;
        damper
            .predict(
                basis,
                &state.w,
                substep,
                self.resistance.as_mut(),
                (self.time, &self.model),
            )
            .map_err(|e| match e {
                damper::PredictError::Singular => PlantError::Singular {
                    time: self.time,
                    q: named_values(&self.model.coordinate_names, &state.q),
                },
                damper::PredictError::Resistance(e) => PlantError::ResistanceNotConverged(e),
            })?;
        work.damper.use_held = true;
        self.rate_core(state, out, work, Resistance::Hold)
    }

    /// [`Slip::rate_into`] at the slip velocities the tyres are given (the state's, or the
    /// damper's held ones), with the joints' resistance solved, held or left out.
    fn rate_core(
        &mut self,
        state: &State,
        out: &mut Rate,
        work: &mut SlipWork,
        resistance_step: Resistance,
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
        // Pᵀ M P w' = Pᵀ (Σ J_cᵀ F − h) + [0; τ] − Jᵀ r, r the joints' <dynamics> resistance
        // (solved at the first stage, held after: `JointResistance`).
        // Without mimic joints P is the identity and M, h are used as they are.
        let h = crate::model::bias(&self.model, &mut self.data, q, v);
        let rhs = &mut work.rhs;
        for ((r, g), h) in rhs.iter_mut().zip(work.generalized.iter()).zip(h.iter()) {
            *r = g - h;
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
        if let (Some(resistance), Resistance::Hold) = (&self.resistance, resistance_step) {
            *free_rhs += resistance.force();
        }
        if work.damper.record {
            work.damper.record_dynamics(&work.m_free, free_rhs);
        }
        if !cholesky_solve_in_place(&mut work.m_free, free_rhs) {
            return Err(PlantError::Singular {
                time: self.time,
                q: named_values(&self.model.coordinate_names, q),
            });
        }
        if let (Some(resistance), Resistance::Solve) = (&mut self.resistance, resistance_step) {
            let substep = self.step / self.rk4_substeps as f64;
            resistance
                .solve(
                    &work.m_free,
                    &state.w,
                    free_rhs,
                    substep,
                    self.time,
                    &self.model,
                )
                .map_err(PlantError::ResistanceNotConverged)?;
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
            self.rate_into(&s0, &mut rates[0], work, true)
        };
        for (k, fraction) in [(1, 0.5), (2, 0.5), (3, 1.0)] {
            if result.is_err() {
                break;
            }
            s0.advanced_into(&rates[k - 1], fraction * h, &mut stage);
            result = self.rate_into(&stage, &mut rates[k], work, false);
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
    fn set_drive_damping(&mut self, damping: &[f64]) -> Result<(), PlantError> {
        super::check_damping(self.time, damping, &self.model.reduced_names)?;
        let free = (self.state.w.len(), crate::model::FIRST_JOINT);
        let (slot, held) = (&mut self.resistance, &mut self.drive_damping);
        if JointResistance::update_drive_damping(slot, held, &self.model, free, damping) {
            self.first_stage_ready = false;
        }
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
            let result = self.rate_into(&state, &mut first, &mut work, true);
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
