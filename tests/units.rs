//! A prismatic joint's quantities in its own units (issue 32, item 6): metres and newtons in
//! the printed summary, `summary.json`, the failures' messages and the figures, never radians,
//! degrees or newton metres.

mod common;

use common::mobman;
use mobman::simulation::{RunFailure, RunRecord};
use serde_json::Value;

/// The Chapter 4 robot with its first arm joint made a vertical lift (prismatic along z, 2 N
/// of effort) in `dir`.
fn lift_robot(dir: &std::path::Path) -> String {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/urdf/report_ch4.urdf")).expect("URDF");
    let yaw = r#"<joint name="arm_yaw" type="revolute">"#;
    let limit = r#"<limit lower="-3.14159" upper="3.14159" effort="1000" velocity="10"/>"#;
    assert!(text.contains(yaw) && text.contains(limit));
    let text = text
        .replacen(yaw, r#"<joint name="arm_yaw" type="prismatic">"#, 1)
        .replacen(
            limit,
            r#"<limit lower="-0.02" upper="0.3" effort="2" velocity="1"/>"#,
            1,
        );
    let path = dir.join("lift.urdf");
    std::fs::write(&path, text).expect("write");
    path.display().to_string()
}

#[test]
fn a_lift_is_in_metres_and_newtons_in_summaries_failures_and_figures() {
    let dir = tempfile::tempdir().expect("temp dir");
    let urdf = lift_robot(dir.path());
    let out = dir.path().join("fall");
    let out_text = out.display().to_string();
    // No force on the lift: it falls to its lower stop, which the analytic plant does not
    // enforce (a violation, recorded: `step` warns and goes on).
    let args = [
        "step",
        &urdf,
        "--torques",
        "0,0,0,0,0",
        "--plant",
        "analytic",
        "--duration",
        "0.5",
        "--out",
        &out_text,
    ];
    let (ok, text, err) = mobman(&args);
    assert!(ok, "{err}");
    assert!(
        text.contains("arm_yaw 0.00 N,") || text.contains("arm_yaw 0.00 N\n"),
        "{text}"
    );
    assert!(!text.contains("arm_yaw 0.00 N m"), "{text}");
    assert!(text.contains("arm_elbow 0.00 N m"), "{text}");
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("JSON");
    assert_eq!(summary["effort_units"]["arm_yaw"], "N", "{summary}");
    assert!(summary["effort_units"].get("arm_elbow").is_none());
    let record = RunRecord::read(&out).expect("the run folder");
    let limit = record
        .summary
        .model_violations
        .iter()
        .find_map(|f| match f {
            RunFailure::JointLimit {
                joint, unit, plant, ..
            } if joint == "arm_yaw" => Some((unit.to_string(), plant.clone(), f.to_string())),
            _ => None,
        })
        .expect("the lift passed its stop");
    assert_eq!((limit.0.as_str(), limit.1.as_str()), ("m", "analytic"));
    assert!(
        limit.2.contains("m, past its URDF limit -0.0200 m")
            && limit
                .2
                .contains("on the analytic plant, which does not enforce joint limits"),
        "{}",
        limit.2
    );
    // The figures: the lift's position in m and its force in N, apart from the angles and
    // torques of the revolute joints.
    let figures = mobman::plot::report_figures(&record.log, &record.schema, "lift");
    let names_in = |figure: &str| -> Vec<String> {
        figures
            .iter()
            .find(|f| f.name == figure)
            .map(|f| f.series.iter().map(|s| s.label.clone()).collect())
            .unwrap_or_default()
    };
    assert_eq!(names_in("joint_positions"), ["arm_yaw"]);
    assert_eq!(names_in("joint_forces"), ["tau_arm_yaw"]);
    assert!(!names_in("joint_angles").iter().any(|n| n == "arm_yaw"));
    assert!(names_in("joint_angles").iter().any(|n| n == "arm_elbow"));
    assert!(!names_in("joint_torques").iter().any(|n| n == "tau_arm_yaw"));
    // A force beyond the lift's effort limit is refused in N.
    let (ok, _, err) = mobman(&[
        "step",
        &urdf,
        "--torques",
        "0,0,10,0,0",
        "--plant",
        "analytic",
        "--duration",
        "0.1",
    ]);
    assert!(!ok);
    assert!(
        err.contains("asks 10.000 N of arm_yaw, beyond the URDF's effort limit 2 N,"),
        "{err}"
    );
}
