//! The Rapier plant: the same masses as the description, exact joint torque motors, sensors
//! read from the multibody state, and rolling that matches the no-slip model.

mod common;

use mobman::description::Description;
use mobman::model::{crba, Data, Model};
use mobman::plant::{Plant, Rapier, RapierSettings};
use nalgebra::{DMatrix, DVector};

/// A Rapier plant of `model` at rest at `q0`, dt = 1 ms.
fn rapier_at(
    d: &Description,
    model: &Model,
    q0: &DVector<f64>,
    settings: &RapierSettings,
) -> Rapier {
    common::rapier(d, model, q0, &DVector::zeros(model.nu()), 1e-3, settings)
}

fn robot(name: &str) -> (Description, Model) {
    let d = Description::from_urdf_file(common::urdf(name)).expect("loads");
    let m = Model::with_gravity(&d, 9.81);
    (d, m)
}

#[test]
fn every_body_has_the_description_mass_com_and_inertia() {
    for name in ["report_ch3.urdf", "report_ch4.urdf"] {
        let (d, model) = robot(name);
        let mut plant = rapier_at(&d, &model, &model.neutral(), &RapierSettings::default());
        plant.step().expect("step"); // Rapier assembles mass properties in its first step
        let mut total = 0.0;
        for i in 2..model.nv() {
            let (mass, com, inertia) = plant.body_mass_properties(i).expect("body");
            let b = &model.bodies[i].inertia;
            assert!(
                (mass - b.mass).abs() < 1e-12 * b.mass,
                "{name} body {i}: mass"
            );
            assert!(
                (com - b.com()).norm() < 1e-12,
                "{name} body {i}: centre of mass"
            );
            assert!(
                (inertia - b.inertia_about_com()).abs().max() < 1e-10,
                "{name} body {i}: inertia {inertia} vs {}",
                b.inertia_about_com()
            );
            total += mass;
        }
        assert!((total - d.total_mass()).abs() < 1e-9);
    }
}

#[test]
fn joint_torque_motors_are_exact() {
    // Platform held fixed, no gravity: from rest, one step of a torque τ on one joint gives
    // q'' = M⁻¹ τ with M the joint block of the analytic model's CRBA. The step is 1 µs so that
    // the velocity-product terms that grow within the step stay below 1e-12.
    let (d, model) = robot("report_ch4.urdf");
    let mut q0 = model.neutral();
    q0[model.arm[1]] = 0.4;
    q0[model.arm[2]] = -0.9;
    let joints: Vec<usize> = (3..model.nv()).collect();
    let mut m0 = Model::with_gravity(&d, 0.0);
    m0.gravity = nalgebra::Vector3::zeros();
    let mut data = Data::new(&m0);
    let m_full = crba(&m0, &mut data, &q0).clone();
    let m_joints = DMatrix::from_fn(joints.len(), joints.len(), |a, b| {
        m_full[(joints[a], joints[b])]
    });
    let settings = RapierSettings {
        fixed_base: true,
        ..RapierSettings::default()
    };
    let dt = 1e-6;
    for (k, name) in model.reduced_names.clone().iter().enumerate() {
        let mut plant = common::rapier(&d, &m0, &q0, &DVector::zeros(model.nu()), dt, &settings);
        let mut tau = vec![0.0; model.nu()];
        tau[k] = 2.5;
        plant.set_torques(&tau).expect("torques");
        plant.step().expect("step");
        let v = plant.sense().v;
        let coordinate = model.reduced_coordinates[k];
        let mut tau_joints = DVector::zeros(joints.len());
        tau_joints[coordinate - 3] = 2.5;
        let predicted = m_joints
            .clone()
            .lu()
            .solve(&tau_joints)
            .expect("invertible");
        for (a, &c) in joints.iter().enumerate() {
            let measured = v[c] / dt;
            let scale = predicted.abs().max();
            assert!(
                (measured - predicted[a]).abs() < 1e-9 * scale,
                "torque on {name}: q''[{}] = {measured}, predicted {}",
                model.coordinate_names[c],
                predicted[a]
            );
        }
    }
}

#[test]
fn standing_robot_carries_its_weight_and_stays_put() {
    let (d, model) = robot("report_ch4.urdf");
    let mut q0 = model.neutral();
    q0[model.arm[1]] = 0.6155;
    q0[model.arm[2]] = -1.231;
    let mut plant = common::rapier(
        &d,
        &model,
        &q0,
        &DVector::zeros(model.nu()),
        1e-3,
        &RapierSettings {
            fixed_base: false,
            ..Default::default()
        },
    );
    // Hold the arm with the gravity torques of the analytic model.
    let mut data = Data::new(&model);
    let g = mobman::model::gravity(&model, &mut data, &q0).clone();
    let tau: Vec<f64> = model.reduced_coordinates.iter().map(|&c| g[c]).collect();
    plant.set_torques(&tau).expect("torques");
    for _ in 0..1000 {
        plant.step().expect("step");
    }
    let (right, left, others) = plant.ground_loads();
    let weight = model.total_mass() * 9.81;
    assert!(
        ((right + left + others) - weight).abs() < 1e-3 * weight,
        "loads {right} + {left} + {others} against {weight}"
    );
    assert!(
        (right - left).abs() < 1e-5 * weight,
        "symmetric loads {right} {left}"
    );
    let s = plant.sense();
    assert!(
        s.q[0].abs() < 1e-4 && s.q[1].abs() < 1e-4,
        "drifted to {} {}",
        s.q[0],
        s.q[1]
    );
    assert!(
        (plant.base_height() - model.base_height).abs() < 2e-3,
        "base height {}",
        plant.base_height()
    );
}

#[test]
fn sensed_rates_are_the_derivatives_of_the_sensed_coordinates() {
    let (d, model) = robot("report_ch4.urdf");
    let mut plant = rapier_at(&d, &model, &model.neutral(), &RapierSettings::default());
    plant
        .set_torques(&[3.0, 2.0, 0.5, 20.0, 5.0])
        .expect("torques");
    let mut previous = plant.sense();
    for step in 0..500 {
        plant.step().expect("step");
        let now = plant.sense();
        // Rapier integrates positions with the substeps' velocities (symplectic Euler), so the
        // difference quotient lies between the rates at the two ends of the step, up to an offset:
        // the rates Rapier reports after a step are not exactly those it integrated with (its
        // velocity after the stabilization pass). Measured: at most 3.7e-4 rad/s, on arm_yaw.
        let fd = (&now.q - &previous.q) / 1e-3;
        // The first steps settle the robot onto its contacts: position corrections, not motion.
        for i in (0..model.nv()).filter(|_| step >= 10) {
            let (lo, hi) = (previous.v[i].min(now.v[i]), previous.v[i].max(now.v[i]));
            let slack = 0.1 * (hi - lo) + 5e-4;
            assert!(
                fd[i] >= lo - slack && fd[i] <= hi + slack,
                "step {step}: {}: dq/dt {} outside [{lo}, {hi}]",
                model.coordinate_names[i],
                fd[i]
            );
        }
        previous = now;
    }
}
