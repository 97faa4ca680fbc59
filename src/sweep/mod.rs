//! Sweeps: a grid of variations of one scenario, run in parallel (rayon), one summary row per
//! run in `sweep.csv`, and a figure of a chosen metric against a swept value.
//!
//! A sweep file names the scenario, the metric and the grid:
//!
//! ```toml
//! scenario = "../scenarios/ch5_sim1.toml"   # relative to the sweep file
//! metric = "rms_error"                      # a column of sweep.csv, plotted
//! x = "mu"                                  # the swept value on the figure's x axis
//! [grid]                                    # every combination runs; all keys optional
//! plant = ["slip", "rapier"]
//! mu = [0.1, 0.2, 0.4, 0.8]                 # friction of both slip plants
//! speed = [1.0, 3.0]                        # the trajectory run this many times faster
//! payload = [0.0, 4.0]                      # kg at the end effector, in the plant only
//! platform = ["pd", "traction_control"]     # the interaction controller's platform law
//! gain_scale = [0.5, 1.0, 2.0]              # every feedback loop this many times faster
//! ```
//!
//! A run that fails or diverges is a row with its reason, never the end of the sweep. Rows are
//! appended to `sweep.csv` as they finish (an interrupted sweep keeps them); when the sweep
//! ends the file is rewritten in grid order, so it is the same whatever the thread count.

use crate::controller::{ControllerConfig, PlatformLawKind};
use crate::description::roles::sidecar_message;
use crate::plant::PlantKind;
use crate::plot::{save, Figure, Series};
use crate::simulation::{Scenario, ScenarioFile, Summary};
use crate::trajectory::Term;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The swept values; an empty list keeps the scenario's own.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// Plants.
    #[serde(default)]
    pub plant: Vec<PlantKind>,
    /// Floor friction μ (the Rapier plant's `friction` and the slip plant's `mu`).
    #[serde(default)]
    pub mu: Vec<f64>,
    /// Speed scale s: the trajectory runs s times faster (its rates and frequencies times s),
    /// over duration / s, with the platform's hold and blend times over s.
    #[serde(default)]
    pub speed: Vec<f64>,
    /// Payload, kg, a point mass at the end effector of the plant (the controller's nominal
    /// model does not know it).
    #[serde(default)]
    pub payload: Vec<f64>,
    /// The interaction controller's platform law.
    #[serde(default)]
    pub platform: Vec<PlatformLawKind>,
    /// Gain scale g: every feedback loop of the controller g times faster (position gains
    /// K2, K_p times g², rate gains K1, K_d, Λ, K_D times g).
    #[serde(default)]
    pub gain_scale: Vec<f64>,
}

/// A sweep file.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The scenario varied, relative to the sweep file.
    pub scenario: PathBuf,
    /// The metric plotted (a column of `sweep.csv`).
    #[serde(default = "default_metric")]
    pub metric: String,
    /// The swept value on the figure's x axis (default: the first with more than one value).
    pub x: Option<String>,
    /// The grid.
    #[serde(default)]
    pub grid: Grid,
}

fn default_metric() -> String {
    "rms_error".to_string()
}

/// One point of the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Variation {
    /// Its index in grid order.
    pub index: usize,
    /// Plant.
    pub plant: PlantKind,
    /// Floor friction, if swept.
    pub mu: Option<f64>,
    /// Speed scale.
    pub speed: f64,
    /// Payload, kg.
    pub payload: f64,
    /// Platform law, if swept.
    pub platform: Option<PlatformLawKind>,
    /// Gain scale.
    pub gain_scale: f64,
}

/// What went wrong with a sweep file or its outputs.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file is unreadable or malformed.
    #[error("{file}: {message}")]
    File {
        /// The sweep file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// The scenario it names does not load.
    #[error(transparent)]
    Scenario(#[from] crate::simulation::ScenarioError),
    /// An output could not be written.
    #[error("{0}")]
    Output(String),
}

/// The metrics of a row, in `sweep.csv` order.
pub const METRICS: [&str; 8] = [
    "rms_error",
    "max_error",
    "final_error",
    "convergence_time_10mm",
    "platform_tracking_rms",
    "slip_rms",
    "slip_max",
    "duration",
];

/// The unit and scale of each of [`METRICS`] on the sweep figure.
const METRIC_UNITS: [(&str, f64); 8] = [
    ("[mm]", 1e3),
    ("[mm]", 1e3),
    ("[mm]", 1e3),
    ("[s]", 1.0),
    ("[mm]", 1e3),
    ("[m/s]", 1.0),
    ("[m/s]", 1.0),
    ("[s]", 1.0),
];

/// One finished run.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The grid point.
    pub variation: Variation,
    /// Its metrics (NaN where undefined: a run that never settles, a plant without slip).
    pub metrics: [f64; 8],
    /// Why it stopped early, if it did.
    pub failure: Option<String>,
}

fn or_keep<T: Clone>(values: &[T], keep: T) -> Vec<T> {
    if values.is_empty() {
        vec![keep]
    } else {
        values.to_vec()
    }
}

/// A loaded sweep: the file, the base scenario and its grid.
pub struct Sweep {
    /// The sweep file's path.
    pub file: String,
    /// Its contents.
    pub config: SweepFile,
    /// The base scenario's contents and the folder its paths are relative to.
    base: (ScenarioFile, String, PathBuf),
}

impl Sweep {
    /// Reads a sweep file and its scenario (checked once as it stands).
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SweepError::File {
            file: file.clone(),
            message: format!("cannot read the sweep: {e}"),
        })?;
        let config: SweepFile = toml::from_str(&text).map_err(|e| SweepError::File {
            file: file.clone(),
            message: sidecar_message(&text, &e),
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let scenario_path = dir.join(&config.scenario);
        let scenario_file = scenario_path.display().to_string();
        let scenario_text =
            std::fs::read_to_string(&scenario_path).map_err(|e| SweepError::File {
                file: file.clone(),
                message: format!("scenario = {}: cannot read it: {e}", scenario_file),
            })?;
        let base: ScenarioFile = toml::from_str(&scenario_text).map_err(|e| SweepError::File {
            file: scenario_file.clone(),
            message: sidecar_message(&scenario_text, &e),
        })?;
        let scenario_dir = scenario_path
            .parent()
            .unwrap_or(Path::new("."))
            .to_path_buf();
        Scenario::from_config(base.clone(), &scenario_file, &scenario_dir)?;
        let sweep = Self {
            file,
            config,
            base: (base, scenario_file, scenario_dir),
        };
        sweep.check()?;
        Ok(sweep)
    }

    fn check(&self) -> Result<(), SweepError> {
        let bad = |message: String| {
            Err(SweepError::File {
                file: self.file.clone(),
                message,
            })
        };
        let g = &self.config.grid;
        if g.mu.iter().any(|m| !(m.is_finite() && *m >= 0.0)) {
            return bad("[grid] mu: give friction coefficients ≥ 0".into());
        }
        if g.speed.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return bad("[grid] speed: give positive speed scales".into());
        }
        if g.payload.iter().any(|p| !(p.is_finite() && *p >= 0.0)) {
            return bad("[grid] payload: give masses ≥ 0 in kg".into());
        }
        if g.gain_scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return bad("[grid] gain_scale: give positive scales".into());
        }
        if !g.platform.is_empty()
            && !matches!(self.base.0.controller, ControllerConfig::Interaction { .. })
        {
            return bad(
                "[grid] platform: the scenario's controller is not the interaction controller"
                    .into(),
            );
        }
        if !METRICS.contains(&self.config.metric.as_str()) {
            return bad(format!(
                "metric = \"{}\" is not a metric of sweep.csv ({}){}",
                self.config.metric,
                METRICS.join(", "),
                crate::description::roles::closest(&self.config.metric, METRICS.into_iter())
            ));
        }
        if let Some(x) = &self.config.x {
            let swept = ["mu", "speed", "payload", "gain_scale"];
            if !swept.contains(&x.as_str()) {
                return bad(format!(
                    "x = \"{x}\": the figure's x axis is one of {}",
                    swept.join(", ")
                ));
            }
        }
        Ok(())
    }

    /// Every grid point, in grid order (plant slowest, then μ, speed, payload, platform, gains).
    pub fn variations(&self) -> Vec<Variation> {
        let g = &self.config.grid;
        let mut out = Vec::new();
        for plant in or_keep(&g.plant, PlantKind::Analytic) {
            for mu in or_keep(&g.mu.iter().map(|&m| Some(m)).collect::<Vec<_>>(), None) {
                for speed in or_keep(&g.speed, 1.0) {
                    for payload in or_keep(&g.payload, 0.0) {
                        let platforms: Vec<Option<PlatformLawKind>> =
                            g.platform.iter().map(|&p| Some(p)).collect();
                        for platform in or_keep(&platforms, None) {
                            for gain_scale in or_keep(&g.gain_scale, 1.0) {
                                out.push(Variation {
                                    index: out.len(),
                                    plant,
                                    mu,
                                    speed,
                                    payload,
                                    platform,
                                    gain_scale,
                                });
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// The scenario of one grid point.
    pub fn scenario(&self, v: &Variation) -> Result<Scenario, crate::simulation::ScenarioError> {
        let (base, file, dir) = &self.base;
        let mut c = base.clone();
        if let Some(mu) = v.mu {
            c.rapier.friction = mu;
            c.slip.mu = mu;
        }
        if v.speed != 1.0 {
            let s = v.speed;
            let scale = |terms: &mut Vec<Term>| {
                for t in terms {
                    match t {
                        Term::Constant { .. } => {}
                        Term::Ramp { rate } => *rate *= s,
                        Term::Sine { frequency, .. } | Term::Cosine { frequency, .. } => {
                            *frequency *= s
                        }
                    }
                }
            };
            scale(&mut c.trajectory.x);
            scale(&mut c.trajectory.y);
            scale(&mut c.trajectory.z);
            for arc in &mut c.trajectory.arc {
                arc.rate *= s;
            }
            c.simulation.duration /= s;
            if let ControllerConfig::Interaction { hold, blend, .. } = &mut c.controller {
                *hold /= s;
                *blend /= s;
            }
        }
        if let (Some(p), ControllerConfig::Interaction { platform, .. }) =
            (v.platform, &mut c.controller)
        {
            *platform = p;
        }
        if v.gain_scale != 1.0 {
            scale_gains(&mut c.controller, v.gain_scale);
        }
        let mut scenario = Scenario::from_config(c, file, dir)?;
        if v.payload > 0.0 {
            scenario.add_payload(v.payload);
        }
        Ok(scenario)
    }

    /// Runs one grid point; a failure is a row with its reason.
    pub fn run_one(&self, v: &Variation) -> Row {
        let outcome = self
            .scenario(v)
            .and_then(|s| s.run_summary(v.plant))
            .map_err(|e| e.to_string());
        match outcome {
            Ok(o) => Row {
                variation: v.clone(),
                metrics: metrics(&o.summary),
                failure: o.summary.failure.clone(),
            },
            Err(reason) => Row {
                variation: v.clone(),
                metrics: [f64::NAN; 8],
                failure: Some(reason),
            },
        }
    }
}

/// Every feedback loop `g` times faster: position gains times g², rate gains times g (the twist
/// controller's bandwidths times g).
fn scale_gains(controller: &mut ControllerConfig, g: f64) {
    let times = |v: &mut [f64], k: f64| v.iter_mut().for_each(|x| *x *= k);
    match controller {
        ControllerConfig::IoLinearization { k1, k2, .. } => {
            times(k1, g);
            times(k2, g * g);
        }
        ControllerConfig::TaskSpace {
            k1,
            k2,
            orientation,
            posture_frequency,
            ..
        } => {
            times(k1, g);
            times(k2, g * g);
            if let Some([kp, kd]) = orientation {
                *kp *= g * g;
                *kd *= g;
            }
            *posture_frequency *= g;
        }
        ControllerConfig::Interaction {
            kp,
            kd,
            lambda,
            kd_arm,
            ..
        } => {
            times(kp, g * g);
            times(kd, g);
            times(lambda, g);
            times(kd_arm, g);
        }
        ControllerConfig::Twist {
            wheel_bandwidth,
            posture_frequency,
            ..
        } => {
            *wheel_bandwidth *= g;
            *posture_frequency *= g;
        }
    }
}

fn metrics(s: &Summary) -> [f64; 8] {
    let (slip_rms, slip_max) = if s.slip.is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        s.slip
            .values()
            .fold((0.0_f64, 0.0_f64), |(a, b), w| (a.max(w.rms), b.max(w.max)))
    };
    [
        s.rms_error,
        s.max_error,
        s.final_error,
        s.convergence_time_10mm.unwrap_or(f64::NAN),
        s.platform_tracking_rms.unwrap_or(f64::NAN),
        slip_rms,
        slip_max,
        s.duration,
    ]
}

/// The header of `sweep.csv`.
pub fn header() -> Vec<String> {
    let mut h: Vec<String> = [
        "index",
        "plant",
        "mu",
        "speed",
        "payload",
        "platform",
        "gain_scale",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    h.extend(METRICS.iter().map(|s| s.to_string()));
    h.push("failure".into());
    h
}

fn record(row: &Row) -> Vec<String> {
    let v = &row.variation;
    let number = |x: f64| {
        if x.is_nan() {
            String::new()
        } else {
            format!("{x}")
        }
    };
    let mut r = vec![
        v.index.to_string(),
        v.plant.name().to_string(),
        v.mu.map_or(String::new(), number),
        number(v.speed),
        number(v.payload),
        v.platform.map_or(String::new(), |p| p.name().to_string()),
        number(v.gain_scale),
    ];
    r.extend(row.metrics.iter().map(|&x| number(x)));
    r.push(row.failure.clone().unwrap_or_default());
    r
}

impl Row {
    /// A row read back from `sweep.csv` (its numbers are in shortest round-trip form, so the
    /// row is the one written).
    fn from_record(record: &csv::StringRecord) -> Option<Row> {
        let number = |i: usize| -> Option<f64> {
            let s = record.get(i)?;
            if s.is_empty() {
                Some(f64::NAN)
            } else {
                s.parse().ok()
            }
        };
        let platform = match record.get(5)? {
            "" => None,
            name => Some(
                PlatformLawKind::ALL
                    .into_iter()
                    .find(|k| k.name() == name)?,
            ),
        };
        let mu = number(2)?;
        let mut metrics = [0.0; 8];
        for (k, m) in metrics.iter_mut().enumerate() {
            *m = number(7 + k)?;
        }
        let failure = record.get(15).filter(|f| !f.is_empty()).map(str::to_string);
        Some(Row {
            variation: Variation {
                index: record.get(0)?.parse().ok()?,
                plant: record.get(1)?.parse().ok()?,
                mu: (!mu.is_nan()).then_some(mu),
                speed: number(3)?,
                payload: number(4)?,
                platform,
                gain_scale: number(6)?,
            },
            metrics,
            failure,
        })
    }

    /// Whether the run was stopped by a signal (it is run again on `--resume`).
    pub fn interrupted(&self) -> bool {
        self.failure
            .as_deref()
            .is_some_and(crate::simulation::interrupt::is_interruption)
    }
}

/// The finished rows of an earlier, interrupted run of the same sweep in `path`.
fn finished_rows(path: &Path, variations: &[Variation]) -> Result<Vec<Row>, String> {
    let mut reader = match csv::Reader::from_path(path) {
        Ok(r) => r,
        Err(_) => return Ok(Vec::new()),
    };
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| format!("{}: {e}", path.display()))?;
        let row = Row::from_record(&record).ok_or_else(|| {
            format!(
                "{}: a row is not one of mobman's; remove the file or give another --out",
                path.display()
            )
        })?;
        if variations.get(row.variation.index) != Some(&row.variation) {
            return Err(format!(
                "{}: run {} is not the same grid point as in this sweep file; it was written by \
                 another sweep: give another --out, or drop --resume",
                path.display(),
                row.variation.index
            ));
        }
        if !row.interrupted() {
            rows.push(row);
        }
    }
    Ok(rows)
}

/// Writes rows (any order) as CSV, with the header.
fn write_rows(path: &Path, rows: &[Row]) -> Result<(), String> {
    let tmp = crate::log::temporary_beside(path);
    let mut w = csv::Writer::from_path(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    w.write_record(header()).map_err(|e| e.to_string())?;
    for row in rows {
        w.write_record(record(row)).map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| e.to_string())?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// The K-th of N disjoint, deterministic slices of a grid: the runs whose index is K mod N.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K, from 0.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("--shard {s}: give K/N with 0 ≤ K < N, for example 0/4");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl Shard {
    /// Whether this shard runs grid point `index`.
    pub fn owns(&self, index: usize) -> bool {
        index % self.count == self.index
    }
}

/// Runs the sweep on `threads` worker threads (0: all cores) into `out`: `sweep.csv`, appended
/// as runs finish and rewritten in grid order at the end, and the figure of the metric. With
/// `resume`, the finished rows of an earlier, interrupted sweep in `out` are kept and only the
/// others run. A signal (Ctrl-C, SIGTERM) stops the sweep: its finished rows are kept in grid
/// order and the error says how to resume.
pub fn run_sweep(
    sweep: &Sweep,
    out: &Path,
    threads: usize,
    progress: bool,
) -> Result<Vec<Row>, SweepError> {
    run_sweep_with(sweep, out, threads, progress, false, None)
}

/// [`run_sweep`], resuming an interrupted sweep when `resume` is set, and running only the
/// grid points of `shard` (without the figure, which `merge` draws) when one is given.
pub fn run_sweep_with(
    sweep: &Sweep,
    out: &Path,
    threads: usize,
    progress: bool,
    resume: bool,
    shard: Option<Shard>,
) -> Result<Vec<Row>, SweepError> {
    std::fs::create_dir_all(out)
        .map_err(|e| SweepError::Output(format!("{}: {e}", out.display())))?;
    sweep.write_definition(out)?;
    let csv_path = out.join("sweep.csv");
    let grid = sweep.variations();
    let all: Vec<Variation> = grid
        .iter()
        .filter(|v| shard.is_none_or(|s| s.owns(v.index)))
        .cloned()
        .collect();
    let done = if resume {
        finished_rows(&csv_path, &grid).map_err(SweepError::Output)?
    } else {
        Vec::new()
    };
    // The live file starts with the rows kept, so an interruption now loses nothing either.
    write_rows(&csv_path, &done).map_err(SweepError::Output)?;
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&csv_path)
        .map_err(|e| SweepError::Output(format!("{}: {e}", csv_path.display())))?;
    let live = Mutex::new(csv::Writer::from_writer(file));
    let variations: Vec<Variation> = all
        .iter()
        .filter(|v| !done.iter().any(|r| r.variation.index == v.index))
        .cloned()
        .collect();
    use std::io::IsTerminal;
    let lines = progress && !std::io::stderr().is_terminal();
    let finished = std::sync::atomic::AtomicUsize::new(0);
    let last_line = Mutex::new(std::time::Instant::now());
    let bar = (progress && !lines).then(|| {
        let bar = indicatif::ProgressBar::new(variations.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "sweep [{bar:40}] {pos}/{len} runs ({eta} left)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SweepError::Output(format!("cannot start the worker threads: {e}")))?;
    let mut rows: Vec<Row> = pool.install(|| {
        variations
            .par_iter()
            .filter(|_| !crate::simulation::interrupt::interrupted())
            .map(|v| {
                let row = sweep.run_one(v);
                if let Ok(mut w) = live.lock() {
                    // A row that cannot be written now is still in the final file.
                    let _ = w.write_record(record(&row));
                    let _ = w.flush();
                }
                if let Some(bar) = &bar {
                    bar.inc(1);
                }
                let n = finished.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
                if let (true, Ok(mut last)) = (lines, last_line.lock()) {
                    if last.elapsed().as_secs_f64() >= 5.0 || n == variations.len() {
                        *last = std::time::Instant::now();
                        eprintln!("sweep: {n} of {} runs finished", variations.len());
                    }
                }
                row
            })
            .collect()
    });
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    rows.retain(|r| !r.interrupted());
    rows.extend(done);
    rows.sort_by_key(|r| r.variation.index);
    write_rows(&csv_path, &rows).map_err(SweepError::Output)?;
    if rows.len() < all.len() {
        return Err(SweepError::Output(format!(
            "the sweep was interrupted: {} of {} runs finished, kept in {}; run the same command \
             with --resume to run the others",
            rows.len(),
            all.len(),
            csv_path.display()
        )));
    }
    if shard.is_none() {
        save(&figure(sweep, &rows), out).map_err(SweepError::Output)?;
    }
    Ok(rows)
}

impl Sweep {
    /// Writes the sweep's definition into `out/sweep.toml`, with the scenario's path absolute,
    /// so that `merge` (and a rerun) can find everything from the output folder alone.
    fn write_definition(&self, out: &Path) -> Result<(), SweepError> {
        let mut config = self.config.clone();
        let scenario = Path::new(&self.base.1);
        config.scenario = std::fs::canonicalize(scenario).unwrap_or_else(|_| scenario.into());
        let text = toml::to_string(&config).map_err(|e| SweepError::Output(e.to_string()))?;
        crate::log::write_atomic(
            &out.join("sweep.toml"),
            format!("# written by mobman sweep: the sweep these rows belong to\n{text}").as_bytes(),
        )
        .map_err(SweepError::Output)
    }
}

/// Joins the rows of shard folders (each written by `mobman sweep --shard K/N`) into `out`:
/// the `sweep.csv` and figure that the whole sweep on one machine gives. Every grid point must
/// be in exactly one shard.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Vec<Row>, SweepError> {
    let first = dirs
        .first()
        .ok_or_else(|| SweepError::Output("merge: name the shard folders".into()))?;
    let sweep = Sweep::load(&first.join("sweep.toml"))?;
    let grid = sweep.variations();
    let mut rows: Vec<Row> = Vec::with_capacity(grid.len());
    for dir in dirs {
        let other = Sweep::load(&dir.join("sweep.toml"))?;
        if other.config != sweep.config {
            return Err(SweepError::Output(format!(
                "{}: a shard of another sweep than {}'s",
                dir.display(),
                first.display()
            )));
        }
        let path = dir.join("sweep.csv");
        if !path.exists() {
            return Err(SweepError::Output(format!(
                "{}: no sweep.csv",
                dir.display()
            )));
        }
        rows.extend(finished_rows(&path, &grid).map_err(SweepError::Output)?);
    }
    rows.sort_by_key(|r| r.variation.index);
    let duplicate = rows
        .windows(2)
        .find(|w| w[0].variation.index == w[1].variation.index);
    if let Some(w) = duplicate {
        return Err(SweepError::Output(format!(
            "run {} is in two shards; merge the shards of one --shard K/N split",
            w[0].variation.index
        )));
    }
    let missing: Vec<String> = grid
        .iter()
        .filter(|v| !rows.iter().any(|r| r.variation.index == v.index))
        .map(|v| v.index.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Output(format!(
            "runs {} are in no shard (an unfinished shard? rerun it with --resume)",
            missing.join(", ")
        )));
    }
    std::fs::create_dir_all(out)
        .map_err(|e| SweepError::Output(format!("{}: {e}", out.display())))?;
    sweep.write_definition(out)?;
    write_rows(&out.join("sweep.csv"), &rows).map_err(SweepError::Output)?;
    save(&figure(&sweep, &rows), out).map_err(SweepError::Output)?;
    Ok(rows)
}

/// A Slurm job array of `shards` tasks, one shard each, and a merge job that depends on it:
/// writes `array.sh`, `merge.sh` and `submit.sh` into `out/slurm` and returns the folder.
/// `mobman` is the path of the binary the jobs run.
pub fn slurm_scripts(
    sweep_file: &Path,
    out: &Path,
    shards: usize,
    mobman: &Path,
) -> Result<PathBuf, SweepError> {
    let dir = out.join("slurm");
    std::fs::create_dir_all(&dir)
        .map_err(|e| SweepError::Output(format!("{}: {e}", dir.display())))?;
    let absolute = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (sweep_file, out, mobman) = (absolute(sweep_file), absolute(out), absolute(mobman));
    let array = format!(
        "#!/bin/bash\n\
         #SBATCH --job-name=mobman-sweep\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --output={out}/slurm/shard_%a.log\n\
         # One shard of the sweep per task; `--resume` lets a requeued task keep its rows.\n\
         exec {mobman} sweep {sweep} --shard ${{SLURM_ARRAY_TASK_ID}}/{shards} \\\n  \
         --out {out}/shard_${{SLURM_ARRAY_TASK_ID}} --threads ${{SLURM_CPUS_PER_TASK:-0}} --resume\n",
        last = shards.saturating_sub(1),
        out = out.display(),
        mobman = mobman.display(),
        sweep = sweep_file.display(),
    );
    let shard_dirs: Vec<String> = (0..shards)
        .map(|k| format!("{}/shard_{k}", out.display()))
        .collect();
    let merge = format!(
        "#!/bin/bash\n\
         #SBATCH --job-name=mobman-merge\n\
         #SBATCH --output={out}/slurm/merge.log\n\
         exec {mobman} sweep merge {dirs} --out {out}\n",
        out = out.display(),
        mobman = mobman.display(),
        dirs = shard_dirs.join(" "),
    );
    let submit = format!(
        "#!/bin/bash\n\
         # Submits the shards as a job array and the merge as a job that waits for all of them.\n\
         set -euo pipefail\n\
         array=$(sbatch --parsable {dir}/array.sh)\n\
         sbatch --parsable --dependency=afterok:${{array}} {dir}/merge.sh\n",
        dir = dir.display(),
    );
    for (name, text) in [
        ("array.sh", array),
        ("merge.sh", merge),
        ("submit.sh", submit),
    ] {
        let path = dir.join(name);
        crate::log::write_atomic(&path, text.as_bytes()).map_err(SweepError::Output)?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755));
        }
    }
    Ok(dir)
}

/// The metric against the x value, one line per combination of the other swept values.
pub fn figure(sweep: &Sweep, rows: &[Row]) -> Figure {
    let g = &sweep.config.grid;
    let x_name = sweep.config.x.clone().unwrap_or_else(|| {
        [
            ("mu", g.mu.len()),
            ("speed", g.speed.len()),
            ("payload", g.payload.len()),
        ]
        .iter()
        .find(|(_, n)| *n > 1)
        .map_or("mu", |(name, _)| name)
        .to_string()
    });
    let x_of = |v: &Variation| match x_name.as_str() {
        "speed" => v.speed,
        "payload" => v.payload,
        "gain_scale" => v.gain_scale,
        _ => v.mu.unwrap_or(f64::NAN),
    };
    let metric = METRICS
        .iter()
        .position(|m| *m == sweep.config.metric)
        .unwrap_or(0);
    // Lengths in mm on the figure; times and slip speeds as they are.
    let (unit, scale) = METRIC_UNITS[metric];
    // One line per combination of the other swept values: colour by all but the plant, the
    // second plant dashed.
    let others = |v: &Variation| {
        let mut parts = Vec::new();
        if x_name != "mu" && g.mu.len() > 1 {
            parts.push(format!("μ {}", v.mu.unwrap_or(f64::NAN)));
        }
        if x_name != "speed" && g.speed.len() > 1 {
            parts.push(format!("×{}", v.speed));
        }
        if x_name != "payload" && g.payload.len() > 1 {
            parts.push(format!("{} kg", v.payload));
        }
        if let Some(p) = v.platform.filter(|_| g.platform.len() > 1) {
            parts.push(p.name().replace('_', " "));
        }
        if x_name != "gain_scale" && g.gain_scale.len() > 1 {
            parts.push(format!("gains ×{}", v.gain_scale));
        }
        parts.join(", ")
    };
    let plants = or_keep(&g.plant, PlantKind::Analytic);
    let mut keys: Vec<String> = Vec::new();
    let mut series: Vec<Series> = Vec::new();
    for row in rows.iter().filter(|r| r.failure.is_none()) {
        let v = &row.variation;
        let value = row.metrics[metric] * scale;
        if !(value > 0.0 && value.is_finite()) {
            continue;
        }
        let key = others(v);
        let colour = keys.iter().position(|k| *k == key).unwrap_or_else(|| {
            keys.push(key.clone());
            keys.len() - 1
        });
        let label = format!("{} {key}", v.plant.name()).trim().to_string();
        let point = (x_of(v), value.log10());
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
        x_label: x_name.clone(),
        y_label: format!("log10 {} {unit}", sweep.config.metric),
        series,
        equal_axes: false,
    }
}
