//! The slip plant's settings: a scenario's `[slip]` table, checked before anything is built.

use super::super::PlantError;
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
