//! What a controller reads (a scenario's `[sensors]`, issue 34 item 4): encoders in whole
//! counts, wheel odometry that equals the truth where nothing slides and drifts by the slip
//! where the wheels slide, a seeded IMU, and the truth logged beside.

use mobman::plant::PlantKind;
use mobman::simulation::{RunOutcome, Scenario, ScenarioFile};

/// The 1 kg test platform (`tests/data/tiny_platform.urdf`) on a twist script, with `extra`
/// appended to its scenario.
fn tiny(twist: &str, extra: &str) -> Scenario {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = format!(
        "name = \"tiny_sensors\"\n[robot]\nurdf = \"{root}/tests/data/tiny_platform.urdf\"\n\
         [controller]\nkind = \"twist\"\ntwist = {twist}\n\
         [initial]\nbase = [0.0, 0.0, 0.0]\n[simulation]\nduration = 3.0\n\
         control_period = 0.001\nplant_step = 0.001\n{extra}"
    );
    let config = ScenarioFile::parse(&text).unwrap_or_else(|e| panic!("{e}"));
    Scenario::from_config(config, "tiny_sensors.toml", std::path::Path::new(root))
        .unwrap_or_else(|e| panic!("{e}"))
}

const DRIVE_AND_TURN: &str =
    "[{ t = 0.0, v = 0.15 }, { t = 1.0, v = 0.15, omega = 1.0 }, { t = 2.0, v = 0.0 }]";

fn column(outcome: &RunOutcome, name: &str) -> Vec<f64> {
    outcome
        .log
        .column(name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// On the analytic plant (rolling without slipping), odometry from 4096-count wheel encoders
/// keeps the true heading within the two encoders' quantization through a drive and a turn (the
/// heading telescopes over the counts: `(|K_θr| + |K_θl|) Δ`), and the position within that
/// heading error over the path plus a count's roll; the encoders read whole counts below the
/// truth.
#[test]
fn odometry_equals_the_true_pose_where_nothing_slides_within_the_quantization() {
    let scenario = tiny(
        DRIVE_AND_TURN,
        "[sensors]\ncontroller_reads = \"true\"\nencoders = { wheels = 4096 }\n",
    );
    let outcome = scenario.run(PlantKind::Analytic, false).expect("runs");
    assert_eq!(outcome.summary.failure, None);
    let model = &scenario.plant_model;
    let quantum = std::f64::consts::TAU / 4096.0;
    let k = &model.base_from_wheels;
    let heading_bound = (k[(2, 0)].abs() + k[(2, 1)].abs()) * quantum;
    let radius = model.wheels[0].radius;
    let (x, y, yaw) = (
        column(&outcome, "base_x"),
        column(&outcome, "base_y"),
        column(&outcome, "base_yaw"),
    );
    let (sx, sy, syaw) = (
        column(&outcome, "sensed_base_x"),
        column(&outcome, "sensed_base_y"),
        column(&outcome, "sensed_base_yaw"),
    );
    let wheel = &model.wheels[0].name;
    let (angle, counted) = (
        column(&outcome, wheel),
        column(&outcome, &format!("sensed_{wheel}")),
    );
    let mut path = 0.0;
    let (mut heading, mut position) = (0.0_f64, 0.0_f64);
    for i in 0..x.len() {
        if i > 0 {
            path += (x[i] - x[i - 1]).hypot(y[i] - y[i - 1]);
        }
        heading = heading.max((syaw[i] - yaw[i]).abs());
        position = position.max((sx[i] - x[i]).hypot(sy[i] - y[i]));
        let below = angle[i] - counted[i];
        assert!((0.0..quantum).contains(&below), "{below} rad below at {i}");
        let counts = counted[i] / quantum;
        assert!((counts - counts.round()).abs() < 1e-6, "whole counts");
    }
    println!(
        "odometry: heading {:.3e} rad (bound {heading_bound:.3e}), position {:.3e} m over \
         {path:.3} m",
        heading, position
    );
    assert!(heading <= heading_bound * (1.0 + 1e-9), "heading {heading}");
    assert!(
        position <= path * heading_bound + radius * quantum,
        "position {position}"
    );
    // And with exact encoders it is the truth to rounding (the exact twist integration).
    let exact = tiny(DRIVE_AND_TURN, "[sensors]\ncontroller_reads = \"true\"\n");
    let outcome = exact.run(PlantKind::Analytic, false).expect("runs");
    let (x, sx) = (
        column(&outcome, "base_x"),
        column(&outcome, "sensed_base_x"),
    );
    let (yaw, syaw) = (
        column(&outcome, "base_yaw"),
        column(&outcome, "sensed_base_yaw"),
    );
    let worst = (0..x.len())
        .map(|i| (x[i] - sx[i]).abs().max((yaw[i] - syaw[i]).abs()))
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "exact encoders: {worst}");
}

/// Where the slip plant's wheels slide (a 0.3 m/s step on a μ = 0.1 floor, no ramp), the
/// odometry overshoots the true travel by the slip: `x_odo − x = −∫ ½ (s_r + s_l) dt`, with
/// `s` each wheel's contact point's logged longitudinal slip velocity (exact encoders).
#[test]
fn odometry_drifts_by_the_slip_where_the_slip_plant_slides() {
    let scenario = tiny(
        "[{ t = 0.0, v = 0.3 }]\nmax_acceleration = [inf, inf]",
        "[sensors]\ncontroller_reads = \"true\"\n[slip]\nmu = 0.1\n",
    );
    let outcome = scenario.run(PlantKind::Slip, false).expect("runs");
    assert_eq!(outcome.summary.failure, None);
    let wheels = &scenario.plant_model.wheels;
    let (t, x, sx) = (
        column(&outcome, "t"),
        column(&outcome, "base_x"),
        column(&outcome, "sensed_base_x"),
    );
    let (right, left) = (
        column(&outcome, &format!("slip_long_{}", wheels[0].name)),
        column(&outcome, &format!("slip_long_{}", wheels[1].name)),
    );
    // The slip over each control period, by the trapezoid rule.
    let mut integrated = 0.0;
    let mut worst = 0.0_f64;
    for i in 1..t.len() {
        let mean = |k: usize| 0.5 * (right[k] + left[k]);
        integrated -= 0.5 * (mean(i) + mean(i - 1)) * (t[i] - t[i - 1]);
        worst = worst.max(((sx[i] - x[i]) - integrated).abs());
    }
    let drift = sx[sx.len() - 1] - x[x.len() - 1];
    println!("drift {drift:.4e} m, integrated slip {integrated:.4e} m, worst gap {worst:.2e} m");
    assert!(drift > 0.01, "the wheels slid: odometry {drift} m ahead");
    assert!(worst < 0.02 * drift, "{worst} against {drift}");
}

/// The IMU at rest: its gyro reads its bias plus white noise of the stated density, `σ / √T`
/// per sample, and its accelerometer `+g` up; the same seed gives the same readings bit for
/// bit, another seed others.
#[test]
fn the_imu_is_noisy_as_its_data_sheet_says_and_reproducible_by_its_seed() {
    let imu = |seed: u64| {
        let scenario = tiny(
            "[{ t = 0.0, v = 0.0 }]",
            &format!(
                "[sensors]\nseed = {seed}\n[sensors.imu]\ngyro_noise = 1.0e-3\ngyro_bias = 0.01\n\
                 gyro_bias_walk = 0.0\naccel_noise = 2.0e-3\n"
            ),
        );
        scenario.run(PlantKind::Analytic, false).expect("runs")
    };
    let (a, b, c) = (imu(7), imu(7), imu(8));
    let (gyro, accel_z) = (column(&a, "imu_gyro_z"), column(&a, "imu_accel_z"));
    assert_eq!(
        gyro,
        column(&b, "imu_gyro_z"),
        "the same seed, the same readings"
    );
    assert_ne!(gyro, column(&c, "imu_gyro_z"), "another seed, others");
    let n = gyro.len() as f64;
    let mean = gyro.iter().sum::<f64>() / n;
    let std = (gyro.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let expected = 1.0e-3 / 1e-3_f64.sqrt();
    println!("gyro mean {mean:.5} rad/s, std {std:.5} (expected {expected:.5})");
    assert!(
        (mean - 0.01).abs() < 4.0 * expected / n.sqrt(),
        "bias: {mean}"
    );
    assert!((std / expected - 1.0).abs() < 0.05, "noise: {std}");
    let z = accel_z.iter().sum::<f64>() / n;
    assert!(
        (z - 9.81).abs() < 1e-3,
        "at rest the accelerometer reads +g: {z}"
    );
}

/// With `controller_reads = "true"` the sensors are logged and not read: the run is the run
/// without them, bit for bit; reading coarse encoders changes what the controller does.
#[test]
fn the_controller_reads_the_sensed_or_the_true_state_as_the_scenario_says() {
    let run = |extra: &str| {
        tiny(DRIVE_AND_TURN, extra)
            .run(PlantKind::Analytic, false)
            .expect("runs")
    };
    let plain = run("");
    let logged = run("[sensors]\ncontroller_reads = \"true\"\nencoders = { wheels = 256 }\n");
    let read = run("[sensors]\nencoders = { wheels = 256 }\n");
    for c in ["base_x", "base_yaw", "tau_wheel_left_joint"] {
        assert_eq!(column(&plain, c), column(&logged, c), "{c}");
    }
    assert_ne!(
        column(&plain, "tau_wheel_left_joint"),
        column(&read, "tau_wheel_left_joint")
    );
    assert!(read.summary.sensors.is_some() && plain.summary.sensors.is_none());
    // A typo is named with what to write.
    let root = env!("CARGO_MANIFEST_DIR");
    let text = format!(
        "name = \"x\"\n[robot]\nurdf = \"{root}/tests/data/tiny_platform.urdf\"\n\
         [controller]\nkind = \"twist\"\n[initial]\nbase = [0.0, 0.0, 0.0]\n[simulation]\n\
         duration = 1.0\ncontrol_period = 0.001\nplant_step = 0.001\n\
         [sensors]\nencoders = {{ wheel_lef_joint = 100 }}\n"
    );
    let config = ScenarioFile::parse(&text).expect("parses");
    let error = Scenario::from_config(config, "x.toml", std::path::Path::new(root))
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(error.contains("did you mean 'wheel_left_joint'"), "{error}");
}
