//! Metrics of a run (`summary.json`), computed from its log through the signal schema: the
//! generic code here finds a controller's or a plant's signals by their kind.

use crate::log::{Axis, JointRole, Log, Schema, SignalKind, SlipDirection};
use serde::Serialize;
use std::collections::BTreeMap;

/// Metrics of a run (`summary.json`).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// The scenario file the run came from, if any (`mobman animate` reloads its robot).
    pub scenario_file: Option<String>,
    /// Plant name.
    pub plant: String,
    /// The plant and what distinguishes it (`rapier plant, μ = 0.8`), for titles.
    pub plant_label: String,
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
    /// RMS distance between a controller's steered point (the platform's look-ahead point) and
    /// its set point over the last three quarters of the run, m (controllers that steer one).
    pub platform_tracking_rms: Option<f64>,
    /// Largest |â| over the run (adaptive controllers).
    pub max_estimate_norm: Option<f64>,
    /// â at the end (adaptive controllers).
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

/// What the summary says about the run besides its log.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunInfo {
    /// Scenario name.
    pub scenario: String,
    /// The scenario file, if any.
    pub scenario_file: Option<String>,
    /// Plant name.
    pub plant: String,
    /// Plant label for titles.
    pub plant_label: String,
    /// Control period, s.
    pub control_period: f64,
    /// Plant step, s.
    pub plant_step: f64,
}

/// Root mean square (0 for no values).
pub fn rms(values: impl Iterator<Item = f64>) -> f64 {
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

/// The columns of one three-axis kind, as rows of `[x, y, z]` (zeros where a column is missing).
pub fn vectors(log: &Log, schema: &Schema, kind: impl Fn(Axis) -> SignalKind) -> Vec<[f64; 3]> {
    let columns: Vec<Option<usize>> = Axis::ALL
        .iter()
        .map(|&a| schema.index_of(&kind(a)))
        .collect();
    log.rows
        .iter()
        .map(|r| [0, 1, 2].map(|k| columns[k].map_or(0.0, |i| r[i])))
        .collect()
}

fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

impl Summary {
    /// Metrics computed from a log and its schema.
    pub fn from_log(log: &Log, schema: &Schema, info: &RunInfo) -> Self {
        let t = schema
            .index_of(&SignalKind::Time)
            .map(|i| log.column_at(i))
            .unwrap_or_default();
        let e = vectors(log, schema, |axis| SignalKind::EndEffectorError { axis });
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
        let (max_torque, max_torque_rate) = torque_metrics(log, schema, info.control_period);
        let (max_estimate_norm, final_estimate) = estimate_metrics(log, schema);
        Summary {
            scenario: info.scenario.clone(),
            scenario_file: info.scenario_file.clone(),
            plant: info.plant.clone(),
            plant_label: info.plant_label.clone(),
            duration: t.last().copied().unwrap_or(0.0),
            control_steps: n,
            plant_step: info.plant_step,
            control_period: info.control_period,
            wheel_joints: schema.torque_joints(JointRole::Wheel),
            arm_joints: schema.torque_joints(JointRole::Arm),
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
            platform_tracking_rms: steered_point_tracking(log, schema),
            max_estimate_norm,
            final_estimate,
            slip: slip_metrics(log, schema),
            failure: None,
        }
    }
}

/// Largest |τ| and |τ'| per joint.
fn torque_metrics(
    log: &Log,
    schema: &Schema,
    period: f64,
) -> (BTreeMap<String, f64>, BTreeMap<String, f64>) {
    let mut max_torque = BTreeMap::new();
    let mut max_torque_rate = BTreeMap::new();
    for (i, signal) in schema.find(|k| matches!(k, SignalKind::Torque { .. })) {
        let SignalKind::Torque { joint, .. } = &signal.kind else {
            continue;
        };
        let tau = log.column_at(i);
        max_torque.insert(
            joint.clone(),
            tau.iter().fold(0.0_f64, |m, x| m.max(x.abs())),
        );
        let rate = tau
            .windows(2)
            .fold(0.0_f64, |m, w| m.max(((w[1] - w[0]) / period).abs()));
        max_torque_rate.insert(joint.clone(), rate);
    }
    (max_torque, max_torque_rate)
}

/// RMS distance of the steered point from its set point over the last three quarters.
fn steered_point_tracking(log: &Log, schema: &Schema) -> Option<f64> {
    let column = |kind: SignalKind| schema.index_of(&kind);
    let (sx, sy, px, py) = (
        column(SignalKind::SetPoint { axis: Axis::X })?,
        column(SignalKind::SetPoint { axis: Axis::Y })?,
        column(SignalKind::SteeredPoint { axis: Axis::X })?,
        column(SignalKind::SteeredPoint { axis: Axis::Y })?,
    );
    let n = log.rows.len();
    Some(rms(log.rows[n / 4..].iter().map(|r| {
        ((r[sx] - r[px]).powi(2) + (r[sy] - r[py]).powi(2)).sqrt()
    })))
}

/// Largest norm and final value of the parameter estimates, if there are any.
fn estimate_metrics(log: &Log, schema: &Schema) -> (Option<f64>, Option<Vec<f64>>) {
    let columns: Vec<usize> = schema
        .find(|k| matches!(k, SignalKind::Estimate { .. }))
        .map(|(i, _)| i)
        .collect();
    if columns.is_empty() {
        return (None, None);
    }
    let norm_of = |r: &Vec<f64>| columns.iter().map(|&i| r[i] * r[i]).sum::<f64>().sqrt();
    let max = log.rows.iter().map(norm_of).fold(0.0, f64::max);
    let last = log
        .rows
        .last()
        .map(|r| columns.iter().map(|&i| r[i]).collect());
    (Some(max), last)
}

/// Per wheel with slip signals: RMS and largest slip speed, sliding fraction.
fn slip_metrics(log: &Log, schema: &Schema) -> BTreeMap<String, WheelSlipSummary> {
    let n = log.rows.len();
    let mut slip = BTreeMap::new();
    for wheel in schema.slipping_wheels() {
        let column = |direction| {
            schema.index_of(&SignalKind::WheelSlip {
                wheel: wheel.clone(),
                direction,
            })
        };
        let (Some(long), Some(lat)) = (
            column(SlipDirection::Longitudinal),
            column(SlipDirection::Lateral),
        ) else {
            continue;
        };
        let sliding = schema.index_of(&SignalKind::WheelSliding {
            wheel: wheel.clone(),
        });
        let speed: Vec<f64> = log
            .rows
            .iter()
            .map(|r| (r[long] * r[long] + r[lat] * r[lat]).sqrt())
            .collect();
        let sliding_steps = sliding.map_or(0, |s| log.rows.iter().filter(|r| r[s] > 0.5).count());
        slip.insert(
            wheel,
            WheelSlipSummary {
                rms: rms(speed.iter().copied()),
                max: speed.iter().copied().fold(0.0, f64::max),
                sliding_fraction: sliding_steps as f64 / n.max(1) as f64,
            },
        );
    }
    slip
}

impl Summary {
    /// A short printed summary: the run, its error, when it converged, its largest torques.
    pub fn text(&self) -> String {
        let mm = |x: f64| format!("{:.3} mm", x * 1e3);
        let label = if self.plant_label.is_empty() {
            format!("{} plant", self.plant)
        } else {
            self.plant_label.clone()
        };
        let mut out = format!(
            "{} on the {label}: {:.3} s, {} control steps\n",
            self.scenario, self.duration, self.control_steps
        );
        out += &format!(
            "  end-effector error: rms {} (x {}, y {}, z {}), max {}, final {}\n",
            mm(self.rms_error),
            mm(self.rms_error_xyz[0]),
            mm(self.rms_error_xyz[1]),
            mm(self.rms_error_xyz[2]),
            mm(self.max_error),
            mm(self.final_error)
        );
        out += &format!(
            "  below 1 mm from t = {}\n",
            self.convergence_time_1mm
                .map_or("never".to_string(), |t| format!("{t:.3} s"))
        );
        let torques: Vec<String> = self
            .max_torque
            .iter()
            .map(|(k, v)| format!("{k} {v:.2}"))
            .collect();
        out += &format!("  max |torque| [N m]: {}\n", torques.join(", "));
        out
    }
}
