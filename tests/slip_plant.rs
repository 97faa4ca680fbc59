//! The slip plant (Chapter 5): Dugoff tyres with a relaxation length on the full model. Each
//! test can fail if the tyre, the loads or the coupling were wrong: convergence to the no-slip
//! model as the tyres stiffen, the friction circle, the work–energy balance, a locked wheel
//! skidding at μ F_z, a wheel spinning on ice, loads against statics, a robot at rest.

mod common;

use mobman::description::Description;
use mobman::model::{center_of_mass, gravity, Data, Model};
use mobman::plant::{dugoff, Plant, PlantKind, PlantSetup, Slip, SlipSettings};
use mobman::simulation::Scenario;
use nalgebra::{DVector, Matrix3, Vector3};
use proptest::prelude::*;

/// The Chapter 4 robot (g = 9.81) in the report's optimal posture, at rest.
fn robot() -> (Description, Model, DVector<f64>) {
    let d = Description::from_urdf_file(common::urdf("report_ch4.urdf")).expect("loads");
    let model = Model::with_gravity(&d, 9.81);
    let mut q0 = model.neutral();
    q0[model.arm[1]] = 0.6155;
    q0[model.arm[2]] = -1.231;
    (d, model, q0)
}

fn slip(
    d: &Description,
    model: &Model,
    q0: &DVector<f64>,
    nu0: &DVector<f64>,
    settings: &SlipSettings,
) -> Slip {
    let setup = PlantSetup::new(d, model, q0, nu0, 1e-3);
    Slip::new(&setup, settings).expect("builds")
}

/// The torques that hold the arm still under gravity at `q` (zero on the wheels).
fn holding_torques(model: &Model, q: &DVector<f64>) -> Vec<f64> {
    let g = gravity(model, &mut Data::new(model), q).clone();
    model
        .reduced_coordinates
        .iter()
        .map(|&c| if model.arm.contains(&c) { g[c] } else { 0.0 })
        .collect()
}

fn scenario_with_stiffness(c: f64, duration: f64) -> Scenario {
    let path = format!("{}/scenarios/ch5_sim1.toml", env!("CARGO_MANIFEST_DIR"));
    let mut s = Scenario::load(path).expect("loads");
    s.config.plants.slip.cx = Some(c);
    s.config.plants.slip.cy = Some(c);
    s.config.simulation.duration = duration;
    s
}

#[test]
fn the_slip_plant_converges_to_the_no_slip_model_as_the_tyres_stiffen() {
    let ideal = scenario_with_stiffness(1.0, 4.0)
        .run(PlantKind::Analytic, false)
        .expect("runs");
    let x = ideal.log.column("base_x").expect("x");
    let mut previous = f64::INFINITY;
    for c in [400.0, 4_000.0, 40_034.0, 400_340.0] {
        let o = scenario_with_stiffness(c, 4.0)
            .run(PlantKind::Slip, false)
            .expect("runs");
        assert_eq!(o.summary.failure, None, "C = {c}");
        let xs = o.log.column("base_x").expect("x");
        let worst = xs
            .iter()
            .zip(&x)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "C = {c}: platform x differs by at most {:.4} mm",
            worst * 1e3
        );
        // The slip, and with it the drift from the ideal plant, falls as 1/C.
        assert!(
            worst < previous / 5.0 && worst > previous / 15.0 || previous.is_infinite(),
            "C = {c}: {worst} m after {previous} m"
        );
        previous = worst;
    }
    assert!(
        previous < 2e-5,
        "at 10 × the report's stiffness: {previous} m"
    );
}

#[test]
fn dugoff_force_never_leaves_the_friction_circle_and_is_linear_at_small_slip() {
    // Small slip: the force is the linear C κ (the (1 + κ) denominator aside).
    let (f, lambda) = dugoff([40.0, -20.0], 40_034.0, 0.8, 300.0);
    assert!(lambda > 1.0);
    let kappa = 40.0 / 40_034.0;
    assert!((f[0] - 40.0 / (1.0 + kappa)).abs() < 1e-12);
    assert!((f[1] + 20.0 / (1.0 + kappa)).abs() < 1e-12);
    // Full slide: the force tends to μ F_z.
    let (f, _) = dugoff([-1e9, 0.0], 40_034.0, 0.8, 300.0);
    assert!((f[0].abs() - 240.0).abs() < 1e-3, "{f:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    #[test]
    fn dugoff_force_is_within_mu_times_the_load(
        fx in -1e7f64..1e7, fy in -1e7f64..1e7, mu in 0.0f64..1.5, load in 0.0f64..2e3
    ) {
        let (f, _) = dugoff([fx, fy], 40_034.0, mu, load);
        prop_assert!(f[0].hypot(f[1]) <= mu * load * (1.0 + 1e-12) + 1e-12);
        prop_assert!(f[0] * fx >= 0.0 && f[1] * fy >= 0.0, "the force keeps the slip's direction");
    }
}

#[test]
fn the_tyre_force_stays_in_the_friction_circle_on_a_slippery_run() {
    let mut s = scenario_with_stiffness(40_034.0, 6.0);
    s.config.plants.slip.mu = 0.05;
    let o = s.run(PlantKind::Slip, false).expect("runs");
    assert_eq!(o.summary.failure, None);
    let mut saturated = 0;
    for wheel in ["right_wheel_joint", "left_wheel_joint"] {
        let load = o.log.column(&format!("load_{wheel}")).expect("load");
        let fx = o.log.column(&format!("force_long_{wheel}")).expect("fx");
        let fy = o.log.column(&format!("force_lat_{wheel}")).expect("fy");
        for i in 0..load.len() {
            let f = fx[i].hypot(fy[i]);
            assert!(
                f <= 0.05 * load[i] * (1.0 + 1e-12),
                "{wheel} at row {i}: {f} N"
            );
            if f > 0.9 * 0.05 * load[i] {
                saturated += 1;
            }
        }
    }
    assert!(
        saturated > 100,
        "the slippery run reaches the friction limit ({saturated} rows)"
    );
}

#[test]
fn the_energy_change_is_the_work_of_the_torques_and_of_the_tyres() {
    let (d, model, q0) = robot();
    let nu0 = DVector::from_column_slice(&[2.0, 1.0, 0.3, 0.0, 0.0]);
    let mut plant = slip(&d, &model, &q0, &nu0, &SlipSettings::report());
    let mut torques = holding_torques(&model, &q0);
    torques[0] += 6.0;
    torques[1] -= 2.0;
    torques[3] += 3.0;
    plant.set_torques(&torques).expect("torques");
    let e0 = plant.energy();
    for _ in 0..2000 {
        plant.step().expect("step");
    }
    let [torque_work, tyre_work] = plant.work();
    let change = plant.energy() - e0;
    println!("ΔE = {change:.6} J, torques {torque_work:.6} J, tyres {tyre_work:.6} J");
    assert!(tyre_work < 0.0, "the tyres take energy out of the robot");
    assert!(
        (change - torque_work - tyre_work).abs() < 1e-6 * torque_work.abs().max(1.0),
        "ΔE = {change}, work {}",
        torque_work + tyre_work
    );
}

#[test]
fn a_locked_wheel_skids_at_mu_times_its_load() {
    let (d, model, q0) = robot();
    // Rolling forward at 1 m/s, then both wheels braked hard (τ = −K φ').
    let r = model.wheels[0].radius;
    let rate = |k: usize| model.wheels[k].forward_sign / r;
    let nu0 = DVector::from_column_slice(&[rate(0), rate(1), 0.0, 0.0, 0.0]);
    let mu = 0.5;
    let settings = SlipSettings {
        mu,
        ..SlipSettings::report()
    };
    let mut plant = slip(&d, &model, &q0, &nu0, &settings);
    let hold = holding_torques(&model, &q0);
    for _ in 0..300 {
        let nu = plant.sense().nu;
        let mut t = hold.clone();
        t[0] = -300.0 * nu[0];
        t[1] = -300.0 * nu[1];
        plant.set_torques(&t).expect("torques");
        plant.step().expect("step");
    }
    let tyres = plant.tyres_now();
    let speed = plant.sense().v[0];
    assert!(speed > 0.3, "still skidding forward at {speed} m/s");
    for t in &tyres {
        let ratio = -t.force[0] / (mu * t.load);
        println!(
            "locked wheel: κ = {:.4}, F_x = {:.3} μ F_z",
            t.slip_ratio, ratio
        );
        assert!(
            t.slip_ratio < -0.98,
            "the wheel is locked: κ = {}",
            t.slip_ratio
        );
        assert!((0.97..=1.0 + 1e-12).contains(&ratio), "F_x = {ratio} μ F_z");
        assert!(t.sliding);
    }
}

#[test]
fn a_wheel_spinning_on_ice_leaves_the_platform_at_rest() {
    let (d, model, q0) = robot();
    let settings = SlipSettings {
        mu: 0.0,
        ..SlipSettings::report()
    };
    let mut plant = slip(&d, &model, &q0, &DVector::zeros(model.nu()), &settings);
    let mut t = holding_torques(&model, &q0);
    t[0] = 1.0;
    plant.set_torques(&t).expect("torques");
    for _ in 0..1000 {
        plant.step().expect("step");
    }
    let s = plant.sense();
    assert!(
        s.q[0].abs() < 1e-12 && s.q[1].abs() < 1e-12 && s.q[2].abs() < 1e-12,
        "the platform moved: {:?}",
        &s.q.as_slice()[..3]
    );
    // The wheel spins up at τ / I_w, its axial inertia.
    let wheel = model.wheels[0].coordinate;
    let axis = match model.bodies[wheel].joint {
        mobman::model::JointModel::Revolute(a) => a.into_inner(),
        mobman::model::JointModel::Prismatic(a) => a.into_inner(),
    };
    let inertia = axis.dot(&(model.bodies[wheel].inertia.rotational * axis));
    let expected = 1.0 / inertia;
    assert!(
        (s.nu[0] - expected).abs() < 1e-9 * expected,
        "{} against {expected} rad/s",
        s.nu[0]
    );
}

/// The wheel and caster loads of three supports from statics alone: vertical balance and the
/// two horizontal moments of the weight at the centre of mass.
fn static_loads(model: &Model, d: &Description, q: &DVector<f64>) -> Vector3<f64> {
    let com = center_of_mass(model, &mut Data::new(model), q);
    let caster = d.zero_poses()[d.roles.casters[0]].translation;
    let points = [model.wheels[0].center, model.wheels[1].center, caster];
    let a = Matrix3::from_fn(|row, k| match row {
        0 => 1.0,
        1 => points[k].x,
        _ => points[k].y,
    });
    let weight = model.total_mass() * 9.81;
    let b = Vector3::new(weight, weight * com.x, weight * com.y);
    a.lu().solve(&b).expect("three supports not on one line")
}

#[test]
fn normal_loads_sum_to_the_weight_and_move_with_the_arm_as_statics_says() {
    let (d, model, q0) = robot();
    let mut caster_loads = Vec::new();
    for (shoulder, elbow) in [(0.6155, -1.231), (0.0, 0.0), (1.2, 0.8)] {
        let mut q = q0.clone();
        q[model.arm[1]] = shoulder;
        q[model.arm[2]] = elbow;
        let mut plant = slip(
            &d,
            &model,
            &q,
            &DVector::zeros(model.nu()),
            &SlipSettings::report(),
        );
        let loads = plant.loads();
        let expected = static_loads(&model, &d, &q);
        let weight = model.total_mass() * 9.81;
        assert!((loads.iter().sum::<f64>() - weight).abs() < 1e-9 * weight);
        for k in 0..3 {
            assert!(
                (loads[k] - expected[k]).abs() < 1e-9 * weight,
                "support {k}: {} N against statics {} N",
                loads[k],
                expected[k]
            );
        }
        caster_loads.push(loads[2]);
    }
    // Stretching the arm forward moves load onto the front caster.
    assert!(caster_loads[1] > caster_loads[0] && caster_loads[0] > caster_loads[2]);
}

#[test]
fn a_robot_at_rest_stays_at_rest() {
    let (d, model, q0) = robot();
    let mut plant = slip(
        &d,
        &model,
        &q0,
        &DVector::zeros(model.nu()),
        &SlipSettings::report(),
    );
    plant
        .set_torques(&holding_torques(&model, &q0))
        .expect("torques");
    for _ in 0..2000 {
        plant.step().expect("step");
    }
    let s = plant.sense();
    let moved =
        s.q.iter()
            .zip(q0.iter())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
    assert!(moved < 1e-9, "moved by {moved}");
}

#[test]
fn traction_is_lost_near_the_coulomb_limit_as_on_the_contact_plant() {
    // As `traction_is_lost_at_the_coulomb_limit` for the Rapier plant: equal wheel torques
    // ramped at 20 N m/s from the hold torques; the no-slip model in lockstep gives the friction
    // each wheel needs, F = (τ − I_w φ'') / r, and Coulomb predicts the loss of traction when F
    // first exceeds μ N. A tyre with slip stiffness saturates gradually (Dugoff's force only tends
    // to μ N as the slip runs away), so traction counts as lost when the tyre delivers less than
    // 95 % of the force the rolling motion needs; that must come within 5 % of the prediction.
    let (d, model, q0) = robot();
    let hold = holding_torques(&model, &q0);
    let wheel = model.wheels[0].coordinate;
    let wheel_inertia = model.bodies[wheel].inertia.rotational[(1, 1)];
    let r = model.wheels[0].radius;
    let dt = 1e-3;
    for mu in [0.2, 0.3] {
        let settings = SlipSettings {
            mu,
            ..SlipSettings::report()
        };
        let zero = DVector::zeros(model.nu());
        let mut plant = slip(&d, &model, &q0, &zero, &settings);
        let mut ideal =
            mobman::plant::Analytic::new(model.clone(), q0.clone(), zero.clone(), dt).expect("ok");
        let (mut predicted, mut measured) = (None, None);
        let mut previous = 0.0;
        for k in 0..4000 {
            let extra = 20.0 * k as f64 * dt;
            let mut t = hold.clone();
            t[0] += extra;
            t[1] += extra;
            plant.set_torques(&t).expect("torques");
            Plant::set_torques(&mut ideal, &t).expect("torques");
            plant.step().expect("step");
            Plant::step(&mut ideal).expect("step");
            let rate = ideal.nu()[0];
            let needed = (t[0] - wheel_inertia * (rate - previous) / dt) / r;
            previous = rate;
            let tyre = plant.tyres_now()[0];
            if k < 50 {
                continue;
            }
            if predicted.is_none() && needed > mu * tyre.load {
                predicted = Some(extra);
            }
            if measured.is_none() && tyre.force[0] < 0.95 * needed {
                measured = Some(extra);
            }
            if predicted.is_some() && measured.is_some() {
                break;
            }
        }
        let predicted = predicted.expect("the no-slip model needs more than μ N eventually");
        let onset = measured.expect("the tyres lose traction eventually");
        let error = onset / predicted - 1.0;
        println!(
            "μ = {mu}: the slip plant loses traction at {onset:.3} N m, Coulomb predicts \
             {predicted:.3} N m ({:+.1} %)",
            100.0 * error
        );
        assert!(
            error.abs() < 0.05,
            "μ = {mu}: {onset} against {predicted} N m"
        );
    }
}

#[test]
fn the_tyre_derived_from_the_robot_drives_every_robot_from_1_to_100_kg_at_a_1_ms_step() {
    // No [slip] table: C = 10 F_z per wheel, substepped where light wheels need it. Each robot
    // drives at 0.1 m/s and then turns; the slip plant stays within a few per cent of the
    // commanded twist, never refuses, and says how many substeps it took.
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = tempfile::tempdir().expect("temp dir");
    for (urdf, joints) in [
        (format!("{root}/tests/data/tiny_platform.urdf"), "{}"),
        (
            format!("{root}/urdf/mini_mm.urdf"),
            "{ joint2 = 0.6, joint3 = 1.3, joint4 = 0.9 }",
        ),
        (
            format!("{root}/tests/data/realistic_mm.urdf"),
            "{ joint2 = 0.3, joint3 = -0.4 }",
        ),
        (
            format!("{root}/urdf/report_ch4.urdf"),
            "{ arm_shoulder = 0.6154797086703874, arm_elbow = -1.2309594173407747 }",
        ),
        (
            format!("{root}/urdf/big_mm_description/urdf/big_mm.urdf"),
            "{ torso_lift_joint = 0.15, shoulder_lift_joint = 0.4, elbow_flex_joint = 1.2, \
             wrist_flex_joint = 0.5 }",
        ),
    ] {
        let text = format!(
            "name = \"derived_tyre\"\n[robot]\nurdf = \"{urdf}\"\n[controller]\nkind = \"twist\"\n\
             twist = [{{ t = 0.0, v = 0.1 }}, {{ t = 1.5, v = 0.1, omega = 0.3 }}]\n\
             [initial]\nbase = [0.0, 0.0, 0.0]\njoints = {joints}\n[simulation]\nduration = 3.0\n\
             control_period = 0.001\nplant_step = 0.001\n"
        );
        let path = dir.path().join("derived_tyre.toml");
        std::fs::write(&path, text).expect("writes");
        let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{urdf}: {e}"));
        let mass = scenario
            .plant(PlantKind::Slip)
            .expect("builds")
            .model()
            .total_mass();
        let outcome = scenario.run(PlantKind::Slip, false).expect("runs");
        assert_eq!(outcome.summary.failure, None, "{urdf}");
        let col = |name: &str| outcome.log.column(name).expect(name);
        let (t, v, w) = (col("t"), col("twist_v"), col("twist_omega"));
        let at = |time: f64| t.iter().position(|&x| x >= time).expect("time");
        let substeps = col("slip_substeps")[0];
        eprintln!(
            "{mass:.1} kg: v {:.4} m/s, ω {:.4} rad/s, {substeps} substeps",
            v[at(1.4)],
            w[at(2.9)]
        );
        assert!(
            (v[at(1.4)] - 0.1).abs() < 5e-3,
            "{urdf}: v = {}",
            v[at(1.4)]
        );
        assert!(
            (w[at(2.9)] - 0.3).abs() < 0.03,
            "{urdf}: ω = {}",
            w[at(2.9)]
        );
        let most = mobman::plant::MAX_RK4_SUBSTEPS as f64;
        assert!((1.0..=most).contains(&substeps), "{urdf}: {substeps}");
    }
}

#[test]
fn light_wheels_take_one_substep_with_the_implicit_damper_and_agree_with_a_fine_explicit_step() {
    // The published TurtleBot3 Burger (1 kg, 33 mm wheels of 1.8e-5 kg m²): its default
    // tyre's carcass damper, made to damp the platform, spins the wheels at a rate that RK4
    // needs two substeps a 1 ms step for. The damper is then solved implicitly at one substep
    // (damper.rs); a 0.1 ms step integrates it explicitly. Measured: 0.11 mm and 0.003 mrad
    // apart after the 3.5 s drive and turn (explicitly at 1 ms, two substeps: 2.5e-5 mm):
    // backward Euler's first-order error on the stiff mode, for half the work.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/published/scenarios/turtlebot3_burger_drive.toml"
    );
    let coarse = Scenario::load(path).expect("loads");
    let mut fine = coarse.clone();
    fine.set_plant_step(1e-4)
        .expect("divides the control period");
    let runs = [&coarse, &fine].map(|s| s.run(PlantKind::Slip, false).expect("runs"));
    let last = |o: &mobman::simulation::RunOutcome, c: &str| {
        *o.log.column(c).expect(c).last().expect("rows")
    };
    assert_eq!(last(&runs[0], "slip_substeps"), 1.0, "implicit at 1 ms");
    assert_eq!(last(&runs[1], "slip_substeps"), 1.0, "explicit at 0.1 ms");
    let apart = (last(&runs[0], "base_x") - last(&runs[1], "base_x"))
        .hypot(last(&runs[0], "base_y") - last(&runs[1], "base_y"));
    let heading = (last(&runs[0], "base_yaw") - last(&runs[1], "base_yaw")).abs();
    assert!(last(&runs[1], "base_x") > 0.4, "it drives");
    assert!(
        apart < 5e-4 && heading < 1e-3,
        "{apart} m, {heading} rad apart"
    );
}

#[test]
fn the_published_stretch_without_its_wheel_dynamics_stays_stable_on_the_slip_and_rapier_plants() {
    // Its 5.1e-5 kg m² wheels on the default tyre with nothing else to damp them: the implicit
    // damper takes two substeps (one, at ω h = 0.95 on the carcass spring, diverged in 0.14 s).
    // Measured: the drive and turn end 0.84 mm and 3.3 mrad from the analytic plant.
    let root = env!("CARGO_MANIFEST_DIR");
    let folder = format!("{root}/tests/published/stretch_re2/RE2V0");
    let text = std::fs::read_to_string(format!(
        "{folder}/stretch_description_RE2V0_tool_stretch_gripper.urdf"
    ))
    .expect("reads");
    let stripped = text
        .replace(
            "<dynamics damping=\"21.75\" friction=\"10.48\" spring_reference=\"0\" \
             spring_stiffness=\"0\"/>",
            "",
        )
        .replace("\"./meshes/", &format!("\"{folder}/meshes/"));
    assert!(
        !stripped.contains("<dynamics"),
        "the wheels' dynamics removed"
    );
    let dir = tempfile::tempdir().expect("temp dir");
    let urdf = dir.path().join("stretch.urdf");
    std::fs::write(&urdf, stripped).expect("writes");
    let scenario_text = std::fs::read_to_string(format!(
        "{root}/tests/published/scenarios/stretch_re2_drive.toml"
    ))
    .expect("reads")
    .replace(
        "../stretch_re2/RE2V0/stretch_description_RE2V0_tool_stretch_gripper.urdf",
        &urdf.display().to_string(),
    );
    let file = dir.path().join("drive.toml");
    std::fs::write(&file, scenario_text).expect("writes");
    let s = Scenario::load(&file).expect("loads");
    let slip = s.run(PlantKind::Slip, false).expect("runs");
    let analytic = s.run(PlantKind::Analytic, false).expect("runs");
    assert_eq!(slip.summary.failure, None);
    let last = |o: &mobman::simulation::RunOutcome, c: &str| {
        *o.log.column(c).expect(c).last().expect("rows")
    };
    assert_eq!(last(&slip, "slip_substeps"), 2.0);
    let apart = (last(&slip, "base_x") - last(&analytic, "base_x"))
        .hypot(last(&slip, "base_y") - last(&analytic, "base_y"));
    let heading = (last(&slip, "base_yaw") - last(&analytic, "base_yaw")).abs();
    assert!(apart < 0.01 && heading < 0.005, "{apart} m, {heading} rad");
    // And the Rapier plant under the default controller: its derived acceleration limit keeps
    // the light wheels from diverging (with the limit the effort bound alone gave, 2582 m/s²,
    // the wheel rate reached 4.1e4 rad/s in 7 ms). Measured: 0.33 mm and 0.2 mrad apart.
    let rapier = s.run(PlantKind::Rapier, false).expect("runs");
    assert_eq!(rapier.summary.failure, None);
    let apart = (last(&rapier, "base_x") - last(&analytic, "base_x"))
        .hypot(last(&rapier, "base_y") - last(&analytic, "base_y"));
    assert!(apart < 0.01, "Rapier {apart} m from the analytic plant");
}
