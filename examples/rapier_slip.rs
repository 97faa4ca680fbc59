//! mobman's headline: the report's Chapter 5 run (Chapter 4 Simulation I trajectory, the
//! interaction controller) on three plants: the ideal Lagrange–d'Alembert plant, the Dugoff
//! tyre-slip plant and the Rapier contact plant, at the report's μ = 0.8 and on a slippery
//! floor; a table of tracking, slip and drift, and overlay figures. A second table compares the
//! two slip plants over a range of μ. Exits non-zero if any run stops early.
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

/// The Chapter 5 scenario with the floor's friction set to `friction` on both slip plants.
fn load(path: &Path, friction: f64) -> Result<Scenario, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut config = ScenarioFile::parse(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    config.plants.set_friction(friction);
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
    let case = |scenario, plant: PlantKind, mu: f64, root: &Path| {
        let dir = root.join(format!("{plant}_mu{mu}"));
        Case {
            label: format!("{plant} μ={mu}"),
            scenario,
            plant,
            comparison_dir: dir.join("comparison"),
            dir,
        }
    };
    let mut cases = vec![case(&grippy, PlantKind::Analytic, 0.8, &args.out)];
    cases[0].label = "analytic (no slip)".into();
    for (scenario, mu) in [(&grippy, 0.8), (&slippery, args.slippery)] {
        for plant in [PlantKind::Slip, PlantKind::Rapier] {
            cases.push(case(scenario, plant, mu, &args.out));
        }
    }
    let results = run_cases(&cases, true, true).map_err(|e| e.to_string())?;
    println!(
        "Chapter 5 run (Chapter 4 Sim. I trajectory, interaction controller), 12 s at 1 ms:\n"
    );
    print!("{}", cases_table(&results));
    let mut ok = results.iter().all(|r| r.outcome.summary.failure.is_none());
    // The slippery floor, animated: the ideal run and both slip plants overlaid.
    let gif = args.out.join("slippery.gif");
    let slippery_dirs: Vec<PathBuf> = cases
        .iter()
        .zip(&results)
        .filter(|(c, _)| c.plant == PlantKind::Analytic || std::ptr::eq(c.scenario, &slippery))
        .map(|(_, r)| r.dir.clone())
        .collect();
    let frames =
        mobman::plot::animate_runs(&slippery_dirs, &gif, 25.0).map_err(|e| e.to_string())?;
    println!(
        "\n{frames} frames of the slippery runs in {}",
        gif.display()
    );
    // The same runs in 3D, one page that opens offline in a browser.
    let page = args.out.join("slippery.html");
    let started = std::time::Instant::now();
    let view = mobman::plot::view::view_runs(&slippery_dirs, &page).map_err(|e| e.to_string())?;
    println!(
        "{} frames of the slippery runs in 3D in {} ({:.1} MB, written in {:.2} s)",
        view.frames,
        page.display(),
        view.bytes as f64 / 1e6,
        started.elapsed().as_secs_f64()
    );

    // The two slip plants over a range of floors, without figures.
    let sweep = args.out.join("mu_sweep");
    let floors = [0.05, 0.1, 0.2, 0.4, 0.8];
    let scenarios: Vec<Scenario> = floors
        .iter()
        .map(|&mu| load(&path, mu))
        .collect::<Result<_, _>>()?;
    let mut cases = vec![case(&grippy, PlantKind::Analytic, 0.8, &sweep)];
    cases[0].label = "analytic (no slip)".into();
    for (scenario, &mu) in scenarios.iter().zip(&floors) {
        for plant in [PlantKind::Slip, PlantKind::Rapier] {
            cases.push(case(scenario, plant, mu, &sweep));
        }
    }
    let results = run_cases(&cases, false, false).map_err(|e| e.to_string())?;
    println!("\nThe two slip plants against the floor's friction (same run):\n");
    print!("{}", cases_table(&results));
    ok &= results.iter().all(|r| r.outcome.summary.failure.is_none());
    println!(
        "\nslip = speed of the wheel's contact point; drift = largest distance between the platform and \
         the analytic run's.\nlogs, summaries, figures and overlays (comparison/) in {}",
        args.out.display()
    );
    Ok(ok)
}
