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
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The swept values; an empty list keeps the scenario's own.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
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
#[derive(Clone, Debug, Deserialize, PartialEq)]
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
            .and_then(|s| s.run(v.plant, false))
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

/// Every feedback loop `g` times faster: position gains times g², rate gains times g.
fn scale_gains(controller: &mut ControllerConfig, g: f64) {
    let times = |v: &mut [f64], k: f64| v.iter_mut().for_each(|x| *x *= k);
    match controller {
        ControllerConfig::IoLinearization { k1, k2, .. } => {
            times(k1, g);
            times(k2, g * g);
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

/// Writes rows (any order) as CSV, with the header.
fn write_rows(path: &Path, rows: &[Row]) -> Result<(), String> {
    let tmp = path.with_extension("csv.tmp");
    let mut w = csv::Writer::from_path(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    w.write_record(header()).map_err(|e| e.to_string())?;
    for row in rows {
        w.write_record(record(row)).map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| e.to_string())?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs the sweep on `threads` worker threads (0: all cores) into `out`: `sweep.csv`, appended
/// as runs finish and rewritten in grid order at the end, and the figure of the metric.
pub fn run_sweep(
    sweep: &Sweep,
    out: &Path,
    threads: usize,
    progress: bool,
) -> Result<Vec<Row>, SweepError> {
    std::fs::create_dir_all(out)
        .map_err(|e| SweepError::Output(format!("{}: {e}", out.display())))?;
    let csv_path = out.join("sweep.csv");
    let file = std::fs::File::create(&csv_path)
        .map_err(|e| SweepError::Output(format!("{}: {e}", csv_path.display())))?;
    let live = Mutex::new(csv::Writer::from_writer(file));
    if let Ok(mut w) = live.lock() {
        w.write_record(header())
            .and_then(|_| w.flush().map_err(csv::Error::from))
            .map_err(|e| SweepError::Output(e.to_string()))?;
    }
    let variations = sweep.variations();
    let bar = progress.then(|| {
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
                row
            })
            .collect()
    });
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    rows.sort_by_key(|r| r.variation.index);
    write_rows(&csv_path, &rows).map_err(SweepError::Output)?;
    save(&figure(sweep, &rows), out).map_err(SweepError::Output)?;
    Ok(rows)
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
    let scale = if sweep.config.metric.contains("time")
        || sweep.config.metric == "duration"
        || sweep.config.metric.starts_with("slip")
    {
        1.0
    } else {
        1e3
    };
    let unit = if scale == 1e3 {
        "[mm]"
    } else if sweep.config.metric.starts_with("slip") {
        "[m/s]"
    } else {
        "[s]"
    };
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
