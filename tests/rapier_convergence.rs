//! The Rapier plant's contact solve converges on every shipped platform: a gentle twist drive
//! with a turn ends at the heading of the no-slip model, with the slip of a soft contact's creep
//! only, and the answer does not depend on the solver's substeps (issue 13; the mechanisms and
//! their fixes are the vendored patches 0011 and 0012, `vendor/README.md`).

mod common;

use mobman::log::{SignalKind, SlipDirection};
use mobman::plant::PlantKind;
use mobman::simulation::{RunOutcome, Scenario};

/// A robot to drive: its URDF (from the repository root), its initial joints, its slip
/// plant's tyre (`cx`, `cy`; none: the report's) and its speeds.
struct Platform {
    name: &'static str,
    urdf: &'static str,
    joints: &'static str,
    tyre: Option<f64>,
    v: f64,
    omega: f64,
}

const PLATFORMS: [Platform; 6] = [
    Platform {
        name: "report_ch3",
        urdf: "urdf/report_ch3.urdf",
        joints: "{}",
        tyre: None,
        v: 0.1,
        omega: 0.3,
    },
    Platform {
        name: "report_ch4",
        urdf: "urdf/report_ch4.urdf",
        joints: "{ arm_shoulder = 0.6155, arm_elbow = -1.2310 }",
        tyre: None,
        v: 0.1,
        omega: 0.3,
    },
    Platform {
        name: "mini_mm",
        urdf: "urdf/mini_mm.urdf",
        joints: "{ joint2 = 0.6, joint3 = 1.3, joint4 = 0.9 }",
        tyre: Some(25.0),
        v: 0.1,
        omega: 0.4,
    },
    Platform {
        name: "big_mm",
        urdf: "urdf/big_mm_description/urdf/big_mm.urdf",
        joints: "{}",
        tyre: Some(2500.0),
        v: 0.2,
        omega: 0.2,
    },
    Platform {
        name: "realistic_mm",
        urdf: "tests/data/realistic_mm.urdf",
        joints: "{}",
        tyre: Some(15.0),
        v: 0.1,
        omega: 0.4,
    },
    Platform {
        name: "tiny_platform",
        urdf: "tests/data/tiny_platform.urdf",
        joints: "{}",
        tyre: Some(10.0),
        v: 0.1,
        omega: 0.5,
    },
];

/// The scenario text of a drive of `p`: straight, a turn from 2 to 5 s, straight, 7 s in all,
/// the twist changed gently (the wheels' rate loop at 2/s), on a floor of μ = 0.8.
fn scenario(p: &Platform) -> String {
    let root = env!("CARGO_MANIFEST_DIR");
    let tyre = p
        .tyre
        .map_or(String::new(), |c| format!("[slip]\ncx = {c}\ncy = {c}\n"));
    format!(
        "name = \"turn_{name}\"\n[robot]\nurdf = \"{root}/{urdf}\"\n[controller]\nkind = \
         \"twist\"\ntwist = [{{ t = 0.0, v = {v} }}, {{ t = 2.0, v = {v}, omega = {omega} }}, \
         {{ t = 5.0, v = {v} }}]\nwheel_bandwidth = 2.0\n[initial]\nbase = [0.0, 0.0, 0.0]\n\
         joints = {joints}\n[simulation]\nduration = 7.0\ncontrol_period = 0.001\nplant_step = \
         0.001\n{tyre}",
        name = p.name,
        urdf = p.urdf,
        v = p.v,
        omega = p.omega,
        joints = p.joints,
    )
}

fn run(p: &Platform, plant: PlantKind, substeps: usize) -> Option<RunOutcome> {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join(format!("{}.toml", p.name));
    std::fs::write(&path, scenario(p)).expect("write");
    let mut s = Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", p.name));
    s.config.plants.rapier.solver_substeps = substeps;
    match s.run(plant, false) {
        Ok(o) => {
            assert_eq!(o.summary.failure, None, "{} on {plant}", p.name);
            Some(o)
        }
        // Only the slip plant may refuse a tyre that does not fit.
        Err(e) if plant == PlantKind::Slip => {
            eprintln!("{} on the slip plant: {e}", p.name);
            None
        }
        Err(e) => panic!("{} on {plant}: {e}", p.name),
    }
}

fn final_yaw(o: &RunOutcome) -> f64 {
    let i = o.schema.index_of_name("base_yaw").expect("base_yaw");
    o.log.rows.last().expect("rows")[i]
}

/// The RMS contact-slip speed over the wheels and the run (its first 0.2 s left out: the robot
/// settles onto its soft contacts).
fn slip_rms(o: &RunOutcome) -> f64 {
    let (mut sum, mut n) = (0.0, 0);
    let columns: Vec<usize> = o
        .schema
        .find(|k| matches!(k, SignalKind::WheelSlip { .. }))
        .map(|(i, _)| i)
        .collect();
    let t = o.schema.index_of(&SignalKind::Time).expect("t");
    for row in o.log.rows.iter().filter(|r| r[t] > 0.2) {
        for &c in &columns {
            sum += row[c] * row[c];
        }
        n += 1;
    }
    (sum / (n.max(1) as f64) / 2.0).sqrt()
}

/// The slip plant's largest friction demand |F| / (μ F_z) over the run.
fn friction_demand(o: &RunOutcome, mu: f64) -> f64 {
    let wheels: Vec<String> = o.schema.torque_joints(mobman::log::JointRole::Wheel);
    let mut demand: f64 = 0.0;
    for w in &wheels {
        let force = |direction| {
            o.schema.index_of(&SignalKind::TyreForce {
                wheel: w.clone(),
                direction,
            })
        };
        let (Some(fx), Some(fy), Some(load)) = (
            force(SlipDirection::Longitudinal),
            force(SlipDirection::Lateral),
            o.schema
                .index_of(&SignalKind::WheelLoad { wheel: w.clone() }),
        ) else {
            continue;
        };
        for row in &o.log.rows[200..] {
            let f = (row[fx] * row[fx] + row[fy] * row[fy]).sqrt();
            demand = demand.max(f / (mu * row[load]));
        }
    }
    demand
}

#[test]
fn every_platform_turns_on_rapier_as_without_slip_at_any_substep_count() {
    let mut table = String::new();
    for p in &PLATFORMS {
        let analytic = run(p, PlantKind::Analytic, 1).expect("analytic");
        let one = run(p, PlantKind::Rapier, 1).expect("rapier");
        let four = run(p, PlantKind::Rapier, 4).expect("rapier");
        let sixteen = run(p, PlantKind::Rapier, 16).expect("rapier");
        let (ya, y1, y4, y16) = (
            final_yaw(&analytic),
            final_yaw(&one),
            final_yaw(&four),
            final_yaw(&sixteen),
        );
        let demand = run(p, PlantKind::Slip, 1).map(|o| friction_demand(&o, 0.8));
        table += &format!(
            "{:14} heading analytic {ya:.5}, rapier 1 / 4 / 16 substeps {y1:.5} / {y4:.5} / \
             {y16:.5}; slip rms {:.2e} / {:.2e} m/s; slip plant's friction demand {demand:?}\n",
            p.name,
            slip_rms(&one),
            slip_rms(&four)
        );
        assert!(
            (ya - 0.0).abs() > 0.5,
            "{}: the drive turns ({ya} rad)",
            p.name
        );
        // Measured: within 0.27 mrad of the no-slip heading, except the 2 kg test robot at
        // 1.2 mrad, whose caster misses the ground plane of its wheels by 0.49 mm, so that
        // Rapier tips it back 5 mrad where the analytic plants keep it level (`mobman check`
        // says so; tests/model_violations.rs).
        assert!(
            (y1 - ya).abs() < 2e-3,
            "{}: {y1} against the no-slip {ya} rad\n{table}",
            p.name
        );
        // The substeps no longer change the answer (patch 0012: the multibody's dynamics stay
        // the step's start through its substeps, as its contacts' jacobians do). The issue asks
        // for one and four within 1 mrad; measured at most 0.11 mrad, and four and sixteen
        // within 0.24 mrad (before 0012 one and four were up to 0.99 mrad apart and one and
        // sixteen 1.36, the heading drifting with the substep count).
        assert!(
            (y1 - y4).abs() < 5e-4 && (y4 - y16).abs() < 5e-4,
            "{}: 1 / 4 / 16 substeps {y1} / {y4} / {y16} rad\n{table}",
            p.name
        );
        // The demand is well inside the cone, so a converged Coulomb contact does not slide.
        if let Some(d) = demand {
            assert!(d < 0.5, "{}: friction demand {d}\n{table}", p.name);
        }
        assert!(
            slip_rms(&one) < 2e-4,
            "{}: slip {}\n{table}",
            p.name,
            slip_rms(&one)
        );
    }
    eprintln!("{table}");
}

#[test]
fn joint_friction_is_the_same_law_on_rapier_as_in_the_model() {
    // big_reach: three wrist joints with 0.05 N m of `<dynamics friction>`, exact Coulomb
    // friction on every plant (implicit, with stiction: the analytic and slip plants'
    // JointResistance, Rapier's capped friction motor), the controller's nominal friction in the
    // direction of its commanded motion. Measured: 2.793, 2.793 and 2.801 mm rms on the
    // analytic, slip and Rapier plants. (With Rapier's motor against a smooth `f tanh(q'/ε)` in
    // the analytic plant, as mobman once had, the two tracked to 16.8 against 3.3 mm.)
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/big_reach.toml");
    let s = Scenario::load(path).expect("loads");
    let analytic = s.run(PlantKind::Analytic, false).expect("runs");
    let rapier = s.run(PlantKind::Rapier, false).expect("runs");
    let (a, r) = (analytic.summary.rms_error, rapier.summary.rms_error);
    assert!(
        (r - a).abs() < 0.05 * a,
        "Rapier {r} m against analytic {a} m"
    );
    assert!(r < 3.5e-3, "Rapier tracks big_reach to {r} m rms");
}

#[test]
fn every_shipped_scenario_passes_the_convergence_check() {
    // `mobman check --scenario S`: the Rapier run at its settings against four times its
    // substeps, over each scenario's first 3 s.
    let files = common::shipped_scenarios();
    let mut table = String::new();
    for path in &files {
        let s = Scenario::load(path).expect("loads");
        let c = mobman::compare::rapier_convergence(&s, Some(3.0)).expect("runs");
        table += &c.text();
        assert!(c.failures.is_empty(), "{table}");
        assert_eq!(c.solver_substeps, [1, 4]);
        assert!(c.platform < LIMIT_PLATFORM, "{table}");
        assert!(c.heading < LIMIT_HEADING, "{table}");
        assert!(
            c.end_effector.is_none_or(|e| e < LIMIT_END_EFFECTOR),
            "{table}"
        );
    }
    eprintln!("{table}");
}

/// Bounds of the convergence check over the shipped scenarios' first 3 s. Measured at most:
/// 1.1 mm, 1.95 mrad and 1.1 mm on the Chapter 3 runs (whose wheels stick and slip), 0.33 mm,
/// 0.14 mrad and 0.32 mm on every other scenario.
const LIMIT_PLATFORM: f64 = 2e-3;
const LIMIT_HEADING: f64 = 3e-3;
const LIMIT_END_EFFECTOR: f64 = 2e-3;

#[test]
fn real_sliding_is_the_tyre_models_difference_only() {
    // `ch5_low_friction` (μ = 0.05): the wheels slide for a second. Rapier's rigid Coulomb contact
    // and the slip plant's Dugoff tyre put the platform up to 1.57 mm apart, about when the
    // wheels grip again (t ≈ 2 s), and not because either is unconverged (before the Rapier
    // plant split its wheels' lateral friction by load, 1.53 mm; then four Rapier substeps gave
    // 1.67 mm, both plants at a 0.2 ms step 1.68 mm). It is the tyre's transient: the slip
    // plant builds its force over a relaxation length σ (the wheel radius, 75 mm, by default)
    // where Coulomb's contact has it at once, and the gap closes with σ. Measured: 1.57 / 0.85 /
    // 0.41 mm at σ = 75 / 20 / 5 mm. At the default σ, over the first 2 s (the slide and the
    // grip), the gap is 0.65 mm rms and 1.51 mm at 2 s.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/ch5_low_friction.toml"
    );
    let mut s = Scenario::load(path).expect("loads");
    s.config.simulation.duration = 3.0;
    let rapier = s.run(PlantKind::Rapier, false).expect("runs");
    let (t, x_rapier) = (
        rapier.log.column("t").expect("t"),
        rapier.log.column("base_x").expect("x"),
    );
    // The slip plant's platform x less Rapier's, every control step.
    let gap = |sigma: Option<f64>| -> Vec<f64> {
        let mut s = s.clone();
        s.config.plants.slip.relaxation_length = sigma;
        let slip = s.run(PlantKind::Slip, false).expect("runs");
        let x = slip.log.column("base_x").expect("x");
        x.iter().zip(&x_rapier).map(|(p, q)| p - q).collect()
    };
    let largest = |d: &[f64]| d.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
    let gaps = gap(None);
    let (default, short, shorter) = (
        largest(&gaps),
        largest(&gap(Some(0.02))),
        largest(&gap(Some(0.005))),
    );
    assert!(default < 1.6e-3, "σ = r: {default} m");
    let first = &gaps[..t.iter().filter(|&&t| t <= 2.0 + 1e-9).count()];
    let rms = (first.iter().map(|d| d * d).sum::<f64>() / first.len() as f64).sqrt();
    let at_two = first.last().map_or(f64::INFINITY, |d| d.abs());
    assert!(
        rms < 1e-3 && at_two < 1.6e-3,
        "over 2 s: {rms} m rms, {at_two} m at 2 s"
    );
    assert!(
        shorter < 0.5e-3 && shorter < short && short < default,
        "gaps {default} / {short} / {shorter} m at σ = r / 20 mm / 5 mm"
    );
}
