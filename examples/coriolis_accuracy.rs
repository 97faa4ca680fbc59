//! Which Coriolis treatment of the Rapier plant is closer to the converged trajectory? Every
//! shipped scenario runs closed loop on the Rapier plant (the first 6 s, 1 ms control period)
//! with the semi-implicit default and with `[rapier] coriolis = "explicit"`, each at the 1 ms
//! plant step and at 0.1 ms (ten substeps, the controller still at 1 ms). The 0.1 ms runs are
//! the reference; how far apart the two references are is the floor below which a difference
//! says nothing (it is large on the stick–slip scenarios, which roundoff alone moves by mm).
//!
//! Prints, per scenario, the largest deviation of the platform position (mm) and of the arm's
//! joint angles (mrad) from the semi-implicit 0.1 ms reference, sampled every 0.1 s, and writes
//! the table as CSV.
//!
//! `cargo run --release --example coriolis_accuracy [-- --out out/coriolis_accuracy.csv]`

use mobman::log::{JointRole, SignalKind};
use mobman::plant::{CoriolisTreatment, PlantKind};
use mobman::simulation::Scenario;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The horizon of every run, s.
const HORIZON: f64 = 6.0;
/// Sampling period of the comparison, s.
const SAMPLE_PERIOD: f64 = 0.1;
/// Substeps of the reference runs.
const REFERENCE_SUBSTEPS: usize = 10;

/// What a run is compared by, sampled every [`SAMPLE_PERIOD`]: the platform position (m) and
/// the arm's joint angles (rad).
struct Samples {
    platform: Vec<[f64; 2]>,
    arm: Vec<Vec<f64>>,
}

fn sampled(
    file: &Path,
    coriolis: CoriolisTreatment,
    substeps: usize,
) -> Result<(String, Samples), String> {
    let mut s = Scenario::load(file).map_err(|e| e.to_string())?;
    s.config.simulation.duration = s.config.simulation.duration.min(HORIZON);
    s.config.plants.rapier.coriolis = coriolis;
    let period = s.config.simulation.control_period;
    s.set_plant_step(period / substeps as f64)
        .map_err(|e| e.to_string())?;
    let out = s
        .run(PlantKind::Rapier, false)
        .map_err(|e| format!("{}: {e}", file.display()))?;
    // The base coordinates come in the order x, y, yaw.
    let coordinates_of = |role: JointRole| -> Vec<usize> {
        out.schema
            .find(|kind| *kind == SignalKind::Coordinate { role })
            .map(|(i, _)| i)
            .collect()
    };
    let (base, arm) = (
        coordinates_of(JointRole::Base),
        coordinates_of(JointRole::Arm),
    );
    let [x, y, ..] = base[..] else {
        return Err(format!(
            "{}: the log has no base coordinates",
            file.display()
        ));
    };
    let every = ((SAMPLE_PERIOD / period).round() as usize).max(1);
    let rows = || out.log.rows.iter().step_by(every);
    let samples = Samples {
        platform: rows().map(|r| [r[x], r[y]]).collect(),
        arm: rows()
            .map(|r| arm.iter().map(|&i| r[i]).collect())
            .collect(),
    };
    Ok((s.config.name.clone(), samples))
}

/// The largest platform distance (m) and arm joint difference (rad) over the common samples.
fn deviation(a: &Samples, b: &Samples) -> (f64, f64) {
    let platform = a
        .platform
        .iter()
        .zip(&b.platform)
        .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
        .fold(0.0, f64::max);
    let arm = a
        .arm
        .iter()
        .zip(&b.arm)
        .flat_map(|(ra, rb)| ra.iter().zip(rb).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    (platform, arm)
}

struct Row {
    name: String,
    /// Semi-implicit 0.1 ms against explicit 0.1 ms: the references' own spread.
    floor: (f64, f64),
    semi_implicit: (f64, f64),
    explicit: (f64, f64),
}

fn measure(file: &Path) -> Result<Row, String> {
    let (name, reference) = sampled(file, CoriolisTreatment::Implicit, REFERENCE_SUBSTEPS)?;
    let (_, explicit_reference) = sampled(file, CoriolisTreatment::Explicit, REFERENCE_SUBSTEPS)?;
    let (_, semi_implicit) = sampled(file, CoriolisTreatment::Implicit, 1)?;
    let (_, explicit) = sampled(file, CoriolisTreatment::Explicit, 1)?;
    Ok(Row {
        name,
        floor: deviation(&reference, &explicit_reference),
        semi_implicit: deviation(&reference, &semi_implicit),
        explicit: deviation(&reference, &explicit),
    })
}

fn main() -> ExitCode {
    let mut out = PathBuf::from("out/coriolis_accuracy.csv");
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        match (flag.as_str(), args.next()) {
            ("--out", Some(path)) => out = PathBuf::from(path),
            _ => {
                eprintln!("usage: coriolis_accuracy [--out FILE.csv]");
                return ExitCode::FAILURE;
            }
        }
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(entries) => entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect(),
        Err(e) => {
            eprintln!("{}: {e}", dir.display());
            return ExitCode::FAILURE;
        }
    };
    files.sort();
    eprintln!(
        "{} scenarios x 4 Rapier runs of {HORIZON} s (two at 0.1 ms steps)...",
        files.len()
    );
    let rows: Vec<Result<Row, String>> = files.par_iter().map(|f| measure(f)).collect();

    let mut csv = String::from(
        "scenario,spread_platform_m,spread_arm_rad,implicit_platform_m,implicit_arm_rad,explicit_platform_m,explicit_arm_rad\n",
    );
    println!(
        "largest deviation from the semi-implicit 0.1 ms run over the first {HORIZON} s: platform position (mm) / arm joints (mrad)"
    );
    println!(
        "{:<18} {:>19} {:>19} {:>19}  platform closer",
        "scenario", "0.1 ms runs apart", "semi-implicit 1 ms", "explicit 1 ms"
    );
    let mm = |(p, a): (f64, f64)| format!("{:.4} / {:.4}", 1e3 * p, 1e3 * a);
    let mut failed = false;
    for row in rows {
        match row {
            Ok(r) => {
                let closer = if r.floor.0 >= r.semi_implicit.0.min(r.explicit.0) {
                    "(within the spread)"
                } else if r.explicit.0 <= r.semi_implicit.0 {
                    "explicit"
                } else {
                    "semi-implicit"
                };
                println!(
                    "{:<18} {:>19} {:>19} {:>19}  {closer}",
                    r.name,
                    mm(r.floor),
                    mm(r.semi_implicit),
                    mm(r.explicit)
                );
                csv += &format!(
                    "{},{:e},{:e},{:e},{:e},{:e},{:e}\n",
                    r.name,
                    r.floor.0,
                    r.floor.1,
                    r.semi_implicit.0,
                    r.semi_implicit.1,
                    r.explicit.0,
                    r.explicit.1
                );
            }
            Err(e) => {
                eprintln!("{e}");
                failed = true;
            }
        }
    }
    if let Some(parent) = out.parent() {
        if let Err(e) = std::fs::create_dir_all(parent) {
            eprintln!("{}: {e}", parent.display());
            return ExitCode::FAILURE;
        }
    }
    if let Err(e) = std::fs::write(&out, csv) {
        eprintln!("{}: {e}", out.display());
        return ExitCode::FAILURE;
    }
    println!("table written to {}", out.display());
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
