//! The task-space controller for any arm on the platform: Chapter 3's input-output
//! linearization (3.33)–(3.41) generalized to any number of reduced coordinates.
//!
//! The task is the end-effector position `y` (3 rows) and, when asked, its orientation `R`
//! (3 more rows), with `[y'; ω] = J_u ν`, `J_u = J S` of the whole robot (wheels and every
//! joint together, 3×nν or 6×nν). The commanded task acceleration is
//!
//! `u = y_d'' − K1 (y' − y_d') − K2 (y − y_d)`,  `u_R = −K_Rd ω − K_Rp log(R R_0ᵀ)`
//!
//! (the orientation held at its initial value `R_0`). Redundancy is resolved by the weighted
//! pseudo-inverse `J⁺ = W⁻¹ J_uᵀ (J_u W⁻¹ J_uᵀ)⁻¹` with a null-space task:
//!
//! `ν' = J⁺ (u − J_u' ν) + (1 − J⁺ J_u) ν'_0`,  `τ = M_r ν' + b_r`,
//!
//! where `W` is the reduced mass matrix `M_r` (the dynamically consistent inverse: the least
//! kinetic-energy-weighted acceleration) or the identity, and the null-space acceleration
//! `ν'_0` holds every joint at its initial posture (`ω_n² (q_0 − q) − 2 ω_n q'`, critically
//! damped at ω_n), damps the wheels (`−2 ω_n φ'`), and pushes away from position limits within
//! a margin of their range. Joints the end effector does not depend on (a head, fingers) have
//! zero columns in `J_u`, so the null-space task alone holds them: a PD servo with gravity
//! compensation from the nominal model. Torques are saturated at the URDF's effort limits.
//!
//! With three reduced coordinates and the position task, `J_u` is square, `J⁺ = J_u⁻¹` and the
//! projector vanishes: the law is the report's, to rounding (`tests/algorithms.rs` checks
//! 1e-9 against [`super::IoLinearization`]).

use super::stability_guard::MarginPredictor;
use super::{configuration, ControlError, Controller, SINGULAR_RATIO};
use crate::log::{RowSink, SchemaBuilder, SignalId, SignalKind, SignalRange};
use crate::model::{
    frame_accelerations, frame_jacobian, frame_placement, product_by_columns, Data, Model,
    FRICTION_VELOCITY,
};
use crate::nonholonomic::{reduced_dynamics, ReducedData};
use crate::sensing::Sensed;
use crate::stability::Supports;
use crate::trajectory::Desired;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde::Deserialize;

/// The weighting `W` of the pseudo-inverse.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Weighting {
    /// `W = M_r`, the reduced mass matrix: the dynamically consistent inverse.
    #[default]
    Inertia,
    /// `W = 1`: the least-squares accelerations.
    Identity,
}

/// Gains of the task-space controller.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskSpaceGains {
    /// Velocity gain K1 (diagonal), 1/s.
    pub k1: Vector3<f64>,
    /// Position gain K2 (diagonal), 1/s².
    pub k2: Vector3<f64>,
    /// Track the orientation too (held at its initial value), with these `(K_Rp, K_Rd)`.
    pub orientation: Option<(f64, f64)>,
    /// The pseudo-inverse weighting.
    pub weighting: Weighting,
    /// Natural frequency ω_n of the null-space posture task, rad/s.
    pub posture_frequency: f64,
    /// Fraction of a joint's range next to each limit in which the limit pushes back.
    pub limit_margin: f64,
    /// Weigh a joint moving into its limit margin more in the pseudo-inverse (the weighted
    /// least norm, [`TaskSpace`]); off: only the null-space push.
    pub limit_weighting: bool,
    /// How far ahead, s, the nominal friction looks along the commanded acceleration,
    /// `f tanh((ν + T ν')/ε)` (`None`: T = 1 / max K1; 0: at the measured rate).
    pub friction_look_ahead: Option<f64>,
    /// Gain k_w of the manipulability task in the null space, `ν'_0 += k_w ∇_q w` over the arm
    /// joints, `w = √det(J Jᵀ)` of the arm's position Jacobian (0: none), 1/s² per unit of w.
    pub manipulability: f64,
    /// Damping λ of the damped least-squares inverse near singularities (0: stop with an error).
    pub damping: f64,
}

impl Default for TaskSpaceGains {
    /// The report's K1 = 10, K2 = 25 (critically damped at 5 rad/s), position only, inertia
    /// weighting, posture at 2 rad/s, limits within 10 % of the range, no damping.
    fn default() -> Self {
        Self {
            k1: Vector3::repeat(10.0),
            k2: Vector3::repeat(25.0),
            orientation: None,
            weighting: Weighting::Inertia,
            posture_frequency: 2.0,
            limit_margin: 0.1,
            limit_weighting: true,
            friction_look_ahead: None,
            manipulability: 0.0,
            damping: 0.0,
        }
    }
}

/// The task-space controller with its nominal model.
pub struct TaskSpace {
    model: Model,
    data: Data,
    reduced: ReducedData,
    gains: TaskSpaceGains,
    frame: usize,
    /// Coordinates and rates of the posture held in the null space (the first sensed state).
    posture: Option<DVector<f64>>,
    initial_rotation: Matrix3<f64>,
    /// Whether each reduced column is a wheel.
    wheel_column: Vec<bool>,
    last_u: Vector3<f64>,
    command_signals: SignalRange,
    saturated_signal: Option<SignalId>,
    saturated: f64,
    scratch: TaskScratch,
    /// The margin floor m and its predictor, with `stability_margin` (the null space raises the
    /// margin at rest when it falls below 2m).
    stability: Option<(f64, MarginPredictor)>,
}

/// The task-space law's intermediates, kept between control steps so that a step allocates
/// nothing (`r` task rows, `n` reduced coordinates; the default is empty, for lending).
#[derive(Default)]
struct TaskScratch {
    /// `J_u = J S` (r × n), its rate `J_u ν` (r) and the task acceleration asked (r).
    j_u: DMatrix<f64>,
    task_rate: DVector<f64>,
    rhs: DVector<f64>,
    /// `W⁻¹ J_uᵀ` (n × r), the Gram matrix `J_u W⁻¹ J_uᵀ + λ² 1` (r × r), the pseudo-inverse
    /// `J⁺` (n × r) and its transpose (r × n), solved for.
    w_inv_jt: DMatrix<f64>,
    gram: DMatrix<f64>,
    pseudo_inverse: DMatrix<f64>,
    pseudo_inverse_t: DMatrix<f64>,
    /// A copy of `M_r` to factor.
    mass: DMatrix<f64>,
    /// The null-space task ν'_0 and its projection, the configuration probe of its gradient.
    null: DVector<f64>,
    task_null: DVector<f64>,
    probe: DVector<f64>,
    /// ν' and its pieces.
    nu_dot: DVector<f64>,
    projected: DVector<f64>,
    /// The margin task's gradient `∇β` over the reduced columns (zero on the wheels) and its
    /// direction `W⁻¹ ∇β`.
    margin_gradient: DVector<f64>,
    margin_direction: DVector<f64>,
    /// The limit weights `d_k` of the weighted-least-norm pseudo-inverse (1: a joint away from
    /// its limits or moving away from them).
    limit_scale: DVector<f64>,
}

impl TaskScratch {
    fn new(model: &Model, rows: usize) -> Self {
        let n = model.nu();
        Self {
            j_u: DMatrix::zeros(rows, n),
            task_rate: DVector::zeros(rows),
            rhs: DVector::zeros(rows),
            w_inv_jt: DMatrix::zeros(n, rows),
            gram: DMatrix::zeros(rows, rows),
            pseudo_inverse: DMatrix::zeros(n, rows),
            pseudo_inverse_t: DMatrix::zeros(rows, n),
            mass: DMatrix::zeros(n, n),
            null: DVector::zeros(n),
            task_null: DVector::zeros(rows),
            probe: DVector::zeros(model.nv()),
            nu_dot: DVector::zeros(n),
            projected: DVector::zeros(n),
            margin_gradient: DVector::zeros(n),
            margin_direction: DVector::zeros(n),
            limit_scale: DVector::from_element(n, 1.0),
        }
    }
}

impl TaskSpace {
    /// A controller on the nominal `model`, which needs an end effector and at least as many
    /// reduced coordinates as task rows (3, or 6 with orientation).
    pub fn new(model: Model, gains: TaskSpaceGains) -> Result<Self, ControlError> {
        let frame = super::end_effector(&model, "task-space controller")?;
        let rows = if gains.orientation.is_some() { 6 } else { 3 };
        if model.nu() < rows {
            return Err(ControlError::Unsuitable {
                reason: format!(
                    "the task-space controller tracks {rows} end-effector rows but {} has only {} \
                 reduced coordinates ({}); track the position only",
                    model.name,
                    model.nu(),
                    model.reduced_names.join(", ")
                ),
            });
        }
        for (name, value) in [
            ("posture_frequency", gains.posture_frequency),
            ("limit_margin", gains.limit_margin),
            ("manipulability", gains.manipulability),
            ("damping", gains.damping),
        ] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(ControlError::Unsuitable {
                    reason: format!("the task-space controller's {name} must be ≥ 0, not {value}"),
                });
            }
        }
        let wheel_column = model
            .reduced_coordinates
            .iter()
            .map(|c| model.wheels.iter().any(|w| w.coordinate == *c))
            .collect();
        Ok(Self {
            data: Data::new(&model),
            reduced: ReducedData::new(&model),
            gains,
            frame,
            posture: None,
            initial_rotation: Matrix3::identity(),
            wheel_column,
            last_u: Vector3::zeros(),
            command_signals: SignalRange::default(),
            saturated_signal: None,
            saturated: 0.0,
            scratch: TaskScratch::new(&model, rows),
            stability: None,
            model,
        })
    }

    /// Uses the redundancy to keep the force-angle margin at rest above `2 margin` on the
    /// robot's `supports` where it can: below it, the null-space task gets the step
    /// `Δq = (2m − β) W⁻¹∇β / (∇βᵀ W⁻¹ ∇β)` (the Gauss–Newton step that raises the margin to 2m
    /// in the pseudo-inverse's metric; `∇β` over the joints other than the wheels, by central
    /// differences) with the joint-limit push's stiffness `16 ω_n²`. The projection turns it
    /// into platform motion that keeps the end effector on its path (drive rather than reach). The [`super::StabilityGuard`] a scenario
    /// puts around the controller slows the task when this is not enough.
    pub fn with_stability_margin(
        mut self,
        supports: Supports,
        margin: f64,
    ) -> Result<Self, ControlError> {
        self.stability = Some((margin, MarginPredictor::new(self.model.clone(), supports)?));
        Ok(self)
    }

    /// One control step on the lent scratch `w`, torques into `tau`.
    fn control_with(
        &mut self,
        sensed: &Sensed,
        desired: &Desired,
        w: &mut TaskScratch,
        tau: &mut DVector<f64>,
    ) -> Result<(), ControlError> {
        let (q, nu) = (&sensed.q, &sensed.nu);
        reduced_dynamics(&self.model, &mut self.data, &mut self.reduced, q, nu);
        let pose = frame_placement(&self.model, &mut self.data, q, self.frame);
        if self.posture.is_none() {
            self.posture = Some(q.clone());
            self.initial_rotation = pose.rotation;
        }
        self.null_space_task(q, nu, &mut w.null, &mut w.probe);
        self.stability_task(q, w);
        let rows = w.rhs.len();
        let j = frame_jacobian(&self.model, &mut self.data, q, self.frame);
        // J rows are [linear; angular]: the task takes the first `rows`.
        product_by_columns(&mut w.j_u, &j.rows(0, rows), &self.reduced.basis);
        w.task_rate.gemv(1.0, &w.j_u, nu, 0.0);
        let (drift_linear, drift_angular) = frame_accelerations(
            &self.model,
            &mut self.data,
            q,
            &self.reduced.velocity,
            &self.reduced.basis_rate,
            self.frame,
        );
        let g = &self.gains;
        let task_rate = &w.task_rate;
        let y_dot = Vector3::new(task_rate[0], task_rate[1], task_rate[2]);
        let e = pose.translation - desired.position;
        let e_dot = y_dot - desired.velocity;
        let u = desired.acceleration - g.k1.component_mul(&e_dot) - g.k2.component_mul(&e);
        self.last_u = u;
        w.rhs.rows_mut(0, 3).copy_from(&(u - drift_linear));
        if let Some((kp, kd)) = g.orientation {
            let omega = Vector3::new(task_rate[3], task_rate[4], task_rate[5]);
            let error = rotation_vector(&(pose.rotation * self.initial_rotation.transpose()));
            let u_r = -kd * omega - kp * error;
            w.rhs.rows_mut(3, 3).copy_from(&(u_r - drift_angular));
        }
        let configuration_now = || configuration(&self.model.coordinate_names, q);
        // Conditioning of the task Jacobian: its singular values from J_u J_uᵀ.
        let (sigma_min, sigma_max) = singular_value_range(&w.j_u);
        if !(sigma_min >= SINGULAR_RATIO * sigma_max && sigma_min > 0.0) && g.damping == 0.0 {
            return Err(ControlError::Singular {
                time: sensed.time,
                which: "end-effector Jacobian J S".into(),
                sigma: sigma_min,
                configuration: configuration_now(),
            });
        }
        // W⁻¹ Jᵀ, by Cholesky of M_r (inertia weighting) or as is; with joints near a limit
        // and moving towards it, of D W D (D = diag d_k, the limit weights): D⁻¹ W⁻¹ D⁻¹ Jᵀ.
        w.j_u.transpose_to(&mut w.w_inv_jt);
        let limited = g.limit_weighting && self.limit_weights(q, nu, &mut w.limit_scale);
        if limited {
            scale_rows(&mut w.w_inv_jt, &w.limit_scale);
        }
        if let Weighting::Inertia = g.weighting {
            w.mass.copy_from(&self.reduced.mass_matrix);
            let not_definite = || ControlError::NotFinite {
                time: sensed.time,
                what: "reduced mass matrix (not positive definite)".into(),
                configuration: configuration_now(),
            };
            let mass = std::mem::take(&mut w.mass);
            let chol = nalgebra::Cholesky::new(mass).ok_or_else(not_definite)?;
            chol.solve_mut(&mut w.w_inv_jt);
            w.mass = chol.unpack();
        }
        if limited {
            scale_rows(&mut w.w_inv_jt, &w.limit_scale);
        }
        // J⁺ = W⁻¹ Jᵀ G⁻¹ with the Gram matrix G = J W⁻¹ Jᵀ + λ² 1 (symmetric positive
        // definite): J⁺ᵀ = G⁻¹ (W⁻¹ Jᵀ)ᵀ by one Cholesky solve.
        product_by_columns(&mut w.gram, &w.j_u, &w.w_inv_jt);
        for i in 0..rows {
            w.gram[(i, i)] += g.damping * g.damping;
        }
        let gram = std::mem::take(&mut w.gram);
        let chol = nalgebra::Cholesky::new(gram).ok_or_else(|| ControlError::Singular {
            time: sensed.time,
            which: "end-effector Jacobian J S".into(),
            sigma: sigma_min,
            configuration: configuration_now(),
        })?;
        w.w_inv_jt.transpose_to(&mut w.pseudo_inverse_t);
        chol.solve_mut(&mut w.pseudo_inverse_t);
        w.gram = chol.unpack();
        w.pseudo_inverse_t.transpose_to(&mut w.pseudo_inverse);
        // ν' = J⁺ rhs + (1 − J⁺ J) ν'_0
        w.nu_dot.gemv(1.0, &w.pseudo_inverse, &w.rhs, 0.0);
        w.task_null.gemv(1.0, &w.j_u, &w.null, 0.0);
        w.projected.copy_from(&w.null);
        w.projected.gemv(-1.0, &w.pseudo_inverse, &w.task_null, 1.0);
        w.nu_dot += &w.projected;
        let look_ahead = g.friction_look_ahead.unwrap_or(1.0 / g.k1.max());
        friction_toward_command(
            &self.model,
            &mut self.reduced.bias,
            (nu, &w.nu_dot),
            look_ahead,
        );
        // τ = M_r ν' + h_r
        self.reduced.mass_matrix.mul_to(&w.nu_dot, tau);
        *tau += &self.reduced.bias;
        if tau.iter().any(|t| !t.is_finite()) {
            return Err(ControlError::NotFinite {
                time: sensed.time,
                what: "torque".into(),
                configuration: configuration_now(),
            });
        }
        self.saturated = 0.0;
        for (k, &c) in self.model.reduced_coordinates.iter().enumerate() {
            let limit = self.model.effort_limits[c];
            if tau[k].abs() > limit {
                tau[k] = tau[k].clamp(-limit, limit);
                self.saturated += 1.0;
            }
        }
        Ok(())
    }

    /// Adds the margin task of [`TaskSpace::with_stability_margin`] to the null-space
    /// acceleration `w.null`. Its direction is the margin's gradient in the pseudo-inverse's
    /// metric, `W⁻¹ ∇β`: the projector `1 − J⁺ J_u` keeps what raises β only for a gradient in
    /// that metric (`∇βᵀ (1 − J⁺ J_u) W⁻¹ ∇β ≥ 0`; with `W = M_r` an arm-only `∇β` could be
    /// turned into a motion that lowers it). The step `Δq = (2m − β) W⁻¹∇β / (∇βᵀ W⁻¹ ∇β)`
    /// raises the margin at rest to 2m to first order.
    fn stability_task(&mut self, q: &DVector<f64>, w: &mut TaskScratch) {
        // Without spare coordinates the projector is zero: nothing to do.
        let Some((margin, predictor)) = self
            .stability
            .as_mut()
            .filter(|_| self.model.nu() > w.rhs.len())
        else {
            return;
        };
        let floor = 2.0 * *margin;
        let beta = predictor.at_rest(q);
        if !(beta < floor && beta.is_finite()) {
            return;
        }
        let h = 1e-6;
        w.probe.copy_from(q);
        for (k, &c) in self.model.reduced_coordinates.iter().enumerate() {
            if self.wheel_column[k] {
                w.margin_gradient[k] = 0.0;
                continue;
            }
            w.probe[c] = q[c] + h;
            let plus = predictor.at_rest(&w.probe);
            w.probe[c] = q[c] - h;
            let minus = predictor.at_rest(&w.probe);
            w.probe[c] = q[c];
            let g = (plus - minus) / (2.0 * h);
            w.margin_gradient[k] = if g.is_finite() { g } else { 0.0 };
        }
        w.margin_direction.copy_from(&w.margin_gradient);
        if let Weighting::Inertia = self.gains.weighting {
            w.mass.copy_from(&self.reduced.mass_matrix);
            let mass = std::mem::take(&mut w.mass);
            match nalgebra::Cholesky::new(mass) {
                Some(chol) => {
                    chol.solve_mut(&mut w.margin_direction);
                    w.mass = chol.unpack();
                }
                // Not definite: the law stops with its own error further on.
                None => {
                    w.mass = DMatrix::zeros(self.model.nu(), self.model.nu());
                    return;
                }
            }
        }
        let metric = w.margin_gradient.dot(&w.margin_direction);
        if metric > 0.0 {
            let wn = self.gains.posture_frequency;
            let stiffness = 16.0 * wn * wn;
            w.null.axpy(
                stiffness * (floor - beta) / metric,
                &w.margin_direction,
                1.0,
            );
        }
    }

    /// The weighted-least-norm limit weights (Chan and Dubey, 1995) into `scale` as `1 / d_k`:
    /// a joint inside its `limit_margin` and moving towards the limit weighs
    /// `d_k² = 1 + LIMIT_WEIGHT p²` in the pseudo-inverse's metric, `p` how far into the margin
    /// it is (1 at the limit), in its own units (rad or m), so that the task moves it less the
    /// nearer it is to its limit and the redundant joints take the motion; the null-space push
    /// brings it back. Returns whether any weight is not 1.
    fn limit_weights(&self, q: &DVector<f64>, nu: &DVector<f64>, scale: &mut DVector<f64>) -> bool {
        let mut any = false;
        for (k, &c) in self.model.reduced_coordinates.iter().enumerate() {
            scale[k] = 1.0;
            if self.wheel_column[k] {
                continue;
            }
            let (lower, upper) = self.model.position_limits[c];
            let margin = self.gains.limit_margin * (upper - lower);
            if !(margin > 0.0 && margin.is_finite()) {
                continue;
            }
            let depth = if q[c] < lower + margin && nu[k] < 0.0 {
                (lower + margin - q[c]) / margin
            } else if q[c] > upper - margin && nu[k] > 0.0 {
                (q[c] - (upper - margin)) / margin
            } else {
                continue;
            };
            scale[k] = 1.0 / (1.0 + LIMIT_WEIGHT * depth * depth).sqrt();
            any = true;
        }
        any
    }

    /// The null-space acceleration `ν'_0` into `a`: posture hold, wheel damping, limit push,
    /// and the manipulability gradient (central differences, 1e-6 rad or m; `probe` is scratch).
    fn null_space_task(
        &mut self,
        q: &DVector<f64>,
        nu: &DVector<f64>,
        a: &mut DVector<f64>,
        probe: &mut DVector<f64>,
    ) {
        let wn = self.gains.posture_frequency;
        let q0 = self.posture.as_ref().unwrap_or(q);
        for (k, &c) in self.model.reduced_coordinates.iter().enumerate() {
            if self.wheel_column[k] {
                a[k] = -2.0 * wn * nu[k];
                continue;
            }
            a[k] = wn * wn * (q0[c] - q[c]) - 2.0 * wn * nu[k];
            let (lower, upper) = self.model.position_limits[c];
            let margin = self.gains.limit_margin * (upper - lower);
            if margin > 0.0 && margin.is_finite() {
                // A spring at 4 ω_n that starts at the edge of the margin.
                let stiffness = 16.0 * wn * wn;
                if q[c] < lower + margin {
                    a[k] += stiffness * (lower + margin - q[c]);
                } else if q[c] > upper - margin {
                    a[k] -= stiffness * (q[c] - (upper - margin));
                }
            }
        }
        if self.gains.manipulability > 0.0 && !self.model.arm.is_empty() {
            let h = 1e-6;
            probe.copy_from(q);
            for &c in &self.model.arm {
                let Some(k) = self.model.reduced_column(c) else {
                    continue;
                };
                probe[c] = q[c] + h;
                let plus = manipulability(&self.model, &mut self.data, probe, self.frame);
                probe[c] = q[c] - h;
                let minus = manipulability(&self.model, &mut self.data, probe, self.frame);
                probe[c] = q[c];
                a[k] += self.gains.manipulability * (plus - minus) / (2.0 * h);
            }
        }
    }
}

/// The manipulability `√det(J Jᵀ)` (4.9) of the arm's position Jacobian at `q`.
pub(super) fn manipulability(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    frame: usize,
) -> f64 {
    let j = crate::model::frame_jacobian(model, data, q, frame);
    // J Jᵀ over the arm's columns, summed column after column as the matrix product does.
    let mut jjt = Matrix3::zeros();
    for (k, &c) in model.arm.iter().enumerate() {
        for r in 0..3 {
            for s in 0..3 {
                let term = j[(r, c)] * j[(s, c)];
                jjt[(r, s)] = if k == 0 { term } else { jjt[(r, s)] + term };
            }
        }
    }
    jjt.determinant().max(0.0).sqrt()
}

/// The smallest and largest singular values of a task Jacobian of 3 or 6 rows (the square
/// roots of the eigenvalues of `J Jᵀ`, on the stack), for the conditioning test.
fn singular_value_range(j: &DMatrix<f64>) -> (f64, f64) {
    let gram = |r: usize, c: usize| j.row(r).dot(&j.row(c));
    let eigenvalues: &[f64] = match j.nrows() {
        3 => {
            &nalgebra::Matrix3::from_fn(gram)
                .symmetric_eigenvalues()
                .data
                .0[0]
        }
        _ => {
            &nalgebra::Matrix6::from_fn(gram)
                .symmetric_eigenvalues()
                .data
                .0[0]
        }
    };
    let sigma = |x: f64| x.max(0.0).sqrt();
    eigenvalues
        .iter()
        .fold((f64::INFINITY, 0.0), |(lo, hi), &x| {
            (lo.min(sigma(x)), hi.max(sigma(x)))
        })
}

/// `log(R)` as a rotation vector (axis times angle), robust near the identity: with
/// `w = vee(R − Rᵀ)/2 = sin θ · axis` and `cos θ = (tr R − 1)/2`, `θ = atan2(|w|, cos θ)` and the
/// vector is `θ w / |w|` (`w` itself as θ → 0).
fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    let w = 0.5
        * Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
    let sin = w.norm();
    let cos = 0.5 * (r.trace() - 1.0);
    let angle = sin.atan2(cos);
    if sin < 1e-12 {
        w
    } else {
        w * (angle / sin)
    }
}

impl Controller for TaskSpace {
    fn control_into(
        &mut self,
        sensed: &Sensed,
        desired: &Desired,
        _period: f64,
        tau: &mut DVector<f64>,
    ) -> Result<(), ControlError> {
        let mut w = std::mem::take(&mut self.scratch);
        let result = self.control_with(sensed, desired, &mut w, tau);
        self.scratch = w;
        result
    }

    fn declare_signals(&mut self, schema: &mut SchemaBuilder) {
        self.command_signals = super::declare_command(schema);
        self.saturated_signal = Some(schema.declare("saturated_joints", "1", SignalKind::Internal));
    }

    fn write_signals(&self, row: &mut RowSink) {
        row.write_range(self.command_signals, self.last_u.iter().copied());
        if let Some(id) = self.saturated_signal {
            row.write(id, self.saturated);
        }
    }
}

/// How heavily a joint at its limit weighs in the weighted-least-norm pseudo-inverse, relative
/// to its weight away from it (the task then asks it about 1 % of what it would).
const LIMIT_WEIGHT: f64 = 1e4;

/// Row `k` of `m` times `scale[k]`.
fn scale_rows(m: &mut DMatrix<f64>, scale: &DVector<f64>) {
    for (k, &f) in scale.iter().enumerate() {
        if f != 1.0 {
            m.row_mut(k).scale_mut(f);
        }
    }
}

/// The joints' nominal friction in the direction of the commanded motion, the rate a velocity
/// loop of gain K1 would reach, `f tanh((ν + T ν')/ε)` with `T` the look-ahead
/// (`friction_look_ahead`, default 1/K1), in place of the bias's `f tanh(ν/ε)`: at the measured
/// rate it is zero at a standstill, and a joint that sticks would wait for the error to grow.
fn friction_toward_command(
    model: &Model,
    bias: &mut DVector<f64>,
    (nu, nu_dot): (&DVector<f64>, &DVector<f64>),
    look_ahead: f64,
) {
    for (i, &c) in model.reduced_coordinates.iter().enumerate() {
        let friction = model.joint_friction[c];
        if friction > 0.0 {
            let aimed = nu[i] + look_ahead * nu_dot[i];
            bias[i] += friction
                * ((aimed / FRICTION_VELOCITY).tanh() - (nu[i] / FRICTION_VELOCITY).tanh());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::rotation_vector;
    use nalgebra::{Rotation3, Vector3};

    #[test]
    fn rotation_vectors_are_right_near_the_identity_and_far_from_it() {
        for v in [
            Vector3::new(1e-9, -2e-9, 3e-9),
            Vector3::new(0.3, -0.2, 0.1),
            Vector3::new(0.0, 0.0, 3.0),
        ] {
            let r = Rotation3::from_scaled_axis(v).into_inner();
            assert!(
                (rotation_vector(&r) - v).norm() < 1e-12 * v.norm().max(1.0),
                "{v}"
            );
        }
        // A matrix a hair off orthogonal near the identity stays finite (acos would not).
        let mut r = nalgebra::Matrix3::identity();
        r[(0, 0)] += 1e-15;
        assert!(rotation_vector(&r).iter().all(|x| x.is_finite()));
    }
}
