//! Gearboxes (a scenario's `[actuators]`, issue 34 item 1, first part): a rotor's inertia
//! reflected through its gear, `N² J_rotor`, on the joint's coordinate of every plant and of the
//! controllers' nominal model, the summary recording what was used, and clear errors.

use mobman::drivetrain::GearRatioSource;
use mobman::log::Log;
use mobman::model::{crba, rnea, Data, FIRST_JOINT};
use mobman::plant::PlantKind;
use mobman::simulation::{Scenario, ScenarioFile};

/// The 1 kg test platform (`tests/data/tiny_platform.urdf`: 0.90 kg base, two 0.03 kg wheels of
/// radius 0.033 m and 1.6e-5 kg m² about their axles, two 0.002 kg casters) with `extra`
/// appended to its scenario.
fn tiny(extra: &str) -> Result<Scenario, String> {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = format!(
        "name = \"tiny_gear\"\n[robot]\nurdf = \"{root}/tests/data/tiny_platform.urdf\"\n\
         [controller]\nkind = \"twist\"\ntwist = [{{ t = 0.0, v = 0.0 }}]\n\
         [initial]\nbase = [0.0, 0.0, 0.0]\n[simulation]\nduration = 1.0\n\
         control_period = 0.001\nplant_step = 0.001\n{extra}"
    );
    let config = ScenarioFile::parse(&text).map_err(|e| e.to_string())?;
    Scenario::from_config(config, "tiny_gear.toml", std::path::Path::new(root))
        .map_err(|e| e.to_string())
}

const GEAR: &str = "[actuators.wheels]\ngear_ratio = 50.0\nrotor_inertia = 2.0e-7\n";

/// A log of both wheels' commands to replay: from each `(t, c)` on, `c` in the direction that
/// rolls each wheel forward.
fn wheel_log(scenario: &Scenario, steps: &[(f64, f64)]) -> Log {
    let wheels = &scenario.plant_model.wheels;
    let (right, left) = (wheels[0].forward_sign, wheels[1].forward_sign);
    Log {
        columns: vec![
            "t".into(),
            format!("tau_{}", wheels[0].name),
            format!("tau_{}", wheels[1].name),
        ],
        rows: steps
            .iter()
            .map(|&(t, c)| vec![t, c * right, c * left])
            .collect(),
    }
}

#[test]
fn the_reflected_inertia_is_on_the_mass_matrix_diagonal_and_in_rnea() {
    let plain = tiny("").expect("loads");
    let geared = tiny(GEAR).expect("loads");
    let (m0, m1) = (&plain.plant_model, &geared.plant_model);
    let q = &plain.q0;
    let (mut d0, mut d1) = (Data::new(m0), Data::new(m1));
    let (a, b) = (crba(m0, &mut d0, q).clone(), crba(m1, &mut d1, q).clone());
    for i in 0..m0.nv() {
        for j in 0..m0.nv() {
            let wheel = i == j && m0.wheels.iter().any(|w| w.coordinate == i);
            let expected = if wheel { 50.0 * 50.0 * 2.0e-7 } else { 0.0 };
            assert!(
                (b[(i, j)] - a[(i, j)] - expected).abs() < 1e-15,
                "M[{i}, {j}]"
            );
        }
    }
    // RNEA at zero rate and gravity-free acceleration a is M a: CRBA against RNEA, with the
    // armature in both.
    let acc = nalgebra::DVector::from_fn(m1.nv(), |i, _| 0.3 + 0.1 * i as f64);
    let zero = nalgebra::DVector::zeros(m1.nv());
    let mut no_gravity = m1.clone();
    no_gravity.gravity = nalgebra::Vector3::zeros();
    let mut d2 = Data::new(&no_gravity);
    let tau = rnea(&no_gravity, &mut d2, q, &zero, &acc).clone();
    let ma = &b * &acc;
    assert!((tau - ma).amax() < 1e-12);
    // The controller's nominal model carries it too, unless told not to.
    assert_eq!(geared.controller_model.armature, m1.armature);
    let blind = tiny(&format!(
        "[actuators]\nnominal_rotor_inertia = false\n{GEAR}"
    ))
    .unwrap();
    assert!(blind.controller_model.armature.iter().all(|a| *a == 0.0));
    assert_eq!(blind.plant_model.armature, m1.armature);
}

/// Equal constant torques τ on both wheels from rest: the platform accelerates straight at
/// `a = r τ / J` with `J = m r² / 2 + J_wheel + N² J_rotor` per wheel (the kinetic energy
/// `½ m v² + 2 · ½ (J_wheel + N² J_rotor) (v / r)²`), on every plant.
#[test]
fn every_plant_accelerates_through_the_reflected_inertia_as_the_closed_form_says() {
    let (r, m, j_wheel) = (0.033, 0.90 + 2.0 * 0.03 + 2.0 * 0.002, 1.6e-5);
    let tau = 2.0e-3;
    for (extra, reflected) in [("", 0.0), (GEAR, 50.0 * 50.0 * 2.0e-7)] {
        let scenario = tiny(extra).expect("loads");
        let j = m * r * r / 2.0 + j_wheel + reflected;
        let a = r * tau / j;
        let log = wheel_log(&scenario, &[(0.0, tau), (1.0, tau)]);
        for plant in PlantKind::ALL {
            let outcome = scenario
                .replay(&log, "constant torques", plant, 1.0)
                .expect("replays");
            assert_eq!(outcome.summary.failure, None, "{plant}");
            let t = outcome.log.column("t").expect("t");
            let x = outcome.log.column("base_x").expect("x");
            let (t, x) = (t[t.len() - 1], x[x.len() - 1]);
            let expected = 0.5 * a * t * t;
            assert!(
                (x - expected).abs() < 0.01 * expected,
                "{plant}, reflected {reflected}: x = {x} m at {t} s, closed form {expected} m"
            );
            if reflected > 0.0 {
                let recorded = &outcome.summary.actuators;
                assert_eq!(recorded.len(), 2, "both wheels recorded");
                assert!(
                    recorded
                        .iter()
                        .all(|g| g.from == "wheels"
                            && (g.reflected_inertia - reflected).abs() < 1e-18)
                );
            }
        }
    }
}

#[test]
fn a_bad_actuator_entry_is_named_with_what_to_write() {
    let message = |extra: &str| tiny(extra).err().unwrap_or_default();
    let typo = message("[actuators.wheel_left_jiont]\ngear_ratio = 10.0\n");
    assert!(typo.contains("did you mean 'wheel_left_joint'"), "{typo}");
    let zero = message("[actuators.wheels]\ngear_ratio = 0.0\n");
    assert!(
        zero.contains("gear_ratio = 0") && zero.contains("> 0"),
        "{zero}"
    );
    let negative = message("[actuators.wheels]\ngear_ratio = 5.0\nrotor_inertia = -1.0\n");
    assert!(negative.contains("rotor_inertia = -1"), "{negative}");
    let setting = message("[actuators]\nnominal_rotor_inertai = false\n");
    assert!(
        setting.contains("did you mean 'nominal_rotor_inertia'"),
        "{setting}"
    );
    let no_arm = message("[actuators.arm]\ngear_ratio = 5.0\n");
    assert!(no_arm.contains("no arm joint"), "{no_arm}");
    // A joint's own entry wins over its role's.
    let both = tiny(
        "[actuators.wheels]\ngear_ratio = 10.0\nrotor_inertia = 1.0e-6\n\
         [actuators.wheel_left_joint]\ngear_ratio = 20.0\nrotor_inertia = 1.0e-6\n",
    )
    .expect("loads");
    let m = &both.plant_model;
    let left = m
        .coordinate_names
        .iter()
        .position(|c| c == "wheel_left_joint")
        .unwrap();
    let right = m
        .coordinate_names
        .iter()
        .position(|c| c == "wheel_right_joint")
        .unwrap();
    assert!(left >= FIRST_JOINT && right >= FIRST_JOINT);
    assert!((m.armature[left] - 4.0e-4).abs() < 1e-15);
    assert!((m.armature[right] - 1.0e-4).abs() < 1e-15);
}

/// The published TurtleBot3 Burger through geared wheel motors
/// (`tests/published/scenarios/turtlebot3_burger_geared.toml`: 258.5:1, a rotor reflecting
/// 6.7e-4 kg m² per wheel, more than the robot's own 5.4e-4): its default twist drive ends alike
/// on the three plants. (MuJoCo with the same armature replays it to 0.13 mm; without it,
/// 366 mm away: docs/validation.md.)
#[test]
fn a_geared_published_robot_drives_alike_on_the_three_plants() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/published/scenarios/turtlebot3_burger_geared.toml"
    );
    let scenario = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    let ends: Vec<[f64; 3]> = PlantKind::ALL
        .iter()
        .map(|&plant| {
            let outcome = scenario.run(plant, false).expect("runs");
            assert_eq!(outcome.summary.failure, None, "{plant}");
            assert_eq!(outcome.summary.actuators.len(), 2, "{plant}");
            let last = |c: &str| {
                outcome
                    .log
                    .column(c)
                    .and_then(|v| v.last().copied())
                    .unwrap()
            };
            [last("base_x"), last("base_y"), last("base_yaw")]
        })
        .collect();
    for end in &ends[1..] {
        let d = (end[0] - ends[0][0]).hypot(end[1] - ends[0][1]);
        let heading = (end[2] - ends[0][2]).abs();
        assert!(d < 2e-3 && heading < 2e-3, "{end:?} against {:?}", ends[0]);
    }
}

/// An `[actuators]` entry without `gear_ratio` takes the joint's URDF `<transmission>`
/// (`<mechanicalReduction>`, ROS 1's spelling inside `<actuator>` or ROS 2's beside it), and
/// says so in the summary; without one it is an error that says what to give.
#[test]
fn a_gear_ratio_left_out_comes_from_the_urdf_transmission() {
    let root = env!("CARGO_MANIFEST_DIR");
    let urdf = std::fs::read_to_string(format!("{root}/tests/data/tiny_platform.urdf")).unwrap();
    let transmissions = r#"
  <transmission name="left_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wheel_left_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="left_motor"><mechanicalReduction>-75.0</mechanicalReduction></actuator>
  </transmission>
  <transmission name="right_transmission">
    <joint name="wheel_right_joint"/>
    <actuator name="right_motor"/>
    <mechanicalReduction>30.0</mechanicalReduction>
  </transmission>
</robot>"#;
    let text = urdf.replace("</robot>", transmissions);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tiny_transmissions.urdf");
    std::fs::write(&path, text).unwrap();
    let scenario = |extra: &str| {
        let text = format!(
            "name = \"tiny_transmission\"\n[robot]\nurdf = \"{}\"\n[controller]\nkind = \"twist\"\n\
             twist = [{{ t = 0.0, v = 0.0 }}]\n[initial]\nbase = [0.0, 0.0, 0.0]\n[simulation]\n\
             duration = 0.1\ncontrol_period = 0.001\nplant_step = 0.001\n{extra}",
            path.display()
        );
        let config = ScenarioFile::parse(&text).expect("parses");
        Scenario::from_config(config, "tiny_transmission.toml", dir.path())
            .map_err(|e| e.to_string())
    };
    let s = scenario("[actuators.wheels]\nrotor_inertia = 1.0e-7\n").expect("loads");
    let outcome = s.run(PlantKind::Analytic, false).expect("runs");
    let recorded = &outcome.summary.actuators;
    let of = |joint: &str| recorded.iter().find(|g| g.joint == joint).expect(joint);
    let (left, right) = (of("wheel_left_joint"), of("wheel_right_joint"));
    assert_eq!(left.actuator.gear_ratio, Some(75.0));
    assert_eq!(right.actuator.gear_ratio, Some(30.0));
    assert_eq!(left.gear_ratio_from, GearRatioSource::UrdfTransmission);
    assert!((left.reflected_inertia - 75.0 * 75.0 * 1.0e-7).abs() < 1e-15);
    // A gear ratio given wins; the plain robot, with no transmission, needs one.
    let given =
        scenario("[actuators.wheels]\ngear_ratio = 10.0\nrotor_inertia = 1.0e-7\n").unwrap();
    assert!(given
        .actuators
        .iter()
        .all(|g| g.gear_ratio_from == GearRatioSource::Scenario));
    let missing = tiny("[actuators.wheels]\nrotor_inertia = 1.0e-7\n")
        .err()
        .unwrap_or_default();
    assert!(
        missing.contains("no <transmission>") && missing.contains("give gear_ratio"),
        "{missing}"
    );
}

/// The step-response motor of the tiny platform's wheels: 50:1, a 2e-7 kg m² rotor, K_t = 0.01
/// N m/A, R = 16 Ω, a 3 V supply (no-load 6 rad/s at the wheel, 0.2 m/s), its current limit
/// above the stall current so that the supply alone bounds it.
const MOTOR: &str = "[actuators]\nsustained_saturation = inf\n[actuators.wheels]\n\
     gear_ratio = 50.0\nrotor_inertia = 2.0e-7\n[actuators.wheels.motor]\n\
     torque_constant = 0.01\nresistance = 16.0\nsupply_voltage = 0.5\ncurrent_limit = 10.0\n";

/// When the step response's voltage step comes, s.
const T0: f64 = 0.05;

/// A DC motor's step response against its closed form (issue 34, item 5): both wheels
/// commanded far past what the motor gives, so that each sits on its torque–speed line from
/// rest. With `J = m r²/2 + J_wheel + N² J_rotor` per wheel (the straight drive), the wheel
/// rate rises as `ω_nl (1 − e^(−t/τ_m))` to the no-load speed `ω_nl = V / (K N)` with the
/// mechanical time constant `τ_m = J R / (N K)²`, and the current falls as
/// `(V / R) e^(−t/τ_m)`: within 1 % of `ω_nl` and of the stall current on all three plants.
#[test]
fn a_dc_motor_step_response_follows_its_closed_form_on_every_plant() {
    let (r, m, j_wheel) = (0.033, 0.90 + 2.0 * 0.03 + 2.0 * 0.002, 1.6e-5);
    let (n, k, res, v) = (50.0, 0.01, 16.0, 0.5);
    let j = m * r * r / 2.0 + j_wheel + n * n * 2.0e-7;
    let (no_load, tau_m, stall) = (v / (k * n), j * res / (n * k * n * k), v / res);
    // The closed form rolls without slipping: the slip plant's tyre is made stiff (1000 times
    // its load per unit slip; the default 10 lags by its deflection F / k, 4.8 % of the travel
    // at any voltage on this light robot).
    let scenario = tiny(&format!("{MOTOR}[slip]\nload_stiffness = 1000.0\n")).expect("loads");
    let closed_form = |t: f64| {
        let decay = (-t / tau_m).exp();
        (no_load * (1.0 - decay), stall * decay)
    };
    for (plant, outcome) in step_responses(&scenario, closed_form, (no_load, stall)) {
        let saturation = &outcome.summary.saturation;
        assert_eq!(saturation.len(), 2, "{plant}");
        assert!(
            saturation
                .iter()
                .all(|s| s.voltage > 0.29 && s.current == 0.0),
            "{plant}"
        );
    }
}

/// Each plant's replay of a voltage step on both wheels at `T0` (at rest before it, the
/// contact plant's robot settled on its contacts), checked against `closed_form`: the left
/// wheel's forward rate and current `t` s after the step, within 1 % of `scale` (the no-load
/// speed, the stall current). Returns the runs.
fn step_responses(
    scenario: &Scenario,
    closed_form: impl Fn(f64) -> (f64, f64),
    (no_load, stall): (f64, f64),
) -> Vec<(PlantKind, mobman::simulation::RunOutcome)> {
    let wheel = &scenario.plant_model.wheels[1];
    let (name, left) = (&wheel.name, wheel.forward_sign);
    let log = wheel_log(scenario, &[(0.0, 0.0), (T0, 1.0), (1.0, 1.0)]);
    PlantKind::ALL
        .into_iter()
        .map(|plant| {
            let outcome = scenario
                .replay(&log, "a voltage step", plant, T0 + 0.3)
                .expect("replays");
            assert_eq!(outcome.summary.failure, None, "{plant}");
            let col = |c: &str| outcome.log.column(c).unwrap_or_else(|| panic!("{c}"));
            let (t, rate, current) = (
                col("t"),
                col(&format!("{name}_rate")),
                col(&format!("current_{name}")),
            );
            let (mut speed_error, mut current_error) = (0.0_f64, 0.0_f64);
            for i in 0..t.len() {
                if t[i] < T0 - 1e-9 {
                    assert_eq!(current[i], 0.0, "{plant}: no current before the step");
                    continue;
                }
                let (omega, amps) = closed_form(t[i] - T0);
                speed_error = speed_error.max((left * rate[i] - omega).abs());
                current_error = current_error.max((left * current[i] - amps).abs());
            }
            println!(
                "{plant}: speed error {:.3} % of no-load, current {:.3} % of stall",
                100.0 * speed_error / no_load,
                100.0 * current_error / stall
            );
            assert!(speed_error < 0.01 * no_load, "{plant}: {speed_error} rad/s");
            assert!(current_error < 0.01 * stall, "{plant}: {current_error} A");
            (plant, outcome)
        })
        .collect()
}

/// The published TurtleBot3 Burger as ros2_control drives it (issue 34's done-when): the twist
/// controller writes wheel rates into velocity interfaces, and the drivers of its XL430 motors
/// (data sheet numbers, `tests/published/scenarios/turtlebot3_burger_motors.toml`) make the
/// torques. Its drive, turn and stop from 0.15 m/s, with the twist ramp derived from the
/// drivetrain: the caster never lifts on any plant, the robot ends at rest, and the three
/// plants agree within 1 cm and 5 mrad all along.
#[test]
fn velocity_controlled_motors_stop_the_published_burger_without_lifting_its_caster() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/published/scenarios/turtlebot3_burger_motors.toml"
    );
    let scenario = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    let runs: Vec<(PlantKind, mobman::simulation::RunOutcome)> = PlantKind::ALL
        .iter()
        .map(|&plant| (plant, scenario.run(plant, false).expect("runs")))
        .collect();
    for (plant, outcome) in &runs {
        assert_eq!(outcome.summary.failure, None, "{plant}");
        let log = &outcome.log;
        let t = log.column("t").unwrap();
        let settle = if *plant == PlantKind::Rapier {
            0.05
        } else {
            0.0
        };
        for support in log
            .columns
            .iter()
            .filter(|c| c.starts_with("support_load_"))
        {
            let loads = log.column(support).unwrap();
            let least = (0..t.len())
                .filter(|&i| t[i] >= settle)
                .map(|i| loads[i])
                .fold(f64::INFINITY, f64::min);
            assert!(least > 0.0, "{plant}: {support} down to {least} N");
        }
        // Velocity commands in rad/s, the applied torques in N m, the motors within limits.
        let wheel = &scenario.plant_model.wheels[0].name;
        assert!(log.column(&format!("command_{wheel}")).is_some());
        assert!(outcome.summary.saturation.iter().all(|s| s.longest < 0.5));
        let speed = log.column("twist_v").unwrap();
        assert!(speed.last().unwrap().abs() < 2e-3, "{plant}: still moving");
    }
    let (_, reference) = &runs[0];
    let column = |o: &mobman::simulation::RunOutcome, c: &str| o.log.column(c).unwrap();
    for (plant, outcome) in &runs[1..] {
        let (x0, y0, yaw0) = (
            column(reference, "base_x"),
            column(reference, "base_y"),
            column(reference, "base_yaw"),
        );
        let (x, y, yaw) = (
            column(outcome, "base_x"),
            column(outcome, "base_y"),
            column(outcome, "base_yaw"),
        );
        let (mut distance, mut heading) = (0.0_f64, 0.0_f64);
        for i in 0..x.len().min(x0.len()) {
            distance = distance.max((x[i] - x0[i]).hypot(y[i] - y0[i]));
            heading = heading.max((yaw[i] - yaw0[i]).abs());
        }
        println!(
            "{plant} against analytic: {:.2} mm, {:.3} mrad",
            distance * 1e3,
            heading * 1e3
        );
        assert!(distance < 0.01 && heading < 5e-3, "{plant}");
    }
}

/// A motor that cannot give what the controller asks (issue 34, item 3): both wheels commanded
/// past the motor, on the tiny platform. The saturation is logged per joint (`saturation_`
/// bits, 2: the voltage), counted in the summary, and once it lasts longer than
/// `sustained_saturation` it is a model violation: the run stops, typed, unless
/// `on_model_violation = "warn"`, which records it once per joint and runs on.
#[test]
fn a_sustained_saturation_is_a_typed_model_violation() {
    let motor = MOTOR.replace("sustained_saturation = inf", "sustained_saturation = 0.1");
    let run = |warn: bool| {
        let mut scenario = tiny(&motor).expect("loads");
        if warn {
            scenario.config.simulation.on_model_violation =
                mobman::simulation::OnModelViolation::Warn;
        }
        let log = wheel_log(&scenario, &[(0.0, 1.0), (1.0, 1.0)]);
        (
            scenario
                .replay(&log, "past the motor", PlantKind::Analytic, 0.3)
                .expect("replays"),
            scenario.plant_model.wheels[1].name.clone(),
        )
    };
    let (stopped, wheel) = run(false);
    let failure = stopped.summary.failure.clone().expect("stopped");
    assert_eq!(failure.kind(), mobman::simulation::FailureKind::Saturated);
    assert!(failure.is_model_violation());
    let message = failure.to_string();
    assert!(
        message.contains("voltage limit") && message.contains("sustained_saturation"),
        "{message}"
    );
    assert!((failure.time() - 0.1).abs() < 2e-3, "{}", failure.time());
    let bits = stopped.log.column(&format!("saturation_{wheel}")).unwrap();
    assert!(bits.iter().all(|b| *b == 2.0));
    let (warned, _) = run(true);
    assert_eq!(warned.summary.failure, None);
    let saturated: Vec<_> = warned
        .summary
        .model_violations
        .iter()
        .filter(|v| v.kind() == mobman::simulation::FailureKind::Saturated)
        .collect();
    assert_eq!(saturated.len(), 2, "once per wheel: {saturated:?}");
    let counted = &warned.summary.saturation;
    assert!(counted
        .iter()
        .all(|s| (s.voltage - 0.301).abs() < 2e-3 && s.first == Some(0.0)));
}

/// A controller whose commands a drivetrain does not take is refused before the first step,
/// and a bad motor entry is named with what to write.
#[test]
fn a_mismatched_interface_and_a_bad_motor_are_refused_clearly() {
    let velocity = format!("{MOTOR}interface = \"velocity\"\n")
        .replace("[actuators.wheels.motor]\n", "")
        .replace("torque_constant", "# torque_constant")
        .replace("resistance", "# resistance")
        .replace("supply_voltage", "# supply_voltage")
        .replace("current_limit", "# current_limit");
    let scenario = tiny(&velocity).expect("loads");
    let outcome = scenario.run(PlantKind::Analytic, false).expect("runs");
    let failure = outcome.summary.failure.expect("refused");
    assert_eq!(failure.kind(), mobman::simulation::FailureKind::Setup);
    assert!(failure.to_string().contains("wheel_interface"), "{failure}");
    assert_eq!(failure.time(), 0.0);
    let message = |extra: &str| tiny(extra).err().unwrap_or_default();
    let no_resistance = message(
        "[actuators.wheels]\ngear_ratio = 10.0\n[actuators.wheels.motor]\n\
         torque_constant = 0.01\nresistance = 0.0\nsupply_voltage = 12.0\n",
    );
    assert!(
        no_resistance.contains("[actuators.wheels.motor] resistance = 0"),
        "{no_resistance}"
    );
    let no_ratio = message(
        "[actuators.wheels.motor]\ntorque_constant = 0.01\nresistance = 1.0\n\
         supply_voltage = 12.0\n",
    );
    assert!(no_ratio.contains("give gear_ratio"), "{no_ratio}");
    let efficiency = message("[actuators.wheels]\nefficiency = 1.5\n");
    assert!(efficiency.contains("efficiency = 1.5"), "{efficiency}");
    let rate = message(
        "[actuators.wheels]\ninterface = \"velocity\"\n[actuators.wheels.driver]\nrate = 300.0\n",
    );
    assert!(rate.contains("not a whole number"), "{rate}");
}

/// `mobman dynamics --scenario` gives the plant's model with its actuators (issue 34, item 5):
/// the published Burger through its 258.5:1 gears has `N² J_rotor` more on each wheel's
/// diagonal of the mass matrix and of the reduced one than the same robot without, and nothing
/// else changes.
#[test]
fn mobman_dynamics_of_a_geared_scenario_carries_the_reflected_inertia() {
    let root = env!("CARGO_MANIFEST_DIR");
    let dynamics = |name: &str| -> serde_json::Value {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_mobman"))
            .args(["dynamics", "--scenario"])
            .arg(format!("{root}/tests/published/scenarios/{name}.toml"))
            .output()
            .expect("runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).expect("JSON")
    };
    let (plain, geared) = (
        dynamics("turtlebot3_burger_drive"),
        dynamics("turtlebot3_burger_geared"),
    );
    let reflected = 258.5 * 258.5 * 1.0e-8;
    let names: Vec<String> = serde_json::from_value(plain["coordinates"].clone()).unwrap();
    for key in ["mass_matrix", "reduced_mass_matrix"] {
        let (a, b) = (&plain[key], &geared[key]);
        let labels: Vec<String> = if key == "mass_matrix" {
            names.clone()
        } else {
            serde_json::from_value(plain["reduced_coordinates"].clone()).unwrap()
        };
        for (i, row) in labels.iter().enumerate() {
            for j in 0..labels.len() {
                let d = b[i][j].as_f64().unwrap() - a[i][j].as_f64().unwrap();
                let expected = if i == j && row.contains("wheel") {
                    reflected
                } else {
                    0.0
                };
                assert!((d - expected).abs() < 1e-12, "{key}[{row}, {j}]: {d}");
            }
        }
    }
    let armature: Vec<f64> = serde_json::from_value(geared["armature"].clone()).unwrap();
    assert_eq!(armature.iter().filter(|a| **a > 0.0).count(), 2);
}

/// Where the winding's inductance matters at the step (`L / R = 10 ms`, ten plant steps), the
/// step response is second order: `J L s² + J R s + η N² K_t² = 0` with the motor at rest and
/// no current, `ω = ω_nl (1 + (s₂ e^(s₁ t) − s₁ e^(s₂ t)) / (s₁ − s₂))` and
/// `i = (J ω_nl / (η N K_t)) s₁ s₂ (e^(s₁ t) − e^(s₂ t)) / (s₁ − s₂)`: within 1 % of the
/// no-load speed and of the stall current on the three plants (at a 0.5 ms step).
#[test]
fn an_inductive_motor_step_response_follows_its_second_order_closed_form() {
    let (r, m, j_wheel) = (0.033, 0.90 + 2.0 * 0.03 + 2.0 * 0.002, 1.6e-5);
    let (n, k, res, v, l): (f64, f64, f64, f64, f64) = (50.0, 0.01, 16.0, 0.5, 0.16);
    let j = m * r * r / 2.0 + j_wheel + n * n * 2.0e-7;
    let no_load = v / (k * n);
    let (a, b, c) = (j * l, j * res, n * k * n * k);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let (s1, s2) = ((-b + disc) / (2.0 * a), (-b - disc) / (2.0 * a));
    let motor = MOTOR.replace(
        "current_limit = 10.0\n",
        "current_limit = 10.0\ninductance = 0.16\n",
    );
    let mut scenario = tiny(&format!("{motor}[slip]\nload_stiffness = 1000.0\n")).expect("loads");
    scenario.set_plant_step(5e-4).expect("a 0.5 ms step");
    let closed_form = |t: f64| {
        let (e1, e2) = ((s1 * t).exp(), (s2 * t).exp());
        (
            no_load * (1.0 + (s2 * e1 - s1 * e2) / (s1 - s2)),
            j * no_load / (n * k) * s1 * s2 * (e1 - e2) / (s1 - s2),
        )
    };
    step_responses(&scenario, closed_form, (no_load, v / res));
}

/// A run whose wheels took velocity commands replays those commands (`command_<joint>`)
/// through the same drivetrain: on the same plant the replay is the run, bit for bit; on the
/// others it ends where their own closed loops do, within a millimetre.
#[test]
fn a_velocity_commanded_run_replays_its_commands_through_the_drivetrain() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/published/scenarios/turtlebot3_burger_motors.toml"
    );
    let scenario = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    let run = scenario.run(PlantKind::Analytic, false).expect("runs");
    let again = scenario
        .replay(&run.log, "the run", PlantKind::Analytic, 3.5)
        .expect("replays");
    assert_eq!(again.summary.failure, None);
    for c in ["base_x", "base_yaw"] {
        assert_eq!(run.log.column(c), again.log.column(c), "{c}");
    }
    for plant in [PlantKind::Slip, PlantKind::Rapier] {
        let replayed = scenario
            .replay(&run.log, "the run", plant, 3.5)
            .expect("replays");
        assert_eq!(replayed.summary.failure, None, "{plant}");
        let end = |o: &mobman::simulation::RunOutcome, c: &str| {
            o.log.column(c).and_then(|v| v.last().copied()).unwrap()
        };
        let d = (end(&replayed, "base_x") - end(&run, "base_x"))
            .hypot(end(&replayed, "base_y") - end(&run, "base_y"));
        assert!(d < 1e-3, "{plant}: {d} m");
    }
}
