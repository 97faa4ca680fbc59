//! The simulation loop (the only code that knows both a plant and a controller), its log and
//! its summary metrics.
//!
//! Each control period: sense → desired point → controller → torque limit check → apply →
//! `substeps` plant steps. One log row is written per control step, at the time the torques are
//! computed. The log is deterministic: the same scenario gives bit-identical rows on one machine.

pub mod scenario;

pub use scenario::{Scenario, ScenarioError, ScenarioFile};

use crate::controller::Controller;
use crate::plant::{Analytic, Plant};
use crate::trajectory::Trajectory;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// A run's log: named columns, one row per control step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Log {
    /// Column names (`t`, coordinates, `<name>_rate`, `tau_<joint>`, `ee_*`, controller signals,
    /// plant signals).
    pub columns: Vec<String>,
    /// Rows of values.
    pub rows: Vec<Vec<f64>>,
}

impl Log {
    /// Index of a column.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The values of a column.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.column_index(name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }

    /// Writes the log as CSV.
    pub fn write_csv(&self, path: &Path) -> Result<(), std::io::Error> {
        let mut writer = csv::Writer::from_path(path).map_err(std::io::Error::other)?;
        writer
            .write_record(&self.columns)
            .map_err(std::io::Error::other)?;
        for row in &self.rows {
            writer
                .write_record(row.iter().map(|x| format!("{x}")))
                .map_err(std::io::Error::other)?;
        }
        writer.flush()
    }

    /// Reads a CSV log written by [`Log::write_csv`].
    pub fn read_csv(path: &Path) -> Result<Self, String> {
        let file = path.display().to_string();
        let mut reader = csv::Reader::from_path(path)
            .map_err(|e| format!("{file}: cannot read the log: {e}"))?;
        let columns: Vec<String> = reader
            .headers()
            .map_err(|e| format!("{file}: bad CSV header: {e}"))?
            .iter()
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for (i, record) in reader.records().enumerate() {
            let record = record.map_err(|e| format!("{file}: row {}: {e}", i + 2))?;
            let row: Result<Vec<f64>, _> = record.iter().map(str::parse::<f64>).collect();
            rows.push(row.map_err(|e| format!("{file}: row {}: {e}", i + 2))?);
        }
        Ok(Self { columns, rows })
    }
}

/// Metrics of a run (`summary.json`).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Plant name.
    pub plant: String,
    /// Simulated time reached, s.
    pub duration: f64,
    /// Control steps logged.
    pub control_steps: usize,
    /// Plant step, s.
    pub plant_step: f64,
    /// Control period, s.
    pub control_period: f64,
    /// Wheel joints (reduced coordinates 1 and 2).
    pub wheel_joints: Vec<String>,
    /// Arm joints.
    pub arm_joints: Vec<String>,
    /// RMS of |e| over the run, m.
    pub rms_error: f64,
    /// RMS of each error component, m.
    pub rms_error_xyz: [f64; 3],
    /// RMS of each error component over the first quarter of the run, m.
    pub rms_error_early_xyz: [f64; 3],
    /// RMS of each error component over the last quarter of the run, m.
    pub rms_error_late_xyz: [f64; 3],
    /// Largest |e|, m.
    pub max_error: f64,
    /// |e| at the end, m.
    pub final_error: f64,
    /// First time after which |e| stays below 1 mm, s (none if it never does).
    pub convergence_time_1mm: Option<f64>,
    /// First time after which |e| stays below 10 mm, s (none if it never does).
    pub convergence_time_10mm: Option<f64>,
    /// Largest |τ| per joint, N m.
    pub max_torque: BTreeMap<String, f64>,
    /// Largest |τ'| per joint (difference quotient between control steps), N m/s.
    pub max_torque_rate: BTreeMap<String, f64>,
    /// RMS distance between the platform's look-ahead point and its set point over the last
    /// three quarters of the run, m (interaction controller only).
    pub platform_tracking_rms: Option<f64>,
    /// Largest |â| over the run (adaptive controller only).
    pub max_estimate_norm: Option<f64>,
    /// â at the end (adaptive controller only).
    pub final_estimate: Option<Vec<f64>>,
    /// Per wheel of a contact plant: RMS and largest contact-point slip speed (m/s) and the
    /// fraction of control steps it was sliding.
    pub slip: BTreeMap<String, WheelSlipSummary>,
    /// Why the run stopped early, if it did.
    pub failure: Option<String>,
}

/// Slip of one wheel over a run.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct WheelSlipSummary {
    /// RMS of the contact point's speed, m/s.
    pub rms: f64,
    /// Largest contact point speed, m/s.
    pub max: f64,
    /// Fraction of control steps with the wheel sliding.
    pub sliding_fraction: f64,
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for v in values {
        sum += v * v;
        n += 1;
    }
    if n == 0 {
        0.0
    } else {
        (sum / n as f64).sqrt()
    }
}

impl Summary {
    /// Metrics computed from a log.
    pub fn from_log(
        log: &Log,
        scenario: &str,
        plant: &str,
        reduced: &[String],
        arm: &[String],
        period: f64,
        step: f64,
    ) -> Self {
        let get = |name: &str| log.column(name).unwrap_or_default();
        let t = get("t");
        let e: Vec<[f64; 3]> = {
            let (x, y, z) = (get("ee_err_x"), get("ee_err_y"), get("ee_err_z"));
            (0..x.len()).map(|i| [x[i], y[i], z[i]]).collect()
        };
        let norm = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let n = e.len();
        let quarter = (n / 4).max(1).min(n);
        let component =
            |range: std::ops::Range<usize>, k: usize| rms(e[range].iter().map(|v| v[k]));
        let settles_below = |bound: f64| -> Option<f64> {
            match (0..n).rev().find(|&i| norm(&e[i]) >= bound) {
                Some(i) if i + 1 < n => Some(t[i + 1]),
                Some(_) => None,
                None => t.first().copied(),
            }
        };
        let mut max_torque = BTreeMap::new();
        let mut max_torque_rate = BTreeMap::new();
        for name in reduced {
            let tau = get(&format!("tau_{name}"));
            max_torque.insert(
                name.clone(),
                tau.iter().fold(0.0_f64, |m, x| m.max(x.abs())),
            );
            let rate = tau
                .windows(2)
                .fold(0.0_f64, |m, w| m.max(((w[1] - w[0]) / period).abs()));
            max_torque_rate.insert(name.clone(), rate);
        }
        let platform_tracking_rms = match (
            log.column("set_point_x"),
            log.column("set_point_y"),
            log.column("look_ahead_x"),
            log.column("look_ahead_y"),
        ) {
            (Some(sx), Some(sy), Some(lx), Some(ly)) => {
                let start = n / 4;
                Some(rms((start..n).map(|i| {
                    ((sx[i] - lx[i]).powi(2) + (sy[i] - ly[i]).powi(2)).sqrt()
                })))
            }
            _ => None,
        };
        let estimates: Vec<Vec<f64>> = (1..)
            .map_while(|i| log.column(&format!("a_hat_{i}")))
            .collect();
        let (max_estimate_norm, final_estimate) = if estimates.is_empty() {
            (None, None)
        } else {
            let norm_at = |i: usize| estimates.iter().map(|c| c[i] * c[i]).sum::<f64>().sqrt();
            let max = (0..n).map(norm_at).fold(0.0, f64::max);
            (
                Some(max),
                n.checked_sub(1)
                    .map(|last| estimates.iter().map(|c| c[last]).collect()),
            )
        };
        let mut slip = BTreeMap::new();
        for wheel in log
            .columns
            .iter()
            .filter_map(|c| c.strip_prefix("slip_long_"))
        {
            if let (Some(long), Some(lat), Some(sliding)) = (
                log.column(&format!("slip_long_{wheel}")),
                log.column(&format!("slip_lat_{wheel}")),
                log.column(&format!("sliding_{wheel}")),
            ) {
                let speed: Vec<f64> = long
                    .iter()
                    .zip(&lat)
                    .map(|(a, b)| (a * a + b * b).sqrt())
                    .collect();
                slip.insert(
                    wheel.to_string(),
                    WheelSlipSummary {
                        rms: rms(speed.iter().copied()),
                        max: speed.iter().copied().fold(0.0, f64::max),
                        sliding_fraction: sliding.iter().filter(|&&x| x > 0.5).count() as f64
                            / n.max(1) as f64,
                    },
                );
            }
        }
        Summary {
            slip,
            platform_tracking_rms,
            max_estimate_norm,
            final_estimate,
            scenario: scenario.to_string(),
            plant: plant.to_string(),
            duration: t.last().copied().unwrap_or(0.0),
            control_steps: n,
            plant_step: step,
            control_period: period,
            wheel_joints: reduced.iter().take(2).cloned().collect(),
            arm_joints: arm.to_vec(),
            rms_error: rms(e.iter().map(norm)),
            rms_error_xyz: [0, 1, 2].map(|k| component(0..n, k)),
            rms_error_early_xyz: [0, 1, 2].map(|k| component(0..quarter, k)),
            rms_error_late_xyz: [0, 1, 2].map(|k| component(n - quarter..n, k)),
            max_error: e.iter().map(norm).fold(0.0, f64::max),
            final_error: e.last().map_or(0.0, norm),
            convergence_time_1mm: settles_below(1e-3),
            convergence_time_10mm: settles_below(1e-2),
            max_torque,
            max_torque_rate,
            failure: None,
        }
    }
}

/// The outcome of a run: the log so far, and why it stopped early if it did.
pub struct RunOutcome {
    /// The log.
    pub log: Log,
    /// The metrics.
    pub summary: Summary,
}

/// Runs a controller on a plant along a trajectory. Never panics on a failure of the run: the
/// log up to the failure is kept and the reason is in `summary.failure`.
#[allow(clippy::too_many_arguments)]
pub fn run_loop(
    plant: &mut dyn Plant,
    controller: &mut dyn Controller,
    trajectory: &Trajectory,
    duration: f64,
    substeps: usize,
    torque_limit: Option<f64>,
    scenario: &str,
    arm: &[String],
    progress: bool,
) -> RunOutcome {
    let period = plant.step_size() * substeps as f64;
    let steps = (duration / period).round() as usize;
    let coordinate_names = plant.coordinate_names().to_vec();
    let reduced = plant.reduced_names().to_vec();
    let mut columns = vec!["t".to_string()];
    columns.extend(coordinate_names.iter().cloned());
    columns.extend(coordinate_names.iter().map(|c| format!("{c}_rate")));
    columns.extend(reduced.iter().map(|c| format!("tau_{c}")));
    for prefix in ["ee", "ee_des", "ee_err"] {
        for axis in ["x", "y", "z"] {
            columns.push(format!("{prefix}_{axis}"));
        }
    }
    columns.extend(controller.signal_names());
    columns.extend(plant.signal_names());
    let mut log = Log {
        columns,
        rows: Vec::with_capacity(steps + 1),
    };
    let bar = if progress && duration > 1.0 {
        let bar = indicatif::ProgressBar::new(steps as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg} [{bar:40}] {pos}/{len} control steps ({eta} left)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_message(format!("{scenario} on {}", plant.name()));
        Some(bar)
    } else {
        None
    };
    let mut failure = None;
    for k in 0..=steps {
        let sensed = plant.sense();
        let t = sensed.time;
        let desired = trajectory.at(t);
        let tau = match controller.control(&sensed, &desired, period) {
            Ok(tau) => tau,
            Err(e) => {
                failure = Some(e.to_string());
                break;
            }
        };
        let ee = plant.end_effector_position().unwrap_or_default();
        let mut row = Vec::with_capacity(log.columns.len());
        row.push(t);
        row.extend(sensed.q.iter());
        row.extend(sensed.v.iter());
        row.extend(tau.iter());
        row.extend(ee.iter());
        row.extend(desired.position.iter());
        row.extend((ee - desired.position).iter());
        row.extend(controller.signals());
        row.extend(plant.signals());
        log.rows.push(row);
        if let Some(limit) = torque_limit {
            if let Some((i, value)) = tau.iter().enumerate().find(|(_, x)| x.abs() > limit) {
                failure = Some(format!(
                    "at t = {t:.4} s the controller asks {value:.3} N m of {}, beyond the scenario's \
                     torque_limit {limit} N m, at {}",
                    reduced[i],
                    crate::controller::configuration(&coordinate_names, &sensed.q)
                ));
                break;
            }
        }
        if k == steps {
            break;
        }
        if let Err(e) = plant.set_torques(tau.as_slice()) {
            failure = Some(e.to_string());
            break;
        }
        let mut stepped = Ok(());
        for _ in 0..substeps {
            stepped = plant.step();
            if stepped.is_err() {
                break;
            }
        }
        if let Err(e) = stepped {
            failure = Some(e.to_string());
            break;
        }
        if let Some(bar) = &bar {
            if k % 100 == 0 {
                bar.set_position(k as u64);
            }
        }
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let mut summary = Summary::from_log(
        &log,
        scenario,
        plant.name(),
        &reduced,
        arm,
        period,
        plant.step_size(),
    );
    summary.failure = failure;
    RunOutcome { log, summary }
}

/// Builds the named plant for a scenario.
pub fn make_plant(scenario: &Scenario, plant: &str) -> Result<Box<dyn Plant>, ScenarioError> {
    let s = &scenario.config.simulation;
    let invalid = |message: String| ScenarioError::Invalid {
        file: scenario.file.clone(),
        message,
    };
    Ok(match plant {
        "analytic" => Box::new(
            Analytic::new(
                scenario.plant_model.clone(),
                scenario.q0.clone(),
                scenario.nu0.clone(),
                s.plant_step,
            )
            .map_err(|e| invalid(e.to_string()))?,
        ),
        "rapier" => Box::new(
            crate::plant::Rapier::new(
                &scenario.description,
                scenario.plant_model.clone(),
                &scenario.q0,
                &scenario.nu0,
                s.plant_step,
                &scenario.config.rapier,
            )
            .map_err(|e| invalid(e.to_string()))?,
        ),
        other => {
            return Err(invalid(format!(
                "unknown plant '{other}': the plants are analytic and rapier"
            )))
        }
    })
}

/// Replays the torques of `log` open loop on the named plant from the scenario's initial
/// state, for `duration` seconds (at most the log's length).
pub fn replay(
    scenario: &Scenario,
    log: &Log,
    log_file: &str,
    plant: &str,
    duration: f64,
) -> Result<RunOutcome, ScenarioError> {
    let mut plant = make_plant(scenario, plant)?;
    let mut controller = crate::controller::Replay::from_log(log, plant.reduced_names(), log_file)
        .map_err(|message| ScenarioError::Invalid {
            file: scenario.file.clone(),
            message,
        })?;
    let last = log
        .column("t")
        .and_then(|t| t.last().copied())
        .unwrap_or(0.0);
    let arm: Vec<String> = scenario
        .plant_model
        .arm
        .iter()
        .map(|&c| scenario.plant_model.coordinate_names[c].clone())
        .collect();
    Ok(run_loop(
        plant.as_mut(),
        &mut controller,
        &scenario.config.trajectory,
        duration.min(last),
        scenario.substeps,
        None,
        &format!("{} (replay)", scenario.config.name),
        &arm,
        false,
    ))
}

/// Runs a loaded scenario on the named plant (`analytic` or `rapier`).
pub fn run_on(
    scenario: &Scenario,
    plant: &str,
    progress: bool,
) -> Result<RunOutcome, ScenarioError> {
    let mut plant = make_plant(scenario, plant)?;
    let mut controller = scenario.controller()?;
    let s = &scenario.config.simulation;
    Ok(run_loop(
        plant.as_mut(),
        controller.as_mut(),
        &scenario.config.trajectory,
        s.duration,
        scenario.substeps,
        s.torque_limit,
        &scenario.config.name,
        &scenario.arm_names(),
        progress,
    ))
}

/// Runs a loaded scenario on the analytic plant.
pub fn run_analytic(scenario: &Scenario, progress: bool) -> Result<RunOutcome, ScenarioError> {
    run_on(scenario, "analytic", progress)
}

/// Writes `log.csv` and `summary.json` into `dir` (created if needed).
pub fn write_outputs(outcome: &RunOutcome, dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("{}: cannot create the output folder: {e}", dir.display()))?;
    let log_path = dir.join("log.csv");
    outcome
        .log
        .write_csv(&log_path)
        .map_err(|e| format!("{}: {e}", log_path.display()))?;
    let summary_path = dir.join("summary.json");
    let json = serde_json::to_string_pretty(&outcome.summary).map_err(|e| e.to_string())?;
    std::fs::write(&summary_path, json + "\n")
        .map_err(|e| format!("{}: {e}", summary_path.display()))
}
