//! Sweeps: a grid of variations of one scenario, run in parallel (rayon), one summary row per
//! run in `sweep.csv`, and a figure of a chosen metric against a swept value.
//!
//! - this file: the sweep file ([`SweepFile`], [`Grid`]) and its grid points ([`Variation`]);
//! - `table`: a run's metrics ([`Metrics`]) and `sweep.csv`, read and written by column name;
//! - `cluster`: running a sweep on all cores, in shards, their merge and Slurm job scripts;
//! - [`figure()`]: the metric against a swept value.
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
//! grade = [0.0, 0.1, 0.2]                   # the ground's grade ([terrain] grade; rise over run)
//! ```
//!
//! A run that fails or diverges is a row with its reason, never the end of the sweep. Rows are
//! appended to `sweep.csv` as they finish (an interrupted sweep keeps them); when the sweep
//! ends the file is rewritten in grid order, so it is the same whatever the thread count.

mod cluster;
mod figure;
mod table;

pub use cluster::{merge, run_sweep, run_sweep_with, slurm_scripts, Shard};
pub use figure::{figure, save_figure};
pub use table::{read_rows, write_rows, Metrics, Row, RowFailure, TableError};

use crate::controller::{ControllerConfig, PlatformLawKind};
use crate::diagnostics::{closest, toml_message};
use crate::plant::PlantKind;
use crate::simulation::{FailureKind, Scenario, ScenarioFile};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
    /// The ground's grade, rise over run (the scenario's `[terrain] grade`, its table made where
    /// the file has none; the direction stays the file's `uphill`, else +x).
    #[serde(default)]
    pub grade: Vec<f64>,
}

/// A sweep file.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The scenario varied, relative to the sweep file.
    pub scenario: PathBuf,
    /// The metric plotted (a column of `sweep.csv`, a field of [`Metrics`]).
    #[serde(default = "default_metric")]
    pub metric: String,
    /// The swept value on the figure's x axis (default: the first with more than one value).
    pub x: Option<SweptAxis>,
    /// The grid.
    #[serde(default)]
    pub grid: Grid,
}

fn default_metric() -> String {
    "rms_error".to_string()
}

/// A swept value that can be a figure's x axis (`x = "mu"` in a sweep file).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SweptAxis {
    /// Floor friction μ.
    Mu,
    /// Speed scale.
    Speed,
    /// Payload, kg.
    Payload,
    /// Gain scale.
    GainScale,
    /// The ground's grade.
    Grade,
}

impl SweptAxis {
    /// Every axis, in the order the figure picks a default from.
    pub const ALL: [SweptAxis; 5] = [
        SweptAxis::Mu,
        SweptAxis::Speed,
        SweptAxis::Payload,
        SweptAxis::GainScale,
        SweptAxis::Grade,
    ];

    /// Its name in a sweep file and in `sweep.csv` (`gain_scale`).
    pub fn name(self) -> &'static str {
        match self {
            SweptAxis::Mu => "mu",
            SweptAxis::Speed => "speed",
            SweptAxis::Payload => "payload",
            SweptAxis::GainScale => "gain_scale",
            SweptAxis::Grade => "grade",
        }
    }

    /// How many values the grid gives this axis.
    pub fn count(self, grid: &Grid) -> usize {
        match self {
            SweptAxis::Mu => grid.mu.len(),
            SweptAxis::Speed => grid.speed.len(),
            SweptAxis::Payload => grid.payload.len(),
            SweptAxis::GainScale => grid.gain_scale.len(),
            SweptAxis::Grade => grid.grade.len(),
        }
    }

    /// Its value at a grid point (NaN for μ and the grade where they are not swept).
    pub fn value(self, v: &Variation) -> f64 {
        match self {
            SweptAxis::Mu => v.mu.unwrap_or(f64::NAN),
            SweptAxis::Speed => v.speed,
            SweptAxis::Payload => v.payload,
            SweptAxis::GainScale => v.gain_scale,
            SweptAxis::Grade => v.grade.unwrap_or(f64::NAN),
        }
    }
}

/// One point of the grid: a row's first columns in `sweep.csv`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
    /// The ground's grade, if swept (the last of the grid's columns: a `sweep.csv` written
    /// before it existed reads as not swept).
    #[serde(default)]
    pub grade: Option<f64>,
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
    #[error(transparent)]
    Output(#[from] crate::log::FileError),
    /// `sweep.csv` could not be read or written.
    #[error(transparent)]
    Table(#[from] table::TableError),
    /// The figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// `--resume` found rows of another sweep in the output folder.
    #[error(
        "{file}: run {run} is not the same grid point as in this sweep file; it was written by \
         another sweep: give another --out, or drop --resume"
    )]
    OtherSweep {
        /// The `sweep.csv`.
        file: String,
        /// The run that differs.
        run: usize,
    },
    /// The shard folders given to `merge` are not the shards of one split.
    #[error("merge: {reason}")]
    Shards {
        /// What is wrong with them.
        reason: String,
    },
    /// The worker threads could not start.
    #[error("cannot start the worker threads: {reason}")]
    Threads {
        /// The thread pool's message.
        reason: String,
    },
    /// The sweep or its split is beyond a stated limit ([`crate::safety::budget`]).
    #[error("{file}: {source}")]
    TooLarge {
        /// The sweep file.
        file: String,
        /// The limit passed.
        source: crate::safety::budget::OverBudget,
    },
    /// A signal stopped the sweep; its finished rows are kept.
    #[error(
        "the sweep was interrupted: {finished} of {total} runs finished, kept in {file}; run the \
         same command with --resume to run the others"
    )]
    Interrupted {
        /// Runs finished.
        finished: usize,
        /// Runs of the sweep (or shard).
        total: usize,
        /// The `sweep.csv` that keeps them.
        file: String,
    },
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
    /// Reads a sweep file and its scenario (checked once as it stands), refusing a grid of more
    /// than [`crate::safety::budget::MAX_SWEEP_POINTS`] points.
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        Self::load_with(path, false)
    }

    /// [`Sweep::load`]; with `allow_large`, a grid of any size that can be counted.
    pub fn load_with(path: &Path, allow_large: bool) -> Result<Self, SweepError> {
        let file = path.display().to_string();
        let text =
            crate::safety::files::read_input(path, "a sweep").map_err(|e| SweepError::File {
                file: file.clone(),
                message: format!("cannot read the sweep: {e}"),
            })?;
        let config: SweepFile = toml::from_str(&text).map_err(|e| SweepError::File {
            file: file.clone(),
            message: toml_message(&text, &e),
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let scenario_path = dir.join(&config.scenario);
        let scenario_file = scenario_path.display().to_string();
        let scenario_text = crate::safety::files::read_input(&scenario_path, "a scenario")
            .map_err(|e| SweepError::File {
                file: file.clone(),
                message: format!("scenario = {}: cannot read it: {e}", scenario_file),
            })?;
        let base = ScenarioFile::parse(&scenario_text).map_err(|e| SweepError::File {
            file: scenario_file.clone(),
            message: e.message,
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
        sweep.check_size(allow_large)?;
        Ok(sweep)
    }

    /// The number of grid points, counted without making them (`None` past `u64`).
    pub fn points(&self) -> Option<u64> {
        let g = &self.config.grid;
        crate::safety::budget::grid_points(&[
            g.plant.len(),
            g.mu.len(),
            g.speed.len(),
            g.payload.len(),
            g.platform.len(),
            g.gain_scale.len(),
            g.grade.len(),
        ])
    }

    /// Refuses a grid beyond [`crate::safety::budget::MAX_SWEEP_POINTS`] (unless `allow_large`)
    /// or beyond what memory can count.
    fn check_size(&self, allow_large: bool) -> Result<(), SweepError> {
        use crate::safety::budget::{OverBudget, MAX_SWEEP_POINTS, MAX_SWEEP_POINTS_ALLOWED};
        let limit = if allow_large {
            MAX_SWEEP_POINTS_ALLOWED
        } else {
            MAX_SWEEP_POINTS
        };
        match self.points() {
            Some(n) if n <= limit => Ok(()),
            n => Err(SweepError::TooLarge {
                file: self.file.clone(),
                source: OverBudget {
                    what: "the grid".into(),
                    amount: n.map_or("more than 2^64 points".into(), |n| format!("{n} points")),
                    limit: format!("{limit} points"),
                    remedy: if allow_large || n.is_none() {
                        "split it into several sweep files".into()
                    } else {
                        "give --allow-large to run it anyway (each point is a run), or split it"
                            .into()
                    },
                },
            }),
        }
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
        if g.grade.iter().any(|s| !(s.is_finite() && s.abs() <= 1.0)) {
            return bad("[grid] grade: give grades as rise over run, |grade| ≤ 1 (45°)".into());
        }
        if !g.platform.is_empty()
            && !matches!(self.base.0.controller, ControllerConfig::Interaction { .. })
        {
            return bad(
                "[grid] platform: the scenario's controller is not the interaction controller"
                    .into(),
            );
        }
        let names = Metrics::names();
        if !names.contains(&self.config.metric) {
            return bad(format!(
                "metric = \"{}\" is not a metric of sweep.csv ({}){}",
                self.config.metric,
                names.join(", "),
                closest(&self.config.metric, names.iter().map(String::as_str))
            ));
        }
        Ok(())
    }

    /// Every grid point, in grid order (plant slowest, then μ, grade, speed, payload, platform,
    /// gains).
    pub fn variations(&self) -> Vec<Variation> {
        let g = &self.config.grid;
        let grades: Vec<Option<f64>> = g.grade.iter().map(|&a| Some(a)).collect();
        let mut out = Vec::new();
        for plant in or_keep(&g.plant, PlantKind::Analytic) {
            for (mu, grade) in or_keep(&g.mu.iter().map(|&m| Some(m)).collect::<Vec<_>>(), None)
                .into_iter()
                .flat_map(|mu| or_keep(&grades, None).into_iter().map(move |a| (mu, a)))
            {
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
                                    grade,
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
            c.plants.set_friction(mu);
        }
        if v.speed != 1.0 {
            c.trajectory.scale_speed(v.speed);
            c.simulation.duration /= v.speed;
            c.controller.scale_speed(v.speed);
        }
        if let (Some(p), ControllerConfig::Interaction { platform, .. }) =
            (v.platform, &mut c.controller)
        {
            *platform = p;
        }
        if v.gain_scale != 1.0 {
            c.controller.scale_gains(v.gain_scale);
        }
        if let Some(grade) = v.grade {
            c.terrain.get_or_insert_with(Default::default).grade = grade;
        }
        let mut scenario = Scenario::from_config(c, file, dir)?;
        if v.payload > 0.0 {
            scenario.add_payload(v.payload);
        }
        Ok(scenario)
    }

    /// Runs one grid point; a failure is a row with its reason.
    pub fn run_one(&self, v: &Variation) -> Row {
        match self.scenario(v).and_then(|s| s.run_summary(v.plant)) {
            Ok(o) => Row {
                variation: v.clone(),
                metrics: Metrics::of(&o.summary),
                failure: o.summary.failure.as_ref().map(RowFailure::of),
            },
            Err(e) => Row {
                variation: v.clone(),
                metrics: Metrics::default(),
                failure: Some(RowFailure {
                    kind: FailureKind::Setup,
                    message: e.to_string(),
                }),
            },
        }
    }
}
