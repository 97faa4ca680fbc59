//! Which Coriolis treatment of the Rapier plant is closer to the converged trajectory? Every
//! shipped scenario runs closed loop on the Rapier plant (the first 6 s, 1 ms control period)
//! with the semi-implicit default and with `[rapier] coriolis = "explicit"`, each at the 1 ms
//! plant step and at 0.1 ms (ten substeps, the controller still at 1 ms). The 0.1 ms runs are
//! the reference; how far apart the two references are is the floor below which a difference
//! says nothing (it is large on the stick–slip scenarios, which roundoff alone moves by mm).
//!
//! Prints, per scenario, the largest deviation of the coordinates (m or rad) from the
//! semi-implicit 0.1 ms reference, sampled every 0.1 s, and writes the table as CSV.
//!
//! `cargo run --release --example coriolis_accuracy [-- --out out/coriolis_accuracy.csv]`

use mobman::log::SignalKind;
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

/// Coordinates sampled every [`SAMPLE_PERIOD`].
type Samples = Vec<Vec<f64>>;

fn sampled_coordinates(
    file: &Path,
    coriolis: CoriolisTreatment,
    substeps: usize,
) -> Result<(String, Samples), String> {
    let mut s = Scenario::load(file).map_err(|e| e.to_string())?;
    s.config.simulation.duration = s.config.simulation.duration.min(HORIZON);
    s.config.rapier.coriolis = coriolis;
    let period = s.config.simulation.control_period;
    s.config.simulation.plant_step = period / substeps as f64;
    s.substeps = substeps;
    let out = s
        .run(PlantKind::Rapier, false)
        .map_err(|e| format!("{}: {e}", file.display()))?;
    let keep: Vec<usize> = out
        .schema
        .signals
        .iter()
        .enumerate()
        .filter(|(_, sig)| matches!(sig.kind, SignalKind::Coordinate { .. }))
        .map(|(i, _)| i)
        .collect();
    let every = ((SAMPLE_PERIOD / period).round() as usize).max(1);
    let rows = out
        .log
        .rows
        .iter()
        .step_by(every)
        .map(|r| keep.iter().map(|&i| r[i]).collect())
        .collect();
    Ok((s.config.name.clone(), rows))
}

/// The largest coordinate difference over the common samples.
fn deviation(a: &Samples, b: &Samples) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(ra, rb)| ra.iter().zip(rb).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max)
}

struct Row {
    name: String,
    /// Semi-implicit 0.1 ms against explicit 0.1 ms: the references' own spread.
    floor: f64,
    semi_implicit: f64,
    explicit: f64,
}

fn measure(file: &Path) -> Result<Row, String> {
    let (name, reference) =
        sampled_coordinates(file, CoriolisTreatment::Implicit, REFERENCE_SUBSTEPS)?;
    let (_, explicit_reference) =
        sampled_coordinates(file, CoriolisTreatment::Explicit, REFERENCE_SUBSTEPS)?;
    let (_, semi_implicit) = sampled_coordinates(file, CoriolisTreatment::Implicit, 1)?;
    let (_, explicit) = sampled_coordinates(file, CoriolisTreatment::Explicit, 1)?;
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

    let mut csv = String::from("scenario,reference_spread,semi_implicit_1ms,explicit_1ms\n");
    println!(
        "largest coordinate deviation from the semi-implicit 0.1 ms run (m or rad), first {HORIZON} s"
    );
    println!(
        "{:<22} {:>14} {:>16} {:>13}  closer",
        "scenario", "refs' spread", "semi-implicit 1ms", "explicit 1ms"
    );
    let mut failed = false;
    for row in rows {
        match row {
            Ok(r) => {
                let closer = if r.floor >= r.semi_implicit.min(r.explicit) {
                    "(below the spread)"
                } else if r.explicit <= r.semi_implicit {
                    "explicit"
                } else {
                    "semi-implicit"
                };
                println!(
                    "{:<22} {:>14.3e} {:>16.3e} {:>13.3e}  {closer}",
                    r.name, r.floor, r.semi_implicit, r.explicit
                );
                csv += &format!(
                    "{},{:e},{:e},{:e}\n",
                    r.name, r.floor, r.semi_implicit, r.explicit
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
