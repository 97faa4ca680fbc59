//! The sweep's figure: the chosen metric against a swept value, one line per combination of
//! the other swept values.

use super::{or_keep, Metrics, Row, Sweep, SweptAxis, Variation};
use crate::plant::PlantKind;
use crate::plot::{Figure, Series};

/// The metric against the x value, one line per combination of the other swept values.
pub fn figure(sweep: &Sweep, rows: &[Row]) -> Figure {
    let g = &sweep.config.grid;
    let x = sweep.config.x.unwrap_or_else(|| {
        SweptAxis::ALL
            .into_iter()
            .find(|a| a.count(g) > 1)
            .unwrap_or(SweptAxis::Mu)
    });
    let x_name = x.name();
    let metric = sweep.config.metric.as_str();
    // Lengths in mm on the figure; times and slip speeds as they are.
    let (unit, scale) = Metrics::unit(metric);
    // One line per combination of the other swept values: colour by all but the plant, the
    // second plant dashed.
    let others = |v: &Variation| {
        let mut parts = Vec::new();
        if x != SweptAxis::Mu && g.mu.len() > 1 {
            parts.push(format!("μ {}", v.mu.unwrap_or(f64::NAN)));
        }
        if x != SweptAxis::Speed && g.speed.len() > 1 {
            parts.push(format!("×{}", v.speed));
        }
        if x != SweptAxis::Payload && g.payload.len() > 1 {
            parts.push(format!("{} kg", v.payload));
        }
        if let Some(p) = v.platform.filter(|_| g.platform.len() > 1) {
            parts.push(p.name().replace('_', " "));
        }
        if x != SweptAxis::GainScale && g.gain_scale.len() > 1 {
            parts.push(format!("gains ×{}", v.gain_scale));
        }
        parts.join(", ")
    };
    let plants = or_keep(&g.plant, PlantKind::Analytic);
    let mut keys: Vec<String> = Vec::new();
    let mut series: Vec<Series> = Vec::new();
    for row in rows.iter().filter(|r| r.failure.is_none()) {
        let v = &row.variation;
        let value = row.metrics.get(metric).unwrap_or(f64::NAN) * scale;
        if !(value > 0.0 && value.is_finite()) {
            continue;
        }
        let key = others(v);
        let colour = keys.iter().position(|k| *k == key).unwrap_or_else(|| {
            keys.push(key.clone());
            keys.len() - 1
        });
        let label = format!("{} {key}", v.plant.name()).trim().to_string();
        let point = (x.value(v), value.log10());
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push(point),
            None => {
                let s = Series::solid(&label, vec![point]).coloured(colour);
                let second = plants.iter().position(|&p| p == v.plant).unwrap_or(0) % 2 == 1;
                series.push(if second { s.dashed() } else { s });
            }
        }
    }
    Figure {
        name: "sweep".into(),
        title: format!(
            "{}: {} against {x_name} (runs that stopped early left out)",
            sweep.base.0.name, sweep.config.metric
        ),
        x_label: x_name.to_string(),
        y_label: format!("log10 {} [{unit}]", sweep.config.metric),
        series,
        equal_axes: false,
    }
}
