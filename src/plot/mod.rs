//! Figures like the report's, drawn from a run's `log.csv` and `summary.json` (PNG and SVG).
//! Text uses an embedded DejaVu Sans font, so no system font library is needed.

use crate::simulation::Log;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; registering it cannot fail for a valid TTF.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One curve: a label and its (x, y) points.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
}

/// A figure: title, axis labels and curves.
pub struct Figure {
    /// File stem (`xy_tracking` → `xy_tracking.png`, `xy_tracking.svg`).
    pub name: String,
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
    /// Same scale on both axes (for xy paths).
    pub equal_axes: bool,
}

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn bounds(series: &[Series], equal: bool) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(a, b) in &s.points {
            if a.is_finite() && b.is_finite() {
                x = (x.0.min(a), x.1.max(a));
                y = (y.0.min(b), y.1.max(b));
            }
        }
    }
    if !x.0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |r: (f64, f64)| {
        let span = (r.1 - r.0).max(1e-9);
        (r.0 - 0.05 * span, r.1 + 0.05 * span)
    };
    let (mut x, mut y) = (pad(x), pad(y));
    if equal {
        let half = 0.5 * (x.1 - x.0).max(y.1 - y.0);
        let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
        x = (cx - half, cx + half);
        y = (cy - half, cy + half);
    }
    (x, y)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    figure: &Figure,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{}: {e:?}", figure.name);
    root.fill(&WHITE).map_err(err)?;
    let ((x0, x1), (y0, y1)) = bounds(&figure.series, figure.equal_axes);
    let mut chart = ChartBuilder::on(&root)
        .caption(&figure.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(&figure.x_label)
        .y_desc(&figure.y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    for (i, s) in figure.series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                color.stroke_width(2),
            ))
            .map_err(err)?
            .label(&s.label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

/// Draws a figure as `<dir>/<name>.png` and `<dir>/<name>.svg`; returns the PNG path.
pub fn save(figure: &Figure, dir: &Path) -> Result<PathBuf, String> {
    register_font();
    let png = dir.join(format!("{}.png", figure.name));
    let svg = dir.join(format!("{}.svg", figure.name));
    draw(
        BitMapBackend::new(&png, (960, 640)).into_drawing_area(),
        figure,
    )?;
    draw(
        SVGBackend::new(&svg, (960, 640)).into_drawing_area(),
        figure,
    )?;
    Ok(png)
}

/// The curve of column `y` (times `scale`) against column `x`, if the log has both.
pub fn series(log: &Log, x: &str, y: &str, label: &str, scale: f64) -> Option<Series> {
    let (xs, ys) = (log.column(x)?, log.column(y)?);
    Some(Series {
        label: label.to_string(),
        points: xs
            .into_iter()
            .zip(ys)
            .map(|(a, b)| (a, b * scale))
            .collect(),
    })
}

/// The report's figure list for a run, from its log and joint roles.
pub fn report_figures(log: &Log, title: &str, wheels: &[String], arm: &[String]) -> Vec<Figure> {
    let deg = 180.0 / std::f64::consts::PI;
    let mut figures = Vec::new();
    let mut add = |name: &str,
                   what: &str,
                   x_label: &str,
                   y_label: &str,
                   series: Vec<Option<Series>>,
                   equal: bool| {
        let series: Vec<Series> = series.into_iter().flatten().collect();
        if !series.is_empty() {
            figures.push(Figure {
                name: name.to_string(),
                title: format!("{title}: {what}"),
                x_label: x_label.to_string(),
                y_label: y_label.to_string(),
                series,
                equal_axes: equal,
            });
        }
    };
    add(
        "xy_tracking",
        "end effector in the horizontal plane",
        "x [m]",
        "y [m]",
        vec![
            series(log, "ee_des_x", "ee_des_y", "desired", 1.0),
            series(log, "ee_x", "ee_y", "actual", 1.0),
        ],
        true,
    );
    add(
        "z_tracking",
        "end-effector height",
        "t [s]",
        "z [m]",
        vec![
            series(log, "t", "ee_des_z", "desired", 1.0),
            series(log, "t", "ee_z", "actual", 1.0),
        ],
        false,
    );
    add(
        "error",
        "end-effector error (actual − desired)",
        "t [s]",
        "error [mm]",
        ["x", "y", "z"]
            .iter()
            .map(|a| series(log, "t", &format!("ee_err_{a}"), a, 1000.0))
            .collect(),
        false,
    );
    add(
        "wheel_torques",
        "wheel torques",
        "t [s]",
        "torque [N m]",
        wheels
            .iter()
            .map(|w| series(log, "t", &format!("tau_{w}"), w, 1.0))
            .collect(),
        false,
    );
    add(
        "joint_torques",
        "arm joint torques",
        "t [s]",
        "torque [N m]",
        arm.iter()
            .map(|j| series(log, "t", &format!("tau_{j}"), j, 1.0))
            .collect(),
        false,
    );
    add(
        "wheel_angles",
        "wheel angles",
        "t [s]",
        "angle [deg]",
        wheels.iter().map(|w| series(log, "t", w, w, deg)).collect(),
        false,
    );
    add(
        "joint_angles",
        "arm joint angles",
        "t [s]",
        "angle [deg]",
        arm.iter().map(|j| series(log, "t", j, j, deg)).collect(),
        false,
    );
    add(
        "heading",
        "platform heading",
        "t [s]",
        "heading [deg]",
        vec![series(log, "t", "base_yaw", "base_yaw", deg)],
        false,
    );
    add(
        "platform_xy",
        "platform (root frame) path",
        "x [m]",
        "y [m]",
        vec![
            series(log, "base_x", "base_y", "platform", 1.0),
            series(
                log,
                "set_point_x",
                "set_point_y",
                "set point (below end effector)",
                1.0,
            ),
        ],
        true,
    );
    add(
        "estimates",
        "parameter estimates â",
        "t [s]",
        "â",
        (1..=8)
            .map(|i| series(log, "t", &format!("a_hat_{i}"), &format!("â{i}"), 1.0))
            .collect(),
        false,
    );
    figures
}

/// Redraws every figure of a run folder from its `log.csv` and `summary.json`.
pub fn plot_run(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let log = Log::read_csv(&dir.join("log.csv"))?;
    let summary_path = dir.join("summary.json");
    let text = std::fs::read_to_string(&summary_path)
        .map_err(|e| format!("{}: {e}", summary_path.display()))?;
    let summary: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", summary_path.display()))?;
    let names = |key: &str| -> Vec<String> {
        summary[key]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|v| v.as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default()
    };
    let title = format!(
        "{} ({})",
        summary["scenario"].as_str().unwrap_or("run"),
        summary["plant"].as_str().unwrap_or("plant")
    );
    report_figures(&log, &title, &names("wheel_joints"), &names("arm_joints"))
        .iter()
        .map(|f| save(f, dir))
        .collect()
}
