//! `mobman animate`: an animated GIF of a run, a top view and a side view of the robot drawn
//! from its URDF collision shapes (boxes, cylinders, spheres and capsules as their projected
//! outlines; meshes by their vertices, unreadable meshes as a cross at their origin), the desired path
//! dashed and the end effector's path so far, and each wheel's contact slip as an arrow. A
//! multi-plant folder (`DIR/analytic`, `DIR/slip`, `DIR/rapier`) overlays the plants in
//! distinct colours.

use super::PlotError;
use super::{register_font, COLORS};
use crate::description::Shape;
use crate::log::FileError;
use crate::log::{Log, SignalKind};
use crate::model::{Data, Model};
use crate::simulation::RunRecord;
use crate::spatial::Placement;
use nalgebra::{DVector, Vector3};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// One run to draw: its log, the robot's model and shapes, and its label.
struct Track {
    label: String,
    /// The plant it ran on, if known (its colour).
    plant: Option<crate::plant::PlantKind>,
    log: Log,
    model: Model,
    /// Each collision shape: the body frame it is fixed to and its pose in that body's frame.
    shapes: Vec<(usize, Placement, Shape)>,
    /// The robot's pose at each row (the platform's full pose where the plant logs it).
    poses: super::poses::RunPoses,
    time: usize,
    ee: Option<[usize; 3]>,
    desired: Option<[usize; 3]>,
    /// Per wheel: its coordinate (for the contact point) and the slip columns.
    slips: Vec<(usize, usize, usize)>,
    /// The support polygon's corners in the platform frame (counter-clockwise; empty without a
    /// polygon), and the columns of the centre of pressure and of the platform's roll and pitch.
    polygon: Vec<nalgebra::Vector2<f64>>,
    pressure: Option<[usize; 2]>,
    /// The first model violation: its time and kind.
    event: Option<(f64, String)>,
    /// The ground of the run's `[terrain]` (none: the plane).
    terrain: Option<crate::terrain::Terrain>,
}

/// The longest slip arrow, as a fraction of the top view's larger extent: the arrows are scaled
/// to the run's largest slip so that they can be seen, with their scale written in the view.
const SLIP_ARROW_FRACTION: f64 = 0.15;
/// Rows of a log read for an animation, at most (a longer log is read decimated, evenly spaced:
/// a frame shows the row at or before its time, and 50 000 rows are 16 per frame at the most
/// frames an animation has).
const ANIMATION_ROWS: usize = 50_000;
use crate::safety::budget::MAX_FRAMES;

impl Track {
    fn load(dir: &Path) -> Result<Self, PlotError> {
        let record = RunRecord::read_decimated(dir, ANIMATION_ROWS)?;
        let description = record.description()?;
        let d = &description;
        let model = Model::new(d);
        let (log, schema) = (&record.log, &record.schema);
        let mut shapes = Vec::new();
        for link in &d.links {
            let Some(frame) = model.frame_index(&link.name) else {
                continue;
            };
            let f = &model.frames[frame];
            for c in &link.collisions {
                shapes.push((f.body, f.placement.compose(&c.origin), c.shape.clone()));
            }
        }
        let column = |name: &str| {
            log.column_index(name).ok_or_else(|| PlotError::Unusable {
                dir: dir.display().to_string(),
                what: format!("the log has no column '{name}'"),
            })
        };
        let poses =
            super::poses::RunPoses::new(&model, log, schema).map_err(|e| PlotError::Unusable {
                dir: dir.display().to_string(),
                what: e.to_string(),
            })?;
        let axes = |kind: fn(crate::log::Axis) -> SignalKind| {
            let idx: Vec<usize> = crate::log::Axis::ALL
                .iter()
                .filter_map(|&a| schema.index_of(&kind(a)))
                .collect();
            <[usize; 3]>::try_from(idx).ok()
        };
        let slips = super::poses::wheel_slip_columns(&model, schema);
        let supports = crate::stability::Supports::of(d, &model);
        let polygon = crate::stability::convex_hull(&supports.points)
            .into_iter()
            .map(|k| supports.points[k])
            .collect::<Vec<_>>();
        let pair =
            |a: SignalKind, b: SignalKind| Some([schema.index_of(&a)?, schema.index_of(&b)?]);
        let summary = &record.summary;
        let event = summary
            .model_violations
            .iter()
            .chain(summary.failure.iter().filter(|f| f.is_model_violation()))
            .min_by(|a, b| a.time().total_cmp(&b.time()))
            .map(|f| (f.time(), f.kind().name().replace('_', " ")));
        Ok(Self {
            polygon: if polygon.len() >= 3 {
                polygon
            } else {
                Vec::new()
            },
            pressure: pair(
                SignalKind::CenterOfPressure {
                    axis: crate::log::Axis::X,
                },
                SignalKind::CenterOfPressure {
                    axis: crate::log::Axis::Y,
                },
            ),
            event,
            terrain: super::terrain::of_summary(&record.summary),
            label: record.plant_label().to_string(),
            plant: record.plant(),
            time: column("t")?,
            ee: axes(|axis| SignalKind::EndEffector { axis }),
            desired: axes(|axis| SignalKind::EndEffectorDesired { axis }),
            slips,
            poses,
            shapes,
            model,
            log: record.log.clone(),
        })
    }

    fn q(&self, row: usize) -> DVector<f64> {
        self.poses.q(&self.log, row)
    }

    /// The row at or before time `t`.
    fn row_at(&self, t: f64) -> usize {
        self.log
            .rows
            .partition_point(|r| r[self.time] <= t + 1e-9)
            .saturating_sub(1)
    }
}

/// Points on the surface of a shape at `pose` (world), enough for its projected outline
/// ([`Shape::surface_points`]); a mesh that could not be read is a cross at its origin.
fn outline_points(shape: &Shape, pose: &Placement) -> Vec<Vector3<f64>> {
    let mut local = shape.surface_points();
    if local.is_empty() {
        let c = 0.02;
        for p in [[c, 0.0, 0.0], [-c, 0.0, 0.0], [0.0, c, 0.0], [0.0, -c, 0.0]] {
            local.push(Vector3::from(p));
        }
    }
    local.iter().map(|p| pose.transform_point(p)).collect()
}

/// The convex hull of 2-D points (monotone chain), counter-clockwise.
fn hull(mut points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut lower: Vec<(f64, f64)> = Vec::new();
    for &p in &points {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0.0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<(f64, f64)> = Vec::new();
    for &p in points.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0.0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// The run folders of `dir`: itself if it holds a run, else its subfolders that do.
/// The run folders of `dir`: itself if it holds a run, else its subfolders that do (a
/// multi-plant run), sorted.
pub fn run_dirs(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let has_log = |d: &Path| d.join("log.csv").exists() || d.join("log.parquet").exists();
    if has_log(dir) {
        return Ok(vec![dir.to_path_buf()]);
    }
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| FileError::new(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| has_log(p) && p.join("summary.json").exists())
        .collect();
    dirs.sort();
    if dirs.is_empty() {
        return Err(PlotError::Unusable {
            dir: dir.display().to_string(),
            what: "no run here (no log.csv, and no subfolder with one)".into(),
        });
    }
    Ok(dirs)
}

/// Writes the animation of the run (or runs) in `dir` to `out` (a GIF) at `fps` frames per
/// simulated second; returns the number of frames.
pub fn animate(dir: &Path, out: &Path, fps: f64) -> Result<usize, PlotError> {
    animate_runs(&run_dirs(dir)?, out, fps)
}

/// [`animate`] of the given run folders, overlaid in their order's colours.
pub fn animate_runs(dirs: &[PathBuf], out: &Path, fps: f64) -> Result<usize, PlotError> {
    if !(fps > 0.0 && fps.is_finite() && fps <= 100.0) {
        return Err(PlotError::Setting(format!(
            "fps = {fps}: give 1 to 100 frames per second"
        )));
    }
    let tracks = dirs
        .iter()
        .map(|d| Track::load(d))
        .collect::<Result<Vec<_>, _>>()?;
    let dir = dirs.first().map_or(Path::new("."), PathBuf::as_path);
    let duration = tracks
        .iter()
        .filter_map(|t| t.log.rows.last().map(|r| r[t.time]))
        .fold(0.0, f64::max);
    // At `fps` a simulated second, and at most MAX_FRAMES in all: a longer run is sampled at
    // even times over its length (it plays faster than real time).
    let wanted = (duration * fps).floor() + 1.0;
    let frames = if wanted > MAX_FRAMES as f64 {
        MAX_FRAMES
    } else {
        wanted as usize
    };
    let frame_time = if wanted > MAX_FRAMES as f64 {
        duration / (MAX_FRAMES - 1) as f64
    } else {
        1.0 / fps
    };
    register_font();
    let mut data: Vec<Data> = tracks.iter().map(|t| Data::new(&t.model)).collect();
    let (lo, hi) = extents(&tracks, &mut data, dir)?;
    // Slip arrows: the run's largest slip speed drawn as a set fraction of the view.
    let largest_slip = tracks
        .iter()
        .flat_map(|t| {
            t.slips.iter().flat_map(move |&(_, long, lat)| {
                t.log.rows.iter().map(move |r| r[long].hypot(r[lat]))
            })
        })
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let view = (hi.x - lo.x).max(hi.y - lo.y);
    let slip_scale = if largest_slip > 0.0 {
        SLIP_ARROW_FRACTION * view / largest_slip
    } else {
        0.0
    };
    let (width, height) = (1000u32, 520u32);
    // Removed on any error or interruption below.
    let (tmp, file) = crate::log::TemporaryFile::beside(out)?;
    let mut encoder = gif::Encoder::new(
        std::io::BufWriter::new(file),
        width as u16,
        height as u16,
        &palette(),
    )
    .map_err(|e| FileError::new(out, e))?;
    encoder
        .set_repeat(gif::Repeat::Infinite)
        .map_err(|e| FileError::new(out, e))?;
    let delay = (100.0 / fps).round().max(1.0) as u16;
    let mut buffer = vec![0u8; (width * height * 3) as usize];
    for frame in 0..frames {
        super::stop_if_interrupted(|| format!("the animation {}", out.display()))?;
        let t = frame as f64 * frame_time;
        draw_frame(
            &mut buffer,
            (width, height),
            &tracks,
            &mut data,
            (lo, hi),
            t,
            slip_scale,
        )
        .map_err(|e| FileError::new(out, e))?;
        let indexed: Vec<u8> = buffer.chunks_exact(3).map(palette_index).collect();
        let mut f = gif::Frame::from_indexed_pixels(width as u16, height as u16, &indexed, None);
        f.delay = delay;
        encoder
            .write_frame(&f)
            .map_err(|e| FileError::new(out, e))?;
    }
    drop(encoder);
    tmp.keep(out)?;
    Ok(frames)
}

/// The views' extents: every shape point at 200 instants of the run and at its last row, and
/// the actual and desired end-effector paths at every row, padded: nothing leaves the frame.
fn extents(
    tracks: &[Track],
    data: &mut [Data],
    dir: &Path,
) -> Result<(Vector3<f64>, Vector3<f64>), PlotError> {
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for (t, d) in tracks.iter().zip(data.iter_mut()) {
        let n = t.log.rows.len();
        let sampled = (0..n).step_by((n / 200).max(1)).chain(n.checked_sub(1));
        for row in sampled {
            t.poses.at(&t.model, d, &t.log, row);
            for (body, pose, shape) in &t.shapes {
                for p in outline_points(shape, &d.world[*body].compose(pose)) {
                    lo = lo.inf(&p);
                    hi = hi.sup(&p);
                }
            }
        }
        for columns in [t.ee, t.desired].into_iter().flatten() {
            for row in &t.log.rows {
                let p = Vector3::new(row[columns[0]], row[columns[1]], row[columns[2]]);
                if p.iter().all(|c| c.is_finite()) {
                    lo = lo.inf(&p);
                    hi = hi.sup(&p);
                }
            }
        }
    }
    if !lo.x.is_finite() {
        return Err(PlotError::Unusable {
            dir: dir.display().to_string(),
            what: "the robot has no collision shapes to draw".into(),
        });
    }
    let pad = 0.1 * (hi - lo).max() + 0.05;
    Ok((lo - Vector3::repeat(pad), hi + Vector3::repeat(pad)))
}

/// A slip speed with a unit that keeps it readable (`0.12 mm/s`, `3.4 cm/s`, `0.21 m/s`).
fn speed_text(v: f64) -> String {
    if v >= 0.1 {
        format!("{v:.2} m/s")
    } else if v >= 1e-3 {
        format!("{:.2} mm/s", v * 1e3)
    } else {
        format!("{:.3} mm/s", v * 1e3)
    }
}

/// The GIF's fixed palette: a 6 × 6 × 6 colour cube and 40 greys.
fn palette() -> Vec<u8> {
    let mut p = Vec::with_capacity(768);
    for r in 0..6u8 {
        for g in 0..6u8 {
            for b in 0..6u8 {
                p.extend([r * 51, g * 51, b * 51]);
            }
        }
    }
    for k in 0..40u32 {
        let v = (k * 255 / 39) as u8;
        p.extend([v, v, v]);
    }
    p
}

/// The palette entry nearest to an RGB pixel (greys to the grey ramp).
fn palette_index(rgb: &[u8]) -> u8 {
    let (r, g, b) = (rgb[0], rgb[1], rgb[2]);
    if r.abs_diff(g) < 8 && g.abs_diff(b) < 8 {
        let v = (u32::from(r) + u32::from(g) + u32::from(b)) / 3;
        return 216 + ((v * 39 + 127) / 255) as u8;
    }
    let q = |c: u8| (u32::from(c) + 25) / 51;
    (q(r) * 36 + q(g) * 6 + q(b)) as u8
}

/// Draws the frame at time `t` into an RGB buffer.
fn draw_frame(
    buffer: &mut [u8],
    (width, height): (u32, u32),
    tracks: &[Track],
    data: &mut [Data],
    bounds: (Vector3<f64>, Vector3<f64>),
    t: f64,
    slip_scale: f64,
) -> Result<(), String> {
    // One colour per plant, as in every figure.
    let plants: Vec<_> = tracks.iter().map(|t| t.plant).collect();
    let colours: Vec<RGBColor> = super::plant_colours(&plants)
        .iter()
        .map(|&c| COLORS[c % COLORS.len()])
        .collect();
    // The drawing library's message; the caller names the file.
    let root = BitMapBackend::with_buffer(buffer, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(drawn)?;
    let title = format!(
        "{} at t = {t:.2} s",
        tracks
            .iter()
            .map(|t| t.label.clone())
            .collect::<Vec<_>>()
            .join(" | ")
    );
    let body = root.titled(&title, ("sans-serif", 18)).map_err(drawn)?;
    let (top, side) = body.split_horizontally(width / 2);
    let frame = Frame {
        tracks,
        terrain: tracks.first().and_then(|t| t.terrain.as_ref()),
        colours: &colours,
        bounds,
        t,
        slip_scale,
    };
    frame.draw_view(View::Top, &top, data)?;
    frame.draw_view(View::Side, &side, data)?;
    root.present().map_err(drawn)
}

/// A convex outline filled with `fill` and drawn round with `stroke`.
fn draw_outlined(
    chart: &mut Chart<'_, '_>,
    outline: Vec<(f64, f64)>,
    fill: ShapeStyle,
    stroke: ShapeStyle,
) -> Result<(), String> {
    let mut closed = outline.clone();
    chart
        .draw_series(std::iter::once(Polygon::new(outline, fill)))
        .map_err(drawn)?;
    if let Some(&first) = closed.first() {
        closed.push(first);
    }
    chart
        .draw_series(std::iter::once(PathElement::new(closed, stroke)))
        .map_err(drawn)?;
    Ok(())
}

/// The drawing library's error as the message the caller puts after the file's name.
fn drawn<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    format!("{e:?}")
}

/// The two views of a frame: from above (x, y) and from the side (x, z).
#[derive(Clone, Copy, PartialEq)]
enum View {
    Top,
    Side,
}

impl View {
    /// The world axes drawn across and up.
    fn axes(self) -> (usize, usize) {
        match self {
            View::Top => (0, 1),
            View::Side => (0, 2),
        }
    }
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;
type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// What every view of one frame draws: the tracks in their colours, the bounds of the scene,
/// the time and the scale of the slip arrows (m per m/s; 0: none).
struct Frame<'a> {
    tracks: &'a [Track],
    terrain: Option<&'a crate::terrain::Terrain>,
    colours: &'a [RGBColor],
    bounds: (Vector3<f64>, Vector3<f64>),
    t: f64,
    slip_scale: f64,
}

impl Frame<'_> {
    /// One view: its chart at one scale on both axes, its furniture (the slip arrows' scale
    /// bar, the ground line), then every track.
    fn draw_view(&self, view: View, area: &Area<'_>, data: &mut [Data]) -> Result<(), String> {
        let (lo, hi) = self.bounds;
        let (ax, ay) = view.axes();
        let (w, h) = area.dim_in_pixel();
        let (pw, ph) = (
            f64::from(w.saturating_sub(70)),
            f64::from(h.saturating_sub(60)),
        );
        let per_pixel = ((hi[ax] - lo[ax]) / pw).max((hi[ay] - lo[ay]) / ph);
        let (cx, cy) = (0.5 * (lo[ax] + hi[ax]), 0.5 * (lo[ay] + hi[ay]));
        let (hx, hy) = (0.5 * per_pixel * pw, 0.5 * per_pixel * ph);
        let caption = match view {
            View::Top => "top view (x, y)",
            View::Side => "side view (x, z)",
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 14))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(45)
            .build_cartesian_2d(cx - hx..cx + hx, cy - hy..cy + hy)
            .map_err(drawn)?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_desc("x [m]")
            .y_desc(if view == View::Top { "y [m]" } else { "z [m]" })
            .x_label_formatter(&super::tick)
            .y_label_formatter(&super::tick)
            .label_style(("sans-serif", 11))
            .draw()
            .map_err(drawn)?;
        if view == View::Top && self.slip_scale > 0.0 {
            // The arrows' scale: a bar of a tenth of the view and the slip speed it stands for.
            let bar = 0.1 * (hi[0] - lo[0]);
            let (x, y) = (cx - hx + 0.05 * hx, cy - hy + 0.08 * hy);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x, y), (x + bar, y)],
                    RED.stroke_width(3),
                )))
                .map_err(drawn)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("slip {}", speed_text(bar / self.slip_scale)),
                    (x + 1.1 * bar, y + 0.03 * hy),
                    ("sans-serif", 12).into_font(),
                )))
                .map_err(drawn)?;
        }
        if view == View::Side {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(cx - hx, 0.0), (cx + hx, 0.0)],
                    BLACK.stroke_width(1),
                )))
                .map_err(drawn)?;
        }
        if let Some(terrain) = self.terrain {
            self.draw_terrain(
                view,
                &mut chart,
                terrain,
                (cx - hx, cx + hx),
                (cy - hy, cy + hy),
            )?;
        }
        for (k, (track, d)) in self.tracks.iter().zip(data.iter_mut()).enumerate() {
            self.draw_track(view, area, &mut chart, k, track, d)?;
        }
        Ok(())
    }

    /// The terrain under the tracks: from above its friction regions (coloured by μ, named),
    /// its obstacles' footprints and its heightfield's raised cells (darker the higher); from
    /// the side its obstacles' profiles.
    fn draw_terrain(
        &self,
        view: View,
        chart: &mut Chart<'_, '_>,
        terrain: &crate::terrain::Terrain,
        xs: (f64, f64),
        ys: (f64, f64),
    ) -> Result<(), String> {
        let (ax, ay) = view.axes();
        let grey = RGBColor(150, 140, 120);
        if view == View::Top {
            let (lo, hi) = (
                nalgebra::Vector2::new(xs.0, ys.0),
                nalgebra::Vector2::new(xs.1, ys.1),
            );
            for (i, r) in terrain.config.regions.iter().enumerate() {
                let points: Vec<(f64, f64)> = super::terrain::region_polygon(r, lo, hi)
                    .into_iter()
                    .map(|[x, y]| (x.clamp(xs.0, xs.1), y.clamp(ys.0, ys.1)))
                    .collect();
                let Some(&first) = points.first() else {
                    continue;
                };
                let colour = super::terrain::mu_colour(r.mu);
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        points.clone(),
                        colour.mix(0.3).filled(),
                    )))
                    .map_err(drawn)?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{}: μ = {}", r.label(i), r.mu),
                        first,
                        ("sans-serif", 11).into_font().color(&colour),
                    )))
                    .map_err(drawn)?;
            }
            if let Some(g) = &terrain.grid {
                // At most 100 cells a side, each its highest sample's shade.
                let (width, depth) = g.extent();
                let step = g.rows.max(g.cols).div_ceil(100).max(1);
                let top = g.max_height().max(1e-9);
                let (x0, y0) = (g.center.x - 0.5 * width, g.center.y + 0.5 * depth);
                let mut cells = Vec::new();
                for i in (0..g.rows - 1).step_by(step) {
                    for j in (0..g.cols - 1).step_by(step) {
                        let h = g.at(i, j);
                        if h > terrain.plane_tolerance() {
                            let shade = (230.0 - 120.0 * h / top) as u8;
                            let (x, y) = (x0 + j as f64 * g.cell, y0 - i as f64 * g.cell);
                            let d = step as f64 * g.cell;
                            cells.push(Rectangle::new(
                                [(x, y), (x + d, y - d)],
                                RGBColor(shade, shade, shade).filled(),
                            ));
                        }
                    }
                }
                chart.draw_series(cells).map_err(drawn)?;
            }
        }
        for o in &terrain.config.obstacles {
            let points: Vec<(f64, f64)> = o.vertices().iter().map(|p| (p[ax], p[ay])).collect();
            draw_outlined(
                chart,
                hull(points),
                grey.mix(0.6).filled(),
                grey.stroke_width(1),
            )?;
        }
        Ok(())
    }

    /// Track `k` in a view: its label, the arm as a stick figure, the outlines of its
    /// shapes, the end effector's path (and the reference under the first), and from above
    /// its support polygon, centre of pressure, event and slip arrows.
    fn draw_track(
        &self,
        view: View,
        area: &Area<'_>,
        chart: &mut Chart<'_, '_>,
        k: usize,
        track: &Track,
        d: &mut Data,
    ) -> Result<(), String> {
        let (ax, ay) = view.axes();
        let colour = self.colours[k];
        let row = track.row_at(self.t);
        // The platform's full pose where the plant logs it (`poses`).
        track.poses.at(&track.model, d, &track.log, row);
        if view == View::Top {
            area.draw(&Text::new(
                track.label.clone(),
                (60, 30 + 18 * k as i32),
                ("sans-serif", 14).into_font().color(&colour),
            ))
            .map_err(drawn)?;
        }
        // The arm as a stick figure: joint origins to the end effector.
        let stick: Vec<(f64, f64)> = super::poses::stick_points(&track.model, &d.world)
            .iter()
            .map(|p| (p[ax], p[ay]))
            .collect();
        chart
            .draw_series(std::iter::once(PathElement::new(
                stick.clone(),
                colour.stroke_width(3),
            )))
            .map_err(drawn)?;
        chart
            .draw_series(stick.iter().map(|&p| Circle::new(p, 3, colour.filled())))
            .map_err(drawn)?;
        for (b, pose, shape) in &track.shapes {
            let pts: Vec<(f64, f64)> = outline_points(shape, &d.world[*b].compose(pose))
                .iter()
                .map(|p| (p[ax], p[ay]))
                .collect();
            draw_outlined(
                chart,
                hull(pts),
                colour.mix(0.15).filled(),
                colour.stroke_width(1),
            )?;
        }
        let path = |cols: &Option<[usize; 3]>, upto: usize| -> Vec<(f64, f64)> {
            cols.map_or_else(Vec::new, |c| {
                track.log.rows[..=upto]
                    .iter()
                    .step_by(5)
                    .map(|r| (r[c[ax]], r[c[ay]]))
                    .collect()
            })
        };
        if k == 0 {
            let last = track.log.rows.len() - 1;
            chart
                .draw_series(DashedLineSeries::new(
                    path(&track.desired, last),
                    6,
                    5,
                    BLACK.mix(0.6).stroke_width(1),
                ))
                .map_err(drawn)?;
        }
        chart
            .draw_series(LineSeries::new(
                path(&track.ee, row),
                colour.stroke_width(2),
            ))
            .map_err(drawn)?;
        if view == View::Top {
            self.draw_support(chart, track, row, colour)?;
            if let Some((at, kind)) = track.event.as_ref().filter(|(at, _)| self.t >= *at) {
                let (_, h) = area.dim_in_pixel();
                area.draw(&Text::new(
                    format!("{}: {kind} at t = {at:.3} s", track.label),
                    (60, h as i32 - 60 - 18 * k as i32),
                    ("sans-serif", 15).into_font().color(&RED),
                ))
                .map_err(drawn)?;
            }
            self.draw_slips(chart, track, d, row)?;
        }
        Ok(())
    }

    /// From above: the support polygon under the platform and the centre of pressure in it.
    fn draw_support(
        &self,
        chart: &mut Chart<'_, '_>,
        track: &Track,
        row: usize,
        colour: RGBColor,
    ) -> Result<(), String> {
        if track.polygon.is_empty() {
            return Ok(());
        }
        let q = track.q(row);
        let (s, c) = q[crate::model::PLATFORM_BODY].sin_cos();
        let mut corners: Vec<(f64, f64)> = track
            .polygon
            .iter()
            .map(|p| (q[0] + c * p.x - s * p.y, q[1] + s * p.x + c * p.y))
            .collect();
        corners.push(corners[0]);
        chart
            .draw_series(DashedLineSeries::new(
                corners,
                4,
                3,
                colour.mix(0.8).stroke_width(1),
            ))
            .map_err(drawn)?;
        if let Some([px, py]) = track.pressure {
            let p = (track.log.rows[row][px], track.log.rows[row][py]);
            if p.0.is_finite() && p.1.is_finite() {
                chart
                    .draw_series(std::iter::once(Cross::new(p, 6, colour.stroke_width(2))))
                    .map_err(drawn)?;
            }
        }
        Ok(())
    }

    /// From above: each wheel's slip velocity as an arrow from its centre.
    fn draw_slips(
        &self,
        chart: &mut Chart<'_, '_>,
        track: &Track,
        d: &Data,
        row: usize,
    ) -> Result<(), String> {
        for &(coordinate, long, lat) in &track.slips {
            let Some(w) = track
                .model
                .wheels
                .iter()
                .find(|w| w.coordinate == coordinate)
            else {
                continue;
            };
            let root_pose = d.world[crate::model::PLATFORM_BODY];
            let c = root_pose.transform_point(&w.center);
            let forward = root_pose.rotation * track.model.axle_direction.cross(&Vector3::z());
            let axle = root_pose.rotation * track.model.axle_direction;
            let r = &track.log.rows[row];
            let v = forward * r[long] + axle * r[lat];
            let tip = c + v * self.slip_scale;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(c.x, c.y), (tip.x, tip.y)],
                    RED.stroke_width(3),
                )))
                .map_err(drawn)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn a_read_mesh_is_outlined_by_its_vertices() {
        let square = vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(1.0, 1.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.5, 0.5, 0.0),
        ];
        let mesh = Shape::Mesh {
            filename: "square.stl".into(),
            scale: Vector3::repeat(1.0),
            points: Ok(Arc::new(square)),
            triangles: Default::default(),
        };
        let pose = Placement::from_translation(Vector3::new(2.0, 0.0, 0.0));
        let points = outline_points(&mesh, &pose);
        let outline = hull(points.iter().map(|p| (p.x, p.y)).collect());
        assert_eq!(outline.len(), 4, "the inner vertex is not on the outline");
        assert!(outline.contains(&(3.0, 1.0)));
        let unread = Shape::Mesh {
            filename: "missing.dae".into(),
            scale: Vector3::repeat(1.0),
            points: Err("not read".into()),
            triangles: Default::default(),
        };
        assert_eq!(outline_points(&unread, &pose).len(), 4, "a cross");
    }
}
