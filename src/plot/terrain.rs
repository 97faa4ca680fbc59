//! The ground of a run's `[terrain]` as the figures, the GIF and the 3D page draw it: its
//! friction regions as polygons coloured by μ, its obstacles as meshes, its heightfield.

use crate::plant::PlantRunSettings;
use crate::simulation::summary::Summary;
use crate::terrain::{FrictionRegion, Terrain};
use nalgebra::{Vector2, Vector3};
use plotters::style::RGBColor;
use std::path::Path;

/// The run's terrain, built again from its summary (the heightfield file read from beside the
/// scenario); none on the flat plane, or where it cannot be read again (a figure then draws
/// the plane).
pub fn of_summary(summary: &Summary) -> Option<Terrain> {
    let config = summary.terrain.as_ref()?;
    let dir = summary
        .scenario_file
        .as_deref()
        .and_then(|f| Path::new(f).parent())
        .unwrap_or(Path::new("."));
    let own = match &summary.plant_settings {
        Some(PlantRunSettings::Rapier(r)) => r.friction,
        Some(PlantRunSettings::Slip(s)) => s.mu,
        _ => crate::plant::RapierSettings::default().friction,
    };
    Terrain::build(config, dir, own).ok()
}

/// The colour of a friction coefficient: slippery blue through to grippy brown (μ ≥ 1).
pub fn mu_colour(mu: f64) -> RGBColor {
    let s = mu.clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| (a + s * (b - a)).round() as u8;
    RGBColor(mix(40.0, 170.0), mix(110.0, 100.0), mix(200.0, 40.0))
}

/// A region's outline as a polygon, strips cut to the box `lo`..`hi` (x, y).
pub fn region_polygon(
    region: &FrictionRegion,
    lo: Vector2<f64>,
    hi: Vector2<f64>,
) -> Vec<[f64; 2]> {
    if let Some(r) = &region.rectangle {
        let (a, b) = (r.min, r.max);
        return vec![[a[0], a[1]], [b[0], a[1]], [b[0], b[1]], [a[0], b[1]]];
    }
    if let Some(d) = &region.disc {
        return (0..48)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 48.0;
                [
                    d.center[0] + d.radius * a.cos(),
                    d.center[1] + d.radius * a.sin(),
                ]
            })
            .collect();
    }
    if let Some(p) = &region.polygon {
        return p.clone();
    }
    let Some(s) = &region.strip else {
        return Vec::new();
    };
    // The band between the lines at `from` and `to` across `direction`, as long as the box's
    // diagonal either way of the box's centre.
    let (sin, cos) = s.direction.sin_cos();
    let (along, across) = (Vector2::new(cos, sin), Vector2::new(-sin, cos));
    let center = 0.5 * (lo + hi);
    let reach = (hi - lo).norm().max(1.0);
    let offset = center.dot(&across);
    let from = s.from.max(offset - reach);
    let to = s.to.min(offset + reach);
    if from >= to {
        return Vec::new();
    }
    let middle = center.dot(&along);
    let at = |l: f64, a: f64| {
        let p = along * (middle + l) + across * a;
        [p.x, p.y]
    };
    vec![
        at(-reach, from),
        at(reach, from),
        at(reach, to),
        at(-reach, to),
    ]
}

/// An obstacle's triangles over its vertices ([`crate::terrain::Obstacle::vertices`]).
pub fn obstacle_triangles(vertices: &[Vector3<f64>]) -> Vec<u32> {
    match vertices.len() {
        // A box: the vertices y−: (−x,0), (+x,0), (+x,h), (−x,h), then the same at y+.
        8 => vec![
            0, 2, 1, 0, 3, 2, // y− face
            4, 5, 6, 4, 6, 7, // y+ face
            0, 1, 5, 0, 5, 4, // bottom
            3, 6, 2, 3, 7, 6, // top
            0, 4, 7, 0, 7, 3, // x− face
            1, 2, 6, 1, 6, 5, // x+ face
        ],
        // A wedge: y−: (−x,0), (+x,0), (+x,h); y+ the same.
        6 => vec![
            0, 2, 1, 3, 4, 5, // the two triangular sides
            0, 1, 4, 0, 4, 3, // bottom
            0, 3, 5, 0, 5, 2, // the ramp
            1, 2, 5, 1, 5, 4, // the vertical face
        ],
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_strip_is_cut_to_the_box_and_spans_its_band() {
        let region: FrictionRegion =
            toml::from_str("mu = 0.1\nstrip = { direction = 0.0, from = 0.0, to = inf }\n")
                .unwrap();
        let p = region_polygon(&region, Vector2::new(-1.0, -1.0), Vector2::new(3.0, 1.0));
        assert_eq!(p.len(), 4);
        assert!(p.iter().all(|v| v[1] >= 0.0));
        assert!(p.iter().any(|v| v[0] < -1.0) && p.iter().any(|v| v[0] > 3.0));
        let blue = mu_colour(0.0);
        assert!(blue.2 > blue.0 && mu_colour(1.0).0 > mu_colour(1.0).2);
    }
}
