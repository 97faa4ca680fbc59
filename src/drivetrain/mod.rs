//! What drives each joint between the controller's command and the joint: a scenario's
//! `[actuators]` table (docs/scenarios.md, "Actuators").
//!
//! This first part models the **gearbox**: a joint driven through a gear of ratio `N` by a
//! rotor of inertia `J_rotor` sees the rotor's inertia reflected through the gear, `N² J_rotor`,
//! on its own coordinate (the rotor turns `N` times as fast, so its kinetic energy is
//! `½ J_rotor (N q')² = ½ (N² J_rotor) q'²`), and the gear's own Coulomb friction and viscous
//! damping at the output add to the joint's `<dynamics>`. The reflected inertia enters the
//! model's armature ([`Model::armature`], on the mass matrix's diagonal: CRBA and RNEA), so
//! every plant and, unless `nominal_rotor_inertia = false`, the controllers' nominal model carry
//! it; the gear's friction and damping are integrated as every joint's are
//! (`plant::JointResistance`, Rapier's implicit damping and friction motor). The command stays
//! the joint's torque: an ideal torque source behind the gear. (The DC motor behind it, with
//! its torque–speed line and current limit, and the command interfaces are not built yet.)
//!
//! ```toml
//! [actuators]
//! nominal_rotor_inertia = true   # the controllers' model knows the rotors (default)
//! [actuators.wheels]             # a role (`wheels`, `arm`) or a joint's name
//! gear_ratio = 258.5             # default: the URDF <transmission>'s <mechanicalReduction>
//! rotor_inertia = 1.0e-7         # kg m², at the motor
//! friction = 0.05                # N m at the joint (default 0)
//! damping = 0.0                  # N m s/rad at the joint (default 0)
//! ```

use crate::model::{Model, FIRST_JOINT};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A gearbox between a rotor and a joint (one entry of `[actuators]`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Gearbox {
    /// Gear ratio `N`: rotor turns per joint turn (> 0); left out, the `<mechanicalReduction>`
    /// of the URDF `<transmission>` that drives the joint. As applied (the summary's), always
    /// given.
    #[serde(default)]
    pub gear_ratio: Option<f64>,
    /// The rotor's inertia about its axis, at the motor, kg m² (≥ 0); reflected as `N² J`.
    #[serde(default)]
    pub rotor_inertia: f64,
    /// The gear's Coulomb friction at the joint, N m or N (≥ 0).
    #[serde(default)]
    pub friction: f64,
    /// The gear's viscous damping at the joint, N m s/rad or N s/m (≥ 0).
    #[serde(default)]
    pub damping: f64,
}

impl Gearbox {
    /// The rotor's inertia reflected to the joint, `N² J_rotor`.
    pub fn reflected_inertia(&self) -> f64 {
        let n = self.gear_ratio.unwrap_or(0.0);
        n * n * self.rotor_inertia
    }
}

/// A scenario's `[actuators]` table: a gearbox per joint or role.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
pub struct ActuatorsConfig {
    /// Whether the controllers' nominal model carries the rotors' reflected inertia (default
    /// true: a controller knows its motors, as a real robot's does from its data sheets).
    #[serde(default = "default_true")]
    pub nominal_rotor_inertia: bool,
    /// The gearboxes, by joint name or role (`wheels`: both driven wheels; `arm`: every arm
    /// joint); a joint's own entry wins over its role's.
    #[serde(flatten)]
    pub gearboxes: BTreeMap<String, Gearbox>,
}

fn default_true() -> bool {
    true
}

/// One joint's gearbox as applied: what the summary records.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct AppliedGearbox {
    /// The joint.
    pub joint: String,
    /// The `[actuators]` entry it came from (the joint's name or a role).
    pub from: String,
    /// Where its gear ratio came from.
    pub gear_ratio_from: GearRatioSource,
    /// The gearbox.
    pub gearbox: Gearbox,
    /// `N² J_rotor` on the joint's coordinate, kg m² or kg.
    pub reflected_inertia: f64,
}

/// Where a gearbox's ratio came from (the summary's `gear_ratio_from`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum GearRatioSource {
    /// The scenario's `[actuators]` entry gave it.
    Scenario,
    /// The `<mechanicalReduction>` of the URDF `<transmission>` that drives the joint.
    UrdfTransmission,
}

/// An `[actuators]` entry that cannot be applied.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ActuatorError {
    /// The key is neither a joint of the robot nor a role.
    #[error(
        "[actuators.{key}]: no joint or role of that name{hint}; give a joint's name (one of \
         {joints}) or a role (`wheels`, `arm`)"
    )]
    UnknownJoint {
        /// The key.
        key: String,
        /// `, did you mean '…'?`, or empty.
        hint: String,
        /// The robot's joints.
        joints: String,
    },
    /// A value out of its range.
    #[error("[actuators.{key}] {field} = {value}: {fix}")]
    Invalid {
        /// The key.
        key: String,
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What to give.
        fix: &'static str,
    },
    /// A role with no joint in this robot.
    #[error("[actuators.{key}]: this robot has no {key} joint to drive; remove the entry")]
    EmptyRole {
        /// The role.
        key: String,
    },
    /// No gear ratio in the entry and no `<transmission>` for the joint.
    #[error(
        "[actuators.{key}]: no gear_ratio, and the URDF has no <transmission> with a \
         <mechanicalReduction> for joint '{joint}'; give gear_ratio"
    )]
    NoGearRatio {
        /// The key.
        key: String,
        /// The joint.
        joint: String,
    },
}

impl ActuatorsConfig {
    /// The table's own settings (every other key is a joint's or a role's gearbox).
    pub const SETTINGS: [&'static str; 1] = ["nominal_rotor_inertia"];

    /// Whether the table gives no gearbox (then nothing changes, bit for bit).
    pub fn is_empty(&self) -> bool {
        self.gearboxes.is_empty()
    }

    /// Checks every entry against `model` and returns the gearbox of each joint it drives, in
    /// coordinate order; an entry without `gear_ratio` takes the joint's from `transmissions`
    /// (the URDF's, [`crate::description::Description::transmissions`]).
    pub fn resolve(
        &self,
        model: &Model,
        transmissions: &BTreeMap<String, f64>,
    ) -> Result<Vec<(usize, AppliedGearbox)>, ActuatorError> {
        let joints: Vec<&str> = model.coordinate_names[FIRST_JOINT..]
            .iter()
            .map(String::as_str)
            .collect();
        let mut by_coordinate: BTreeMap<usize, (bool, String, Gearbox)> = BTreeMap::new();
        for (key, gearbox) in &self.gearboxes {
            check(key, gearbox)?;
            let (coordinates, own): (Vec<usize>, bool) = match key.as_str() {
                "wheels" => (model.wheels.iter().map(|w| w.coordinate).collect(), false),
                "arm" => (model.arm.clone(), false),
                name => match model.coordinate_names.iter().position(|c| c == name) {
                    Some(c) if c >= FIRST_JOINT => (vec![c], true),
                    _ => {
                        return Err(ActuatorError::UnknownJoint {
                            key: key.clone(),
                            hint: crate::diagnostics::closest(
                                name,
                                joints.iter().copied().chain(["wheels", "arm"]),
                            ),
                            joints: joints.join(", "),
                        })
                    }
                },
            };
            if coordinates.is_empty() {
                return Err(ActuatorError::EmptyRole { key: key.clone() });
            }
            for c in coordinates {
                let replaces = match by_coordinate.get(&c) {
                    Some((was_own, _, _)) => own && !was_own,
                    None => true,
                };
                if replaces {
                    by_coordinate.insert(c, (own, key.clone(), gearbox.clone()));
                }
            }
        }
        by_coordinate
            .into_iter()
            .map(|(c, (_, from, mut gearbox))| {
                let joint = model.coordinate_names[c].clone();
                let gear_ratio_from = match gearbox.gear_ratio {
                    Some(_) => GearRatioSource::Scenario,
                    None => {
                        let n = transmissions.get(&joint).copied().ok_or_else(|| {
                            ActuatorError::NoGearRatio {
                                key: from.clone(),
                                joint: joint.clone(),
                            }
                        })?;
                        gearbox.gear_ratio = Some(n);
                        GearRatioSource::UrdfTransmission
                    }
                };
                let reflected_inertia = gearbox.reflected_inertia();
                Ok((
                    c,
                    AppliedGearbox {
                        joint,
                        from,
                        gear_ratio_from,
                        gearbox,
                        reflected_inertia,
                    },
                ))
            })
            .collect()
    }
}

fn check(key: &str, g: &Gearbox) -> Result<(), ActuatorError> {
    let bad = |field, value: f64, fix| {
        Err(ActuatorError::Invalid {
            key: key.to_string(),
            field,
            value,
            fix,
        })
    };
    if let Some(n) = g.gear_ratio {
        if !(n.is_finite() && n > 0.0) {
            return bad(
                "gear_ratio",
                n,
                "give the rotor's turns per joint turn, > 0",
            );
        }
    }
    for (field, value) in [
        ("rotor_inertia", g.rotor_inertia),
        ("friction", g.friction),
        ("damping", g.damping),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return bad(field, value, "give a finite value ≥ 0");
        }
    }
    Ok(())
}

/// Applies `gearboxes` (from [`ActuatorsConfig::resolve`]) to `model`: each joint's armature
/// gains its rotor's reflected inertia and its friction and damping the gear's. With
/// `rotor_inertia = false` only the friction and damping (a nominal model that does not know
/// the rotors).
pub fn apply(model: &mut Model, gearboxes: &[(usize, AppliedGearbox)], rotor_inertia: bool) {
    for (c, applied) in gearboxes {
        let g = &applied.gearbox;
        if rotor_inertia && applied.reflected_inertia > 0.0 {
            model.armature[*c] += applied.reflected_inertia;
        }
        if g.friction > 0.0 {
            model.joint_friction[*c] += g.friction;
        }
        if g.damping > 0.0 {
            model.joint_damping[*c] += g.damping;
        }
    }
}
