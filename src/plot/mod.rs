//! Figures like the report's, drawn from a run's log and its signal schema (PNG and SVG).
//! Text uses an embedded DejaVu Sans font, so no system font library is needed.
//!
//! Every figure has its title on top, its legend in a column to the right of the data (never
//! over it), and, for paths in the plane, one metre the same length on both axes. Desired
//! values and true parameter values are dashed, under the solid actual curves.

mod animate;
pub mod live;
pub mod mcap;
pub mod poses;
pub mod terrain;
pub mod view;

pub use animate::{animate, animate_runs, run_dirs};

use crate::log::{Axis, JointRole, Log, Schema, SignalKind};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Why a figure or an animation could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A file could not be read or written.
    #[error(transparent)]
    File(#[from] crate::log::FileError),
    /// The drawing library failed.
    #[error("{figure}: {reason}")]
    Draw {
        /// The figure or file being drawn.
        figure: String,
        /// The drawing library's message.
        reason: String,
    },
    /// A run folder could not be read.
    #[error(transparent)]
    Record(#[from] crate::simulation::RecordError),
    /// A run lacks what the figure needs.
    #[error("{dir}: {what}")]
    Unusable {
        /// The run folder.
        dir: String,
        /// What it lacks (a column, a run, collision shapes).
        what: String,
    },
    /// A setting is out of range.
    #[error("{0}")]
    Setting(String),
    /// A signal (Ctrl-C, SIGTERM) stopped the drawing; its temporary files were removed and
    /// the figures already finished kept.
    #[error(
        "{what} was interrupted by a signal (Ctrl-C or SIGTERM); nothing half-written was kept"
    )]
    Interrupted {
        /// What was being drawn (`the animation out/ch4/animation.gif`).
        what: String,
    },
}

/// [`PlotError::Interrupted`] if a signal asked the process to stop.
pub(crate) fn stop_if_interrupted(what: impl FnOnce() -> String) -> Result<(), PlotError> {
    if crate::simulation::interrupt::interrupted() {
        return Err(PlotError::Interrupted { what: what() });
    }
    Ok(())
}

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the embedded DejaVu Sans as plotters' "sans-serif" (once; every figure of
/// mobman calls it, and so must a program that draws with plotters itself).
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; registering it cannot fail for a valid TTF.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// How a curve is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line (actual values).
    Solid,
    /// A dashed line (desired or true values), drawn under the solid ones.
    Dashed,
}

/// One curve: a label and its (x, y) points.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend label (an empty label has no legend entry).
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
    /// Solid or dashed.
    pub stroke: Stroke,
    /// Colour index into the palette (`None`: the curve's position in the figure).
    pub colour: Option<usize>,
}

impl Series {
    /// A solid curve.
    pub fn solid(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.to_string(),
            points,
            stroke: Stroke::Solid,
            colour: None,
        }
    }

    /// The same curve dashed.
    pub fn dashed(mut self) -> Self {
        self.stroke = Stroke::Dashed;
        self
    }

    /// The same curve in palette colour `i`.
    pub fn coloured(mut self, i: usize) -> Self {
        self.colour = Some(i);
        self
    }
}

/// A figure: title, axis labels and curves.
#[derive(Clone, Debug, PartialEq)]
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
    /// Same scale on both axes, in pixels (for paths in the plane: a circle is round).
    pub equal_axes: bool,
    /// A logarithmic y axis (positive values only; the ticks are the values themselves).
    pub log_y: bool,
}

impl Figure {
    /// A figure of the curves that exist (`None`s dropped).
    pub fn new(
        name: &str,
        title: &str,
        axes: (&str, &str),
        series: Vec<Option<Series>>,
        equal_axes: bool,
    ) -> Self {
        Self {
            name: name.to_string(),
            title: title.to_string(),
            x_label: axes.0.to_string(),
            y_label: axes.1.to_string(),
            series: series.into_iter().flatten().collect(),
            equal_axes,
            log_y: false,
        }
    }
}

pub(crate) const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];

/// The palette colour of a plant: the same in every figure, GIF and sweep.
pub fn plant_colour(plant: crate::plant::PlantKind) -> usize {
    use crate::plant::PlantKind;
    match plant {
        PlantKind::Analytic => 0,
        PlantKind::Rapier => 2,
        PlantKind::Slip => 3,
    }
}

/// Palette colours for curves or tracks of `plants`: each plant's own when they are all known
/// and different, else their positions (two runs of one plant still differ).
pub fn plant_colours(plants: &[Option<crate::plant::PlantKind>]) -> Vec<usize> {
    let distinct = plants.iter().all(Option::is_some)
        && (1..plants.len()).all(|i| !plants[..i].contains(&plants[i]));
    if distinct {
        plants.iter().flatten().map(|&p| plant_colour(p)).collect()
    } else {
        (0..plants.len()).collect()
    }
}

const WIDTH: u32 = 1040;
const HEIGHT: u32 = 640;
const LEGEND_WIDTH: u32 = 230;
const MARGIN: u32 = 12;
const X_LABEL_AREA: u32 = 45;
const Y_LABEL_AREA: u32 = 75;

/// Data ranges of the curves, padded by 5 %; with `pixels` (the plot area's width and height),
/// widened so that one unit spans the same number of pixels on both axes.
fn bounds(series: &[Series], pixels: Option<(u32, u32)>) -> ((f64, f64), (f64, f64)) {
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
        let span = (r.1 - r.0).max(1e-9 * r.0.abs().max(r.1.abs())).max(1e-12);
        (r.0 - 0.05 * span, r.1 + 0.05 * span)
    };
    let (mut x, mut y) = (pad(x), pad(y));
    if let Some((w, h)) = pixels {
        let per_pixel = ((x.1 - x.0) / f64::from(w)).max((y.1 - y.0) / f64::from(h));
        let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
        let (hw, hh) = (
            0.5 * per_pixel * f64::from(w),
            0.5 * per_pixel * f64::from(h),
        );
        x = (cx - hw, cx + hw);
        y = (cy - hh, cy + hh);
    }
    (x, y)
}

/// A tick label: plotters' own, without the sign of a zero ("-0.0" is "0.0").
fn tick(value: &f64) -> String {
    use plotters::coord::ranged1d::ValueFormatter;
    let text = <plotters::coord::types::RangedCoordf64 as ValueFormatter<f64>>::format(value);
    let unsigned = text.trim_start_matches('-');
    if unsigned.chars().all(|c| c == '0' || c == '.') {
        unsigned.to_string()
    } else {
        text
    }
}

/// For each curve, the earlier solid curve it coincides with (same points to 1e-9 of the
/// figure's range), if any: it is drawn dashed and its legend says so, so that neither hides.
fn coinciding(series: &[Series]) -> Vec<Option<usize>> {
    let ((_, _), (y0, y1)) = bounds(series, None);
    let tolerance = 1e-9 * (y1 - y0).abs().max(1e-12);
    let same = |a: &Series, b: &Series| {
        a.points.len() == b.points.len()
            && a.points
                .iter()
                .zip(&b.points)
                .all(|(p, q)| p.0 == q.0 && (p.1 - q.1).abs() <= tolerance)
    };
    (0..series.len())
        .map(|i| {
            let s = &series[i];
            if s.stroke != Stroke::Solid || s.points.len() < 2 {
                return None;
            }
            (0..i).find(|&j| series[j].stroke == Stroke::Solid && same(&series[j], s))
        })
        .collect()
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    figure: &Figure,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    draw_panel(&root, figure, 20)?;
    root.present().map_err(|e| PlotError::Draw {
        figure: figure.name.clone(),
        reason: format!("{e:?}"),
    })
}

/// Draws `figure` (its title in `title_size` points, the legend on the right) into `area`.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    figure: &Figure,
    title_size: u32,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| PlotError::Draw {
        figure: figure.name.clone(),
        reason: format!("{e:?}"),
    };
    area.fill(&WHITE).map_err(err)?;
    let body = area
        .titled(&figure.title, ("sans-serif", title_size))
        .map_err(err)?;
    let (body_width, _) = body.dim_in_pixel();
    let (plot_area, legend_area) = body.split_horizontally(body_width.saturating_sub(LEGEND_WIDTH));
    let (w, h) = plot_area.dim_in_pixel();
    let pixels = (
        w.saturating_sub(2 * MARGIN + Y_LABEL_AREA).max(1),
        h.saturating_sub(2 * MARGIN + X_LABEL_AREA).max(1),
    );
    let ((x0, x1), (y0, y1)) = bounds(&figure.series, figure.equal_axes.then_some(pixels));
    let same_as = coinciding(&figure.series);
    let mut builder = ChartBuilder::on(&plot_area);
    builder
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    if figure.log_y {
        // Positive values only, padded by a factor.
        let (lo, hi) = positive_range(&figure.series);
        let chart = builder
            .build_cartesian_2d(x0..x1, (lo / 1.3..hi * 1.3).log_scale())
            .map_err(err)?;
        curves(chart, figure, &same_as, err)?;
    } else {
        let chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
        curves(chart, figure, &same_as, err)?;
    }
    let colour = |i: usize, s: &Series| COLORS[s.colour.unwrap_or(i) % COLORS.len()];
    // The legend, beside the data.
    let mut row = 0;
    for (i, s) in figure.series.iter().enumerate() {
        if s.label.is_empty() {
            continue;
        }
        let y = (MARGIN + 10 + 22 * row) as i32;
        let style = colour(i, s).stroke_width(2);
        let sample = vec![(8, y), (40, y)];
        let dashed = s.stroke == Stroke::Dashed || same_as[i].is_some();
        if dashed {
            legend_area.draw(&DashedPathElement::new(sample, 6, 4, style))
        } else {
            legend_area.draw(&PathElement::new(sample, style))
        }
        .map_err(err)?;
        let label = match same_as[i] {
            Some(j) => format!("{} (= {})", s.label, figure.series[j].label),
            None => s.label.clone(),
        };
        legend_area
            .draw(&Text::new(
                label,
                (48, y - 8),
                ("sans-serif", 14).into_font(),
            ))
            .map_err(err)?;
        row += 1;
    }
    Ok(())
}

/// Small multiples: `panels` in a grid of up to three columns under one `title`, as
/// `<dir>/<name>.png` and `.svg` (each drawn into a temporary file, then renamed); returns the
/// PNG path. One panel is drawn as [`save`] draws a figure.
pub fn save_panels(
    name: &str,
    title: &str,
    panels: &[Figure],
    dir: &Path,
) -> Result<PathBuf, PlotError> {
    if let [one] = panels {
        return save_drawing(one, name, (WIDTH, HEIGHT), dir);
    }
    let columns = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(columns);
    let size = (
        WIDTH * columns as u32 * 4 / 5,
        (HEIGHT * rows as u32 * 4 / 5) + 40,
    );
    let grid = Panels {
        title,
        panels,
        grid: (rows, columns),
    };
    save_drawing(&grid, name, size, dir)
}

/// Figures in a grid of `grid` (rows, columns) under one title.
struct Panels<'a> {
    title: &'a str,
    panels: &'a [Figure],
    grid: (usize, usize),
}

impl Drawing for Panels<'_> {
    fn draw_into<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| PlotError::Draw {
            figure: self.title.to_string(),
            reason: format!("{e:?}"),
        };
        root.fill(&WHITE).map_err(err)?;
        let body = root.titled(self.title, ("sans-serif", 22)).map_err(err)?;
        for (area, panel) in body.split_evenly(self.grid).iter().zip(self.panels) {
            draw_panel(area, panel, 16)?;
        }
        root.present().map_err(err)
    }
}

/// The smallest and largest positive y of the curves (1 and 10 if there is none).
fn positive_range(series: &[Series]) -> (f64, f64) {
    let (lo, hi) = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|y| *y > 0.0 && y.is_finite())
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), y| {
            (lo.min(y), hi.max(y))
        });
    if lo.is_finite() {
        (lo, hi.max(lo * 1.0001))
    } else {
        (1.0, 10.0)
    }
}

/// The grid, the axes and the curves of `figure` on `chart` (linear or logarithmic y): dashed
/// curves first so that solid ones lie on top, a curve that coincides with an earlier one
/// dashed over it, a curve of one point as a dot.
fn curves<DB, Y, E>(
    mut chart: ChartContext<'_, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
    figure: &Figure,
    same_as: &[Option<usize>],
    err: impl Fn(DrawingAreaErrorKind<DB::ErrorType>) -> E,
) -> Result<(), E>
where
    DB: DrawingBackend,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>
        + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let log_ticks = |v: &f64| {
        if figure.log_y {
            format!("{v}")
        } else {
            tick(v)
        }
    };
    chart
        .configure_mesh()
        .x_desc(&figure.x_label)
        .y_desc(&figure.y_label)
        .x_label_formatter(&tick)
        .y_label_formatter(&log_ticks)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(&err)?;
    let colour = |i: usize, s: &Series| COLORS[s.colour.unwrap_or(i) % COLORS.len()];
    for pass in 0..3 {
        for (i, s) in figure.series.iter().enumerate() {
            // Pass 0: dashed curves; 1: solid ones; 2: those that coincide with another.
            let this_pass = match (s.stroke, same_as[i]) {
                (Stroke::Dashed, _) => 0,
                (Stroke::Solid, None) => 1,
                (Stroke::Solid, Some(_)) => 2,
            };
            if this_pass != pass {
                continue;
            }
            let style = colour(i, s).stroke_width(2);
            let points = s
                .points
                .iter()
                .copied()
                .filter(|p| !figure.log_y || p.1 > 0.0);
            if s.points.len() == 1 {
                chart
                    .draw_series(points.map(|p| Circle::new(p, 4, style.filled())))
                    .map_err(&err)?;
                continue;
            }
            match pass {
                1 => chart.draw_series(LineSeries::new(points, style)),
                _ => chart.draw_series(DashedLineSeries::new(points, 8, 6, style)),
            }
            .map_err(&err)?;
        }
    }
    Ok(())
}

/// Draws a figure as `<dir>/<name>.png` and `<dir>/<name>.svg` (each drawn into a temporary
/// file, then renamed); returns the PNG path.
pub fn save(figure: &Figure, dir: &Path) -> Result<PathBuf, PlotError> {
    save_drawing(figure, &figure.name, (WIDTH, HEIGHT), dir)
}

/// Something drawn into any backend (a figure, small multiples of figures).
trait Drawing {
    fn draw_into<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static;
}

impl Drawing for Figure {
    fn draw_into<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        draw(root, self)
    }
}

/// Draws `drawing` of `size` pixels as `<dir>/<name>.png` and `<dir>/<name>.svg`, each into a
/// temporary file then renamed; returns the PNG path.
fn save_drawing(
    drawing: &impl Drawing,
    name: &str,
    size: (u32, u32),
    dir: &Path,
) -> Result<PathBuf, PlotError> {
    use crate::log::temporary_beside;
    register_font();
    let png = dir.join(format!("{name}.png"));
    let svg = dir.join(format!("{name}.svg"));
    let (png_tmp, svg_tmp) = (temporary_beside(&png), temporary_beside(&svg));
    drawing.draw_into(BitMapBackend::new(&png_tmp, size).into_drawing_area())?;
    drawing.draw_into(SVGBackend::new(&svg_tmp, size).into_drawing_area())?;
    for (tmp, path) in [(&png_tmp, &png), (&svg_tmp, &svg)] {
        std::fs::rename(tmp, path).map_err(|e| crate::log::FileError::new(path, e))?;
    }
    Ok(png)
}

/// The curve of column `y` (times `scale`) against column `x`, if the log has both.
pub fn series(log: &Log, x: &str, y: &str, label: &str, scale: f64) -> Option<Series> {
    let (xs, ys) = (log.column(x)?, log.column(y)?);
    Some(Series::solid(
        label,
        xs.into_iter()
            .zip(ys)
            .map(|(a, b)| (a, b * scale))
            .collect(),
    ))
}

/// The curve of the columns of kinds `x` and `y` (y times `scale`), if the schema has both.
pub fn series_of(
    log: &Log,
    schema: &Schema,
    x: &SignalKind,
    y: &SignalKind,
    label: &str,
    scale: f64,
) -> Option<Series> {
    let (i, j) = (schema.index_of(x)?, schema.index_of(y)?);
    Some(Series::solid(
        label,
        log.rows.iter().map(|r| (r[i], r[j] * scale)).collect(),
    ))
}

/// One curve against time per column whose kind satisfies `pick`, labelled by column name.
fn against_time(
    log: &Log,
    schema: &Schema,
    pick: impl Fn(&SignalKind) -> bool,
    scale: f64,
) -> Vec<Option<Series>> {
    signals_against_time(log, schema, |s| pick(&s.kind), scale)
}

/// As [`against_time`], only the signals in `unit` (an arm's angles apart from its prismatic
/// joints' lengths, its torques apart from their forces).
fn against_time_in(
    log: &Log,
    schema: &Schema,
    pick: impl Fn(&SignalKind) -> bool,
    unit: &str,
    scale: f64,
) -> Vec<Option<Series>> {
    signals_against_time(log, schema, |s| pick(&s.kind) && s.unit == unit, scale)
}

/// One curve against time per signal `keep` keeps, scaled by `scale`.
fn signals_against_time(
    log: &Log,
    schema: &Schema,
    keep: impl Fn(&crate::log::Signal) -> bool,
    scale: f64,
) -> Vec<Option<Series>> {
    let Some(t) = schema.index_of(&SignalKind::Time) else {
        return Vec::new();
    };
    schema
        .signals
        .iter()
        .enumerate()
        .filter(|(_, s)| keep(s))
        .map(|(i, s)| {
            Some(Series::solid(
                &s.name,
                log.rows.iter().map(|r| (r[t], r[i] * scale)).collect(),
            ))
        })
        .collect()
}

/// The parameter estimates against time, each with its nominal value dashed in its colour.
fn estimate_series(log: &Log, schema: &Schema) -> Vec<Option<Series>> {
    let Some(t) = schema.index_of(&SignalKind::Time) else {
        return Vec::new();
    };
    let (t0, t1) = match (log.rows.first(), log.rows.last()) {
        (Some(a), Some(b)) => (a[t], b[t]),
        _ => return Vec::new(),
    };
    let mut out = Vec::new();
    for (k, (i, s)) in schema
        .find(|k| matches!(k, SignalKind::Estimate { .. }))
        .enumerate()
    {
        let SignalKind::Estimate { index, nominal } = s.kind else {
            continue;
        };
        out.push(Some(
            Series::solid(
                &format!("â{index}"),
                log.rows.iter().map(|r| (r[t], r[i])).collect(),
            )
            .coloured(k),
        ));
        out.push(Some(
            Series::solid("", vec![(t0, nominal), (t1, nominal)])
                .dashed()
                .coloured(k),
        ));
    }
    if !out.is_empty() {
        out.push(Some(
            Series::solid("true a (dashed)", Vec::new())
                .dashed()
                .coloured(8),
        ));
    }
    out
}

/// The report's figure list for a run, from its log and schema; `title` names the scenario and
/// the plant (`ch4_sim1 (rapier plant, μ = 0.8)`).
pub fn report_figures(log: &Log, schema: &Schema, title: &str) -> Vec<Figure> {
    let mut figures = arm_figures(log, schema);
    figures.extend(platform_figures(log, schema));
    figures.extend(wheel_figures(log, schema));
    for f in &mut figures {
        f.title = format!("{title}: {}", f.title);
    }
    figures.retain(|f| f.series.iter().any(|s| !s.points.is_empty()));
    figures
}

/// Degrees per radian, for the angle figures.
const DEG: f64 = 180.0 / std::f64::consts::PI;

/// The end effector's tracking and error, and the wheels' and arm's torques and angles.
fn arm_figures(log: &Log, schema: &Schema) -> Vec<Figure> {
    use SignalKind as K;
    let time = K::Time;
    let ee = |axis| K::EndEffector { axis };
    let ee_des = |axis| K::EndEffectorDesired { axis };
    let role_is =
        |role: JointRole| move |k: &K| matches!(k, K::Coordinate { role: r } if *r == role);
    let torque_is =
        |role: JointRole| move |k: &K| matches!(k, K::Torque { role: r, .. } if *r == role);
    vec![
        Figure::new(
            "xy_tracking",
            "end effector in the horizontal plane",
            ("x [m]", "y [m]"),
            vec![
                series_of(
                    log,
                    schema,
                    &ee_des(Axis::X),
                    &ee_des(Axis::Y),
                    "desired",
                    1.0,
                )
                .map(Series::dashed),
                series_of(log, schema, &ee(Axis::X), &ee(Axis::Y), "actual", 1.0),
            ],
            true,
        ),
        Figure::new(
            "z_tracking",
            "end-effector height",
            ("t [s]", "z [m]"),
            vec![
                series_of(log, schema, &time, &ee_des(Axis::Z), "desired", 1.0).map(Series::dashed),
                series_of(log, schema, &time, &ee(Axis::Z), "actual", 1.0),
            ],
            false,
        ),
        Figure::new(
            "error",
            "end-effector error (actual − desired)",
            ("t [s]", "error [mm]"),
            Axis::ALL
                .iter()
                .map(|&axis| {
                    series_of(
                        log,
                        schema,
                        &time,
                        &K::EndEffectorError { axis },
                        axis.name(),
                        1e3,
                    )
                })
                .collect(),
            false,
        ),
        Figure::new(
            "wheel_torques",
            "wheel torques",
            ("t [s]", "torque [N m]"),
            against_time(log, schema, torque_is(JointRole::Wheel), 1.0),
            false,
        ),
        Figure::new(
            "joint_torques",
            "arm joint torques",
            ("t [s]", "torque [N m]"),
            against_time_in(log, schema, torque_is(JointRole::Arm), "N m", 1.0),
            false,
        ),
        Figure::new(
            "joint_forces",
            "arm prismatic joint forces",
            ("t [s]", "force [N]"),
            against_time_in(log, schema, torque_is(JointRole::Arm), "N", 1.0),
            false,
        ),
        Figure::new(
            "wheel_angles",
            "wheel angles",
            ("t [s]", "angle [deg]"),
            against_time(log, schema, role_is(JointRole::Wheel), DEG),
            false,
        ),
        Figure::new(
            "joint_angles",
            "arm joint angles",
            ("t [s]", "angle [deg]"),
            against_time_in(log, schema, role_is(JointRole::Arm), "rad", DEG),
            false,
        ),
        Figure::new(
            "joint_positions",
            "arm prismatic joint positions",
            ("t [s]", "position [m]"),
            against_time_in(log, schema, role_is(JointRole::Arm), "m", 1.0),
            false,
        ),
    ]
}

/// The platform's heading and path, with the set point and look-ahead point it steers by.
fn platform_figures(log: &Log, schema: &Schema) -> Vec<Figure> {
    use SignalKind as K;
    let base = |name: &str| {
        schema
            .find(|k| {
                matches!(
                    k,
                    K::Coordinate {
                        role: JointRole::Base
                    }
                )
            })
            .find(|(_, s)| s.name == name)
            .map(|(_, s)| s.kind.clone())
    };
    let (Some(x), Some(y), Some(yaw)) = (base("base_x"), base("base_y"), base("base_yaw")) else {
        return Vec::new();
    };
    let set_point = series_of(
        log,
        schema,
        &K::SetPoint { axis: Axis::X },
        &K::SetPoint { axis: Axis::Y },
        "set point",
        1.0,
    )
    .map(Series::dashed);
    let steered = series_of(
        log,
        schema,
        &K::SteeredPoint { axis: Axis::X },
        &K::SteeredPoint { axis: Axis::Y },
        "look-ahead point",
        1.0,
    );
    vec![
        Figure::new(
            "heading",
            "platform heading",
            ("t [s]", "heading [deg]"),
            vec![series_of(log, schema, &K::Time, &yaw, "base_yaw", DEG)],
            false,
        ),
        Figure::new(
            "platform_xy",
            "platform (root frame) path",
            ("x [m]", "y [m]"),
            vec![
                set_point,
                steered,
                series_of(log, schema, &x, &y, "platform", 1.0),
            ],
            true,
        ),
    ]
}

/// The wheels' slip, loads, slip ratios and angles, and the adaptive controller's estimates.
fn wheel_figures(log: &Log, schema: &Schema) -> Vec<Figure> {
    use SignalKind as K;
    vec![
        Figure::new(
            "wheel_slip",
            "contact-point slip velocity per wheel",
            ("t [s]", "slip [m/s]"),
            against_time(log, schema, |k| matches!(k, K::WheelSlip { .. }), 1.0),
            false,
        ),
        Figure::new(
            "wheel_loads",
            "normal load per wheel",
            ("t [s]", "load [N]"),
            against_time(log, schema, |k| matches!(k, K::WheelLoad { .. }), 1.0),
            false,
        ),
        Figure::new(
            "slip_ratio",
            "slip ratio κ per wheel",
            ("t [s]", "κ"),
            against_time(log, schema, |k| matches!(k, K::WheelSlipRatio { .. }), 1.0),
            false,
        ),
        Figure::new(
            "slip_angle",
            "slip angle α per wheel",
            ("t [s]", "α [deg]"),
            against_time(log, schema, |k| matches!(k, K::WheelSlipAngle { .. }), DEG),
            false,
        ),
        Figure::new(
            "estimates",
            "parameter estimates â",
            ("t [s]", "â [SI]"),
            estimate_series(log, schema),
            false,
        ),
    ]
}

/// Redraws every figure of a run folder from its `log.csv`, `signals.json` and `summary.json`.
///
/// A long log is read decimated to [`crate::safety::budget::MAX_FIGURE_POINTS`] rows (evenly
/// spaced, the first and last kept), so memory is bounded whatever the run's length.
pub fn plot_run(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let record = crate::simulation::RunRecord::read_decimated(
        dir,
        crate::safety::budget::MAX_FIGURE_POINTS,
    )?;
    draw_record(&record, true)
}

/// Draws every figure of a run into its folder: [`report_figures`] and, for a plant that
/// reported its ground reaction, [`stability_figures`].
///
/// Drawn whatever the signals (the figures of a run a signal stopped are part of what it keeps);
/// [`plot_run`], the `plot` command, stops between figures on a signal instead.
pub fn plot_record(record: &crate::simulation::RunRecord) -> Result<Vec<PathBuf>, PlotError> {
    draw_record(record, false)
}

fn draw_record(
    record: &crate::simulation::RunRecord,
    stop_on_signal: bool,
) -> Result<Vec<PathBuf>, PlotError> {
    let title = record.title();
    let mut figures = report_figures(&record.log, &record.schema, &title);
    let supports = record.description().ok().map(|d| {
        let model = crate::model::Model::new(&d);
        crate::stability::Supports::of(&d, &model)
    });
    let summary = &record.summary;
    let first_violation = summary
        .model_violations
        .iter()
        .chain(summary.failure.iter().filter(|f| f.is_model_violation()))
        .map(|f| f.time())
        .reduce(f64::min);
    figures.extend(stability_figures(
        &record.log,
        &record.schema,
        supports.as_ref(),
        first_violation,
        &title,
    ));
    if let (Some(terrain), Some(supports)) = (terrain::of_summary(summary), supports.as_ref()) {
        figures.extend(terrain_figures(&record.log, &terrain, supports, &title));
    }
    figures
        .iter()
        .map(|f| {
            if stop_on_signal {
                stop_if_interrupted(|| format!("drawing the figures of {}", record.dir.display()))?;
            }
            save(f, &record.dir)
        })
        .collect()
}

/// The ground under the supports of a run on a `[terrain]`: the μ of the friction map under
/// each support against time (which region it was on, and when), and the ground's height
/// under each (where it has obstacles or a heightfield). From the logged platform pose.
pub fn terrain_figures(
    log: &Log,
    terrain: &crate::terrain::Terrain,
    supports: &crate::stability::Supports,
    title: &str,
) -> Vec<Figure> {
    let columns = ["t", "base_x", "base_y", "base_yaw"].map(|c| log.column_index(c));
    let [Some(t), Some(x), Some(y), Some(yaw)] = columns else {
        return Vec::new();
    };
    let n = supports.names.len();
    let (mut mu, mut height) = (vec![Vec::new(); n], vec![Vec::new(); n]);
    let mut points = Vec::new();
    for row in &log.rows {
        supports.world_points_into([row[x], row[y], row[yaw]], &mut points);
        for (k, p) in points.iter().enumerate() {
            mu[k].push((row[t], terrain.mu_at(p.xy()).0));
            height[k].push((row[t], 1e3 * terrain.height_at(p.xy())));
        }
    }
    let curves = |values: Vec<Vec<(f64, f64)>>| {
        (supports.names.iter().zip(values))
            .map(|(name, points)| Some(Series::solid(name, points)))
            .collect()
    };
    let mut figures = Vec::new();
    if terrain.has_regions() {
        figures.push(Figure::new(
            "terrain_mu",
            &format!("{title}: the friction under each support"),
            ("t [s]", "μ of the ground under it"),
            curves(mu),
            false,
        ));
    }
    if terrain.config.has_geometry() {
        figures.push(Figure::new(
            "terrain_height",
            &format!("{title}: the ground's height under each support"),
            ("t [s]", "height above the plane [mm]"),
            curves(height),
            false,
        ));
    }
    figures
}

/// The tip-over figures of a run whose plant reported its ground reaction: the force-angle
/// margin against time (with the first model violation marked), and a top view of the centre
/// of pressure's path in the platform frame inside the support polygon (the supports of
/// `supports`, as the platform carries them).
pub fn stability_figures(
    log: &Log,
    schema: &Schema,
    supports: Option<&crate::stability::Supports>,
    first_violation: Option<f64>,
    title: &str,
) -> Vec<Figure> {
    use SignalKind as K;
    let (Some(t), Some(margin)) = (
        schema.index_of(&K::Time),
        schema.index_of(&K::StabilityMargin),
    ) else {
        return Vec::new();
    };
    // NaN: no reaction on that row (Rapier before its first step).
    let known = |x: f64, y: f64| x.is_finite() && y.is_finite();
    let curve: Vec<(f64, f64)> = log
        .rows
        .iter()
        .map(|r| (r[t], r[margin]))
        .filter(|&(a, b)| known(a, b))
        .collect();
    let (t0, t1) = (
        curve.first().map_or(0.0, |p| p.0),
        curve.last().map_or(0.0, |p| p.0),
    );
    let (low, high) = curve
        .iter()
        .fold((0.0_f64, 0.0_f64), |(l, h), p| (l.min(p.1), h.max(p.1)));
    let mut margin_series = vec![
        Some(Series::solid("force-angle margin β", curve)),
        Some(
            Series::solid("tips over (β = 0)", vec![(t0, 0.0), (t1, 0.0)])
                .dashed()
                .coloured(8),
        ),
    ];
    if let Some(at) = first_violation {
        margin_series.push(Some(
            Series::solid("first model violation", vec![(at, low), (at, high)])
                .dashed()
                .coloured(1),
        ));
    }
    let mut figures = vec![Figure::new(
        "stability_margin",
        &format!("{title}: tip-over stability (force-angle measure)"),
        ("t [s]", "β [N m]"),
        margin_series,
        false,
    )];
    let column = |name: &str| schema.index_of_name(name);
    let pressure = (
        schema.index_of(&K::CenterOfPressure { axis: Axis::X }),
        schema.index_of(&K::CenterOfPressure { axis: Axis::Y }),
        column("base_x"),
        column("base_y"),
        column("base_yaw"),
    );
    if let (Some(cx), Some(cy), Some(bx), Some(by), Some(yaw)) = pressure {
        let path: Vec<(f64, f64)> = log
            .rows
            .iter()
            .filter(|r| known(r[cx], r[cy]))
            .map(|r| {
                let (s, c) = r[yaw].sin_cos();
                let (dx, dy) = (r[cx] - r[bx], r[cy] - r[by]);
                (c * dx + s * dy, -s * dx + c * dy)
            })
            .collect();
        let mut series = vec![Some(Series::solid("centre of pressure", path))];
        if let Some(supports) = supports {
            let hull = crate::stability::convex_hull(&supports.points);
            if hull.len() >= 3 {
                let mut outline: Vec<(f64, f64)> = hull
                    .iter()
                    .map(|&k| (supports.points[k].x, supports.points[k].y))
                    .collect();
                outline.push(outline[0]);
                series.push(Some(Series::solid("support polygon", outline).dashed()));
            }
        }
        figures.push(Figure::new(
            "center_of_pressure",
            &format!("{title}: centre of pressure in the platform frame (top view)"),
            ("x [m]", "y [m]"),
            series,
            true,
        ));
    }
    figures
}

#[cfg(test)]
mod tests {
    use super::{coinciding, plant_colours, save, tick, Figure, Series};

    #[test]
    fn ticks_never_show_a_negative_zero() {
        assert!(!tick(&-0.0).starts_with('-'), "{}", tick(&-0.0));
        assert!(!tick(&-1e-17).starts_with('-'), "{}", tick(&-1e-17));
        assert!(tick(&-0.5).starts_with('-'));
        assert_eq!(tick(&0.25), "0.25");
    }

    #[test]
    fn each_plant_has_its_colour_and_two_runs_of_one_plant_differ() {
        use crate::plant::PlantKind::{Analytic, Rapier, Slip};
        assert_eq!(plant_colours(&[Some(Rapier), Some(Analytic)]), [2, 0]);
        assert_eq!(
            plant_colours(&[Some(Slip), Some(Analytic), Some(Rapier)]),
            [3, 0, 2]
        );
        assert_eq!(plant_colours(&[Some(Rapier), Some(Rapier)]), [0, 1]);
        assert_eq!(plant_colours(&[Some(Rapier), None]), [0, 1]);
    }

    #[test]
    fn coinciding_curves_are_found_and_a_log_figure_of_single_points_draws() {
        let a = Series::solid("left", vec![(0.0, 1.0), (1.0, 2.0)]);
        let b = Series::solid("right", vec![(0.0, 1.0), (1.0, 2.0)]);
        let c = Series::solid("other", vec![(0.0, 1.0), (1.0, 2.5)]);
        assert_eq!(coinciding(&[a.clone(), b, c]), [None, Some(0), None]);
        // A logarithmic y axis over four decades, one curve a single point.
        let dir = tempfile::tempdir().unwrap();
        let mut figure = Figure::new(
            "log",
            "a log axis",
            ("x", "y [mm]"),
            vec![
                Some(Series::solid("decades", vec![(0.0, 1e-2), (1.0, 1e2)])),
                Some(Series::solid("one point", vec![(0.5, 3.0)])),
                Some(a),
            ],
            false,
        );
        figure.log_y = true;
        let png = save(&figure, dir.path()).expect("draws");
        assert!(std::fs::metadata(png).unwrap().len() > 1000);
    }
}
