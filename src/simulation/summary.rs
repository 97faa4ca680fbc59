//! Metrics of a run (`summary.json`), computed from its log through the signal schema: the
//! generic code here finds a controller's or a plant's signals by their kind.

use super::failure::RunFailure;
use crate::log::{Axis, JointRole, Log, Schema, SignalKind, SlipDirection};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Metrics of a run (`summary.json`), read back by [`super::RunRecord::read`].
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Summary {
    /// What produced the run: mobman's version and commit, the scenario's and robot's hashes,
    /// the overrides, seeds and plant (docs/reproducibility.md; `mobman rerun` reads it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub manifest: Option<super::Manifest>,
    /// Scenario name.
    pub scenario: String,
    /// The scenario file the run came from, if any.
    pub scenario_file: Option<String>,
    /// Where the robot was loaded from, with the roles named for it (`mobman animate` loads
    /// it again from there).
    #[serde(default)]
    pub robot: Option<crate::description::RobotSource>,
    /// Plant name.
    pub plant: String,
    /// The plant and what distinguishes it (`rapier plant, μ = 0.8`), for titles.
    pub plant_label: String,
    /// The settings the plant ran with (its scenario table with every default filled in).
    #[serde(default)]
    pub plant_settings: Option<crate::plant::PlantRunSettings>,
    /// The actuators that drove the joints (a scenario's `[actuators]`, every default filled in;
    /// none: ideal torques).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub actuators: Vec<crate::drivetrain::AppliedActuator>,
    /// The sensors the controller read (a scenario's `[sensors]`; none: the exact state).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<crate::sensing::SensorsConfig>,
    /// The ground (a scenario's `[terrain]`; none: the flat plane).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<crate::terrain::TerrainConfig>,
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
    /// What the controller tracked: the headline metric of [`Summary::text`] follows it
    /// (`end_effector`: the end-effector error below; `platform_twist`: `twist_tracking`;
    /// `nothing`: torques replayed or held, no tracking metric).
    #[serde(default)]
    pub tracking: crate::log::Tracking,
    /// RMS of the platform's twist against the commanded one over the run: forward speed m/s,
    /// yaw rate rad/s (controllers that command a twist).
    #[serde(default)]
    pub twist_tracking_rms: Option<[f64; 2]>,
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
    /// Largest |τ| per joint, N m (a prismatic joint's force, N: [`Summary::effort_units`]).
    pub max_torque: BTreeMap<String, f64>,
    /// The unit of each joint's effort where it is not `N m`: `N` for a prismatic joint's force
    /// (empty in the summaries of releases before it, and for robots without prismatic joints).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub effort_units: BTreeMap<String, String>,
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
    /// Tip-over stability over the run (plants that report their ground reaction on a support
    /// polygon).
    #[serde(default)]
    pub stability: Option<StabilitySummary>,
    /// Model violations recorded and passed with `on_model_violation = "warn"` (the first of
    /// each kind and subject), each tagged like `failure`.
    #[serde(default, with = "super::failure::tagged_list")]
    pub model_violations: Vec<RunFailure>,
    /// How far the task ran behind its schedule at the end, s, when the controller slowed it
    /// (`stability_margin`); absent when it ran on time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task_delay: Option<f64>,
    /// Why the run stopped early, if it did: a tagged object with its `kind`, its time `t`, the
    /// numbers it names and a `message`.
    #[serde(with = "super::failure::tagged")]
    pub failure: Option<RunFailure>,
    /// What the controller chose for this run and why (a limit it derived), one sentence each.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub controller_notes: Vec<String>,
    /// How long each driven joint's drivetrain was at its current, voltage and velocity limits
    /// (a scenario's `[actuators]` with a motor or a velocity or position interface).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub saturation: Vec<crate::drivetrain::JointSaturation>,
}

/// Tip-over stability over a run (rows where the plant reported its ground reaction).
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct StabilitySummary {
    /// Smallest force-angle measure, N m.
    pub min_margin: f64,
    /// When it was reached, s.
    pub min_margin_t: f64,
    /// The critical edge then (its two supports).
    pub min_margin_edge: [String; 2],
    /// Smallest force angle, rad.
    pub min_angle: f64,
    /// Smallest distance of the centre of pressure inside the support polygon, m.
    pub min_pressure_margin: f64,
    /// Largest |roll| or |pitch| of the platform, rad.
    pub max_tilt: f64,
    /// The time from which the smallest margins are counted, s: 0, or on a contact plant the
    /// time its ground contacts take to settle ([`contact_settle_time`]; a run shorter than
    /// that counts every row). The tilt counts every row.
    #[serde(default)]
    pub counted_from: f64,
}

/// From when a run's smallest stability margins are counted: [`settle_time_of`] its plant.
fn settle_time(info: &RunInfo) -> f64 {
    settle_time_of(info.plant_settings.as_ref())
}

/// How long a plant run with `settings` takes to settle on its supports: the Rapier plant's
/// [`contact_settle_time`], 0 on the planar plants (and without settings). The summary counts
/// margins from then and the monitor judges wheel lift-off from then.
pub(crate) fn settle_time_of(settings: Option<&crate::plant::PlantRunSettings>) -> f64 {
    match settings {
        Some(crate::plant::PlantRunSettings::Rapier(r)) => {
            contact_settle_time(r.contact_frequency, r.contact_damping_ratio)
        }
        _ => 0.0,
    }
}

/// How long the Rapier plant's ground contacts take to settle under the robot's weight, s:
/// three time constants of the slow pole of the contact's spring and damper (natural
/// frequency `f`, damping ratio `ζ`: `τ = ζ / (π f)` for an overdamped contact, `1 / (2π f ζ)`
/// for an underdamped one), the transient then down to 5 %. The shipped settings (200 Hz,
/// ζ = 10) give 48 ms; before it the support loads still swing (a caster's load from 6.1 to
/// 5.2 N on `mini_drive`) and the force-angle margin with them.
pub fn contact_settle_time(frequency: f64, damping_ratio: f64) -> f64 {
    if !(frequency > 0.0 && damping_ratio > 0.0) {
        return 0.0;
    }
    let omega = 2.0 * std::f64::consts::PI * frequency;
    let tau = if damping_ratio >= 1.0 {
        2.0 * damping_ratio / omega
    } else {
        1.0 / (damping_ratio * omega)
    };
    3.0 * tau
}

/// Slip of one wheel over a run.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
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
    /// Where the robot was loaded from.
    pub robot: Option<crate::description::RobotSource>,
    /// The plant's settings.
    pub plant_settings: Option<crate::plant::PlantRunSettings>,
    /// The actuators driving the joints.
    pub actuators: Vec<crate::drivetrain::AppliedActuator>,
    /// The sensors the controller read.
    pub sensors: Option<crate::sensing::SensorsConfig>,
    /// The ground.
    pub terrain: Option<crate::terrain::TerrainConfig>,
    /// Plant name.
    pub plant: String,
    /// Plant label for titles.
    pub plant_label: String,
    /// Control period, s.
    pub control_period: f64,
    /// Plant step, s.
    pub plant_step: f64,
    /// What the controller tracks.
    pub tracking: crate::log::Tracking,
    /// What produced the run (a scenario's runs).
    pub manifest: Option<super::Manifest>,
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
        let mut acc = SummaryAccumulator::new(schema, info, log.rows.len());
        for row in &log.rows {
            acc.push(row);
        }
        acc.finish()
    }
}

/// The summary computed row by row in one pass, given the number of rows `n` (the quarters
/// depend on it), so that a log streamed to disk can be summarised without holding it: read
/// it back row by row. Every sum runs in row order, so the result is bit-identical to
/// [`Summary::from_log`] of the same rows.
pub struct SummaryAccumulator {
    info: RunInfo,
    schema_wheels: Vec<String>,
    schema_arm: Vec<String>,
    n: usize,
    quarter: usize,
    i: usize,
    time: Option<usize>,
    error: [Option<usize>; 3],
    torques: Vec<(String, usize)>,
    /// The effort unit of each of `torques` that is not `N m`.
    effort_units: BTreeMap<String, String>,
    estimates: Vec<usize>,
    steered: Option<[usize; 4]>,
    slips: Vec<(String, usize, usize, Option<usize>)>,
    first_t: Option<f64>,
    last_t: f64,
    sum_norm: f64,
    sum_axis: [f64; 3],
    sum_early: [f64; 3],
    sum_late: [f64; 3],
    max_error: f64,
    final_error: f64,
    settle: [Settle; 2],
    max_torque: Vec<f64>,
    max_rate: Vec<f64>,
    previous_torque: Vec<f64>,
    tracking_sum: f64,
    tracking_n: usize,
    max_estimate: f64,
    final_estimate: Vec<f64>,
    slip_sum: Vec<f64>,
    slip_max: Vec<f64>,
    sliding: Vec<usize>,
    stability: Option<StabilityColumns>,
    /// The stability over the rows from `counted_from` on, and over every row (what a run
    /// shorter than the contacts' settling reports).
    stability_summary: Option<StabilitySummary>,
    stability_all: Option<StabilitySummary>,
    counted_from: f64,
    /// The twist columns (desired v, ω, measured v, ω) and their squared error sums.
    twist: Option<[usize; 4]>,
    twist_sum: [f64; 2],
    /// The critical edge's support indices at the smallest margin (named at the end, so that a
    /// row allocates nothing).
    min_margin_edge: [f64; 2],
    min_margin_edge_all: [f64; 2],
}

/// One row into a stability summary: its margins' minima (with the edge and time of the
/// smallest force-angle margin) and its largest tilt.
fn stability_row(
    summary: &mut Option<StabilitySummary>,
    edge: &mut [f64; 2],
    c: &StabilityColumns,
    row: &[f64],
    t: f64,
) {
    let s = summary.get_or_insert_with(|| StabilitySummary {
        min_margin: f64::INFINITY,
        min_angle: f64::INFINITY,
        min_pressure_margin: f64::INFINITY,
        ..StabilitySummary::default()
    });
    let margin = row[c.margin];
    if margin < s.min_margin {
        s.min_margin = margin;
        s.min_margin_t = t;
        *edge = [row[c.edge[0]], row[c.edge[1]]];
    }
    s.min_angle = s.min_angle.min(row[c.angle]);
    s.min_pressure_margin = s.min_pressure_margin.min(row[c.pressure_margin]);
    s.max_tilt = s
        .max_tilt
        .max(row[c.tilt[0]].abs())
        .max(row[c.tilt[1]].abs());
}

/// The columns of the monitor's stability signals.
struct StabilityColumns {
    margin: usize,
    angle: usize,
    edge: [usize; 2],
    supports: Vec<String>,
    pressure_margin: usize,
    tilt: [usize; 2],
}

impl StabilityColumns {
    /// The monitor's stability columns of `schema`, if it has them all.
    fn of(schema: &Schema) -> Option<Self> {
        let column = |kind: SignalKind| schema.index_of(&kind);
        (|| {
            let edge = |end| {
                schema
                    .find(move |k| matches!(k, SignalKind::TipEdge { end: e, .. } if *e == end))
                    .next()
            };
            let (from, from_signal) = edge(0)?;
            let (to, _) = edge(1)?;
            let SignalKind::TipEdge { supports, .. } = &from_signal.kind else {
                return None;
            };
            Some(StabilityColumns {
                margin: column(SignalKind::StabilityMargin)?,
                angle: column(SignalKind::StabilityAngle)?,
                edge: [from, to],
                supports: supports.clone(),
                pressure_margin: column(SignalKind::PressureMargin)?,
                tilt: [
                    column(SignalKind::BaseTilt { roll: true })?,
                    column(SignalKind::BaseTilt { roll: false })?,
                ],
            })
        })()
    }
}

/// When the error last reached a bound, and the time of the row after.
#[derive(Clone, Copy, Default)]
struct Settle {
    last_violation: Option<usize>,
    time_after: Option<f64>,
}

impl SummaryAccumulator {
    /// An accumulator for `n` rows of a log with this schema.
    pub fn new(schema: &Schema, info: &RunInfo, n: usize) -> Self {
        let error = Axis::ALL.map(|axis| schema.index_of(&SignalKind::EndEffectorError { axis }));
        let torques: Vec<(String, usize)> = schema
            .find(|k| matches!(k, SignalKind::Torque { .. }))
            .filter_map(|(i, s)| match &s.kind {
                SignalKind::Torque { joint, .. } => Some((joint.clone(), i)),
                _ => None,
            })
            .collect();
        let effort_units: BTreeMap<String, String> = torques
            .iter()
            .filter(|(_, i)| schema.signals[*i].unit != "N m")
            .map(|(joint, i)| (joint.clone(), schema.signals[*i].unit.clone()))
            .collect();
        let estimates: Vec<usize> = schema
            .find(|k| matches!(k, SignalKind::Estimate { .. }))
            .map(|(i, _)| i)
            .collect();
        let column = |kind: SignalKind| schema.index_of(&kind);
        let steered = (|| {
            Some([
                column(SignalKind::SetPoint { axis: Axis::X })?,
                column(SignalKind::SetPoint { axis: Axis::Y })?,
                column(SignalKind::SteeredPoint { axis: Axis::X })?,
                column(SignalKind::SteeredPoint { axis: Axis::Y })?,
            ])
        })();
        let slips: Vec<(String, usize, usize, Option<usize>)> = schema
            .slipping_wheels()
            .into_iter()
            .filter_map(|wheel| {
                let slip = |direction| {
                    schema.index_of(&SignalKind::WheelSlip {
                        wheel: wheel.clone(),
                        direction,
                    })
                };
                let long = slip(SlipDirection::Longitudinal)?;
                let lat = slip(SlipDirection::Lateral)?;
                let sliding = schema.index_of(&SignalKind::WheelSliding {
                    wheel: wheel.clone(),
                });
                Some((wheel, long, lat, sliding))
            })
            .collect();
        let (nt, ns) = (torques.len(), slips.len());
        let stability = StabilityColumns::of(schema);
        Self {
            info: info.clone(),
            schema_wheels: schema.torque_joints(JointRole::Wheel),
            schema_arm: schema.torque_joints(JointRole::Arm),
            n,
            quarter: (n / 4).max(1).min(n),
            i: 0,
            time: schema.index_of(&SignalKind::Time),
            error,
            final_estimate: vec![0.0; estimates.len()],
            torques,
            effort_units,
            estimates,
            steered,
            slips,
            first_t: None,
            last_t: 0.0,
            sum_norm: 0.0,
            sum_axis: [0.0; 3],
            sum_early: [0.0; 3],
            sum_late: [0.0; 3],
            max_error: 0.0,
            final_error: 0.0,
            settle: [Settle::default(); 2],
            max_torque: vec![0.0; nt],
            max_rate: vec![0.0; nt],
            previous_torque: vec![0.0; nt],
            tracking_sum: 0.0,
            tracking_n: 0,
            max_estimate: 0.0,
            slip_sum: vec![0.0; ns],
            slip_max: vec![0.0; ns],
            sliding: vec![0; ns],
            stability,
            stability_summary: None,
            stability_all: None,
            counted_from: settle_time(info),
            twist: (|| {
                let twist = |desired, angular| {
                    schema.index_of(&SignalKind::PlatformTwist { desired, angular })
                };
                Some([
                    twist(true, false)?,
                    twist(true, true)?,
                    twist(false, false)?,
                    twist(false, true)?,
                ])
            })(),
            twist_sum: [0.0; 2],
            min_margin_edge: [0.0; 2],
            min_margin_edge_all: [0.0; 2],
        }
    }

    /// Takes the next row (in log order).
    pub fn push(&mut self, row: &[f64]) {
        let i = self.i;
        let t = self.time.map_or(0.0, |c| row[c]);
        self.first_t.get_or_insert(t);
        self.last_t = t;
        let e = self.error.map(|c| c.map_or(0.0, |c| row[c]));
        let norm = norm(&e);
        self.sum_norm += norm * norm;
        for (k, component) in e.iter().enumerate() {
            let sq = component * component;
            self.sum_axis[k] += sq;
            if i < self.quarter {
                self.sum_early[k] += sq;
            }
            if i >= self.n - self.quarter {
                self.sum_late[k] += sq;
            }
        }
        self.max_error = self.max_error.max(norm);
        self.final_error = norm;
        for (settle, bound) in self.settle.iter_mut().zip([1e-3, 1e-2]) {
            if norm >= bound {
                settle.last_violation = Some(i);
                settle.time_after = None;
            } else if settle.last_violation == Some(i.wrapping_sub(1)) && i > 0 {
                settle.time_after = Some(t);
            }
        }
        let period = self.info.control_period;
        for (k, (_, c)) in self.torques.iter().enumerate() {
            let tau = row[*c];
            self.max_torque[k] = self.max_torque[k].max(tau.abs());
            if i > 0 {
                self.max_rate[k] =
                    self.max_rate[k].max(((tau - self.previous_torque[k]) / period).abs());
            }
            self.previous_torque[k] = tau;
        }
        if let Some([sx, sy, px, py]) = self.steered {
            if i >= self.n / 4 {
                let d = ((row[sx] - row[px]).powi(2) + (row[sy] - row[py]).powi(2)).sqrt();
                self.tracking_sum += d * d;
                self.tracking_n += 1;
            }
        }
        if !self.estimates.is_empty() {
            let norm = self
                .estimates
                .iter()
                .map(|&c| row[c] * row[c])
                .sum::<f64>()
                .sqrt();
            self.max_estimate = self.max_estimate.max(norm);
            for (k, &c) in self.estimates.iter().enumerate() {
                self.final_estimate[k] = row[c];
            }
        }
        if let Some([v_des, w_des, v, w]) = self.twist {
            self.twist_sum[0] += (row[v] - row[v_des]).powi(2);
            self.twist_sum[1] += (row[w] - row[w_des]).powi(2);
        }
        if let Some(c) = &self.stability {
            let margin = row[c.margin];
            // NaN: no reaction reported on this row (Rapier before its first step).
            if !margin.is_nan() {
                stability_row(
                    &mut self.stability_all,
                    &mut self.min_margin_edge_all,
                    c,
                    row,
                    t,
                );
                if t >= self.counted_from - 1e-12 {
                    stability_row(
                        &mut self.stability_summary,
                        &mut self.min_margin_edge,
                        c,
                        row,
                        t,
                    );
                }
            }
        }
        for (k, (_, long, lat, sliding)) in self.slips.iter().enumerate() {
            let speed = (row[*long] * row[*long] + row[*lat] * row[*lat]).sqrt();
            self.slip_sum[k] += speed * speed;
            self.slip_max[k] = self.slip_max[k].max(speed);
            if sliding.is_some_and(|c| row[c] > 0.5) {
                self.sliding[k] += 1;
            }
        }
        self.i += 1;
    }

    /// The summary of the rows taken.
    pub fn finish(self) -> Summary {
        let n = self.i;
        let mean = |sum: f64, count: usize| {
            if count == 0 {
                0.0
            } else {
                (sum / count as f64).sqrt()
            }
        };
        let settles = |s: &Settle| match s.last_violation {
            None => self.first_t,
            Some(i) if i + 1 < n => s.time_after,
            Some(_) => None,
        };
        let mut max_torque = BTreeMap::new();
        let mut max_torque_rate = BTreeMap::new();
        for (k, (joint, _)) in self.torques.iter().enumerate() {
            max_torque.insert(joint.clone(), self.max_torque[k]);
            max_torque_rate.insert(joint.clone(), self.max_rate[k]);
        }
        let mut slip = BTreeMap::new();
        for (k, (wheel, ..)) in self.slips.iter().enumerate() {
            slip.insert(
                wheel.clone(),
                WheelSlipSummary {
                    rms: mean(self.slip_sum[k], n),
                    max: self.slip_max[k],
                    sliding_fraction: self.sliding[k] as f64 / n.max(1) as f64,
                },
            );
        }
        Summary {
            manifest: self.info.manifest.clone(),
            scenario: self.info.scenario.clone(),
            scenario_file: self.info.scenario_file.clone(),
            robot: self.info.robot.clone(),
            plant_settings: self.info.plant_settings.clone(),
            actuators: self.info.actuators.clone(),
            sensors: self.info.sensors.clone(),
            terrain: self.info.terrain.clone(),
            plant: self.info.plant.clone(),
            plant_label: self.info.plant_label.clone(),
            duration: if n == 0 { 0.0 } else { self.last_t },
            control_steps: n,
            plant_step: self.info.plant_step,
            control_period: self.info.control_period,
            wheel_joints: self.schema_wheels.clone(),
            arm_joints: self.schema_arm.clone(),
            tracking: self.info.tracking,
            twist_tracking_rms: self.twist.map(|_| self.twist_sum.map(|s| mean(s, n))),
            rms_error: mean(self.sum_norm, n),
            rms_error_xyz: self.sum_axis.map(|s| mean(s, n)),
            rms_error_early_xyz: self.sum_early.map(|s| mean(s, self.quarter)),
            rms_error_late_xyz: self.sum_late.map(|s| mean(s, self.quarter)),
            max_error: self.max_error,
            final_error: if n == 0 { 0.0 } else { self.final_error },
            convergence_time_1mm: settles(&self.settle[0]),
            convergence_time_10mm: settles(&self.settle[1]),
            max_torque,
            max_torque_rate,
            effort_units: self.effort_units,
            platform_tracking_rms: self
                .steered
                .map(|_| mean(self.tracking_sum, self.tracking_n)),
            max_estimate_norm: (!self.estimates.is_empty()).then_some(self.max_estimate),
            final_estimate: (!self.estimates.is_empty() && n > 0)
                .then(|| self.final_estimate.clone()),
            slip,
            stability: {
                let (summary, edge, from) = match &self.stability_summary {
                    Some(settled) => (settled, self.min_margin_edge, self.counted_from),
                    None => match &self.stability_all {
                        Some(all) => (all, self.min_margin_edge_all, 0.0),
                        None => (&StabilitySummary::default(), [0.0; 2], 0.0),
                    },
                };
                let any = self.stability_summary.is_some() || self.stability_all.is_some();
                any.then(|| {
                    let mut s = summary.clone();
                    if let Some(c) = &self.stability {
                        s.min_margin_edge =
                            edge.map(|k| c.supports.get(k as usize).cloned().unwrap_or_default());
                    }
                    // The tilt counts every row, settling included.
                    if let Some(all) = &self.stability_all {
                        s.max_tilt = all.max_tilt;
                    }
                    s.counted_from = from;
                    s
                })
            },
            model_violations: Vec::new(),
            task_delay: None,
            failure: None,
            controller_notes: Vec::new(),
            saturation: Vec::new(),
        }
    }
}

impl Summary {
    /// The unit of the joint `joint`'s effort: `N m`, or `N` for a prismatic joint.
    pub fn effort_unit(&self, joint: &str) -> &str {
        self.effort_units.get(joint).map_or("N m", String::as_str)
    }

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
        match self.tracking {
            crate::log::Tracking::EndEffector if self.arm_joints.is_empty() => {
                out += "  no arm: no end-effector metric\n";
            }
            crate::log::Tracking::EndEffector => {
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
            }
            crate::log::Tracking::PlatformTwist => {
                if let Some([v, w]) = self.twist_tracking_rms {
                    out += &format!(
                        "  platform twist tracking: rms forward speed {:.3} mm/s, yaw rate {:.4} \
                         rad/s (against the commanded twist)\n",
                        v * 1e3,
                        w
                    );
                }
            }
            crate::log::Tracking::Nothing => {
                out += "  open loop (torques replayed or held): no tracking metric\n";
            }
        }
        let torques: Vec<String> = self
            .max_torque
            .iter()
            .map(|(k, v)| format!("{k} {v:.2} {}", self.effort_unit(k)))
            .collect();
        out += &format!("  max |torque|: {}\n", torques.join(", "));
        if let Some(s) = &self.stability {
            out += &format!(
                "  tip-over: smallest force-angle margin {:.3} N m at t = {:.3} s (edge {} – {}), \
                 centre of pressure at least {:.1} mm inside, largest tilt {:.2}°{}\n",
                s.min_margin,
                s.min_margin_t,
                s.min_margin_edge[0],
                s.min_margin_edge[1],
                s.min_pressure_margin * 1e3,
                s.max_tilt.to_degrees(),
                if s.counted_from > 0.0 {
                    format!(
                        " (margins from t = {:.3} s, once the contacts have settled)",
                        s.counted_from
                    )
                } else {
                    String::new()
                }
            );
        }
        if let Some(delay) = self.task_delay {
            out += &format!(
                "  task slowed to keep the stability margin: {delay:.3} s behind its schedule at \
                 the end (task_rate and task_delay in the log)\n"
            );
        }
        for note in &self.controller_notes {
            out += &format!("  controller: {note}\n");
        }
        for s in self.saturation.iter().filter(|s| s.first.is_some()) {
            out += &format!(
                "  drivetrain {}: at its current limit {:.3} s, voltage {:.3} s, velocity {:.3} s \
                 (first at t = {:.3} s, longest {:.3} s at current or voltage)\n",
                s.joint,
                s.current,
                s.voltage,
                s.velocity,
                s.first.unwrap_or(0.0),
                s.longest
            );
        }
        for v in &self.model_violations {
            out += &format!("  model violation (warned): {v}\n");
        }
        out
    }
}
