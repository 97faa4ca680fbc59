//! Chapter 4's arm law for any chain: the interaction controller's Slotine–Li robust adaptive
//! control (4.31)–(4.37) with the σ-modification (4.29)–(4.30), on the general model's
//! regressor ([`crate::model::regressor`]) instead of the report's closed form (4.48).
//!
//! In the arm-base frame (the platform's axes, origin at the first arm joint), with the desired
//! point brought there by (4.39)–(4.46) as the report does, `e = x_e − x_d`,
//! `x_r' = x_d' − Λ e`, `x_r'' = x_d'' − Λ e'` and the arm's position Jacobian `J` (3 × n, the arm
//! joints on a platform held still) with its rate `J'`:
//!
//! `q_r' = J⁺ x_r' + (1 − J⁺J) z'`,  `q_r'' = J⁺ (x_r'' − J' q_r') + (1 − J⁺J) z''`,
//!
//! `J⁺ = W⁻¹ Jᵀ (J W⁻¹ Jᵀ + λ² 1)⁻¹` (`W` the arm's block of the mass matrix, or 1), with the
//! posture `z' = −ω_n (q − q_0)`, `z'' = −ω_n q'` in the null space (redundancy resolved as in the
//! task-space controller); for three joints `J⁺ = J⁻¹` and the law is the report's. Then
//! `s = q' − q_r'`, `τ = Y(q, q', q_r', q_r'') π̂ − K_D s` and `π̂' = −σ Γ π̂ − Γ Yᵀ s`, where `Y` is the
//! Slotine–Li regressor of the arm on a still platform, over the ten parameters of every body
//! the arm carries (or those of the named links; the others stay at their nominal values).
//!
//! The look-ahead distance where (4.12)–(4.14) do not apply: the posture that maximizes the
//! manipulability `w = √det(J Jᵀ)` (4.9), found numerically, and its horizontal reach from the
//! arm base. On the report's arm it reproduces (4.12)–(4.14) (tested).

use super::task_space::{manipulability, Weighting};
use super::{clearly_well_conditioned, configuration, ControlError, SINGULAR_RATIO};
use crate::log::{Signal, SignalKind};
use crate::model::regressor::{model_parameters, RegressorWork, BODY_PARAMETERS};
use crate::model::{kinematics, Data, JointModel, Kinematics, Model, PLATFORM_BODY};
use crate::sensing::Sensed;
use crate::spatial::Placement;
use crate::trajectory::Desired;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Gains of the arm law for any chain (and of the joints outside it).
#[derive(Clone, Debug, PartialEq)]
pub struct ChainGains {
    /// Γ for each body's mass, first moment and rotational inertia (per unit of each).
    pub gamma: [f64; 3],
    /// Links whose parameters adapt (`None`: every body the arm carries).
    pub adapt_links: Option<Vec<String>>,
    /// The pseudo-inverse weighting of redundant arms.
    pub weighting: Weighting,
    /// Null-space posture rate ω_n of redundant arms, 1/s.
    pub posture_frequency: f64,
    /// Natural frequency of the PD that holds the joints outside the law (a head, fingers), rad/s.
    pub hold_frequency: f64,
}

impl Default for ChainGains {
    /// Γ = (0.1, 0.01, 0.001), every carried body adapting,
    /// identity weighting (the arm's own mass block would send the motion into light wrist
    /// rolls: on `big_interaction` the forearm roll swung 3.9 rad and hit its limit), posture
    /// at 2 /s, held joints at 5 rad/s.
    fn default() -> Self {
        Self {
            gamma: [0.1, 0.01, 0.001],
            adapt_links: None,
            weighting: Weighting::Identity,
            posture_frequency: 2.0,
            hold_frequency: 5.0,
        }
    }
}

/// What an arm law asks: the torques and the reference accelerations `q_r''` of the arm
/// joints, and the end effector's velocity from the arm alone, in platform axes (`J_m q_a'`).
#[derive(Default)]
pub(super) struct ArmCommand {
    pub(super) torques: DVector<f64>,
    pub(super) qr_ddot: DVector<f64>,
    pub(super) ee_velocity: Vector3<f64>,
}

impl ArmCommand {
    /// A command for an arm of `n` joints.
    pub(super) fn new(n: usize) -> Self {
        Self {
            torques: DVector::zeros(n),
            qr_ddot: DVector::zeros(n),
            ee_velocity: Vector3::zeros(),
        }
    }
}

/// The switching σ-modification (4.29)–(4.30): 0 below `a0`, rising to σ0 at `2 a0`.
pub(super) fn sigma_modification(norm: f64, a0: f64, sigma0: f64) -> f64 {
    if norm < a0 {
        0.0
    } else if norm < 2.0 * a0 {
        sigma0 * (norm / a0 - 1.0)
    } else {
        sigma0
    }
}

/// What the chain law takes from the interaction controller's gains.
pub(super) struct ChainSettings<'a> {
    pub(super) chain: &'a ChainGains,
    /// K_D per arm joint, or one for all.
    pub(super) kd_arm: &'a [f64],
    /// Λ (diagonal), 1/s.
    pub(super) lambda: Vector3<f64>,
    /// σ0 of the σ-modification.
    pub(super) sigma0: f64,
    /// a0 of the σ-modification (`None`: twice the nominal parameters' norm).
    pub(super) a0: Option<f64>,
    /// π̂(0) = estimate_scale · π.
    pub(super) estimate_scale: f64,
    /// Damped least-squares λ (0: stop at a singular arm Jacobian).
    pub(super) damping: f64,
}

/// The robot's geometry at the sensed configuration that both arm laws and the platform law
/// need, from one forward-kinematics pass (refilled in place every control step), with the
/// arm's position Jacobian and its rate in platform axes ([`chain_kinematics`]).
#[derive(Default)]
pub(super) struct Geometry {
    /// Pose of the platform (root link) frame in the world.
    pub(super) root: Placement,
    /// World position of the first arm joint (the arm base).
    pub(super) arm_base: Vector3<f64>,
    /// World position of the end effector.
    pub(super) ee: Vector3<f64>,
    /// World axis and origin of each arm joint, and whether it is prismatic.
    pub(super) axes: Vec<Vector3<f64>>,
    pub(super) origins: Vec<Vector3<f64>>,
    pub(super) prismatic: Vec<bool>,
    /// The sensed arm joint rates `q_a'`.
    pub(super) arm_rates: Vec<f64>,
    /// `J` (3 × n) and `J'` of [`chain_kinematics`] at `q_a'`.
    pub(super) jacobian: DMatrix<f64>,
    pub(super) jacobian_rate: DMatrix<f64>,
}

impl Geometry {
    /// Room for an arm of `n` joints.
    pub(super) fn new(n: usize) -> Self {
        Self {
            axes: Vec::with_capacity(n),
            origins: Vec::with_capacity(n),
            prismatic: Vec::with_capacity(n),
            arm_rates: Vec::with_capacity(n),
            jacobian: DMatrix::zeros(3, n),
            jacobian_rate: DMatrix::zeros(3, n),
            ..Self::default()
        }
    }
}

/// The desired point in the arm-base frame, (4.39)–(4.46).
pub(super) struct PlatformTarget {
    pub(super) position: Vector3<f64>,
    pub(super) velocity: Vector3<f64>,
    pub(super) acceleration: Vector3<f64>,
    /// `Rᵀ(θ)`: world to platform axes.
    pub(super) rotation_transpose: Matrix3<f64>,
}

fn yaw_transpose(theta: f64) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
    let (s, c) = theta.sin_cos();
    let rt = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    let d = Matrix3::new(-s, c, 0.0, -c, -s, 0.0, 0.0, 0.0, 0.0);
    let dd = Matrix3::new(-c, -s, 0.0, s, -c, 0.0, 0.0, 0.0, 0.0);
    (rt, d, dd)
}

/// The desired point, velocity and acceleration in the arm-base frame (4.39)–(4.46). The
/// platform's accelerations are not sensed: its body-frame twist is held constant.
pub(super) fn desired_in_platform(
    sensed: &Sensed,
    desired: &Desired,
    geometry: &Geometry,
) -> PlatformTarget {
    let (q, v) = (&sensed.q, &sensed.v);
    let theta = q[PLATFORM_BODY];
    let theta_dot = v[PLATFORM_BODY];
    let root_velocity = Vector3::new(v[0], v[1], 0.0);
    let spin = Vector3::new(0.0, 0.0, theta_dot);
    let (rt, drt, ddrt) = yaw_transpose(theta);
    let arm_base = geometry.arm_base;
    let base_velocity = root_velocity + spin.cross(&(arm_base - geometry.root.translation));
    let base_acceleration = spin.cross(&base_velocity);
    let rel = desired.position - arm_base;
    let rel_dot = desired.velocity - base_velocity;
    let rel_ddot = desired.acceleration - base_acceleration;
    PlatformTarget {
        position: rt * rel,
        velocity: drt * rel * theta_dot + rt * rel_dot,
        acceleration: ddrt * rel * (theta_dot * theta_dot)
            + drt * rel_dot * (2.0 * theta_dot)
            + rt * rel_ddot,
        rotation_transpose: rt,
    }
}

/// The arm's position Jacobian `J` and its rate `J'` in platform axes (columns: the arm
/// joints), for the arm moving with `q_a'` (`geometry.arm_rates`) on a platform held still. For a revolute joint k
/// with world axis a_k at origin o_k and the tip at p: column k = a_k × (p − o_k), rate
/// a_k' × (p − o_k) + a_k × (p' − o_k'); for a prismatic one a_k and a_k'; a_k' = ω_(k−1) × a_k,
/// exactly (no differences). Written into `geometry.jacobian` and `geometry.jacobian_rate`.
pub(super) fn chain_kinematics(geometry: &mut Geometry) {
    let mut jacobian = std::mem::take(&mut geometry.jacobian);
    let mut rate = std::mem::take(&mut geometry.jacobian_rate);
    let qa_dot = &geometry.arm_rates;
    let rt = geometry.root.rotation.transpose();
    let (axes, origins, tip) = (&geometry.axes, &geometry.origins, &geometry.ee);
    let n = axes.len();
    let joint_velocity = |j: usize, x: &Vector3<f64>| {
        if geometry.prismatic[j] {
            axes[j] * qa_dot[j]
        } else {
            axes[j].cross(&(x - origins[j])) * qa_dot[j]
        }
    };
    let point_velocity = |x: &Vector3<f64>, upto: usize| {
        (0..upto).fold(Vector3::zeros(), |acc, j| acc + joint_velocity(j, x))
    };
    let tip_velocity = point_velocity(tip, n);
    let mut omega_parent = Vector3::zeros();
    for k in 0..n {
        let axis_rate = omega_parent.cross(&axes[k]);
        if geometry.prismatic[k] {
            jacobian.set_column(k, &(rt * axes[k]));
            rate.set_column(k, &(rt * axis_rate));
        } else {
            let lever = tip - origins[k];
            let origin_velocity = point_velocity(&origins[k], k);
            jacobian.set_column(k, &(rt * axes[k].cross(&lever)));
            rate.set_column(
                k,
                &(rt * (axis_rate.cross(&lever)
                    + axes[k].cross(&(tip_velocity - origin_velocity)))),
            );
            omega_parent += axes[k] * qa_dot[k];
        }
    }
    geometry.jacobian = jacobian;
    geometry.jacobian_rate = rate;
}

/// The chain arm law's state: which parameters it estimates and their estimates.
pub struct ChainArm {
    /// Bodies the arm carries (their parameters enter the regressor).
    carried: Vec<usize>,
    /// Columns of the full regressor for the carried bodies' parameters.
    columns: Vec<usize>,
    nominal: DVector<f64>,
    estimate: DVector<f64>,
    gamma: DVector<f64>,
    kd: DVector<f64>,
    a0: f64,
    pub(super) sigma: f64,
    posture: Option<DVector<f64>>,
    scratch: Box<ChainScratch>,
}

/// The chain law's intermediates, kept between control steps so that a step allocates nothing.
struct ChainScratch {
    qa: DVector<f64>,
    qa_dot: DVector<f64>,
    /// `W⁻¹ Jᵀ` (n × 3), `J⁺` (n × 3) and `1 − J⁺ J` (n × n).
    w_inv_jt: DMatrix<f64>,
    pseudo_inverse: DMatrix<f64>,
    projector: DMatrix<f64>,
    /// The arm's block of the mass matrix (for the inertia weighting).
    block: DMatrix<f64>,
    z_dot: DVector<f64>,
    z_ddot: DVector<f64>,
    null_motion: DVector<f64>,
    qr_dot: DVector<f64>,
    s: DVector<f64>,
    /// Full-size rates of the regressor: the arm's `q'`, `q_r'`, `q_r''`, zero elsewhere.
    v_arm: DVector<f64>,
    v_r: DVector<f64>,
    a_r: DVector<f64>,
    regressor_work: RegressorWork,
    /// The full regressor (nv × 10 nv), its arm rows and adapted columns (n × p), and `Yᵀ s`.
    full: DMatrix<f64>,
    y: DMatrix<f64>,
    y_s: DVector<f64>,
}

impl ChainScratch {
    /// The weighted, damped pseudo-inverse of the arm Jacobian `j` at the sensed state, and
    /// its null-space projector: `J⁺ = W⁻¹ Jᵀ (J W⁻¹ Jᵀ + λ² 1)⁻¹` (W the arm's mass matrix or
    /// 1), `1 − J⁺ J`. A Jacobian near a singularity without damping is refused.
    fn resolve(
        &mut self,
        model: &Model,
        fk: &mut Kinematics,
        sensed: &Sensed,
        j: &DMatrix<f64>,
        gains: &ChainSettings,
    ) -> Result<(), ControlError> {
        let arm = &model.arm;
        let n = arm.len();
        let configuration_now = || configuration(&model.coordinate_names, &sensed.q);
        // Conditioning: the singular values of J from those of the 3 × 3 J Jᵀ, computed only
        // where the cheap bound cannot decide (or for an error message).
        let jjt = Matrix3::from_fn(|r, c| j.row(r).dot(&j.row(c)));
        let singular_values = || jjt.symmetric_eigenvalues().map(|x| x.max(0.0).sqrt());
        let sigma_min = || singular_values().min();
        let well_conditioned =
            clearly_well_conditioned(jjt.determinant().max(0.0).sqrt(), jjt.trace()) || {
                let sigma = singular_values();
                sigma.min() >= SINGULAR_RATIO * sigma.max() && sigma.min() > 0.0
            };
        if !well_conditioned && gains.damping == 0.0 {
            return Err(ControlError::Singular {
                time: sensed.time,
                which: "arm Jacobian J_m".into(),
                sigma: sigma_min(),
                configuration: configuration_now(),
            });
        }
        // W⁻¹ Jᵀ
        j.transpose_to(&mut self.w_inv_jt);
        if let Weighting::Inertia = gains.chain.weighting {
            let m = fk.crba();
            for r in 0..n {
                for c in 0..n {
                    self.block[(r, c)] = m[(arm[r], arm[c])];
                }
            }
            let cholesky = nalgebra::Cholesky::new(std::mem::take(&mut self.block));
            let Some(cholesky) = cholesky else {
                self.block = DMatrix::zeros(n, n);
                return Err(ControlError::NotFinite {
                    time: sensed.time,
                    what: "arm mass matrix (not positive definite)".into(),
                    configuration: configuration_now(),
                });
            };
            cholesky.solve_mut(&mut self.w_inv_jt);
            self.block = cholesky.unpack();
        }
        let mut gram = Matrix3::zeros();
        gram.gemm(1.0, j, &self.w_inv_jt, 0.0);
        for i in 0..3 {
            gram[(i, i)] += gains.damping * gains.damping;
        }
        let gram_inv = gram.try_inverse().ok_or_else(|| ControlError::Singular {
            time: sensed.time,
            which: "arm Jacobian J_m".into(),
            sigma: sigma_min(),
            configuration: configuration_now(),
        })?;
        self.pseudo_inverse
            .gemm(1.0, &self.w_inv_jt, &gram_inv, 0.0);
        self.projector.gemm(-1.0, &self.pseudo_inverse, j, 0.0);
        for i in 0..n {
            self.projector[(i, i)] += 1.0;
        }
        Ok(())
    }

    /// The reference rates from the task's `x_r'`, `x_r''` and the posture's `z'`, `z''`:
    /// `q_r' = J⁺ x_r' + (1 − J⁺J) z'`, `q_r'' = J⁺ (x_r'' − J' q_r') + (1 − J⁺J) z''` (into
    /// `command.qr_ddot`), and the sliding variable `s = q' − q_r'`.
    fn reference_rates(
        &mut self,
        j_dot: &DMatrix<f64>,
        x_r_dot: &Vector3<f64>,
        x_r_ddot: &Vector3<f64>,
        command: &mut ArmCommand,
    ) {
        let qr_dot = &mut self.qr_dot;
        qr_dot.gemv(1.0, &self.pseudo_inverse, x_r_dot, 0.0);
        self.null_motion
            .gemv(1.0, &self.projector, &self.z_dot, 0.0);
        *qr_dot += &self.null_motion;
        let mut j_dot_qr_dot = Vector3::zeros();
        j_dot_qr_dot.gemv(1.0, j_dot, qr_dot, 0.0);
        let qr_ddot = &mut command.qr_ddot;
        qr_ddot.gemv(1.0, &self.pseudo_inverse, &(x_r_ddot - j_dot_qr_dot), 0.0);
        self.null_motion
            .gemv(1.0, &self.projector, &self.z_ddot, 0.0);
        *qr_ddot += &self.null_motion;
        for k in 0..self.s.len() {
            self.s[k] = self.qa_dot[k] - qr_dot[k];
        }
    }

    fn new(model: &Model, parameters: usize) -> Self {
        let (n, nv) = (model.arm.len(), model.nv());
        Self {
            qa: DVector::zeros(n),
            qa_dot: DVector::zeros(n),
            w_inv_jt: DMatrix::zeros(n, 3),
            pseudo_inverse: DMatrix::zeros(n, 3),
            projector: DMatrix::zeros(n, n),
            block: DMatrix::zeros(n, n),
            z_dot: DVector::zeros(n),
            z_ddot: DVector::zeros(n),
            null_motion: DVector::zeros(n),
            qr_dot: DVector::zeros(n),
            s: DVector::zeros(n),
            v_arm: DVector::zeros(nv),
            v_r: DVector::zeros(nv),
            a_r: DVector::zeros(nv),
            regressor_work: RegressorWork::new(model),
            full: DMatrix::zeros(nv, BODY_PARAMETERS * nv),
            y: DMatrix::zeros(n, parameters),
            y_s: DVector::zeros(parameters),
        }
    }
}

/// The arm posture of largest manipulability (4.9) within the joint limits, by gradient ascent
/// with a backtracking line search from a few deterministic starts, and the end effector's
/// horizontal distance from the arm base there: the reach the look-ahead point is set to.
pub fn optimal_reach(model: &Model, frame: usize) -> (f64, DVector<f64>) {
    let mut data = Data::new(model);
    let arm = &model.arm;
    let n = arm.len();
    let clamp = |q: &mut DVector<f64>| {
        for &c in arm {
            let (lo, hi) = model.position_limits[c];
            q[c] = q[c].clamp(lo, hi);
        }
    };
    let mut best = (f64::NEG_INFINITY, model.neutral());
    for start in 0..4 {
        let mut q = model.neutral();
        for (k, &c) in arm.iter().enumerate() {
            let (lo, hi) = model.position_limits[c];
            let middle = if lo.is_finite() && hi.is_finite() {
                0.5 * (lo + hi)
            } else {
                0.0
            };
            let nudge = match model.bodies[c].joint {
                JointModel::Revolute(_) => 0.5 * if (k + start) % 2 == 0 { 1.0 } else { -1.0 },
                JointModel::Prismatic(_) => 0.0,
            };
            q[c] = middle + if k == 0 { 0.0 } else { nudge };
        }
        clamp(&mut q);
        let mut w = manipulability(model, &mut data, &q, frame);
        let mut step = 0.1;
        for _ in 0..2000 {
            let h = 1e-6;
            let mut gradient = DVector::zeros(n);
            for (k, &c) in arm.iter().enumerate() {
                let (mut plus, mut minus) = (q.clone(), q.clone());
                plus[c] += h;
                minus[c] -= h;
                gradient[k] = (manipulability(model, &mut data, &plus, frame)
                    - manipulability(model, &mut data, &minus, frame))
                    / (2.0 * h);
            }
            let norm = gradient.norm();
            if norm < 1e-12 {
                break;
            }
            let mut improved = false;
            while step > 1e-12 {
                let mut trial = q.clone();
                for (k, &c) in arm.iter().enumerate() {
                    trial[c] += step * gradient[k] / norm;
                }
                clamp(&mut trial);
                let wt = manipulability(model, &mut data, &trial, frame);
                if wt > w {
                    q = trial;
                    w = wt;
                    step *= 2.0;
                    improved = true;
                    break;
                }
                step *= 0.5;
            }
            if !improved {
                break;
            }
        }
        if w > best.0 {
            best = (w, q);
        }
    }
    let q = best.1;
    let k = kinematics(model, &mut data, &q);
    let base = k.body_pose(arm[0]).translation;
    let ee = k.frame_pose(frame).translation;
    ((ee - base).xy().norm(), q)
}

impl ChainArm {
    /// The law on the nominal `model`: its carried bodies, their nominal parameters (the
    /// estimate starts at `estimate_scale` times them), and the optimal-posture reach.
    pub(super) fn new(
        model: &Model,
        frame: usize,
        gains: &ChainSettings,
    ) -> Result<(Self, f64), ControlError> {
        let chain = gains.chain;
        let n = model.arm.len();
        let first = model.arm[0];
        let carries = |mut body: usize| loop {
            if body == first {
                return true;
            }
            match model.bodies[body].parent {
                Some(p) => body = p,
                None => return false,
            }
        };
        let carried: Vec<usize> = (0..model.nv()).filter(|&b| carries(b)).collect();
        let adapted: Vec<usize> = match &chain.adapt_links {
            None => carried.clone(),
            Some(names) => {
                let mut out = Vec::new();
                for name in names {
                    let body = carried
                        .iter()
                        .copied()
                        .find(|&b| model.bodies[b].name == *name)
                        .ok_or_else(|| {
                            let bodies: Vec<&str> = carried
                                .iter()
                                .map(|&b| model.bodies[b].name.as_str())
                                .collect();
                            ControlError::Unsuitable {
                                reason: format!(
                                "adapt_links names '{name}', which is not a moving link the arm \
                                 carries ({})",
                                bodies.join(", ")
                            ),
                            }
                        })?;
                    out.push(body);
                }
                out
            }
        };
        let kd = match gains.kd_arm.len() {
            1 => DVector::from_element(n, gains.kd_arm[0]),
            len if len == n => DVector::from_column_slice(gains.kd_arm),
            len => {
                return Err(ControlError::Unsuitable {
                    reason: format!(
                "kd_arm has {len} values; the arm of {} has {n} joints (give {n}, or one for all)",
                model.name
            ),
                })
            }
        };
        let all = model_parameters(model);
        let mut columns = Vec::new();
        let mut gamma = Vec::new();
        for &b in &carried {
            for p in 0..BODY_PARAMETERS {
                columns.push(BODY_PARAMETERS * b + p);
                let g = match p {
                    0 => chain.gamma[0],
                    1..=3 => chain.gamma[1],
                    _ => chain.gamma[2],
                };
                gamma.push(if adapted.contains(&b) { g } else { 0.0 });
            }
        }
        let nominal = DVector::from_iterator(columns.len(), columns.iter().map(|&c| all[c]));
        let (reach, _) = optimal_reach(model, frame);
        let columns_len = columns.len();
        let a0 = gains.a0.unwrap_or(2.0 * nominal.norm());
        Ok((
            Self {
                carried,
                columns,
                estimate: &nominal * gains.estimate_scale,
                nominal,
                gamma: DVector::from_vec(gamma),
                kd,
                a0,
                sigma: 0.0,
                posture: None,
                scratch: Box::new(ChainScratch::new(model, columns_len)),
            },
            reach,
        ))
    }

    /// The nominal parameters, ten per carried body.
    pub fn nominal(&self) -> &DVector<f64> {
        &self.nominal
    }

    /// The current estimate.
    pub fn estimate(&self) -> &DVector<f64> {
        &self.estimate
    }

    /// The arm law at the sensed state into `command` (the torques, the reference
    /// accelerations and the arm's end-effector velocity); returns the tracking error `e` in
    /// platform axes. `fk` is the step's forward-kinematics pass at the sensed `q` (the mass
    /// matrix and the regressor reuse its placements). Every intermediate lives in the law's
    /// reused scratch space.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn law(
        &mut self,
        model: &Model,
        fk: &mut Kinematics,
        sensed: &Sensed,
        target: &PlatformTarget,
        geometry: &Geometry,
        gains: &ChainSettings,
        period: f64,
        command: &mut ArmCommand,
    ) -> Result<Vector3<f64>, ControlError> {
        let n = model.arm.len();
        let w = &mut self.scratch;
        for (k, &c) in model.arm.iter().enumerate() {
            w.qa[k] = sensed.q[c];
            w.qa_dot[k] = sensed.v[c];
        }
        let posture = self.posture.get_or_insert_with(|| w.qa.clone());
        let j = &geometry.jacobian;
        let x_e = target.rotation_transpose * (geometry.ee - geometry.arm_base);
        let e = x_e - target.position;
        let mut j_qa_dot = Vector3::zeros();
        j_qa_dot.gemv(1.0, j, &w.qa_dot, 0.0);
        let e_dot = j_qa_dot - target.velocity;
        let lambda = &gains.lambda;
        let x_r_dot = target.velocity - lambda.component_mul(&e);
        let x_r_ddot = target.acceleration - lambda.component_mul(&e_dot);
        w.resolve(model, fk, sensed, j, gains)?;
        let wn = gains.chain.posture_frequency;
        for k in 0..n {
            w.z_dot[k] = (w.qa[k] - posture[k]) * (-wn);
            w.z_ddot[k] = w.qa_dot[k] * (-wn);
        }
        w.reference_rates(&geometry.jacobian_rate, &x_r_dot, &x_r_ddot, command);
        self.adapt(model, fk, gains, period, command);
        command.ee_velocity = j_qa_dot;
        Ok(e)
    }

    /// The adaptive arm law at the reference rates in `command.qr_ddot` and the scratch's
    /// `s`, `q_r'`: `τ = Y π̂ − K_D s` into `command.torques`, and the estimate advanced by
    /// `π̂' = −σ Γ π̂ − Γ Yᵀ s` over `period`.
    fn adapt(
        &mut self,
        model: &Model,
        fk: &mut Kinematics,
        gains: &ChainSettings,
        period: f64,
        command: &mut ArmCommand,
    ) {
        let arm = &model.arm;
        let n = arm.len();
        let w = &mut self.scratch;
        // The regressor of the arm on a still platform: only the arm coordinates move.
        for (k, &c) in arm.iter().enumerate() {
            w.v_arm[c] = w.qa_dot[k];
            w.v_r[c] = w.qr_dot[k];
            w.a_r[c] = command.qr_ddot[k];
        }
        fk.placements().slotine_li_regressor_into(
            &w.v_arm,
            &w.v_r,
            &w.a_r,
            &mut w.regressor_work,
            &mut w.full,
        );
        for (r, &row) in arm.iter().enumerate() {
            for (c, &column) in self.columns.iter().enumerate() {
                w.y[(r, c)] = w.full[(row, column)];
            }
        }
        // τ = Y π̂ + A q_r'' − K_D s, A the joints' known armature (a gearbox's reflected rotor
        // inertia, no rigid-body parameter the regressor adapts)
        command.torques.gemv(1.0, &w.y, &self.estimate, 0.0);
        for (k, &c) in arm.iter().enumerate() {
            command.torques[k] -= self.kd[k] * w.s[k];
            let armature = model.armature[c];
            if armature != 0.0 {
                command.torques[k] += armature * command.qr_ddot[k];
            }
        }
        // π̂' = −σ Γ π̂ − Γ Yᵀ s (Yᵀ s summed row after row, as the product with Yᵀ does)
        self.sigma = sigma_modification(self.estimate.norm(), self.a0, gains.sigma0);
        for (c, out) in w.y_s.iter_mut().enumerate() {
            *out = w.y[(0, c)] * w.s[0];
            for r in 1..n {
                *out += w.y[(r, c)] * w.s[r];
            }
        }
        for c in 0..self.estimate.len() {
            let rate = -(self.gamma[c] * self.estimate[c]) * self.sigma - self.gamma[c] * w.y_s[c];
            self.estimate[c] += rate * period;
        }
    }

    /// The estimated mass of every carried body.
    pub(super) fn signals(&self, model: &Model) -> Vec<Signal> {
        self.carried
            .iter()
            .enumerate()
            .map(|(i, &b)| {
                Signal::new(
                    format!("m_hat_{}", model.bodies[b].name),
                    "kg",
                    SignalKind::Estimate {
                        index: i + 1,
                        nominal: self.nominal[BODY_PARAMETERS * i],
                    },
                )
            })
            .collect()
    }

    /// Values of [`ChainArm::signals`]: the estimated mass of every carried body.
    pub(super) fn estimated_masses(&self) -> impl Iterator<Item = f64> + '_ {
        (0..self.carried.len()).map(|i| self.estimate[BODY_PARAMETERS * i])
    }
}
