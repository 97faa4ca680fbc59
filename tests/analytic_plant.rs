//! The analytic plant: energy conservation without torques, energy change equal to the work
//! done with torques, and the rolling constraint kept along a driven run.

mod common;

use common::{model, Rng};
use mobman::model::Model;
use mobman::nonholonomic::constraint_matrix;
use mobman::plant::{Analytic, PlantError};
use nalgebra::DVector;

fn start(model: &Model, rng: &mut Rng) -> (DVector<f64>, DVector<f64>) {
    let mut q = model.neutral();
    for &c in &model.arm {
        q[c] = rng.uniform(-1.0, 1.0);
    }
    q[2] = rng.uniform(-3.0, 3.0);
    (q, rng.vector(model.nu(), 2.0))
}

#[test]
fn unforced_plant_conserves_energy_over_ten_seconds() {
    let mut rng = Rng::new(11);
    for name in ["report_ch3.urdf", "report_ch4.urdf"] {
        let model = model(name, 9.81);
        let (q, nu) = start(&model, &mut rng);
        let mut plant = Analytic::new(model, q, nu, 1e-3).expect("valid state");
        let e0 = plant.energy();
        let mut worst: f64 = 0.0;
        for _ in 0..10_000 {
            plant.step().expect("step");
            worst = worst.max((plant.energy() - e0).abs());
        }
        let drift = worst / e0.abs();
        assert!(
            drift < 1e-8,
            "{name}: relative energy drift {drift:e} over 10 s"
        );
    }
}

#[test]
fn energy_change_equals_work_done_by_the_torques() {
    let mut rng = Rng::new(12);
    for name in ["report_ch3.urdf", "report_ch4.urdf"] {
        let model = model(name, 9.81);
        let reduced = model.reduced_coordinates.clone();
        let (q, nu) = start(&model, &mut rng);
        let mut plant = Analytic::new(model, q, nu, 1e-3).expect("valid state");
        let e0 = plant.energy();
        let mut work = 0.0;
        let mut magnitude: f64 = 0.0;
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            let torque: Vec<f64> = (0..reduced.len())
                .map(|i| 3.0 * (1.3 * t + i as f64).sin())
                .collect();
            plant.set_torques(&torque).expect("torques");
            let before: Vec<f64> = reduced.iter().map(|&c| plant.q()[c]).collect();
            plant.step().expect("step");
            // Torques are held over the step, so the work is τ · Δq_u exactly.
            for (i, &c) in reduced.iter().enumerate() {
                let dw = torque[i] * (plant.q()[c] - before[i]);
                work += dw;
                magnitude += dw.abs();
            }
        }
        let change = plant.energy() - e0;
        assert!(magnitude > 1.0, "{name}: the torques did work");
        let error = (change - work).abs() / magnitude;
        assert!(
            error < 1e-9,
            "{name}: ΔE = {change}, W = {work}, relative error {error:e}"
        );
    }
}

#[test]
fn rolling_constraint_holds_along_a_driven_run() {
    let model = model("report_ch3.urdf", 9.8);
    let h = model.wheels[0].radius / (2.0 * model.half_axle_width());
    let (right, left) = (model.wheels[0].coordinate, model.wheels[1].coordinate);
    let mut plant = Analytic::new(
        model.clone(),
        model.neutral(),
        DVector::zeros(model.nu()),
        1e-3,
    )
    .expect("valid");
    let mut worst: f64 = 0.0;
    let mut heading_error: f64 = 0.0;
    for k in 0..5000 {
        let t = k as f64 * 1e-3;
        plant
            .set_torques(&[
                2.0 + (t).sin(),
                1.0 - 2.0 * (0.7 * t).cos(),
                5.0 * (2.0 * t).sin(),
            ])
            .expect("torques");
        plant.step().expect("step");
        let a = constraint_matrix(&model, plant.q());
        worst = worst.max((a * plant.v()).abs().max());
        // (3.4): θ = h (q1 − q2), integrated exactly from rest at zero.
        heading_error =
            heading_error.max((plant.q()[2] - h * (plant.q()[right] - plant.q()[left])).abs());
    }
    assert!(worst < 1e-12, "A(q) q' reached {worst:e}");
    assert!(
        heading_error < 1e-10,
        "θ − h(q1 − q2) reached {heading_error:e}"
    );
    assert!(
        plant.q()[0].abs() + plant.q()[1].abs() > 0.1,
        "the robot moved"
    );
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let model = model("report_ch4.urdf", 9.81);
    let q = model.neutral();
    let nu = DVector::zeros(model.nu());
    assert!(matches!(
        Analytic::new(model.clone(), q.clone(), nu.clone(), 0.0),
        Err(PlantError::TimeStep { .. })
    ));
    assert!(matches!(
        Analytic::new(model.clone(), DVector::zeros(2), nu.clone(), 1e-3),
        Err(PlantError::Length { ref what, .. }) if what == "q"
    ));
    let mut bad = q.clone();
    bad[0] = f64::NAN;
    let err = Analytic::new(model.clone(), bad, nu.clone(), 1e-3).expect_err("NaN state");
    assert!(err.to_string().contains("base_x=NaN"), "{err}");
    let mut plant = Analytic::new(model, q, nu, 1e-3).expect("valid");
    assert!(plant.set_torques(&[1.0]).is_err());
    let err = plant
        .set_torques(&[0.0, f64::INFINITY, 0.0, 0.0, 0.0])
        .expect_err("inf torque");
    assert!(err.to_string().contains("left_wheel_joint=inf"), "{err}");
}
