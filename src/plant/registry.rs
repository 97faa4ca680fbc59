//! The plant registry: every plant's kind, settings and constructor, in one place.
//!
//! To add a plant: write it in its own file implementing [`Plant`], then register it here, a
//! variant of [`PlantKind`] (its name on the command line and in logs), its settings table in
//! [`PlantSettings`] (a scenario's `[name]` table) and one arm of [`build_plant`].

use super::{Analytic, Plant, PlantError, Rapier, RapierSettings, Slip, SlipSettings};
use crate::description::Description;
use crate::model::Model;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// Which plant to drive (`--plant` on the command line).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantKind {
    /// The Lagrange–d'Alembert reduced dynamics: ideal rolling without slipping.
    Analytic,
    /// The Rapier multibody on a ground plane with wheel–ground friction contacts.
    Rapier,
    /// The full model with the platform free in the plane and Dugoff tyre forces (Chapter 5).
    Slip,
}

impl PlantKind {
    /// Every plant, in the order a multi-plant run compares them.
    pub const ALL: [PlantKind; 3] = [PlantKind::Analytic, PlantKind::Slip, PlantKind::Rapier];

    /// What the plant models, in one line (the command line's help for `--plant`).
    pub fn description(self) -> &'static str {
        match self {
            PlantKind::Analytic => {
                "The Lagrange–d'Alembert reduced dynamics: ideal rolling without slipping"
            }
            PlantKind::Rapier => {
                "The Rapier multibody on a ground plane with wheel–ground friction contacts"
            }
            PlantKind::Slip => {
                "The full model with the platform free in the plane and Dugoff tyre forces \
                 (Chapter 5)"
            }
        }
    }

    /// The plant's name in logs, folders and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Analytic => "analytic",
            PlantKind::Rapier => "rapier",
            PlantKind::Slip => "slip",
        }
    }
}

impl std::fmt::Display for PlantKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for PlantKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s.trim())
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|k| k.name()).collect();
                format!("unknown plant '{s}': the plants are {}", names.join(", "))
            })
    }
}

/// Every plant's settings: each is a table of a scenario file named as the plant
/// (`[rapier]`, `[slip]`), all optional.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(default)]
pub struct PlantSettings {
    /// The Rapier plant's contact and solver settings.
    pub rapier: RapierSettings,
    /// The slip plant's tyre settings.
    pub slip: SlipSettings,
}

impl PlantSettings {
    /// The names of the plants' tables in a scenario file (`rapier`, `slip`): this struct's
    /// fields.
    pub fn table_names() -> Vec<String> {
        toml::Table::try_from(PlantSettings::default())
            .map(|t| t.keys().cloned().collect())
            .unwrap_or_default()
    }

    /// The settings the plant `kind` runs with.
    pub fn of(&self, kind: PlantKind) -> PlantRunSettings {
        match kind {
            PlantKind::Analytic => PlantRunSettings::Analytic,
            PlantKind::Rapier => PlantRunSettings::Rapier(self.rapier.clone()),
            PlantKind::Slip => PlantRunSettings::Slip(self.slip.clone()),
        }
    }

    /// The floor's friction coefficient μ in every contact plant (the Rapier plant's `friction`,
    /// the slip plant's `mu`).
    pub fn set_friction(&mut self, mu: f64) {
        let PlantSettings { rapier, slip } = self;
        rapier.friction = mu;
        slip.mu = mu;
    }

    /// What distinguishes a plant in a figure's title: its name and, for a contact plant, μ.
    pub fn label(&self, kind: PlantKind) -> String {
        match kind {
            PlantKind::Analytic => "analytic plant, no slip".to_string(),
            PlantKind::Rapier => format!("rapier plant, μ = {}", self.rapier.friction),
            PlantKind::Slip => format!("slip plant, μ = {}", self.slip.mu),
        }
    }
}

/// The plant a run drove and the settings it had, as the run's summary records them
/// (`"plant_settings": {"plant": "rapier", "settings": {...}}`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "plant", content = "settings", rename_all = "snake_case")]
pub enum PlantRunSettings {
    /// The analytic plant (no settings).
    Analytic,
    /// The Rapier plant's contact and solver settings.
    Rapier(RapierSettings),
    /// The slip plant's tyre settings.
    Slip(SlipSettings),
}

/// What every plant is built from: the robot, its model, the initial state and the step.
#[derive(Clone, Copy, Debug)]
pub struct PlantSetup<'a> {
    /// The robot's description (geometry for contact plants).
    pub description: &'a Description,
    /// Its model (the plant's own copy is cloned from it).
    pub model: &'a Model,
    /// Initial generalized coordinates.
    pub q0: &'a DVector<f64>,
    /// Initial reduced rates ν.
    pub nu0: &'a DVector<f64>,
    /// Integration step, s.
    pub step: f64,
    /// The ground (`[terrain]`; none: the flat plane with the plant's own friction).
    pub terrain: Option<&'a std::sync::Arc<crate::terrain::Terrain>>,
}

impl<'a> PlantSetup<'a> {
    /// The robot `description` (whose model is `model`) at `q0` with reduced rates `nu0`,
    /// integrated with step `step` s.
    pub fn new(
        description: &'a Description,
        model: &'a Model,
        q0: &'a DVector<f64>,
        nu0: &'a DVector<f64>,
        step: f64,
    ) -> Self {
        Self {
            description,
            model,
            q0,
            nu0,
            step,
            terrain: None,
        }
    }
}

/// Builds the plant of this kind.
pub fn build_plant(
    kind: PlantKind,
    setup: &PlantSetup,
    settings: &PlantSettings,
) -> Result<Box<dyn Plant>, PlantError> {
    Ok(match kind {
        PlantKind::Analytic => Box::new(
            Analytic::new(
                setup.model.clone(),
                setup.q0.clone(),
                setup.nu0.clone(),
                setup.step,
            )?
            .with_supports(super::Supports::of(setup.description, setup.model)),
        ),
        PlantKind::Rapier => Box::new(Rapier::new(setup, &settings.rapier)?),
        PlantKind::Slip => Box::new(Slip::new(setup, &settings.slip)?),
    })
}
