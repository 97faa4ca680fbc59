//! Chapter 4: the interaction controller (Fig. 4.3).
//!
//! **Arm** (Slotine–Li robust adaptive control in Cartesian form, (4.31)–(4.37), (4.48) and the
//! switching σ-modification (4.29)–(4.30)): the desired point is brought into the arm-base frame
//! (origin at the first arm joint, axes of the platform) by (4.39)–(4.46) with the arm-base offsets
//! (ERRATA), `e_m = x_e − x_d`, `x_r' = x_d' − Λ e_m`, `x_r'' = x_d'' − Λ e_m'`,
//! `q_r' = J_m⁻¹ x_r'`, `q_r'' = J_m⁻¹ (x_r'' − J_m' q_r')`, `s = q' − q_r'`,
//! `τ = Y(q, q', q_r', q_r'') â − K_D s`, `â' = −σ Γ â − Γ Yᵀ s` (integrated over each control period),
//! `σ = 0` below `a0`, `σ0 (|â|/a0 − 1)` up to `2 a0`, `σ0` beyond. `Y` is ERRATA's true regressor
//! ([`crate::report::chapter4`]); `x_e`, `J_m` and `J_m'` come from the nominal general model. The platform's
//! accelerations are not sensed: (4.46) is evaluated with the platform's body-frame twist held
//! constant (no linear or angular acceleration).
//!
//! **Platform** (nonlinear PD of the look-ahead point, (4.52)–(4.55)): the point
//! `X_p = P_w + p (cos θ, sin θ)` is driven to the set point directly below the end effector,
//! `e_p = X_e − X_p` (4.53), with the desired acceleration `X_p'' = K_p e_p + K_d e_p'` turned into
//! wheel torques through `J_p⁻¹` (4.52) and the nominal reduced model's wheel rows (one
//! inverse-dynamics pass). For the first
//! `hold` seconds the set point is `X_p(0)`: the platform holds still while the arm starts tracking;
//! then the set point moves to below the end effector over `blend` seconds (a C¹ smoothstep).
//!
//! The arm must be yaw–pitch–pitch like the report's (first axis vertical, the other two
//! horizontal and parallel, the links perpendicular to them); either direction of each axis works.

use super::chain::{
    chain_kinematics, desired_in_platform, sigma_modification, ArmCommand, ChainArm, ChainGains,
    ChainSettings, Geometry, PlatformTarget,
};
use super::Factored3;
use super::{configuration, ControlError, Controller};
use crate::log::{Axis, RowSink, SchemaBuilder, Signal, SignalId, SignalKind, SignalRange};
use crate::model::{
    forward_kinematics, kinematics, Data, JointModel, Kinematics, Model, PLATFORM_BODY,
};
use crate::nonholonomic::{
    basis_derivative_times_nu_into, constraint_basis_into, velocity_from_reduced_into, ReducedData,
};
use crate::report::chapter4::{Arm, ArmParameters, Regressor};
use crate::sensing::Sensed;
use crate::trajectory::Desired;
use nalgebra::{DVector, Matrix2, Matrix3, Vector2, Vector3};
use std::sync::Arc;

/// Gains and settings of the interaction controller (report values in `scenarios/`; the
/// [`Default`] is the report's Chapter 4 set).
#[derive(Clone, Debug, PartialEq)]
pub struct InteractionGains {
    /// Platform PD proportional gain K_p (diagonal), 1/s².
    pub kp: Vector2<f64>,
    /// Platform PD derivative gain K_d (diagonal), 1/s.
    pub kd: Vector2<f64>,
    /// Cartesian reference gain Λ (diagonal), 1/s.
    pub lambda: Vector3<f64>,
    /// Arm feedback gain K_D (diagonal), N m s: one value per arm joint, or one for all.
    pub kd_arm: Vec<f64>,
    /// Adaptation gains Γ (diagonal, one per parameter of `a`).
    pub gamma: ArmParameters,
    /// σ-modification rate σ0.
    pub sigma0: f64,
    /// σ-modification threshold a0 (`None`: twice the norm of the nominal `a`).
    pub a0: Option<f64>,
    /// â(0) = estimate_scale · a (the report's 0.75).
    pub estimate_scale: f64,
    /// Seconds during which the platform holds still.
    pub hold: f64,
    /// Seconds over which the set point then moves from the hold point to below the end
    /// effector (C¹ smoothstep; 0: a jump, which steps the wheel torques).
    pub blend: f64,
    /// Look-ahead distance p from P_w (`None`: the optimal-posture reach (4.12)–(4.14) plus the
    /// arm-base offset).
    pub look_ahead: Option<f64>,
    /// Damped least-squares λ near singular J_m (0: stop with an error).
    pub damping: f64,
    /// The platform's law: the report's PD, or the slip-robust sliding-mode law.
    pub platform: PlatformLaw,
    /// Which arm law: the report's closed form for a yaw–pitch–pitch arm, or the model's
    /// regressor for any chain ([`ArmLawKind::Auto`]: the report's where it applies).
    pub arm_law: ArmLawKind,
    /// Gains of the arm law for any chain.
    pub chain: ChainGains,
}

/// Which arm law the interaction controller uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ArmLawKind {
    /// The report's law where the arm is yaw–pitch–pitch, the chain law otherwise.
    #[default]
    Auto,
    /// The report's closed-form regressor (4.48), for a yaw–pitch–pitch arm only.
    Report,
    /// The general model's Slotine–Li regressor, ten parameters per body the arm carries.
    Chain,
}

/// How the platform's look-ahead point is driven to its set point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlatformLaw {
    /// The report's nonlinear PD (4.55): `X_p'' = K_p e_p + K_d e_p'`, with the look-ahead
    /// point's velocity from the wheel encoders, `X_p' = J_p ν_w`, as the no-slip model has it.
    Pd,
    /// Beyond the report (its section 6.2 leaves a slip-robust platform controller as future
    /// work; after Feng and Velinsky's sliding-mode tracking): the look-ahead point's velocity
    /// comes from what a real robot senses of its platform, the pose estimate's rate and the
    /// IMU's yaw rate, not from the wheels; and a sliding term acts on
    /// `s = e_p' + K_d⁻¹ K_p e_p`: `X_p'' = K_d s + K_s sat(s / φ)`, which is the PD plus a
    /// bounded push of `K_s` against whatever the wheels fail to deliver.
    SlidingMode {
        /// K_s, m/s² (both axes).
        gain: f64,
        /// Boundary layer φ, m/s.
        boundary: f64,
    },
    /// Beyond the report: a slip-observing traction loop around the PD. From what a real robot
    /// senses (wheel encoders, the pose estimate's rate, the IMU's yaw rate) it estimates each
    /// wheel's slip velocity, `v_s = r φ' − v_ground` with `v_ground` the wheel centre's forward
    /// velocity from the platform's sensed twist, and takes `k v_s / r` off that wheel's
    /// commanded acceleration, so a spinning or locking wheel is brought back to the ground's
    /// speed instead of being driven harder; the look-ahead point's velocity is the sensed one.
    /// With no slip it is the PD.
    TractionControl {
        /// k, 1/s: how fast a wheel's slip is taken back.
        gain: f64,
    },
}

impl Default for InteractionGains {
    /// The report's Chapter 4 gains: K_p = diag(35, 35), K_d = diag(25, 25),
    /// Λ = diag(20, 35, 45), K_D = diag(10, 15, 5), Γ = 0.15 for a1–a5 and 0.25 for a6–a8 (the
    /// two axial inertias not adapted), â(0) = 0.75 a; and mobman's choices where the report is
    /// silent: σ0 = 0.1, a0 = 2 |a|, the platform holding for 1 s and blending in over 1 s, the
    /// optimal-posture look-ahead distance, no damping.
    fn default() -> Self {
        let mut gamma = ArmParameters::zeros();
        for (i, g) in gamma.iter_mut().enumerate().take(8) {
            *g = if i < 5 { 0.15 } else { 0.25 };
        }
        Self {
            kp: Vector2::repeat(35.0),
            kd: Vector2::repeat(25.0),
            lambda: Vector3::new(20.0, 35.0, 45.0),
            kd_arm: vec![10.0, 15.0, 5.0],
            gamma,
            sigma0: 0.1,
            a0: None,
            estimate_scale: 0.75,
            hold: 1.0,
            blend: 1.0,
            look_ahead: None,
            damping: 0.0,
            platform: PlatformLaw::Pd,
            arm_law: ArmLawKind::Auto,
            chain: ChainGains::default(),
        }
    }
}

/// The handles of the interaction controller's signals.
#[derive(Clone, Copy, Debug)]
struct InteractionSignals {
    set_point: SignalRange,
    look_ahead: SignalRange,
    arm_error: SignalRange,
    sigma: SignalId,
    estimates: SignalRange,
}

/// The Chapter 4 controller with its nominal model and adaptive estimate.
pub struct Interaction {
    /// The handles of its signals, once declared.
    signals: Option<InteractionSignals>,
    /// Shared with the step's [`Kinematics`] borrow, so one forward-kinematics pass serves the
    /// whole control step while the law's methods take `&mut self`.
    model: Arc<Model>,
    data: Data,
    reduced: ReducedData,
    /// Full acceleration `S ν' + S' ν` handed to inverse dynamics.
    acceleration: DVector<f64>,
    /// Reduced accelerations ν' asked of the platform and the arm.
    nu_dot: DVector<f64>,
    gains: InteractionGains,
    frame: usize,
    arm_coordinates: Vec<usize>,
    arm_columns: Vec<Option<usize>>,
    /// Reduced columns of the joints in no role of the law (a head, fingers), held by a PD.
    held_columns: Vec<usize>,
    arm: ArmLaw,
    axle_mid: Vector3<f64>,
    forward: Vector3<f64>,
    look_ahead: f64,
    hold_point: Option<Vector2<f64>>,
    /// The configuration the held joints keep (the first sensed one).
    posture: Option<DVector<f64>>,
    /// The geometry and the arm command of the current control step, reused.
    geometry: Geometry,
    command: ArmCommand,
    // Signals of the last step.
    set_point: Vector2<f64>,
    look_ahead_point: Vector2<f64>,
    arm_error: Vector3<f64>,
}

/// The arm law in use and its adaptive state.
enum ArmLaw {
    Report(ReportArm),
    Chain(ChainArm),
}

/// The report's yaw–pitch–pitch arm: its joint signs against the report's conventions and
/// the estimate of its parameter vector `a`.
struct ReportArm {
    signs: Vector3<f64>,
    kd: Vector3<f64>,
    nominal: ArmParameters,
    estimate: ArmParameters,
    a0: f64,
    sigma: f64,
}

fn unsuitable(model: &Model, why: &str) -> ControlError {
    ControlError::Unsuitable {
        reason: format!(
            "the interaction controller's report arm law needs a yaw–pitch–pitch arm like the \
         report's Chapter 4 robot (arm_law = \"chain\" takes any arm); in {}: {why}",
            model.name
        ),
    }
}

impl ReportArm {
    /// The report's arm from the model's geometry at zero, and the optimal-posture reach
    /// (4.12)–(4.14) from its first joint.
    fn new(
        model: &Model,
        data: &mut Data,
        frame: usize,
        gains: &InteractionGains,
    ) -> Result<(Self, f64), ControlError> {
        if model.arm.len() != 3 {
            return Err(unsuitable(
                model,
                &format!("the arm has {} joints", model.arm.len()),
            ));
        }
        let kd = match *gains.kd_arm.as_slice() {
            [k] => Vector3::repeat(k),
            [k1, k2, k3] => Vector3::new(k1, k2, k3),
            ref other => {
                return Err(unsuitable(
                    model,
                    &format!(
                        "kd_arm has {} values; give three (or one for all)",
                        other.len()
                    ),
                ))
            }
        };
        let q0 = model.neutral();
        forward_kinematics(model, data, &q0);
        let root = data.world[PLATFORM_BODY];
        let in_root = |i: usize| root.inverse().compose(&data.world[i]);
        let axis_of = |i: usize| match model.bodies[i].joint {
            JointModel::Revolute(a) => Some(in_root(i).rotation * a.into_inner()),
            JointModel::Prismatic(_) => None,
        };
        let [b1, b2, b3] = [model.arm[0], model.arm[1], model.arm[2]];
        let (Some(a1), Some(a2), Some(a3)) = (axis_of(b1), axis_of(b2), axis_of(b3)) else {
            return Err(unsuitable(model, "an arm joint is prismatic"));
        };
        let tolerance = 1e-6;
        if a1.z.abs() < 1.0 - tolerance {
            return Err(unsuitable(model, "the first arm joint is not vertical"));
        }
        if a2.y.abs() < 1.0 - tolerance || a3.y.abs() < 1.0 - tolerance {
            return Err(unsuitable(
                model,
                "the second and third arm joints are not parallel to the axle",
            ));
        }
        let signs = Vector3::new(a1.z.signum(), -a2.y.signum(), -a3.y.signum());
        // Link vectors in the root frame at zero: joint 2 → joint 3 (L2), joint 3 → end effector (L3).
        let p2 = in_root(b2).translation;
        let p3 = in_root(b3).translation;
        let ee = root
            .inverse()
            .compose(&data.world[model.frames[frame].body].compose(&model.frames[frame].placement))
            .translation;
        let (l2_vec, l3_vec) = (p3 - p2, ee - p3);
        let horizontal =
            |v: &Vector3<f64>| v.y.abs() < tolerance && v.z.abs() < tolerance && v.x > 0.0;
        if !horizontal(&l2_vec) || !horizontal(&l3_vec) {
            return Err(unsuitable(
                model,
                "at the zero configuration links 2 and 3 must point forward (+x of the platform) horizontally",
            ));
        }
        let (l2, l3) = (l2_vec.x, l3_vec.x);
        // Inertial parameters of each link about its joint, in the root frame at zero.
        let about = |i: usize, axis: &Vector3<f64>| {
            let x = in_root(i);
            // Rotational inertia about the body origin in root axes.
            let r = x.rotation * model.bodies[i].inertia.rotational * x.rotation.transpose();
            axis.dot(&(r * axis))
        };
        let first_moment = |i: usize| in_root(i).rotation * model.bodies[i].inertia.first_moment;
        let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
        let g = -model.gravity.z;
        let mass = |i: usize| model.bodies[i].inertia.mass;
        let arm = Arm {
            mass: [mass(b1), mass(b2), mass(b3)],
            inertia: [about(b1, &ez), about(b2, &ey), about(b3, &ey)],
            axial_inertia: [about(b2, &ex), about(b3, &ex)],
            length: [p2.z - in_root(b1).translation.z, l2, l3],
            com: [
                0.0,
                first_moment(b2).x / mass(b2).max(f64::MIN_POSITIVE),
                first_moment(b3).x / mass(b3).max(f64::MIN_POSITIVE),
            ],
            gravity: g,
        };
        let nominal = arm.parameters();
        let reach = report_reach(l2, l3);
        let a0 = gains.a0.unwrap_or(2.0 * nominal.norm());
        let estimate = nominal * gains.estimate_scale;
        Ok((
            Self {
                signs,
                kd,
                nominal,
                estimate,
                a0,
                sigma: 0.0,
            },
            reach,
        ))
    }

    /// The report's arm law: the Slotine–Li law (4.31)–(4.37) on the closed-form regressor
    /// (4.48), and the σ-modified adaptation (4.29)–(4.30) over `period`.
    #[allow(clippy::too_many_arguments)]
    fn law(
        &mut self,
        model: &Model,
        arm_coordinates: &[usize],
        g: &InteractionGains,
        sensed: &Sensed,
        target: &PlatformTarget,
        geometry: &Geometry,
        period: f64,
        command: &mut ArmCommand,
    ) -> Result<Vector3<f64>, ControlError> {
        let report = self;
        let (q, v) = (&sensed.q, &sensed.v);
        let (x_d, x_d_dot, x_d_ddot) = (target.position, target.velocity, target.acceleration);
        let x_e = target.rotation_transpose * (geometry.ee - geometry.arm_base);
        let qa = Vector3::from_fn(|k, _| q[arm_coordinates[k]]);
        let qa_dot = Vector3::from_fn(|k, _| v[arm_coordinates[k]]);
        let j_m = Matrix3::from_iterator(geometry.jacobian.iter().copied());
        let j_m_dot = Matrix3::from_iterator(geometry.jacobian_rate.iter().copied());
        let e_m = x_e - x_d;
        let e_m_dot = j_m * qa_dot - x_d_dot;
        let x_r_dot = x_d_dot - g.lambda.component_mul(&e_m);
        let x_r_ddot = x_d_ddot - g.lambda.component_mul(&e_m_dot);
        let singular = |sigma| ControlError::Singular {
            time: sensed.time,
            which: "arm Jacobian J_m".into(),
            sigma,
            configuration: configuration(&model.coordinate_names, q),
        };
        // q_r' = J⁻¹ x_r' and q_r'' = J⁻¹ (x_r'' − J' q_r'), (4.36)–(4.37), on one factorization.
        let inverse = Factored3::new(&j_m, g.damping).map_err(singular)?;
        let qr_dot = inverse.solve(&x_r_dot);
        let qr_ddot = inverse.solve(&(x_r_ddot - j_m_dot * qr_dot));
        let s = qa_dot - qr_dot;
        // Report coordinates (pitch about −y): flip the joints whose axis points the other way.
        let sg = report.signs;
        let y: Regressor = Arm::regressor_at(
            &qa.component_mul(&sg),
            &qa_dot.component_mul(&sg),
            &qr_dot.component_mul(&sg),
            &qr_ddot.component_mul(&sg),
        );
        let mut torques = (y * report.estimate).component_mul(&sg) - report.kd.component_mul(&s);
        // The joints' known armature (a gearbox's reflected rotor inertia), which the regressor
        // of rigid-body parameters does not hold: A q_r''.
        for k in 0..3 {
            let armature = model.armature[arm_coordinates[k]];
            if armature != 0.0 {
                torques[k] += armature * qr_ddot[k];
            }
        }
        // Adaptation with the switching σ-modification (4.29)–(4.30), over one control period.
        report.sigma = sigma_modification(report.estimate.norm(), report.a0, g.sigma0);
        let s_report = s.component_mul(&sg);
        let rate = -(g.gamma.component_mul(&report.estimate)) * report.sigma
            - g.gamma.component_mul(&(y.transpose() * s_report));
        report.estimate += rate * period;
        command.torques.copy_from_slice(torques.as_slice());
        command.qr_ddot.copy_from_slice(qr_ddot.as_slice());
        command.ee_velocity = j_m * qa_dot;
        Ok(e_m)
    }
}

/// The horizontal reach of the report's optimal posture (4.12)–(4.14): `cos q5` from (4.14),
/// `q4` from (4.12), `ρ = L2 c4 + L3 c45`.
pub fn report_reach(l2: f64, l3: f64) -> f64 {
    let (s2, s3) = (l2 * l2 + l3 * l3, l2 * l3);
    let c5 = (((s2 * s2) + 12.0 * s3 * s3).sqrt() - s2) / (6.0 * s3);
    let q5 = c5.clamp(-1.0, 1.0).acos();
    let q4 = (-l3 * q5.sin()).atan2(l2 + l3 * c5);
    l2 * q4.cos() + l3 * (q4 + q5).cos()
}

impl InteractionGains {
    /// What the chain arm law takes from these gains.
    fn chain_settings(&self) -> ChainSettings<'_> {
        ChainSettings {
            chain: &self.chain,
            kd_arm: &self.kd_arm,
            lambda: self.lambda,
            sigma0: self.sigma0,
            a0: self.a0,
            estimate_scale: self.estimate_scale,
            damping: self.damping,
        }
    }
}

impl Interaction {
    /// A controller on the nominal `model` (its arm parameters give `a`; the estimate starts at
    /// `estimate_scale · a`).
    pub fn new(model: Model, gains: InteractionGains) -> Result<Self, ControlError> {
        let frame = super::end_effector(&model, "interaction controller")?;
        let arm_coordinates = model.arm.clone();
        let arm_columns: Vec<Option<usize>> = arm_coordinates
            .iter()
            .map(|&c| model.reduced_column(c))
            .collect();
        let held_columns = (2..model.nu())
            .filter(|k| !arm_columns.contains(&Some(*k)))
            .collect();
        let mut data = Data::new(&model);
        let (arm, reach) = match gains.arm_law {
            ArmLawKind::Report => {
                let (arm, reach) = ReportArm::new(&model, &mut data, frame, &gains)?;
                (ArmLaw::Report(arm), reach)
            }
            ArmLawKind::Chain => {
                let (arm, reach) = ChainArm::new(&model, frame, &gains.chain_settings())?;
                (ArmLaw::Chain(arm), reach)
            }
            ArmLawKind::Auto => match ReportArm::new(&model, &mut data, frame, &gains) {
                Ok((arm, reach)) => (ArmLaw::Report(arm), reach),
                Err(_) => {
                    let (arm, reach) = ChainArm::new(&model, frame, &gains.chain_settings())?;
                    (ArmLaw::Chain(arm), reach)
                }
            },
        };
        let q0 = model.neutral();
        forward_kinematics(&model, &mut data, &q0);
        let root = data.world[PLATFORM_BODY];
        let first = arm_coordinates[0];
        let base_in_root = root.inverse().compose(&data.world[first]).translation;
        let mid = 0.5 * (model.wheels[0].center + model.wheels[1].center);
        let forward = model.axle_direction.cross(&Vector3::z());
        let arm_base_ahead = (base_in_root - mid).dot(&forward);
        let look_ahead = gains.look_ahead.unwrap_or(arm_base_ahead + reach);
        Ok(Self {
            signals: None,
            reduced: ReducedData::new(&model),
            acceleration: DVector::zeros(model.nv()),
            nu_dot: DVector::zeros(model.nu()),
            data,
            gains,
            frame,
            arm_coordinates,
            arm_columns,
            held_columns,
            arm,
            axle_mid: mid,
            forward,
            look_ahead,
            hold_point: None,
            posture: None,
            geometry: Geometry::new(model.arm.len()),
            command: ArmCommand::new(model.arm.len()),
            set_point: Vector2::zeros(),
            look_ahead_point: Vector2::zeros(),
            arm_error: Vector3::zeros(),
            model: Arc::new(model),
        })
    }

    /// The look-ahead distance p in use, m.
    pub fn look_ahead(&self) -> f64 {
        self.look_ahead
    }

    /// The nominal parameters (the report's `a`, or ten per body the arm carries).
    pub fn nominal_parameters(&self) -> &[f64] {
        match &self.arm {
            ArmLaw::Report(r) => r.nominal.as_slice(),
            ArmLaw::Chain(c) => c.nominal().as_slice(),
        }
    }

    /// The current estimate.
    pub fn estimate(&self) -> &[f64] {
        match &self.arm {
            ArmLaw::Report(r) => r.estimate.as_slice(),
            ArmLaw::Chain(c) => c.estimate().as_slice(),
        }
    }

    /// Whether the report's closed-form arm law is in use (else the chain law).
    pub fn uses_report_arm(&self) -> bool {
        matches!(self.arm, ArmLaw::Report(_))
    }
}

impl Interaction {
    /// One control step on lent buffers: geometry, arm law, platform law, torques into `tau`.
    fn control_with(
        &mut self,
        sensed: &Sensed,
        desired: &Desired,
        period: f64,
        geometry: &mut Geometry,
        command: &mut ArmCommand,
        tau: &mut DVector<f64>,
    ) -> Result<(), ControlError> {
        // One forward-kinematics pass at the sensed q serves the step: the geometry, the chain
        // law's mass matrix and regressor, and the wheels' inverse dynamics.
        let model = Arc::clone(&self.model);
        let mut data = std::mem::replace(&mut self.data, Data::empty());
        let mut fk = kinematics(&model, &mut data, &sensed.q);
        self.fill_geometry(&fk, sensed, geometry);
        let step = self
            .arm_law(&mut fk, sensed, desired, geometry, period, command)
            .and_then(|()| self.platform_law(sensed, geometry, command))
            .map(|wheel_acceleration| {
                self.torques(&mut fk, sensed, &wheel_acceleration, command, tau);
            });
        self.data = data;
        step?;
        if tau
            .iter()
            .chain(self.estimate().iter())
            .any(|x| !x.is_finite())
        {
            return Err(ControlError::NotFinite {
                time: sensed.time,
                what: "torque or parameter estimate".into(),
                configuration: configuration(&self.model.coordinate_names, &sensed.q),
            });
        }
        Ok(())
    }

    /// The geometry at the sensed state, into `g` (from the step's forward-kinematics pass: the
    /// arm Jacobian and its rate at the sensed arm rates).
    fn fill_geometry(&self, fk: &Kinematics, sensed: &Sensed, g: &mut Geometry) {
        g.axes.clear();
        g.origins.clear();
        g.prismatic.clear();
        for &b in &self.arm_coordinates {
            let (axis, is_prismatic) = match self.model.bodies[b].joint {
                JointModel::Revolute(a) => (a.into_inner(), false),
                JointModel::Prismatic(a) => (a.into_inner(), true),
            };
            g.axes.push(fk.body_pose(b).rotation * axis);
            g.origins.push(fk.body_pose(b).translation);
            g.prismatic.push(is_prismatic);
        }
        g.root = *fk.body_pose(PLATFORM_BODY);
        g.arm_base = g.origins[0];
        g.ee = fk.frame_pose(self.frame).translation;
        g.arm_rates.clear();
        g.arm_rates
            .extend(self.arm_coordinates.iter().map(|&c| sensed.v[c]));
        chain_kinematics(g);
    }

    #[allow(clippy::too_many_arguments)]
    fn arm_law(
        &mut self,
        fk: &mut Kinematics,
        sensed: &Sensed,
        desired: &Desired,
        geometry: &Geometry,
        period: f64,
        command: &mut ArmCommand,
    ) -> Result<(), ControlError> {
        let target = desired_in_platform(sensed, desired, geometry);
        self.arm_error = match &mut self.arm {
            ArmLaw::Report(report) => report.law(
                &self.model,
                &self.arm_coordinates,
                &self.gains,
                sensed,
                &target,
                geometry,
                period,
                command,
            )?,
            ArmLaw::Chain(chain) => chain.law(
                &self.model,
                fk,
                sensed,
                &target,
                geometry,
                &self.gains.chain_settings(),
                period,
                command,
            )?,
        };
        Ok(())
    }

    /// The platform: nonlinear PD of the look-ahead point (4.52)–(4.55) towards the set point;
    /// returns the wheel accelerations `J_p⁻¹ (X_p'' − J_p' ν_w)`.
    fn platform_law(
        &mut self,
        sensed: &Sensed,
        geometry: &Geometry,
        arm: &ArmCommand,
    ) -> Result<Vector2<f64>, ControlError> {
        let (q, v, nu) = (&sensed.q, &sensed.v, &sensed.nu);
        let theta = q[PLATFORM_BODY];
        let theta_dot = v[PLATFORM_BODY];
        let root = &geometry.root;
        let k = &self.model.base_from_wheels;
        let point_body = self.axle_mid + self.forward * self.look_ahead;
        let r2 = Matrix2::new(theta.cos(), -theta.sin(), theta.sin(), theta.cos());
        let mut j_p = Matrix2::zeros();
        for w in 0..2 {
            let (vx, vy, om) = (k[(0, w)], k[(1, w)], k[(2, w)]);
            let body = Vector2::new(vx - om * point_body.y, vy + om * point_body.x);
            j_p.set_column(w, &(r2 * body));
        }
        let point_world = root.translation + root.rotation * point_body;
        let x_p = Vector2::new(point_world.x, point_world.y);
        let x_p_dot = match self.gains.platform {
            PlatformLaw::Pd => j_p * Vector2::new(nu[0], nu[1]),
            PlatformLaw::SlidingMode { .. } | PlatformLaw::TractionControl { .. } => {
                // The platform's sensed twist: its pose estimate's rate and the yaw rate.
                let lever = point_world - root.translation;
                Vector2::new(v[0] - theta_dot * lever.y, v[1] + theta_dot * lever.x)
            }
        };
        let drift = Vector2::new(-theta_dot * x_p_dot.y, theta_dot * x_p_dot.x);
        // End-effector world velocity: the platform's motion plus the arm's (J_m in platform axes).
        let ee = geometry.ee;
        let ee_velocity = {
            let spin = Vector3::new(0.0, 0.0, theta_dot);
            let v = Vector3::new(v[0], v[1], 0.0)
                + spin.cross(&(ee - root.translation))
                + root.rotation * arm.ee_velocity;
            Vector2::new(v.x, v.y)
        };
        let hold_point = *self.hold_point.get_or_insert(x_p);
        // Set point: the hold point, then (blended in over `blend` s) the point below the end effector.
        let g = &self.gains;
        let below = Vector2::new(ee.x, ee.y);
        let (w, w_dot) = if sensed.time < g.hold {
            (0.0, 0.0)
        } else if g.blend <= 0.0 || sensed.time >= g.hold + g.blend {
            (1.0, 0.0)
        } else {
            let u = (sensed.time - g.hold) / g.blend;
            (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) / g.blend)
        };
        let target = hold_point + (below - hold_point) * w;
        let target_rate = ee_velocity * w + (below - hold_point) * w_dot;
        let e_p = target - x_p;
        let e_p_dot = target_rate - x_p_dot;
        let mut x_p_ddot = g.kp.component_mul(&e_p) + g.kd.component_mul(&e_p_dot);
        if let PlatformLaw::SlidingMode { gain, boundary } = g.platform {
            let s = e_p_dot + e_p.component_mul(&g.kp.component_div(&g.kd));
            x_p_ddot += s.map(|x| gain * (x / boundary).clamp(-1.0, 1.0));
        }
        self.set_point = target;
        self.look_ahead_point = x_p;
        let traction = |accelerations: Vector2<f64>| match g.platform {
            PlatformLaw::TractionControl { gain } => {
                let mut out = accelerations;
                for (k, wheel) in self.model.wheels.iter().enumerate() {
                    let center = root.transform_point(&wheel.center);
                    let lever = center - root.translation;
                    let ground =
                        Vector3::new(v[0] - theta_dot * lever.y, v[1] + theta_dot * lever.x, 0.0);
                    let forward = root.rotation * self.forward;
                    let spin = wheel.forward_sign * wheel.radius * nu[k];
                    let slip = spin - ground.dot(&forward);
                    out[k] -= wheel.forward_sign * gain * slip / wheel.radius;
                }
                out
            }
            _ => accelerations,
        };
        j_p.try_inverse()
            .filter(|_| j_p.determinant().abs() >= 1e-12)
            .map(|inv| traction(inv * (x_p_ddot - drift)))
            .ok_or_else(|| ControlError::Singular {
                time: sensed.time,
                which: "platform Jacobian J_p (look-ahead distance p = 0?)".into(),
                sigma: j_p.determinant().abs().sqrt(),
                configuration: configuration(&self.model.coordinate_names, q),
            })
    }

    /// Torques of the nominal model for the reduced accelerations ν' (wheels from the platform
    /// law, arm joints `q_r''`): the wheel rows of `Sᵀ M S ν' + Sᵀ (M S' ν + h)` =
    /// `S_wᵀ RNEA(q, S ν, S ν' + S' ν)`, one inverse-dynamics pass; the arm torques are the
    /// arm law's.
    fn torques(
        &mut self,
        fk: &mut Kinematics,
        sensed: &Sensed,
        wheel_acceleration: &Vector2<f64>,
        arm: &ArmCommand,
        tau: &mut DVector<f64>,
    ) {
        let (q, nu) = (&sensed.q, &sensed.nu);
        let nu_dot = &mut self.nu_dot;
        nu_dot.fill(0.0);
        nu_dot[0] = wheel_acceleration.x;
        nu_dot[1] = wheel_acceleration.y;
        for (k, column) in self.arm_columns.iter().enumerate() {
            if let Some(c) = column {
                nu_dot[*c] = arm.qr_ddot[k];
            }
        }
        // Joints in no role of the law hold their first sensed position, critically damped at
        // the chain law's posture frequency, through the same inverse-dynamics pass.
        let posture = self.posture.get_or_insert_with(|| q.clone());
        let wn = self.gains.chain.hold_frequency;
        for &column in &self.held_columns {
            let c = self.model.reduced_coordinates[column];
            nu_dot[column] = wn * wn * (posture[c] - q[c]) - 2.0 * wn * nu[column];
        }
        let r = &mut self.reduced;
        constraint_basis_into(&self.model, q, &mut r.basis);
        velocity_from_reduced_into(&self.model, q, nu, &mut r.velocity);
        basis_derivative_times_nu_into(&r.velocity, &mut r.basis_rate);
        self.acceleration.copy_from(&r.basis_rate);
        self.acceleration.gemv(1.0, &r.basis, nu_dot, 1.0);
        let inverse = fk.rnea(&r.velocity, &self.acceleration, true);
        tau.fill(0.0);
        tau[0] = r.basis.column(0).dot(inverse);
        tau[1] = r.basis.column(1).dot(inverse);
        for &column in &self.held_columns {
            tau[column] = r.basis.column(column).dot(inverse);
        }
        for (k, column) in self.arm_columns.iter().enumerate() {
            if let Some(c) = column {
                tau[*c] = arm.torques[k];
            }
        }
    }
}

impl Controller for Interaction {
    fn control_into(
        &mut self,
        sensed: &Sensed,
        desired: &Desired,
        period: f64,
        tau: &mut DVector<f64>,
    ) -> Result<(), ControlError> {
        // The step's geometry and arm command live in reused buffers, lent out for the step.
        let mut geometry = std::mem::take(&mut self.geometry);
        let mut command = std::mem::take(&mut self.command);
        let result = self.control_with(sensed, desired, period, &mut geometry, &mut command, tau);
        self.geometry = geometry;
        self.command = command;
        result
    }

    fn declare_signals(&mut self, schema: &mut SchemaBuilder) {
        let point = |prefix: &str, axes: &[Axis], kind: fn(Axis) -> SignalKind| {
            axes.iter()
                .map(|&axis| Signal::new(format!("{prefix}_{}", axis.name()), "m", kind(axis)))
                .collect::<Vec<_>>()
        };
        let planar = [Axis::X, Axis::Y];
        let set_point = schema.declare_range(point("set_point", &planar, |axis| {
            SignalKind::SetPoint { axis }
        }));
        let look_ahead = schema.declare_range(point("look_ahead", &planar, |axis| {
            SignalKind::SteeredPoint { axis }
        }));
        let arm_error = schema.declare_range(point("arm_err", &Axis::ALL, |axis| {
            SignalKind::ControllerError { axis }
        }));
        let sigma = schema.declare("sigma", "1", SignalKind::Internal);
        let estimates = match &self.arm {
            ArmLaw::Report(report) => {
                schema.declare_range(report.nominal.iter().enumerate().map(|(i, &nominal)| {
                    Signal::new(
                        format!("a_hat_{}", i + 1),
                        "SI",
                        SignalKind::Estimate {
                            index: i + 1,
                            nominal,
                        },
                    )
                }))
            }
            ArmLaw::Chain(chain) => schema.declare_range(chain.signals(&self.model)),
        };
        self.signals = Some(InteractionSignals {
            set_point,
            look_ahead,
            arm_error,
            sigma,
            estimates,
        });
    }

    fn write_signals(&self, row: &mut RowSink) {
        let Some(h) = &self.signals else {
            return;
        };
        row.write_range(h.set_point, [self.set_point.x, self.set_point.y]);
        row.write_range(
            h.look_ahead,
            [self.look_ahead_point.x, self.look_ahead_point.y],
        );
        row.write_range(h.arm_error, self.arm_error.iter().copied());
        match &self.arm {
            ArmLaw::Report(report) => {
                row.write(h.sigma, report.sigma);
                row.write_range(h.estimates, report.estimate.iter().copied());
            }
            ArmLaw::Chain(chain) => {
                row.write(h.sigma, chain.sigma);
                row.write_range(h.estimates, chain.estimated_masses());
            }
        }
    }
}
