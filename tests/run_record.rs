//! The typed back half of a run: every shipped controller on every plant declares a schema whose
//! rows it fills completely and consistently, and a run folder reads back ([`RunRecord::read`])
//! as exactly the run that wrote it.

mod common;

use common::shipped_scenarios as shipped;
use mobman::log::SignalKind;
use mobman::plant::PlantKind;
use mobman::simulation::{write_outputs, RunRecord, Scenario};

#[test]
fn every_shipped_run_fills_its_schema_and_reads_back_as_it_was() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (mut runs, mut refused) = (0, Vec::new());
    for path in shipped() {
        let mut scenario = Scenario::load(&path).expect("a shipped scenario loads");
        // A few control steps are enough to fill every signal.
        let period = scenario.config.simulation.control_period;
        scenario.config.simulation.duration = 20.0 * period;
        let name = scenario.config.name.clone();
        for plant in PlantKind::ALL {
            let outcome = match scenario.run(plant, false) {
                Ok(o) => o,
                // The slip plant refuses tyres that do not fit a robot: a setup error, not a row.
                Err(e) => {
                    refused.push(format!("{name} on {plant}: {e}"));
                    continue;
                }
            };
            runs += 1;
            let (log, schema) = (&outcome.log, &outcome.schema);
            assert_eq!(schema.names(), log.columns, "{name} on {plant}");
            assert_eq!(log.rows.len(), 21, "{name} on {plant}");
            for (k, row) in log.rows.iter().enumerate() {
                assert_eq!(row.len(), schema.signals.len(), "{name} on {plant}");
                for (signal, &x) in schema.signals.iter().zip(row) {
                    let what = format!("{name} on {plant}: {} = {x} in row {k}", signal.name);
                    match signal.kind {
                        SignalKind::Time => assert!((x - k as f64 * period).abs() < 1e-9, "{what}"),
                        SignalKind::WheelSliding { .. } => assert!(x == 0.0 || x == 1.0, "{what}"),
                        SignalKind::WheelLoad { .. } => assert!(x >= 0.0, "{what}"),
                        // The monitor's signals are unknown (NaN) before Rapier's first step.
                        SignalKind::StabilityMargin
                        | SignalKind::StabilityAngle
                        | SignalKind::TipEdge { .. }
                        | SignalKind::CenterOfPressure { .. }
                        | SignalKind::PressureMargin
                        | SignalKind::BaseTilt { .. }
                        | SignalKind::SupportLoad { .. }
                            if plant == PlantKind::Rapier && k == 0 =>
                        {
                            assert!(x.is_nan(), "{what}")
                        }
                        SignalKind::SupportLoad { .. } => assert!(x >= 0.0, "{what}"),
                        _ => assert!(x.is_finite(), "{what}"),
                    }
                }
            }
            // Every coordinate has its rate, every reduced coordinate its torque.
            let count = |pick: fn(&SignalKind) -> bool| schema.find(pick).count();
            assert_eq!(
                count(|k| matches!(k, SignalKind::Coordinate { .. })),
                count(|k| matches!(k, SignalKind::Rate { .. }))
            );
            let folder = dir.path().join(format!("{name}_{plant}"));
            write_outputs(&outcome, &folder).expect("writes");
            let read = RunRecord::read(&folder).expect("reads back");
            let made = RunRecord::of(&outcome, &folder).expect("in memory");
            // Bit for bit (NaN, where Rapier reports no reaction before its first step, is not
            // equal to itself).
            let bits = |log: &mobman::log::Log| -> (Vec<String>, Vec<Vec<u64>>) {
                let rows = log
                    .rows
                    .iter()
                    .map(|r| r.iter().map(|x| x.to_bits()).collect());
                (log.columns.clone(), rows.collect())
            };
            assert_eq!(bits(&read.log), bits(&made.log), "{name} on {plant}");
            assert_eq!(read.schema, made.schema, "{name} on {plant}");
            assert_eq!(read.summary, made.summary, "{name} on {plant}");
            assert_eq!(read.summary, outcome.summary, "{name} on {plant}");
            // The robot loads again as the run loaded it.
            let robot = read.description().expect("the recorded robot loads");
            assert_eq!(robot.robot_name, scenario.description.robot_name);
            assert_eq!(robot.roles.arm, scenario.description.roles.arm);
        }
    }
    // Every scenario on the analytic and the Rapier plant, and the slip plant where its tyre fits.
    assert!(
        runs >= 2 * shipped().len(),
        "{runs} runs; refused: {refused:#?}"
    );
}

/// `mobman` with `args`: its exit status and standard output.
fn mobman(args: &[&str]) -> (Option<i32>, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mobman"))
        .args(args)
        .output()
        .expect("mobman runs");
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    (out.status.code(), stdout + &stderr)
}

/// Every run's summary carries its manifest, and `mobman rerun` runs it again from it: a
/// three-plant run with overrides gives the same logs bit for bit; an edited scenario is
/// reported as changed, by its hash, and not run; a log changed by hand is found by its row.
#[test]
fn a_run_reruns_from_its_manifest_bit_for_bit_and_an_edit_is_named_by_its_hash() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let root = env!("CARGO_MANIFEST_DIR");
    // A copy of a shipped scenario whose robot is named absolutely, so that it can be edited.
    let text = std::fs::read_to_string(format!("{root}/scenarios/ch4_sim1.toml")).expect("reads");
    let urdf = format!("{root}/urdf/report_ch4.urdf");
    let text = text.replace("../urdf/report_ch4.urdf", &urdf);
    let scenario = tmp.path().join("ch4.toml");
    std::fs::write(&scenario, &text).expect("writes");
    let out = tmp.path().join("run");
    let (s, o) = (
        scenario.to_str().expect("utf-8"),
        out.to_str().expect("utf-8"),
    );
    let (code, text_out) = mobman(&[
        "run",
        s,
        "--plant",
        "analytic,rapier,slip",
        "--out",
        o,
        "--no-plots",
        "--set",
        "duration=0.3",
        "--set",
        "controller.kd=[20.0, 20.0]",
    ]);
    assert_eq!(code, Some(0), "{text_out}");
    // The manifest: this build, the file's hash, the overrides, the robot's hash, the plant.
    let summary: mobman::simulation::Summary = serde_json::from_str(
        &std::fs::read_to_string(out.join("rapier/summary.json")).expect("summary"),
    )
    .expect("parses");
    let manifest = summary.manifest.expect("a manifest");
    let origin = manifest.scenario.as_ref().expect("its scenario");
    assert_eq!(
        origin.sha256,
        mobman::simulation::manifest::sha256_hex(text.as_bytes())
    );
    assert_eq!(
        origin.overrides,
        ["duration=0.3", "controller.kd=[20.0, 20.0]"]
    );
    let robot = std::fs::read_to_string(out.join("rapier/robot.urdf")).expect("robot.urdf");
    assert_eq!(
        manifest.robot_sha256,
        mobman::simulation::manifest::sha256_hex(robot.as_bytes())
    );
    assert_eq!(manifest.plant, PlantKind::Rapier);
    assert_eq!(manifest.mobman_version, env!("CARGO_PKG_VERSION"));
    assert!(!manifest.git_commit.is_empty());
    // Run again: every plant's log the same, bit for bit.
    let (code, report) = mobman(&["rerun", o]);
    assert_eq!(code, Some(0), "{report}");
    assert_eq!(
        report.matches("the same, bit for bit (301 rows)").count(),
        3,
        "{report}"
    );
    // A log edited by hand is found, by its row.
    let log_path = out.join("slip/log.csv");
    let log = std::fs::read_to_string(&log_path).expect("log");
    let mut lines: Vec<String> = log.lines().map(str::to_string).collect();
    lines[120] = lines[120].replacen('0', "1", 1);
    std::fs::write(&log_path, lines.join("\n") + "\n").expect("writes");
    let (code, report) = mobman(&["rerun", out.join("slip").to_str().expect("utf-8")]);
    assert_eq!(code, Some(4), "{report}");
    assert!(report.contains("differs: from row 120 on"), "{report}");
    // An edited scenario: changed, by its hash, and nothing run.
    std::fs::write(
        &scenario,
        text.replace("duration = 12.0", "duration = 11.0"),
    )
    .expect("edit");
    let (code, report) = mobman(&["rerun", o]);
    assert_eq!(code, Some(4), "{report}");
    assert_eq!(
        report.matches("changed since the run").count(),
        3,
        "{report}"
    );
    assert!(report.contains(&origin.sha256), "{report}");
}

/// `log.parquet` (`[simulation] parquet`, `--parquet`): the Chapter 4 run's is at most a quarter
/// of its CSV, reads back equal to the CSV's numbers bit for bit (a folder that keeps only the
/// Parquet log reads as the run), carries every column's unit, and a truncated or corrupted
/// file is refused with a message, never a panic.
#[test]
fn the_parquet_log_is_a_quarter_of_the_csv_and_reads_back_bit_for_bit() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let out = tmp.path().join("ch4");
    let root = env!("CARGO_MANIFEST_DIR");
    let (code, text) = mobman(&[
        "run",
        &format!("{root}/scenarios/ch4_sim1.toml"),
        "--out",
        out.to_str().expect("utf-8"),
        "--no-plots",
        "--parquet",
    ]);
    assert_eq!(code, Some(0), "{text}");
    let size = |name: &str| std::fs::metadata(out.join(name)).expect("written").len();
    let (csv, parquet) = (size("log.csv"), size("log.parquet"));
    assert!(
        4 * parquet <= csv,
        "log.parquet {parquet} bytes against log.csv {csv}"
    );
    let from_csv = mobman::log::Log::read_csv(&out.join("log.csv")).expect("csv");
    let from_parquet =
        mobman::log::Log::read_parquet(&out.join("log.parquet"), usize::MAX).expect("parquet");
    assert_eq!(from_parquet.columns, from_csv.columns);
    assert_eq!(from_parquet.rows.len(), 12001);
    let bits = |l: &mobman::log::Log| -> Vec<u64> {
        l.rows.iter().flatten().map(|x| x.to_bits()).collect()
    };
    assert!(bits(&from_parquet) == bits(&from_csv), "the values differ");
    // Decimated, the same rows as the CSV's decimation.
    let few = mobman::log::Log::read_parquet(&out.join("log.parquet"), 1000).expect("parquet");
    let few_csv = mobman::log::Log::read_csv_decimated(&out.join("log.csv"), 1000).expect("csv");
    assert!(bits(&few) == bits(&few_csv));
    // A folder with the Parquet log only reads as the run.
    let with_csv = RunRecord::read(&out).expect("reads");
    std::fs::remove_file(out.join("log.csv")).expect("removes");
    let without = RunRecord::read(&out).expect("reads from log.parquet");
    assert!(bits(&without.log) == bits(&with_csv.log));
    let (code, text) = mobman(&["plot", out.to_str().expect("utf-8")]);
    assert_eq!(code, Some(0), "{text}");
    let parquet_log = out.join("log.parquet");
    let (code, text) = mobman(&[
        "replay",
        parquet_log.to_str().expect("utf-8"),
        "--scenario",
        &format!("{root}/scenarios/ch4_sim1.toml"),
        "--plant",
        "analytic",
        "--duration",
        "0.1",
        "--out",
        tmp.path().join("replay").to_str().expect("utf-8"),
    ]);
    assert_eq!(code, Some(0), "{text}");
    // Broken files: refused by name, with what is wrong.
    let bytes = std::fs::read(out.join("log.parquet")).expect("reads");
    let broken = tmp.path().join("broken.parquet");
    for (what, damaged) in [
        ("truncated", bytes[..bytes.len() / 2].to_vec()),
        ("footer cut", bytes[..bytes.len() - 3].to_vec()),
        ("corrupted", {
            let mut b = bytes.clone();
            for x in &mut b[100..4000] {
                *x ^= 0x5a;
            }
            b
        }),
        ("empty", Vec::new()),
    ] {
        std::fs::write(&broken, &damaged).expect("writes");
        let result =
            std::panic::catch_unwind(|| mobman::log::Log::read_parquet(&broken, usize::MAX));
        let result = result.unwrap_or_else(|_| panic!("{what}: reading panicked"));
        let e = result
            .err()
            .unwrap_or_else(|| panic!("{what}: read as a log"))
            .to_string();
        assert!(e.contains("broken.parquet"), "{what}: {e}");
    }
}

/// `mobman run --live`: the Foxglove SDK's server on the loopback, a port the system chooses; a
/// WebSocket client connects, subscribes to the transforms and receives them as the run goes;
/// the run ends cleanly when the client leaves, and when none ever came. Bounded in time.
#[test]
fn a_live_run_serves_its_transforms_on_the_loopback_and_ends_cleanly() {
    use std::io::{BufRead, BufReader};
    use std::time::{Duration, Instant};
    let tmp = tempfile::tempdir().expect("temp dir");
    let root = env!("CARGO_MANIFEST_DIR");
    let scenario = format!("{root}/scenarios/ch3_sim2.toml");
    let spawn = |out: &str, wait: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_mobman"))
            .args([
                "run",
                &scenario,
                "--out",
                out,
                "--no-plots",
                "--live",
                "--live-port",
                "0",
            ])
            .args(["--live-wait", wait, "--set", "duration=30.0"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("mobman starts")
    };
    let finish = |child: &mut std::process::Child| {
        let until = Instant::now() + Duration::from_secs(300);
        loop {
            if let Some(status) = child.try_wait().expect("waits") {
                return status;
            }
            assert!(Instant::now() < until, "the live run did not end");
            std::thread::sleep(Duration::from_millis(50));
        }
    };
    let out = tmp.path().join("live");
    let mut child = spawn(out.to_str().expect("utf-8"), "60");
    let mut stderr = BufReader::new(child.stderr.take().expect("stderr"));
    let mut line = String::new();
    let port: u16 = loop {
        line.clear();
        assert!(
            stderr.read_line(&mut line).expect("reads") > 0,
            "no live line"
        );
        if let Some(rest) = line.strip_prefix("live: ws://127.0.0.1:") {
            break rest
                .split_whitespace()
                .next()
                .and_then(|p| p.parse().ok())
                .expect("a port");
        }
    };
    std::thread::spawn(move || for _ in stderr.lines() {});
    let mut request = tungstenite::client::IntoClientRequest::into_client_request(format!(
        "ws://127.0.0.1:{port}"
    ))
    .expect("request");
    request.headers_mut().insert(
        "Sec-WebSocket-Protocol",
        "foxglove.sdk.v1".parse().expect("header"),
    );
    let stream = std::net::TcpStream::connect(("127.0.0.1", port)).expect("connects");
    stream
        .set_read_timeout(Some(Duration::from_secs(60)))
        .expect("timeout");
    let (mut socket, _) = tungstenite::client(request, stream).expect("handshake");
    // The advertisement names the transforms' channel.
    let tf_channel = loop {
        let message = socket.read().expect("a message");
        let tungstenite::Message::Text(text) = message else {
            continue;
        };
        let value: serde_json::Value = serde_json::from_str(&text).expect("JSON");
        if value["op"] == "advertise" {
            let channels = value["channels"].as_array().expect("channels");
            let tf = channels.iter().find(|c| c["topic"] == "/analytic/tf");
            if let Some(tf) = tf {
                assert_eq!(tf["schemaName"], "foxglove.FrameTransforms");
                break tf["id"].as_u64().expect("an id");
            }
        }
    };
    let subscribe = serde_json::json!({"op": "subscribe",
                                       "subscriptions": [{"id": 7, "channelId": tf_channel}]});
    socket
        .send(tungstenite::Message::Text(subscribe.to_string().into()))
        .expect("subscribes");
    let mut received = 0;
    let mut last_t = -1.0;
    while received < 20 {
        let message = socket.read().expect("a message");
        let tungstenite::Message::Binary(data) = message else {
            continue;
        };
        assert_eq!(data[0], 1, "a message-data frame");
        assert_eq!(
            u32::from_le_bytes(data[1..5].try_into().expect("4 bytes")),
            7
        );
        let value: serde_json::Value = serde_json::from_slice(&data[13..]).expect("JSON");
        let transforms = value["transforms"].as_array().expect("transforms");
        assert!(transforms.len() > 3, "{value}");
        assert_eq!(transforms[0]["parent_frame_id"], "world");
        let stamp = &transforms[0]["timestamp"];
        let t = stamp["sec"].as_f64().expect("sec") + stamp["nsec"].as_f64().expect("nsec") * 1e-9;
        assert!(t >= last_t, "time runs forward");
        last_t = t;
        received += 1;
    }
    // The client leaves; the run goes on to its end and exits cleanly.
    let _ = socket.close(None);
    drop(socket);
    assert!(finish(&mut child).success());
    assert!(out.join("summary.json").exists());
    // A client that never came: the run waits as long as asked, then runs and ends.
    let out = tmp.path().join("alone");
    let mut child = spawn(out.to_str().expect("utf-8"), "0.3");
    assert!(finish(&mut child).success());
}

/// `run --mcap` writes a file that reads back whole (`check_mcap`, which the export runs on its
/// own file before keeping it); a truncated or corrupted MCAP file is refused with what is
/// wrong, never a panic.
#[test]
fn an_mcap_export_reads_back_and_a_damaged_one_is_refused() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let out = tmp.path().join("run");
    let root = env!("CARGO_MANIFEST_DIR");
    let (code, text) = mobman(&[
        "run",
        &format!("{root}/scenarios/mini_drive.toml"),
        "--out",
        out.to_str().expect("utf-8"),
        "--no-plots",
        "--mcap",
        "--set",
        "duration=0.2",
    ]);
    assert_eq!(code, Some(0), "{text}");
    let file = out.join("run.mcap");
    let stats = mobman::plot::mcap::check_mcap(&file).expect("reads back");
    // Five messages a row (201 rows), the robot description, the scene.
    assert_eq!(stats.messages, 5 * 201 + 2, "{text}");
    assert_eq!(stats.runs, 1);
    let bytes = std::fs::read(&file).expect("reads");
    let broken = tmp.path().join("broken.mcap");
    for (what, damaged) in [
        ("truncated", bytes[..bytes.len() / 2].to_vec()),
        ("footer cut", bytes[..bytes.len() - 5].to_vec()),
        ("corrupted", {
            let mut b = bytes.clone();
            for x in &mut b[200..bytes.len() / 2] {
                *x ^= 0x3c;
            }
            b
        }),
        ("empty", Vec::new()),
    ] {
        std::fs::write(&broken, &damaged).expect("writes");
        let result = std::panic::catch_unwind(|| {
            mobman::plot::mcap::check_mcap(&broken).map_err(|e| e.to_string())
        });
        let result = result.unwrap_or_else(|_| panic!("{what}: reading panicked"));
        let e = result
            .err()
            .unwrap_or_else(|| panic!("{what}: read as an MCAP file"));
        assert!(e.contains("broken.mcap"), "{what}: {e}");
    }
}
