//! The model monitor: ground reactions, the force-angle margin and the typed model violations
//! (tip-over, wheel lift-off, joint limits, ground contact) on every plant.

mod common;

use common::{data, urdf};
use mobman::check::{check, resting_stability};
use mobman::description::Description;
use mobman::log::SignalKind;
use mobman::model::{center_of_mass, gravity, Data, Model};
use mobman::nonholonomic::constraint_basis;
use mobman::plant::{Analytic, GroundReaction, Plant, PlantKind, Supports};
use mobman::simulation::{FailureKind, OnModelViolation, RunFailure, Scenario};
use nalgebra::DVector;
use std::process::Command;

/// The analytic plant of `urdf_path` at rest in `q`, its torques holding it against gravity.
fn resting_plant(urdf_path: &str, arm: f64) -> (Description, Model, DVector<f64>, Analytic) {
    let description = Description::from_urdf_file(urdf_path).expect("loads");
    let model = Model::new(&description);
    let mut q = model.neutral();
    q[model.arm[0]] = arm;
    let mut d = Data::new(&model);
    let tau = constraint_basis(&model, &q).transpose() * gravity(&model, &mut d, &q);
    let mut plant = Analytic::new(model.clone(), q.clone(), DVector::zeros(model.nu()), 1e-3)
        .expect("plant")
        .with_supports(Supports::of(&description, &model));
    plant.set_torques(tau.as_slice()).expect("torques");
    (description, model, q, plant)
}

#[test]
fn at_rest_the_ground_holds_the_weight_under_the_centre_of_mass_and_the_margin_is_checks() {
    for (path, arm) in [
        (data("tippy_mm.urdf"), 1.45),
        (urdf("report_ch4.urdf"), 0.3),
        (urdf("mini_mm.urdf"), 0.2),
    ] {
        let (description, model, q, mut plant) = resting_plant(&path, arm);
        let mut r = GroundReaction::default();
        assert!(plant.ground_reaction_into(&mut r));
        let com = center_of_mass(&model, &mut Data::new(&model), &q);
        let weight = -model.gravity.z * model.total_mass();
        assert!(
            (r.force.z - weight).abs() < 1e-9 * weight,
            "{path}: {}",
            r.force
        );
        assert!(r.force.xy().norm() < 1e-9 * weight, "{path}: {}", r.force);
        assert!(r.moment.norm() < 1e-9 * weight, "{path}: {}", r.moment);
        assert!(r.loads.iter().all(|f| *f >= 0.0), "{path}: {:?}", r.loads);
        assert!((r.loads.iter().sum::<f64>() - weight).abs() < 1e-9 * weight);
        let s = mobman::stability::assess(&r).expect("a polygon");
        assert!((s.center_of_pressure[0] - com.x).abs() < 1e-9, "{path}");
        assert!((s.center_of_pressure[1] - com.y).abs() < 1e-9, "{path}");
        // `check`'s static margin is the same number (at standard gravity: scale by the ratio).
        let supports = Supports::of(&description, &model);
        let standard = Model::with_gravity(&description, mobman::model::STANDARD_GRAVITY);
        let (_, at_rest) =
            resting_stability(&standard, &mut Data::new(&standard), &supports, &q).unwrap();
        let scale = -model.gravity.z / mobman::model::STANDARD_GRAVITY;
        assert!(
            (s.margin - scale * at_rest.margin).abs() < 1e-9 * at_rest.margin.abs(),
            "{path}: {} against check's {}",
            s.margin,
            at_rest.margin
        );
        assert_eq!(s.edge, at_rest.edge, "{path}");
    }
}

#[test]
fn check_reports_the_force_angle_margin_at_rest_and_the_tipping_robot_tips_at_zero() {
    let report = check(&Description::from_urdf_file(data("tippy_mm.urdf")).unwrap());
    let zero = &report.tip_over[0];
    // Arm forward and level: the centre of mass is (0.09 − 0.06) / 2 = 15 mm ahead of the axle.
    assert!((zero.margin.unwrap() + 0.015).abs() < 1e-9, "{zero:?}");
    assert!(zero.force_angle.unwrap() < 0.0);
    assert!(
        report.loads.iter().all(|(_, f)| *f >= 0.0),
        "{:?}",
        report.loads
    );
    assert!(
        report.warnings.iter().any(|w| w.contains("tips")),
        "{report:?}"
    );
}

/// The tipping scenario on `plant`, with `edit` applied to its file first.
fn tippy(plant: PlantKind, edit: impl Fn(String) -> String) -> mobman::simulation::RunOutcome {
    tippy_variant(plant, |u| u, edit)
}

/// The tipping scenario on `plant`, with `edit_urdf` applied to the robot's URDF and `edit`
/// to the scenario file first.
fn tippy_variant(
    plant: PlantKind,
    edit_urdf: impl Fn(String) -> String,
    edit: impl Fn(String) -> String,
) -> mobman::simulation::RunOutcome {
    let dir = tempfile::tempdir().expect("temp dir");
    let read = |name: &str| std::fs::read_to_string(data(name)).expect("reads");
    std::fs::write(
        dir.path().join("tippy_mm.urdf"),
        edit_urdf(read("tippy_mm.urdf")),
    )
    .expect("writes");
    let path = dir.path().join("tippy_reach.toml");
    std::fs::write(&path, edit(read("tippy_reach.toml"))).expect("writes");
    Scenario::load(&path)
        .expect("loads")
        .run(plant, false)
        .expect("runs")
}

#[test]
fn the_tipping_robot_tips_on_all_three_plants_within_a_tenth_of_a_second_over_the_same_edge() {
    let mut stops = Vec::new();
    for plant in PlantKind::ALL {
        let outcome = tippy(plant, |t| t);
        let failure = outcome.summary.failure.clone().expect("it tips");
        let RunFailure::TippedOver {
            t, edge, margin, ..
        } = failure
        else {
            panic!("{plant}: {failure}");
        };
        let mut edge = edge.to_vec();
        edge.sort();
        assert_eq!(edge, ["left_wheel_joint", "right_wheel_joint"], "{plant}");
        assert!(margin <= 0.0, "{plant}: {margin}");
        // Before, the caster carried load and no support load was ever negative.
        let schema = &outcome.schema;
        for (column, signal) in schema.find(|k| matches!(k, SignalKind::SupportLoad { .. })) {
            for row in outcome.log.rows.iter().skip(1) {
                assert!(
                    row[column] >= 0.0,
                    "{plant}: {} = {}",
                    signal.name,
                    row[column]
                );
            }
        }
        eprintln!("{plant}: tips at t = {t:.3} s");
        stops.push(t);
    }
    // The centre of mass passes the axle at about 2.28 s.
    for &t in &stops {
        assert!((2.2..2.45).contains(&t), "{stops:?}");
    }
    let spread = stops.iter().fold(0.0_f64, |m, a| {
        stops.iter().fold(m, |m, b| m.max((a - b).abs()))
    });
    assert!(spread <= 0.1, "the plants tip {spread} s apart: {stops:?}");
}

#[test]
fn warn_mode_records_the_tip_over_and_goes_on() {
    let outcome = tippy(PlantKind::Analytic, |t| {
        t.replace(
            "[simulation]\n",
            "[simulation]\non_model_violation = \"warn\"\n",
        )
        .replace("duration = 3.5", "duration = 2.5")
    });
    assert_eq!(outcome.summary.failure, None);
    let kinds: Vec<FailureKind> = outcome
        .summary
        .model_violations
        .iter()
        .map(RunFailure::kind)
        .collect();
    assert_eq!(kinds, [FailureKind::TippedOver]);
    let stability = outcome.summary.stability.expect("stability");
    assert!(stability.min_margin < 0.0);
    assert!((outcome.summary.duration - 2.5).abs() < 1e-9);
}

#[test]
fn a_joint_driven_past_its_limit_stops_the_analytic_plants_and_rapier_holds_it() {
    // The arm's lower limit raised to 1.2 rad: the descending end effector drives it through.
    // The analytic and slip plants have no limits: they stop at the crossing. Rapier holds the
    // joint at its stop (its default, `joint_limits = true`); with `joint_limits = false` it
    // passes too and stops at the same crossing.
    let raised = |u: String| {
        u.replace(
            r#"<limit lower="-1.6" upper="1.6" effort="20""#,
            r#"<limit lower="1.2" upper="1.6" effort="20""#,
        )
    };
    let mut stops = Vec::new();
    for (plant, limits) in [
        (PlantKind::Analytic, None),
        (PlantKind::Slip, None),
        (PlantKind::Rapier, Some(false)),
        (PlantKind::Rapier, Some(true)),
    ] {
        let outcome = tippy_variant(plant, raised, |t| match limits {
            Some(on) => format!("{t}\n[rapier]\njoint_limits = {on}\n"),
            None => t,
        });
        let pitch = outcome.log.column("arm_pitch").expect("arm_pitch");
        let lowest = pitch.iter().copied().fold(f64::INFINITY, f64::min);
        if limits == Some(true) {
            assert!(
                !matches!(outcome.summary.failure, Some(RunFailure::JointLimit { .. })),
                "{:?}",
                outcome.summary.failure
            );
            assert!(
                lowest > 1.2 - mobman::simulation::monitor::JOINT_LIMIT_TOLERANCE,
                "Rapier let the joint down to {lowest} rad"
            );
            // It does reach its stop (or the test would prove nothing).
            assert!(lowest < 1.2 + 1e-3, "lowest {lowest} rad");
            continue;
        }
        let failure = outcome.summary.failure.clone().expect("it stops");
        let RunFailure::JointLimit {
            t,
            joint,
            limit,
            value,
            ..
        } = failure
        else {
            panic!("{plant}: {failure}");
        };
        assert_eq!(joint, "arm_pitch");
        assert_eq!(limit, 1.2);
        assert!(value < 1.2 - mobman::simulation::monitor::JOINT_LIMIT_TOLERANCE);
        stops.push(t);
    }
    let spread = stops.iter().fold(0.0_f64, |m, a| {
        stops.iter().fold(m, |m, b| m.max((a - b).abs()))
    });
    assert!(spread <= 0.02, "{stops:?}");
}

#[test]
fn an_arm_driven_into_the_floor_is_a_ground_contact_or_stopped_by_the_floor_in_rapier() {
    // A heavy platform that does not tip, and an end effector asked to go 5 cm below the floor.
    for plant in PlantKind::ALL {
        let outcome = tippy_variant(
            plant,
            |u| u.replace(r#"<mass value="1.2"/>"#, r#"<mass value="12"/>"#),
            |t| {
                t.replace(
                    "amplitude = 0.06, frequency = 0.8",
                    "amplitude = 0.23, frequency = 0.8",
                )
                .replace("value = 0.34781389731127654", "value = 0.17781389731127654")
                // The carcass damping grows with the robot's mass: lower its ratio here.
                .replace("cy = 150.0", "cy = 150.0\ndamping_ratio = 0.1")
            },
        );
        let failure = outcome.summary.failure.clone();
        if plant == PlantKind::Rapier {
            // The link meets the floor: the tool at its tip stays above the ground (less the
            // rod's 1 cm radius and the contact's give), whatever stops the run after.
            let z = outcome.log.column("ee_z").expect("ee_z");
            let lowest = z.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(
                lowest > -0.002,
                "{plant}: the tool went {lowest} m deep; {failure:?}"
            );
            assert!(
                !matches!(failure, Some(RunFailure::GroundContact { .. })),
                "{failure:?}"
            );
            continue;
        }
        let failure = failure.expect("it stops");
        let RunFailure::GroundContact { link, depth, .. } = failure else {
            panic!("{plant}: {failure}");
        };
        assert_eq!(link, "link", "{plant}");
        assert!(depth > mobman::simulation::monitor::GROUND_CONTACT_DEPTH);
    }
}

#[test]
fn the_report_robots_shipped_runs_keep_positive_margins_and_chapter_3_says_it_lifts() {
    for name in [
        "ch4_sim1",
        "ch4_sim3",
        "ch5_sim1",
        "ch5_payload",
        "ch3_sim2",
    ] {
        let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let mut scenario = Scenario::load(&path).expect("loads");
        scenario.config.simulation.duration = 1.0;
        for plant in PlantKind::ALL {
            let outcome = scenario.run(plant, false).expect("runs");
            assert_eq!(outcome.summary.failure, None, "{name} on {plant}");
            let stability = outcome.summary.stability.clone().expect("stability");
            if name == "ch3_sim2" {
                // The report's gains and initial error lift the front caster at t = 0: warned.
                assert_eq!(
                    scenario.config.simulation.on_model_violation,
                    OnModelViolation::Warn
                );
                assert!(stability.min_margin < 0.0, "{name} on {plant}");
                // The caster lifts at the start on every plant: recorded as what it is, a
                // lift-off, not a tip-over.
                let first = &outcome.summary.model_violations[0];
                assert_eq!(
                    first.kind(),
                    FailureKind::SupportLiftOff,
                    "{name} on {plant}"
                );
                assert!(first.time() < 0.02, "{name} on {plant}: {first}");
                let RunFailure::SupportLiftOff { supports, .. } = first else {
                    panic!("{first}");
                };
                assert_eq!(supports, &["caster".to_string()], "{name} on {plant}");
            } else {
                assert!(
                    stability.min_margin > 0.0,
                    "{name} on {plant}: {stability:?}"
                );
                assert!(
                    outcome.summary.model_violations.is_empty(),
                    "{name} on {plant}"
                );
            }
        }
    }
}

#[test]
fn check_never_refuses_a_robot_that_loads_with_repair_and_says_what_it_repaired() {
    let dir = tempfile::tempdir().expect("temp dir");
    // A finger-like link with a degenerate inertia (one principal moment above the sum of the
    // other two: the triangle inequality fails).
    let text = std::fs::read_to_string(data("tippy_mm.urdf"))
        .expect("reads")
        .replace(
            r#"<inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.0045" iyz="0" izz="0.0045"/>"#,
            r#"<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.0045" iyz="0" izz="0.0045"/>"#,
        );
    let path = dir.path().join("degenerate.urdf");
    std::fs::write(&path, text).expect("writes");
    let refused = Description::from_urdf_file(&path);
    assert!(refused.is_err(), "loading refuses it");
    let out = Command::new(env!("CARGO_BIN_EXE_mobman"))
        .args(["check", path.to_str().unwrap()])
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("loading refuses this URDF"), "{stdout}");
    assert!(stdout.contains("link"), "{stdout}");
    assert!(stdout.contains("force-angle"), "{stdout}");
}

#[test]
fn a_declared_support_stands_in_for_a_caster_on_every_plant() {
    let declared = |t: String| {
        t.replace(
            "urdf = \"tippy_mm.urdf\"\n",
            "urdf = \"tippy_mm.urdf\"\n[robot.roles]\ncasters = []\nsupports = [{ link = \
             \"base_link\", xyz = [-0.17, 0.0, -0.03], radius = 0.02 }]\n",
        )
    };
    for plant in PlantKind::ALL {
        let with_caster = tippy(plant, |t| t);
        let with_support = tippy(plant, declared);
        let stop = |o: &mobman::simulation::RunOutcome| match &o.summary.failure {
            Some(RunFailure::TippedOver { t, .. }) => *t,
            other => panic!("{plant}: {other:?}"),
        };
        let schema = &with_support.schema;
        assert!(
            schema
                .index_of_name("support_load_base_link.support1")
                .is_some(),
            "{plant}: {:?}",
            schema.names()
        );
        assert!(
            (stop(&with_caster) - stop(&with_support)).abs() <= 2e-3,
            "{plant}: {} against {}",
            stop(&with_caster),
            stop(&with_support)
        );
    }
    // A support on a moving link is refused with the reason.
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::copy(data("tippy_mm.urdf"), dir.path().join("tippy_mm.urdf")).expect("copies");
    std::fs::write(
        dir.path().join("tippy_mm.mobman.toml"),
        "[roles]\nsupports = [{ link = \"link\", xyz = [0.3, 0.0, 0.0], radius = 0.01 }]\n",
    )
    .expect("writes");
    let e = Description::from_urdf_file(dir.path().join("tippy_mm.urdf")).unwrap_err();
    let message = e.to_string();
    assert!(
        message.contains("arm_pitch") && message.contains("fixed to the platform"),
        "{message}"
    );
}

#[test]
fn a_support_declared_by_flag_stands_in_for_the_caster_in_check() {
    let urdf = data("tippy_mm.urdf");
    let mobman = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_mobman"))
            .args(args)
            .output()
            .expect("runs")
    };
    let margin = |out: &std::process::Output| {
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .find(|l| l.contains("zero configuration:"))
            .map(str::to_string)
            .unwrap_or_else(|| panic!("{}", String::from_utf8_lossy(&out.stdout)))
    };
    // The caster's own ball (0.17 m behind the axle, 0.02 m radius) declared on base_link with
    // the caster role emptied: the same polygon, so the same margin.
    let with_caster = mobman(&["check", &urdf]);
    let declared = mobman(&[
        "check",
        &urdf,
        "--casters",
        "",
        "--support",
        "base_link:-0.17,0,-0.03:0.02",
    ]);
    assert!(declared.status.success());
    assert_eq!(margin(&declared), margin(&with_caster));
    let inspected = mobman(&[
        "inspect",
        &urdf,
        "--support",
        "base_link:-0.17,0,-0.03:0.02",
    ]);
    assert!(String::from_utf8_lossy(&inspected.stdout).contains("declared supports"));
    // A malformed flag is a usage error that shows the form.
    let bad = mobman(&["check", &urdf, "--support", "base_link:oops"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("LINK:X,Y,Z:RADIUS"));
}

#[test]
fn self_collision_is_an_option_of_the_rapier_plant_and_off_by_default() {
    // The two-link robot with a 0.2 m ball on its tool, the elbow folded back so that the ball
    // hangs just clear of both 0.05 m wheels and falls onto them. Platform held: with
    // self-collision the wheels stop the ball, without it the ball passes into them.
    let text = std::fs::read_to_string(data("tippy_arm2_mm.urdf"))
        .expect("reads")
        .replace(
            "<link name=\"tool\"/>",
            "<link name=\"tool\"><collision><geometry><sphere radius=\"0.2\"/></geometry></collision></link>",
        );
    // The ball reaches below the floor at the zero configuration: name the roles, or it would
    // be taken for a caster.
    use mobman::description::roles::Named;
    let origin = || mobman::description::roles::RoleOrigin::Caller("the test".into());
    let roles = mobman::description::RoleOverrides {
        casters: Some(Named {
            value: vec!["caster".to_string()],
            origin: origin(),
        }),
        end_effector: Some(Named {
            value: "tool".to_string(),
            origin: origin(),
        }),
        ..Default::default()
    };
    let d = Description::from_urdf_str(&text, "tippy_arm2 with a ball", &roles).expect("loads");
    let model = Model::new(&d);
    let mut q0 = model.neutral();
    q0[model.arm[0]] = 0.1;
    q0[model.arm[1]] = 2.6;
    let wheel = nalgebra::Vector3::new(0.0, -0.13, 0.05);
    // The closest the ball's centre comes to a wheel's over 0.5 s, m.
    let closest = |self_collision: bool| {
        // The arm falls freely: its joint limits (on by default) would stop the ball first.
        let settings = mobman::plant::RapierSettings {
            fixed_base: true,
            self_collision,
            joint_limits: false,
            ..Default::default()
        };
        let mut plant = common::rapier(
            &d,
            &model,
            &q0,
            &DVector::zeros(model.nu()),
            1e-3,
            &settings,
        );
        plant.set_torques(&vec![0.0; model.nu()]).expect("torques");
        let mut closest = f64::INFINITY;
        for _ in 0..500 {
            plant.step().expect("steps");
            let ball = plant.end_effector_position().expect("tool");
            closest = closest.min((ball - wheel).norm());
        }
        closest
    };
    let (off, on) = (closest(false), closest(true));
    eprintln!("closest approach: {off:.4} m without self-collision, {on:.4} m with");
    // Measured 0.232 and 0.241 m: without, the ball sinks 18 mm into the wheel's place; with,
    // the soft contact lets in 9 mm and stops it.
    assert!(
        off < 0.235,
        "without self-collision the ball passes into the wheel: {off}"
    );
    assert!(
        on > 0.238 && on - off > 5e-3,
        "with it the wheel stops the ball: {on}"
    );
    assert!(!mobman::plant::RapierSettings::default().self_collision);
}

/// The 2 kg test robot standing still for 0.5 s on `plant` (`urdf_text` written beside the
/// scenario): its platform's pitch at the end, rad.
fn standing_pitch(urdf_text: &str, plant: PlantKind) -> f64 {
    let dir = tempfile::tempdir().expect("temp dir");
    let urdf_path = dir.path().join("realistic_mm.urdf");
    std::fs::write(&urdf_path, urdf_text).expect("writes");
    let path = dir.path().join("stand.toml");
    std::fs::write(
        &path,
        format!(
            "name = \"stand\"\n[robot]\nurdf = \"{}\"\n[controller]\nkind = \"twist\"\n\
             [initial]\nbase = [0.0, 0.0, 0.0]\n[simulation]\nduration = 0.5\ncontrol_period = 0.001\nplant_step = 0.001\n",
            urdf_path.display()
        ),
    )
    .expect("writes");
    let o = Scenario::load(&path)
        .expect("loads")
        .run(plant, false)
        .expect("runs");
    let pitch = o.log.column("base_pitch").expect("base_pitch is logged");
    *pitch.last().expect("rows")
}

#[test]
fn check_says_when_a_caster_misses_the_ground_and_the_contact_plant_tilts_by_about_that() {
    // The TurtleBot-style test robot's box caster ends 0.49 mm above the wheels' ground plane.
    let text = std::fs::read_to_string(data("realistic_mm.urdf")).expect("reads");
    let description = Description::from_urdf_file(data("realistic_mm.urdf")).expect("loads");
    let report = check(&description);
    let [gap] = report.caster_gaps.as_slice() else {
        panic!("one caster gap: {:?}", report.caster_gaps)
    };
    assert_eq!(gap.caster, "caster_back_link");
    assert!((gap.gap - 4.9e-4).abs() < 1e-5, "{}", gap.gap);
    let predicted = gap.pitch.expect("a caster behind the axle");
    assert!(
        report
            .warnings
            .iter()
            .any(|w| w.contains("caster 'caster_back_link'") && w.contains("0.49 mm above")),
        "{:?}",
        report.warnings
    );
    // Rapier tips the platform back onto the caster: by about the predicted angle (a bit
    // less, the box resting on its rear edge), nose up (negative pitch).
    let tilted = standing_pitch(&text, PlantKind::Rapier);
    assert!(
        tilted < -0.7 * predicted && tilted > -1.05 * predicted,
        "Rapier pitch {tilted} rad against the predicted {predicted}"
    );
    // A caster 1 mm taller ends on the plane: no gap, and Rapier keeps the platform level.
    let touching = text.replace(
        "<box size=\"0.030 0.009 0.020\"/>",
        "<box size=\"0.030 0.0099 0.020\"/>",
    );
    assert_ne!(touching, text, "the caster's box is in the URDF");
    let dir = tempfile::tempdir().expect("temp dir");
    let level = dir.path().join("level.urdf");
    std::fs::write(&level, &touching).expect("writes");
    let report = check(&Description::from_urdf_file(&level).expect("loads"));
    assert!(report.caster_gaps.is_empty(), "{:?}", report.caster_gaps);
    let level_pitch = standing_pitch(&touching, PlantKind::Rapier);
    assert!(level_pitch.abs() < 0.1 * predicted, "{level_pitch} rad");
}
