//! Chapter 4's interaction controller on the general model's regressor (the chain arm law),
//! against the report's closed form on the report's robot.

mod common;

use common::{urdf, Rng};
use mobman::controller::{ArmLawKind, Controller, Interaction, InteractionGains};
use mobman::description::Description;
use mobman::model::Model;
use mobman::nonholonomic::velocity_from_reduced_into;
use mobman::plant::Sensed;
use mobman::trajectory::Desired;
use nalgebra::{DVector, Vector3};

fn ch4() -> Model {
    Model::with_gravity(
        &Description::from_urdf_file(urdf("report_ch4.urdf")).unwrap(),
        9.81,
    )
}

fn gains(law: ArmLawKind) -> InteractionGains {
    let mut g = InteractionGains {
        arm_law: law,
        estimate_scale: 1.0,
        look_ahead: Some(0.8),
        ..InteractionGains::default()
    };
    g.gamma.fill(0.0);
    g.chain.gamma = [0.0; 3];
    g
}

#[test]
fn with_exact_parameters_the_chain_law_is_the_reports() {
    let model = ch4();
    let mut rng = Rng::new(5);
    let mut compared = 0;
    for _ in 0..200 {
        let mut q = rng.vector(model.nv(), 1.0);
        model.apply_mimic(&mut q);
        let nu = rng.vector(model.nu(), 1.0);
        let mut v = DVector::zeros(model.nv());
        velocity_from_reduced_into(&model, &q, &nu, &mut v);
        let sensed = Sensed {
            time: 3.0,
            q,
            v,
            nu,
        };
        let desired = Desired {
            position: Vector3::new(rng.uniform(0.5, 1.5), rng.uniform(-0.5, 0.5), 0.5),
            velocity: Vector3::new(0.1, 0.0, 0.05),
            acceleration: Vector3::new(0.0, 0.0, -0.02),
        };
        let mut report = Interaction::new(model.clone(), gains(ArmLawKind::Report)).unwrap();
        let mut chain = Interaction::new(model.clone(), gains(ArmLawKind::Chain)).unwrap();
        assert!(report.uses_report_arm() && !chain.uses_report_arm());
        let (a, b) = (
            report.control(&sensed, &desired, 1e-3),
            chain.control(&sensed, &desired, 1e-3),
        );
        assert_eq!(a.is_ok(), b.is_ok());
        let (Ok(a), Ok(b)) = (a, b) else { continue };
        compared += 1;
        assert!(
            (&a - &b).amax() < 1e-9 * a.amax().max(1.0),
            "report {a} vs chain {b}"
        );
    }
    assert!(compared > 150, "{compared}");
}

#[test]
fn the_numerical_optimal_posture_is_the_reports_closed_form() {
    let model = ch4();
    let mut g = InteractionGains {
        look_ahead: None,
        arm_law: ArmLawKind::Report,
        ..InteractionGains::default()
    };
    let report = Interaction::new(model.clone(), g.clone()).unwrap();
    g.arm_law = ArmLawKind::Chain;
    let chain = Interaction::new(model, g).unwrap();
    assert!(
        (report.look_ahead() - chain.look_ahead()).abs() < 1e-6,
        "(4.12)–(4.14) {} vs numerical {}",
        report.look_ahead(),
        chain.look_ahead()
    );
}

#[test]
fn auto_takes_the_chain_law_for_other_arms_and_names_bad_links() {
    for file in ["mini_mm.urdf", "big_mm_description/urdf/big_mm.urdf"] {
        let model = Model::new(&Description::from_urdf_file(urdf(file)).unwrap());
        let gains = InteractionGains {
            kd_arm: vec![1.0],
            ..InteractionGains::default()
        };
        let c = Interaction::new(model.clone(), gains.clone()).unwrap();
        assert!(!c.uses_report_arm(), "{file}");
        assert!(c.look_ahead() > 0.0, "{file}: {}", c.look_ahead());
        let mut g = gains;
        g.chain.adapt_links = Some(vec!["no_such_link".into()]);
        let err = Interaction::new(model, g).err().unwrap().to_string();
        assert!(err.contains("no_such_link"), "{err}");
    }
}

#[test]
fn the_chain_estimates_adapt_and_stay_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(format!(
        "{}/scenarios/mini_interaction.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("../urdf/", &format!("{}/urdf/", env!("CARGO_MANIFEST_DIR")))
    .replace("duration = 10.0", "duration = 3.0");
    let path = dir.path().join("mini_interaction.toml");
    std::fs::write(&path, text).unwrap();
    let scenario = mobman::simulation::Scenario::load(&path).unwrap();
    let outcome = scenario
        .run(mobman::plant::PlantKind::Analytic, false)
        .unwrap();
    assert_eq!(outcome.summary.failure, None);
    let mut moved = 0;
    for signal in outcome.schema.signals.iter() {
        let mobman::log::SignalKind::Estimate { nominal, .. } = signal.kind else {
            continue;
        };
        let column = outcome.log.column(&signal.name).unwrap();
        let (first, last) = (column[0], column[column.len() - 1]);
        assert!(
            (first - 0.75 * nominal).abs() < 0.05 * nominal,
            "{}: {first} vs {nominal}",
            signal.name
        );
        assert!(
            last.is_finite() && last.abs() < 3.0 * nominal.max(1e-3),
            "{}: {last}",
            signal.name
        );
        if (last - first).abs() > 1e-6 * nominal {
            moved += 1;
        }
    }
    assert!(moved >= 3, "only {moved} mass estimates adapted");
}
