//! Joint damping and dry friction of any size, the same law on every plant (issue 32, item 1):
//! implicit in the velocity, with exact Coulomb friction (`plant::JointResistance` on the
//! analytic and slip plants, Rapier's implicit damping and capped friction motor).
//!
//! Cross-checks, each against something computed another way: a wheel torque below the
//! friction moves nothing (stiction); above it, the robot moves exactly as the frictionless
//! robot driven by the torque less the friction; a damping that is stiff at the step stays
//! stable, loses energy, and converges to the fine-step answer; the three plants agree.

mod common;

use mobman::description::Description;
use mobman::model::Model;
use mobman::plant::{build_plant, PlantKind, PlantSettings, PlantSetup, Sensed};
use nalgebra::DVector;

/// The 1 kg test platform with `<dynamics>` on both wheels.
fn platform_with_wheel_dynamics(damping: f64, friction: f64) -> (tempfile::TempDir, Description) {
    let text = std::fs::read_to_string(common::data("tiny_platform.urdf")).expect("reads");
    let dynamics = format!("<dynamics damping=\"{damping}\" friction=\"{friction}\"/>\n  </joint>");
    let mut out = String::new();
    for (k, part) in text.split("</joint>").enumerate() {
        out += part;
        if part.contains("type=\"continuous\"") {
            out += &dynamics;
        } else if k + 1 < text.split("</joint>").count() {
            out += "</joint>";
        }
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("platform.urdf");
    std::fs::write(&path, out).expect("writes");
    let d = Description::from_urdf_file(&path).expect("loads");
    (dir, d)
}

/// The plant `kind` of `d` at rest, stepped `steps` times at `h` with the wheel torques held;
/// the sensed state at the end.
fn drive(d: &Description, kind: PlantKind, torque: f64, h: f64, steps: usize) -> Sensed {
    let model = Model::new(d);
    let (q0, nu0) = (model.neutral(), DVector::zeros(model.nu()));
    let setup = PlantSetup::new(d, &model, &q0, &nu0, h);
    let mut plant = build_plant(kind, &setup, &PlantSettings::default()).expect("builds");
    // Both wheels forward (the reduced coordinates start with the right and the left wheel).
    let mut torques = vec![0.0; model.nu()];
    for (k, wheel) in model.wheels.iter().enumerate() {
        torques[k] = torque * wheel.forward_sign;
    }
    plant.set_torques(&torques).expect("torques");
    for _ in 0..steps {
        plant.step().expect("steps");
    }
    let mut sensed = Sensed::zeros(&model);
    plant.sense_into(&mut sensed);
    sensed
}

#[test]
fn below_its_friction_a_wheel_sticks_exactly_and_above_it_slides_against_exactly_the_friction() {
    // 0.2 N m of friction on each wheel of a 1 kg robot (its rolling torque at 0.1 m/s² is
    // 0.0033 N m): as stiff as tanh(q'/ε) gets, f / ε = 20 N m s per wheel on 1e-5 kg m².
    let friction = 0.2;
    let (_dir, stiff) = platform_with_wheel_dynamics(0.0, friction);
    let (_free_dir, free) = platform_with_wheel_dynamics(0.0, 0.0);
    for kind in [PlantKind::Analytic, PlantKind::Slip] {
        let held = drive(&stiff, kind, 0.9 * friction, 1e-3, 500);
        let largest = held.nu.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(
            largest < 1e-9,
            "{kind}: a wheel held below its friction turns at {largest} rad/s"
        );
        // 0.05 N m past the friction on each wheel, against the frictionless robot driven by
        // 0.05 N m.
        let sliding = drive(&stiff, kind, friction + 0.05, 1e-3, 500);
        let reference = drive(&free, kind, 0.05, 1e-3, 500);
        let (x, x_ref) = (sliding.q[0], reference.q[0]);
        assert!(x_ref > 0.05, "{kind}: the reference drives ({x_ref} m)");
        assert!(
            (x - x_ref).abs() < 1e-6 * x_ref.max(1e-3),
            "{kind}: past its friction the robot went {x} m, the frictionless one at the torque \
             less the friction {x_ref} m"
        );
    }
}

#[test]
fn a_damping_stiff_at_the_step_is_stable_dissipative_and_converges_with_the_step() {
    // 21.75 N m s/rad on the wheels (a published robot's value) of the 1 kg platform: a time
    // constant of about 5e-7 s on each wheel alone, 500 times below a 1 ms step. Explicit RK4
    // would need 2000 substeps; the implicit law is stable at any step and first order in it.
    let (_dir, d) = platform_with_wheel_dynamics(21.75, 0.0);
    let torque = 0.5;
    let coarse = drive(&d, PlantKind::Analytic, torque, 1e-3, 1000);
    let fine = drive(&d, PlantKind::Analytic, torque, 1e-5, 100_000);
    // The steady wheel rate τ / d, reached within a few of the robot's own time constants.
    let steady = torque / 21.75;
    for s in [&coarse, &fine] {
        assert!(s.nu.iter().all(|v| v.is_finite()));
        assert!(
            (s.nu[0].abs() - steady).abs() < 1e-3 * steady,
            "{} against {steady}",
            s.nu[0]
        );
    }
    let (x, x_fine) = (coarse.q[0], fine.q[0]);
    assert!(
        (x - x_fine).abs() < 2e-3 * x_fine,
        "1 ms: {x} m, 0.01 ms: {x_fine} m"
    );
    // Spinning, unpowered, the wheels stop: friction and damping only take energy.
    let (_dir, lossy) = platform_with_wheel_dynamics(0.01, 0.02);
    let model = Model::new(&lossy);
    let nu0 = DVector::from_column_slice(&[5.0, 5.0]);
    let mut plant =
        mobman::plant::Analytic::new(model.clone(), model.neutral(), nu0, 1e-3).expect("builds");
    let mut energy = plant.energy();
    for _ in 0..3000 {
        plant.step().expect("steps");
        let now = plant.energy();
        assert!(
            now <= energy + 1e-12,
            "energy rose from {energy} to {now} J"
        );
        energy = now;
    }
    assert_eq!(
        plant
            .nu()
            .iter()
            .filter(|v| **v != 0.0 && v.abs() > 1e-12)
            .count(),
        0,
        "{}",
        plant.nu()
    );
}

#[test]
fn the_three_plants_agree_on_stiff_wheel_friction_and_damping() {
    // The published robot's wheel dynamics (damping 21.75, friction 10.48) scaled to the 1 kg
    // platform by its weight (1 / 24): each plant at its default settings, a torque that
    // overcomes the friction, 1 s.
    let (_dir, d) = platform_with_wheel_dynamics(21.75 / 24.0, 10.48 / 24.0);
    let torque = 10.48 / 24.0 + 0.3;
    let runs: Vec<(PlantKind, Sensed)> = PlantKind::ALL
        .iter()
        .map(|&kind| (kind, drive(&d, kind, torque, 1e-3, 1000)))
        .collect();
    let analytic = &runs[0].1;
    // The steady rate is (τ − f) / d = 0.33 rad/s: 11 mm/s on its 33 mm wheels.
    assert!(analytic.q[0] > 5e-3, "it drives: {} m", analytic.q[0]);
    for (kind, s) in &runs[1..] {
        assert!(
            (s.q[0] - analytic.q[0]).abs() < 0.02 * analytic.q[0],
            "{kind}: {} m against the analytic plant's {} m",
            s.q[0],
            analytic.q[0]
        );
    }
}
