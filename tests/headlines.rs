//! Honest headlines (issue 32, item 7): what a run, a comparison table or an error says first
//! is what it means.

use mobman::plant::PlantKind;
use mobman::simulation::{contact_settle_time, Scenario};
use std::path::Path;

fn shipped(name: &str) -> String {
    format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_rapier_plants_stability_minimum_is_counted_once_its_contacts_have_settled() {
    // The contacts settle over three time constants of their overdamped spring: 48 ms at the
    // shipped 200 Hz, ζ = 10. Counted from t = 0 the Rapier plant's smallest margin was that
    // of its first steps (0.411 N m at t = 0.002 s on this drive); counted from then on it is
    // the analytic plant's, at the same edge.
    let settle = contact_settle_time(200.0, 10.0);
    assert!((settle - 0.0477).abs() < 1e-4, "{settle}");
    assert!(
        (contact_settle_time(200.0, 0.5) - 3.0 / (0.5 * 2.0 * std::f64::consts::PI * 200.0)).abs()
            < 1e-12
    );
    let mut scenario = Scenario::load(shipped("mini_drive")).expect("scenario");
    scenario.config.simulation.duration = 1.0;
    let stability = |kind: PlantKind| {
        let outcome = scenario.run(kind, false).expect("runs");
        assert_eq!(outcome.summary.failure, None);
        outcome.summary.stability.expect("a support polygon")
    };
    let (analytic, rapier) = (stability(PlantKind::Analytic), stability(PlantKind::Rapier));
    assert_eq!(analytic.counted_from, 0.0);
    assert!((rapier.counted_from - settle).abs() < 1e-12);
    assert!(rapier.min_margin_t >= settle, "{rapier:?}");
    assert!(
        (rapier.min_margin - analytic.min_margin).abs() < 0.02 * analytic.min_margin,
        "rapier {rapier:?}\nanalytic {analytic:?}"
    );
    assert_eq!(rapier.min_margin_edge, analytic.min_margin_edge);
}

#[test]
fn a_twist_drives_table_shows_its_twist_errors_not_an_end_effector_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("drive").display().to_string();
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_mobman"))
        .args([
            "run",
            &shipped("mini_drive"),
            "--plant",
            "analytic,rapier",
            "--no-plots",
        ])
        .args(["--out", &out, "--set", "duration=1"])
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{text}");
    assert!(
        text.contains("v rms err") && text.contains("[mm/s]"),
        "{text}"
    );
    assert!(
        !text.contains("rms err ") || text.contains("v rms err"),
        "{text}"
    );
    assert!(
        !text.contains("settle 10mm") && !text.contains("never"),
        "{text}"
    );
}

#[test]
fn a_misspelt_table_is_named_with_the_closest_real_one() {
    let text = std::fs::read_to_string(shipped("mini_drive"))
        .expect("scenario")
        .replace("[simulation]", "[simulaton]");
    let Err(refused) = mobman::simulation::ScenarioFile::parse(&text) else {
        panic!("a misspelt table is refused");
    };
    let message = refused.message;
    assert!(
        message.contains("unknown field `simulaton` (did you mean 'simulation'?)")
            && message.contains("(at `[simulaton]`)"),
        "{message}"
    );
}

#[test]
fn an_unreadable_mesh_is_named_by_its_file_and_an_empty_one_called_empty() {
    let dir = tempfile::tempdir().expect("temp dir");
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/urdf/report_ch4.urdf")).expect("URDF");
    // The arm's last link collides through a mesh in a folder beside the URDF: first empty,
    // then not an STL.
    let link = r#"<link name="link3">"#;
    assert!(text.contains(link));
    let with_mesh = text.replacen(
        link,
        r#"<link name="link3"><collision><geometry><mesh filename="meshes/link3.stl"/></geometry></collision>"#,
        1,
    );
    std::fs::create_dir_all(dir.path().join("meshes")).expect("folder");
    let urdf = dir.path().join("robot.urdf");
    std::fs::write(&urdf, with_mesh).expect("write");
    let notes = |bytes: &[u8]| -> String {
        std::fs::write(dir.path().join("meshes/link3.stl"), bytes).expect("mesh");
        let d = mobman::description::Description::from_urdf_file(&urdf).expect("loads");
        let notes: Vec<String> = d.notes.iter().map(ToString::to_string).collect();
        notes.join("\n")
    };
    let empty = notes(b"");
    assert!(
        empty.contains("link3 (meshes/link3.stl)") && empty.contains("the file is empty (0 bytes)"),
        "{empty}"
    );
    let damaged = notes(&[0xffu8; 90]);
    assert!(damaged.contains("cannot read the file:"), "{damaged}");
    assert!(
        !damaged.contains("/the file"),
        "no path half replaced: {damaged}"
    );
    assert!(Path::new(&urdf).exists());
}
