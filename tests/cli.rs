//! The `mobman` binary as a user runs it.

mod common;

use serde_json::Value;
use std::process::Command;

fn mobman(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mobman"))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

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
