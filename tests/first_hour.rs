//! A researcher's first hour with a robot: where the end effector starts (`mobman pose`), and
//! trajectories relative to it, through waypoints.

mod common;

use common::urdf;
use mobman::description::Description;
use mobman::model::Model;
use mobman::nonholonomic::constraint_basis;
use mobman::plant::PlantKind;
use mobman::reports::PoseReport;
use mobman::simulation::Scenario;
use mobman::trajectory::{Trajectory, Waypoint};
use nalgebra::DVector;
use std::process::Command;

#[test]
fn pose_gives_the_end_effector_and_its_reduced_jacobian_against_finite_differences() {
    let d = Description::from_urdf_file(urdf("mini_mm.urdf")).unwrap();
    let model = Model::new(&d);
    let mut q = model.neutral();
    for (k, c) in model.arm.iter().enumerate() {
        q[*c] = 0.3 + 0.2 * k as f64;
    }
    q[2] = 0.4;
    let report = PoseReport::of(&model, &q);
    let js = report.reduced_jacobian.clone().expect("an arm");
    let ee = |q: &DVector<f64>| PoseReport::of(&model, q).end_effector.unwrap().position;
    // Each reduced rate alone, for a short time along q' = S ν: the end effector moves by J S ν.
    let s = constraint_basis(&model, &q);
    let h = 1e-7;
    for k in 0..model.nu() {
        let mut nu = DVector::zeros(model.nu());
        nu[k] = 1.0;
        let (plus, minus) = (&q + &s * &nu * h, &q - &s * &nu * h);
        let (a, b) = (ee(&plus), ee(&minus));
        for axis in 0..3 {
            let fd = (a[axis] - b[axis]) / (2.0 * h);
            assert!(
                (fd - js[axis][k]).abs() < 1e-6,
                "column {k} ({}), axis {axis}: {fd} against {}",
                model.reduced_names[k],
                js[axis][k]
            );
        }
    }
    // The command prints the same numbers as JSON.
    let out = Command::new(env!("CARGO_BIN_EXE_mobman"))
        .args(["pose", &urdf("mini_mm.urdf"), "--json"])
        .output()
        .expect("runs");
    assert!(out.status.success());
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let zero = PoseReport::of(&model, &model.neutral());
    let position = zero.end_effector.unwrap().position;
    for (axis, value) in position.iter().enumerate() {
        assert_eq!(
            json["end_effector"]["position"][axis].as_f64(),
            Some(*value)
        );
    }
}

#[test]
fn waypoints_are_minimum_jerk_segments_at_rest_at_each_point() {
    let mut t = Trajectory::default();
    t.waypoints = vec![
        Waypoint {
            t: 1.0,
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        Waypoint {
            t: 3.0,
            x: 0.2,
            y: -0.1,
            z: 0.05,
        },
        Waypoint {
            t: 4.0,
            x: 0.2,
            y: 0.1,
            z: 0.0,
        },
    ];
    // Held before the first and after the last point.
    assert_eq!(t.at(0.5).position, nalgebra::Vector3::zeros());
    assert_eq!(t.at(9.0).position, nalgebra::Vector3::new(0.2, 0.1, 0.0));
    // Mid-segment: half way, at 15/8 of the mean rate, no acceleration.
    let mid = t.at(2.0);
    assert!((mid.position.x - 0.1).abs() < 1e-15);
    assert!((mid.velocity.x - 1.875 * 0.2 / 2.0).abs() < 1e-14);
    assert!(mid.acceleration.x.abs() < 1e-14);
    // At rest at every point, and C² through it: the derivatives are continuous.
    for at in [1.0, 3.0, 4.0] {
        for side in [-1e-9, 1e-9] {
            let d = t.at(at + side);
            assert!(
                d.velocity.norm() < 1e-6 && d.acceleration.norm() < 1e-6,
                "t = {at}"
            );
        }
    }
    // The derivatives are those of the position (central differences).
    for &at in &[1.3, 2.7, 3.5] {
        let h = 1e-5;
        let (a, b, c) = (t.at(at - h), t.at(at), t.at(at + h));
        let v = (c.position - a.position) / (2.0 * h);
        let acc = (c.velocity - a.velocity) / (2.0 * h);
        assert!((v - b.velocity).norm() < 1e-8, "t = {at}");
        assert!((acc - b.acceleration).norm() < 1e-6, "t = {at}");
    }
}

/// A reach written from `mobman pose`: relative to the start, through two waypoints.
fn relative_reach(urdf_path: &str, joints: &str, controller: &str) -> String {
    format!(
        r#"name = "relative_reach"
[robot]
urdf = "{urdf_path}"
[controller]
{controller}
[trajectory]
relative = true
waypoints = [{{ t = 0.5, x = 0.0, y = 0.0, z = 0.0 }}, {{ t = 3.0, x = 0.1, y = 0.05, z = 0.05 }}, {{ t = 5.0, x = 0.2, y = 0.0, z = 0.0 }}]
[initial]
base = [0.0, 0.0, 0.0]
joints = {joints}
[simulation]
duration = 6.0
control_period = 0.001
plant_step = 0.001
"#
    )
}

#[test]
fn a_relative_reach_starts_at_the_end_effector_and_tracks_on_both_shipped_platforms() {
    // Each platform's controller table as its shipped reach scenario has it.
    let task_space = "kind = \"task_space\"\nk1 = [10.0, 10.0, 10.0]\nk2 = [25.0, 25.0, 25.0]";
    let big_task_space = format!(
        "{task_space}\norientation = [25.0, 10.0]\nweighting = \"inertia\"\nposture_frequency = 2.0"
    );
    for (robot, joints, controller) in [
        (
            urdf("mini_mm.urdf"),
            "{ joint2 = 0.6, joint3 = 1.3, joint4 = 0.9 }",
            task_space.to_string(),
        ),
        (
            urdf("big_mm_description/urdf/big_mm.urdf"),
            "{ torso_lift_joint = 0.15, shoulder_lift_joint = 0.4, elbow_flex_joint = 1.2, \
             wrist_flex_joint = 0.5 }",
            big_task_space,
        ),
    ] {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("relative_reach.toml");
        std::fs::write(&path, relative_reach(&robot, joints, &controller)).expect("writes");
        let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let outcome = scenario.run(PlantKind::Analytic, false).expect("runs");
        let s = &outcome.summary;
        assert_eq!(s.failure, None, "{robot}");
        // It starts exactly where the end effector is, and follows the waypoints.
        let first = &outcome.log.rows[0];
        let column = |name: &str| outcome.log.column_index(name).expect(name);
        assert!(first[column("ee_err_x")].abs() < 1e-12, "{robot}");
        assert!(first[column("ee_err_z")].abs() < 1e-12, "{robot}");
        eprintln!("{robot}: max {} m, final {} m", s.max_error, s.final_error);
        assert!(s.max_error < 0.005, "{robot}: max error {} m", s.max_error);
        assert!(
            s.final_error < 0.001,
            "{robot}: final error {} m",
            s.final_error
        );
    }
    // Waypoints out of order are refused with their numbers.
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("bad.toml");
    let text =
        relative_reach(&urdf("mini_mm.urdf"), "{}", task_space).replace("t = 3.0", "t = 0.2");
    std::fs::write(&path, text).expect("writes");
    let message = Scenario::load(&path).err().expect("refused").to_string();
    assert!(
        message.contains("waypoint 2") && message.contains("increasing"),
        "{message}"
    );
}

#[test]
fn the_summary_leads_with_what_the_controller_tracks() {
    let root = env!("CARGO_MANIFEST_DIR");
    // The twist controller: the platform's twist against the commanded one, no end effector.
    let mut drive = Scenario::load(format!("{root}/scenarios/mini_drive.toml")).expect("loads");
    drive.config.simulation.duration = 1.0;
    let outcome = drive.run(PlantKind::Analytic, false).expect("runs");
    let s = &outcome.summary;
    assert_eq!(s.tracking, mobman::log::Tracking::PlatformTwist);
    let [v, w] = s.twist_tracking_rms.expect("twist columns");
    assert!(v.is_finite() && w.is_finite() && v < 0.05, "{v} {w}");
    let text = s.text();
    assert!(text.contains("platform twist tracking"), "{text}");
    assert!(!text.contains("end-effector error"), "{text}");
    // A reach: the end-effector error.
    let mut reach = Scenario::load(format!("{root}/scenarios/mini_reach.toml")).expect("loads");
    reach.config.simulation.duration = 0.5;
    let text = reach
        .run(PlantKind::Analytic, false)
        .expect("runs")
        .summary
        .text();
    assert!(text.contains("end-effector error"), "{text}");
    // Torques held open loop: no tracking metric.
    let out = Command::new(env!("CARGO_BIN_EXE_mobman"))
        .args([
            "step",
            &urdf("mini_mm.urdf"),
            "--plant",
            "analytic",
            "--torques",
            "0.1,0.1,0,0,0,0,0",
            "--duration",
            "0.2",
        ])
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("no tracking metric"), "{stdout}");
    assert!(!stdout.contains("end-effector error"), "{stdout}");
}

#[test]
fn the_twist_controller_ramps_at_a_limit_derived_from_the_robot_and_saturates_instead_of_stopping()
{
    // A hard start of the large platform: 1 m/s at once asks more of its wheels than their
    // effort limits; the controller saturates (logged) and the run goes on.
    let text = |limit: &str| {
        format!(
            r#"name = "hard_start"
[robot]
urdf = "{}"
[controller]
kind = "twist"
twist = [{{ t = 0.0, v = 1.0 }}, {{ t = 1.0, v = 1.0, omega = 1.0 }}]
{limit}
[initial]
base = [0.0, 0.0, 0.0]
joints = {{ torso_lift_joint = 0.15, shoulder_lift_joint = 0.4, elbow_flex_joint = 1.2, wrist_flex_joint = 0.5 }}
[simulation]
duration = 2.0
control_period = 0.001
plant_step = 0.001
"#,
            urdf("big_mm_description/urdf/big_mm.urdf")
        )
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let mut saturated_rows = Vec::new();
    let mut derived = None;
    for limit in [
        "max_acceleration = [inf, inf]",
        "",
        "max_acceleration = [0.5, 1.0]",
    ] {
        let path = dir.path().join("hard_start.toml");
        std::fs::write(&path, text(limit)).expect("writes");
        let outcome = Scenario::load(&path)
            .expect("loads")
            .run(PlantKind::Analytic, false)
            .expect("runs");
        assert_eq!(outcome.summary.failure, None, "{limit}");
        let column = outcome.log.column("twist_saturated").expect("logged");
        saturated_rows.push(column.iter().filter(|&&n| n > 0.0).count());
        // Every torque within its limit.
        let model = Model::new(
            &Description::from_urdf_file(urdf("big_mm_description/urdf/big_mm.urdf")).unwrap(),
        );
        for (k, &c) in model.reduced_coordinates.iter().enumerate() {
            let name = format!("tau_{}", model.reduced_names[k]);
            let limit = model.effort_limits[c];
            let tau = outcome.log.column(&name).expect("torque column");
            assert!(
                tau.iter().all(|t| t.abs() <= limit),
                "{name} beyond {limit}"
            );
        }
        if limit.is_empty() {
            // The derived limit: the commanded speed ramps at a_max to 1 m/s, and the platform
            // follows it within the first second.
            let a = outcome.log.column("twist_accel_limit_v").unwrap()[0];
            let v_des = outcome.log.column("twist_v_des").unwrap();
            let v = outcome.log.column("twist_v").unwrap();
            let t = outcome.log.column("t").unwrap();
            let k = t.iter().position(|&t| t >= 0.2).unwrap();
            assert!(
                (v_des[k] - (a * t[k]).min(1.0)).abs() < 2e-3 * a.max(1.0),
                "{a}"
            );
            let settled = t.iter().position(|&t| t >= 0.95).unwrap();
            assert!((v[settled] - 1.0).abs() < 0.02, "v = {}", v[settled]);
            derived = Some(a);
        }
    }
    let a = derived.expect("the derived run");
    eprintln!("derived a_max = {a} m/s², saturated rows {saturated_rows:?}");
    assert!(a > 0.5 && a.is_finite(), "{a}");
    assert!(
        saturated_rows[0] > 0,
        "the hard start saturates: {saturated_rows:?}"
    );
    assert_eq!(
        saturated_rows[1], 0,
        "the derived limit leaves the torques inside: {saturated_rows:?}"
    );
    assert!(
        saturated_rows[2] < saturated_rows[0],
        "the acceleration limit saturates less: {saturated_rows:?}"
    );
}

#[test]
fn outputs_say_what_they_are_units_per_signal_plots_of_multi_plant_runs_and_missing_files() {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut drive = Scenario::load(format!("{root}/scenarios/mini_drive.toml")).expect("loads");
    drive.config.simulation.duration = 0.05;
    let outcome = drive.run(PlantKind::Analytic, false).expect("runs");
    let unit = |name: &str| {
        outcome
            .schema
            .signals
            .iter()
            .find(|s| s.name == name)
            .map(|s| s.unit.clone())
            .unwrap_or_else(|| panic!("no {name}"))
    };
    assert_eq!(unit("base_x"), "m");
    assert_eq!(unit("base_yaw"), "rad");
    assert_eq!(unit("base_x_rate"), "m/s");
    assert_eq!(unit("wheel_left_joint_rate"), "rad/s");
    assert_eq!(unit("tau_wheel_left_joint"), "N m");
    // t = k · dt exactly (a running sum would gather rounding: 1.9999999999998905 at 2 s).
    let h = drive.config.simulation.plant_step;
    let t = outcome.log.column("t").expect("t");
    assert_eq!(t.len(), 51);
    for (k, t) in t.iter().enumerate() {
        assert_eq!(t.to_bits(), (k as f64 * h).to_bits(), "row {k}: {t}");
    }
    // `plot` redraws every plant of a multi-plant run folder.
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("multi");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_mobman"))
            .args(args)
            .output()
            .expect("runs")
    };
    let scenario = format!("{root}/scenarios/ch4_sim1.toml");
    let made = run(&[
        "run",
        &scenario,
        "--plant",
        "analytic,slip",
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let plotted = run(&["plot", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&plotted.stdout);
    assert!(
        plotted.status.success(),
        "{}",
        String::from_utf8_lossy(&plotted.stderr)
    );
    assert!(
        stdout.contains("analytic") && stdout.contains("slip"),
        "{stdout}"
    );
    assert!(out.join("slip").join("xy_tracking.png").exists());
    // A missing xacro file is a missing file, not advice to expand it.
    let missing = run(&["inspect", "/nonexistent/robot.urdf.xacro"]);
    let stderr = String::from_utf8_lossy(&missing.stderr);
    assert!(stderr.contains("No such file"), "{stderr}");
    assert!(!stderr.contains("xacro file"), "{stderr}");
}

#[test]
fn a_plant_that_refuses_the_scenario_fails_in_its_own_row_and_the_others_run() {
    // mini_reach with a slip setting out of range: the slip plant refuses it; the analytic and
    // Rapier plants still run.
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = tempfile::tempdir().expect("temp dir");
    let text = std::fs::read_to_string(format!("{root}/scenarios/mini_reach.toml")).unwrap();
    let text = text
        .replace("../urdf/mini_mm.urdf", &format!("{root}/urdf/mini_mm.urdf"))
        .replace("cx = 25.0\n", "cx = 25.0\nrelaxation_length = -1.0\n")
        .replace("duration = 10.0", "duration = 0.2");
    let path = dir.path().join("no_tyre.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.path().join("out");
    let made = Command::new(env!("CARGO_BIN_EXE_mobman"))
        .args([
            "run",
            path.to_str().unwrap(),
            "--plant",
            "analytic,slip,rapier",
        ])
        .args(["--out", out.to_str().unwrap(), "--no-plots"])
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&made.stdout);
    let stderr = String::from_utf8_lossy(&made.stderr);
    // The run as a whole did not complete (exit status 3), but two plants ran and compared.
    assert_eq!(made.status.code(), Some(3), "{stdout}\n{stderr}");
    assert!(out.join("analytic/summary.json").is_file());
    assert!(out.join("rapier/summary.json").is_file());
    assert!(!out.join("slip").exists());
    let row = stdout
        .lines()
        .find(|l| l.starts_with("slip plant") && l.contains("refused"))
        .unwrap_or_else(|| panic!("no refused row in\n{stdout}"));
    assert!(row.contains("no_tyre.toml"), "{row}");
    assert!(stderr.contains("refused"), "{stderr}");
}

#[test]
fn a_csv_of_points_is_a_clamped_spline_that_the_small_platform_tracks() {
    // Points of p(s) = 0.15 (3s² − 2s³), s = (t − 0.5)/4, along x and half of it along z, every
    // 0.25 s: a cubic at rest at both ends, which the clamped spline reproduces exactly.
    let p = |t: f64| {
        let s = ((t - 0.5) / 4.0).clamp(0.0, 1.0);
        0.15 * (3.0 * s * s - 2.0 * s * s * s)
    };
    let mut csv = String::from("t, x, y, z, note\n");
    for k in 0..=16 {
        let t = 0.5 + 0.25 * k as f64;
        csv += &format!("{t}, {}, 0.0, {}, sample {k}\n", p(t), 0.5 * p(t));
    }
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("reach.csv"), &csv).expect("writes");
    let controller = "kind = \"task_space\"\nk1 = [10.0, 10.0, 10.0]\nk2 = [25.0, 25.0, 25.0]";
    let scenario = relative_reach(
        &urdf("mini_mm.urdf"),
        "{ joint2 = 0.6, joint3 = 1.3, joint4 = 0.9 }",
        controller,
    );
    let scenario = scenario
        .lines()
        .map(|l| {
            if l.starts_with("waypoints") {
                "csv = \"reach.csv\""
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let path = dir.path().join("csv_reach.toml");
    std::fs::write(&path, &scenario).expect("writes");
    let outcome = Scenario::load(&path)
        .unwrap_or_else(|e| panic!("{e}"))
        .run(PlantKind::Analytic, false)
        .expect("runs");
    let log = &outcome.log;
    let (t, x, z) = (
        log.column("t").unwrap(),
        log.column("ee_des_x").unwrap(),
        log.column("ee_des_z").unwrap(),
    );
    for k in (0..t.len()).step_by(50) {
        assert!((x[k] - x[0] - p(t[k])).abs() < 1e-12, "t = {}", t[k]);
        assert!((z[k] - z[0] - 0.5 * p(t[k])).abs() < 1e-12, "t = {}", t[k]);
    }
    let s = &outcome.summary;
    assert_eq!(s.failure, None);
    assert!(s.max_error < 0.002, "max error {} m", s.max_error);
    // Bad files are named, with the line and what is wrong.
    for (text, expected) in [
        ("t, x, y\n0, 0, 0\n", "no column 'z'"),
        ("t,x,y,z\n0,0,0,0\n1,0,abc,0\n", "line 3: y = 'abc'"),
        ("t,x,y,z\n0,0,0,0\n0,0,0,0\n", "line 3: t = 0 is not after"),
        ("t,x,y,z\n", "no points"),
    ] {
        std::fs::write(dir.path().join("reach.csv"), text).expect("writes");
        let message = Scenario::load(&path).err().expect("refused").to_string();
        assert!(message.contains(expected), "{message}");
        assert!(message.contains("reach.csv"), "{message}");
    }
    std::fs::remove_file(dir.path().join("reach.csv")).unwrap();
    let message = Scenario::load(&path).err().expect("refused").to_string();
    assert!(
        message.contains("reach.csv") && message.contains("cannot read"),
        "{message}"
    );
}

#[test]
fn a_run_owns_its_folder_it_cleans_its_last_outputs_and_refuses_another_scenarios() {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = tempfile::tempdir().expect("temp dir");
    // Two short scenarios of different names, their URDFs by absolute path.
    let short = |name: &str| {
        let text = std::fs::read_to_string(format!("{root}/scenarios/{name}.toml")).unwrap();
        let text = text
            .replace("\"../urdf/", &format!("\"{root}/urdf/"))
            .lines()
            .map(|l| {
                if l.starts_with("duration") {
                    "duration = 0.05"
                } else {
                    l
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        let path = dir.path().join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        path
    };
    let (drive, reach) = (short("mini_drive"), short("mini_reach"));
    let mobman = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_mobman"))
            .current_dir(dir.path())
            .args(args)
            .output()
            .expect("runs")
    };
    // The default folder is out/<scenario name>.
    let made = mobman(&["run", drive.to_str().unwrap()]);
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let out = dir.path().join("out/mini_drive");
    assert!(out.join("summary.json").is_file());
    let figures = |out: &std::path::Path| {
        std::fs::read_dir(out)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .is_some_and(|x| x == "png")
            })
            .count()
    };
    assert!(figures(&out) > 0);
    // A file of the user's own in the folder.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    // Rerun without figures: the last run's figures are gone, not left beside the new log.
    let out_arg = out.to_str().unwrap();
    let again = mobman(&[
        "run",
        drive.to_str().unwrap(),
        "--out",
        out_arg,
        "--no-plots",
    ]);
    assert!(again.status.success());
    assert_eq!(figures(&out), 0);
    assert!(out.join("summary.json").is_file());
    // Another scenario is refused there, naming the owner, unless forced.
    let refused = mobman(&["run", reach.to_str().unwrap(), "--out", out_arg]);
    assert_eq!(refused.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(
        stderr.contains("mini_drive") && stderr.contains("--force"),
        "{stderr}"
    );
    let forced = mobman(&["run", reach.to_str().unwrap(), "--out", out_arg, "--force"]);
    assert!(
        forced.status.success(),
        "{}",
        String::from_utf8_lossy(&forced.stderr)
    );
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"mini_reach\""));
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
}
