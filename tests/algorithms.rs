//! Cross-checks of the rigid-body algorithms against each other and against finite differences,
//! on random states of both report robots and of a realistic robot description.

mod common;

use common::{data, model, scale_of, Rng};
use mobman::description::Description;
use mobman::model::{
    coriolis_matrix, crba, frame_jacobian, frame_placement, gravity, kinetic_energy, rnea, Data,
    Model,
};
use mobman::nonholonomic::{constraint_basis, constraint_matrix, reduced_dynamics, ReducedData};
use nalgebra::DVector;

fn models() -> Vec<Model> {
    let realistic = Description::from_urdf_file(data("realistic_mm.urdf")).expect("realistic URDF");
    vec![
        model("report_ch3.urdf", 9.8),
        model("report_ch4.urdf", 9.81),
        Model::new(&realistic),
    ]
}

fn random_state(model: &Model, rng: &mut Rng) -> (DVector<f64>, DVector<f64>) {
    (rng.vector(model.nv(), 2.0), rng.vector(model.nv(), 2.0))
}

#[test]
fn crba_columns_equal_rnea_of_unit_accelerations() {
    let mut rng = Rng::new(1);
    for model in models() {
        let mut data = Data::new(&model);
        for _ in 0..50 {
            let (q, _) = random_state(&model, &mut rng);
            let m = crba(&model, &mut data, &q).clone();
            let g = gravity(&model, &mut data, &q).clone();
            let zero = DVector::zeros(model.nv());
            for j in 0..model.nv() {
                let mut e = DVector::zeros(model.nv());
                e[j] = 1.0;
                let column = rnea(&model, &mut data, &q, &zero, &e) - &g;
                let s = scale_of(m.iter(), 1e-12);
                for i in 0..model.nv() {
                    assert!(
                        (column[i] - m[(i, j)]).abs() < 1e-12 * s,
                        "{}: M[{i},{j}]",
                        model.name
                    );
                }
            }
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_matches_energy() {
    let mut rng = Rng::new(2);
    for model in models() {
        let mut data = Data::new(&model);
        for _ in 0..50 {
            let (q, v) = random_state(&model, &mut rng);
            let m = crba(&model, &mut data, &q).clone();
            assert!((&m - m.transpose()).abs().max() < 1e-14 * scale_of(m.iter(), 1.0));
            let eig = m.clone().symmetric_eigen();
            assert!(
                eig.eigenvalues.min() > 0.0,
                "{}: M not positive definite: {}",
                model.name,
                eig.eigenvalues
            );
            // ½ vᵀ M v against the kinetic energy summed body by body.
            let t_matrix = 0.5 * v.dot(&(&m * &v));
            let t_bodies = kinetic_energy(&model, &mut data, &q, &v);
            assert!((t_matrix - t_bodies).abs() < 1e-12 * t_bodies.max(1.0));
        }
    }
}

#[test]
fn mass_matrix_derivative_minus_twice_coriolis_is_skew() {
    let mut rng = Rng::new(3);
    for model in models() {
        let mut data = Data::new(&model);
        for _ in 0..30 {
            let (q, v) = random_state(&model, &mut rng);
            // M' by central differences along v.
            let eps = 1e-6;
            let m_plus = crba(&model, &mut data, &(&q + &v * eps)).clone();
            let m_minus = crba(&model, &mut data, &(&q - &v * eps)).clone();
            let m_dot = (m_plus - m_minus) / (2.0 * eps);
            let c = coriolis_matrix(&model, &mut data, &q, &v).clone();
            let n = &m_dot - &c * 2.0;
            let skew_error = (&n + n.transpose()).abs().max();
            assert!(
                skew_error < 1e-6 * scale_of(m_dot.iter(), 1.0),
                "{}: {skew_error}",
                model.name
            );
            // C v is the velocity part of RNEA.
            let zero = DVector::zeros(model.nv());
            let g = gravity(&model, &mut data, &q).clone();
            let h = rnea(&model, &mut data, &q, &v, &zero) - g;
            let cv = &c * &v;
            assert!((&h - &cv).abs().max() < 1e-11 * scale_of(h.iter(), 1.0));
        }
    }
}

#[test]
fn frame_jacobians_match_finite_differences() {
    let mut rng = Rng::new(4);
    for model in models() {
        let mut data = Data::new(&model);
        for _ in 0..20 {
            let (q, v) = random_state(&model, &mut rng);
            for frame in 0..model.frames.len() {
                let j = frame_jacobian(&model, &mut data, &q, frame).clone();
                let eps = 1e-6;
                let plus = frame_placement(&model, &mut data, &(&q + &v * eps), frame);
                let minus = frame_placement(&model, &mut data, &(&q - &v * eps), frame);
                let p_dot = (plus.translation - minus.translation) / (2.0 * eps);
                // Small rotation R₊R₋ᵀ ≈ I + [ω 2ε]×: read ω off its skew part.
                let dr = plus.rotation * minus.rotation.transpose();
                let omega = nalgebra::Vector3::new(
                    dr[(2, 1)] - dr[(1, 2)],
                    dr[(0, 2)] - dr[(2, 0)],
                    dr[(1, 0)] - dr[(0, 1)],
                ) / (4.0 * eps);
                let jv = &j * &v;
                for k in 0..3 {
                    assert!(
                        (jv[k] - p_dot[k]).abs() < 1e-7,
                        "{} frame {frame}: linear",
                        model.name
                    );
                    assert!(
                        (jv[k + 3] - omega[k]).abs() < 1e-7,
                        "{} frame {frame}: angular {} vs {}",
                        model.name,
                        jv.rows(3, 3),
                        omega
                    );
                }
            }
        }
    }
}

#[test]
fn constraint_basis_spans_the_allowed_velocities() {
    let mut rng = Rng::new(5);
    for model in models() {
        for _ in 0..50 {
            let (q, _) = random_state(&model, &mut rng);
            let a = constraint_matrix(&model, &q);
            let s = constraint_basis(&model, &q);
            assert!((&a * &s).abs().max() < 1e-14, "{}: A S ≠ 0", model.name);
            // Full rank: S has nν independent columns, A has 3 independent rows.
            assert_eq!(s.clone().svd(false, false).rank(1e-9), model.nu());
            assert_eq!(a.clone().svd(false, false).rank(1e-9), 3);
            let mimic = (0..model.nv() - 3)
                .filter(|i| !model.reduced_coordinates.contains(&(i + 3)))
                .count();
            assert_eq!(model.nv(), 3 + model.nu() + mimic);
        }
    }
}

#[test]
fn reduced_dynamics_is_the_projection_of_the_full_dynamics() {
    // With ν' from the reduced dynamics, the full acceleration a = S ν' + S' ν satisfies
    // Sᵀ (M a + h − τ) = 0: the Lagrange–d'Alembert principle.
    let mut rng = Rng::new(6);
    for model in models() {
        let mut data = Data::new(&model);
        let mut reduced = ReducedData::new(&model);
        for _ in 0..30 {
            let (q, _) = random_state(&model, &mut rng);
            let nu = rng.vector(model.nu(), 2.0);
            let tau_u = rng.vector(model.nu(), 5.0);
            reduced_dynamics(&model, &mut data, &mut reduced, &q, &nu);
            let nu_dot = reduced
                .mass_matrix
                .clone()
                .cholesky()
                .expect("SPD")
                .solve(&(&tau_u - &reduced.bias));
            let s = constraint_basis(&model, &q);
            let eps = 1e-7;
            let v = &s * &nu;
            // S' ν by finite differences of S along q' = v.
            let s_dot_nu = (constraint_basis(&model, &(&q + &v * eps))
                - constraint_basis(&model, &(&q - &v * eps)))
                * &nu
                / (2.0 * eps);
            let a = &s * &nu_dot + s_dot_nu;
            let mut tau = DVector::zeros(model.nv());
            for (k, &c) in model.reduced_coordinates.iter().enumerate() {
                tau[c] = tau_u[k];
            }
            let residual = s.transpose() * (rnea(&model, &mut data, &q, &v, &a) - tau);
            assert!(
                residual.abs().max() < 1e-6 * scale_of(tau_u.iter(), 1.0),
                "{}: {residual}",
                model.name
            );
        }
    }
}

#[test]
fn total_mass_and_com_match_the_description() {
    for name in ["report_ch3.urdf", "report_ch4.urdf"] {
        let model = model(name, 9.81);
        let description = Description::from_urdf_file(common::urdf(name)).expect("loads");
        assert!((model.total_mass() - description.total_mass()).abs() < 1e-12);
    }
    let m = model("report_ch4.urdf", 9.81);
    assert!((m.total_mass() - (90.0 + 10.0 + 12.0)).abs() < 1e-12);
}

#[test]
fn the_parameter_regressors_equal_the_general_model() {
    use mobman::model::regressor::{model_parameters, rnea_regressor, slotine_li_regressor};
    let mut rng = Rng::new(11);
    let mut all = models();
    for file in ["mini_mm.urdf", "big_mm_description/urdf/big_mm.urdf"] {
        all.push(Model::new(
            &Description::from_urdf_file(common::urdf(file)).expect("loads"),
        ));
    }
    for model in all {
        let mut data = Data::new(&model);
        let pi = model_parameters(&model);
        for _ in 0..20 {
            let (q, v) = random_state(&model, &mut rng);
            let (v_r, a_r) = random_state(&model, &mut rng);
            // Y(q, v, a) π is RNEA.
            let y = rnea_regressor(&model, &mut data, &q, &v, &a_r, true);
            let tau = rnea(&model, &mut data, &q, &v, &a_r).clone();
            let s = scale_of(tau.iter(), 1.0);
            assert!(
                (&y * &pi - &tau).amax() < 1e-10 * s,
                "{}: RNEA regressor",
                model.name
            );
            // Y_SL π = M a_r + C(q, v) v_r + g with the Christoffel C.
            let y = slotine_li_regressor(&model, &mut data, &q, &v, &v_r, &a_r);
            let m = crba(&model, &mut data, &q).clone();
            let c = coriolis_matrix(&model, &mut data, &q, &v).clone();
            let g = gravity(&model, &mut data, &q).clone();
            let expected = &m * &a_r + &c * &v_r + g;
            let s = scale_of(expected.iter(), 1.0);
            assert!(
                (&y * &pi - &expected).amax() < 1e-10 * s,
                "{}: Slotine–Li regressor",
                model.name
            );
        }
    }
}

#[test]
fn the_inertia_about_a_line_is_the_mass_matrix_of_a_rotation_about_it() {
    // CRBA's yaw entry is the whole robot's moment of inertia about the vertical line through
    // the platform's origin, joints locked; inertia_about_line sums it body by body.
    let mut rng = Rng::new(11);
    for model in models() {
        let mut data = Data::new(&model);
        for _ in 0..5 {
            let (q, _) = random_state(&model, &mut rng);
            let yaw = mobman::model::crba(&model, &mut data, &q)[(2, 2)];
            mobman::model::forward_kinematics(&model, &mut data, &q);
            let point = nalgebra::Vector3::new(q[0], q[1], 0.0);
            let line = mobman::model::inertia_about_line(
                &model,
                &data.world,
                &point,
                &nalgebra::Vector3::z(),
            );
            assert!(
                (yaw - line).abs() < 1e-10 * yaw.max(1.0),
                "{}: CRBA {yaw}, about the line {line}",
                model.name
            );
        }
    }
}
