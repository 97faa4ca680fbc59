//! The Rapier plant against the Lagrange–d'Alembert model in the no-slip regime (μ = 0.8, the
//! report's Chapter 4 trajectories), open-loop replay, and the onset of slip at the Coulomb limit.

mod common;

use mobman::compare::{compare_runs, Run};
use mobman::description::Description;
use mobman::model::{gravity, Data, Model};
use mobman::plant::{Plant, PlantKind, RapierSettings, SLIDING_SPEED};
use mobman::simulation::{RunOutcome, Scenario};
use nalgebra::DVector;

fn compare(a: &RunOutcome, b: &RunOutcome) -> mobman::compare::Comparison {
    let run = |o: &'static str, r: &RunOutcome| (o, r.log.clone(), r.schema.clone());
    let (la, lb) = (run("analytic", a), run("rapier", b));
    compare_runs(
        Run {
            log: &la.1,
            schema: &la.2,
            label: la.0,
            plant: Some(mobman::plant::PlantKind::Analytic),
        },
        Run {
            log: &lb.1,
            schema: &lb.2,
            label: lb.0,
            plant: Some(mobman::plant::PlantKind::Rapier),
        },
    )
    .expect("same grid")
}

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
        let a = s.run(PlantKind::Analytic, false).expect("analytic");
        let b = s.run(PlantKind::Rapier, false).expect("rapier");
        assert_eq!(b.summary.failure, None, "{name}");
        let c = compare(&a, &b);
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
    let recorded = s.run(PlantKind::Analytic, false).expect("analytic").log;
    let a = s
        .replay(&recorded, "recorded", PlantKind::Analytic, 2.0)
        .expect("replay");
    let b = s
        .replay(&recorded, "recorded", PlantKind::Rapier, 2.0)
        .expect("replay");
    // The analytic plant reproduces its own run exactly.
    let x = recorded.column("base_x").expect("x");
    let xa = a.log.column("base_x").expect("x");
    assert!(xa.iter().zip(&x).all(|(p, q)| p.to_bits() == q.to_bits()));
    let c = compare(&a, &b);
    assert!(c.duration >= 2.0 - 1e-9);
    assert!(
        c.platform_position.max < 1e-2,
        "platforms {} m apart after 2 s open loop",
        c.platform_position.max
    );
}

#[test]
fn traction_is_lost_at_the_coulomb_limit() {
    // Equal wheel torques ramped at 20 N m/s from the hold torques. The no-slip model, driven by
    // the same torques in lockstep, gives the friction each wheel needs, F = (τ − I_w φ'') / r;
    // Coulomb predicts slip when F first exceeds μ N (N, the wheel load, from the contact plant).
    // The contact plant's slip onset (contact point faster than 1 mm/s) must come within 5 %.
    let d = Description::from_urdf_file(common::urdf("report_ch4.urdf")).expect("loads");
    let model = Model::with_gravity(&d, 9.81);
    let mut q0 = model.neutral();
    q0[model.arm[1]] = 0.6155;
    q0[model.arm[2]] = -1.231;
    let mut data = Data::new(&model);
    let g = gravity(&model, &mut data, &q0).clone();
    let hold: Vec<f64> = model.reduced_coordinates.iter().map(|&c| g[c]).collect();
    let wheel_inertia = model.bodies[model.wheels[0].coordinate].inertia.rotational[(1, 1)];
    let r = model.wheels[0].radius;
    let dt = 1e-3;
    // Low μ: at μ ≳ 0.4 this robot rears up (the caster lifts) before its wheels slip.
    //
    // The arm swings back under its constant hold torques as the platform accelerates, and
    // reaches its shoulder stop (1.5708 rad) near the μ = 0.3 onset. The no-slip model in
    // lockstep has no limits, so the onsets are compared with Rapier's limits off too (the arm
    // passes its stop in both alike). With the limits on (the default), the sliding friction is
    // still μN 0.1 s into the slide at μ = 0.2, before the stop; after it the stop's impulse
    // reaches the wheel through the multibody's coupling, which the estimate
    // F = (τ − I_w φ'') / r leaves out (it read 0.43 there: not the contact solve's doing).
    for (mu, limits, settle) in [(0.2, false, 300), (0.3, false, 300), (0.2, true, 100)] {
        let settings = RapierSettings {
            friction: mu,
            joint_limits: limits,
            ..RapierSettings::default()
        };
        let mut plant = common::rapier(&d, &model, &q0, &DVector::zeros(model.nu()), dt, &settings);
        let mut ideal =
            mobman::plant::Analytic::new(model.clone(), q0.clone(), DVector::zeros(model.nu()), dt)
                .expect("builds");
        let mut schema = mobman::log::SchemaBuilder::new();
        plant.declare_signals(&mut schema);
        let schema = schema.finish();
        let mut row = mobman::log::RowSink::for_schema(&schema);
        let index = |name: &str| schema.index_of_name(name).expect("signal");
        let (load_r, long_r, lat_r) = (
            index("load_right_wheel_joint"),
            index("slip_long_right_wheel_joint"),
            index("slip_lat_right_wheel_joint"),
        );
        let (mut predicted, mut measured) = (None, None);
        let mut sliding_ratio = None;
        let (mut previous_ideal, mut previous_rapier) = (0.0, 0.0);
        for k in 0..4000 {
            let extra = 20.0 * k as f64 * dt;
            let mut t = hold.clone();
            t[0] += extra;
            t[1] += extra;
            plant.set_torques(&t).expect("torques");
            Plant::set_torques(&mut ideal, &t).expect("torques");
            plant.step().expect("step");
            Plant::step(&mut ideal).expect("step");
            row.start_row();
            plant.write_signals(&mut row);
            let s = row.values();
            let (rate_ideal, rate_rapier) = (ideal.nu()[0], plant.sense().nu[0]);
            let needed = (t[0] - wheel_inertia * (rate_ideal - previous_ideal) / dt) / r;
            let friction_rapier = (t[0] - wheel_inertia * (rate_rapier - previous_rapier) / dt) / r;
            previous_ideal = rate_ideal;
            previous_rapier = rate_rapier;
            if k < 50 {
                continue;
            }
            if predicted.is_none() && needed > mu * s[load_r] {
                predicted = Some(extra);
            }
            let slip = (s[long_r].powi(2) + s[lat_r].powi(2)).sqrt();
            match measured {
                None if slip > SLIDING_SPEED => measured = Some((extra, k)),
                Some((_, k0)) if k == k0 + settle => {
                    sliding_ratio = Some(friction_rapier / s[load_r]);
                    if limits {
                        let shoulder = plant.sense().q[model.arm[1]];
                        assert!(
                            shoulder < 1.5,
                            "μ = {mu}: the shoulder is at {shoulder} rad"
                        );
                    }
                    break;
                }
                _ => {}
            }
        }
        let predicted = predicted.expect("the no-slip model needs more than μ N eventually");
        let (onset, _) = measured.expect("the wheels slip eventually");
        let error = onset / predicted - 1.0;
        println!("μ = {mu}: slip at {onset:.3} N m, Coulomb with the no-slip model's friction predicts {predicted:.3} N m ({:+.1} %)", 100.0 * error);
        assert!(
            error.abs() < 0.05,
            "μ = {mu}: slip at {onset:.3} N m, Coulomb predicts {predicted:.3} N m"
        );
        // Once sliding, the friction force is μ N.
        let ratio = sliding_ratio.expect("kept sliding");
        println!("μ = {mu}: sliding friction {ratio:.4} N per N of load");
        assert!(
            (ratio / mu - 1.0).abs() < 0.05,
            "μ = {mu}: sliding friction {ratio:.4} N per N of load"
        );
    }
}

#[test]
fn every_scenario_runs_on_every_plant() {
    let dir = format!("{}/scenarios", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("scenarios")
        .filter_map(|e| {
            let path = e.ok()?.path();
            let toml = path.extension().is_some_and(|x| x == "toml");
            toml.then(|| path.file_stem()?.to_str().map(str::to_string))?
        })
        .collect();
    names.sort();
    assert!(names.len() >= 11);
    for name in names {
        let s = scenario(&name);
        for plant in PlantKind::ALL {
            let outcome = s.run(plant, false).expect("runs");
            assert_eq!(outcome.summary.failure, None, "{name} on {plant}");
            assert!(
                (outcome.summary.duration - s.config.simulation.duration).abs() < 1e-6,
                "{name} on {plant} ran to the end"
            );
            if plant != PlantKind::Analytic {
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
        let o = scenario(name).run(PlantKind::Rapier, false).expect("runs");
        o.summary.slip.values().map(|w| w.rms).fold(0.0, f64::max)
    };
    assert!(slip("ch5_low_friction") > 1e-2);
    assert!(slip("ch5_fast") > 1e-3);
    assert!(slip("ch5_sim1") < 1e-3);
}

/// RMS over the run after its first 20 ms (the robot settling onto its contacts) of a logged
/// column.
fn rms_after_settling(o: &RunOutcome, column: &str) -> f64 {
    let (t, x) = (
        o.log.column("t").expect("t"),
        o.log.column(column).expect(column),
    );
    let after: Vec<f64> = t
        .iter()
        .zip(&x)
        .filter(|(t, _)| **t >= 0.02)
        .map(|(_, x)| *x)
        .collect();
    (after.iter().map(|x| x * x).sum::<f64>() / after.len() as f64).sqrt()
}

#[test]
fn gripping_wheels_creep_below_1e_5_m_per_s() {
    // Chapter 4 Sim. III (an arc: the platform turns and accelerates), 4 s. The creep along the
    // wheel is the soft contact's smaller rolling radius (×10 at the former 60 Hz contact); the
    // sideways one would be dt × the centripetal acceleration (1.1e-5 m/s) if the contact
    // velocity were taken at the step's end configuration instead of its start.
    let mut s = scenario("ch4_sim3");
    s.config.simulation.duration = 4.0;
    let o = s.run(PlantKind::Rapier, false).expect("runs");
    assert_eq!(o.summary.failure, None);
    for wheel in ["right_wheel_joint", "left_wheel_joint"] {
        let along = rms_after_settling(&o, &format!("slip_long_{wheel}"));
        let across = rms_after_settling(&o, &format!("slip_lat_{wheel}"));
        assert!(
            along.hypot(across) < 1e-5,
            "{wheel}: {along:e} along, {across:e} across"
        );
        assert!(
            across < 2e-6,
            "{wheel}: {across:e} m/s across (the sensor artefact?)"
        );
    }
}
