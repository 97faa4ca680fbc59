//! Why a run stopped before its end: [`RunFailure`], one variant per cause with the time and the
//! numbers it names. `summary.json` carries it as a tagged object beside its human message:
//!
//! ```json
//! "failure": { "kind": "torque_limit", "t": 1.234, "joint": "arm_pitch", "value": 61.2,
//!              "limit": 50.0, "origin": "the scenario's torque_limit", "configuration": "…",
//!              "message": "at t = 1.2340 s the controller asks 61.200 N m of arm_pitch, …" }
//! ```
//!
//! Code decides by variant ([`RunFailure::kind`]), never by the message's text.

use crate::controller::ControlError;
use crate::plant::PlantError;
use serde::{Deserialize, Serialize};

/// Why a run stopped before its end: a numerical or input failure, or a **model violation** (the
/// robot tipped over, a wheel lifted, a joint passed its limit, a link went into the ground:
/// the plant's assumptions no longer hold; see `simulation::monitor`). New kinds may join this
/// enum, so match it with a wildcard arm outside the crate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum RunFailure {
    /// A sensed rate or a commanded torque passed the bounds derived from the robot
    /// ([`super::DivergenceBounds`]): the plant or the controller blew up.
    #[error(
        "the run diverged at t = {t:.4} s: {quantity} = {value:.3e} {unit}, beyond {bound:.3e} \
         {unit} ({derivation}), at {configuration}; the plant or the controller is unstable \
         here: lower the gains or the plant step"
    )]
    Diverged {
        /// Simulated time, s.
        t: f64,
        /// The log column that diverged (`base_x_rate`, `tau_arm_pitch`).
        quantity: String,
        /// Its value.
        value: f64,
        /// The bound it passed.
        bound: f64,
        /// Their unit.
        unit: String,
        /// How the bounds were derived.
        derivation: String,
        /// The configuration, `name=value, …`.
        configuration: String,
    },
    /// The controller asked more torque of a joint than its limit.
    #[error(
        "at t = {t:.4} s the controller asks {value:.3} {unit} of {joint}, beyond {origin} \
         {limit} {unit}, at {configuration}"
    )]
    TorqueLimit {
        /// Simulated time, s.
        t: f64,
        /// The joint.
        joint: String,
        /// The torque asked, N m or N.
        value: f64,
        /// Its limit, N m or N.
        limit: f64,
        /// Their unit: `N m`, or `N` for a prismatic joint's force.
        #[serde(default)]
        unit: EffortUnit,
        /// Where the limit comes from (`the scenario's torque_limit`, `the URDF's effort limit`).
        origin: String,
        /// The configuration, `name=value, …`.
        configuration: String,
    },
    /// A Jacobian the controller inverts became singular.
    #[error(
        "at t = {t:.4} s the {which} is singular (smallest singular value {sigma:.3e}, below 1e-3 \
         of the largest) at {configuration}; the report's controller divides by it. Give the \
         controller a damping λ > 0 for a damped least-squares inverse, or change the trajectory"
    )]
    Singular {
        /// Simulated time, s.
        t: f64,
        /// Which matrix.
        which: String,
        /// Its smallest singular value.
        sigma: f64,
        /// The configuration, `name=value, …`.
        configuration: String,
    },
    /// The controller could not produce torques for another reason.
    #[error("{error}")]
    Control {
        /// Simulated time, s.
        t: f64,
        /// What went wrong.
        error: ControlError,
    },
    /// The plant refused the torques or could not step.
    #[error("{error}")]
    Plant {
        /// Simulated time, s.
        t: f64,
        /// What went wrong.
        error: PlantError,
    },
    /// A signal (Ctrl-C, SIGTERM, SIGHUP) stopped the run; the log so far is kept.
    #[error("interrupted at t = {t:.4} s by a signal (Ctrl-C or SIGTERM); the log so far is kept")]
    Interrupted {
        /// Simulated time, s.
        t: f64,
    },
    /// The robot tips over an edge of its support polygon: the force-angle measure crossed
    /// zero (the analytic and slip plants: a support would have to pull the ground; Rapier: the
    /// supports off the edge lost contact and the platform turned about it).
    #[error(
        "at t = {t:.4} s the robot tips over the edge {} – {} of its support polygon \
         (force-angle margin {margin:.3} N m, angle {:.2}°): {evidence}. The plant's model no \
         longer holds from here: slow the task, keep the arm over the supports, or give the \
         controller a stability_margin",
        edge[0], edge[1], angle.to_degrees()
    )]
    TippedOver {
        /// Simulated time, s.
        t: f64,
        /// The edge's two supports (counter-clockwise seen from above).
        edge: [String; 2],
        /// The force-angle measure, N m.
        margin: f64,
        /// Its angle, rad.
        angle: f64,
        /// What the plant saw.
        evidence: TipEvidence,
    },
    /// Supports off an edge of the support polygon unload and the platform starts to turn
    /// about that edge, without going over (yet): the centre of mass has not passed the edge.
    /// Recorded, never the end of a run: a robot that goes on over the edge is
    /// [`RunFailure::TippedOver`].
    #[error(
        "at t = {t:.4} s the support(s) {} lift off: the platform turns about the edge {} – {} \
         (a support would have to pull), with its centre of mass {:.1} mm inside the edge: it \
         lands again unless the turn carries the centre of mass over the edge",
        supports.join(", "),
        edge[0],
        edge[1],
        inside * 1e3
    )]
    SupportLiftOff {
        /// Simulated time, s.
        t: f64,
        /// The supports off the edge.
        supports: Vec<String>,
        /// The edge the platform turns about (its two supports).
        edge: [String; 2],
        /// How far inside the edge the centre of mass was then, horizontally, m.
        inside: f64,
    },
    /// A driven wheel carries no load: the rolling constraint (the analytic plant), the tyre
    /// force (the slip plant) or the contact (Rapier) is gone there.
    #[error("at t = {t:.4} s the wheel {wheel} leaves the ground (no normal load): {evidence}")]
    WheelLiftOff {
        /// Simulated time, s.
        t: f64,
        /// The wheel joint.
        wheel: String,
        /// What the plant saw.
        evidence: LiftEvidence,
    },
    /// A joint passed its URDF position limit.
    #[error(
        "at t = {t:.4} s the joint {joint} is at {value:.4} {unit}, past its URDF limit {limit:.4} \
         {unit} (by more than {tolerance} {unit}){}; slow the task, change the trajectory or the \
         posture gains, or widen the <limit>",
        joint_limit_note(plant)
    )]
    JointLimit {
        /// Simulated time, s.
        t: f64,
        /// The joint.
        joint: String,
        /// Its position, rad or m.
        value: f64,
        /// The limit passed, rad or m.
        limit: f64,
        /// The tolerance allowed past it, rad or m.
        tolerance: f64,
        /// Their unit: `rad`, or `m` for a prismatic joint.
        #[serde(default)]
        unit: PositionUnit,
        /// The plant that passed it (empty in failures recorded before it was named).
        #[serde(default)]
        plant: String,
    },
    /// A link's collision geometry went below the ground plane.
    #[error(
        "at t = {t:.4} s the link {link} is {:.1} mm below the ground: the plant has no contact there, the arm passes through the floor; change the trajectory or its height",
        depth * 1e3
    )]
    GroundContact {
        /// Simulated time, s.
        t: f64,
        /// The link.
        link: String,
        /// How far its lowest collision point is below the ground, m.
        depth: f64,
    },
    /// The run would pass a stated limit (docs/cli.md, "Limits"): refused before its first
    /// step, nothing allocated for it.
    #[error("{what} is {amount}, over the limit of {limit}: {remedy}")]
    OverBudget {
        /// Simulated time, s (0: the run never started).
        t: f64,
        /// What was counted (`the log, estimated`).
        what: String,
        /// How much, with its unit.
        amount: String,
        /// The limit, with its unit.
        limit: String,
        /// What to do: the flag that lifts it, or how to stay within it.
        remedy: String,
    },
    /// The plant steps by another step than the run's timing says (a plant built by hand at
    /// one step and a [`super::RunConfig`] given another): refused before the first step.
    #[error(
        "the plant steps by {plant_step} s but the run's timing says {timing_step} s: build the \
         plant at the timing's plant step (Timing::plant_step), or the timing from the plant's"
    )]
    TimingMismatch {
        /// Simulated time, s (0: the run never started).
        t: f64,
        /// The plant's step, s.
        plant_step: f64,
        /// The timing's plant step, s.
        timing_step: f64,
    },
    /// The no-slip plant's rolling constraint needs more friction than the ground gives: its
    /// wheels would slide (a scenario's `[terrain]` sets the μ it is checked against).
    #[error(
        "at t = {t:.4} s the {plant} plant's rolling constraint needs {needed:.3} N of friction \
         from the ground, more than μ N = {available:.3} N (μ = {mu}): the wheels would slide \
         and the no-slip model stops holding; run the slip or the Rapier plant, or a gentler task"
    )]
    TractionLost {
        /// Simulated time, s.
        t: f64,
        /// The tangential force the constraint needs, N.
        needed: f64,
        /// What the ground gives, μ times the normal force, N.
        available: f64,
        /// The ground's μ.
        mu: f64,
        /// The plant.
        plant: String,
    },
    /// A support of a planar plant (analytic, slip) meets ground raised above the plane its
    /// model rolls on (a step, a bump, a heightfield: `[terrain]`): the supports no longer lie
    /// on one plane and the model stops holding there.
    #[error(
        "at t = {t:.4} s the {plant} plant's support {support} meets ground {:.1} mm above the \
         plane at ({:.3}, {:.3}) m, {:.1} mm into its rim: its supports no longer lie on one \
         plane and the planar model stops holding; run the Rapier plant on this terrain (or \
         raise [terrain] plane_tolerance)",
        height * 1e3,
        at[0],
        at[1],
        overlap * 1e3
    )]
    UnevenGround {
        /// Simulated time, s.
        t: f64,
        /// The support.
        support: String,
        /// The ground's height above the plane there, m.
        height: f64,
        /// How far it rises into the support's rim, m.
        overlap: f64,
        /// Where, plane frame, m.
        at: [f64; 2],
        /// The plant.
        plant: String,
    },
    /// A joint's drivetrain stayed at its current or voltage limit longer than
    /// `[actuators] sustained_saturation`: the motor cannot give what the controller asks, and
    /// the controller's model of the robot (an ideal torque) no longer holds.
    #[error(
        "at t = {t:.4} s joint {joint} has been at its {limits} limit since t = {since:.4} s, \
         longer than the {allowed} s [actuators] sustained_saturation allows: its motor cannot \
         give what the controller asks; give it more current or voltage, slow the task, or \
         raise sustained_saturation"
    )]
    Saturated {
        /// Simulated time, s.
        t: f64,
        /// The joint.
        joint: String,
        /// The limits it is at (`current`, `voltage`).
        limits: String,
        /// Since when, s.
        since: f64,
        /// The duration allowed, s.
        allowed: f64,
    },
    /// The controller commands a joint through another interface than its drivetrain takes.
    #[error(
        "the controller commands joint {joint} by {controller}, but its [actuators] entry \
         takes {drivetrain}: set the entry's interface = \"{controller}\" (or choose the \
         controller's command, for the twist controller wheel_interface)"
    )]
    InterfaceMismatch {
        /// Simulated time, s (0: the run never started).
        t: f64,
        /// The joint.
        joint: String,
        /// What the controller commands.
        controller: crate::drivetrain::CommandInterface,
        /// What the drivetrain takes.
        drivetrain: crate::drivetrain::CommandInterface,
    },
    /// The log could not be written.
    #[error("{path}: {error}")]
    Io {
        /// Simulated time, s.
        t: f64,
        /// The file.
        path: String,
        /// The system's message (not `message`, which `summary.json` gives every failure).
        error: String,
    },
}

/// What a plant saw of a tip-over.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[serde(tag = "seen", rename_all = "snake_case")]
pub enum TipEvidence {
    /// A plant that holds the platform level (analytic, slip): a support would have to pull.
    #[error(
        "this plant holds the platform level on the ground, and here a support would have to \
         pull it down (the centre of pressure left the support polygon)"
    )]
    SupportWouldPull,
    /// A plant that holds the platform level (analytic, slip): a support would have to pull,
    /// and the platform's turn about the edge, integrated from the moment the ground could not
    /// give (`I_e φ'' = −m_e`, the robot a point mass at its centre of mass), reached the angle
    /// at which the centre of mass is over the edge.
    #[error(
        "a support would have to pull, and the platform pivoting about the edge (its turn \
         integrated from the moment the ground cannot give, since t = {since:.4} s) turned \
         {:.2}°, past the {:.2}° at which its centre of mass is over the edge",
        angle.to_degrees(),
        critical.to_degrees()
    )]
    Pivoted {
        /// The turn about the edge, rad.
        angle: f64,
        /// The turn that brings the centre of mass over the edge, rad.
        critical: f64,
        /// Since when it has been pivoting, s.
        since: f64,
    },
    /// A contact plant (Rapier): the supports off the edge lost contact and the platform
    /// turned about the edge.
    #[error(
        "every support off the edge lost contact and the platform turned {:.2}° about it \
         (tipping since t = {since:.4} s)",
        tilt.to_degrees()
    )]
    LostContact {
        /// The turn about the edge since the platform last stood on every support, rad.
        tilt: f64,
        /// Since when it has been tipping, s.
        since: f64,
    },
}

/// What a plant saw of a wheel leaving the ground.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[serde(tag = "seen", rename_all = "snake_case")]
pub enum LiftEvidence {
    /// A plant that holds the platform level: the ground's wrench needs no push from the wheel.
    #[error(
        "the ground's wrench needs no push from it, so the rolling constraint (the analytic \
         plant) or the tyre force (the slip plant) has no load to act with"
    )]
    NoLoad,
    /// A contact plant: the wheel has had no contact since `since`.
    #[error("it has had no contact since t = {since:.4} s")]
    NoContact {
        /// Since when, s.
        since: f64,
    },
}

/// The kind of a [`RunFailure`], without its numbers: what a sweep row keeps (`failure_kind` in
/// `sweep.csv`), plus [`FailureKind::Setup`] for a grid point whose scenario could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// [`RunFailure::Diverged`].
    Diverged,
    /// [`RunFailure::TorqueLimit`].
    TorqueLimit,
    /// [`RunFailure::Singular`].
    Singular,
    /// [`RunFailure::Control`].
    Control,
    /// [`RunFailure::Plant`].
    Plant,
    /// [`RunFailure::Interrupted`].
    Interrupted,
    /// [`RunFailure::Io`].
    Io,
    /// [`RunFailure::TippedOver`].
    TippedOver,
    /// [`RunFailure::WheelLiftOff`].
    WheelLiftOff,
    /// [`RunFailure::SupportLiftOff`].
    SupportLiftOff,
    /// [`RunFailure::JointLimit`].
    JointLimit,
    /// [`RunFailure::GroundContact`].
    GroundContact,
    /// [`RunFailure::Saturated`].
    Saturated,
    /// [`RunFailure::TractionLost`].
    TractionLost,
    /// [`RunFailure::UnevenGround`].
    UnevenGround,
    /// The run could not start: its scenario or plant could not be built, or the plant does
    /// not step at the run's timing ([`RunFailure::TimingMismatch`]).
    Setup,
    /// [`RunFailure::OverBudget`].
    OverBudget,
}

impl FailureKind {
    /// Every kind.
    pub const ALL: [FailureKind; 17] = [
        FailureKind::Diverged,
        FailureKind::TorqueLimit,
        FailureKind::Singular,
        FailureKind::Control,
        FailureKind::Plant,
        FailureKind::Interrupted,
        FailureKind::Io,
        FailureKind::TippedOver,
        FailureKind::WheelLiftOff,
        FailureKind::SupportLiftOff,
        FailureKind::JointLimit,
        FailureKind::GroundContact,
        FailureKind::Saturated,
        FailureKind::TractionLost,
        FailureKind::UnevenGround,
        FailureKind::Setup,
        FailureKind::OverBudget,
    ];

    /// Its name in `summary.json` and `sweep.csv` (`torque_limit`).
    pub fn name(self) -> &'static str {
        match self {
            FailureKind::Diverged => "diverged",
            FailureKind::TorqueLimit => "torque_limit",
            FailureKind::Singular => "singular",
            FailureKind::Control => "control",
            FailureKind::Plant => "plant",
            FailureKind::Interrupted => "interrupted",
            FailureKind::Io => "io",
            FailureKind::TippedOver => "tipped_over",
            FailureKind::WheelLiftOff => "wheel_lift_off",
            FailureKind::SupportLiftOff => "support_lift_off",
            FailureKind::JointLimit => "joint_limit",
            FailureKind::GroundContact => "ground_contact",
            FailureKind::Saturated => "saturated",
            FailureKind::TractionLost => "traction_lost",
            FailureKind::UnevenGround => "uneven_ground",
            FailureKind::Setup => "setup",
            FailureKind::OverBudget => "over_budget",
        }
    }

    /// The kind of this name, if it is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

impl std::fmt::Display for FailureKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl RunFailure {
    /// Its kind.
    pub fn kind(&self) -> FailureKind {
        match self {
            RunFailure::Diverged { .. } => FailureKind::Diverged,
            RunFailure::TorqueLimit { .. } => FailureKind::TorqueLimit,
            RunFailure::Singular { .. } => FailureKind::Singular,
            RunFailure::Control { .. } => FailureKind::Control,
            RunFailure::Plant { .. } => FailureKind::Plant,
            RunFailure::Interrupted { .. } => FailureKind::Interrupted,
            RunFailure::Io { .. } => FailureKind::Io,
            RunFailure::TippedOver { .. } => FailureKind::TippedOver,
            RunFailure::WheelLiftOff { .. } => FailureKind::WheelLiftOff,
            RunFailure::SupportLiftOff { .. } => FailureKind::SupportLiftOff,
            RunFailure::JointLimit { .. } => FailureKind::JointLimit,
            RunFailure::GroundContact { .. } => FailureKind::GroundContact,
            RunFailure::OverBudget { .. } => FailureKind::OverBudget,
            RunFailure::TimingMismatch { .. } | RunFailure::InterfaceMismatch { .. } => {
                FailureKind::Setup
            }
            RunFailure::Saturated { .. } => FailureKind::Saturated,
            RunFailure::TractionLost { .. } => FailureKind::TractionLost,
            RunFailure::UnevenGround { .. } => FailureKind::UnevenGround,
        }
    }

    /// Whether this is a model violation (the plant's assumptions broke, see
    /// `simulation::monitor`) rather than a numerical or input failure.
    pub fn is_model_violation(&self) -> bool {
        matches!(
            self.kind(),
            FailureKind::TippedOver
                | FailureKind::WheelLiftOff
                | FailureKind::SupportLiftOff
                | FailureKind::JointLimit
                | FailureKind::GroundContact
                | FailureKind::Saturated
                | FailureKind::TractionLost
                | FailureKind::UnevenGround
        )
    }

    /// The simulated time at which the run stopped, s.
    pub fn time(&self) -> f64 {
        match self {
            RunFailure::Diverged { t, .. }
            | RunFailure::TorqueLimit { t, .. }
            | RunFailure::Singular { t, .. }
            | RunFailure::Control { t, .. }
            | RunFailure::Plant { t, .. }
            | RunFailure::Interrupted { t }
            | RunFailure::Io { t, .. }
            | RunFailure::TippedOver { t, .. }
            | RunFailure::WheelLiftOff { t, .. }
            | RunFailure::SupportLiftOff { t, .. }
            | RunFailure::JointLimit { t, .. }
            | RunFailure::GroundContact { t, .. }
            | RunFailure::OverBudget { t, .. }
            | RunFailure::TimingMismatch { t, .. }
            | RunFailure::Saturated { t, .. }
            | RunFailure::TractionLost { t, .. }
            | RunFailure::UnevenGround { t, .. }
            | RunFailure::InterfaceMismatch { t, .. } => *t,
        }
    }

    /// A limit passed before the run started (at t = 0).
    pub fn over_budget(limit: crate::safety::budget::OverBudget) -> Self {
        RunFailure::OverBudget {
            t: 0.0,
            what: limit.what,
            amount: limit.amount,
            limit: limit.limit,
            remedy: limit.remedy,
        }
    }

    /// Whether a signal stopped the run (a sweep runs it again on `--resume`).
    pub fn is_interruption(&self) -> bool {
        self.kind() == FailureKind::Interrupted
    }

    /// The failure of a controller at time `t`: a singular Jacobian is [`RunFailure::Singular`],
    /// anything else [`RunFailure::Control`].
    pub fn from_control(t: f64, error: ControlError) -> Self {
        match error {
            ControlError::Singular {
                time,
                which,
                sigma,
                configuration,
            } => RunFailure::Singular {
                t: time,
                which: which.into_owned(),
                sigma,
                configuration,
            },
            error => RunFailure::Control { t, error },
        }
    }
}

/// `summary.json`'s `failure`: the tagged [`RunFailure`] with its message beside it (the message
/// is for people and is not read back).
pub(crate) mod tagged {
    use super::RunFailure;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// A failure as written: its tagged fields and its message.
    #[derive(Serialize)]
    pub(super) struct Out<'a> {
        #[serde(flatten)]
        pub(super) failure: &'a RunFailure,
        pub(super) message: String,
    }

    /// A failure as read back (its message is for people and is dropped).
    #[derive(Deserialize)]
    pub(super) struct In {
        #[serde(flatten)]
        pub(super) failure: RunFailure,
    }

    pub fn serialize<S: Serializer>(
        failure: &Option<RunFailure>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        failure
            .as_ref()
            .map(|failure| Out {
                failure,
                message: failure.to_string(),
            })
            .serialize(serializer)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<RunFailure>, D::Error> {
        Ok(Option::<In>::deserialize(deserializer)?.map(|i| i.failure))
    }
}

/// `summary.json`'s `model_violations`: a list of tagged [`RunFailure`]s, each with its message.
pub(crate) mod tagged_list {
    use super::tagged::{In, Out};
    use super::RunFailure;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(
        failures: &[RunFailure],
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        failures
            .iter()
            .map(|failure| Out {
                failure,
                message: failure.to_string(),
            })
            .collect::<Vec<_>>()
            .serialize(serializer)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Vec<RunFailure>, D::Error> {
        Ok(Vec::<In>::deserialize(deserializer)?
            .into_iter()
            .map(|i| i.failure)
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn examples() -> Vec<RunFailure> {
        vec![
            RunFailure::Diverged {
                t: 1.5,
                quantity: "base_x_rate".into(),
                value: 1e9,
                bound: 340.0,
                unit: "m/s".into(),
                derivation: "bounds from …".into(),
                configuration: "base_x=1".into(),
            },
            RunFailure::TorqueLimit {
                t: 0.25,
                joint: "arm_pitch".into(),
                value: 61.2,
                limit: 50.0,
                unit: EffortUnit::Newton,
                origin: "the scenario's torque_limit".into(),
                configuration: "arm_pitch=0.1".into(),
            },
            RunFailure::from_control(
                2.0,
                ControlError::Singular {
                    time: 2.0,
                    which: "arm Jacobian J_m".into(),
                    sigma: 1e-9,
                    configuration: "q".into(),
                },
            ),
            RunFailure::from_control(
                2.0,
                ControlError::Unsuitable {
                    reason: "no arm".into(),
                },
            ),
            RunFailure::Plant {
                t: 0.1,
                error: PlantError::NotFinite {
                    time: 0.1,
                    what: "Rapier state".into(),
                    values: "base_x=NaN".into(),
                },
            },
            RunFailure::Interrupted { t: 3.25 },
            RunFailure::Io {
                t: 0.0,
                path: "/dev/full".into(),
                error: "No space left on device".into(),
            },
            RunFailure::TippedOver {
                t: 2.5,
                edge: ["wheel_right".into(), "wheel_left".into()],
                margin: -0.01,
                angle: -0.002,
                evidence: TipEvidence::SupportWouldPull,
            },
            RunFailure::TippedOver {
                t: 2.6,
                edge: ["wheel_right".into(), "caster".into()],
                margin: -0.2,
                angle: -0.1,
                evidence: TipEvidence::Pivoted {
                    angle: 0.4,
                    critical: 0.39,
                    since: 2.4,
                },
            },
            RunFailure::SupportLiftOff {
                t: 0.01,
                supports: vec!["caster".into()],
                edge: ["wheel_left".into(), "wheel_right".into()],
                inside: 0.0948,
            },
            RunFailure::WheelLiftOff {
                t: 1.0,
                wheel: "wheel_left".into(),
                evidence: LiftEvidence::NoContact { since: 0.99 },
            },
            RunFailure::JointLimit {
                t: 3.0,
                joint: "shoulder".into(),
                value: -1.7,
                limit: -1.57,
                tolerance: 1e-3,
                unit: PositionUnit::Radian,
                plant: "slip".into(),
            },
            RunFailure::GroundContact {
                t: 4.0,
                link: "forearm".into(),
                depth: 0.004,
            },
            RunFailure::UnevenGround {
                t: 2.0,
                support: "wheel_left_joint".into(),
                height: 0.02,
                overlap: 0.004,
                at: [1.0, 0.2],
                plant: "slip".into(),
            },
            RunFailure::TractionLost {
                t: 1.2,
                needed: 3.0,
                available: 2.5,
                mu: 0.1,
                plant: "analytic".into(),
            },
            RunFailure::Saturated {
                t: 0.6,
                joint: "wheel_left".into(),
                limits: "current".into(),
                since: 0.1,
                allowed: 0.5,
            },
            RunFailure::over_budget(crate::safety::budget::OverBudget {
                what: "the log, estimated".into(),
                amount: "3.1 GB".into(),
                limit: "2.0 GB".into(),
                remedy: "give --allow-large".into(),
            }),
        ]
    }

    #[derive(Serialize, Deserialize, PartialEq, Debug)]
    struct Holder {
        #[serde(with = "tagged")]
        failure: Option<RunFailure>,
    }

    #[test]
    fn every_failure_round_trips_through_its_tagged_json_with_its_message() {
        let mut kinds = Vec::new();
        for failure in examples() {
            let holder = Holder {
                failure: Some(failure.clone()),
            };
            let json = serde_json::to_value(&holder).unwrap();
            assert_eq!(json["failure"]["kind"], failure.kind().name());
            assert_eq!(json["failure"]["message"], failure.to_string());
            assert_eq!(json["failure"]["t"], failure.time());
            let back: Holder = serde_json::from_value(json).unwrap();
            assert_eq!(back, holder);
            kinds.push(failure.kind());
        }
        let none: Holder = serde_json::from_str(r#"{"failure": null}"#).unwrap();
        assert_eq!(none.failure, None);
        // Every kind but the setup one (which only a sweep row has) is exercised above.
        for kind in FailureKind::ALL {
            assert_eq!(FailureKind::from_name(kind.name()), Some(kind));
            assert!(
                kind == FailureKind::Setup || kinds.contains(&kind),
                "{kind}"
            );
        }
        assert!(matches!(
            examples()[2],
            RunFailure::Singular { ref which, .. } if which == "arm Jacobian J_m"
        ));
    }
}

/// The unit of a joint's effort in a failure: a torque's or a prismatic joint's force's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum EffortUnit {
    /// N m (also what a failure recorded before units were named reads as).
    #[default]
    #[serde(rename = "N m")]
    NewtonMetre,
    /// N.
    #[serde(rename = "N")]
    Newton,
}

impl EffortUnit {
    /// The unit of `text` (`N` or `N m`, as [`crate::model::CoordinateUnits`] spells them).
    pub fn of(text: &str) -> Self {
        if text == "N" {
            EffortUnit::Newton
        } else {
            EffortUnit::NewtonMetre
        }
    }
}

impl std::fmt::Display for EffortUnit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            EffortUnit::NewtonMetre => "N m",
            EffortUnit::Newton => "N",
        })
    }
}

/// The unit of a joint's position in a failure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum PositionUnit {
    /// rad (also what a failure recorded before units were named reads as).
    #[default]
    #[serde(rename = "rad")]
    Radian,
    /// m.
    #[serde(rename = "m")]
    Metre,
}

impl PositionUnit {
    /// The unit of `text` (`m` or `rad`).
    pub fn of(text: &str) -> Self {
        if text == "m" {
            PositionUnit::Metre
        } else {
            PositionUnit::Radian
        }
    }
}

impl std::fmt::Display for PositionUnit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PositionUnit::Radian => "rad",
            PositionUnit::Metre => "m",
        })
    }
}

/// What the plant `plant` does at a joint limit, for the joint-limit failure's message.
fn joint_limit_note(plant: &str) -> String {
    match plant {
        "" => " (the analytic and slip plants do not enforce limits)".to_string(),
        "rapier" => " on the rapier plant, whose joint limit did not hold it (the joint was \
                     driven through its stop; [rapier] joint_limits = false turns the stops off)"
            .to_string(),
        other => format!(" on the {other} plant, which does not enforce joint limits"),
    }
}
