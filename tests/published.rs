//! The corpus of published robots (`tests/published/`, issue 32 item 8): six robots of five
//! makers, from 1 kg to 87 kg, as their makers published them (plain URDF and xacro, meshes,
//! prismatic joints, joint `<dynamics>`, missing effort limits). Each loads with only what its
//! own file makes necessary, `check` names its problems, and a drive (and, with an arm, a
//! reach) runs on the three plants, which agree or say, typed, why not. docs/robots.md has the
//! table these tests assert.

mod common;

use mobman::description::{Description, RoleOverrides};
use mobman::plant::PlantKind;
use mobman::simulation::{FailureKind, RunOutcome, Scenario};

/// One robot of the corpus and what is known of it.
struct Published {
    /// Its folder's name in tests/published/ and the file to load, inside it.
    name: &'static str,
    file: &'static str,
    /// The sidecar-free roles its file makes necessary (`repair_inertia` for zero inertias).
    roles: &'static str,
    mass: f64,
    wheel_radius: f64,
    casters: &'static [&'static str],
    /// What `check` must say of it (each a piece of one warning).
    warnings: &'static [&'static str],
    /// The drive: the three plants agree, or this plant stops with this failure.
    drive_stops: Option<(PlantKind, FailureKind)>,
    /// Whether it has an arm, and so a reach scenario.
    reach: bool,
}

const CORPUS: [Published; 6] = [
    Published {
        name: "stretch_re2",
        file: "RE2V0/stretch_description_RE2V0_tool_stretch_gripper.urdf",
        roles: "repair_inertia = true",
        mass: 24.318,
        wheel_radius: 0.0508,
        casters: &["caster_link"],
        warnings: &[
            "the platform's collision (base_link) reaches the wheels' ground plane",
            "joint joint_right_wheel: damping 21.75",
            "no <limit effort> (unlimited torque in every plant): joint_right_wheel",
            "link 'caster_link': its inertia",
        ],
        drive_stops: None,
        reach: true,
    },
    Published {
        name: "turtlebot3_burger",
        file: "turtlebot3_description/urdf/turtlebot3_burger.urdf",
        roles: "",
        mass: 1.0017,
        wheel_radius: 0.033,
        casters: &["${namespace}caster_back_link"],
        warnings: &[
            "caster '${namespace}caster_back_link': its lowest point is 0.49 mm above",
            "no <limit effort>",
        ],
        drive_stops: None,
        reach: false,
    },
    Published {
        name: "turtlebot3_manipulation",
        file: "turtlebot3_manipulation_description/urdf/turtlebot3_manipulation.urdf.xacro",
        roles: "",
        mass: 2.148,
        wheel_radius: 0.033,
        casters: &["caster_back_right_link", "caster_back_left_link"],
        warnings: &[
            "caster 'caster_back_right_link': its lowest point is 0.49 mm above",
            "no <limit effort> (unlimited torque in every plant): wheel_left_joint",
        ],
        drive_stops: None,
        reach: true,
    },
    Published {
        name: "kobuki",
        file: "kobuki_description/urdf/kobuki_standalone.urdf.xacro",
        roles: "",
        mass: 2.4413,
        wheel_radius: 0.035,
        casters: &["caster_front_link"],
        warnings: &[
            "'caster_back_link' is 2.00 mm above the wheels' ground plane",
            "link 'wheel_left_link': its inertia",
            "no <limit effort>",
        ],
        drive_stops: None,
        reach: false,
    },
    Published {
        name: "pioneer3dx",
        file: "p2os_urdf/defs/pioneer3dx.xacro",
        roles: "",
        mass: 21.2402,
        wheel_radius: 0.09,
        casters: &["center_wheel"],
        warnings: &[
            "caster 'center_wheel': its lowest point is 0.50 mm above",
            "link 'center_wheel': its inertia",
        ],
        // On the Rapier plant the robot drops 0.5 mm onto its caster and hops on its wheels
        // for 18 ms as it lands (42–62 ms), before it has settled: no lift-off (monitor.rs).
        drive_stops: None,
        reach: false,
    },
    Published {
        name: "mir100",
        file: "mir_description/urdf/mir.urdf.xacro",
        roles: "",
        mass: 86.639,
        wheel_radius: 0.0625,
        casters: &[
            "fl_caster_wheel_link",
            "fr_caster_wheel_link",
            "bl_caster_wheel_link",
            "br_caster_wheel_link",
        ],
        warnings: &[],
        drive_stops: None,
        reach: false,
    },
];

fn path(robot: &Published) -> String {
    format!(
        "{}/tests/published/{}/{}",
        env!("CARGO_MANIFEST_DIR"),
        robot.name,
        robot.file
    )
}

/// Whether the robot can be read here: a `.xacro` needs the xacro tool (CI installs it and
/// sets `MOBMAN_REQUIRE_XACRO`; elsewhere those robots are skipped, and said so).
fn readable(robot: &Published) -> bool {
    if !robot.file.ends_with(".xacro") || mobman::description::xacro::installed() {
        return true;
    }
    assert!(
        std::env::var_os("MOBMAN_REQUIRE_XACRO").is_none(),
        "xacro is not installed, and MOBMAN_REQUIRE_XACRO asks for {}: pip install xacro",
        robot.name
    );
    eprintln!(
        "skipping {}: xacro is not installed (pip install xacro)",
        robot.name
    );
    false
}

fn overrides(robot: &Published) -> RoleOverrides {
    let table: mobman::description::RoleTable = toml::from_str(robot.roles).expect("a role table");
    table.overrides(&mobman::description::RoleOrigin::Caller(
        "tests/published.rs".into(),
    ))
}

#[test]
fn every_published_robot_loads_as_published_and_check_names_its_problems() {
    for robot in CORPUS.iter().filter(|r| readable(r)) {
        let d = Description::from_urdf_file_with(path(robot), &overrides(robot))
            .unwrap_or_else(|e| panic!("{}: {e}", robot.name));
        let model = mobman::model::Model::new(&d);
        assert!(
            (model.total_mass() - robot.mass).abs() < 1e-3,
            "{}: {} kg",
            robot.name,
            model.total_mass()
        );
        let radius = d.roles.right_wheel.radius;
        assert!(
            (radius - robot.wheel_radius).abs() < 1e-3,
            "{}: wheel radius {radius} m, published {}",
            robot.name,
            robot.wheel_radius
        );
        let casters: Vec<&str> = d
            .roles
            .casters
            .iter()
            .map(|&l| d.links[l].name.as_str())
            .collect();
        assert_eq!(casters, robot.casters, "{}", robot.name);
        let report = mobman::check::check(&d);
        // The supports carry the weight at rest, and nothing but the wheels and casters does.
        let total: f64 = report.loads.iter().map(|(_, f)| f).sum();
        assert!(
            (total - robot.mass * 9.81).abs() < 1e-3 * total,
            "{}: loads {:?}",
            robot.name,
            report.loads
        );
        assert_eq!(
            report.loads.len(),
            2 + robot.casters.len(),
            "{}",
            robot.name
        );
        for expected in robot.warnings {
            assert!(
                report.warnings.iter().any(|w| w.contains(expected)),
                "{}: check does not say '{expected}':\n{}",
                robot.name,
                report.warnings.join("\n")
            );
        }
    }
}

/// The robot's drive (0.15 m/s, a turn at 0.5 rad/s, a stop) or reach (task space,
/// `limit_margin = 0.1`) in tests/published/scenarios/, which anyone can run with
/// `mobman run FILE --plant analytic,slip,rapier`.
fn scenario(robot: &Published, what: &str) -> Scenario {
    let file = format!(
        "{}/tests/published/scenarios/{}_{what}.toml",
        env!("CARGO_MANIFEST_DIR"),
        robot.name
    );
    Scenario::load(&file).unwrap_or_else(|e| panic!("{}: {e}", robot.name))
}

fn last(outcome: &RunOutcome, column: &str) -> f64 {
    outcome
        .log
        .column(column)
        .and_then(|c| c.last().copied())
        .unwrap_or_else(|| panic!("no {column}"))
}

#[test]
fn every_published_robot_drives_on_the_three_plants_alike_or_says_why_not() {
    for robot in CORPUS.iter().filter(|r| readable(r)) {
        let s = scenario(robot, "drive");
        let runs: Vec<(PlantKind, RunOutcome)> = PlantKind::ALL
            .iter()
            .map(|&kind| (kind, s.run(kind, false).expect("runs")))
            .collect();
        let mut finished = Vec::new();
        for (kind, outcome) in &runs {
            match (&outcome.summary.failure, robot.drive_stops) {
                (None, stops) => {
                    assert!(
                        stops.is_none_or(|(k, _)| k != *kind),
                        "{}: {kind} ran",
                        robot.name
                    );
                    finished.push((kind, outcome));
                }
                (Some(failure), Some((k, expected))) if k == *kind => {
                    assert_eq!(failure.kind(), expected, "{}: {failure}", robot.name);
                }
                (Some(failure), _) => panic!("{} on {kind}: {failure}", robot.name),
            }
        }
        // Light wheels or heavy, at most two RK4 substeps a step on the slip plant (its carcass
        // damper implicit where the wheels are light: the Stretch's needed 13 explicitly).
        let slip = &runs[1].1;
        assert!(last(slip, "slip_substeps") <= 2.0, "{}", robot.name);
        let (_, reference) = finished[0];
        assert!(last(reference, "base_x") > 0.2, "{} drives", robot.name);
        for (kind, outcome) in &finished[1..] {
            let d = (last(outcome, "base_x") - last(reference, "base_x"))
                .hypot(last(outcome, "base_y") - last(reference, "base_y"));
            let heading = (last(outcome, "base_yaw") - last(reference, "base_yaw")).abs();
            assert!(
                d < 0.02 && heading < 0.01,
                "{} on {kind}: {d} m and {heading} rad from the analytic plant",
                robot.name
            );
        }
    }
}

#[test]
fn the_published_mobile_manipulators_reach_on_the_three_plants_within_their_limits() {
    for robot in CORPUS.iter().filter(|r| r.reach && readable(r)) {
        let s = scenario(robot, "reach");
        let model = &s.plant_model;
        let mut ends = Vec::new();
        for kind in PlantKind::ALL {
            let outcome = s.run(kind, false).expect("runs");
            assert!(
                outcome.summary.failure.is_none(),
                "{} on {kind}: {:?}",
                robot.name,
                outcome.summary.failure
            );
            // No joint past its limit at any step.
            for c in mobman::model::FIRST_JOINT..model.nv() {
                let (lower, upper) = model.position_limits[c];
                let name = &model.coordinate_names[c];
                let column = outcome.log.column(name).expect("joint column");
                assert!(
                    column
                        .iter()
                        .all(|q| *q >= lower - 1e-3 && *q <= upper + 1e-3),
                    "{} on {kind}: {name} leaves [{lower}, {upper}]",
                    robot.name
                );
            }
            assert!(outcome.summary.rms_error < 3e-3, "{} on {kind}", robot.name);
            ends.push([
                last(&outcome, "ee_x"),
                last(&outcome, "ee_y"),
                last(&outcome, "ee_z"),
            ]);
        }
        for end in &ends[1..] {
            let gap = (0..3)
                .map(|i| (end[i] - ends[0][i]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(
                gap < 3e-3,
                "{}: the end effectors end {gap} m apart",
                robot.name
            );
        }
    }
}

/// Final heading of a run, rad.
fn final_heading(outcome: &RunOutcome) -> f64 {
    last(outcome, "base_yaw")
}

/// The published TurtleBot3 Burger rests tilted on its caster (0.49 mm above the wheels' plane,
/// a pitch of 5.1 mrad on the contact plants) and its URDF tilts both wheel axles by 0.8 mrad
/// (`rpy="-1.57 0 0"`). Its analytic run's torques of a drive, a turn and a stop, replayed open
/// loop for 8 s, end the turn short of the no-slip heading by 4.94 mrad in MuJoCo 4.2 and 4.48 in
/// Drake 1.51 (docs/validation.md, `scripts/yardstick.sh ENGINE --replay`); the Rapier plant
/// must land within 1.5 mrad of both, at one and four solver substeps. It used to end 9.7 mrad
/// short (26.5 at four substeps): Rapier's warm start kept an internal lateral squeeze of the
/// two wheels (0.48 N at rest) that the tilted axles turn into a yaw couple; the plant now
/// splits the wheels' lateral friction by load after each step (`wheel_lateral_split`).
#[test]
fn the_tilted_burger_turns_open_loop_as_the_other_engines_do() {
    const MUJOCO: f64 = -4.94e-3;
    const DRAKE: f64 = -4.48e-3;
    let file = format!(
        "{}/tests/published/scenarios/turtlebot3_burger_turn.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut s = Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let recorded = s.run(PlantKind::Analytic, false).expect("analytic").log;
    let no_slip = recorded.column("base_yaw").and_then(|c| c.last().copied());
    let no_slip = no_slip.expect("heading column");
    assert!((no_slip - 1.5).abs() < 1e-4, "no-slip heading {no_slip}");
    let replay = |s: &Scenario| {
        let outcome = s
            .replay(&recorded, "analytic", PlantKind::Rapier, 8.0)
            .expect("replay");
        assert_eq!(outcome.summary.failure, None);
        final_heading(&outcome) - no_slip
    };
    for substeps in [1, 4] {
        s.config.plants.rapier.solver_substeps = substeps;
        let gap = replay(&s);
        assert!(
            (gap - MUJOCO).abs() < 1.5e-3 && (gap - DRAKE).abs() < 1.5e-3,
            "{substeps} substeps: {:.2} mrad short, MuJoCo {:.2}, Drake {:.2}",
            -1e3 * gap,
            -1e3 * MUJOCO,
            -1e3 * DRAKE
        );
    }
    // The squeeze as Rapier's solver leaves it: the same torques end far from both.
    s.config.plants.rapier.solver_substeps = 1;
    s.config.plants.rapier.wheel_lateral_split = mobman::plant::LateralSplit::Solver;
    let gap = replay(&s);
    assert!(
        gap < MUJOCO - 3e-3,
        "with the squeeze: {:.2} mrad",
        -1e3 * gap
    );
}

/// At rest with no torque, the tilted Burger stays put on the Rapier plant: no yaw from the
/// wheels' lateral squeeze (2 mrad in 8 s, and growing, as Rapier's solver left it).
#[test]
fn the_tilted_burger_at_rest_does_not_turn_on_the_spot() {
    let file = format!(
        "{}/tests/published/scenarios/turtlebot3_burger_turn.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut s = Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let mut recorded = s.run(PlantKind::Analytic, false).expect("analytic").log;
    let torques: Vec<usize> = (0..recorded.columns.len())
        .filter(|&i| recorded.columns[i].starts_with("tau_"))
        .collect();
    assert_eq!(torques.len(), 2, "the two wheels' torque columns");
    for row in &mut recorded.rows {
        for &i in &torques {
            row[i] = 0.0;
        }
    }
    let mut yaw_at_rest = |split| {
        s.config.plants.rapier.wheel_lateral_split = split;
        let outcome = s
            .replay(&recorded, "zero torques", PlantKind::Rapier, 4.0)
            .expect("replay");
        final_heading(&outcome).abs()
    };
    let relaxed = yaw_at_rest(mobman::plant::LateralSplit::Load);
    let kept = yaw_at_rest(mobman::plant::LateralSplit::Solver);
    assert!(relaxed < 5e-5, "turned {relaxed} rad at rest");
    assert!(kept > 3e-4, "the squeeze kept turns it ({kept} rad)");
}
