//! The controller registry: a scenario's `[controller]` table and the constructor of each kind.

use super::{
    ArmLawKind, ChainGains, ControlError, Controller, Interaction, InteractionGains,
    IoLinearization, IoLinearizationGains, PlatformLaw, StabilityGuard, TaskSpace, TaskSpaceGains,
    Twist, TwistCommand, TwistGains, Weighting,
};
use crate::model::Model;
use crate::report::chapter4::{ArmParameters, PARAMETER_COUNT};
use crate::stability::Supports;
use nalgebra::{Vector2, Vector3};
use serde::Deserialize;

fn default_blend() -> f64 {
    1.0
}

fn default_wheel_bandwidth() -> f64 {
    10.0
}

fn default_posture_frequency() -> f64 {
    5.0
}

fn default_sliding_gain() -> f64 {
    1.0
}

fn default_boundary() -> f64 {
    0.02
}

/// The platform law of the interaction controller, as a scenario names it.
#[derive(Clone, Copy, Debug, Default, Deserialize, serde::Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PlatformLawKind {
    /// The report's PD with encoder velocities.
    #[default]
    Pd,
    /// The sliding-mode law with sensed platform velocities.
    SlidingMode,
    /// The slip-observing traction loop around the PD.
    TractionControl,
}

impl PlatformLawKind {
    /// Every platform law.
    pub const ALL: [PlatformLawKind; 3] = [
        PlatformLawKind::Pd,
        PlatformLawKind::SlidingMode,
        PlatformLawKind::TractionControl,
    ];

    /// The name a scenario uses.
    pub fn name(self) -> &'static str {
        match self {
            PlatformLawKind::Pd => "pd",
            PlatformLawKind::SlidingMode => "sliding_mode",
            PlatformLawKind::TractionControl => "traction_control",
        }
    }
}

fn default_traction_gain() -> f64 {
    20.0
}

fn default_report_gamma() -> [f64; 8] {
    let g = InteractionGains::default().gamma;
    std::array::from_fn(|i| g[i])
}

fn default_chain_gamma() -> [f64; 3] {
    ChainGains::default().gamma
}

fn default_chain_weighting() -> Weighting {
    ChainGains::default().weighting
}

fn default_hold_frequency() -> f64 {
    ChainGains::default().hold_frequency
}

fn default_task_posture_frequency() -> f64 {
    TaskSpaceGains::default().posture_frequency
}

fn default_limit_margin() -> f64 {
    TaskSpaceGains::default().limit_margin
}

/// `[controller]`: which controller and its gains (read once per run: the size of the largest
/// variant does not matter).
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerConfig {
    /// Chapter 3's input-output linearization.
    IoLinearization {
        /// K1 (diagonal).
        k1: [f64; 3],
        /// K2 (diagonal).
        k2: [f64; 3],
        /// Damped least-squares λ near singularities (0: stop with an error).
        #[serde(default)]
        damping: f64,
        /// Keep the predicted force-angle tip-over margin above this, N m: the task slows and
        /// halts as it nears it (default: none; see `StabilityGuard`).
        #[serde(default)]
        stability_margin: Option<f64>,
    },
    /// Chapter 3's law for any arm: end-effector position (and orientation) through the whole
    /// robot, redundancy in the null space.
    TaskSpace {
        /// K1 (diagonal).
        k1: [f64; 3],
        /// K2 (diagonal).
        k2: [f64; 3],
        /// `[K_Rp, K_Rd]`: also hold the end effector's initial orientation (needs ≥ 6
        /// reduced coordinates).
        #[serde(default)]
        orientation: Option<[f64; 2]>,
        /// `inertia` (W = M_r, default) or `identity`.
        #[serde(default)]
        weighting: Weighting,
        /// Null-space posture natural frequency, rad/s (default 2).
        #[serde(default = "default_task_posture_frequency")]
        posture_frequency: f64,
        /// Fraction of each joint's range next to its limits where it pushes back (default 0.1).
        #[serde(default = "default_limit_margin")]
        limit_margin: f64,
        /// Weigh a joint moving into its limit margin more in the pseudo-inverse (the weighted
        /// least norm; default true). Off: only the null-space push (mobman before, kept to
        /// compare against references computed then).
        #[serde(default = "default_true")]
        limit_weighting: bool,
        /// How far ahead, s, the nominal friction looks along the commanded acceleration
        /// (default 1 / max K1; 0: at the measured rate, as mobman did before).
        #[serde(default)]
        friction_look_ahead: Option<f64>,
        /// Gain of the manipulability gradient in the null space (default 0: none).
        #[serde(default)]
        manipulability: f64,
        /// Damped least-squares λ near singularities (0: stop with an error).
        #[serde(default)]
        damping: f64,
        /// Keep the predicted force-angle tip-over margin above this, N m: the task slows and
        /// halts as it nears it (default: none; see `StabilityGuard`).
        #[serde(default)]
        stability_margin: Option<f64>,
    },
    /// The baseline for any robot: a commanded platform twist, every other joint holding.
    Twist {
        /// The twist script: `[{ t = 0.0, v = 0.2, omega = 0.0 }, …]`, each held until the next.
        #[serde(default)]
        twist: Vec<TwistCommand>,
        /// Wheel-rate loop bandwidth, 1/s (default 10).
        #[serde(default = "default_wheel_bandwidth")]
        wheel_bandwidth: f64,
        /// Posture hold natural frequency, rad/s (default 5).
        #[serde(default = "default_posture_frequency")]
        posture_frequency: f64,
        /// Largest rate of change of the commanded twist, `[m/s², rad/s²]` (`inf`: the script's
        /// steps as given; default: derived from the effort limits and the robot's inertia).
        #[serde(default)]
        max_acceleration: Option<[f64; 2]>,
        /// What the wheels are commanded: `"effort"` (torques from the nominal model, the
        /// default) or `"velocity"` (wheel rates, as ros2_control's `diff_drive_controller`
        /// writes them, for the wheels' drivetrain's velocity loop).
        #[serde(default)]
        wheel_interface: crate::drivetrain::CommandInterface,
    },
    /// Chapter 4's interaction controller.
    Interaction {
        /// Platform K_p (diagonal).
        kp: [f64; 2],
        /// Platform K_d (diagonal).
        kd: [f64; 2],
        /// Λ (diagonal).
        lambda: [f64; 3],
        /// Arm K_D (diagonal): three values for the report's arm law, one per arm joint (or one
        /// for all) for the chain law.
        kd_arm: Vec<f64>,
        /// Γ for the report's eight parameters (default: the report's).
        #[serde(default = "default_report_gamma")]
        gamma: [f64; 8],
        /// Γ for the two axial-inertia parameters (default 0: not adapted).
        #[serde(default)]
        gamma_axial: [f64; 2],
        /// σ0 of the σ-modification.
        sigma0: f64,
        /// a0 of the σ-modification (default: 2 |a|).
        a0: Option<f64>,
        /// â(0) = estimate_scale · a.
        estimate_scale: f64,
        /// Seconds the platform holds still at the start.
        hold: f64,
        /// Seconds over which the set point moves from the hold point to below the end effector.
        #[serde(default = "default_blend")]
        blend: f64,
        /// Look-ahead distance p (default: from the optimal posture).
        look_ahead: Option<f64>,
        /// Damped least-squares λ near singular J_m (0: stop with an error).
        #[serde(default)]
        damping: f64,
        /// The platform law: `pd` (the report's, default), `sliding_mode` or `traction_control`.
        #[serde(default)]
        platform: PlatformLawKind,
        /// K_s of the sliding-mode law, m/s² (default 1).
        #[serde(default = "default_sliding_gain")]
        sliding_gain: f64,
        /// Boundary layer φ of the sliding-mode law, m/s (default 0.02).
        #[serde(default = "default_boundary")]
        sliding_boundary: f64,
        /// k of the traction loop, 1/s (default 20).
        #[serde(default = "default_traction_gain")]
        traction_gain: f64,
        /// `auto` (the report's law for a yaw–pitch–pitch arm, the chain law otherwise),
        /// `report` or `chain`.
        #[serde(default)]
        arm_law: ArmLawKind,
        /// Chain law: Γ of each body's mass, first moment and rotational inertia.
        #[serde(default = "default_chain_gamma")]
        gamma_chain: [f64; 3],
        /// Chain law: the links whose parameters adapt (default: every one the arm carries).
        #[serde(default)]
        adapt_links: Option<Vec<String>>,
        /// Chain law: `identity` (default) or `inertia` weighting of a redundant arm.
        #[serde(default = "default_chain_weighting")]
        weighting: Weighting,
        /// Chain law: null-space posture rate of a redundant arm, 1/s (default 2).
        #[serde(default = "default_task_posture_frequency")]
        posture_frequency: f64,
        /// Natural frequency of the PD holding joints outside the law (head, fingers), rad/s.
        #[serde(default = "default_hold_frequency")]
        hold_frequency: f64,
        /// Keep the predicted force-angle tip-over margin above this, N m: the task slows and
        /// halts as it nears it (default: none; see `StabilityGuard`).
        #[serde(default)]
        stability_margin: Option<f64>,
    },
}

impl ControllerConfig {
    /// Every feedback loop `g` times faster: position gains times g², rate gains times g (the
    /// twist controller's bandwidths times g).
    pub fn scale_gains(&mut self, g: f64) {
        let times = |v: &mut [f64], k: f64| v.iter_mut().for_each(|x| *x *= k);
        match self {
            ControllerConfig::IoLinearization { k1, k2, .. } => {
                times(k1, g);
                times(k2, g * g);
            }
            ControllerConfig::TaskSpace {
                k1,
                k2,
                orientation,
                posture_frequency,
                ..
            } => {
                times(k1, g);
                times(k2, g * g);
                if let Some([kp, kd]) = orientation {
                    *kp *= g * g;
                    *kd *= g;
                }
                *posture_frequency *= g;
            }
            ControllerConfig::Interaction {
                kp,
                kd,
                lambda,
                kd_arm,
                ..
            } => {
                times(kp, g * g);
                times(kd, g);
                times(lambda, g);
                times(kd_arm, g);
            }
            ControllerConfig::Twist {
                wheel_bandwidth,
                posture_frequency,
                ..
            } => {
                *wheel_bandwidth *= g;
                *posture_frequency *= g;
            }
        }
    }

    /// Timings for a task run `s` times faster: the interaction controller's platform hold and
    /// blend times over `s` (the other controllers have none).
    pub fn scale_speed(&mut self, s: f64) {
        if let ControllerConfig::Interaction { hold, blend, .. } = self {
            *hold /= s;
            *blend /= s;
        }
    }

    /// Every controller's name as a scenario spells it, in the order of the variants (a test
    /// holds it to them).
    pub const KINDS: [&'static str; 4] = ["io_linearization", "task_space", "twist", "interaction"];

    /// The controller's name as a scenario spells it (`kind = "..."`).
    pub fn kind(&self) -> &'static str {
        match self {
            ControllerConfig::IoLinearization { .. } => "io_linearization",
            ControllerConfig::TaskSpace { .. } => "task_space",
            ControllerConfig::Twist { .. } => "twist",
            ControllerConfig::Interaction { .. } => "interaction",
        }
    }

    /// The `stability_margin` asked for, if any.
    pub fn stability_margin(&self) -> Option<f64> {
        match self {
            ControllerConfig::IoLinearization {
                stability_margin, ..
            }
            | ControllerConfig::TaskSpace {
                stability_margin, ..
            }
            | ControllerConfig::Interaction {
                stability_margin, ..
            } => *stability_margin,
            ControllerConfig::Twist { .. } => None,
        }
    }

    /// Builds the controller on its nominal `model`, whose robot stands on `supports` with a
    /// wheel–ground friction coefficient `ground_friction` (a `stability_margin` guards it with a
    /// [`StabilityGuard`] on them; the twist controller's derived acceleration limit respects
    /// the traction).
    pub fn build(
        &self,
        model: Model,
        supports: &Supports,
        ground_friction: f64,
    ) -> Result<Box<dyn Controller>, ControlError> {
        let controller = self.build_unguarded(model.clone(), supports, ground_friction)?;
        match self.stability_margin() {
            Some(margin) => Ok(Box::new(StabilityGuard::new(
                controller,
                model,
                supports.clone(),
                margin,
            )?)),
            None => Ok(controller),
        }
    }

    /// The interaction controller's gains of this table (none for another controller's).
    pub fn interaction_gains(&self) -> Option<InteractionGains> {
        let ControllerConfig::Interaction {
            kp,
            kd,
            lambda,
            kd_arm,
            gamma,
            gamma_axial,
            sigma0,
            a0,
            estimate_scale,
            hold,
            blend,
            look_ahead,
            damping,
            platform,
            sliding_gain,
            sliding_boundary,
            traction_gain,
            arm_law,
            gamma_chain,
            adapt_links,
            weighting,
            posture_frequency,
            hold_frequency,
            ..
        } = self
        else {
            return None;
        };
        let chain = ChainGains {
            gamma: *gamma_chain,
            adapt_links: adapt_links.clone(),
            weighting: *weighting,
            posture_frequency: *posture_frequency,
            hold_frequency: *hold_frequency,
        };
        let mut g = [0.0; PARAMETER_COUNT];
        g[..8].copy_from_slice(gamma);
        g[8..].copy_from_slice(gamma_axial);
        Some(InteractionGains {
            kp: Vector2::from(*kp),
            kd: Vector2::from(*kd),
            lambda: Vector3::from(*lambda),
            kd_arm: kd_arm.clone(),
            gamma: ArmParameters::from_column_slice(&g),
            sigma0: *sigma0,
            a0: *a0,
            estimate_scale: *estimate_scale,
            hold: *hold,
            blend: *blend,
            look_ahead: *look_ahead,
            damping: *damping,
            platform: match platform {
                PlatformLawKind::Pd => PlatformLaw::Pd,
                PlatformLawKind::SlidingMode => PlatformLaw::SlidingMode {
                    gain: *sliding_gain,
                    boundary: *sliding_boundary,
                },
                PlatformLawKind::TractionControl => PlatformLaw::TractionControl {
                    gain: *traction_gain,
                },
            },
            arm_law: *arm_law,
            chain,
        })
    }

    fn build_unguarded(
        &self,
        model: Model,
        supports: &Supports,
        ground_friction: f64,
    ) -> Result<Box<dyn Controller>, ControlError> {
        Ok(match self {
            ControllerConfig::IoLinearization {
                k1, k2, damping, ..
            } => Box::new(IoLinearization::new(
                model,
                IoLinearizationGains {
                    k1: Vector3::from(*k1),
                    k2: Vector3::from(*k2),
                    damping: *damping,
                },
            )?),
            ControllerConfig::TaskSpace {
                k1,
                k2,
                orientation,
                weighting,
                posture_frequency,
                limit_margin,
                limit_weighting,
                friction_look_ahead,
                manipulability,
                damping,
                stability_margin,
            } => Box::new(
                TaskSpace::new(
                    model,
                    TaskSpaceGains {
                        k1: Vector3::from(*k1),
                        k2: Vector3::from(*k2),
                        orientation: orientation.map(|[p, d]| (p, d)),
                        weighting: *weighting,
                        posture_frequency: *posture_frequency,
                        limit_margin: *limit_margin,
                        limit_weighting: *limit_weighting,
                        friction_look_ahead: *friction_look_ahead,
                        manipulability: *manipulability,
                        damping: *damping,
                    },
                )
                .and_then(|c| match stability_margin {
                    Some(m) => c.with_stability_margin(supports.clone(), *m),
                    None => Ok(c),
                })?,
            ),
            ControllerConfig::Twist {
                twist,
                wheel_bandwidth,
                posture_frequency,
                max_acceleration,
                wheel_interface,
            } => Box::new(
                Twist::new(
                    model,
                    TwistGains {
                        script: twist.clone(),
                        wheel_bandwidth: *wheel_bandwidth,
                        posture_frequency: *posture_frequency,
                        max_acceleration: *max_acceleration,
                        wheel_interface: *wheel_interface,
                    },
                )?
                .with_supports(supports.clone())
                .with_ground_friction(ground_friction),
            ),
            ControllerConfig::Interaction { .. } => {
                let gains = self
                    .interaction_gains()
                    .ok_or_else(|| ControlError::Unsuitable {
                        reason: "not an interaction controller's table".into(),
                    })?;
                Box::new(Interaction::new(model, gains)?)
            }
        })
    }
}

fn default_true() -> bool {
    true
}
