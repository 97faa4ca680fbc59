//! Scenario files: typos and bad values are errors naming the file, the key and the line; a
//! run that fails keeps its log; `mobman run` and `mobman plot` write what they promise.

use mobman::plant::PlantKind;
use mobman::simulation::RunFailure;
use mobman::simulation::Scenario;
use std::process::Command;

fn shipped(name: &str) -> String {
    format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

/// Writes a variant of a shipped scenario into a temporary folder next to a copy of the URDFs.
fn variant(name: &str, edit: impl Fn(String) -> String) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = std::fs::read_to_string(shipped(name)).expect("read");
    let urdf_dir = format!("{}/urdf/", env!("CARGO_MANIFEST_DIR"));
    let text = edit(text.replace("../urdf/", &urdf_dir));
    let path = dir.path().join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write");
    (dir, path)
}

fn load_error(name: &str, edit: impl Fn(String) -> String) -> String {
    let (_dir, path) = variant(name, edit);
    match Scenario::load(&path) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn every_shipped_scenario_loads() {
    // The top folder's scenarios and those of `scenarios/terrain/`.
    let root = format!("{}/scenarios", env!("CARGO_MANIFEST_DIR"));
    let mut count = 0;
    for dir in [root.clone(), format!("{root}/terrain")] {
        for entry in std::fs::read_dir(dir).expect("dir") {
            let path = entry.expect("entry").path();
            if path.extension().is_some_and(|e| e == "toml") {
                Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
                count += 1;
            }
        }
    }
    assert!(count >= 25, "{count} scenarios");
}

#[test]
fn misspelt_keys_are_rejected_with_file_key_and_line() {
    let m = load_error("ch3_sim1", |t| t.replace("k2 = [", "k_2 = ["));
    assert!(
        m.contains("ch3_sim1.toml") && m.contains("k_2") && m.contains("line 1"),
        "{m}"
    );
    let m = load_error("ch4_sim1", |t| {
        t.replace("duration = 12.0", "duraton = 12.0")
    });
    assert!(m.contains("duraton") && m.contains("line"), "{m}");
    let m = load_error("ch3_sim1", |t| {
        t.replace("kind = \"ramp\"", "kind = \"rampp\"")
    });
    assert!(m.contains("rampp"), "{m}");
}

#[test]
fn bad_values_are_rejected() {
    let m = load_error("ch3_sim1", |t| t.replace("arm_pitch = ", "arm_pich = "));
    assert!(
        m.contains("arm_pich") && m.contains("did you mean 'arm_pitch'"),
        "{m}"
    );
    let m = load_error("ch3_sim1", |t| {
        t.replace("control_period = 0.001", "control_period = 0.0015")
    });
    assert!(m.contains("not a whole multiple"), "{m}");
    let m = load_error("ch3_sim1", |t| {
        t.replace("plant_step = 0.001", "plant_step = -1.0")
    });
    assert!(m.contains("plant_step"), "{m}");
    let m = load_error("ch3_sim1", |t| t.replace("report_ch3.urdf", "nothere.urdf"));
    assert!(
        m.contains("nothere.urdf") && m.contains("cannot read"),
        "{m}"
    );
    // The one-link controller on the three-link robot does not fit: the scenario loads (its
    // robot can still be replayed or stepped) and the run refuses before its first step.
    let (_dir, path) = variant("ch3_sim1", |t| {
        t.replace("report_ch3.urdf", "report_ch4.urdf")
            .replace("arm_pitch", "arm_shoulder")
    });
    let scenario = Scenario::load(&path).expect("loads");
    let m = scenario
        .run(PlantKind::Analytic, false)
        .expect_err("refused")
        .to_string();
    assert!(
        m.contains("exactly three reduced coordinates") && m.contains("ch3_sim1.toml"),
        "{m}"
    );
}

#[test]
fn a_torque_beyond_the_limit_stops_the_run_and_keeps_the_log() {
    let (_dir, path) = variant("ch3_sim1", |t| {
        t.replace(
            "plant_step = 0.001",
            "plant_step = 0.001\ntorque_limit = 50.0",
        )
    });
    let scenario = Scenario::load(&path).expect("loads");
    let outcome = scenario.run(PlantKind::Analytic, false).expect("runs");
    let failure = outcome.summary.failure.expect("stops");
    match &failure {
        RunFailure::TorqueLimit {
            value,
            limit,
            origin,
            configuration,
            ..
        } => assert!(
            value.abs() > 50.0
                && *limit == 50.0
                && origin == "the scenario's torque_limit"
                && configuration.contains("arm_pitch="),
            "{failure:?}"
        ),
        other => panic!("not a torque limit: {other:?}"),
    }
    assert!(!outcome.log.rows.is_empty());
}

#[test]
fn an_unreachable_target_stops_at_the_singularity_with_a_clear_error() {
    // The link cannot reach 0.6 m: it turns vertical, where det J = 0.  On the way the law asks
    // more than the URDF's 1000 N m of the wheels; the limit is raised to reach the singularity.
    let (_dir, path) = variant("ch3_sim1", |t| {
        t.replace("value = 0.41", "value = 0.6").replace(
            "plant_step = 0.001",
            "plant_step = 0.001\ntorque_limit = 1e6",
        )
    });
    let scenario = Scenario::load(&path).expect("loads");
    let outcome = scenario.run(PlantKind::Analytic, false).expect("runs");
    let failure = outcome.summary.failure.expect("stops");
    assert!(
        matches!(
            failure,
            RunFailure::Singular { .. }
                | RunFailure::Control {
                    error: mobman::controller::ControlError::NotFinite { .. },
                    ..
                }
        ),
        "{failure:?}"
    );
    assert!(failure.time() > 0.0);
    assert!(outcome.log.rows.len() > 10);
}

#[test]
fn mobman_run_writes_log_summary_and_figures_and_plot_redraws_them() {
    let out = tempfile::tempdir().expect("temp dir");
    let dir = out.path().join("run");
    let status = Command::new(env!("CARGO_BIN_EXE_mobman"))
        .args(["run", &shipped("ch3_sim2"), "--out"])
        .arg(&dir)
        .output()
        .expect("runs");
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let stdout = String::from_utf8_lossy(&status.stdout);
    assert!(stdout.contains("below 1 mm from t ="), "{stdout}");
    let log = mobman::simulation::Log::read_csv(&dir.join("log.csv")).expect("log");
    for column in [
        "t",
        "base_x",
        "base_yaw_rate",
        "arm_pitch",
        "tau_right_wheel_joint",
        "ee_des_z",
        "ee_err_x",
        "u_x",
    ] {
        assert!(
            log.column_index(column).is_some(),
            "missing column {column}"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary"))
            .expect("json");
    assert!(summary["convergence_time_1mm"].as_f64().expect("converges") < 3.0);
    for figure in [
        "xy_tracking",
        "z_tracking",
        "error",
        "wheel_torques",
        "joint_torques",
        "wheel_angles",
        "joint_angles",
        "heading",
        "platform_xy",
    ] {
        assert!(
            dir.join(format!("{figure}.png")).exists()
                && dir.join(format!("{figure}.svg")).exists(),
            "{figure}"
        );
    }
    std::fs::remove_file(dir.join("error.png")).expect("remove");
    let status = Command::new(env!("CARGO_BIN_EXE_mobman"))
        .arg("plot")
        .arg(&dir)
        .output()
        .expect("runs");
    assert!(status.status.success());
    assert!(dir.join("error.png").exists());
}

#[test]
fn both_plants_compare_and_replay_from_the_command_line() {
    let out = tempfile::tempdir().expect("temp dir");
    let dir = out.path().join("both");
    let run = Command::new(env!("CARGO_BIN_EXE_mobman"))
        .args([
            "run",
            &shipped("ch4_sim2"),
            "--plant",
            "analytic,rapier",
            "--no-plots",
            "--out",
        ])
        .arg(&dir)
        .output()
        .expect("runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("platform position") && stdout.contains("slip right_wheel_joint"),
        "{stdout}"
    );
    let comparison: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("comparison.json")).expect("comparison"),
    )
    .expect("json");
    assert!(
        comparison["platform_position"]["max"]
            .as_f64()
            .expect("number")
            < 5e-3
    );
    let rapier_log = mobman::simulation::Log::read_csv(&dir.join("rapier/log.csv")).expect("log");
    for column in [
        "load_right_wheel_joint",
        "slip_long_left_wheel_joint",
        "slip_lat_right_wheel_joint",
        "sliding_left_wheel_joint",
    ] {
        assert!(
            rapier_log.column_index(column).is_some(),
            "missing {column}"
        );
    }
    assert!(dir.join("overlay_xy.png").exists() && dir.join("slip.svg").exists());
    let compare = Command::new(env!("CARGO_BIN_EXE_mobman"))
        .arg("compare")
        .arg(dir.join("analytic"))
        .arg(dir.join("rapier"))
        .arg("--out")
        .arg(out.path().join("cmp"))
        .output()
        .expect("runs");
    assert!(compare.status.success());
    let replay = Command::new(env!("CARGO_BIN_EXE_mobman"))
        .arg("replay")
        .arg(dir.join("analytic/log.csv"))
        .args([
            "--scenario",
            &shipped("ch4_sim2"),
            "--plant",
            "rapier",
            "--duration",
            "1",
            "--out",
        ])
        .arg(out.path().join("replay"))
        .output()
        .expect("runs");
    assert!(
        replay.status.success(),
        "{}",
        String::from_utf8_lossy(&replay.stderr)
    );
    let replayed =
        mobman::simulation::Log::read_csv(&out.path().join("replay/log.csv")).expect("log");
    assert_eq!(replayed.rows.len(), 1001);
    let bad = Command::new(env!("CARGO_BIN_EXE_mobman"))
        .args(["run", &shipped("ch4_sim2"), "--plant", "mujoco"])
        .output()
        .expect("runs");
    assert!(
        !bad.status.success()
            && String::from_utf8_lossy(&bad.stderr).contains("possible values: analytic, rapier")
    );
}

#[test]
fn a_damped_inverse_carries_the_run_through_the_singularity() {
    // The same unreachable target as above, with damping: the link saturates vertical and the
    // run reaches its end instead of stopping (asking up to 54 kN m of the wheels on the way,
    // so the torque limit is raised).
    let (_dir, path) = variant("ch3_sim1", |t| {
        t.replace("value = 0.41", "value = 0.6")
            .replace(
                "k2 = [25.0, 25.0, 25.0]",
                "k2 = [25.0, 25.0, 25.0]\ndamping = 0.05",
            )
            .replace(
                "plant_step = 0.001",
                "plant_step = 0.001\ntorque_limit = 1e6",
            )
    });
    let scenario = Scenario::load(&path).expect("loads");
    let outcome = scenario.run(PlantKind::Analytic, false).expect("runs");
    assert_eq!(outcome.summary.failure, None);
    assert!((outcome.summary.duration - 10.0).abs() < 1e-9);
    let z = outcome.log.column("ee_z").expect("z");
    assert!(
        z.iter().all(|v| v.is_finite() && *v < 0.25 + 0.3 + 1e-6),
        "the tip stays within reach"
    );
}

#[test]
fn the_traction_loop_is_the_report_pd_when_nothing_slips() {
    // On the no-slip plant the sensed platform velocity is the encoders' and no wheel slips, so
    // the traction loop changes nothing; the sliding-mode law does change the run.
    let run = |law: &str| {
        let (_dir, path) = variant("ch4_sim1", |t| {
            t.replace("hold = 1.0", &format!("platform = \"{law}\"\nhold = 1.0"))
                .replace("duration = 12.0", "duration = 3.0")
        });
        let s = Scenario::load(&path).expect("loads");
        s.run(PlantKind::Analytic, false).expect("runs").log
    };
    let (pd, traction, sliding) = (run("pd"), run("traction_control"), run("sliding_mode"));
    let x = |log: &mobman::log::Log| log.column("base_x").expect("x");
    let worst = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    assert!(worst(&x(&pd), &x(&traction)) < 1e-9);
    assert!(worst(&x(&pd), &x(&sliding)) > 1e-6);
    let m = load_error("ch4_sim1", |t| {
        t.replace("hold = 1.0", "platform = \"pid\"\nhold = 1.0")
    });
    assert!(m.contains("pid") && m.contains("traction_control"), "{m}");
}

#[test]
fn the_twist_controller_drives_any_robot_on_every_plant() {
    // The report's robot and a TurtleBot-style robot with a four-joint arm and a mimicked
    // gripper (tests/data): forward at 0.2 m/s, then a 0.4 rad/s turn, then a stop; the arm
    // holds its posture.
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = tempfile::tempdir().expect("temp dir");
    let twist_drive = std::fs::read_to_string(shipped("twist_drive")).expect("read");
    // Without the report's [slip] table: the tyre derived from this robot (10 F_z per wheel,
    // substepped as its light wheels need).
    let realistic = twist_drive
        .split("\n[slip]")
        .next()
        .unwrap_or_default()
        .replace("../urdf/report_ch4.urdf", &format!("{root}/tests/data/realistic_mm.urdf"))
        .replace(
            "joints = { arm_yaw = 0.0, arm_shoulder = 0.6154797086703874, arm_elbow = -1.2309594173407747 }",
            "joints = { joint2 = 0.3, joint3 = -0.4 }",
        )
        .replace("v = 0.2", "v = 0.1");
    let realistic_path = dir.path().join("realistic.toml");
    std::fs::write(&realistic_path, realistic).expect("write");
    // The tolerance off the ideal plant: the soft tyre creeps by a few per cent under the 2 kg
    // robot in the turn. The Rapier plant is left
    // out for that robot: a wheel of it loses its load in the turn there (README, known limits).
    for (path, speed, plants, off_ideal) in [
        (
            shipped("twist_drive").into(),
            0.2,
            PlantKind::ALL.to_vec(),
            5e-3,
        ),
        (
            realistic_path,
            0.1,
            vec![PlantKind::Analytic, PlantKind::Slip],
            3e-2,
        ),
    ] {
        let scenario = Scenario::load(&path).expect("loads");
        for plant in plants {
            let o = scenario.run(plant, false).expect("runs");
            assert_eq!(o.summary.failure, None, "{plant}");
            let col = |name: &str| o.log.column(name).expect(name);
            let (v, w, t) = (col("twist_v"), col("twist_omega"), col("t"));
            let at = |time: f64| t.iter().position(|&x| x >= time).expect("time");
            let tolerance = if plant == PlantKind::Analytic {
                1e-3
            } else {
                off_ideal
            };
            assert!(
                (v[at(2.5)] - speed).abs() < tolerance,
                "{plant}: v = {}",
                v[at(2.5)]
            );
            assert!(
                (w[at(5.5)] - 0.4).abs() < tolerance,
                "{plant}: ω = {}",
                w[at(5.5)]
            );
            assert!(v[at(7.9)].abs() < tolerance && w[at(7.9)].abs() < tolerance);
            // The shoulder holds where it started: within a milliradian on the ideal plant, a
            // few where the platform's real accelerations differ from the nominal model's.
            let arm = &scenario.arm_names()[1];
            let a = col(arm);
            let drift = a.iter().map(|x| (x - a[0]).abs()).fold(0.0, f64::max);
            let bound = if plant == PlantKind::Analytic {
                1e-3
            } else {
                1e-2
            };
            assert!(drift < bound, "{plant}: {arm} drifts by {drift}");
        }
    }
}

#[test]
fn summary_only_and_log_period_runs_agree_with_the_full_log() {
    let (_dir, path) = variant("ch4_sim1", |t| {
        t.replace("duration = 12.0", "duration = 1.0")
    });
    let scenario = Scenario::load(&path).expect("loads");
    let full = scenario.run(PlantKind::Analytic, false).expect("runs");
    let quick = scenario.run_summary(PlantKind::Analytic).expect("runs");
    assert!(quick.log.rows.is_empty(), "no rows kept");
    let json = |s: &mobman::simulation::Summary| serde_json::to_string(s).expect("json");
    assert_eq!(
        json(&full.summary),
        json(&quick.summary),
        "bit-identical summaries"
    );
    // Every 10 ms: 101 rows of the same values as every tenth row of the full log.
    let (_dir2, path) = variant("ch4_sim1", |t| {
        t.replace("duration = 12.0", "duration = 1.0").replace(
            "plant_step = 0.001",
            "plant_step = 0.001\nlog_period = 0.01",
        )
    });
    let sparse = Scenario::load(&path).expect("loads");
    let sparse = sparse.run(PlantKind::Analytic, false).expect("runs");
    assert_eq!(sparse.log.rows.len(), 101);
    for (k, row) in sparse.log.rows.iter().enumerate() {
        assert_eq!(row, &full.log.rows[10 * k]);
    }
    let m = load_error("ch4_sim1", |t| {
        t.replace(
            "plant_step = 0.001",
            "plant_step = 0.001\nlog_period = 0.0015",
        )
    });
    assert!(
        m.contains("log_period = 0.0015 s is not a whole multiple"),
        "{m}"
    );
}

#[test]
fn a_streamed_log_is_byte_for_byte_the_written_log() {
    // 1001 rows, streamed as they are made and written at the end.
    let (dir, path) = variant("ch4_sim1", |t| {
        t.replace("duration = 12.0", "duration = 1.0")
    });
    let scenario = Scenario::load(&path).expect("loads");
    let kept = scenario.run(PlantKind::Analytic, false).expect("runs");
    let written = dir.path().join("kept.csv");
    kept.log.write_csv(&written).expect("writes");
    let out = dir.path().join("streamed");
    let streamed = scenario
        .run_into(PlantKind::Analytic, false, &out)
        .expect("runs");
    assert_eq!(streamed.summary.failure, None);
    assert_eq!(kept.log.rows.len(), 1001);
    let read = |p: &std::path::Path| std::fs::read(p).expect("read");
    assert!(
        read(&written) == read(&out.join("log.csv")),
        "the streamed log.csv differs from the kept log written at the end"
    );
    let json = |s: &mobman::simulation::Summary| serde_json::to_string(s).expect("json");
    assert_eq!(json(&kept.summary), json(&streamed.summary));
}

#[test]
fn a_log_that_cannot_be_written_stops_the_run_and_names_the_file() {
    let full = std::path::Path::new("/dev/full");
    if !full.exists() {
        return; // Linux only
    }
    let scenario = Scenario::load(shipped("ch4_sim1")).expect("loads");
    let mut config = scenario.run_config(PlantKind::Analytic, false);
    config.stream = Some(full.to_path_buf());
    let mut plant = scenario.plant(PlantKind::Analytic).expect("plant");
    let mut controller = scenario.controller().expect("controller");
    let out = mobman::simulation::run(
        plant.as_mut(),
        controller.as_mut(),
        &scenario.config.trajectory,
        &config,
    );
    let failure = out.summary.failure.expect("the run reports the failed log");
    assert!(
        matches!(&failure, RunFailure::Io { path, .. } if path.contains("/dev/full")),
        "{failure:?}"
    );
}

/// The names between backticks after "expected one of" in a serde error.
fn expected_names(message: &str) -> Vec<String> {
    message
        .split("expected one of ")
        .nth(1)
        .unwrap_or("")
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

#[test]
fn the_lists_of_keys_and_kinds_are_the_types_own() {
    // `[simulation]`'s keys, as the struct's fields (serde names them all for an unknown one).
    let text = "duration = 1.0\ncontrol_period = 0.001\nplant_step = 0.001\nnot_a_key = 1\n";
    let message = toml::from_str::<mobman::simulation::scenario::SimulationConfig>(text)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert_eq!(
        expected_names(&message),
        mobman::simulation::scenario::SimulationConfig::KEYS,
        "{message}"
    );
    // The controllers' kinds, as the enum's variants.
    let message = toml::from_str::<mobman::controller::ControllerConfig>("kind = \"nope\"\n")
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert_eq!(
        expected_names(&message),
        mobman::controller::ControllerConfig::KINDS,
        "{message}"
    );
    // Every plant's name reads back as that plant.
    for kind in mobman::plant::PlantKind::ALL {
        assert_eq!(kind.name().parse::<mobman::plant::PlantKind>(), Ok(kind));
    }
}
