//! The Rapier plant's settings: a scenario's `[rapier]` table, checked before anything is built.

use super::super::PlantError;
use super::lateral_split::LateralSplit;
use serde::Deserialize;
use std::borrow::Cow;

/// Contact and solver settings of the Rapier plant (a scenario's `[rapier]` table; a run's
/// summary records them).
#[derive(Clone, Debug, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RapierSettings {
    /// Wheel–ground friction coefficient μ.
    pub friction: f64,
    /// Caster–ground friction coefficient (combined with `Min`).
    pub caster_friction: f64,
    /// Rapier's solver substeps per plant step (its `num_solver_iterations`: the TGS solver
    /// splits each plant step into this many substeps). `[rapier] substeps`, the key's old
    /// name, is still read, with a deprecation note.
    #[serde(alias = "substeps")]
    pub solver_substeps: usize,
    /// Warm-start coefficient (0 to 1).
    pub warmstart: f64,
    /// Natural frequency of the contact constraint against the ground, Hz (stiffness).
    pub contact_frequency: f64,
    /// Damping ratio of the contact constraint against the ground.
    pub contact_damping_ratio: f64,
    /// Removed: Rapier's friction model reaches only rigid-body contacts, and a robot in the
    /// Rapier plant is a multibody, so the setting changed nothing. A scenario that still gives
    /// it is refused with that reason ([`RapierSettings::check`]); every contact is one Coulomb
    /// friction cone per contact point.
    #[serde(skip_serializing)]
    pub friction_model: Option<String>,
    /// How `<dynamics friction>` acts: `coulomb` (default, alias `motor`), exact Coulomb
    /// friction with stiction through a velocity motor capped at `f`, the law every plant
    /// integrates; or `smooth` (alias `model`), the controllers' nominal `f tanh(q'/ε)` at each
    /// step's start rate, for comparisons.
    pub joint_friction: JointFriction,
    /// How the warm start splits the lateral friction between the two driven wheels after each
    /// step: `load` (default), in proportion to their loads, as compliant tyres and the
    /// regularized solvers of MuJoCo and Drake share it; or `solver`, as Rapier's solver left
    /// it, which keeps an internal squeeze of the axle that a tilted wheel axle on a pitched
    /// platform turns into a yaw couple (docs/plants.md).
    pub wheel_lateral_split: LateralSplit,
    /// Solve each wheel contact's two friction directions as one coupled 2×2 block (the
    /// vendored patch 0011, default), or each with its own diagonal (Rapier 0.36.1, whose
    /// wheels slip artificially in turns; kept to compare against the published crate).
    pub coupled_friction: bool,
    /// Refresh the multibody's mass matrix and free accelerations at every substep (Rapier
    /// 0.36.1's default) instead of keeping the step's start ones through its substeps (the
    /// vendored patch 0012's switch; mobman's default). The contacts keep the step's start
    /// jacobians through the substeps, so the refresh makes gravity and the contact forces that
    /// carry it act through different mass matrices once the robot has moved within the step: a
    /// heading that drifts with the substep count (docs/plants.md). Kept to compare against the
    /// published crate.
    pub per_substep_dynamics: bool,
    /// Hold the platform fixed in the world (for checking joint motors and arm dynamics).
    pub fixed_base: bool,
    /// Give every link the arm moves its URDF collision shapes against the ground (default),
    /// so that the floor stops an arm driven into it; off: the arm passes through the floor
    /// (mobman before, kept to compare against the published crate's references).
    pub link_colliders: bool,
    /// Let the robot's links collide with each other too (off by default: they meet only the
    /// ground). Links joined by a joint never collide; the platform's own shapes are not
    /// colliders, its wheels and casters are.
    pub self_collision: bool,
    /// Make the URDF's `<limit lower upper>` Rapier joint limits (default): an arm stops at its
    /// stops, as the robot's would. Off: the joints pass their limits, as in the analytic plants
    /// (which stop the run there, `RunFailure::JointLimit`).
    pub joint_limits: bool,
    /// How Rapier treats the multibody's Coriolis, centrifugal and gyroscopic forces:
    /// `implicit` (Rapier's semi-implicit default) or `explicit` (the vendored patch 0003: one
    /// mass matrix and one factorization per step instead of two; its cost and accuracy are in
    /// docs/performance.md).
    pub coriolis: CoriolisTreatment,
}

impl Default for RapierSettings {
    fn default() -> Self {
        Self {
            friction: 0.8,
            caster_friction: 0.0,
            solver_substeps: 1,
            warmstart: 1.0,
            contact_frequency: 200.0,
            contact_damping_ratio: 10.0,
            friction_model: None,
            joint_friction: JointFriction::Coulomb,
            wheel_lateral_split: LateralSplit::Load,
            coupled_friction: true,
            per_substep_dynamics: false,
            fixed_base: false,
            link_colliders: true,
            self_collision: false,
            joint_limits: true,
            coriolis: CoriolisTreatment::Implicit,
        }
    }
}

/// How the Rapier plant applies `<dynamics friction>` (a scenario's `[rapier] joint_friction`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JointFriction {
    /// Exact Coulomb friction with stiction, the law of every plant (`plant::JointResistance`):
    /// a force-based velocity motor towards zero rate, its force capped at the friction, solved
    /// with the contacts.
    #[default]
    #[serde(alias = "motor")]
    Coulomb,
    /// The controllers' nominal `f tanh(q'/ε)` as an explicit force at each step's start rate
    /// (what mobman did before this law was shared; stiff, f/ε, on a light joint), for comparisons
    /// only.
    #[serde(alias = "model")]
    Smooth,
}

/// Joint rate at which the friction motor of [`JointFriction::Coulomb`] reaches its cap (rad/s
/// or m/s): far below any rate of interest, so the cap is Coulomb friction.
pub const FRICTION_MOTOR_VELOCITY: f64 = 1e-4;

/// How the Rapier multibody integrates its velocity-dependent forces (a scenario's
/// `[rapier] coriolis`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CoriolisTreatment {
    /// Rapier's default: their velocity derivative enters a second, unsymmetric matrix each
    /// step (semi-implicit), with an energy guard.
    #[default]
    Implicit,
    /// Evaluated at the step's start velocities and solved with the mass matrix alone.
    Explicit,
}

impl RapierSettings {
    /// `Ok` if every setting is in range, else the first that is not.
    pub fn check(&self) -> Result<(), PlantError> {
        let bad = |setting, value: f64, fix| {
            Err(PlantError::Setting {
                plant: "rapier".into(),
                setting: Cow::Borrowed(setting),
                value: value.to_string(),
                fix: Cow::Borrowed(fix),
            })
        };
        if self.solver_substeps == 0 {
            return bad("solver_substeps", 0.0, "give at least 1");
        }
        if let Some(model) = &self.friction_model {
            return Err(PlantError::Setting {
                plant: "rapier".into(),
                setting: "friction_model".into(),
                value: format!("\"{model}\""),
                fix: "this setting was removed: Rapier's friction model reaches only rigid-body \
                      contacts, and a robot in the Rapier plant is a multibody, so it changed \
                      nothing; delete the line"
                    .into(),
            });
        }
        if !(self.friction >= 0.0 && self.friction.is_finite()) {
            return bad("friction", self.friction, "give μ ≥ 0");
        }
        if !(self.caster_friction >= 0.0 && self.caster_friction.is_finite()) {
            return bad("caster_friction", self.caster_friction, "give μ ≥ 0");
        }
        if !(self.contact_frequency > 0.0 && self.contact_frequency.is_finite()) {
            return bad(
                "contact_frequency",
                self.contact_frequency,
                "give a positive frequency in Hz",
            );
        }
        if !(self.contact_damping_ratio >= 0.0 && self.contact_damping_ratio.is_finite()) {
            return bad(
                "contact_damping_ratio",
                self.contact_damping_ratio,
                "give a damping ratio ≥ 0",
            );
        }
        if !(0.0..=1.0).contains(&self.warmstart) {
            return bad(
                "warmstart",
                self.warmstart,
                "give a coefficient from 0 to 1",
            );
        }
        Ok(())
    }
}
