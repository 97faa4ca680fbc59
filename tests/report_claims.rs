//! The report's claims, measured on the analytic plant with the scenario files as shipped.

use mobman::plant::PlantKind;
use mobman::simulation::{RunOutcome, Scenario};

fn run(name: &str) -> RunOutcome {
    let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let outcome = scenario
        .run(PlantKind::Analytic, false)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(outcome.summary.failure, None, "{name} stopped early");
    outcome
}

/// Chapter 3: "the steady state error goes to zero in 3 seconds" with smooth torques.
#[test]
fn chapter3_error_below_1mm_within_3s_with_smooth_torques() {
    for name in ["ch3_sim1", "ch3_sim2", "ch3_sim3", "ch3_sim4"] {
        let s = run(name).summary;
        let t = s.convergence_time_1mm.unwrap_or(f64::INFINITY);
        assert!(t <= 3.0, "{name}: below 1 mm only from {t} s");
        assert!(
            s.final_error < 1e-4,
            "{name}: final error {}",
            s.final_error
        );
        // Smooth: no control step changes a torque by more than 2 % of its largest value.
        for (joint, rate) in &s.max_torque_rate {
            let step = rate * s.control_period;
            assert!(
                step <= 0.02 * s.max_torque[joint],
                "{name}: {joint} jumps {step} N m in one step"
            );
        }
    }
}

/// Chapter 3's law makes every error channel e'' + 10 e' + 25 e = 0:
/// e(t) = (e0 + (e0' + 5 e0) t) e^(−5t), whatever the robot's parameters.
#[test]
fn chapter3_error_channels_are_critically_damped() {
    let outcome = run("ch3_sim1");
    let log = &outcome.log;
    let t = log.column("t").expect("t");
    for (axis, e0, e0_dot) in [("x", -0.3, 0.0), ("y", 0.0, -1.0), ("z", -0.06, 0.0)] {
        let e = log.column(&format!("ee_err_{axis}")).expect("error column");
        assert!((e[0] - e0).abs() < 1e-9, "{axis}: e(0) = {}", e[0]);
        let worst = t
            .iter()
            .zip(&e)
            .map(|(&t, &e)| (e - (e0 + (e0_dot + 5.0 * e0) * t) * (-5.0 * t).exp()).abs())
            .fold(0.0, f64::max);
        // Torques are held over each 1 ms control period, so the match is to O(dt).
        assert!(
            worst < 2e-3 * 0.3,
            "{axis}: deviation from the critically damped response {worst}"
        );
    }
}

/// Chapter 4: bounded error, larger in z early (â(0) = 0.75 a) and decreasing after the
/// transient, bounded estimates, and a platform that tracks its set point.
#[test]
fn chapter4_interaction_controller_claims() {
    for name in ["ch4_sim1", "ch4_sim2", "ch4_sim3"] {
        let s = run(name).summary;
        assert!(
            s.max_error < 0.06,
            "{name}: error not bounded: {}",
            s.max_error
        );
        let (early, late) = (s.rms_error_early_xyz, s.rms_error_late_xyz);
        assert!(
            early[2] > early[0] && early[2] > early[1],
            "{name}: z not the largest early error: {early:?}"
        );
        assert!(
            late[2] < 0.7 * early[2],
            "{name}: z error does not decrease: {early:?} → {late:?}"
        );
        let a_norm = mobman::report::chapter4::Arm::report().parameters().norm();
        let max_estimate = s.max_estimate_norm.expect("adaptive");
        assert!(
            max_estimate < 1.5 * a_norm,
            "{name}: |â| reached {max_estimate}"
        );
        let tracking = s.platform_tracking_rms.expect("interaction");
        assert!(
            tracking < 5e-3,
            "{name}: platform set-point error rms {tracking}"
        );
        // The gravity parameters move from 0.75 a towards a.
        let a = mobman::report::chapter4::Arm::report().parameters();
        let estimate = s.final_estimate.expect("estimate");
        for k in 5..8 {
            assert!(
                estimate[k] > 0.75 * a[k],
                "{name}: â{} did not grow: {}",
                k + 1,
                estimate[k]
            );
        }
    }
}

#[test]
fn chapter5_scenario_runs_on_the_ideal_plant() {
    let s = run("ch5_sim1").summary;
    assert!(s.max_error < 0.06);
}

#[test]
fn runs_are_bit_identical() {
    let a = run("ch4_sim2").log;
    let b = run("ch4_sim2").log;
    assert_eq!(a.columns, b.columns);
    assert!(a
        .rows
        .iter()
        .zip(&b.rows)
        .all(|(x, y)| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits())));
}

/// Chapter 5: "slower convergence and long joint drift under slip", measured on the slip plant
/// against the ideal one. At the report's tyre (C = 40034, μ = 0.8) the claim does not hold:
/// the tyres creep by about 1e-4 m/s and the run is the ideal one to 0.1 mm. On a slippery floor
/// (μ = 0.05) it does: later convergence and an arm that drifts by a quarter of a radian to make
/// up for the lagging platform, and the Rapier contact plant agrees with the tyre model.
#[test]
fn chapter5_slip_slows_convergence_and_drifts_the_joints_only_on_a_slippery_floor() {
    let load = |name: &str| {
        let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
    };
    let drift = |a: &RunOutcome, b: &RunOutcome, column: &str| {
        let (x, y) = (
            a.log.column(column).expect("a"),
            b.log.column(column).expect("b"),
        );
        x.iter()
            .zip(&y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    let settle = |o: &RunOutcome| o.summary.convergence_time_10mm.expect("settles");
    let report = load("ch5_sim1");
    let ideal = report.run(PlantKind::Analytic, false).expect("runs");
    let slip = report.run(PlantKind::Slip, false).expect("runs");
    assert!((settle(&slip) - settle(&ideal)).abs() < 0.01);
    assert!(drift(&ideal, &slip, "arm_elbow") < 1e-3, "elbow");
    assert!(drift(&ideal, &slip, "base_x") < 2e-4);
    let slippery = load("ch5_low_friction");
    let slip = slippery.run(PlantKind::Slip, false).expect("runs");
    let contact = slippery.run(PlantKind::Rapier, false).expect("runs");
    for o in [&slip, &contact] {
        assert_eq!(o.summary.failure, None);
        assert!(settle(o) > settle(&ideal) + 0.5, "{} s", settle(o));
        assert!(drift(&ideal, o, "arm_elbow") > 0.3);
        assert!(drift(&ideal, o, "base_x") > 0.05);
    }
    // The tyre model and the contact plant agree on where the slipping platform goes.
    assert!(drift(&slip, &contact, "base_x") < 5e-3);
}
