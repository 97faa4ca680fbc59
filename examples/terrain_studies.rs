//! Terrain studies (issue 35, docs/validation.md "Terrain"):
//!
//! 1. **Grade × μ**: the report's robot up a grade and through a half turn across it
//!    (`scenarios/terrain/grade_drive.toml`) on every plant, over grades 0–50 % and floors
//!    μ = 0.2–0.8: where each plant loses traction (the no-slip plant stops, typed; the contact
//!    plants slide), where the robot tips, and how far the contact plants end from the no-slip
//!    one where it holds. A table, `grade_mu.csv` and the figure `grade_mu.png`/`.svg`.
//! 2. **Split-μ braking** (`scenarios/terrain/split_mu_brake.toml`): the yaw of the slip and
//!    Rapier plants braking with one wheel on μ = 0.1, the other on 0.8, against time;
//!    `split_mu.csv` and the figure `split_mu_yaw.png`/`.svg`.
//!
//! `cargo run --release --example terrain_studies [-- --out out/terrain_studies]`

use mobman::plant::PlantKind;
use mobman::plot::{save, Figure, Series};
use mobman::simulation::{FailureKind, RunOutcome, Scenario, ScenarioFile};
use plotters::prelude::*;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const GRADES: [f64; 6] = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
const FLOORS: [f64; 4] = [0.2, 0.4, 0.6, 0.8];
/// Slip speed above which a contact plant's wheel counts as having lost traction, m/s (a
/// gripping wheel creeps at well under a millimetre a second; the summary's `slip_max` says
/// how far past this each went).
const SLIDING: f64 = 0.01;

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/terrain/{name}.toml"))
}

/// `grade_drive` on a grade of `grade` and a floor of μ `mu` (both contact plants').
fn grade_drive(grade: f64, mu: f64) -> Result<Scenario, String> {
    let path = scenario_path("grade_drive");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut config = ScenarioFile::parse(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    config.plants.set_friction(mu);
    if let Some(t) = config.terrain.as_mut() {
        t.grade = grade;
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    Scenario::from_config(config, &path.display().to_string(), dir).map_err(|e| e.to_string())
}

/// What became of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Outcome {
    /// Ran to the end with its wheels gripping.
    Holds,
    /// Ran to the end without leaving its start: the twist controller's ramp, its traction
    /// bound taken by the grade, allows no acceleration.
    Parks,
    /// The no-slip plant's typed traction failure, or a contact plant's wheel sliding.
    LosesTraction,
    /// It tipped over.
    Tips,
    /// Any other stop.
    Other,
}

impl Outcome {
    fn name(self) -> &'static str {
        match self {
            Outcome::Holds => "holds",
            Outcome::Parks => "parks",
            Outcome::LosesTraction => "loses traction",
            Outcome::Tips => "tips",
            Outcome::Other => "other",
        }
    }
    fn colour(self) -> RGBColor {
        match self {
            Outcome::Holds => RGBColor(44, 160, 44),
            Outcome::Parks => RGBColor(31, 119, 180),
            Outcome::LosesTraction => RGBColor(255, 127, 14),
            Outcome::Tips => RGBColor(214, 39, 40),
            Outcome::Other => RGBColor(127, 127, 127),
        }
    }
}

struct Row {
    grade: f64,
    mu: f64,
    plant: PlantKind,
    outcome: Outcome,
    /// When it stopped or first slid, s (none: it held to the end).
    at: Option<f64>,
    /// The largest slip speed of its wheels, m/s (contact plants).
    slip: f64,
    /// How far up the slope it got, m.
    climbed: f64,
    /// The largest distance of its platform from the no-slip plant's, m (where that ran).
    apart: Option<f64>,
    /// The failure's message, if it stopped.
    reason: String,
}

fn column(o: &RunOutcome, name: &str) -> Vec<f64> {
    o.log.column(name).unwrap_or_default()
}

fn classify(plant: PlantKind, o: &RunOutcome) -> (Outcome, Option<f64>, f64) {
    let slip = (o.summary.slip.values()).map(|w| w.max).fold(0.0, f64::max);
    if let Some(f) = &o.summary.failure {
        let outcome = match f.kind() {
            FailureKind::TractionLost => Outcome::LosesTraction,
            FailureKind::TippedOver | FailureKind::WheelLiftOff | FailureKind::SupportLiftOff => {
                Outcome::Tips
            }
            _ => Outcome::Other,
        };
        return (outcome, Some(f.time()), slip);
    }
    if plant != PlantKind::Analytic && slip > SLIDING {
        // The first step a wheel slid faster than SLIDING.
        let t = column(o, "t");
        let first = o
            .log
            .columns
            .iter()
            .filter(|c| c.starts_with("slip_long_") || c.starts_with("slip_lat_"))
            .filter_map(|c| {
                let v = column(o, c);
                v.iter().position(|s| s.abs() > SLIDING).map(|i| t[i])
            })
            .reduce(f64::min);
        return (Outcome::LosesTraction, first, slip);
    }
    (Outcome::Holds, None, slip)
}

fn apart(a: &RunOutcome, b: &RunOutcome) -> f64 {
    let (xa, ya) = (column(a, "base_x"), column(a, "base_y"));
    let (xb, yb) = (column(b, "base_x"), column(b, "base_y"));
    (0..xa.len().min(xb.len()))
        .map(|i| (xa[i] - xb[i]).hypot(ya[i] - yb[i]))
        .fold(0.0, f64::max)
}

fn grade_mu() -> Result<Vec<Row>, String> {
    let points: Vec<(f64, f64)> = GRADES
        .iter()
        .flat_map(|&g| FLOORS.iter().map(move |&m| (g, m)))
        .collect();
    let rows: Result<Vec<Vec<Row>>, String> = points
        .par_iter()
        .map(|&(grade, mu)| {
            let s = grade_drive(grade, mu)?;
            let runs: Vec<RunOutcome> = PlantKind::ALL
                .iter()
                .map(|&p| s.run(p, false).map_err(|e| e.to_string()))
                .collect::<Result<_, _>>()?;
            let reference = (runs[0].summary.failure.is_none()).then_some(&runs[0]);
            Ok(PlantKind::ALL
                .iter()
                .zip(&runs)
                .map(|(&plant, o)| {
                    let (mut outcome, at, slip) = classify(plant, o);
                    let climbed = column(o, "base_x").into_iter().fold(0.0, f64::max);
                    if outcome == Outcome::Holds && climbed < 0.05 {
                        outcome = Outcome::Parks;
                    }
                    Row {
                        grade,
                        mu,
                        plant,
                        outcome,
                        at,
                        slip,
                        climbed,
                        apart: reference
                            .filter(|_| plant != PlantKind::Analytic)
                            .map(|r| apart(r, o)),
                        reason: o
                            .summary
                            .failure
                            .as_ref()
                            .map_or(String::new(), |f| f.to_string()),
                    }
                })
                .collect())
        })
        .collect();
    Ok(rows?.into_iter().flatten().collect())
}

fn write_grade_mu(rows: &[Row], out: &Path) -> Result<(), String> {
    let mut csv = csv::Writer::from_path(out.join("grade_mu.csv")).map_err(|e| e.to_string())?;
    csv.write_record([
        "grade",
        "mu",
        "plant",
        "outcome",
        "at_s",
        "slip_max_mps",
        "climbed_m",
        "apart_m",
        "reason",
    ])
    .map_err(|e| e.to_string())?;
    for r in rows {
        csv.write_record([
            r.grade.to_string(),
            r.mu.to_string(),
            r.plant.name().to_string(),
            r.outcome.name().to_string(),
            r.at.map_or(String::new(), |t| format!("{t:.3}")),
            format!("{:.4}", r.slip),
            format!("{:.3}", r.climbed),
            r.apart.map_or(String::new(), |a| format!("{a:.4}")),
            r.reason.clone(),
        ])
        .map_err(|e| e.to_string())?;
    }
    csv.flush().map_err(|e| e.to_string())?;
    mobman::plot::register_font();
    for (file, svg) in [("grade_mu.png", false), ("grade_mu.svg", true)] {
        let path = out.join(file);
        if svg {
            draw_grade_mu(
                SVGBackend::new(&path, (1200, 420)).into_drawing_area(),
                rows,
            )?;
        } else {
            draw_grade_mu(
                BitMapBackend::new(&path, (1200, 420)).into_drawing_area(),
                rows,
            )?;
        }
    }
    Ok(())
}

/// One panel per plant: each (μ, grade) point coloured by its outcome, and the line
/// `grade = μ` (steeper than that nothing holds, the caster carrying no traction).
fn draw_grade_mu<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    rows: &[Row],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    root.fill(&WHITE).map_err(e)?;
    let panels = root.split_evenly((1, 3));
    for (panel, plant) in panels.iter().zip(PlantKind::ALL) {
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{plant} plant: grade_drive"), ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(45)
            .build_cartesian_2d(0.1..0.9, -0.05..0.55)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("floor μ")
            .y_desc("grade (rise / run)")
            .draw()
            .map_err(e)?;
        chart
            .draw_series(LineSeries::new([(0.1, 0.1), (0.55, 0.55)], BLACK.mix(0.4)))
            .map_err(e)?;
        for outcome in [
            Outcome::Holds,
            Outcome::LosesTraction,
            Outcome::Tips,
            Outcome::Other,
        ] {
            let points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.plant == plant && r.outcome == outcome)
                .map(|r| (r.mu, r.grade))
                .collect();
            if points.is_empty() {
                continue;
            }
            let colour = outcome.colour();
            chart
                .draw_series(
                    points
                        .into_iter()
                        .map(|p| Circle::new(p, 7, colour.filled())),
                )
                .map_err(e)?
                .label(outcome.name())
                .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(e)?;
    }
    root.present().map_err(e)
}

fn split_mu(out: &Path) -> Result<Vec<(PlantKind, f64, Option<String>)>, String> {
    let s = Scenario::load(scenario_path("split_mu_brake")).map_err(|e| e.to_string())?;
    let runs: Vec<(PlantKind, RunOutcome)> = PlantKind::ALL
        .par_iter()
        .map(|&p| s.run(p, false).map(|o| (p, o)).map_err(|e| e.to_string()))
        .collect::<Result<_, _>>()?;
    let mut csv = csv::Writer::from_path(out.join("split_mu.csv")).map_err(|e| e.to_string())?;
    csv.write_record(["plant", "t", "yaw_rad", "x_m", "y_m"])
        .map_err(|e| e.to_string())?;
    let mut series = Vec::new();
    let mut finals = Vec::new();
    for (plant, o) in &runs {
        let (t, yaw, x, y) = (
            column(o, "t"),
            column(o, "base_yaw"),
            column(o, "base_x"),
            column(o, "base_y"),
        );
        for i in (0..t.len()).step_by(10) {
            csv.write_record([
                plant.name().to_string(),
                format!("{:.3}", t[i]),
                format!("{:.6}", yaw[i]),
                format!("{:.5}", x[i]),
                format!("{:.5}", y[i]),
            ])
            .map_err(|e| e.to_string())?;
        }
        let points: Vec<(f64, f64)> = t.iter().zip(&yaw).map(|(&t, &y)| (t, 1e3 * y)).collect();
        series.push(Some(
            Series::solid(&o.summary.plant_label, points)
                .coloured(mobman::plot::plant_colour(*plant)),
        ));
        let failure = o.summary.failure.as_ref().map(|f| f.to_string());
        finals.push((*plant, *yaw.last().unwrap_or(&f64::NAN), failure));
    }
    csv.flush().map_err(|e| e.to_string())?;
    let figure = Figure::new(
        "split_mu_yaw",
        "split-μ braking: left wheel on μ = 0.1, right on 0.8, braking at t = 2 s",
        ("t [s]", "heading [mrad]"),
        series,
        false,
    );
    save(&figure, out).map_err(|e| e.to_string())?;
    Ok(finals)
}

fn main() -> ExitCode {
    let mut out = PathBuf::from("out/terrain_studies");
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        match (flag.as_str(), it.next()) {
            ("--out", Some(v)) => out = PathBuf::from(v),
            _ => {
                eprintln!("usage: terrain_studies [--out DIR]");
                return ExitCode::FAILURE;
            }
        }
    }
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("{}: {e}", out.display());
        return ExitCode::FAILURE;
    }
    println!(
        "grade × μ on grade_drive ({} runs)…",
        GRADES.len() * FLOORS.len() * 3
    );
    let rows = match grade_mu() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    println!(
        "{:>6} {:>5}  {:<22} {:<22} {:<22}",
        "grade", "μ", "analytic", "slip", "rapier"
    );
    for chunk in rows.chunks(3) {
        let cell = |r: &Row| {
            let at = r.at.map_or(String::new(), |t| format!(" at {t:.1} s"));
            let apart = r
                .apart
                .map_or(String::new(), |a| format!(", {:.1} mm", 1e3 * a));
            format!("{}{at}{apart}", r.outcome.name())
        };
        println!(
            "{:>6} {:>5}  {:<22} {:<22} {:<22}",
            chunk[0].grade,
            chunk[0].mu,
            cell(&chunk[0]),
            cell(&chunk[1]),
            cell(&chunk[2])
        );
    }
    if let Err(e) = write_grade_mu(&rows, &out) {
        eprintln!("{e}");
        return ExitCode::FAILURE;
    }
    println!("split-μ braking…");
    match split_mu(&out) {
        Ok(finals) => {
            for (plant, yaw, failure) in finals {
                match failure {
                    Some(f) => println!("  {plant}: stopped: {f}"),
                    None => println!("  {plant}: final heading {:.1} mrad", 1e3 * yaw),
                }
            }
        }
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    }
    println!(
        "wrote grade_mu.csv/.png/.svg and split_mu.csv, split_mu_yaw.png/.svg into {}",
        out.display()
    );
    ExitCode::SUCCESS
}
