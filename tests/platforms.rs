//! The two platforms besides the report's, as a new user meets them: a small robot with a
//! four-joint arm and a mimicked gripper, and a 100 kg ROS-style package with `package://` STL
//! meshes, a torso, a head, a seven-joint arm and degenerate finger inertias. Every controller
//! that fits, on every plant.

mod common;

use common::urdf;
use mobman::description::{Description, DescriptionError, NoteKind, RoleOverrides, RoleSource};
use mobman::model::Model;
use mobman::plant::{Plant, PlantKind, PlantSetup, Rapier, RapierSettings};
use mobman::simulation::Scenario;
use nalgebra::DVector;

fn big() -> String {
    urdf("big_mm_description/urdf/big_mm.urdf")
}

fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_dir(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
        }
    }
}

#[test]
fn the_large_package_loads_as_it_comes() {
    let d = Description::from_urdf_file(big()).expect("loads with its sidecar");
    let r = &d.roles;
    // The wheel radius comes from the STL mesh (32-gon with a vertex at the rim).
    assert!(
        (r.right_wheel.radius - 0.1).abs() < 1e-6,
        "{}",
        r.right_wheel.radius
    );
    assert_eq!(r.radius_source, RoleSource::Detected);
    // The casters exist only as bumps of the base mesh: the base is the support.
    assert_eq!(r.casters, vec![d.root]);
    // The longest chain to the gripper, torso included, not the torso alone.
    let arm: Vec<&str> = r.arm.iter().map(|&j| d.joints[j].name.as_str()).collect();
    assert_eq!(arm.len(), 8, "{arm:?}");
    assert_eq!(arm[0], "torso_lift_joint");
    assert_eq!(arm[7], "wrist_roll_joint");
    assert_eq!(d.links[r.end_effector.unwrap()].name, "gripper_tool_frame");
    let others: Vec<&str> = r
        .other_joints
        .iter()
        .map(|&j| d.joints[j].name.as_str())
        .collect();
    assert_eq!(
        others,
        ["head_pan_joint", "head_tilt_joint", "finger_left_joint"]
    );
    // Every choice is noted, the repairs with their numbers.
    let notes: Vec<String> = d.notes.iter().map(ToString::to_string).collect();
    let notes = notes.join("\n");
    assert!(
        notes.contains("from its mesh package://big_mm_description/meshes/wheel.stl"),
        "{notes}"
    );
    assert!(
        notes.contains("finger_left_link") && notes.contains("inertia repaired"),
        "{notes}"
    );
    assert!(
        notes.contains("(0.000e0, 1.000e-5, 1.000e-5) → (5.000e-8"),
        "{notes}"
    );
    let model = Model::new(&d);
    assert!((model.total_mass() - 102.5).abs() < 1e-9);
    assert_eq!(
        model.joint_damping[model.coordinate_index("elbow_flex_joint").unwrap()],
        0.5
    );
    assert_eq!(
        model.joint_friction[model.coordinate_index("wrist_roll_joint").unwrap()],
        0.05
    );
    let torso = model.coordinate_index("torso_lift_joint").unwrap();
    assert_eq!(model.position_limits[torso], (0.0, 0.35));
}

#[test]
fn degenerate_inertias_are_refused_with_the_way_on_and_repaired_on_request() {
    let dir = tempfile::tempdir().unwrap();
    let package = dir.path().join("big_mm_description");
    copy_dir(std::path::Path::new(&urdf("big_mm_description")), &package);
    std::fs::remove_file(package.join("urdf/big_mm.mobman.toml")).unwrap();
    let file = package.join("urdf/big_mm.urdf");
    let err = Description::from_urdf_file(&file).unwrap_err();
    assert!(
        matches!(err, DescriptionError::NonPhysicalInertia { .. }),
        "{err}"
    );
    let message = err.to_string();
    assert!(message.contains("finger_left_link"), "{message}");
    assert!(message.contains("--repair-inertia"), "{message}");
    let repair = RoleOverrides {
        repair_inertia: Some(mobman::description::roles::Named {
            value: true,
            origin: mobman::description::roles::RoleOrigin::Flag("--repair-inertia".into()),
        }),
        ..RoleOverrides::default()
    };
    let d = Description::from_urdf_file_with(&file, &repair).expect("repaired");
    assert!(d
        .notes
        .iter()
        .any(|n| n.kind == NoteKind::InertiaRepair && n.text.contains("inertia repaired")));
}

#[test]
fn package_paths_are_found_or_asked_for() {
    // The URDF alone, away from its package: the wheel meshes cannot be found.
    let dir = tempfile::tempdir().unwrap();
    let lone = dir.path().join("big_mm.urdf");
    std::fs::copy(big(), &lone).unwrap();
    std::fs::copy(
        urdf("big_mm_description/urdf/big_mm.mobman.toml"),
        dir.path().join("big_mm.mobman.toml"),
    )
    .unwrap();
    let message = Description::from_urdf_file(&lone).unwrap_err().to_string();
    assert!(
        message.contains("package 'big_mm_description' was not found"),
        "{message}"
    );
    assert!(message.contains("--package-path"), "{message}");
    // Given the folder that holds the package, it loads.
    let with_path = RoleOverrides {
        package_paths: mobman::description::mesh::PackagePaths {
            folders: vec![urdf("").into()],
        },
        ..RoleOverrides::default()
    };
    let d = Description::from_urdf_file_with(&lone, &with_path).expect("found");
    assert!((d.roles.left_wheel.radius - 0.1).abs() < 1e-6);
}

#[test]
fn the_small_robot_is_detected_without_help() {
    let d = Description::from_urdf_file(urdf("mini_mm.urdf")).unwrap();
    let names = |js: &[usize]| {
        js.iter()
            .map(|&j| d.joints[j].name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(
        names(&d.roles.arm),
        ["joint1", "joint2", "joint3", "joint4"]
    );
    assert_eq!(names(&d.roles.other_joints), ["finger_left_joint"]);
    assert_eq!(d.roles.casters.len(), 2);
    assert_eq!(d.links[d.roles.end_effector.unwrap()].name, "tool_link");
    assert!((d.roles.right_wheel.radius - 0.03).abs() < 1e-12);
}

/// A shipped scenario, shortened to `duration` seconds.
fn scenario(name: &str, duration: f64) -> (tempfile::TempDir, Scenario) {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(format!(
        "{}/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let urdf_dir = format!("{}/urdf/", env!("CARGO_MANIFEST_DIR"));
    let text = text
        .replace("../urdf/", &urdf_dir)
        .replace("duration = 10.0", &format!("duration = {duration}"))
        .replace("duration = 8.0", &format!("duration = {duration}"));
    let path = dir.path().join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    (dir, s)
}

#[test]
fn task_space_and_interaction_control_track_on_every_plant() {
    // (scenario, plant, largest rms end-effector error in m over 3 s)
    for (name, plant, bound) in [
        ("mini_reach", PlantKind::Analytic, 2e-3),
        ("mini_reach", PlantKind::Slip, 2e-3),
        ("mini_reach", PlantKind::Rapier, 2e-3),
        ("big_reach", PlantKind::Analytic, 6e-3),
        ("big_reach", PlantKind::Slip, 6e-3),
        ("big_reach", PlantKind::Rapier, 3e-2),
        // Chapter 4's interaction controller with the chain arm law (adaptive, 25 % low start).
        ("mini_interaction", PlantKind::Analytic, 1e-3),
        ("mini_interaction", PlantKind::Slip, 1e-3),
        ("mini_interaction", PlantKind::Rapier, 1e-3),
        ("big_interaction", PlantKind::Analytic, 6e-3),
        ("big_interaction", PlantKind::Slip, 6e-3),
        ("big_interaction", PlantKind::Rapier, 6e-3),
    ] {
        let (_dir, s) = scenario(name, 3.0);
        let outcome = s.run(plant, false).unwrap();
        let summary = &outcome.summary;
        assert!(
            summary.failure.is_none(),
            "{name} on {plant:?}: {:?}",
            summary.failure
        );
        println!("{name} on {plant:?}: rms error {:.3e} m", summary.rms_error);
        assert!(
            summary.rms_error < bound,
            "{name} on {plant:?}: rms error {} m",
            summary.rms_error
        );
    }
}

#[test]
fn the_twist_baseline_drives_both_robots_on_every_plant() {
    // Mid-turn, Rapier lags the no-slip yaw by 10 % (mini) and 9 % (big): its wheels creep in
    // the turn (README, known limits).
    for (name, yaw_tolerance) in [("mini_drive", 0.12), ("big_drive", 0.12)] {
        let mut finals = Vec::new();
        for plant in [PlantKind::Analytic, PlantKind::Slip, PlantKind::Rapier] {
            let (dir, s) = scenario(name, 5.0);
            let outcome = s.run_into(plant, false, dir.path()).unwrap();
            assert!(outcome.summary.failure.is_none(), "{name} {plant:?}");
            let log = std::fs::read_to_string(dir.path().join("log.csv")).unwrap();
            let header: Vec<&str> = log.lines().next().unwrap().split(',').collect();
            let last: Vec<f64> = log
                .lines()
                .last()
                .unwrap()
                .split(',')
                .map(|x| x.parse().unwrap())
                .collect();
            let at = |c: &str| last[header.iter().position(|h| *h == c).unwrap()];
            finals.push((at("base_x"), at("base_yaw")));
        }
        let (x, yaw) = finals[0];
        assert!(
            x > 0.3 && yaw > 0.3,
            "{name}: it drove and turned ({x}, {yaw})"
        );
        for (k, (xk, yawk)) in finals.iter().enumerate().skip(1) {
            assert!((xk - x).abs() < 0.03 * x, "{name} plant {k}: x {xk} vs {x}");
            assert!(
                (yawk - yaw).abs() < yaw_tolerance * yaw,
                "{name} plant {k}: yaw {yawk} vs {yaw}"
            );
        }
    }
}

#[test]
fn rapier_couples_the_mimicked_finger_and_honours_limits() {
    let d = Description::from_urdf_file(urdf("mini_mm.urdf")).unwrap();
    let model = Model::new(&d);
    let q0 = model.neutral();
    let nu0 = DVector::zeros(model.nu());
    let setup = PlantSetup {
        description: &d,
        model: &model,
        q0: &q0,
        nu0: &nu0,
        step: 1e-3,
        terrain: None,
    };
    let settings = RapierSettings {
        fixed_base: true,
        joint_limits: true,
        ..RapierSettings::default()
    };
    let mut plant = Rapier::new(&setup, &settings).unwrap();
    let master = model.coordinate_index("finger_left_joint").unwrap();
    let follower = model.coordinate_index("finger_right_joint").unwrap();
    let column = model.reduced_column(master).unwrap();
    let mut worst: f64 = 0.0;
    let mut furthest: f64 = 0.0;
    for step in 0..600 {
        // Open the fingers with 0.05 N for 0.3 s, then close them.
        let mut tau = vec![0.0; model.nu()];
        tau[column] = if step < 300 { 0.05 } else { -0.05 };
        plant.set_torques(&tau).unwrap();
        plant.step().unwrap();
        let q = plant.sense().q;
        worst = worst.max((q[follower] - q[master]).abs());
        furthest = furthest.max(q[master]);
        assert!(
            q[master] > -1e-3 && q[master] < 0.015 + 1e-3,
            "limit: {}",
            q[master]
        );
    }
    assert!(
        furthest > 0.014,
        "the finger opened to its limit: {furthest}"
    );
    println!("mimic coupling error {worst:.3e} m");
    // The follower stays within 0.5 mm of its master (of a 15 mm stroke).
    assert!(worst < 5e-4, "mimic coupling error {worst} m");
}
