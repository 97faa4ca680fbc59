//! The general model against the report's closed forms (docs/ERRATA.md), on many random states.

mod common;

use common::{model, scale_of, Rng};
use mobman::model::{coriolis_matrix, crba, gravity, Data};
use mobman::nonholonomic::{reduced_dynamics, ReducedData};
use mobman::report::{chapter3, chapter4};
use nalgebra::{DVector, Vector3};

#[test]
fn chapter3_general_reduced_model_equals_closed_form() {
    let model = model("report_ch3.urdf", 9.8);
    assert_eq!(
        model.reduced_names,
        ["right_wheel_joint", "left_wheel_joint", "arm_pitch"]
    );
    let params = chapter3::Parameters::report();
    let mut data = Data::new(&model);
    let mut reduced = ReducedData::new(&model);
    let mut rng = Rng::new(3);
    for _ in 0..500 {
        let mut q = rng.vector(model.nv(), 3.0);
        q[5] = rng.uniform(-1.5, 1.5);
        let nu = rng.vector(model.nu(), 4.0);
        reduced_dynamics(&model, &mut data, &mut reduced, &q, &nu);
        let (m, n, g) = params.reduced_model(q[5], &Vector3::new(nu[0], nu[1], nu[2]));
        let m_scale = scale_of(m.iter(), 1e-12);
        for i in 0..3 {
            for j in 0..3 {
                let err = (reduced.mass_matrix[(i, j)] - m[(i, j)]).abs() / m_scale;
                assert!(
                    err < 1e-10,
                    "M[{i}{j}]: general {} closed {} at q={q:?}",
                    reduced.mass_matrix[(i, j)],
                    m[(i, j)]
                );
            }
        }
        let b = n + g;
        let b_scale = scale_of(b.iter(), 1e-9);
        for i in 0..3 {
            let err = (reduced.bias[i] - b[i]).abs() / b_scale;
            assert!(
                err < 1e-10,
                "N+G[{i}]: general {} closed {} (rel {err:e})",
                reduced.bias[i],
                b[i]
            );
        }
    }
}

#[test]
fn chapter3_report_parameters_reduce_to_errata_without_axial_inertia() {
    // I_a = 0 must give ERRATA's printed-corrected entries exactly; spot-check M12 and N3.
    let mut p = chapter3::Parameters::report();
    p.link_axial_inertia = 0.0;
    let q3: f64 = 0.3;
    let qd = Vector3::new(1.0, -0.5, 0.7);
    let (m, n, _) = p.reduced_model(q3, &qd);
    let h = p.h();
    let ip = p.platform_inertia + p.platform_mass * p.d2 * p.d2;
    let m12 = h
        * h
        * ((p.platform_mass + p.link_mass) * p.d1 * p.d1
            - ip
            - 2.0 * p.wheel_diametral_inertia
            - p.link_mass * p.d3 * p.d3
            - 2.0 * p.link_mass * p.d3 * p.link_com * q3.cos()
            - p.link_inertia * q3.cos().powi(2));
    assert!((m[(0, 1)] - m12).abs() < 1e-15);
    let s = p.link_inertia * (2.0 * q3).sin() + 2.0 * p.link_mass * p.d3 * p.link_com * q3.sin();
    let theta_d = h * (qd[0] - qd[1]);
    assert!((n[2] - 0.5 * s * theta_d * theta_d).abs() < 1e-15);
}

/// The arm block of the general model with the platform held still.
fn arm_terms(
    model: &mobman::model::Model,
    data: &mut Data,
    q_arm: &Vector3<f64>,
    qd_arm: &Vector3<f64>,
) -> (nalgebra::Matrix3<f64>, nalgebra::Matrix3<f64>, Vector3<f64>) {
    let arm = model.arm.clone();
    let mut q = DVector::zeros(model.nv());
    let mut v = DVector::zeros(model.nv());
    for k in 0..3 {
        q[arm[k]] = q_arm[k];
        v[arm[k]] = qd_arm[k];
    }
    let m_full = crba(model, data, &q).clone();
    let c_full = coriolis_matrix(model, data, &q, &v).clone();
    let g_full = gravity(model, data, &q).clone();
    let m = nalgebra::Matrix3::from_fn(|i, j| m_full[(arm[i], arm[j])]);
    let c = nalgebra::Matrix3::from_fn(|i, j| c_full[(arm[i], arm[j])]);
    let g = Vector3::from_fn(|i, _| g_full[arm[i]]);
    (m, c, g)
}

#[test]
fn chapter4_regressor_equals_general_model() {
    let model = model("report_ch4.urdf", 9.8);
    assert_eq!(model.arm.len(), 3);
    let arm = chapter4::Arm::report();
    let a = arm.parameters();
    let mut data = Data::new(&model);
    let mut rng = Rng::new(4);
    for _ in 0..500 {
        let q = Vector3::new(
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-2.5, 2.5),
        );
        let qd = Vector3::new(
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
        );
        let qr_d = Vector3::new(
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
        );
        let qr_dd = Vector3::new(
            rng.uniform(-5.0, 5.0),
            rng.uniform(-5.0, 5.0),
            rng.uniform(-5.0, 5.0),
        );
        let (m, c, g) = arm_terms(&model, &mut data, &q, &qd);
        let general = m * qr_dd + c * qr_d + g;
        let closed = arm.regressor(&q, &qd, &qr_d, &qr_dd) * a;
        let s = scale_of(general.iter(), 1e-9);
        for i in 0..3 {
            assert!(
                (general[i] - closed[i]).abs() / s < 1e-10,
                "row {i}: general {} regressor {} at q={q:?}",
                general[i],
                closed[i]
            );
        }
        let mc = arm.mass_matrix(&q);
        assert!((m - mc).abs().max() < 1e-10 * scale_of(mc.iter(), 1e-9));
        assert!((g - arm.gravity_torque(&q)).abs().max() < 1e-10 * scale_of(g.iter(), 1.0));
    }
}

#[test]
fn chapter4_report_parameter_vector() {
    let mut arm = chapter4::Arm::report();
    arm.axial_inertia = [0.0, 0.0];
    let a = arm.parameters();
    let expected = [0.15, 0.25, 0.25, 0.8, 0.4, 9.8, 19.6, 9.8, 0.0, 0.0];
    for (x, e) in a.iter().zip(expected) {
        assert!((x - e).abs() < 1e-12, "{x} vs {e}");
    }
}
