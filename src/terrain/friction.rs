//! The friction map: regions of the ground, each with its μ, over a default μ elsewhere.
//!
//! A region is a rectangle, a disc, a polygon or a strip (the band between two lines, which
//! makes a split-μ floor: `strip = { direction = 0, from = 0, to = inf }` is the half of the
//! ground left of the x axis). Where regions overlap, **the last one listed wins**: a map reads
//! like paint laid down in order.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// The most regions a friction map may have (each is tested at every wheel contact every step).
pub const MAX_REGIONS: usize = 1024;
/// The most vertices of one polygon region.
pub const MAX_POLYGON_VERTICES: usize = 4096;

/// An axis-aligned rectangle, m.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Rectangle {
    /// Its lower-left corner `[x, y]`.
    pub min: [f64; 2],
    /// Its upper-right corner `[x, y]`.
    pub max: [f64; 2],
}

/// A disc, m.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Disc {
    /// Its centre `[x, y]`.
    pub center: [f64; 2],
    /// Its radius.
    pub radius: f64,
}

/// The band of points whose signed distance from the line through the origin along
/// `direction` lies in `[from, to]` (left of the line is positive).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Strip {
    /// The direction the band runs in, rad from x (default 0: along x).
    #[serde(default)]
    pub direction: f64,
    /// Its nearer edge's signed distance from the line, m (`-inf`: unbounded).
    pub from: f64,
    /// Its further edge's, m (`inf`: unbounded).
    pub to: f64,
}

/// One region of the friction map (`[[terrain.regions]]`): its μ and exactly one shape.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FrictionRegion {
    /// A name for messages and figures (default: `region <i>`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The friction coefficient on the region.
    pub mu: f64,
    /// The slip plant's longitudinal slip stiffness C_x on the region, N per unit slip (left
    /// out: the tyre's own, `[slip] cx` or derived from the load). The contact plants' rigid
    /// contacts have no tyre: only μ differs for them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cx: Option<f64>,
    /// The slip plant's cornering stiffness C_y on the region, N/rad (left out: the tyre's own).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cy: Option<f64>,
    /// An axis-aligned rectangle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rectangle: Option<Rectangle>,
    /// A disc.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disc: Option<Disc>,
    /// A simple polygon `[[x, y], …]` (at least three vertices, either orientation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Vec<[f64; 2]>>,
    /// A band between two lines.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strip: Option<Strip>,
}

impl FrictionRegion {
    /// The region's name for messages: its own, else `region <index>`.
    pub fn label(&self, index: usize) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("region {index}"))
    }

    /// The region checked: exactly one finite shape and a μ ≥ 0.
    pub fn check(&self, index: usize) -> Result<(), String> {
        let label = format!("[[terrain.regions]] {}", self.label(index));
        if !(self.mu.is_finite() && self.mu >= 0.0) {
            return Err(format!(
                "{label}: mu = {}: give a friction coefficient ≥ 0",
                self.mu
            ));
        }
        for (key, value) in [("cx", self.cx), ("cy", self.cy)] {
            if let Some(c) = value {
                if !(c.is_finite() && c > 0.0) {
                    return Err(format!(
                        "{label}: {key} = {c}: give the slip plant's slip stiffness on the \
                         region, > 0 N (or leave it out for the tyre's own)"
                    ));
                }
            }
        }
        let shapes = [
            self.rectangle.is_some(),
            self.disc.is_some(),
            self.polygon.is_some(),
            self.strip.is_some(),
        ];
        if shapes.iter().filter(|s| **s).count() != 1 {
            return Err(format!(
                "{label}: give exactly one shape of rectangle = {{ min, max }}, disc = {{ center, \
                 radius }}, polygon = [[x, y], …] or strip = {{ direction, from, to }}"
            ));
        }
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if let Some(r) = &self.rectangle {
            if !(finite(&r.min) && finite(&r.max) && r.min[0] < r.max[0] && r.min[1] < r.max[1]) {
                return Err(format!(
                    "{label}: rectangle min = {:?}, max = {:?}: give finite corners with min < max",
                    r.min, r.max
                ));
            }
        }
        if let Some(d) = &self.disc {
            if !(finite(&d.center) && d.radius.is_finite() && d.radius > 0.0) {
                return Err(format!(
                    "{label}: disc center = {:?}, radius = {}: give a finite centre and a radius > 0",
                    d.center, d.radius
                ));
            }
        }
        if let Some(p) = &self.polygon {
            if p.len() < 3 || p.len() > MAX_POLYGON_VERTICES || !p.iter().all(|v| finite(v)) {
                return Err(format!(
                    "{label}: polygon of {} vertices: give 3 to {MAX_POLYGON_VERTICES} finite [x, y]",
                    p.len()
                ));
            }
        }
        if let Some(s) = &self.strip {
            // `from < to` is false for a NaN too.
            if !(s.direction.is_finite() && s.from < s.to) {
                return Err(format!(
                    "{label}: strip direction = {}, from = {}, to = {}: give a finite direction \
                     and from < to (either may be ±inf)",
                    s.direction, s.from, s.to
                ));
            }
        }
        Ok(())
    }

    /// Whether the ground point `p` lies on the region (its boundary included).
    pub fn contains(&self, p: Vector2<f64>) -> bool {
        if let Some(r) = &self.rectangle {
            return (r.min[0]..=r.max[0]).contains(&p.x) && (r.min[1]..=r.max[1]).contains(&p.y);
        }
        if let Some(d) = &self.disc {
            return (p - Vector2::new(d.center[0], d.center[1])).norm() <= d.radius;
        }
        if let Some(s) = &self.strip {
            let (sin, cos) = s.direction.sin_cos();
            let across = -sin * p.x + cos * p.y;
            return s.from <= across && across <= s.to;
        }
        self.polygon.as_ref().is_some_and(|v| inside_polygon(v, p))
    }
}

/// Whether `p` is inside the polygon `vertices` (the even–odd rule; either orientation).
fn inside_polygon(vertices: &[[f64; 2]], p: Vector2<f64>) -> bool {
    let mut inside = false;
    let n = vertices.len();
    for i in 0..n {
        let (a, b) = (vertices[i], vertices[(i + n - 1) % n]);
        if (a[1] > p.y) != (b[1] > p.y) {
            let x = a[0] + (p.y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// The index of the last region of `regions` that contains the ground point `p` (the one
/// whose μ holds there), if any.
pub fn region_at(regions: &[FrictionRegion], p: Vector2<f64>) -> Option<usize> {
    regions.iter().rposition(|r| r.contains(p))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn region(mu: f64) -> FrictionRegion {
        FrictionRegion {
            name: None,
            mu,
            cx: None,
            cy: None,
            rectangle: None,
            disc: None,
            polygon: None,
            strip: None,
        }
    }

    #[test]
    fn each_shape_contains_what_it_should_and_the_last_region_wins() {
        let rectangle = FrictionRegion {
            rectangle: Some(Rectangle {
                min: [0.0, -1.0],
                max: [2.0, 1.0],
            }),
            ..region(0.2)
        };
        let disc = FrictionRegion {
            disc: Some(Disc {
                center: [1.0, 0.0],
                radius: 0.5,
            }),
            ..region(0.1)
        };
        let triangle = FrictionRegion {
            polygon: Some(vec![[5.0, 0.0], [7.0, 0.0], [5.0, 2.0]]),
            ..region(0.3)
        };
        let left = FrictionRegion {
            strip: Some(Strip {
                direction: 0.0,
                from: 0.0,
                to: f64::INFINITY,
            }),
            ..region(0.05)
        };
        for r in [&rectangle, &disc, &triangle, &left] {
            assert!(r.check(0).is_ok());
        }
        let p = |x, y| Vector2::new(x, y);
        assert!(rectangle.contains(p(1.9, 0.9)) && !rectangle.contains(p(2.1, 0.0)));
        assert!(disc.contains(p(1.4, 0.0)) && !disc.contains(p(1.4, 0.4)));
        assert!(triangle.contains(p(5.5, 0.5)) && !triangle.contains(p(6.5, 1.0)));
        assert!(left.contains(p(-3.0, 0.1)) && !left.contains(p(-3.0, -0.1)));
        let map = [rectangle, disc];
        assert_eq!(region_at(&map, p(1.0, 0.0)), Some(1));
        assert_eq!(region_at(&map, p(0.1, 0.9)), Some(0));
        assert_eq!(region_at(&map, p(-1.0, 0.0)), None);
    }

    #[test]
    fn a_region_without_exactly_one_finite_shape_is_refused() {
        assert!(region(0.5).check(3).unwrap_err().contains("region 3"));
        let two = FrictionRegion {
            disc: Some(Disc {
                center: [0.0, 0.0],
                radius: 1.0,
            }),
            strip: Some(Strip {
                direction: 0.0,
                from: 0.0,
                to: 1.0,
            }),
            ..region(0.5)
        };
        assert!(two.check(0).is_err());
        let inverted = FrictionRegion {
            rectangle: Some(Rectangle {
                min: [1.0, 0.0],
                max: [0.0, 1.0],
            }),
            ..region(0.5)
        };
        assert!(inverted.check(0).unwrap_err().contains("min < max"));
        let negative = FrictionRegion {
            disc: Some(Disc {
                center: [0.0, 0.0],
                radius: 1.0,
            }),
            ..region(-0.1)
        };
        assert!(negative.check(0).is_err());
    }
}
