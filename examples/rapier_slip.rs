//! mobman's headline: the report's Chapter 5 run (Chapter 4 Simulation I trajectory, the
//! interaction controller) on the ideal Lagrange–d'Alembert plant, on the Rapier contact plant
//! at μ = 0.8, and on a slippery floor; a table of tracking, slip and drift, and overlay figures.
//! Exits non-zero if any run stops early.
//!
//! `cargo run --release --example rapier_slip [-- --mu 0.05 --out out/rapier_slip]`

use mobman::compare::{cases_table, run_cases, Case};
use mobman::plant::PlantKind;
use mobman::simulation::{Scenario, ScenarioFile};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

struct Args {
    slippery: f64,
    out: PathBuf,
}

fn args() -> Result<Args, String> {
    let mut a = Args {
        slippery: 0.05,
        out: PathBuf::from("out/rapier_slip"),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        match flag.as_str() {
            "--mu" => {
                a.slippery = value
                    .parse()
                    .map_err(|_| format!("--mu {value}: not a number"))?
            }
            "--out" => a.out = PathBuf::from(value),
            other => {
                return Err(format!(
                    "unknown option {other}; the options are --mu and --out"
                ))
            }
        }
    }
    Ok(a)
}

/// The Chapter 5 scenario with the Rapier plant's friction set to `friction`.
fn load(path: &Path, friction: f64) -> Result<Scenario, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut config: ScenarioFile =
        toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    config.rapier.friction = friction;
    let dir = path.parent().unwrap_or(Path::new("."));
    Scenario::from_config(config, &path.display().to_string(), dir).map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => {
            eprintln!("error: a run stopped early (see its row above and its summary.json)");
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<bool, String> {
    let args = args()?;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/ch5_sim1.toml");
    let grippy = load(&path, 0.8)?;
    let slippery = load(&path, args.slippery)?;
    let case = |label: String, scenario, plant: PlantKind, mu: f64| {
        let dir = args.out.join(format!("{plant}_mu{mu}"));
        Case {
            label,
            scenario,
            plant,
            comparison_dir: dir.join("comparison"),
            dir,
        }
    };
    let cases = [
        case("analytic".into(), &grippy, PlantKind::Analytic, 0.8),
        case("rapier μ=0.8".into(), &grippy, PlantKind::Rapier, 0.8),
        case(
            format!("rapier μ={}", args.slippery),
            &slippery,
            PlantKind::Rapier,
            args.slippery,
        ),
    ];
    let results = run_cases(&cases, true, true).map_err(|e| e.to_string())?;
    println!(
        "Chapter 5 run (Chapter 4 Sim. I trajectory, interaction controller), 12 s at 1 ms:\n"
    );
    print!("{}", cases_table(&results));
    println!(
        "\nslip = speed of the wheel's contact point; drift = largest distance between the platform and \
         the analytic run's.\nlogs, summaries, figures and overlays (comparison/) in {}",
        args.out.display()
    );
    Ok(results.iter().all(|r| r.outcome.summary.failure.is_none()))
}
