//! Stability-aware control (`stability_margin`): the guard slows a task whose tip-over margin
//! nears its floor, and a redundant task-space controller drives the platform rather than reach,
//! on every plant.

mod common;

use common::data;
use mobman::log::Log;
use mobman::plant::PlantKind;
use mobman::simulation::{RunFailure, RunOutcome, Scenario};

/// The scenario `name` of `tests/data` with `edit` applied, with its URDF beside it, on `plant`.
fn run(name: &str, urdf: &str, plant: PlantKind, edit: impl Fn(String) -> String) -> RunOutcome {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::copy(data(urdf), dir.path().join(urdf)).expect("copies the URDF");
    let text = std::fs::read_to_string(data(name)).expect("reads");
    let path = dir.path().join(name);
    std::fs::write(&path, edit(text)).expect("writes");
    Scenario::load(&path)
        .expect("loads")
        .run(plant, false)
        .expect("runs")
}

/// Adds `stability_margin = m` to a scenario's `[controller]` table.
fn with_margin(m: f64) -> impl Fn(String) -> String {
    move |text: String| {
        text.replacen(
            "[controller]\n",
            &format!("[controller]\nstability_margin = {m}\n"),
            1,
        )
    }
}

fn column(log: &Log, name: &str) -> Vec<f64> {
    log.column(name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// The smallest force-angle margin after the first 10 ms (Rapier's contacts form in its first
/// steps: its first row has no reaction and its second a caster not yet loaded).
fn smallest_margin(log: &Log) -> f64 {
    let t = column(log, "t");
    column(log, "stability_margin")
        .into_iter()
        .zip(t)
        .filter(|(_, t)| *t >= 0.01)
        .fold(f64::INFINITY, |m, (b, _)| m.min(b))
}

#[test]
fn without_redundancy_the_guard_halts_the_reach_before_the_robot_tips_on_every_plant() {
    // tippy_reach tips every plant at about 2.3 s (tests/model_violations.rs); its margin at
    // rest starts at 0.094 N m.
    let m = 0.02;
    for plant in PlantKind::ALL {
        let outcome = run("tippy_reach.toml", "tippy_mm.urdf", plant, with_margin(m));
        let s = &outcome.summary;
        assert_eq!(s.failure, None, "{plant}");
        let smallest = smallest_margin(&outcome.log);
        assert!(smallest >= m, "{plant}: margin {smallest} below {m}");
        // Halted: the task ran well behind, at a rate near zero by the end.
        let delay = s.task_delay.expect("slowed");
        assert!(delay > 1.5, "{plant}: {delay}");
        let rate = column(&outcome.log, "task_rate");
        assert!(rate.last().unwrap() < &0.01, "{plant}: {:?}", rate.last());
        assert!(rate.iter().all(|r| (0.0..=1.0).contains(r)), "{plant}");
        // The delayed reference is tracked as closely as the reference on time was.
        assert!(s.rms_error < 2e-4, "{plant}: {}", s.rms_error);
        eprintln!("{plant}: margin ≥ {smallest:.4} N m, {delay:.2} s behind");
    }
}

#[test]
fn with_a_spare_coordinate_the_platform_drives_instead_and_the_reach_completes_on_every_plant() {
    // Unguarded, the two-link robot tips over its wheels on every plant, over the same edge.
    let mut tips = Vec::new();
    for plant in PlantKind::ALL {
        let outcome = run("tippy_arm2_reach.toml", "tippy_arm2_mm.urdf", plant, |t| t);
        match outcome.summary.failure {
            Some(RunFailure::TippedOver { t, edge, .. }) => {
                let mut edge = edge.to_vec();
                edge.sort();
                assert_eq!(edge, ["left_wheel_joint", "right_wheel_joint"], "{plant}");
                tips.push(t);
            }
            other => panic!("{plant}: {other:?}"),
        }
    }
    let spread = tips.iter().cloned().fold(f64::MIN, f64::max)
        - tips.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread <= 0.1, "{tips:?}");
    // Guarded, the null space drives the platform forward under the reach and the guard paces
    // the task: the end effector reaches its last waypoint, 0.2 m ahead, with the margin above m.
    let m = 0.008;
    let guarded = |t: String| with_margin(m)(t).replace("duration = 5.0", "duration = 13.0");
    for plant in PlantKind::ALL {
        let outcome = run(
            "tippy_arm2_reach.toml",
            "tippy_arm2_mm.urdf",
            plant,
            guarded,
        );
        let s = &outcome.summary;
        assert_eq!(s.failure, None, "{plant}");
        let smallest = smallest_margin(&outcome.log);
        assert!(smallest >= m, "{plant}: margin {smallest} below {m}");
        let log = &outcome.log;
        let goal_x = column(log, "ee_des_x")[0] + 0.2;
        let end_x = *column(log, "ee_x").last().unwrap();
        assert!(
            (end_x - goal_x).abs() < 1e-3,
            "{plant}: {end_x} against {goal_x}"
        );
        let task_end = s.duration - s.task_delay.expect("slowed");
        assert!(task_end >= 4.0, "{plant}: the task reached t = {task_end}");
        let drove = *column(log, "base_x").last().unwrap();
        assert!(drove > 0.15, "{plant}: the platform drove {drove} m");
        eprintln!(
            "{plant}: margin ≥ {smallest:.4} N m, drove {drove:.3} m, {:.2} s behind",
            s.task_delay.unwrap()
        );
    }
}

#[test]
fn a_guard_that_never_acts_leaves_the_run_bit_for_bit_as_it_was() {
    let short = |t: String| t.replace("duration = 3.5", "duration = 1.0");
    let plain = run(
        "tippy_reach.toml",
        "tippy_mm.urdf",
        PlantKind::Analytic,
        short,
    );
    let guarded = run(
        "tippy_reach.toml",
        "tippy_mm.urdf",
        PlantKind::Analytic,
        |t| with_margin(1e-6)(short(t)),
    );
    assert_eq!(guarded.summary.task_delay, None);
    for (k, name) in plain.log.columns.iter().enumerate() {
        let other = column(&guarded.log, name);
        let same = plain
            .log
            .rows
            .iter()
            .zip(&other)
            .all(|(row, b)| row[k].to_bits() == b.to_bits() || (row[k].is_nan() && b.is_nan()));
        assert!(same, "{name} differs");
    }
    assert_eq!(
        column(&guarded.log, "task_rate").iter().sum::<f64>(),
        1001.0
    );
}

#[test]
fn a_stability_margin_that_cannot_be_kept_or_measured_is_a_clear_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::copy(data("tippy_mm.urdf"), dir.path().join("tippy_mm.urdf")).unwrap();
    let text = std::fs::read_to_string(data("tippy_reach.toml")).unwrap();
    for (edit, expected) in [
        (with_margin(-0.1)(text.clone()), "stability_margin must be"),
        (
            // Without its caster the robot stands on a line: no polygon to keep a margin on.
            with_margin(0.02)(text.clone()).replace(
                "urdf = \"tippy_mm.urdf\"\n",
                "urdf = \"tippy_mm.urdf\"\n\n[robot.roles]\ncasters = []\n",
            ),
            "collinear",
        ),
    ] {
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, edit).unwrap();
        let message = match Scenario::load(&path) {
            Err(e) => e.to_string(),
            Ok(scenario) => match scenario.run(PlantKind::Analytic, false) {
                Ok(_) => panic!("ran"),
                Err(e) => e.to_string(),
            },
        };
        assert!(message.contains(expected), "{message}");
        assert!(message.contains("bad.toml"), "{message}");
    }
}

#[test]
fn facing_down_a_five_percent_grade_the_guard_keeps_the_margin_on_every_plant() {
    // The two-link robot's reach, its platform facing down a 5 % grade ([terrain]: the ground
    // rises towards −x): at rest its margin is 0.012 N m against 0.023 on the flat (on 10 % it
    // is 0, and no guard can help). Unguarded it tips over its wheels on every plant; guarded
    // at m = 0.004, the margin stays above m.
    let grade = |t: String| t + "\n[terrain]\ngrade = 0.05\nuphill = 3.141592653589793\n";
    for plant in PlantKind::ALL {
        let outcome = run("tippy_arm2_reach.toml", "tippy_arm2_mm.urdf", plant, grade);
        match outcome.summary.failure {
            Some(RunFailure::TippedOver { .. }) => {}
            other => panic!("{plant}: {other:?}"),
        }
    }
    let m = 0.004;
    let guarded = |t: String| grade(with_margin(m)(t).replace("duration = 5.0", "duration = 13.0"));
    for plant in PlantKind::ALL {
        let outcome = run(
            "tippy_arm2_reach.toml",
            "tippy_arm2_mm.urdf",
            plant,
            guarded,
        );
        assert_eq!(outcome.summary.failure, None, "{plant}");
        let smallest = smallest_margin(&outcome.log);
        assert!(smallest >= m, "{plant}: margin {smallest} below {m}");
        eprintln!("{plant} downhill: margin ≥ {smallest:.4} N m");
    }
}
