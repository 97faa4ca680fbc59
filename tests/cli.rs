//! The `mobman` binary as a user runs it.

mod common;

use common::mobman;

use serde_json::Value;

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("rows")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("row")
                .iter()
                .map(|x| x.as_f64().expect("number"))
                .collect()
        })
        .collect()
}

#[test]
fn inspect_prints_roles_and_json() {
    let urdf = common::urdf("report_ch4.urdf");
    let (ok, text, _) = mobman(&["inspect", &urdf]);
    assert!(ok);
    assert!(
        text.contains("right_wheel_joint  (detected)")
            && text.contains("arm_yaw, arm_shoulder, arm_elbow"),
        "{text}"
    );
    let (ok, json, _) = mobman(&["inspect", &urdf, "--json"]);
    assert!(ok);
    let v: Value = serde_json::from_str(&json).expect("JSON");
    assert_eq!(v["wheel_radius"]["value"], 0.075);
    assert!((v["axle_width"].as_f64().expect("number") - 0.4).abs() < 1e-12);
    assert_eq!(v["total_mass"], 112.0);
    assert_eq!(v["dofs"]["coordinates"], 8);
    assert_eq!(v["end_effector"]["link"], "tool");
    // Naming a role on the command line is reported as named.
    let (ok, json, _) = mobman(&["inspect", &urdf, "--json", "--end-effector", "link3"]);
    assert!(ok);
    let v: Value = serde_json::from_str(&json).expect("JSON");
    assert_eq!(v["end_effector"]["link"], "link3");
    assert_eq!(v["end_effector"]["source"], "named in --end-effector");
}

#[test]
fn dynamics_json_is_consistent() {
    let urdf = common::urdf("report_ch4.urdf");
    let (ok, json, err) = mobman(&[
        "dynamics",
        &urdf,
        "--q",
        "0.5,-0.2,0.3,1,2,0.1,-0.6,1.2",
        "--nu",
        "1,-0.5,0.2,0.3,-0.4",
    ]);
    assert!(ok, "{err}");
    let v: Value = serde_json::from_str(&json).expect("JSON");
    for key in [
        "coordinates",
        "q",
        "v",
        "mass_matrix",
        "bias",
        "gravity",
        "constraint_basis",
        "reduced_coordinates",
        "reduced_mass_matrix",
        "reduced_bias",
    ] {
        assert!(!v[key].is_null(), "missing {key}");
    }
    let m = matrix(&v["mass_matrix"]);
    let s = matrix(&v["constraint_basis"]);
    let mr = matrix(&v["reduced_mass_matrix"]);
    assert_eq!((m.len(), s.len(), s[0].len()), (8, 8, 5));
    // Sᵀ M S from the printed matrices equals the printed reduced mass matrix.
    for a in 0..5 {
        for b in 0..5 {
            let mut sum = 0.0;
            for i in 0..8 {
                for j in 0..8 {
                    sum += s[i][a] * m[i][j] * s[j][b];
                }
            }
            assert!((sum - mr[a][b]).abs() < 1e-9 * (1.0 + sum.abs()));
        }
    }
    // The printed v is S ν and satisfies the constraint, so --v with it is accepted.
    let v_text: Vec<String> = v["v"]
        .as_array()
        .expect("v")
        .iter()
        .map(|x| x.to_string())
        .collect();
    let (ok, _, err) = mobman(&[
        "dynamics",
        &urdf,
        "--q",
        "0.5,-0.2,0.3,1,2,0.1,-0.6,1.2",
        "--v",
        &v_text.join(","),
    ]);
    assert!(ok, "{err}");
}

#[test]
fn dynamics_rejects_a_velocity_that_slips() {
    let urdf = common::urdf("report_ch4.urdf");
    let (ok, _, err) = mobman(&["dynamics", &urdf, "--v", "0,0.1,0,0,0,0,0,0"]);
    assert!(!ok);
    assert!(
        err.contains("does not satisfy the rolling constraint") && err.contains("base_y"),
        "{err}"
    );
    let (ok, _, err) = mobman(&["dynamics", &urdf, "--q", "1,2"]);
    assert!(!ok);
    assert!(err.contains("--q has 2 values, the model needs 8"), "{err}");
}

#[test]
fn step_prints_an_energy_balance() {
    let urdf = common::urdf("report_ch3.urdf");
    let (ok, text, err) = mobman(&["step", &urdf, "--torques", "2,1,0", "--duration", "1"]);
    assert!(ok, "{err}");
    let last = text
        .lines()
        .rev()
        .find(|l| l.starts_with("energy change"))
        .expect("balance line");
    let difference: f64 = last
        .rsplit("difference ")
        .next()
        .and_then(|s| s.trim_end_matches(" J").parse().ok())
        .expect("number");
    assert!(difference < 1e-6, "{last}");
}

#[test]
fn bad_files_are_reported_not_panicked() {
    let (ok, _, err) = mobman(&["inspect", "does/not/exist.urdf"]);
    assert!(
        !ok && err.starts_with("error: does/not/exist.urdf: cannot read"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
}

/// A scenario variant in a temporary folder (URDF paths made absolute).
fn scenario_variant(name: &str, edit: impl Fn(String) -> String) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().expect("temp dir");
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/scenarios/{name}.toml")).expect("read");
    let text = edit(text.replace("../urdf/", &format!("{root}/urdf/")));
    let path = dir.path().join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write");
    (dir, path.display().to_string())
}

#[test]
fn the_readme_examples_take_leading_minus_signs() {
    let urdf = common::urdf("report_ch4.urdf");
    // As the README writes them: a list that starts with a minus sign after a space.
    let (ok, json, err) = mobman(&[
        "dynamics",
        &urdf,
        "--q",
        "-0.1,0.2,0.3,1,2,0.1,-0.6,1.2",
        "--nu",
        "-1,-0.5,0.2,0.3,-0.4",
    ]);
    assert!(ok, "{err}");
    let v: Value = serde_json::from_str(&json).expect("JSON");
    assert_eq!(v["q"][0], -0.1);
    assert_eq!(v["nu"][0], -1.0);
    let (ok, _, err) = mobman(&["dynamics", &urdf, "--v", "-0,0,0,0,0,0,0,0"]);
    assert!(ok, "{err}");
    let (ok, text, err) = mobman(&[
        "step",
        &common::urdf("report_ch3.urdf"),
        "--torques",
        "-2,1,0",
        "--nu",
        "-0.5,0.5,0",
        "--duration",
        "0.5",
        "--every",
        "0.25",
    ]);
    assert!(ok, "{err}");
    assert!(text.contains("energy change"), "{text}");
    // A negative gravity parses, and is refused with what to give instead.
    let (ok, _, err) = mobman(&["dynamics", &urdf, "--gravity", "-9.81"]);
    assert!(!ok && err.contains("--gravity -9.81: give g ≥ 0"), "{err}");
    let (ok, _, err) = mobman(&["dynamics", &urdf, "--gravity", "NaN"]);
    assert!(!ok && err.contains("--gravity NaN"), "{err}");
}

#[test]
fn steps_longer_than_the_run_are_refused() {
    let urdf = common::urdf("report_ch3.urdf");
    let (ok, _, err) = mobman(&["step", &urdf, "--dt", "1", "--duration", "0.5"]);
    assert!(
        !ok && err.contains("--dt 1 is longer than --duration 0.5"),
        "{err}"
    );
    let (_dir, path) = scenario_variant("ch4_sim1", |t| {
        t.replace("control_period = 0.001", "control_period = 20.0")
    });
    let (ok, _, err) = mobman(&["run", &path, "--no-plots"]);
    assert!(
        !ok && err.contains("control_period = 20 s is longer than duration = 12 s"),
        "{err}"
    );
}

#[test]
fn role_flags_name_each_wheel_on_every_command_that_loads_a_robot() {
    let urdf = common::urdf("report_ch4.urdf");
    let (ok, json, err) = mobman(&[
        "inspect",
        &urdf,
        "--json",
        "--right-wheel",
        "right_wheel_joint",
        "--left-wheel",
        "left_wheel_joint",
    ]);
    assert!(ok, "{err}");
    let v: Value = serde_json::from_str(&json).expect("JSON");
    assert_eq!(v["right_wheel"]["source"], "named in --right-wheel");
    assert_eq!(v["left_wheel"]["source"], "named in --left-wheel");
    // `run` takes them too, and they win over the scenario's [robot.roles].
    let (_dir, path) = scenario_variant("ch3_sim2", |t| {
        t.replace(
            "gravity = 9.8",
            "gravity = 9.8\nroles = { end_effector = \"no_such_link\" }",
        )
    });
    let out = tempfile::tempdir().expect("temp dir");
    let out_dir = out.path().display().to_string();
    let (ok, _, err) = mobman(&["run", &path, "--no-plots", "--out", &out_dir]);
    assert!(
        !ok && err.contains("[robot.roles] end_effector") && err.contains("no_such_link"),
        "{err}"
    );
    let (ok, _, err) = mobman(&[
        "run",
        &path,
        "--no-plots",
        "--out",
        &out_dir,
        "--end-effector",
        "tool",
    ]);
    assert!(ok, "{err}");
}

#[test]
fn a_failed_run_prints_its_summary_on_stdout_and_the_reason_on_stderr() {
    let (_dir, path) = scenario_variant("ch3_sim1", |t| {
        t.replace(
            "plant_step = 0.001",
            "plant_step = 0.001\ntorque_limit = 50.0",
        )
    });
    let out = tempfile::tempdir().expect("temp dir");
    let (ok, stdout, stderr) = mobman(&[
        "run",
        &path,
        "--no-plots",
        "--out",
        &out.path().display().to_string(),
    ]);
    assert!(!ok);
    assert!(stdout.contains("end-effector error: rms"), "{stdout}");
    assert!(!stderr.contains("end-effector error"), "{stderr}");
    assert!(
        stderr.starts_with("error: the run stopped early:"),
        "{stderr}"
    );
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.path().join("summary.json")).expect("summary"),
    )
    .expect("json");
    let failure = &summary["failure"];
    assert_eq!(failure["kind"], "torque_limit", "{summary}");
    assert_eq!(failure["limit"], 50.0);
    assert_eq!(failure["origin"], "the scenario's torque_limit");
}

#[test]
fn the_urdf_effort_limit_is_the_default_torque_limit() {
    let dir = tempfile::tempdir().expect("temp dir");
    let root = env!("CARGO_MANIFEST_DIR");
    let urdf = std::fs::read_to_string(format!("{root}/urdf/report_ch3.urdf")).expect("read");
    let weak = dir.path().join("weak.urdf");
    std::fs::write(&weak, urdf.replace("effort=\"1000\"", "effort=\"5\"")).expect("write");
    let text = std::fs::read_to_string(format!("{root}/scenarios/ch3_sim1.toml")).expect("read");
    let path = dir.path().join("weak.toml");
    std::fs::write(
        &path,
        text.replace("../urdf/report_ch3.urdf", &weak.display().to_string()),
    )
    .expect("write");
    let (ok, _, err) = mobman(&[
        "run",
        &path.display().to_string(),
        "--no-plots",
        "--out",
        &dir.path().join("out").display().to_string(),
    ]);
    assert!(
        !ok && err.contains("beyond the URDF's effort limit 5 N m"),
        "{err}"
    );
}

#[test]
fn a_diverging_run_is_reported_as_divergence_not_as_a_singularity() {
    // Gains far beyond what a 1 ms step can integrate: the closed loop blows up.
    let (_dir, path) = scenario_variant("ch3_sim1", |t| {
        t.replace("k1 = [10.0, 10.0, 10.0]", "k1 = [1e5, 1e5, 1e5]")
            .replace("k2 = [25.0, 25.0, 25.0]", "k2 = [1e9, 1e9, 1e9]")
            .replace(
                "plant_step = 0.001",
                "plant_step = 0.001\ntorque_limit = 1e30",
            )
    });
    let out = tempfile::tempdir().expect("temp dir");
    let (ok, _, err) = mobman(&[
        "run",
        &path,
        "--no-plots",
        "--out",
        &out.path().display().to_string(),
    ]);
    assert!(!ok, "{err}");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.path().join("summary.json")).expect("summary"),
    )
    .expect("json");
    assert_eq!(summary["failure"]["kind"], "diverged", "{summary}");
    assert!(
        out.path().join("log.csv").exists(),
        "the log so far is kept"
    );
}

#[test]
fn replay_needs_no_controller_that_fits_and_defaults_beside_the_log() {
    let root = env!("CARGO_MANIFEST_DIR");
    let out = tempfile::tempdir().expect("temp dir");
    let run_dir = out.path().join("run");
    let (ok, _, err) = mobman(&[
        "run",
        &format!("{root}/scenarios/ch4_sim1.toml"),
        "--no-plots",
        "--out",
        &run_dir.display().to_string(),
    ]);
    assert!(ok, "{err}");
    // The Chapter 3 controller does not fit the Chapter 4 robot; a replay does not use it.
    let (_dir, path) = scenario_variant("ch3_sim1", |t| {
        t.replace("report_ch3.urdf", "report_ch4.urdf")
            .replace("arm_pitch", "arm_shoulder")
    });
    let (ok, stdout, err) = mobman(&[
        "replay",
        &run_dir.join("log.csv").display().to_string(),
        "--scenario",
        &path,
        "--plant",
        "analytic",
        "--duration",
        "0.5",
    ]);
    assert!(ok, "{err}");
    assert!(stdout.contains("replay_analytic"), "{stdout}");
    assert!(run_dir.join("replay_analytic/log.csv").exists());
    // Several plants are not one plant: clap says so, not the scenario file.
    let (ok, _, err) = mobman(&[
        "replay",
        &run_dir.join("log.csv").display().to_string(),
        "--scenario",
        &path,
        "--plant",
        "analytic,rapier",
    ]);
    assert!(
        !ok && err.contains("--plant") && !err.contains(".toml"),
        "{err}"
    );
}

#[test]
fn comparing_runs_of_different_scenarios_warns() {
    let root = env!("CARGO_MANIFEST_DIR");
    let out = tempfile::tempdir().expect("temp dir");
    for name in ["ch4_sim1", "ch4_sim2"] {
        let (ok, _, err) = mobman(&[
            "run",
            &format!("{root}/scenarios/{name}.toml"),
            "--no-plots",
            "--out",
            &out.path().join(name).display().to_string(),
        ]);
        assert!(ok, "{err}");
    }
    let (ok, text, err) = mobman(&[
        "compare",
        &out.path().join("ch4_sim1").display().to_string(),
        &out.path().join("ch4_sim2").display().to_string(),
        "--out",
        &out.path().join("cmp").display().to_string(),
    ]);
    assert!(ok, "{err}");
    // The warning goes to standard error; the report keeps a note of it.
    assert!(
        err.contains("warning: the runs are of different scenarios (ch4_sim1 and ch4_sim2)"),
        "{err}"
    );
    assert!(!text.contains("warning:"), "{text}");
    assert!(text.contains("runs of different scenarios"), "{text}");
}

#[test]
fn a_missing_wheel_pair_names_the_flags() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("nowheels.urdf");
    std::fs::write(
        &path,
        "<robot name='r'><link name='base_link'><inertial><mass value='1'/><inertia ixx='1' \
         ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial></link></robot>",
    )
    .expect("write");
    let (ok, _, err) = mobman(&["inspect", &path.display().to_string()]);
    assert!(
        !ok && err.contains("right_wheel and left_wheel roles")
            && err.contains("--right-wheel JOINT --left-wheel JOINT"),
        "{err}"
    );
}

#[test]
fn a_featherweight_link_under_a_large_torque_ends_with_divergence_not_nan() {
    let dir = tempfile::tempdir().expect("temp dir");
    let urdf = std::fs::read_to_string(common::urdf("report_ch3.urdf")).expect("read");
    let light = urdf.replace(
        "<mass value=\"10\"/>\n      <inertia ixx=\"0.0001\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/>",
        "<mass value=\"1e-9\"/>\n      <inertia ixx=\"1e-13\" ixy=\"0\" ixz=\"0\" iyy=\"1e-11\" iyz=\"0\" izz=\"1e-11\"/>",
    );
    assert_ne!(light, urdf, "the arm link was found");
    let path = dir.path().join("light.urdf");
    std::fs::write(&path, light).expect("write");
    let (ok, out, err) = mobman(&[
        "step",
        &path.display().to_string(),
        "--torques",
        "0,0,1000",
        "--duration",
        "1",
    ]);
    assert!(!ok, "{out}");
    assert!(!err.contains("NaN") && !out.contains("NaN"), "{err}");
    // The same integration through the library: a typed divergence that names the rate.
    let description = mobman::description::Description::from_urdf_file(&path).expect("loads");
    let model = mobman::model::Model::new(&description);
    let torques = nalgebra::DVector::from_vec(vec![0.0, 0.0, 1000.0]);
    let nu = nalgebra::DVector::zeros(model.nu());
    let result =
        mobman::simulation::open_loop::energy_balance(&model, &torques, &nu, 1.0, 1e-3, 0.25);
    match result {
        Err(mobman::plant::PlantError::Diverged {
            quantity, value, ..
        }) => assert!(
            quantity == "arm_pitch_rate" && value.is_finite(),
            "{quantity}"
        ),
        other => panic!("{other:?}"),
    }
}

#[test]
fn animate_writes_a_gif_of_every_plant_of_a_run() {
    let (_dir, path) = scenario_variant("ch5_low_friction", |t| {
        t.replace("duration = 12.0", "duration = 1.0")
    });
    let out = tempfile::tempdir().expect("temp dir");
    let run_dir = out.path().join("run");
    let (ok, text, err) = mobman(&[
        "run",
        &path,
        "--plant",
        "analytic,slip",
        "--no-plots",
        "--animate",
        "--out",
        &run_dir.display().to_string(),
    ]);
    assert!(ok, "{err}");
    assert!(text.contains("wrote 26 frames"), "{text}");
    let gif = run_dir.join("animation.gif");
    let (ok, text, err) = mobman(&[
        "animate",
        &run_dir.join("slip").display().to_string(),
        "--fps",
        "10",
        "--out",
        &gif.display().to_string(),
    ]);
    assert!(ok && text.contains("wrote 11 frames"), "{text}{err}");
    // A real GIF with those frames.
    let file = std::fs::File::open(&gif).expect("gif");
    let mut decoder = gif::DecodeOptions::new().read_info(file).expect("a GIF");
    let mut frames = 0;
    while decoder.read_next_frame().expect("frame").is_some() {
        frames += 1;
    }
    assert_eq!(frames, 11);
    let (ok, _, err) = mobman(&["animate", &out.path().display().to_string()]);
    assert!(!ok && err.contains("no run here"), "{err}");
}

#[test]
fn step_drives_every_plant_open_loop_with_the_outputs_of_a_run() {
    let urdf = common::urdf("report_ch4.urdf");
    let out = tempfile::tempdir().expect("temp dir");
    let mut finals = Vec::new();
    for plant in ["analytic", "slip", "rapier"] {
        let dir = out.path().join(plant);
        let (ok, text, err) = mobman(&[
            "step",
            &urdf,
            "--plant",
            plant,
            "--torques",
            "2,2,0,30,8",
            "--duration",
            "1",
            "--out",
            &dir.display().to_string(),
        ]);
        assert!(ok, "{plant}: {err}");
        assert!(text.contains("platform at x = "), "{text}");
        assert!(dir.join("log.csv").exists() && dir.join("xy_tracking.png").exists());
        let log = mobman::log::Log::read_csv(&dir.join("log.csv")).expect("log");
        finals.push(*log.column("base_x").expect("x").last().expect("rows"));
    }
    // The same torques move the three plants' platforms alike (no slip at this load).
    for x in &finals[1..] {
        assert!((x - finals[0]).abs() < 1e-3, "{finals:?}");
    }
}

#[test]
fn check_reports_loads_margins_and_warnings() {
    let big = common::urdf("big_mm_description/urdf/big_mm.urdf");
    let (ok, text, err) = mobman(&["check", &big]);
    assert!(ok, "{err}");
    assert!(text.contains("no warnings"), "{text}");
    let (ok, json, _) = mobman(&["check", &big, "--json"]);
    assert!(ok);
    let v: Value = serde_json::from_str(&json).expect("json");
    let loads = v["loads"].as_array().expect("loads");
    assert_eq!(
        loads.len(),
        4,
        "two wheels and the base mesh's two caster bumps"
    );
    let total: f64 = loads.iter().map(|l| l[1].as_f64().unwrap()).sum();
    let weight = v["mass"].as_f64().unwrap() * 9.81;
    assert!(
        (total - weight).abs() < 1e-6 * weight,
        "{total} vs {weight}"
    );
    assert!(v["tip_over"].as_array().unwrap().len() == 4);
    // The TurtleBot-style test robot's caster carries an inertia no 5 g part can have.
    let realistic = common::data("realistic_mm.urdf");
    let (ok, text, _) = mobman(&["check", &realistic]);
    assert!(ok);
    assert!(text.contains("link 'caster_back_link'"), "{text}");
    assert!(text.contains("no <limit effort>"), "{text}");
}

#[test]
fn inspect_notes_what_loading_decided() {
    let big = common::urdf("big_mm_description/urdf/big_mm.urdf");
    let (ok, text, err) = mobman(&["inspect", &big]);
    assert!(ok, "{err}");
    assert!(text.contains("radius 0.1000 m from its mesh"), "{text}");
    assert!(text.contains("inertia repaired"), "{text}");
    // --repair-inertia and --package-path reach the loader.
    let dir = tempfile::tempdir().unwrap();
    let lone = dir.path().join("big_mm.urdf");
    std::fs::copy(&big, &lone).unwrap();
    let lone = lone.display().to_string();
    let (ok, _, err) = mobman(&["inspect", &lone]);
    assert!(!ok && err.contains("--package-path"), "{err}");
    let packages = common::urdf("");
    let (ok, _, err) = mobman(&["inspect", &lone, "--package-path", &packages]);
    assert!(!ok && err.contains("--repair-inertia"), "{err}");
    let (ok, text, err) = mobman(&[
        "inspect",
        &lone,
        "--package-path",
        &packages,
        "--repair-inertia",
    ]);
    assert!(ok, "{err}");
    assert!(text.contains("inertia repaired"), "{text}");
}

#[test]
fn set_overrides_scenario_keys_and_an_old_key_is_read_with_a_note() {
    // `--set` goes through the library's overrides, as Python's do: a bare [simulation] key
    // the file leaves out, a dotted key, and a value read as TOML.
    let (dir, path) = scenario_variant("mini_drive", |t| t);
    let out = dir.path().join("out");
    let out = out.display().to_string();
    let args = [
        "run",
        &path,
        "--no-plots",
        "--out",
        &out,
        "--plant",
        "rapier",
        "--set",
        "duration=0.2",
        "--set",
        "rapier.solver_substeps=2",
    ];
    let (ok, _, err) = mobman(&args);
    assert!(ok, "{err}");
    let summary: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("out/summary.json")).expect("summary"),
    )
    .expect("JSON");
    let settings = &summary["plant_settings"]["settings"];
    assert_eq!(settings["solver_substeps"], 2, "{summary}");
    assert!((summary["duration"].as_f64().expect("duration") - 0.2).abs() < 2e-3);
    // A misspelt key is refused with the closest one named; nothing runs.
    let (ok, _, err) = mobman(&["run", &path, "--no-plots", "--set", "plant_stepp=1e-3"]);
    assert!(!ok && err.contains("did you mean 'plant_step'"), "{err}");
    let (ok, _, err) = mobman(&["run", &path, "--set", "rapier"]);
    assert!(!ok && err.contains("give KEY=VALUE"), "{err}");
    // `[rapier] substeps`, the key's old name, still runs, with a note saying what to write.
    let (old_dir, old) = scenario_variant("mini_drive", |t| {
        t.replace("[rapier]\n", "[rapier]\nsubsteps = 2\n")
    });
    let old_out = old_dir.path().join("out").display().to_string();
    let args = [
        "run",
        &old,
        "--no-plots",
        "--plant",
        "rapier",
        "--out",
        &old_out,
    ];
    let (ok, _, err) = mobman(&[&args[..], &["--set", "duration=0.1"]].concat());
    assert!(ok, "{err}");
    assert!(
        err.contains("note:")
            && err.contains("[rapier] substeps is deprecated: write solver_substeps"),
        "{err}"
    );
    let summary: Value = serde_json::from_str(
        &std::fs::read_to_string(old_dir.path().join("out/summary.json")).expect("summary"),
    )
    .expect("JSON");
    assert_eq!(summary["plant_settings"]["settings"]["solver_substeps"], 2);
}
