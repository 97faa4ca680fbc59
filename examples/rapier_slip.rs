//! mobman's headline: the report's Chapter 5 run (Chapter 4 Simulation I trajectory, the
//! interaction controller) on the ideal Lagrange–d'Alembert plant, on the Rapier contact plant
//! at μ = 0.8, and on a slippery floor; a table of tracking, slip and drift, and overlay figures.
//!
//! `cargo run --release --example rapier_slip [-- --mu 0.05 --out out/rapier_slip]`

use mobman::compare::{compare_logs, write_comparison};
use mobman::simulation::{run_on, write_outputs, RunOutcome, Scenario, ScenarioFile};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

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
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let args = args()?;
    let scenario_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/ch5_sim1.toml");
    let cases = [
        ("analytic", "analytic", 0.8),
        ("rapier μ=0.8", "rapier", 0.8),
        ("rapier μ=slippery", "rapier", args.slippery),
    ];
    let mut runs: Vec<(String, RunOutcome, PathBuf, f64)> = Vec::new();
    for (label, plant, mu) in cases {
        let scenario = load(&scenario_path, mu)?;
        let started = Instant::now();
        let outcome = run_on(&scenario, plant, true).map_err(|e| e.to_string())?;
        let seconds = started.elapsed().as_secs_f64();
        let dir = args.out.join(format!("{plant}_mu{mu}"));
        write_outputs(&outcome, &dir)?;
        mobman::plot::plot_run(&dir)?;
        let label = if plant == "analytic" {
            label.to_string()
        } else {
            format!("rapier μ={mu}")
        };
        if let Some(f) = &outcome.summary.failure {
            eprintln!("warning: {label} stopped early: {f}");
        }
        runs.push((label, outcome, dir, seconds));
    }
    let reference = &runs[0].1.log;
    println!(
        "Chapter 5 run (Chapter 4 Sim. I trajectory, interaction controller), 12 s at 1 ms:\n"
    );
    println!(
        "{:<20} {:>10} {:>10} {:>12} {:>12} {:>12} {:>14} {:>10}",
        "plant",
        "rms err",
        "final err",
        "settle 10mm",
        "slip rms",
        "slip max",
        "drift vs anal.",
        "wall time"
    );
    println!(
        "{:<20} {:>10} {:>10} {:>12} {:>12} {:>12} {:>14} {:>10}",
        "", "[mm]", "[mm]", "[s]", "[m/s]", "[m/s]", "max [mm]", "[s]"
    );
    for (label, outcome, dir, seconds) in &runs {
        let s = &outcome.summary;
        let c = compare_logs(reference, &outcome.log, "analytic", label)?;
        let (slip_rms, slip_max) = c.slip.values().fold((0.0_f64, 0.0_f64), |(r, m), w| {
            (r.max(w.slip_speed.rms), m.max(w.slip_speed.max))
        });
        let slip = |x: f64| {
            if c.slip.is_empty() {
                "-".to_string()
            } else {
                format!("{x:.2e}")
            }
        };
        println!(
            "{:<20} {:>10.3} {:>10.3} {:>12} {:>12} {:>12} {:>14.3} {:>10.2}",
            label,
            s.rms_error * 1e3,
            s.final_error * 1e3,
            s.convergence_time_10mm
                .map_or("never".to_string(), |t| format!("{t:.3}")),
            slip(slip_rms),
            slip(slip_max),
            c.platform_position.max * 1e3,
            seconds
        );
        if label != "analytic" {
            write_comparison(&c, &runs[0].2, dir, &dir.join("comparison"))?;
        }
    }
    println!(
        "\nslip = speed of the wheel's contact point; drift = largest distance between the platform and \
         the analytic run's.\nlogs, summaries, figures and overlays (comparison/) in {}",
        args.out.display()
    );
    Ok(())
}
