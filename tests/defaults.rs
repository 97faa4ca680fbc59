//! Defaults a real robot survives (issue 32, item 3): the twist controller's derived forward
//! acceleration stays below half the static tip-over acceleration `g d / h` and below half the
//! traction limit `μ g N_w / W`, and says which bound set it.

use mobman::plant::PlantKind;
use mobman::simulation::{Scenario, ScenarioFile};

/// The 1 kg test platform (no effort limits) driving at 0.15 m/s, then asked to stop.
fn stop() -> Scenario {
    stop_on("")
}

/// [`stop`] with `extra` appended to its scenario file.
fn stop_on(extra: &str) -> Scenario {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = format!(
        "name = \"tiny_stop\"\n[robot]\nurdf = \"{root}/tests/data/tiny_platform.urdf\"\n\
         [controller]\nkind = \"twist\"\ntwist = [{{ t = 0.0, v = 0.15 }}, {{ t = 1.0, v = 0.0 }}]\n\
         [initial]\nbase = [0.0, 0.0, 0.0]\n[simulation]\nduration = 1.5\ncontrol_period = 0.001\n\
         plant_step = 0.001\n{extra}"
    );
    let config = ScenarioFile::parse(&text).expect("parses");
    Scenario::from_config(config, "tiny_stop.toml", std::path::Path::new(root)).expect("loads")
}

#[test]
fn the_twist_ramp_stays_below_half_the_static_tip_over_acceleration_and_says_so() {
    let scenario = stop();
    let model = &scenario.plant_model;
    // The centre of mass at rest, and the support polygon's front edge on the line through it.
    let mut data = mobman::model::Data::new(model);
    let com = mobman::model::center_of_mass(model, &mut data, &scenario.q0);
    let supports = mobman::stability::Supports::of(&scenario.description, model);
    let front = supports
        .points
        .iter()
        .filter(|p| p.x > com.x)
        .map(|p| p.x)
        .fold(f64::NEG_INFINITY, f64::max);
    let hull = mobman::stability::convex_hull(&supports.points);
    assert!(hull.len() >= 3);
    for plant in PlantKind::ALL {
        let outcome = scenario.run(plant, false).expect("runs");
        let s = &outcome.summary;
        assert_eq!(s.failure, None, "{plant}");
        let note = s.controller_notes.first().expect("a note on the limit");
        assert!(
            note.contains("half the static tip-over acceleration g d / h"),
            "{note}"
        );
        let log = &outcome.log;
        let column = |name: &str| log.column(name).expect(name);
        let limit = column("twist_accel_limit_v")[0];
        // Its casters are behind the axle: the front edge is the axle, through the wheels.
        let expected = 0.5 * 9.81 * (front - com.x) / com.z;
        assert!(
            (limit - expected).abs() < 0.02 * expected,
            "{plant}: limit {limit} against ½ g d / h = {expected} (d {}, h {})",
            front - com.x,
            com.z
        );
        // Statics checks the formula: braking at a moves the centre of pressure forward by
        // a h / g (measured over the stop, from the plant's own ground reaction).
        let (t, v) = (column("t"), column("base_x_rate"));
        let (cop, x) = (column("cop_x"), column("base_x"));
        let at = |time: f64| t.iter().position(|&s| s >= time - 1e-9).expect("a row");
        let (k0, k) = (at(0.95), at(1.06));
        let deceleration = -(v[k + 5] - v[k - 5]) / (t[k + 5] - t[k - 5]);
        let shift = (cop[k] - x[k]) - (cop[k0] - x[k0]);
        let predicted = deceleration * com.z / 9.81;
        if plant != PlantKind::Rapier {
            assert!(
                (shift - predicted).abs() < 0.15 * predicted,
                "{plant}: the centre of pressure moved {shift} m, statics says {predicted} m"
            );
        }
        // The ramp never asks more than the limit (the wheels follow it with their feedback).
        let v_des = column("twist_v_des");
        for w in v_des.windows(2) {
            assert!(w[0] - w[1] <= limit * 1e-3 * (1.0 + 1e-9), "{plant}");
        }
    }
}

#[test]
fn a_hard_stop_lifts_the_caster_for_a_moment_on_every_plant_and_none_calls_it_a_tip_over() {
    // The published TurtleBot3 Burger (1 kg, its centre of mass 4 mm behind the axle, the
    // caster behind) stopped from 0.15 m/s at once (no acceleration limit): its caster unloads.
    // The analytic and slip plants say so (`support_lift_off`, naming the caster, warned and
    // recorded) and decide from the pivoting platform that it lands again; the Rapier plant's
    // caster leaves the floor for about 60 ms and lands, its pitch moving by 0.3 mrad. Nobody
    // says `tipped_over`, and every run completes.
    let root = env!("CARGO_MANIFEST_DIR");
    let text = format!(
        "name = \"burger_hard_stop\"\n[robot]\nurdf = \"{root}/tests/published/turtlebot3_burger/\
         turtlebot3_description/urdf/turtlebot3_burger.urdf\"\n[controller]\nkind = \"twist\"\n\
         max_acceleration = [1e9, 1e9]\ntwist = [{{ t = 0.0, v = 0.15 }}, {{ t = 1.0, v = 0.0 }}]\n\
         [initial]\nbase = [0.0, 0.0, 0.0]\n[simulation]\nduration = 2.0\ncontrol_period = 0.001\n\
         plant_step = 0.001\n"
    );
    let config = ScenarioFile::parse(&text).expect("parses");
    let scenario =
        Scenario::from_config(config, "burger_hard_stop.toml", std::path::Path::new(root))
            .expect("loads");
    let caster = "${namespace}caster_back_link";
    for plant in PlantKind::ALL {
        let outcome = scenario.run(plant, false).expect("runs");
        let s = &outcome.summary;
        assert_eq!(s.failure, None, "{plant}");
        let kinds: Vec<_> = s.model_violations.iter().map(|v| v.kind()).collect();
        assert!(
            kinds.contains(&mobman::simulation::FailureKind::SupportLiftOff),
            "{plant}: {kinds:?}"
        );
        assert!(
            !kinds.contains(&mobman::simulation::FailureKind::TippedOver),
            "{plant}: {kinds:?}"
        );
        let lifted = s.model_violations.iter().any(|v| {
            matches!(v, mobman::simulation::RunFailure::SupportLiftOff { supports, t, .. }
                if supports.iter().any(|c| c == caster) && (1.0..1.1).contains(t))
        });
        assert!(lifted, "{plant}: {:?}", s.model_violations);
        if plant == PlantKind::Rapier {
            // The caster's load: zero for a moment after the stop, back by the end.
            let load = outcome
                .log
                .column(&format!("support_load_{caster}"))
                .expect("caster load");
            let t = outcome.log.column("t").expect("t");
            let unloaded: Vec<f64> = t
                .iter()
                .zip(&load)
                .filter(|(t, l)| **t > 0.5 && **l == 0.0)
                .map(|(t, _)| *t)
                .collect();
            let (first, last) = (unloaded[0], unloaded[unloaded.len() - 1]);
            assert!(
                first < 1.01 && last - first < 0.1,
                "unloaded {first}–{last} s"
            );
            assert!(*load.last().expect("rows") > 0.0, "the caster lands");
        }
    }
}

/// On a slippery floor (μ = 0.05) the traction, not the tip-over, bounds the ramp: half of what
/// each wheel's contact carries, `μ N_k`, against the `m a / 2` a straight start asks of each
/// wheel of this symmetric robot, so `½ μ g N_w / W` with `N_w / W` the driven wheels' share of
/// the weight from the statics of its supports (two casters side by side behind the axle: the
/// moment about the axle gives the casters' share `(x_com − x_axle) / (x_caster − x_axle)`);
/// and the Rapier plant's wheels do not slide under it.
#[test]
fn on_a_slippery_floor_the_twist_ramp_stays_below_half_the_traction_limit() {
    let scenario = stop_on("[rapier]\nfriction = 0.05\n[slip]\nmu = 0.05\n");
    let model = &scenario.plant_model;
    let mut data = mobman::model::Data::new(model);
    let com = mobman::model::center_of_mass(model, &mut data, &scenario.q0);
    let supports = mobman::stability::Supports::of(&scenario.description, model);
    assert_eq!(supports.points.len(), 4, "two wheels and two casters");
    let (axle, caster) = (supports.points[0].x, supports.points[2].x);
    assert!((supports.points[1].x - axle).abs() < 1e-12);
    assert!((supports.points[3].x - caster).abs() < 1e-12);
    let share = 1.0 - (com.x - axle) / (caster - axle);
    let expected = 0.5 * 0.05 * 9.81 * share;
    let mut finals = Vec::new();
    for plant in PlantKind::ALL {
        let outcome = scenario.run(plant, false).expect("runs");
        assert_eq!(outcome.summary.failure, None, "{plant}");
        let note = outcome.summary.controller_notes.first().expect("a note");
        assert!(note.contains("contact can carry, μ N r"), "{note}");
        let log = &outcome.log;
        let limit = log.column("twist_accel_limit_v").expect("limit")[0];
        assert!(
            (limit - expected).abs() < 1e-3 * expected,
            "{plant}: limit {limit} against ½ μ g N_w / W = {expected} (share {share})"
        );
        finals.push(
            log.column("base_x")
                .expect("x")
                .last()
                .copied()
                .expect("a row"),
        );
        // Rapier's Coulomb contacts grip throughout once they have settled (its first steps
        // drop the robot onto its contacts: 50 ms). (The slip plant's Dugoff tyre is flagged
        // sliding from half its friction on, which the ramp at half the traction limit reaches:
        // its platform must still go where the others go.)
        if plant == PlantKind::Rapier {
            for column in log.columns.iter().filter(|c| c.starts_with("sliding_")) {
                let t = log.column("t").expect("t");
                let sliding: Vec<f64> = log.column(column).expect("column");
                let sliding: Vec<f64> = t
                    .iter()
                    .zip(sliding)
                    .filter(|(t, _)| **t >= 0.05)
                    .map(|(_, s)| s)
                    .collect();
                let steps = sliding.iter().filter(|s| **s > 0.5).count();
                let first = sliding.iter().position(|s| *s > 0.5);
                assert_eq!(
                    steps, 0,
                    "{plant}: {column} slides for {steps} steps from {first:?}"
                );
            }
        }
    }
    for x in &finals[1..] {
        assert!((x - finals[0]).abs() < 2e-3, "final x {finals:?}");
    }
}

/// The report's Chapter 4 robot under its default twist ramp (`scenarios/twist_drive.toml`): its
/// platform's 9 kg m² of yaw inertia and 0.5 kg m² wheels make the wheels' contact, not the
/// effort limits or the tip-over, bound the yaw acceleration (its wheels slid for 40 ms at the
/// turn's start and 120 ms at the stop under the effort-derived ramp, and the Rapier plant's
/// heading ended 8.8 mrad off); now no Rapier wheel slides once the contacts have settled and the
/// heading ends within 0.5 mrad of the no-slip plant's.
#[test]
fn the_report_robots_twist_ramp_keeps_its_wheels_gripping() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/twist_drive.toml");
    let scenario = Scenario::load(path).expect("loads");
    let analytic = scenario.run(PlantKind::Analytic, false).expect("runs");
    let rapier = scenario.run(PlantKind::Rapier, false).expect("runs");
    let note = rapier.summary.controller_notes.first().expect("a note");
    assert!(
        note.contains("yaw acceleration to") && note.contains("contact can carry"),
        "{note}"
    );
    let log = &rapier.log;
    let t = log.column("t").expect("t");
    for column in log.columns.iter().filter(|c| c.starts_with("sliding_")) {
        let sliding = log.column(column).expect("column");
        let steps = t
            .iter()
            .zip(&sliding)
            .filter(|(t, s)| **t >= 0.05 && **s > 0.5)
            .count();
        assert_eq!(steps, 0, "{column} slides for {steps} steps");
    }
    let last = |o: &mobman::simulation::RunOutcome| {
        o.log
            .column("base_yaw")
            .and_then(|c| c.last().copied())
            .expect("heading")
    };
    let gap = (last(&rapier) - last(&analytic)).abs();
    assert!(gap < 5e-4, "headings {gap} rad apart");
}
