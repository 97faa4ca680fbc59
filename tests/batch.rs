//! Batches (issue 36): many simulations of one scenario stepped in lockstep across cores. A
//! member's results equal its scenario stepped alone and run by `Scenario::run`, bit for bit,
//! on any thread count; a failing member stops alone; a reset starts it again.

use mobman::plant::PlantKind;
use mobman::simulation::batch::{Batch, BatchError, BatchMember};
use mobman::simulation::stepper::Stepper;
use mobman::simulation::{task_point, Override, Scenario};
use nalgebra::DVector;

fn scenario_path(name: &str) -> String {
    format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

fn member(sets: &[&str]) -> BatchMember {
    BatchMember {
        overrides: sets
            .iter()
            .map(|s| Override::parse(s).expect("parses"))
            .collect(),
        seed: None,
    }
}

/// The bits of a member's state.
fn bits(q: &[f64]) -> Vec<u64> {
    q.iter().map(|x| x.to_bits()).collect()
}

/// `steps` control periods of every member of `batch` under the scenario's own controller
/// (each member's own, fed from its own state), as `mobman run`'s loop drives it.
fn drive_with_controllers(batch: &mut Batch, steps: usize) {
    let n = batch.len();
    let nu = batch.nu();
    let mut controllers: Vec<_> = (0..n)
        .map(|i| {
            batch
                .scenario(i)
                .expect("member")
                .controller()
                .expect("controller")
        })
        .collect();
    let mut tau = vec![0.0; n * nu];
    let mut running = vec![true; n];
    let mut row = DVector::zeros(nu);
    for _ in 0..steps {
        for (i, c) in controllers.iter_mut().enumerate() {
            let s = batch.scenario(i).expect("member");
            let member = batch.member(i).expect("member");
            let sensed = member.controller_view();
            let desired = task_point(&s.config.trajectory, sensed.time, c.task_clock());
            c.control_into(
                sensed,
                &desired,
                s.config.simulation.control_period,
                &mut row,
            )
            .expect("controls");
            tau[i * nu..(i + 1) * nu].copy_from_slice(row.as_slice());
        }
        batch.step(&tau, &mut running).expect("steps");
        let (mut t, mut q, mut v, mut r) = (
            vec![0.0; n],
            vec![0.0; n * batch.nq()],
            vec![0.0; n * batch.nv()],
            vec![0.0; n * nu],
        );
        // Sensing refreshes each member's state, as the run's loop does before its controller.
        batch
            .sense_into(&mut t, &mut q, &mut v, &mut r)
            .expect("senses");
    }
}

#[test]
fn a_member_equals_its_scenario_run_alone_bit_for_bit_on_any_thread_count() {
    // Four members of the Chapter 4 run on the slip plant, two floors and two gains.
    let members = [
        member(&[]),
        member(&["slip.mu=0.3"]),
        member(&["controller.kp=[45.0, 45.0]"]),
        member(&["slip.mu=0.5", "initial.base=[0.1, 0.0, 0.0]"]),
    ];
    let path = scenario_path("ch4_sim1");
    let steps = 600;
    let mut finals = Vec::new();
    for threads in [1, 2] {
        let mut batch =
            Batch::load(&path, PlantKind::Slip, &members, Some(threads)).expect("loads");
        assert_eq!(batch.threads(), threads);
        drive_with_controllers(&mut batch, steps);
        let states: Vec<Vec<u64>> = (0..batch.len())
            .map(|i| bits(batch.member(i).expect("member").sensed().q.as_slice()))
            .collect();
        finals.push(states);
    }
    assert_eq!(finals[0], finals[1], "the same bits on one and two threads");
    // (μ changes nothing while no tyre saturates; another start does.)
    assert_ne!(finals[0][0], finals[0][3], "the members differ");
    // Member 1, run alone by the run loop (its controller, its log): the same final state.
    let alone = Scenario::load_overridden(
        &path,
        &Default::default(),
        &[Override::parse("slip.mu=0.3").expect("parses")],
    )
    .expect("loads")
    .0;
    let mut cut = alone.clone();
    cut.config.simulation.duration = steps as f64 * alone.config.simulation.control_period;
    let run = cut.run(PlantKind::Slip, false).expect("runs");
    let last = run.log.rows.last().expect("rows");
    let names = mobman::simulation::stepper::Stepper::new(&alone, PlantKind::Slip)
        .expect("builds")
        .plant()
        .coordinate_names()
        .to_vec();
    let logged: Vec<u64> = names
        .iter()
        .map(|n| {
            let j = run.log.columns.iter().position(|c| c == n).expect("column");
            last[j].to_bits()
        })
        .collect();
    // The log's last row, at t = 600 periods, is the state after the batch's 600 steps.
    assert_eq!(run.log.rows.len(), steps + 1);
    assert_eq!(
        finals[0][1], logged,
        "member 1 equals its scenario's run, bit for bit"
    );
}

#[test]
fn a_failing_member_stops_alone_and_a_reset_starts_it_again() {
    let path = scenario_path("ch4_sim1");
    let members = [member(&[]), member(&[]), member(&[])];
    let mut batch = Batch::load(&path, PlantKind::Analytic, &members, Some(2)).expect("loads");
    let nu = batch.nu();
    let start = bits(batch.member(1).expect("member").sensed().q.as_slice());
    let mut tau = vec![0.0; 3 * nu];
    // Member 1 far past what the robot can take: a typed divergence.
    tau[nu] = 1e9;
    let mut running = vec![true; 3];
    batch.step(&tau, &mut running).expect("steps");
    assert_eq!(running, [true, false, true]);
    let failure = batch.failure(1).expect("member 1 stopped");
    assert_eq!(
        failure.kind(),
        mobman::simulation::FailureKind::Diverged,
        "{failure}"
    );
    tau[nu] = 0.0;
    for _ in 0..10 {
        batch.step(&tau, &mut running).expect("steps");
    }
    assert_eq!(
        running,
        [true, false, true],
        "it stays stopped, the others run"
    );
    let (a, c) = (batch.member(0).expect("0"), batch.member(2).expect("2"));
    assert!(a.plant().time() > 0.01 && a.plant().time() == c.plant().time());
    batch.reset(1).expect("resets");
    assert!(batch.failure(1).is_none());
    assert_eq!(
        bits(batch.member(1).expect("1").sensed().q.as_slice()),
        start
    );
    batch.step(&tau, &mut running).expect("steps");
    assert_eq!(running, [true, true, true]);

    // Wrong sizes and non-finite torques step nothing and say what is wrong.
    let message = |e: BatchError| e.to_string();
    let e = message(batch.step(&tau[1..], &mut running).expect_err("short"));
    assert!(e.contains("torques") && e.contains("3 members"), "{e}");
    tau[2] = f64::NAN;
    let e = message(batch.step(&tau, &mut running).expect_err("NaN"));
    assert!(e.contains("member 0") && e.contains("NaN"), "{e}");
    assert!(matches!(
        batch.reset(7),
        Err(BatchError::NoSuchMember(7, 3))
    ));
    let e = Batch::load(&path, PlantKind::Analytic, &[], None)
        .err()
        .map(message);
    assert!(e.is_some_and(|e| e.contains("0 members")));
    let e = Batch::load(
        &path,
        PlantKind::Analytic,
        &[member(&["controller.no_such_gain=1.0"])],
        None,
    )
    .err()
    .map(message)
    .unwrap_or_default();
    assert!(e.starts_with("member 0:"), "{e}");
}

#[test]
fn a_member_stepped_in_a_batch_equals_a_stepper_alone() {
    // Constant torques on the Rapier plant: members 0 and 1 are the same scenario, so their
    // states are the same bits, and equal to one stepper stepped alone.
    let path = scenario_path("twist_drive");
    let members = [member(&[]), member(&[]), member(&["rapier.friction=0.3"])];
    let mut batch = Batch::load(&path, PlantKind::Rapier, &members, Some(2)).expect("loads");
    let nu = batch.nu();
    let row: Vec<f64> = (0..nu).map(|j| if j < 2 { 0.4 } else { 0.0 }).collect();
    let tau: Vec<f64> = (0..3).flat_map(|_| row.iter().copied()).collect();
    let mut running = vec![true; 3];
    let scenario = batch.scenario(0).expect("0").clone();
    let mut alone = Stepper::new(&scenario, PlantKind::Rapier).expect("builds");
    alone.torques_mut().as_mut_slice().copy_from_slice(&row);
    for _ in 0..300 {
        batch.step(&tau, &mut running).expect("steps");
        alone.advance().expect("steps");
    }
    assert_eq!(running, [true, true, true]);
    let (mut t, mut q, mut v, mut r) = (
        vec![0.0; 3],
        vec![0.0; 3 * batch.nq()],
        vec![0.0; 3 * batch.nv()],
        vec![0.0; 3 * nu],
    );
    batch
        .sense_into(&mut t, &mut q, &mut v, &mut r)
        .expect("senses");
    alone.refresh();
    let nq = batch.nq();
    assert_eq!(bits(&q[..nq]), bits(alone.sensed().q.as_slice()));
    assert_eq!(bits(&q[..nq]), bits(&q[nq..2 * nq]));
    assert_ne!(
        bits(&q[..nq]),
        bits(&q[2 * nq..]),
        "another floor, another path"
    );
    assert_eq!(t, [alone.sensed().time; 3]);
}

#[test]
fn a_member_reset_with_new_overrides_is_its_scenario_loaded_with_them() {
    let path = scenario_path("twist_drive");
    let mut batch = Batch::load(
        &path,
        PlantKind::Rapier,
        &[member(&[]), member(&[])],
        Some(2),
    )
    .expect("loads");
    let new = member(&["initial.base=[0.5, -0.25, 0.3]"]);
    batch.reset_with(1, &new).expect("resets");
    let q = batch.member(1).expect("1").sensed().q.clone();
    // (Rapier's pose, through its quaternion, to roundoff.)
    for (got, want) in [(q[0], 0.5), (q[1], -0.25), (q[2], 0.3)] {
        assert!((got - want).abs() < 1e-12, "{got} against {want}");
    }
    assert_eq!(
        batch.scenario(1).expect("1").config.initial.base,
        [0.5, -0.25, 0.3]
    );
    // The end effectors: each member's own (the robot of twist_drive has an arm).
    let mut ee = vec![0.0; 6];
    batch.end_effectors_into(&mut ee).expect("senses");
    assert!(ee.iter().all(|x| x.is_finite()));
    assert!((ee[3] - ee[0] - 0.5).abs() > 1e-3, "moved with its base");
    let e = batch
        .reset_with(1, &member(&["robot.urdf=\"../urdf/mini_mm.urdf\""]))
        .expect_err("another robot");
    // Another robot: its scenario no longer loads (the joints it names are not the robot's).
    assert!(e.to_string().starts_with("member 1:"), "{e}");
    assert!(matches!(
        batch.reset_with(2, &new),
        Err(BatchError::NoSuchMember(2, 2))
    ));
    let limits = batch.torque_limits();
    assert_eq!(limits.len(), batch.nu());
}

#[test]
fn a_members_seed_is_its_sensors_seed_and_one_past_the_files_integers_is_refused() {
    let path = scenario_path("ch4_sim1");
    let seeded = |seed| BatchMember {
        seed: Some(seed),
        ..member(&["sensors.seed=0"])
    };
    let batch =
        Batch::load(&path, PlantKind::Analytic, &[seeded(7), seeded(8)], Some(1)).expect("loads");
    let seed = |i: usize| {
        batch
            .scenario(i)
            .and_then(|s| s.config.sensors.as_ref())
            .map(|s| s.seed)
    };
    assert_eq!((seed(0), seed(1)), (Some(7), Some(8)));
    let e = Batch::load(&path, PlantKind::Analytic, &[seeded(u64::MAX)], None)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("member 0: seed 18446744073709551615"), "{e}");
    // Without [sensors] there is no noise: the seed is ignored.
    let plain = BatchMember {
        seed: Some(u64::MAX),
        ..member(&[])
    };
    let batch = Batch::load(&path, PlantKind::Analytic, &[plain], None).expect("loads");
    assert!(batch
        .scenario(0)
        .is_some_and(|s| s.config.sensors.is_none()));
}

/// `[robot] payload` (a scenario key, so a batch member or `--set` can vary it): a point mass
/// at the plant's end effector that the controller's model does not know. Checked against the
/// report's payload URDF, which carries 8 kg at the tool as a small sphere: the two mass
/// matrices differ by exactly the sphere's rotational inertia, `J_ωᵀ (0.004 I) J_ω`.
#[test]
fn a_payload_key_adds_a_point_mass_at_the_end_effector() {
    use mobman::model::{crba, frame_jacobian, Data};
    let load = |name: &str, sets: &[&str]| {
        let overrides: Vec<_> = sets
            .iter()
            .map(|s| Override::parse(s).expect("parses"))
            .collect();
        Scenario::load_overridden(scenario_path(name), &Default::default(), &overrides)
            .map(|(s, _)| s)
            .map_err(|e| e.to_string())
    };
    let keyed = load("ch5_sim1", &["robot.payload=8.0"]).expect("loads");
    let urdf = load("ch5_payload", &[]).expect("loads");
    let bare = load("ch5_sim1", &[]).expect("loads");
    let model = &keyed.plant_model;
    let mut q = model.neutral();
    for (i, x) in q.iter_mut().enumerate().skip(3) {
        *x += 0.3 + 0.17 * i as f64;
    }
    let mut data = Data::new(model);
    let m_keyed = crba(model, &mut data, &q).clone();
    let frame = model.end_effector.expect("an end effector");
    let j = frame_jacobian(model, &mut data, &q, frame).clone();
    let j_w = j.rows(3, 3);
    let sphere: nalgebra::DMatrix<f64> = j_w.transpose() * j_w * 0.004;
    let mut data_urdf = Data::new(&urdf.plant_model);
    let m_urdf = crba(&urdf.plant_model, &mut data_urdf, &q).clone();
    let gap = (&m_keyed + &sphere - &m_urdf).abs().max();

    assert!(gap < 1e-12, "payload key against the payload URDF: {gap:e}");
    // It changes the plant only: the controller's model is the payload-free one.
    let mut data_bare = Data::new(&bare.controller_model);
    let m_bare = crba(&bare.controller_model, &mut data_bare, &q).clone();
    let mut data_ctrl = Data::new(&keyed.controller_model);
    assert_eq!(crba(&keyed.controller_model, &mut data_ctrl, &q), &m_bare);
    assert!((&m_keyed - &m_bare).abs().max() > 1.0);
    // A batch randomizes it per member like any key, and its members then move differently.
    let mut batch = Batch::load(
        scenario_path("ch4_sim1"),
        PlantKind::Analytic,
        &[member(&[]), member(&["robot.payload=2.0"])],
        Some(2),
    )
    .expect("batch");
    let tau = vec![0.0; 2 * batch.nu()];
    let mut running = vec![true; 2];
    for _ in 0..50 {
        batch.step(&tau, &mut running).expect("steps");
    }
    let (a, b) = (batch.member(0).expect("0"), batch.member(1).expect("1"));
    assert_ne!(bits(a.sensed().q.as_slice()), bits(b.sensed().q.as_slice()));
    // A payload that is not a mass is refused by its key.
    for bad in ["robot.payload=-1.0", "robot.payload=nan"] {
        let message = load("ch4_sim1", &[bad])
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(message.contains("[robot] payload"), "{bad}: {message}");
    }
}
