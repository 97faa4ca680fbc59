//! Obstacles standing on the ground: boxes (steps, kerbs, bumps) and wedges (ramps).
//!
//! Each stands on the plane `z = 0` of the ground's frame, placed by its centre `[x, y]` and
//! turned by `yaw` about the plane's normal. A wedge rises along its own `x`, from nothing at
//! `x = −length/2` to its full height at `x = +length/2`, where it ends in a vertical face: a
//! ramp up to a step.

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// The most obstacles a terrain may have.
pub const MAX_OBSTACLES: usize = 4096;

/// A box or a wedge on the ground.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// Its footprint's centre `[x, y]`, m.
    pub center: [f64; 2],
    /// `[length along its x, width along its y, height]`, m.
    pub size: [f64; 3],
    /// Its turn about the ground's normal, rad (default 0).
    #[serde(default)]
    pub yaw: f64,
}

/// One obstacle (`[[terrain.obstacles]]`): exactly one of a box or a wedge.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// A name for messages (default: `obstacle <i>`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// A box: a step, a kerb, a bump.
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub cuboid: Option<Block>,
    /// A wedge: a ramp.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wedge: Option<Block>,
}

/// What an obstacle is, once checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ObstacleShape {
    /// A box.
    Box,
    /// A wedge rising along its x.
    Wedge,
}

impl Obstacle {
    /// The obstacle's name for messages: its own, else `obstacle <index>`.
    pub fn label(&self, index: usize) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("obstacle {index}"))
    }

    /// Its shape and block (`None` until checked to have exactly one).
    pub fn shape(&self) -> Option<(ObstacleShape, &Block)> {
        match (&self.cuboid, &self.wedge) {
            (Some(b), None) => Some((ObstacleShape::Box, b)),
            (None, Some(w)) => Some((ObstacleShape::Wedge, w)),
            _ => None,
        }
    }

    /// The obstacle checked: exactly one shape, finite, its sizes positive and bounded (1 km).
    pub fn check(&self, index: usize) -> Result<(), String> {
        let label = format!("[[terrain.obstacles]] {}", self.label(index));
        let Some((_, block)) = self.shape() else {
            return Err(format!(
                "{label}: give exactly one of box = {{ center, size, yaw }} or wedge = {{ center, \
                 size, yaw }}"
            ));
        };
        let finite = block
            .center
            .iter()
            .chain(&[block.yaw])
            .all(|x| x.is_finite());
        let sized = block
            .size
            .iter()
            .all(|s| s.is_finite() && *s > 0.0 && *s <= 1e3);
        if !(finite && sized) {
            return Err(format!(
                "{label}: center = {:?}, size = {:?}, yaw = {}: give a finite centre and yaw and \
                 sizes [length, width, height] in (0, 1000] m",
                block.center, block.size, block.yaw
            ));
        }
        Ok(())
    }

    /// The point `p` of the ground in the obstacle's own frame (x along its length).
    fn local(block: &Block, p: Vector2<f64>) -> Vector2<f64> {
        let (sin, cos) = block.yaw.sin_cos();
        let d = p - Vector2::new(block.center[0], block.center[1]);
        Vector2::new(cos * d.x + sin * d.y, -sin * d.x + cos * d.y)
    }

    /// The height of the obstacle's top above the ground point `p`, m (none off its footprint).
    pub fn height_at(&self, p: Vector2<f64>) -> Option<f64> {
        let (shape, block) = self.shape()?;
        let local = Self::local(block, p);
        let [length, width, height] = block.size;
        if local.x.abs() > 0.5 * length || local.y.abs() > 0.5 * width {
            return None;
        }
        Some(match shape {
            ObstacleShape::Box => height,
            ObstacleShape::Wedge => height * (local.x / length + 0.5),
        })
    }

    /// Its vertices in the ground's frame (a box's eight, a wedge's six), for the Rapier
    /// plant's convex collider and the figures.
    pub fn vertices(&self) -> Vec<Vector3<f64>> {
        let Some((shape, block)) = self.shape() else {
            return Vec::new();
        };
        let [length, width, height] = block.size;
        let (sin, cos) = block.yaw.sin_cos();
        let at = |x: f64, y: f64, z: f64| {
            Vector3::new(
                block.center[0] + cos * x - sin * y,
                block.center[1] + sin * x + cos * y,
                z,
            )
        };
        let (a, b) = (0.5 * length, 0.5 * width);
        let mut out = Vec::with_capacity(8);
        for y in [-b, b] {
            out.push(at(-a, y, 0.0));
            out.push(at(a, y, 0.0));
            out.push(at(a, y, height));
            if shape == ObstacleShape::Box {
                out.push(at(-a, y, height));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wedge_rises_along_its_length_and_a_turned_box_covers_its_turned_footprint() {
        let wedge = Obstacle {
            name: None,
            cuboid: None,
            wedge: Some(Block {
                center: [2.0, 0.0],
                size: [1.0, 0.5, 0.1],
                yaw: 0.0,
            }),
        };
        assert!(wedge.check(0).is_ok());
        let h = |o: &Obstacle, x, y| o.height_at(Vector2::new(x, y));
        assert!((h(&wedge, 1.5, 0.0).unwrap()).abs() < 1e-12);
        assert!((h(&wedge, 2.25, 0.2).unwrap() - 0.075).abs() < 1e-12);
        assert_eq!(h(&wedge, 2.6, 0.0), None);
        assert_eq!(wedge.vertices().len(), 6);
        let turned = Obstacle {
            name: None,
            cuboid: Some(Block {
                center: [0.0, 0.0],
                size: [2.0, 0.2, 0.02],
                yaw: std::f64::consts::FRAC_PI_2,
            }),
            wedge: None,
        };
        assert_eq!(h(&turned, 0.0, 0.9), Some(0.02));
        assert_eq!(h(&turned, 0.9, 0.0), None);
        let bad = Obstacle {
            wedge: turned.cuboid.clone(),
            ..turned.clone()
        };
        assert!(bad.check(4).unwrap_err().contains("obstacle 4"));
    }
}
