//! The vendored, patched rapier3d-f64 (`vendor/`) against the published crate it patches.
//!
//! `tests/data/rapier_reference/*.csv` hold every scenario's closed-loop Rapier trajectory
//! (coordinates and rates every 0.1 s) as the **published** rapier3d-f64 0.36.1 computed it,
//! before any patch. The exact patches (kinematics reuse, block-sparse mass matrix, reused
//! factorization) must reproduce them to roundoff; the explicit Coriolis option, which changes
//! the integrator, must stay within the bounds stated here (and in `vendor/README.md`).
//!
//! Regenerating the references is only meaningful with a published crate. These were written
//! by `MOBMAN_BLESS=1 cargo test --test rapier_vendor` at commit 42c5490, the last before the
//! vendored copy; `vendor/README.md` says how to redo it after a Rapier version change.

mod common;

use mobman::log::SignalKind;
use mobman::plant::{CoriolisTreatment, PlantKind};
use mobman::simulation::Scenario;
use std::path::{Path, PathBuf};

/// Sampling period of the references, s.
const SAMPLE_PERIOD: f64 = 0.1;
/// The contact frequency of the references (the default before 200 Hz), Hz.
const REFERENCE_CONTACT_FREQUENCY: f64 = 60.0;
/// The scenarios that set `[rapier] substeps = 4` when the references were computed (the
/// coupled friction solve of patch 0011 made it unnecessary).
const REFERENCE_FOUR_SUBSTEPS: [&str; 6] = [
    "big_drive",
    "big_interaction",
    "big_reach",
    "mini_drive",
    "mini_interaction",
    "mini_reach",
];
/// The references cover at most this much of each scenario, s.
const HORIZON: f64 = 6.0;

/// The shipped scenarios the references cover: those shipped when they were blessed (every
/// reference has its scenario; a scenario added since, such as the drivetrain's `ch4_motors`,
/// has none: the published crate cannot be rerun under today's plant, whose warm-start edit
/// needs patch 0013, so the corpus stays the blessed one). Unless blessing.
fn referenced_scenarios() -> Vec<PathBuf> {
    let bless = std::env::var_os("MOBMAN_BLESS").is_some();
    let (with, without): (Vec<PathBuf>, Vec<PathBuf>) =
        common::shipped_scenarios().into_iter().partition(|f| {
            let name = f.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
            bless || reference_file(name).exists()
        });
    if !without.is_empty() {
        println!("scenarios added after the references (not compared): {without:?}");
    }
    let references = std::fs::read_dir(reference_file("x").parent().expect("folder"))
        .expect("references folder")
        .count();
    assert!(
        bless || with.len() == references,
        "every reference has its scenario"
    );
    with
}

fn reference_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/rapier_reference")
        .join(format!("{name}.csv"))
}

/// A sampled trajectory: the column names and rows (`t` first).
struct Trajectory {
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
}

/// Runs `file` on the Rapier plant for at most [`HORIZON`], with the platform's initial `x`
/// moved by `dx` m, and samples its coordinates and rates.
fn rapier_trajectory(file: &Path, dx: f64, coriolis: CoriolisTreatment) -> (String, Trajectory) {
    let mut s = Scenario::load(file).unwrap_or_else(|e| panic!("{e}"));
    s.config.simulation.duration = s.config.simulation.duration.min(HORIZON);
    s.config.plants.rapier.coriolis = coriolis;
    // The references were computed at the contact frequency that was the default then, with
    // Rapier 0.36.1's diagonal friction step and its per-substep refresh of the multibody's
    // dynamics (patches 0011 and 0012 change the solution deliberately, each tested on its own),
    // with the joint friction motor mobman used then, and with the substeps the scenarios set
    // then.
    s.config.plants.rapier.contact_frequency = REFERENCE_CONTACT_FREQUENCY;
    s.config.plants.rapier.coupled_friction = false;
    s.config.plants.rapier.per_substep_dynamics = true;
    // The wheels' lateral friction as Rapier's solver splits it (the plant's split by load in
    // the warm start came later and changes the solution deliberately: tests/published.rs).
    s.config.plants.rapier.wheel_lateral_split = mobman::plant::LateralSplit::Solver;
    // The arm's links had no ground colliders then. (Joint limits, on by default since, change
    // no report scenario's run: their arms stay inside; the new platforms' scenarios set them.)
    s.config.plants.rapier.link_colliders = false;
    s.config.plants.rapier.joint_friction = mobman::plant::JointFriction::Coulomb;
    // The twist controller then took the script's steps as they are (no acceleration limit).
    if let mobman::controller::ControllerConfig::Twist {
        max_acceleration, ..
    } = &mut s.config.controller
    {
        max_acceleration.get_or_insert([f64::INFINITY; 2]);
    }
    // The task-space controller then weighed no joint by its limits (only the null-space push).
    // ... and its nominal friction at the measured rate.
    if let mobman::controller::ControllerConfig::TaskSpace {
        limit_weighting,
        friction_look_ahead,
        ..
    } = &mut s.config.controller
    {
        *limit_weighting = false;
        *friction_look_ahead = Some(0.0);
    }
    if REFERENCE_FOUR_SUBSTEPS.contains(&s.config.name.as_str()) {
        s.config.plants.rapier.solver_substeps = 4;
    }
    s.q0[0] += dx;
    let out = s
        .run(PlantKind::Rapier, false)
        .unwrap_or_else(|e| panic!("{e}"));
    let name = s.config.name.clone();
    let keep: Vec<usize> = out
        .schema
        .signals
        .iter()
        .enumerate()
        .filter(|(_, sig)| {
            matches!(
                sig.kind,
                SignalKind::Time | SignalKind::Coordinate { .. } | SignalKind::Rate { .. }
            )
        })
        .map(|(i, _)| i)
        .collect();
    let every = (SAMPLE_PERIOD / s.config.simulation.control_period).round() as usize;
    let rows = out
        .log
        .rows
        .iter()
        .step_by(every.max(1))
        .map(|r| keep.iter().map(|&i| r[i]).collect())
        .collect();
    let columns = keep.iter().map(|&i| out.log.columns[i].clone()).collect();
    (name, Trajectory { columns, rows })
}

fn write(path: &Path, t: &Trajectory) {
    let mut text = String::from(
        "# closed-loop Rapier trajectory from the published rapier3d-f64 0.36.1 (unpatched)\n",
    );
    text += &t.columns.join(",");
    text.push('\n');
    for r in &t.rows {
        let cells: Vec<String> = r.iter().map(|v| format!("{v:?}")).collect();
        text += &cells.join(",");
        text.push('\n');
    }
    std::fs::create_dir_all(path.parent().expect("parent")).expect("folder");
    std::fs::write(path, text).expect("write reference");
}

fn read(path: &Path) -> Trajectory {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (bless it with the published crate, see this file's header)",
            path.display()
        )
    });
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let columns = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().expect("number")).collect())
        .collect();
    Trajectory { columns, rows }
}

/// Largest difference over the sampled rows, separately for coordinates (m or rad) and rates.
fn deviation(reference: &Trajectory, run: &Trajectory) -> (f64, f64) {
    assert_eq!(reference.columns, run.columns, "same columns");
    assert_eq!(reference.rows.len(), run.rows.len(), "same samples");
    let (mut dq, mut dv) = (0.0f64, 0.0f64);
    for (a, b) in reference.rows.iter().zip(&run.rows) {
        for (j, name) in reference.columns.iter().enumerate().skip(1) {
            let d = (a[j] - b[j]).abs();
            assert!(d.is_finite(), "{name} is not finite");
            if name.ends_with("_rate") {
                dv = dv.max(d);
            } else {
                dq = dq.max(d);
            }
        }
    }
    (dq, dv)
}

/// How far a run moves when its initial state moves by roundoff: the scenario's own
/// sensitivity, which bounds what any roundoff-level change (a reordered sum) can be expected
/// to do.
const PERTURBATION: f64 = 1e-12;

/// Bless the references (only with the published crate) or compare the implicit default.
///
/// Scenarios whose trajectory a [`PERTURBATION`] of the initial state moves by less than 1e-9
/// (well conditioned) must match the published crate to [`EXACT_COORDINATES`] and
/// [`EXACT_RATES`]. The others (stick–slip transitions: the Chapter 3 runs, the new platforms'
/// drives) amplify roundoff to millimetres within seconds under the published crate as under
/// the patched one; for them the patched run may depart from the reference by no more than
/// [`CHAOTIC_FACTOR`] times what the perturbation does.
#[test]
fn exact_patches_reproduce_the_published_crate() {
    let bless = std::env::var_os("MOBMAN_BLESS").is_some();
    let mut table = Vec::new();
    for file in referenced_scenarios() {
        let (name, run) = rapier_trajectory(&file, 0.0, CoriolisTreatment::Implicit);
        let path = reference_file(&name);
        if bless {
            write(&path, &run);
            continue;
        }
        let (dq, dv) = deviation(&read(&path), &run);
        let (_, perturbed) = rapier_trajectory(&file, PERTURBATION, CoriolisTreatment::Implicit);
        let (sq, sv) = deviation(&run, &perturbed);
        table.push((name, dq, dv, sq, sv));
    }
    println!("scenario: patched vs published (coordinates, rates) | 1e-12 m perturbation");
    for (name, dq, dv, sq, sv) in &table {
        println!("{name:>20}: {dq:.1e} {dv:.1e} | {sq:.1e} {sv:.1e}");
    }
    for (name, dq, dv, sq, sv) in &table {
        let (bq, bv) = if *sq < 1e-9 {
            (EXACT_COORDINATES, EXACT_RATES)
        } else {
            (CHAOTIC_FACTOR * sq, CHAOTIC_FACTOR * sv)
        };
        assert!(
            dq <= &bq && dv <= &bv,
            "{name}: the patched Rapier departs from the published one by {dq:e} (coordinates) \
             and {dv:e} (rates), bounds {bq:e} and {bv:e}"
        );
    }
}

/// Roundoff bound of the exact patches on coordinates (m or rad) over the references' horizon.
const EXACT_COORDINATES: f64 = 1e-9;
/// Roundoff bound of the exact patches on rates.
const EXACT_RATES: f64 = 1e-7;
/// On roundoff-sensitive scenarios: bound on the departure, relative to the perturbation's.
const CHAOTIC_FACTOR: f64 = 100.0;

/// The explicit Coriolis option (patch 0003) against the published crate's semi-implicit
/// trajectories: a first-order change in the step. Bounds (over the references' horizon, on
/// every coordinate including wheel angles): [`EXPLICIT_COORDINATES`] and [`EXPLICIT_RATES`] on
/// well-conditioned scenarios; on the roundoff-sensitive ones (see
/// [`exact_patches_reproduce_the_published_crate`]) only [`CHAOTIC_COORDINATES`] and
/// [`CHAOTIC_RATES`], the size of what a 1e-12 m perturbation already does to them.
#[test]
fn explicit_coriolis_stays_near_the_published_crate() {
    let mut table = Vec::new();
    for file in referenced_scenarios() {
        let (name, run) = rapier_trajectory(&file, 0.0, CoriolisTreatment::Explicit);
        let (dq, dv) = deviation(&read(&reference_file(&name)), &run);
        let (_, perturbed) = rapier_trajectory(&file, PERTURBATION, CoriolisTreatment::Explicit);
        let (sq, _) = deviation(&run, &perturbed);
        table.push((name, dq, dv, sq < 1e-9));
    }
    println!("scenario: explicit Coriolis vs published (coordinates, rates)");
    for (name, dq, dv, conditioned) in &table {
        let class = if *conditioned {
            ""
        } else {
            " (roundoff-sensitive)"
        };
        println!("{name:>20}: {dq:.1e} {dv:.1e}{class}");
    }
    for (name, dq, dv, conditioned) in &table {
        let (bq, bv) = if *conditioned {
            (EXPLICIT_COORDINATES, EXPLICIT_RATES)
        } else {
            (CHAOTIC_COORDINATES, CHAOTIC_RATES)
        };
        assert!(
            dq <= &bq && dv <= &bv,
            "{name}: explicit Coriolis departs from the published crate by {dq:e} \
             (coordinates) and {dv:e} (rates), bounds {bq:e} and {bv:e}"
        );
    }
}

/// Explicit Coriolis, well-conditioned scenarios: coordinates (m or rad).
const EXPLICIT_COORDINATES: f64 = 1.2e-2;
/// Explicit Coriolis, well-conditioned scenarios: rates.
const EXPLICIT_RATES: f64 = 5e-2;
/// Explicit Coriolis, roundoff-sensitive scenarios: coordinates.
const CHAOTIC_COORDINATES: f64 = 0.25;
/// Explicit Coriolis, roundoff-sensitive scenarios: rates.
const CHAOTIC_RATES: f64 = 2.0;
