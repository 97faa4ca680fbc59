//! The Rapier plant against the Lagrange–d'Alembert model in the no-slip regime (μ = 0.8, the
//! report's Chapter 4 trajectories), open-loop replay, and the onset of slip at the Coulomb limit.

mod common;

use mobman::compare::compare_logs;
use mobman::description::Description;
use mobman::model::{gravity, Data, Model};
use mobman::nonholonomic::{reduced_dynamics, ReducedData};
use mobman::plant::{Plant, Rapier, RapierSettings, SLIDING_SPEED};
use mobman::simulation::{replay, run_on, Scenario};
use nalgebra::DVector;

fn scenario(name: &str) -> Scenario {
    Scenario::load(format!(
        "{}/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn rapier_matches_the_no_slip_model_on_the_report_trajectories() {
    for name in ["ch4_sim1", "ch4_sim2", "ch4_sim3"] {
        let s = scenario(name);
        let a = run_on(&s, "analytic", false).expect("analytic");
        let b = run_on(&s, "rapier", false).expect("rapier");
        assert_eq!(b.summary.failure, None, "{name}");
        let c = compare_logs(&a.log, &b.log, "analytic", "rapier").expect("same grid");
        assert!(
            c.platform_position.max < 5e-3,
            "{name}: platform differs by {} m",
            c.platform_position.max
        );
        assert!(
            c.heading_deg.max < 0.5,
            "{name}: heading differs by {}°",
            c.heading_deg.max
        );
        for (wheel, slip) in &c.slip {
            assert!(
                slip.slip_speed.rms < 1e-3,
                "{name}: {wheel} slips at {} m/s rms",
                slip.slip_speed.rms
            );
        }
        assert_eq!(c.slip.len(), 2, "slip signals of both wheels");
    }
}

#[test]
fn replayed_torques_move_both_platforms_alike() {
    let s = scenario("ch4_sim3");
    let recorded = run_on(&s, "analytic", false).expect("analytic").log;
    let a = replay(&s, &recorded, "recorded", "analytic", 2.0).expect("replay");
    let b = replay(&s, &recorded, "recorded", "rapier", 2.0).expect("replay");
    // The analytic plant reproduces its own run exactly.
    let x = recorded.column("base_x").expect("x");
    let xa = a.log.column("base_x").expect("x");
    assert!(xa.iter().zip(&x).all(|(p, q)| p.to_bits() == q.to_bits()));
    let c = compare_logs(&a.log, &b.log, "analytic", "rapier").expect("same grid");
    assert!(c.duration >= 2.0 - 1e-9);
    assert!(
        c.platform_position.max < 1e-2,
        "platforms {} m apart after 2 s open loop",
        c.platform_position.max
    );
}

#[test]
fn traction_is_lost_at_the_coulomb_limit() {
    // Equal wheel torques ramped from zero: the wheels slip when the friction force they need,
    // F = (τ − I_w φ'') / r with φ'' from the no-slip model, reaches μ N.
    let d = Description::from_urdf_file(common::urdf("report_ch4.urdf")).expect("loads");
    let model = Model::with_gravity(&d, 9.81);
    let mut q0 = model.neutral();
    q0[model.arm[1]] = 0.6155;
    q0[model.arm[2]] = -1.231;
    let mut data = Data::new(&model);
    let g = gravity(&model, &mut data, &q0).clone();
    let hold: Vec<f64> = model.reduced_coordinates.iter().map(|&c| g[c]).collect();
    // Friction needed per unit wheel torque, from the reduced dynamics at rest.
    let mut reduced = ReducedData::new(&model);
    reduced_dynamics(
        &model,
        &mut data,
        &mut reduced,
        &q0,
        &DVector::zeros(model.nu()),
    );
    let mut tau = DVector::from_column_slice(&hold);
    tau[0] += 1.0;
    tau[1] += 1.0;
    let nu_dot = reduced
        .mass_matrix
        .clone()
        .cholesky()
        .expect("SPD")
        .solve(&(&tau - &reduced.bias));
    let wheel_inertia = model.bodies[model.wheels[0].coordinate].inertia.rotational[(1, 1)];
    let r = model.wheels[0].radius;
    let friction_per_torque = (1.0 - wheel_inertia * nu_dot[0]) / r;
    // Low μ: at μ ≳ 0.4 this robot rears up (the caster lifts) before its wheels slip.
    for mu in [0.2, 0.3] {
        let settings = RapierSettings {
            friction: mu,
            ..RapierSettings::default()
        };
        let mut plant = Rapier::new(
            &d,
            model.clone(),
            &q0,
            &DVector::zeros(model.nu()),
            1e-3,
            &settings,
        )
        .expect("builds");
        let names = plant.signal_names();
        let index = |name: &str| names.iter().position(|n| n == name).expect("signal");
        let (load_r, long_r, lat_r) = (
            index("load_right_wheel_joint"),
            index("slip_long_right_wheel_joint"),
            index("slip_lat_right_wheel_joint"),
        );
        let rate = 20.0; // N m/s
        let mut onset = None;
        let mut sliding_ratio = None;
        let mut previous_rate = 0.0;
        for k in 0..4000 {
            let extra = rate * k as f64 * 1e-3;
            let mut t = hold.clone();
            t[0] += extra;
            t[1] += extra;
            plant.set_torques(&t).expect("torques");
            plant.step().expect("step");
            let s = plant.signals();
            let wheel_rate = plant.sense().nu[0];
            let wheel_acceleration = (wheel_rate - previous_rate) / 1e-3;
            previous_rate = wheel_rate;
            let slip = (s[long_r].powi(2) + s[lat_r].powi(2)).sqrt();
            match onset {
                None if k > 50 && slip > SLIDING_SPEED => onset = Some((extra, s[load_r], k)),
                Some((_, _, k0)) if k == k0 + 300 => {
                    // Fully sliding: the wheel equation gives the friction force, F = (τ − I_w φ'') / r.
                    let friction =
                        (t[0] - hold[0] - wheel_inertia * wheel_acceleration + hold[0]) / r;
                    sliding_ratio = Some(friction / s[load_r]);
                    break;
                }
                _ => {}
            }
        }
        let (torque, load, _) = onset.expect("the wheels slip eventually");
        let predicted = mu * load / friction_per_torque;
        // Breakaway: never before the Coulomb limit; Rapier's contact sticks somewhat beyond it
        // (measured 1.22 μN at μ = 0.3, see README), so the onset is pinned within 30 %.
        assert!(torque >= 0.98 * predicted && torque < 1.3 * predicted, "μ = {mu}: slip at {torque:.3} N m, Coulomb predicts {predicted:.3} N m (load {load:.1} N)");
        let ratio = sliding_ratio.expect("kept sliding");
        println!("μ = {mu}: slip onset at {torque:.3} N m against the Coulomb {predicted:.3} N m ({:+.1} %), sliding friction {:.4} N/N", 100.0 * (torque / predicted - 1.0), ratio);
        assert!(
            (ratio / mu - 1.0).abs() < 0.05,
            "μ = {mu}: sliding friction {ratio:.4} N per N of load"
        );
    }
}

#[test]
fn every_scenario_runs_on_both_plants() {
    let dir = format!("{}/scenarios", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("scenarios")
        .filter_map(|e| e.ok()?.path().file_stem()?.to_str().map(str::to_string))
        .collect();
    names.sort();
    assert!(names.len() >= 11);
    for name in names {
        let s = scenario(&name);
        for plant in ["analytic", "rapier"] {
            let outcome = run_on(&s, plant, false).expect("runs");
            assert_eq!(outcome.summary.failure, None, "{name} on {plant}");
            assert!(
                (outcome.summary.duration - s.config.simulation.duration).abs() < 1e-6,
                "{name} on {plant} ran to the end"
            );
            if plant == "rapier" {
                assert_eq!(
                    outcome.summary.slip.len(),
                    2,
                    "{name}: slip logged for both wheels"
                );
            }
        }
    }
    // The slippery scenarios do slip; the no-slip ones do not.
    let slip = |name: &str| {
        let o = run_on(&scenario(name), "rapier", false).expect("runs");
        o.summary.slip.values().map(|w| w.rms).fold(0.0, f64::max)
    };
    assert!(slip("ch5_low_friction") > 1e-2);
    assert!(slip("ch5_fast") > 1e-3);
    assert!(slip("ch5_sim1") < 1e-3);
}
