//! The task-space controller: the report's Chapter 3 law on the Chapter 3 robot, and exact
//! task accelerations on robots with four- to eight-joint arms (redundant, with the null space).

mod common;

use common::{urdf, Rng};
use mobman::controller::{
    Controller, IoLinearization, IoLinearizationGains, TaskSpace, TaskSpaceGains, Weighting,
};
use mobman::description::Description;
use mobman::model::{frame_accelerations, frame_jacobian, Data, Model};
use mobman::nonholonomic::{reduced_dynamics, velocity_from_reduced_into, ReducedData};
use mobman::plant::Sensed;
use mobman::trajectory::Desired;
use nalgebra::{DVector, Vector3};

fn sensed(model: &Model, rng: &mut Rng) -> Sensed {
    let mut q = rng.vector(model.nv(), 1.0);
    model.apply_mimic(&mut q);
    let nu = rng.vector(model.nu(), 1.0);
    let mut v = DVector::zeros(model.nv());
    velocity_from_reduced_into(model, &q, &nu, &mut v);
    Sensed {
        time: 0.0,
        q,
        v,
        nu,
    }
}

fn desired(rng: &mut Rng) -> Desired {
    Desired {
        position: Vector3::new(
            rng.uniform(0.5, 1.5),
            rng.uniform(-0.5, 0.5),
            rng.uniform(0.3, 0.8),
        ),
        velocity: Vector3::new(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), 0.0),
        acceleration: Vector3::new(rng.uniform(-0.1, 0.1), 0.0, rng.uniform(-0.1, 0.1)),
    }
}

#[test]
fn on_the_chapter3_robot_it_is_the_reports_law_to_1e_9() {
    let d = Description::from_urdf_file(urdf("report_ch3.urdf")).unwrap();
    let model = Model::with_gravity(&d, 9.8);
    let mut rng = Rng::new(31);
    let mut compared = 0;
    for weighting in [Weighting::Inertia, Weighting::Identity] {
        for _ in 0..200 {
            let s = sensed(&model, &mut rng);
            let goal = desired(&mut rng);
            let mut report =
                IoLinearization::new(model.clone(), IoLinearizationGains::default()).unwrap();
            let gains = TaskSpaceGains {
                weighting,
                ..TaskSpaceGains::default()
            };
            let mut general = TaskSpace::new(model.clone(), gains).unwrap();
            let (a, b) = (
                report.control(&s, &goal, 1e-3),
                general.control(&s, &goal, 1e-3),
            );
            assert_eq!(a.is_ok(), b.is_ok(), "both refuse the same singular states");
            let (Ok(a), Ok(b)) = (a, b) else {
                continue;
            };
            compared += 1;
            let scale = a.amax().max(1.0);
            assert!(
                (&a - &b).amax() < 1e-9 * scale,
                "{weighting:?}: {a} vs {b} at {}",
                s.q
            );
        }
    }
    assert!(compared > 350, "only {compared} of 400 states compared");
}

/// For any robot: the torques make the end effector accelerate exactly as commanded,
/// `J_u ν' + J_u' ν = u`, whatever the null-space task does.
fn check_exact_task(file: &str, orientation: bool) {
    let d = Description::from_urdf_file(file).unwrap();
    let mut model = Model::new(&d);
    // No saturation here: random states ask torques beyond the URDF's effort limits.
    model
        .effort_limits
        .iter_mut()
        .for_each(|l| *l = f64::INFINITY);
    let frame = model.end_effector.unwrap();
    let mut rng = Rng::new(7);
    let mut data = Data::new(&model);
    let mut reduced = ReducedData::new(&model);
    // The law is exact against the nominal model when its friction is the model's, at the
    // measured rate (the default looks ahead along the commanded motion, to start stuck joints).
    let gains = TaskSpaceGains {
        orientation: orientation.then_some((25.0, 10.0)),
        friction_look_ahead: Some(0.0),
        ..TaskSpaceGains::default()
    };
    let mut checked = 0;
    for _ in 0..100 {
        let s = sensed(&model, &mut rng);
        let goal = desired(&mut rng);
        let mut controller = TaskSpace::new(model.clone(), gains.clone()).unwrap();
        let Ok(tau) = controller.control(&s, &goal, 1e-3) else {
            continue;
        };
        reduced_dynamics(&model, &mut data, &mut reduced, &s.q, &s.nu);
        let nu_dot = reduced
            .mass_matrix
            .clone()
            .lu()
            .solve(&(tau - &reduced.bias))
            .unwrap();
        let j = frame_jacobian(&model, &mut data, &s.q, frame).clone() * &reduced.basis;
        let (drift, drift_angular) = frame_accelerations(
            &model,
            &mut data,
            &s.q,
            &reduced.velocity,
            &reduced.basis_rate,
            frame,
        );
        let achieved = &j * &nu_dot;
        let rate = &j * &s.nu;
        let y = mobman::model::frame_placement(&model, &mut data, &s.q, frame).translation;
        for a in 0..3 {
            let u = goal.acceleration[a]
                - 10.0 * (rate[a] - goal.velocity[a])
                - 25.0 * (y[a] - goal.position[a]);
            let got = achieved[a] + drift[a];
            assert!(
                (got - u).abs() < 1e-7 * u.abs().max(1.0),
                "{file}: axis {a}: {got} vs {u}"
            );
        }
        if orientation {
            // The orientation is held at the first sensed one, so u_R = −K_Rd ω.
            for a in 0..3 {
                let u = -10.0 * rate[3 + a];
                let got = achieved[3 + a] + drift_angular[a];
                assert!(
                    (got - u).abs() < 1e-7 * u.abs().max(1.0),
                    "{file}: ω axis {a}: {got} vs {u}"
                );
            }
        }
        checked += 1;
    }
    assert!(checked > 50, "{file}: only {checked} non-singular states");
}

#[test]
fn the_task_acceleration_is_exact_on_a_four_joint_arm() {
    check_exact_task(&urdf("mini_mm.urdf"), false);
}

#[test]
fn position_and_orientation_are_exact_on_an_eight_joint_arm() {
    let big = urdf("big_mm_description/urdf/big_mm.urdf");
    check_exact_task(&big, false);
    check_exact_task(&big, true);
}

#[test]
fn too_few_coordinates_for_orientation_is_refused() {
    let d = Description::from_urdf_file(urdf("report_ch3.urdf")).unwrap();
    let gains = TaskSpaceGains {
        orientation: Some((25.0, 10.0)),
        ..TaskSpaceGains::default()
    };
    let err = TaskSpace::new(Model::new(&d), gains)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("tracks 6 end-effector rows"), "{err}");
}

#[test]
fn the_manipulability_task_climbs_w_in_the_null_space() {
    // At rest on the desired point (u = 0, no drift) with no posture task, ν' is the projected
    // manipulability gradient alone: the end effector does not accelerate, and w grows along ν'.
    let d = Description::from_urdf_file(urdf("mini_mm.urdf")).unwrap();
    let mut model = Model::new(&d);
    model.gravity = Vector3::zeros();
    let frame = model.end_effector.unwrap();
    let mut q = model.neutral();
    for (name, value) in [("joint2", 0.6), ("joint3", 1.3), ("joint4", 0.9)] {
        q[model.coordinate_index(name).unwrap()] = value;
    }
    let mut data = Data::new(&model);
    let here = mobman::model::frame_placement(&model, &mut data, &q, frame).translation;
    let s = Sensed {
        time: 0.0,
        v: DVector::zeros(model.nv()),
        nu: DVector::zeros(model.nu()),
        q: q.clone(),
    };
    let goal = Desired {
        position: here,
        velocity: Vector3::zeros(),
        acceleration: Vector3::zeros(),
    };
    let gains = TaskSpaceGains {
        posture_frequency: 0.0,
        limit_margin: 0.0,
        manipulability: 100.0,
        weighting: Weighting::Identity,
        ..TaskSpaceGains::default()
    };
    let mut controller = TaskSpace::new(model.clone(), gains).unwrap();
    let tau = controller.control(&s, &goal, 1e-3).unwrap();
    let mut reduced = ReducedData::new(&model);
    reduced_dynamics(&model, &mut data, &mut reduced, &q, &s.nu);
    let nu_dot = reduced
        .mass_matrix
        .clone()
        .lu()
        .solve(&(tau - &reduced.bias))
        .unwrap();
    let j = frame_jacobian(&model, &mut data, &q, frame).rows(0, 3) * &reduced.basis;
    assert!(
        (&j * &nu_dot).amax() < 1e-9,
        "the end effector stays: {}",
        &j * &nu_dot
    );
    assert!(nu_dot.amax() > 1e-3, "the null space moves: {nu_dot}");
    let w = |q: &DVector<f64>, data: &mut Data| {
        let j = frame_jacobian(&model, data, q, frame).clone();
        let arm = nalgebra::DMatrix::from_fn(3, model.arm.len(), |r, c| j[(r, model.arm[c])]);
        (&arm * arm.transpose()).determinant().sqrt()
    };
    let mut stepped = q.clone();
    let mut v = DVector::zeros(model.nv());
    velocity_from_reduced_into(&model, &q, &nu_dot, &mut v);
    stepped += v * 1e-3;
    assert!(w(&stepped, &mut data) > w(&q, &mut data), "w grows");
}
