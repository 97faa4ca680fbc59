//! The sweep's figure: the chosen metric against a swept value, as small multiples: one panel
//! per platform law (or, if that is not swept, per value of the first other swept value: speed,
//! payload, gain scale, μ), and in each panel one line per combination of the rest.

use super::{or_keep, Metrics, Row, Sweep, SweptAxis, Variation};
use crate::plant::PlantKind;
use crate::plot::{save_panels, Figure, PlotError, Series};
use std::path::{Path, PathBuf};

/// What the panels are split by.
#[derive(Clone, Copy, PartialEq)]
enum PanelBy {
    Platform,
    Axis(SweptAxis),
}

/// The x axis of the sweep's figure: the sweep's `x`, else the first swept value with more than
/// one value.
fn x_axis(sweep: &Sweep) -> SweptAxis {
    let g = &sweep.config.grid;
    sweep.config.x.unwrap_or_else(|| {
        SweptAxis::ALL
            .into_iter()
            .find(|a| a.count(g) > 1)
            .unwrap_or(SweptAxis::Mu)
    })
}

/// What the panels are split by, if anything besides the x axis and the plant is swept.
fn panel_by(sweep: &Sweep, x: SweptAxis) -> Option<PanelBy> {
    let g = &sweep.config.grid;
    if g.platform.len() > 1 {
        return Some(PanelBy::Platform);
    }
    [
        SweptAxis::Speed,
        SweptAxis::Payload,
        SweptAxis::GainScale,
        SweptAxis::Mu,
        SweptAxis::Grade,
    ]
    .into_iter()
    .find(|&a| a != x && a.count(g) > 1)
    .map(PanelBy::Axis)
}

/// A panel's name for a variation (`platform pd`, `speed ×2`).
fn panel_name(by: PanelBy, v: &Variation) -> String {
    match by {
        PanelBy::Platform => v.platform.map_or("platform".to_string(), |p| {
            format!("platform {}", p.name().replace('_', " "))
        }),
        PanelBy::Axis(SweptAxis::Speed) => format!("speed ×{}", v.speed),
        PanelBy::Axis(SweptAxis::Payload) => format!("payload {} kg", v.payload),
        PanelBy::Axis(SweptAxis::GainScale) => format!("gains ×{}", v.gain_scale),
        PanelBy::Axis(SweptAxis::Mu) => format!("μ {}", v.mu.unwrap_or(f64::NAN)),
        PanelBy::Axis(SweptAxis::Grade) => format!("grade {}", v.grade.unwrap_or(f64::NAN)),
    }
}

/// The panels of the sweep's figure: the metric (log scale) against the x value, one panel per
/// value of the panel axis, one line per combination of the other swept values in each.
pub fn figure(sweep: &Sweep, rows: &[Row]) -> Vec<Figure> {
    let g = &sweep.config.grid;
    let x = x_axis(sweep);
    let by = panel_by(sweep, x);
    let x_name = x.name();
    let metric = sweep.config.metric.as_str();
    // Lengths in mm on the figure; times and slip speeds as they are.
    let (unit, scale) = Metrics::unit(metric);
    // One line per combination of the values that are neither x, the panel nor the plant.
    let others = |v: &Variation| {
        let mut parts = Vec::new();
        let free = |a: SweptAxis| x != a && by != Some(PanelBy::Axis(a)) && a.count(g) > 1;
        if free(SweptAxis::Mu) {
            parts.push(format!("μ {}", v.mu.unwrap_or(f64::NAN)));
        }
        if free(SweptAxis::Speed) {
            parts.push(format!("×{}", v.speed));
        }
        if free(SweptAxis::Payload) {
            parts.push(format!("{} kg", v.payload));
        }
        if let Some(p) = v
            .platform
            .filter(|_| g.platform.len() > 1 && by != Some(PanelBy::Platform))
        {
            parts.push(p.name().replace('_', " "));
        }
        if free(SweptAxis::GainScale) {
            parts.push(format!("gains ×{}", v.gain_scale));
        }
        if free(SweptAxis::Grade) {
            parts.push(format!("grade {}", v.grade.unwrap_or(f64::NAN)));
        }
        parts.join(", ")
    };
    let plants = or_keep(&g.plant, PlantKind::Analytic);
    let mut panels: Vec<(String, Vec<Series>)> = Vec::new();
    let mut keys: Vec<String> = Vec::new();
    for row in rows.iter().filter(|r| r.failure.is_none()) {
        let v = &row.variation;
        let value = row.metrics.get(metric).unwrap_or(f64::NAN) * scale;
        if !(value > 0.0 && value.is_finite()) {
            continue;
        }
        let panel = by.map_or(String::new(), |by| panel_name(by, v));
        let k = panels
            .iter()
            .position(|(p, _)| *p == panel)
            .unwrap_or_else(|| {
                panels.push((panel.clone(), Vec::new()));
                panels.len() - 1
            });
        let series = &mut panels[k].1;
        let key = others(v);
        let position = keys.iter().position(|k| *k == key).unwrap_or_else(|| {
            keys.push(key.clone());
            keys.len() - 1
        });
        // With no other swept value, one colour per plant as in every figure and GIF.
        let colour = if key.is_empty() {
            crate::plot::plant_colour(v.plant)
        } else {
            position
        };
        let label = format!("{} {key}", v.plant.name()).trim().to_string();
        let point = (x.value(v), value);
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push(point),
            None => {
                let s = Series::solid(&label, vec![point]).coloured(colour);
                let second = plants.iter().position(|&p| p == v.plant).unwrap_or(0) % 2 == 1;
                series.push(if second { s.dashed() } else { s });
            }
        }
    }
    if panels.is_empty() {
        panels.push((String::new(), Vec::new()));
    }
    panels
        .into_iter()
        .map(|(panel, series)| Figure {
            name: "sweep".into(),
            title: if panel.is_empty() {
                title(sweep, x_name)
            } else {
                panel
            },
            x_label: x_name.to_string(),
            y_label: format!("{metric} [{unit}] (log scale)"),
            series,
            equal_axes: false,
            log_y: true,
        })
        .collect()
}

fn title(sweep: &Sweep, x_name: &str) -> String {
    format!(
        "{}: {} against {x_name} (runs that stopped early left out)",
        sweep.base.0.name, sweep.config.metric
    )
}

/// Draws the sweep's figure as `out/sweep.png` and `out/sweep.svg`; returns the PNG path.
pub fn save_figure(sweep: &Sweep, rows: &[Row], out: &Path) -> Result<PathBuf, PlotError> {
    let panels = figure(sweep, rows);
    save_panels("sweep", &title(sweep, x_axis(sweep).name()), &panels, out)
}
