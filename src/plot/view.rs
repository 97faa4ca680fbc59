//! `mobman view`: a run in 3D, one self-contained HTML file that opens offline in any browser.
//!
//! The page embeds three.js (the npm package `three`, MIT, vendored in `assets/three/` with its
//! version and checksums; `scripts/vendor_three.sh` refreshes it), the robot's visual geometry
//! (primitives, and meshes as triangles; the collision geometry as a toggle) and, per plant, the
//! pose of every body at every frame from [`super::poses`], the function the GIF draws with too:
//! the platform's full pose (roll, pitch and height where the plant logs them). It also draws the
//! floor's grid, the support polygon, the desired (dashed) and actual end-effector paths, the
//! contact slip as arrows, and each plant in its fixed colour (several plants ghosted over each
//! other, or side by side), with a timeline, play/pause, speed, a time readout, camera orbit and
//! follow.
//!
//! **Size**: frames are resampled to at most [`MAX_FPS`] per simulated second (the row at or
//! before each frame's time), poses stored as `f32` (position and unit quaternion, 28 bytes a
//! body a frame) in base64, a mesh shared by several plants stored once, and a mesh above
//! [`MESH_VERTEX_BUDGET`] vertices decimated by vertex clustering (Rossignac and Borrel, 1993:
//! the vertices of each cell of a grid merged into their mean, collapsed triangles dropped).
//! In total, whatever the run's length or the meshes' size: at most
//! [`crate::safety::budget::MAX_FRAMES`] frames over all the runs a page draws (a longer run is
//! sampled at even times over its length), and at most
//! [`crate::safety::budget::MAX_PAGE_TRIANGLES`] triangles over all its meshes (each mesh at
//! most [`MESH_TRIANGLE_BUDGET`], and no more than what the meshes before it left). A long log is
//! read decimated to [`VIEW_ROWS`] rows.
//!
//! **Safety**: the scene's JSON escapes every `<` (as `\u003c`), so no name in it can end or
//! comment out the script element that carries it.

use super::poses::RunPoses;
use super::{run_dirs, PlotError, COLORS};
use crate::description::{Description, Shape};
use crate::log::{Axis, FileError, SignalKind};
use crate::model::{Data, Model};
use crate::simulation::RunRecord;
use crate::spatial::Placement;
use base64::Engine;
use nalgebra::{UnitQuaternion, Vector3};
use serde_json::{json, Value};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Most frames per simulated second.
pub const MAX_FPS: f64 = 60.0;
/// Most vertices of one mesh in the page; a mesh with more is decimated.
pub const MESH_VERTEX_BUDGET: usize = 20_000;
/// Most triangles of one mesh in the page; a mesh with more is decimated.
pub const MESH_TRIANGLE_BUDGET: usize = 40_000;
/// Rows of a log read for a page, at most (a longer log is read decimated, evenly spaced).
pub const VIEW_ROWS: usize = 50_000;
/// The longest slip arrow as a fraction of the scene's horizontal extent.
const SLIP_ARROW_FRACTION: f64 = 0.15;

const THREE_MODULE: &str = include_str!("../../assets/three/three.module.js");
const THREE_CORE: &str = include_str!("../../assets/three/three.core.js");
const THREE_VERSION: &str = include_str!("../../assets/three/VERSION");
const PAGE: &str = include_str!("view.html");
const SCRIPT: &str = include_str!("view.js");

/// What writing a page produced.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewStats {
    /// Frames in the page.
    pub frames: usize,
    /// Frames per simulated second.
    pub fps: f64,
    /// Runs (plants) drawn.
    pub runs: usize,
    /// Size of the file, bytes.
    pub bytes: usize,
}

/// Writes the page of the run (or the runs of a multi-plant folder) in `dir` to `out`.
pub fn view(dir: &Path, out: &Path) -> Result<ViewStats, PlotError> {
    view_runs(&run_dirs(dir)?, out)
}

/// [`view`] of the given run folders, in their order.
pub fn view_runs(dirs: &[PathBuf], out: &Path) -> Result<ViewStats, PlotError> {
    let scene = scene(dirs)?;
    let frames = scene["frames"].as_u64().unwrap_or(0) as usize;
    let fps = scene["fps"].as_f64().unwrap_or(MAX_FPS);
    let runs = scene["tracks"].as_array().map_or(0, Vec::len);
    let data = serde_json::to_string(&scene).map_err(|e| FileError::new(out, e))?;
    let html = page(&data, scene["title"].as_str().unwrap_or("mobman"));
    crate::log::write_atomic(out, html.as_bytes())?;
    Ok(ViewStats {
        frames,
        fps,
        runs,
        bytes: html.len(),
    })
}

/// The page: the template with three.js, the scene data and the viewer's script inlined.
fn page(data: &str, title: &str) -> String {
    // Inside a <script> element only `</script` would end it early; JSON and the sources escape it.
    let safe = |s: &str| s.replace("</script", "<\\/script");
    // In the data every `<` is inside a JSON string, where `\u003c` is the same character: no
    // name can then open a comment (`<!--`) or end the element (`</script`).
    let data = data.replace('<', "\\u003c");
    let escaped_title = title
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    PAGE.replace("{{TITLE}}", &escaped_title)
        .replace("{{THREE_VERSION}}", three_version())
        .replace("{{THREE_CORE}}", &safe(THREE_CORE))
        .replace("{{THREE_MODULE}}", &safe(THREE_MODULE))
        .replace("{{SCENE}}", &data)
        .replace("{{SCRIPT}}", &safe(SCRIPT))
}

/// The embedded three.js's version (`assets/three/VERSION`).
pub fn three_version() -> &'static str {
    THREE_VERSION
        .lines()
        .find_map(|l| l.strip_prefix("version: "))
        .unwrap_or("unknown")
}

fn base64_f32(values: impl IntoIterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values
        .into_iter()
        .flat_map(|v| (v as f32).to_le_bytes())
        .collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

fn base64_u32(values: impl IntoIterator<Item = u32>) -> String {
    let bytes: Vec<u8> = values.into_iter().flat_map(u32::to_le_bytes).collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

fn pose_values(p: &Placement) -> [f64; 7] {
    let q = UnitQuaternion::from_matrix(&p.rotation);
    let t = p.translation;
    [t.x, t.y, t.z, q.i, q.j, q.k, q.w]
}

fn hex(c: plotters::style::RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// One wheel's contact point (x, y, z per frame) and slip velocity in the world (x, y per frame).
type WheelSlipFrames = (Vec<f64>, Vec<[f64; 2]>);

/// Meshes by file and scale, stored once for every plant that draws them.
#[derive(Default)]
struct Meshes {
    index: HashMap<(String, [u64; 3]), usize>,
    list: Vec<Value>,
    /// Triangles stored so far, over every mesh.
    triangles: usize,
}

impl Meshes {
    fn add(
        &mut self,
        filename: &str,
        scale: &Vector3<f64>,
        points: &[Vector3<f64>],
        triangles: &[[u32; 3]],
    ) -> usize {
        let key = (
            filename.to_string(),
            [scale.x.to_bits(), scale.y.to_bits(), scale.z.to_bits()],
        );
        if let Some(&k) = self.index.get(&key) {
            return k;
        }
        let left = crate::safety::budget::MAX_PAGE_TRIANGLES.saturating_sub(self.triangles);
        let (points, triangles) = decimate_to(
            points,
            triangles,
            MESH_VERTEX_BUDGET,
            MESH_TRIANGLE_BUDGET.min(left),
        );
        self.triangles += triangles.len();
        self.list.push(json!({
            "vertices": base64_f32(points.iter().flat_map(|p| [p.x, p.y, p.z])),
            "triangles": base64_u32(triangles.iter().flatten().copied()),
        }));
        self.index.insert(key, self.list.len() - 1);
        self.list.len() - 1
    }
}

/// A mesh with at most `budget` vertices: itself, or its vertex clustering on the coarsest
/// grid (cells over its bounding box) that meets the budget.
pub fn decimate(
    points: &[Vector3<f64>],
    triangles: &[[u32; 3]],
    budget: usize,
) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    decimate_to(points, triangles, budget, usize::MAX)
}

/// [`decimate`] to at most `vertex_budget` vertices and `triangle_budget` triangles (the grid
/// coarsened until both hold; at the coarsest, one cell, no triangle is left).
pub fn decimate_to(
    points: &[Vector3<f64>],
    triangles: &[[u32; 3]],
    vertex_budget: usize,
    triangle_budget: usize,
) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    let budget = vertex_budget;
    if (points.len() <= budget && triangles.len() <= triangle_budget) || points.is_empty() {
        return (points.to_vec(), triangles.to_vec());
    }
    let (mut lo, mut hi) = (points[0], points[0]);
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let extent = (hi - lo).map(|e| e.max(1e-12));
    let mut cells = (budget as f64).cbrt().floor().max(2.0);
    loop {
        let size = extent / cells;
        let mut cell_of: HashMap<[i64; 3], u32> = HashMap::new();
        let mut sums: Vec<(Vector3<f64>, f64)> = Vec::new();
        let remap: Vec<u32> = points
            .iter()
            .map(|p| {
                let c = (p - lo).component_div(&size).map(|x| x.floor() as i64);
                let next = sums.len() as u32;
                let k = *cell_of.entry([c.x, c.y, c.z]).or_insert_with(|| {
                    sums.push((Vector3::zeros(), 0.0));
                    next
                });
                sums[k as usize].0 += p;
                sums[k as usize].1 += 1.0;
                k
            })
            .collect();
        if sums.len() <= budget {
            let merged: Vec<Vector3<f64>> = sums.iter().map(|(s, n)| s / *n).collect();
            let mut seen = std::collections::HashSet::new();
            let kept = triangles
                .iter()
                .filter_map(|t| {
                    let r = t.map(|i| remap.get(i as usize).copied().unwrap_or(0));
                    let distinct = r[0] != r[1] && r[1] != r[2] && r[0] != r[2];
                    let mut key = r;
                    key.sort_unstable();
                    (distinct && seen.insert(key)).then_some(r)
                })
                .collect::<Vec<_>>();
            if kept.len() <= triangle_budget || merged.len() <= 1 {
                return (merged, kept);
            }
        }
        cells *= 0.8;
    }
}

/// One shape of a body for the page.
fn shape_value(
    shape: &Shape,
    body: usize,
    origin: &Placement,
    meshes: &mut Meshes,
) -> Option<Value> {
    let geometry = match shape {
        Shape::Box { size } => json!({"kind": "box", "size": [size.x, size.y, size.z]}),
        Shape::Cylinder { radius, length } => {
            json!({"kind": "cylinder", "radius": radius, "length": length})
        }
        Shape::Sphere { radius } => json!({"kind": "sphere", "radius": radius}),
        Shape::Capsule { radius, length } => {
            json!({"kind": "capsule", "radius": radius, "length": length})
        }
        Shape::Mesh {
            filename,
            scale,
            points: Ok(points),
            triangles,
        } if !triangles.is_empty() => {
            json!({"kind": "mesh", "mesh": meshes.add(filename, scale, points, triangles)})
        }
        Shape::Mesh { .. } => return None,
    };
    Some(json!({"body": body, "origin": pose_values(origin), "geometry": geometry}))
}

/// The drawable shapes of `d`: visuals (a link without readable visuals drawn by its
/// collisions), and the collisions.
fn shapes(d: &Description, model: &Model, meshes: &mut Meshes) -> (Vec<Value>, Vec<Value>) {
    let (mut visuals, mut collisions) = (Vec::new(), Vec::new());
    for link in &d.links {
        let Some(frame) = model.frame_index(&link.name) else {
            continue;
        };
        let f = &model.frames[frame];
        let collision: Vec<Value> = link
            .collisions
            .iter()
            .filter_map(|c| shape_value(&c.shape, f.body, &f.placement.compose(&c.origin), meshes))
            .collect();
        let mut visual: Vec<Value> = Vec::new();
        for v in &link.visuals {
            if let Some(mut value) =
                shape_value(&v.shape, f.body, &f.placement.compose(&v.origin), meshes)
            {
                value["rgba"] = json!(v.rgba);
                visual.push(value);
            }
        }
        if visual.is_empty() {
            visual = collision.clone();
        }
        visuals.extend(visual);
        collisions.extend(collision);
    }
    (visuals, collisions)
}

/// The scene of `dirs`: the data the page's script draws.
fn scene(dirs: &[PathBuf]) -> Result<Value, PlotError> {
    let records = dirs
        .iter()
        .map(|d| RunRecord::read_decimated(d, VIEW_ROWS))
        .collect::<Result<Vec<_>, _>>()?;
    let clock = Clock::of(&records);
    let plants: Vec<_> = records.iter().map(RunRecord::plant).collect();
    let colours = super::plant_colours(&plants);
    let mut meshes = Meshes::default();
    let mut bounds = Bounds::default();
    let mut tracks = Vec::new();
    let mut slips = Vec::new();
    for (k, (record, dir)) in records.iter().zip(dirs).enumerate() {
        let colour = hex(COLORS[colours[k] % COLORS.len()]);
        let (track, track_slips) =
            track_scene(record, dir, &clock, colour, &mut meshes, &mut bounds)?;
        tracks.push(track);
        slips.push(track_slips);
    }
    let Bounds {
        lo,
        hi,
        largest_slip,
    } = bounds;
    if !lo.x.is_finite() {
        return Err(PlotError::Unusable {
            dir: dirs
                .first()
                .map_or(String::new(), |d| d.display().to_string()),
            what: "no pose to draw".into(),
        });
    }
    let extent = (hi.x - lo.x).max(hi.y - lo.y).max(0.5);
    let scale = if largest_slip > 0.0 {
        SLIP_ARROW_FRACTION * extent / largest_slip
    } else {
        0.0
    };
    for (track, slips) in tracks.iter_mut().zip(slips) {
        let arrows: Vec<Value> = slips
            .into_iter()
            .map(|(points, vectors)| {
                json!({
                    "points": base64_f32(points),
                    "vectors": base64_f32(vectors.into_iter().flat_map(|[x, y]| [x * scale, y * scale, 0.0])),
                })
            })
            .collect();
        track["slip"] = json!(arrows);
    }
    let title = records
        .first()
        .map_or("mobman".to_string(), |r| r.summary.scenario.clone());
    let terrain = records
        .first()
        .and_then(|r| super::terrain::of_summary(&r.summary))
        .map(|t| terrain_scene(&t, lo, hi));
    Ok(json!({
        "title": title,
        "terrain": terrain,
        "frames": clock.frames,
        "fps": clock.fps,
        "duration": clock.duration,
        "extent": {"lo": [lo.x, lo.y, lo.z], "hi": [hi.x, hi.y, hi.z]},
        "slip_scale": scale,
        "meshes": meshes.list,
        "tracks": tracks,
        "three": three_version(),
    }))
}

/// The most heightfield samples a side the page draws (a finer grid is sampled).
const VIEW_HEIGHTFIELD_SIDE: usize = 257;

/// The ground of a `[terrain]` for the page: its slope, its regions (coloured by μ), its
/// obstacles' meshes and its heightfield (sampled to [`VIEW_HEIGHTFIELD_SIDE`] a side).
fn terrain_scene(terrain: &crate::terrain::Terrain, lo: Vector3<f64>, hi: Vector3<f64>) -> Value {
    let (lo2, hi2) = (lo.xy(), hi.xy());
    let regions: Vec<Value> = (terrain.config.regions.iter().enumerate())
        .map(|(i, r)| {
            json!({
                "name": r.label(i),
                "mu": r.mu,
                "colour": hex(super::terrain::mu_colour(r.mu)),
                "polygon": super::terrain::region_polygon(r, lo2, hi2),
            })
        })
        .collect();
    let obstacles: Vec<Value> = (terrain.config.obstacles.iter())
        .map(|o| {
            let v = o.vertices();
            json!({
                "vertices": v.iter().flat_map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
                "triangles": super::terrain::obstacle_triangles(&v),
            })
        })
        .collect();
    let heightfield = terrain.grid.as_ref().map(|g| {
        let stride = |n: usize| n.div_ceil(VIEW_HEIGHTFIELD_SIDE).max(1);
        let (si, sj) = (stride(g.rows), stride(g.cols));
        let (rows, cols) = ((g.rows - 1) / si + 1, (g.cols - 1) / sj + 1);
        let (width, depth) = g.extent();
        let heights = (0..rows).flat_map(|i| (0..cols).map(move |j| g.at(i * si, j * sj)));
        json!({
            "rows": rows,
            "cols": cols,
            "x0": g.center.x - 0.5 * width,
            "y0": g.center.y + 0.5 * depth,
            "dx": g.cell * sj as f64,
            "dy": g.cell * si as f64,
            "heights": base64_f32(heights),
        })
    });
    json!({
        "slope": terrain.config.slope(),
        "uphill": terrain.config.uphill,
        "regions": regions,
        "obstacles": obstacles,
        "heightfield": heightfield,
    })
}

/// The page's frames: the longest run's duration at `fps` frames a second (at most
/// [`MAX_FPS`], no more than the finest log has rows, at most `MAX_FRAMES` over every run).
struct Clock {
    duration: f64,
    fps: f64,
    frames: usize,
}

impl Clock {
    fn of(records: &[RunRecord]) -> Self {
        let duration = records
            .iter()
            .filter_map(|r| Some(r.log.rows.last()?[r.schema.index_of(&SignalKind::Time)?]))
            .fold(0.0, f64::max);
        let rows_per_second = records
            .iter()
            .map(|r| r.log.rows.len().saturating_sub(1) as f64 / duration.max(1e-9))
            .fold(0.0, f64::max);
        let most_frames = (crate::safety::budget::MAX_FRAMES / records.len().max(1)).max(2);
        let fps = MAX_FPS
            .min(rows_per_second.max(1.0))
            .min((most_frames - 1) as f64 / duration.max(1e-9));
        let frames = (duration * fps + 1e-9).floor() as usize + 1;
        Self {
            duration,
            fps,
            frames,
        }
    }
}

/// What every track widens: the scene's bounding box and the largest slip speed.
struct Bounds {
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    largest_slip: f64,
}

impl Default for Bounds {
    fn default() -> Self {
        Self {
            lo: Vector3::repeat(f64::INFINITY),
            hi: Vector3::repeat(f64::NEG_INFINITY),
            largest_slip: 0.0,
        }
    }
}

/// One run's track of the scene (its label, colour, shapes, poses per frame, paths, support
/// polygon and first event) and its wheels' slips per frame, unscaled.
fn track_scene(
    record: &RunRecord,
    dir: &Path,
    clock: &Clock,
    colour: String,
    meshes: &mut Meshes,
    bounds: &mut Bounds,
) -> Result<(Value, Vec<WheelSlipFrames>), PlotError> {
    let unusable = |what: &str| PlotError::Unusable {
        dir: dir.display().to_string(),
        what: what.to_string(),
    };
    let description = record.description()?;
    let model = Model::new(&description);
    let (visuals, collisions) = shapes(&description, &model, meshes);
    if visuals.is_empty() {
        return Err(unusable("the robot has no geometry to draw"));
    }
    let frames = sampled_frames(record, dir, &model, clock, bounds)?;
    let supports = crate::stability::Supports::of(&description, &model);
    let polygon: Vec<[f64; 2]> = crate::stability::convex_hull(&supports.points)
        .into_iter()
        .map(|i| [supports.points[i].x, supports.points[i].y])
        .collect();
    let summary = &record.summary;
    let event = summary
        .model_violations
        .iter()
        .chain(summary.failure.iter())
        .min_by(|a, b| a.time().total_cmp(&b.time()))
        .map(|f| json!({"t": f.time(), "kind": f.kind().name().replace('_', " ")}));
    let time = record.schema.index_of(&SignalKind::Time);
    let end = time
        .and_then(|t| Some(record.log.rows.last()?[t]))
        .unwrap_or(0.0);
    let track = json!({
        "label": record.plant_label(),
        "plant": record.plant().map(|p| p.name()),
        "colour": colour,
        "bodies": model.nv(),
        "root": super::poses::ROOT_BODY,
        "poses": base64_f32(frames.poses),
        "stick_points": model.arm.len() + usize::from(model.end_effector.is_some()),
        "stick": base64_f32(frames.stick),
        "visuals": visuals,
        "collisions": collisions,
        "ee": (!frames.ee.is_empty()).then(|| base64_f32(frames.ee)),
        "desired": (!frames.desired.is_empty()).then(|| base64_f32(frames.desired)),
        "polygon": polygon,
        "event": event,
        "end": end,
    });
    Ok((track, frames.slips))
}

/// A run sampled at the page's frames: every body's pose, the stick figure, the end effector
/// and its reference, each wheel's centre and slip velocity.
struct Frames {
    poses: Vec<f64>,
    stick: Vec<f64>,
    ee: Vec<f64>,
    desired: Vec<f64>,
    slips: Vec<WheelSlipFrames>,
}

fn sampled_frames(
    record: &RunRecord,
    dir: &Path,
    model: &Model,
    clock: &Clock,
    bounds: &mut Bounds,
) -> Result<Frames, PlotError> {
    let unusable = |what: String| PlotError::Unusable {
        dir: dir.display().to_string(),
        what,
    };
    let log = &record.log;
    let poses = RunPoses::new(model, log, &record.schema).map_err(|e| unusable(e.to_string()))?;
    let time = record
        .schema
        .index_of(&SignalKind::Time)
        .ok_or_else(|| unusable("the log has no time".into()))?;
    let row_at = |t: f64| {
        log.rows
            .partition_point(|r| r[time] <= t + 1e-9)
            .saturating_sub(1)
    };
    let axes = |kind: fn(Axis) -> SignalKind| {
        let idx: Vec<usize> = Axis::ALL
            .iter()
            .filter_map(|&a| record.schema.index_of(&kind(a)))
            .collect();
        <[usize; 3]>::try_from(idx).ok()
    };
    let ee = axes(|axis| SignalKind::EndEffector { axis });
    let desired = axes(|axis| SignalKind::EndEffectorDesired { axis });
    let tracks_ee = record.summary.tracking == crate::log::Tracking::EndEffector;
    let wheels = super::poses::wheel_slip_columns(model, &record.schema);
    let yaw_column =
        poses_yaw_column(model, log).ok_or_else(|| unusable("the log has no heading".into()))?;
    let mut data = Data::new(model);
    let mut out = Frames {
        poses: Vec::with_capacity(clock.frames * model.nv() * 7),
        stick: Vec::new(),
        ee: Vec::new(),
        desired: Vec::new(),
        slips: vec![(Vec::new(), Vec::new()); wheels.len()],
    };
    for frame in 0..clock.frames {
        super::stop_if_interrupted(|| format!("the page of {}", dir.display()))?;
        let row = row_at(frame as f64 / clock.fps);
        let world = poses.at(model, &mut data, log, row);
        for p in world {
            let v = pose_values(p);
            bounds.lo = bounds.lo.inf(&p.translation);
            bounds.hi = bounds.hi.sup(&p.translation);
            out.poses.extend(v);
        }
        out.stick.extend(
            super::poses::stick_points(model, world)
                .iter()
                .flat_map(|p| [p.x, p.y, p.z]),
        );
        let point = |c: [usize; 3]| {
            [
                log.rows[row][c[0]],
                log.rows[row][c[1]],
                log.rows[row][c[2]],
            ]
        };
        if let Some(c) = ee {
            out.ee.extend(point(c));
        }
        if let (Some(c), true) = (desired, tracks_ee) {
            out.desired.extend(point(c));
        }
        let yaw = log.rows[row][yaw_column];
        for (w, &(coordinate, long, lat)) in out.slips.iter_mut().zip(&wheels) {
            let centre = world[coordinate].translation;
            w.0.extend([centre.x, centre.y, 0.0]);
            let (s, c) = yaw.sin_cos();
            let (l, a) = (log.rows[row][long], log.rows[row][lat]);
            let (l, a) = (
                if l.is_finite() { l } else { 0.0 },
                if a.is_finite() { a } else { 0.0 },
            );
            bounds.largest_slip = bounds.largest_slip.max(l.hypot(a));
            w.1.push([c * l - s * a, s * l + c * a]);
        }
    }
    Ok(out)
}

/// The log column of the platform's heading.
fn poses_yaw_column(model: &Model, log: &crate::log::Log) -> Option<usize> {
    log.column_index(&model.coordinate_names[super::poses::ROOT_BODY])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_meets_the_budget_and_keeps_the_shape() {
        // A finely tessellated unit sphere: 40 000 vertices.
        let (n, m) = (200usize, 200usize);
        let mut points = Vec::new();
        for i in 0..n {
            for j in 0..m {
                let (theta, phi) = (
                    std::f64::consts::PI * (i as f64 + 0.5) / n as f64,
                    2.0 * std::f64::consts::PI * j as f64 / m as f64,
                );
                points.push(Vector3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                ));
            }
        }
        let mut triangles = Vec::new();
        for i in 0..n - 1 {
            for j in 0..m {
                let a = (i * m + j) as u32;
                let b = (i * m + (j + 1) % m) as u32;
                let (c, d) = (a + m as u32, b + m as u32);
                triangles.push([a, b, d]);
                triangles.push([a, d, c]);
            }
        }
        let (p, t) = decimate(&points, &triangles, 2000);
        assert!(p.len() <= 2000 && p.len() > 500, "{} vertices", p.len());
        assert!(!t.is_empty());
        assert!(t.iter().flatten().all(|&i| (i as usize) < p.len()));
        // Every merged vertex stays near the sphere (cells are at most a tenth of its size).
        for q in &p {
            assert!((q.norm() - 1.0).abs() < 0.1, "{}", q.norm());
        }
        // Below the budget nothing changes.
        let (same, kept) = decimate(&points[..100], &[], 2000);
        assert_eq!(same.len(), 100);
        assert!(kept.is_empty());
    }

    #[test]
    fn a_mesh_of_many_faces_is_decimated_to_the_triangle_budget() {
        // A 300 × 300 grid: 90 601 vertices, 180 000 triangles.
        let n = 300u32;
        let points: Vec<Vector3<f64>> = (0..=n)
            .flat_map(|i| (0..=n).map(move |j| Vector3::new(f64::from(i), f64::from(j), 0.0)))
            .collect();
        let at = |i: u32, j: u32| i * (n + 1) + j;
        let triangles: Vec<[u32; 3]> = (0..n)
            .flat_map(|i| {
                (0..n).flat_map(move |j| {
                    [
                        [at(i, j), at(i + 1, j), at(i + 1, j + 1)],
                        [at(i, j), at(i + 1, j + 1), at(i, j + 1)],
                    ]
                })
            })
            .collect();
        let (p, t) = decimate_to(&points, &triangles, usize::MAX, 10_000);
        assert!(
            t.len() <= 10_000 && t.len() > 1_000,
            "{} triangles",
            t.len()
        );
        assert!(p.len() < points.len());
        assert!(t.iter().flatten().all(|&i| (i as usize) < p.len()));
        // The page's total: meshes after the first get what the ones before left.
        let mut meshes = Meshes::default();
        let scale = Vector3::repeat(1.0);
        for k in 0..20 {
            meshes.add(&format!("m{k}.obj"), &scale, &points, &triangles);
        }
        assert!(
            meshes.triangles <= crate::safety::budget::MAX_PAGE_TRIANGLES,
            "{}",
            meshes.triangles
        );
    }
}
