//! Cross-validation of two runs of the same scenario (typically the analytic and the Rapier
//! plant): differences of the end-effector path, platform position and heading, wheel angles and
//! torques, the tracking of each, and the slip the contact plant saw; overlay figures.

use crate::plot::{save, series, Figure, Series};
use crate::simulation::Log;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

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
    /// Torque differences, N m.
    pub torques: BTreeMap<String, Difference>,
    /// Tracking error |e| of run A (RMS, max), m.
    pub tracking_a: Difference,
    /// Tracking error of run B.
    pub tracking_b: Difference,
    /// Slip per wheel of whichever run has slip signals (B if both).
    pub slip: BTreeMap<String, WheelSlip>,
}

impl Comparison {
    /// A short printed table.
    pub fn text(&self) -> String {
        let mm = |d: &Difference| format!("rms {:.3} mm, max {:.3} mm", d.rms * 1e3, d.max * 1e3);
        let mut out = format!(
            "comparison of {} against {} over {:.3} s\n",
            self.b, self.a, self.duration
        );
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
            out += &format!(
                "  torque {j:<27} rms {:.4} N m, max {:.4} N m\n",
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

fn label(dir: &Path) -> String {
    let summary = std::fs::read_to_string(dir.join("summary.json")).ok();
    let plant = summary
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["plant"].as_str().map(str::to_string))
        .unwrap_or_else(|| "run".to_string());
    format!("{} ({plant})", dir.display())
}

/// Compares two logs of the same scenario (same control steps).
pub fn compare_logs(a: &Log, b: &Log, label_a: &str, label_b: &str) -> Result<Comparison, String> {
    let col = |log: &Log, name: &str, which: &str| {
        log.column(name)
            .ok_or_else(|| format!("{which}: the log has no column '{name}'"))
    };
    let (ta, tb) = (col(a, "t", label_a)?, col(b, "t", label_b)?);
    let n = ta.len().min(tb.len());
    if n == 0 {
        return Err("one of the logs is empty".to_string());
    }
    if let Some(i) = (0..n).find(|&i| (ta[i] - tb[i]).abs() > 1e-9) {
        return Err(format!(
            "the runs are not on the same time grid (t = {} against {} at row {}); compare runs of one scenario",
            ta[i],
            tb[i],
            i + 2
        ));
    }
    let get = |log: &Log, name: &str, which: &str| -> Result<Vec<f64>, String> {
        Ok(col(log, name, which)?[..n].to_vec())
    };
    let vec3 = |log: &Log, prefix: &str, which: &str| -> Result<Vec<[f64; 3]>, String> {
        let (x, y, z) = (
            get(log, &format!("{prefix}_x"), which)?,
            get(log, &format!("{prefix}_y"), which)?,
            get(log, &format!("{prefix}_z"), which)?,
        );
        Ok((0..n).map(|i| [x[i], y[i], z[i]]).collect())
    };
    let norm = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let (ea, eb) = (vec3(a, "ee", label_a)?, vec3(b, "ee", label_b)?);
    let end_effector = Difference::of((0..n).map(|i| {
        norm(&[
            ea[i][0] - eb[i][0],
            ea[i][1] - eb[i][1],
            ea[i][2] - eb[i][2],
        ])
    }));
    let (xa, ya) = (get(a, "base_x", label_a)?, get(a, "base_y", label_a)?);
    let (xb, yb) = (get(b, "base_x", label_b)?, get(b, "base_y", label_b)?);
    let platform_position =
        Difference::of((0..n).map(|i| ((xa[i] - xb[i]).powi(2) + (ya[i] - yb[i]).powi(2)).sqrt()));
    let (ha, hb) = (get(a, "base_yaw", label_a)?, get(b, "base_yaw", label_b)?);
    let heading_deg = Difference::of((0..n).map(|i| (hb[i] - ha[i]).to_degrees()));
    let mut torques = BTreeMap::new();
    let mut wheel_angles = BTreeMap::new();
    let summary_wheels = |log: &Log| -> Vec<String> {
        log.columns
            .iter()
            .filter_map(|c| c.strip_prefix("slip_long_").map(str::to_string))
            .collect()
    };
    for name in a.columns.iter().filter(|c| c.starts_with("tau_")) {
        let joint = &name[4..];
        if let (Ok(p), Ok(q)) = (get(a, name, label_a), get(b, name, label_b)) {
            torques.insert(
                joint.to_string(),
                Difference::of((0..n).map(|i| q[i] - p[i])),
            );
        }
    }
    // Wheel angles: the first two reduced coordinates (the torque columns' first two).
    let wheels: Vec<String> = a
        .columns
        .iter()
        .filter_map(|c| c.strip_prefix("tau_").map(str::to_string))
        .take(2)
        .collect();
    for w in &wheels {
        if let (Ok(p), Ok(q)) = (get(a, w, label_a), get(b, w, label_b)) {
            wheel_angles.insert(w.clone(), Difference::of((0..n).map(|i| q[i] - p[i])));
        }
    }
    let mut slip = BTreeMap::new();
    for (log, which) in [(a, label_a), (b, label_b)] {
        for wheel in summary_wheels(log) {
            let long = get(log, &format!("slip_long_{wheel}"), which)?;
            let lat = get(log, &format!("slip_lat_{wheel}"), which)?;
            let sliding = get(log, &format!("sliding_{wheel}"), which)?;
            let load = get(log, &format!("load_{wheel}"), which)?;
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
    let (err_a, err_b) = (vec3(a, "ee_err", label_a)?, vec3(b, "ee_err", label_b)?);
    Ok(Comparison {
        a: label_a.to_string(),
        b: label_b.to_string(),
        duration: ta[n - 1],
        end_effector,
        platform_position,
        heading_deg,
        wheel_angles,
        torques,
        tracking_a: Difference::of(err_a.iter().map(norm)),
        tracking_b: Difference::of(err_b.iter().map(norm)),
        slip,
    })
}

/// Compares two run folders.
pub fn compare_dirs(a: &Path, b: &Path) -> Result<Comparison, String> {
    let la = Log::read_csv(&a.join("log.csv"))?;
    let lb = Log::read_csv(&b.join("log.csv"))?;
    compare_logs(&la, &lb, &label(a), &label(b))
}

/// Writes `comparison.json` and overlay figures into `out`.
pub fn write_comparison(c: &Comparison, a: &Path, b: &Path, out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let json = serde_json::to_string_pretty(c).map_err(|e| e.to_string())?;
    std::fs::write(out.join("comparison.json"), json + "\n")
        .map_err(|e| format!("{}: {e}", out.display()))?;
    let la = Log::read_csv(&a.join("log.csv"))?;
    let lb = Log::read_csv(&b.join("log.csv"))?;
    for figure in overlay_figures(&la, &lb, &c.a, &c.b) {
        save(&figure, out)?;
    }
    Ok(())
}

fn figure(
    name: &str,
    title: &str,
    x: &str,
    y: &str,
    series: Vec<Option<Series>>,
    equal_axes: bool,
) -> Figure {
    Figure {
        name: name.into(),
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series: series.into_iter().flatten().collect(),
        equal_axes,
    }
}

/// Overlays of two runs: end-effector path, platform path, heading, z error, slip.
pub fn overlay_figures(a: &Log, b: &Log, label_a: &str, label_b: &str) -> Vec<Figure> {
    let short = |l: &str| {
        l.rsplit('(')
            .next()
            .map_or(l.to_string(), |s| s.trim_end_matches(')').to_string())
    };
    let (na, nb) = (short(label_a), short(label_b));
    let deg = 180.0 / std::f64::consts::PI;
    let mut figures = vec![
        figure(
            "overlay_xy",
            "end effector in the horizontal plane",
            "x [m]",
            "y [m]",
            vec![
                series(a, "ee_des_x", "ee_des_y", "desired", 1.0),
                series(a, "ee_x", "ee_y", &na, 1.0),
                series(b, "ee_x", "ee_y", &nb, 1.0),
            ],
            true,
        ),
        figure(
            "overlay_platform",
            "platform (root frame) path",
            "x [m]",
            "y [m]",
            vec![
                series(a, "base_x", "base_y", &na, 1.0),
                series(b, "base_x", "base_y", &nb, 1.0),
            ],
            true,
        ),
        figure(
            "overlay_heading",
            "platform heading",
            "t [s]",
            "heading [deg]",
            vec![
                series(a, "t", "base_yaw", &na, deg),
                series(b, "t", "base_yaw", &nb, deg),
            ],
            false,
        ),
        figure(
            "overlay_z_error",
            "end-effector z error",
            "t [s]",
            "error [mm]",
            vec![
                series(a, "t", "ee_err_z", &na, 1e3),
                series(b, "t", "ee_err_z", &nb, 1e3),
            ],
            false,
        ),
    ];
    let slip: Vec<Option<Series>> = [a, b]
        .iter()
        .flat_map(|log| {
            log.columns
                .iter()
                .filter(|c| c.starts_with("slip_long_") || c.starts_with("slip_lat_"))
                .map(|c| series(log, "t", c, c, 1.0))
                .collect::<Vec<_>>()
        })
        .collect();
    if slip.iter().any(Option::is_some) {
        figures.push(figure(
            "slip",
            "contact slip velocity per wheel",
            "t [s]",
            "slip [m/s]",
            slip,
            false,
        ));
    }
    figures
}
