//! Cross-validation of two runs of the same scenario (typically the analytic and the Rapier
//! plant): differences of the end-effector path, platform position and heading, wheel angles and
//! torques, the tracking of each, and the slip the contact plant saw; overlay figures.

mod convergence;
mod study;

pub use convergence::{rapier_convergence, Convergence, RestingStability};
pub use study::{cases_table, run_cases, Case, CaseResult, StudyError};

use crate::log::{JointRole, Log, Schema, SignalKind, SlipDirection};
use crate::plot::{save, series, Figure, Series};
use crate::simulation::summary::vectors;
use crate::simulation::{RecordError, RunRecord};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Why two runs cannot be compared, or their comparison not written.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A run folder could not be read.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// A run lacks a signal the comparison needs.
    #[error("{run}: the log has no {what} column")]
    MissingSignal {
        /// The run.
        run: String,
        /// Which signal.
        what: String,
    },
    /// A log has no rows.
    #[error("one of the logs is empty")]
    Empty,
    /// The runs are not on the same time grid.
    #[error("the runs are not on the same time grid (t = {a} against {b} at row {row}); compare runs of one scenario")]
    TimeGrid {
        /// Run A's time.
        a: f64,
        /// Run B's time.
        b: f64,
        /// The CSV row.
        row: usize,
    },
    /// An output could not be written.
    #[error(transparent)]
    File(#[from] crate::log::FileError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
}

/// RMS and maximum of a difference.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Difference {
    /// Root mean square.
    pub rms: f64,
    /// Largest absolute value.
    pub max: f64,
}

impl Difference {
    fn of(values: impl Iterator<Item = f64>) -> Self {
        let (mut sum, mut max, mut n) = (0.0, 0.0_f64, 0usize);
        for v in values {
            sum += v * v;
            max = max.max(v.abs());
            n += 1;
        }
        Self {
            rms: if n == 0 { 0.0 } else { (sum / n as f64).sqrt() },
            max,
        }
    }
}

/// Slip seen at one wheel of a contact plant.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct WheelSlip {
    /// Speed of the wheel's contact point (longitudinal and lateral together), m/s.
    pub slip_speed: Difference,
    /// Fraction of control steps in which the friction force was at the Coulomb limit.
    pub sliding_fraction: f64,
    /// Mean normal load, N.
    pub mean_load: f64,
}

/// The comparison of run B against run A.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Comparison {
    /// Run A (folder and plant).
    pub a: String,
    /// Run B.
    pub b: String,
    /// Time compared, s.
    pub duration: f64,
    /// |p_ee,B − p_ee,A|, m.
    pub end_effector: Difference,
    /// |(x, y)_B − (x, y)_A| of the platform's root frame, m.
    pub platform_position: Difference,
    /// Heading difference, degrees.
    pub heading_deg: Difference,
    /// Wheel angle differences, rad.
    pub wheel_angles: BTreeMap<String, Difference>,
    /// Torque differences, N m (a prismatic joint's force, N: [`Comparison::effort_units`]).
    pub torques: BTreeMap<String, Difference>,
    /// The unit of each joint's effort where it is not `N m` (`N` for a prismatic joint).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub effort_units: BTreeMap<String, String>,
    /// Tracking error |e| of run A (RMS, max), m.
    pub tracking_a: Difference,
    /// Tracking error of run B.
    pub tracking_b: Difference,
    /// Slip per wheel of whichever run has slip signals (B if both).
    pub slip: BTreeMap<String, WheelSlip>,
    /// Why the two runs may not be comparable (different scenarios), if they may not.
    pub warning: Option<String>,
}

impl Comparison {
    /// A short printed table.
    pub fn text(&self) -> String {
        let mm = |d: &Difference| format!("rms {:.3} mm, max {:.3} mm", d.rms * 1e3, d.max * 1e3);
        let mut out = format!(
            "comparison of {} against {} over {:.3} s\n",
            self.b, self.a, self.duration
        );
        if let Some(w) = &self.warning {
            // The command line prints it on standard error (`Comparison::warning`).
            out += &format!("  (runs of different scenarios: {w})\n");
        }
        out += &format!("  end-effector path      {}\n", mm(&self.end_effector));
        out += &format!("  platform position      {}\n", mm(&self.platform_position));
        out += &format!(
            "  heading                rms {:.4}°, max {:.4}°\n",
            self.heading_deg.rms, self.heading_deg.max
        );
        for (w, d) in &self.wheel_angles {
            out += &format!(
                "  wheel angle {w:<22} rms {:.5} rad, max {:.5} rad\n",
                d.rms, d.max
            );
        }
        for (j, d) in &self.torques {
            let unit = self.effort_units.get(j).map_or("N m", String::as_str);
            out += &format!(
                "  torque {j:<27} rms {:.4} {unit}, max {:.4} {unit}\n",
                d.rms, d.max
            );
        }
        out += &format!("  tracking error A       {}\n", mm(&self.tracking_a));
        out += &format!("  tracking error B       {}\n", mm(&self.tracking_b));
        for (w, s) in &self.slip {
            out += &format!(
                "  slip {w:<29} rms {:.2e} m/s, max {:.2e} m/s, sliding {:.1} % of steps, mean load {:.1} N\n",
                s.slip_speed.rms,
                s.slip_speed.max,
                100.0 * s.sliding_fraction,
                s.mean_load
            );
        }
        out
    }
}

/// One run to compare: its log, schema and a label (`out/rapier (rapier)`).
#[derive(Clone, Copy, Debug)]
pub struct Run<'a> {
    /// The log.
    pub log: &'a Log,
    /// What its columns are.
    pub schema: &'a Schema,
    /// How it is named in the table and the figures.
    pub label: &'a str,
    /// The plant it ran on, if known (its colour in the figures).
    pub plant: Option<crate::plant::PlantKind>,
}

impl Run<'_> {
    fn column(&self, kind: &SignalKind, n: usize) -> Result<Vec<f64>, CompareError> {
        let i = self
            .schema
            .index_of(kind)
            .ok_or_else(|| CompareError::MissingSignal {
                run: self.label.to_string(),
                what: format!("{kind:?}"),
            })?;
        Ok(self.log.rows[..n].iter().map(|r| r[i]).collect())
    }

    fn base(&self, name: &str, n: usize) -> Result<Vec<f64>, CompareError> {
        let i = self
            .schema
            .index_of_name(name)
            .ok_or_else(|| CompareError::MissingSignal {
                run: self.label.to_string(),
                what: format!("'{name}'"),
            })?;
        Ok(self.log.rows[..n].iter().map(|r| r[i]).collect())
    }
}

/// Compares two runs of the same scenario (same control steps).
pub fn compare_runs(a: Run, b: Run) -> Result<Comparison, CompareError> {
    let (ta, tb) = (
        a.column(&SignalKind::Time, a.log.rows.len())?,
        b.column(&SignalKind::Time, b.log.rows.len())?,
    );
    let n = ta.len().min(tb.len());
    if n == 0 {
        return Err(CompareError::Empty);
    }
    if let Some(i) = (0..n).find(|&i| (ta[i] - tb[i]).abs() > 1e-9) {
        return Err(CompareError::TimeGrid {
            a: ta[i],
            b: tb[i],
            row: i + 2,
        });
    }
    let norm = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let ee = |r: &Run| vectors(r.log, r.schema, |axis| SignalKind::EndEffector { axis });
    let (ea, eb) = (ee(&a), ee(&b));
    let end_effector = Difference::of((0..n).map(|i| {
        norm(&[
            ea[i][0] - eb[i][0],
            ea[i][1] - eb[i][1],
            ea[i][2] - eb[i][2],
        ])
    }));
    let platform_position = Difference::of(platform_drift(a, b, n)?.into_iter());
    let (ha, hb) = (a.base("base_yaw", n)?, b.base("base_yaw", n)?);
    let heading_deg = Difference::of((0..n).map(|i| (hb[i] - ha[i]).to_degrees()));
    let mut torques = BTreeMap::new();
    let mut effort_units = BTreeMap::new();
    let mut wheel_angles = BTreeMap::new();
    for (_, signal) in a.schema.find(|k| matches!(k, SignalKind::Torque { .. })) {
        let (p, q) = (a.column(&signal.kind, n), b.column(&signal.kind, n));
        let SignalKind::Torque { joint, role } = &signal.kind else {
            continue;
        };
        if signal.unit != "N m" {
            effort_units.insert(joint.clone(), signal.unit.clone());
        }
        if let (Ok(p), Ok(q)) = (p, q) {
            torques.insert(joint.clone(), Difference::of((0..n).map(|i| q[i] - p[i])));
        }
        if *role == JointRole::Wheel {
            if let (Ok(p), Ok(q)) = (a.base(joint, n), b.base(joint, n)) {
                wheel_angles.insert(joint.clone(), Difference::of((0..n).map(|i| q[i] - p[i])));
            }
        }
    }
    let mut slip = BTreeMap::new();
    for run in [a, b] {
        for wheel in run.schema.slipping_wheels() {
            let get = |kind: SignalKind| run.column(&kind, n);
            let long = get(SignalKind::WheelSlip {
                wheel: wheel.clone(),
                direction: SlipDirection::Longitudinal,
            })?;
            let lat = get(SignalKind::WheelSlip {
                wheel: wheel.clone(),
                direction: SlipDirection::Lateral,
            })?;
            let sliding = get(SignalKind::WheelSliding {
                wheel: wheel.clone(),
            })
            .unwrap_or_default();
            let load = get(SignalKind::WheelLoad {
                wheel: wheel.clone(),
            })
            .unwrap_or_default();
            slip.insert(
                wheel.clone(),
                WheelSlip {
                    slip_speed: Difference::of(
                        (0..n).map(|i| (long[i] * long[i] + lat[i] * lat[i]).sqrt()),
                    ),
                    sliding_fraction: sliding.iter().filter(|&&s| s > 0.5).count() as f64
                        / n as f64,
                    mean_load: load.iter().sum::<f64>() / n as f64,
                },
            );
        }
    }
    let error = |r: &Run| {
        vectors(r.log, r.schema, |axis| SignalKind::EndEffectorError {
            axis,
        })
    };
    let (err_a, err_b) = (error(&a), error(&b));
    Ok(Comparison {
        a: a.label.to_string(),
        b: b.label.to_string(),
        duration: ta[n - 1],
        end_effector,
        platform_position,
        heading_deg,
        wheel_angles,
        torques,
        effort_units,
        tracking_a: Difference::of(err_a[..n].iter().map(norm)),
        tracking_b: Difference::of(err_b[..n].iter().map(norm)),
        slip,
        warning: None,
    })
}

/// Distance between the two platforms' root frames at each of the first `n` control steps, m.
fn platform_drift(a: Run, b: Run, n: usize) -> Result<Vec<f64>, CompareError> {
    let (xa, ya) = (a.base("base_x", n)?, a.base("base_y", n)?);
    let (xb, yb) = (b.base("base_x", n)?, b.base("base_y", n)?);
    Ok((0..n)
        .map(|i| ((xa[i] - xb[i]).powi(2) + (ya[i] - yb[i]).powi(2)).sqrt())
        .collect())
}

fn read(dir: &Path) -> Result<RunRecord, CompareError> {
    Ok(RunRecord::read(dir)?)
}

fn label(record: &RunRecord) -> String {
    format!("{} ({})", record.dir.display(), record.summary.plant)
}

/// Compares two run folders; warns when they are runs of different scenarios.
pub fn compare_dirs(a: &Path, b: &Path) -> Result<Comparison, CompareError> {
    compare_records(&read(a)?, &read(b)?)
}

/// Compares two runs; warns when they are runs of different scenarios.
pub fn compare_records(ra: &RunRecord, rb: &RunRecord) -> Result<Comparison, CompareError> {
    let (label_a, label_b) = (label(ra), label(rb));
    let mut c = compare_runs(
        Run {
            log: &ra.log,
            schema: &ra.schema,
            label: &label_a,
            plant: ra.plant(),
        },
        Run {
            log: &rb.log,
            schema: &rb.schema,
            label: &label_b,
            plant: rb.plant(),
        },
    )?;
    let (sa, sb) = (&ra.summary.scenario, &rb.summary.scenario);
    if sa != sb {
        c.warning = Some(format!(
            "the runs are of different scenarios ({sa} and {sb}): their differences mix the \
             scenarios with the plants"
        ));
    }
    Ok(c)
}

/// Writes `comparison.json` and overlay figures of the run folders `a` and `b` into `out`.
pub fn write_comparison(
    c: &Comparison,
    a: &Path,
    b: &Path,
    out: &Path,
) -> Result<(), CompareError> {
    write_record_comparison(c, &read(a)?, &read(b)?, out)
}

/// Writes `comparison.json` and overlay figures of the runs `ra` and `rb` into `out`.
pub fn write_record_comparison(
    c: &Comparison,
    ra: &RunRecord,
    rb: &RunRecord,
    out: &Path,
) -> Result<(), CompareError> {
    std::fs::create_dir_all(out).map_err(|e| crate::log::FileError::new(out, e))?;
    let json = serde_json::to_string_pretty(c).map_err(|e| crate::log::FileError::new(out, e))?;
    crate::log::write_atomic(&out.join("comparison.json"), (json + "\n").as_bytes())?;
    let figures = overlay_figures(
        Run {
            log: &ra.log,
            schema: &ra.schema,
            label: &ra.title(),
            plant: ra.plant(),
        },
        Run {
            log: &rb.log,
            schema: &rb.schema,
            label: &rb.title(),
            plant: rb.plant(),
        },
    )?;
    for figure in figures {
        save(&figure, out)?;
    }
    Ok(())
}

/// Overlays of two runs (labelled by scenario and plant): end-effector path, platform path,
/// heading, z error, the platforms' drift apart over time, and the slip of either.
pub fn overlay_figures(a: Run, b: Run) -> Result<Vec<Figure>, CompareError> {
    let short = |l: &str| {
        l.split_once(" (")
            .map_or(l.to_string(), |(_, p)| p.trim_end_matches(')').to_string())
    };
    let (na, nb) = (short(a.label), short(b.label));
    // One colour per plant, as in every figure and GIF (the desired path grey).
    let [ca, cb] = match crate::plot::plant_colours(&[a.plant, b.plant])[..] {
        [ca, cb] => [ca, cb],
        _ => [0, 1],
    };
    let on_a = |x: &str, y: &str, label: &str, scale: f64| {
        series(a.log, x, y, label, scale).map(|s| s.coloured(ca))
    };
    let on_b = |x: &str, y: &str, label: &str, scale: f64| {
        series(b.log, x, y, label, scale).map(|s| s.coloured(cb))
    };
    let scenario = a.label.split(" (").next().unwrap_or("run");
    let title = |what: &str| format!("{scenario}: {what}, {na} against {nb}");
    let deg = 180.0 / std::f64::consts::PI;
    let n = a.log.rows.len().min(b.log.rows.len());
    let t = a.column(&SignalKind::Time, n)?;
    let drift = platform_drift(a, b, n)?;
    let mut figures = vec![
        Figure::new(
            "overlay_xy",
            &title("end effector in the horizontal plane"),
            ("x [m]", "y [m]"),
            vec![
                series(a.log, "ee_des_x", "ee_des_y", "desired", 1.0)
                    .map(|s| s.dashed().coloured(8)),
                on_a("ee_x", "ee_y", &na, 1.0),
                on_b("ee_x", "ee_y", &nb, 1.0),
            ],
            true,
        ),
        Figure::new(
            "overlay_platform",
            &title("platform (root frame) path"),
            ("x [m]", "y [m]"),
            vec![
                on_a("base_x", "base_y", &na, 1.0),
                on_b("base_x", "base_y", &nb, 1.0),
            ],
            true,
        ),
        Figure::new(
            "overlay_heading",
            &title("platform heading"),
            ("t [s]", "heading [deg]"),
            vec![
                on_a("t", "base_yaw", &na, deg),
                on_b("t", "base_yaw", &nb, deg),
            ],
            false,
        ),
        Figure::new(
            "overlay_z_error",
            &title("end-effector z error"),
            ("t [s]", "error [mm]"),
            vec![
                on_a("t", "ee_err_z", &na, 1e3),
                on_b("t", "ee_err_z", &nb, 1e3),
            ],
            false,
        ),
        Figure::new(
            "platform_drift",
            &title("distance between the two platforms"),
            ("t [s]", "drift [mm]"),
            vec![Some(Series::solid(
                "platform distance",
                t.iter().zip(&drift).map(|(&t, &d)| (t, d * 1e3)).collect(),
            ))],
            false,
        ),
    ];
    let slip: Vec<Option<Series>> = [a, b]
        .iter()
        .flat_map(|run| {
            run.schema
                .find(|k| matches!(k, SignalKind::WheelSlip { .. }))
                .map(|(_, s)| series(run.log, "t", &s.name, &s.name, 1.0))
                .collect::<Vec<_>>()
        })
        .collect();
    if slip.iter().any(Option::is_some) {
        figures.push(Figure::new(
            "slip",
            &title("contact slip velocity per wheel"),
            ("t [s]", "slip [m/s]"),
            slip,
            false,
        ));
    }
    Ok(figures)
}
