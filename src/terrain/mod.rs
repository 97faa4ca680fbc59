//! The ground the robot drives on: a scenario's `[terrain]` table (docs/terrain.md).
//!
//! - **The inclined plane**: a ground of grade `tan α` rising towards the direction `uphill`.
//!   Every plant works in the plane's own frame: `x`, `y` along the ground, `z` along its
//!   normal, the platform's coordinates and every logged position in that frame. Gravity then
//!   has a part along the ground, `g = g (−sin α cos ψ, −sin α sin ψ, −cos α)` with `ψ` the
//!   uphill direction: the planar plants' rolling constraint and tyre forces hold exactly on
//!   the plane (it is the plane `z = 0` of their model), and the Rapier plant's ground is its
//!   half-space `z ≥ 0` under that gravity.
//! - **A friction map** ([`friction`]): regions with their μ over a default μ.
//! - **Obstacles** ([`obstacles`]): boxes and wedges standing on the plane.
//! - **A heightfield** ([`heightfield`]): a grid of heights from a file or generated.
//!
//! The ground's surface is the highest of the plane, the obstacles and the heightfield at each
//! point ([`Terrain::height_at`]). The Rapier plant has all of it as colliders; the analytic
//! and slip plants, whose model is the plane, stop with a typed `uneven_ground` failure when a
//! support meets ground above it (the monitor's check, [`Terrain::support_meets`]).

pub mod friction;
pub mod heightfield;
pub mod obstacles;

pub use friction::{region_at, FrictionRegion};
pub use heightfield::{Grid, HeightfieldConfig};
pub use obstacles::{Obstacle, ObstacleShape};

use crate::model::Model;
use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The default height above the plane at which a support counts as off it, m.
pub const DEFAULT_PLANE_TOLERANCE: f64 = 1e-3;

/// A scenario's `[terrain]` table.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TerrainConfig {
    /// The ground's grade, rise over run (`0.1`: 10 %, α = atan 0.1; default 0, flat).
    #[serde(default)]
    pub grade: f64,
    /// The direction in which the ground rises, in the plane's frame, rad from `x` (default 0:
    /// uphill is `+x`).
    #[serde(default)]
    pub uphill: f64,
    /// The ground's friction coefficient μ off every region (left out: the scenario's, the
    /// smaller of `[rapier] friction` and `[slip] mu`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu: Option<f64>,
    /// The friction map's regions, later ones over earlier ones.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub regions: Vec<FrictionRegion>,
    /// Boxes and wedges on the ground.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<Obstacle>,
    /// A heightfield.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heightfield: Option<HeightfieldConfig>,
    /// How far above the plane the ground under a support of the analytic or slip plant may
    /// rise before their planar model stops holding, m (default [`DEFAULT_PLANE_TOLERANCE`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plane_tolerance: Option<f64>,
}

impl TerrainConfig {
    /// The table's values checked: a finite grade of at most 1 (45°), a finite direction, a μ
    /// ≥ 0, each region and obstacle, their numbers bounded.
    pub fn check(&self) -> Result<(), String> {
        if !(self.grade.is_finite() && self.grade.abs() <= 1.0) {
            return Err(format!(
                "[terrain] grade = {}: give the rise over the run, |grade| ≤ 1 (45°)",
                self.grade
            ));
        }
        if !self.uphill.is_finite() {
            return Err(format!(
                "[terrain] uphill = {}: give a direction in rad",
                self.uphill
            ));
        }
        if let Some(mu) = self.mu {
            if !(mu.is_finite() && mu >= 0.0) {
                return Err(format!(
                    "[terrain] mu = {mu}: give a friction coefficient ≥ 0"
                ));
            }
        }
        if let Some(t) = self.plane_tolerance {
            if !(t.is_finite() && t > 0.0) {
                return Err(format!(
                    "[terrain] plane_tolerance = {t}: give a height > 0 m"
                ));
            }
        }
        if self.regions.len() > friction::MAX_REGIONS {
            return Err(format!(
                "[terrain] {} regions: at most {}",
                self.regions.len(),
                friction::MAX_REGIONS
            ));
        }
        if self.obstacles.len() > obstacles::MAX_OBSTACLES {
            return Err(format!(
                "[terrain] {} obstacles: at most {}",
                self.obstacles.len(),
                obstacles::MAX_OBSTACLES
            ));
        }
        for (i, r) in self.regions.iter().enumerate() {
            r.check(i)?;
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            o.check(i)?;
        }
        if let Some(h) = &self.heightfield {
            h.check()?;
        }
        Ok(())
    }

    /// The slope angle α = atan(grade), rad.
    pub fn slope(&self) -> f64 {
        self.grade.atan()
    }

    /// Gravity of magnitude `g` in the plane's frame (module documentation).
    pub fn gravity(&self, g: f64) -> Vector3<f64> {
        let (sin, cos) = self.slope().sin_cos();
        let (sin_u, cos_u) = self.uphill.sin_cos();
        Vector3::new(-g * sin * cos_u, -g * sin * sin_u, -g * cos)
    }

    /// Puts `model` on the plane: its gravity in the plane's frame (nothing on a flat ground,
    /// bit for bit).
    pub fn apply(&self, model: &mut Model) {
        if self.grade != 0.0 {
            model.gravity = self.gravity(model.gravity.norm());
        }
    }

    /// Whether the ground is more than the plane: obstacles or a heightfield.
    pub fn has_geometry(&self) -> bool {
        !self.obstacles.is_empty() || self.heightfield.is_some()
    }
}

/// The ground, built: its table, its default μ resolved and its heightfield loaded.
#[derive(Clone, Debug, PartialEq)]
pub struct Terrain {
    /// The table it was built from.
    pub config: TerrainConfig,
    /// The μ off every region.
    pub default_mu: f64,
    /// The heightfield's grid.
    pub grid: Option<Grid>,
}

/// Where a support of a planar plant meets ground above the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RaisedGround {
    /// The ground point, m (plane frame).
    pub at: Vector2<f64>,
    /// The ground's height there above the plane, m.
    pub height: f64,
    /// How far the ground there rises into the support's rim, m.
    pub overlap: f64,
}

impl Terrain {
    /// The terrain of `config`, its files relative to `dir`, μ `default_mu` off its regions
    /// where the table gives none.
    pub fn build(config: &TerrainConfig, dir: &Path, default_mu: f64) -> Result<Self, String> {
        config.check()?;
        let grid = config
            .heightfield
            .as_ref()
            .map(|h| h.load(dir))
            .transpose()?;
        Ok(Self {
            config: config.clone(),
            default_mu: config.mu.unwrap_or(default_mu),
            grid,
        })
    }

    /// The μ at ground point `p` and the region it comes from (none: the default).
    pub fn mu_at(&self, p: Vector2<f64>) -> (f64, Option<usize>) {
        let region = region_at(&self.config.regions, p);
        (
            region.map_or(self.default_mu, |i| self.config.regions[i].mu),
            region,
        )
    }

    /// The μ a plant whose own friction is `own` meets at `p`: its region's, else the table's
    /// `mu`, else `own` (so that a `[terrain]` without a μ keeps each plant's own).
    pub fn mu_or(&self, p: Vector2<f64>, own: f64) -> f64 {
        self.region_or(p, own).0
    }

    /// [`Terrain::mu_or`] and the friction region it comes from (none: off every region).
    pub fn region_or(&self, p: Vector2<f64>, own: f64) -> (f64, Option<usize>) {
        match region_at(&self.config.regions, p) {
            Some(i) => (self.config.regions[i].mu, Some(i)),
            None => (self.config.mu.unwrap_or(own), None),
        }
    }

    /// Whether the friction map has regions (else μ is the default everywhere).
    pub fn has_regions(&self) -> bool {
        !self.config.regions.is_empty()
    }

    /// The smallest μ anywhere on the ground.
    pub fn lowest_mu(&self) -> f64 {
        (self.config.regions.iter().map(|r| r.mu)).fold(self.default_mu, f64::min)
    }

    /// The ground's height at `p` above the plane: the highest of the plane (0), the obstacles
    /// and the heightfield, m.
    pub fn height_at(&self, p: Vector2<f64>) -> f64 {
        let mut h = 0.0_f64;
        for o in &self.config.obstacles {
            if let Some(top) = o.height_at(p) {
                h = h.max(top);
            }
        }
        if let Some(top) = self.grid.as_ref().and_then(|g| g.height_at(p)) {
            h = h.max(top);
        }
        h
    }

    /// The height above the plane at which a support counts as off it, m.
    pub fn plane_tolerance(&self) -> f64 {
        self.config
            .plane_tolerance
            .unwrap_or(DEFAULT_PLANE_TOLERANCE)
    }

    /// Where a support resting on the plane at `contact` meets raised ground, if it does: a
    /// wheel of radius `radius` rolling along `forward` (its rim, `r − √(r² − s²)` above the
    /// plane at `s` ahead of the contact, sampled every `r/8`), or a point support (`radius`
    /// 0) over ground above the tolerance.
    pub fn support_meets(
        &self,
        contact: Vector2<f64>,
        forward: Vector2<f64>,
        radius: f64,
    ) -> Option<RaisedGround> {
        if !self.config.has_geometry() {
            return None;
        }
        let tolerance = self.plane_tolerance();
        const SAMPLES: i32 = 8;
        let mut worst: Option<RaisedGround> = None;
        for n in -SAMPLES..=SAMPLES {
            let s = radius * f64::from(n) / f64::from(SAMPLES);
            let rim = radius - (radius * radius - s * s).max(0.0).sqrt();
            let at = contact + forward * s;
            let height = self.height_at(at);
            let overlap = height - rim;
            if overlap > tolerance && worst.is_none_or(|w| overlap > w.overlap) {
                worst = Some(RaisedGround {
                    at,
                    height,
                    overlap,
                });
            }
        }
        worst
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_on_a_grade_points_down_the_slope_and_into_the_ground() {
        let t = TerrainConfig {
            grade: 0.1,
            uphill: std::f64::consts::FRAC_PI_2,
            ..TerrainConfig::default()
        };
        let g = t.gravity(9.81);
        assert!((g.norm() - 9.81).abs() < 1e-12);
        // Down the slope is −y here: tan α = |g_y| / |g_z|.
        assert!(g.x.abs() < 1e-12 && g.y < 0.0);
        assert!((-g.y / -g.z - 0.1).abs() < 1e-12);
        assert!(TerrainConfig {
            grade: 2.0,
            ..t.clone()
        }
        .check()
        .is_err());
        assert!(TerrainConfig {
            mu: Some(-1.0),
            ..t
        }
        .check()
        .is_err());
    }

    #[test]
    fn a_wheel_meets_a_step_before_its_contact_point_is_over_it() {
        let step: TerrainConfig = toml::from_str(
            "[[obstacles]]\nbox = { center = [1.5, 0.0], size = [1.0, 2.0, 0.02] }\n",
        )
        .unwrap();
        let terrain = Terrain::build(&step, Path::new("."), 0.8).unwrap();
        let (r, x) = (0.1_f64, Vector2::x());
        // The rim reaches 2 cm up at s = √(r² − (r − h)²) = 6 cm ahead of the contact.
        let reach = (r * r - (r - 0.02) * (r - 0.02)).sqrt();
        assert!(terrain
            .support_meets(Vector2::new(0.95 - reach, 0.0), x, r)
            .is_none());
        let met = terrain
            .support_meets(Vector2::new(1.0 - 0.5 * reach, 0.0), x, r)
            .unwrap();
        assert!(met.overlap > 0.0 && met.height == 0.02 && met.at.x >= 1.0);
        assert!(terrain
            .support_meets(Vector2::new(0.99, 0.0), x, 0.0)
            .is_none());
        assert!(terrain
            .support_meets(Vector2::new(1.01, 0.0), x, 0.0)
            .is_some());
    }
}
