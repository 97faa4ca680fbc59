//! No heap allocation inside a plant step or the core algorithms: a counting global allocator
//! (this test binary only) sees none during the hot calls. It counts the calling thread's
//! allocations only: the test harness's own thread allocates now and then on a loaded machine.

mod common;

use mobman::model::{bias, crba, frame_jacobian, gravity, rnea, Data};
use mobman::nonholonomic::{reduced_dynamics, ReducedData};
use mobman::plant::{Analytic, PlantKind};
use mobman::simulation::{run, Scenario};
use nalgebra::DVector;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    // `try_with`: a thread being torn down has no counter left, and is not measured.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn hot_paths_do_not_allocate() {
    let model = common::model("report_ch4.urdf", 9.81);
    let mut data = Data::new(&model);
    let mut reduced = ReducedData::new(&model);
    let q = DVector::from_element(model.nv(), 0.3);
    let v = DVector::from_element(model.nv(), 0.2);
    let nu = DVector::from_element(model.nu(), 0.2);
    let frame = model.end_effector.expect("arm");
    let count = allocations_during(|| {
        for _ in 0..100 {
            crba(&model, &mut data, &q);
            rnea(&model, &mut data, &q, &v, &v);
            bias(&model, &mut data, &q, &v);
            gravity(&model, &mut data, &q);
            frame_jacobian(&model, &mut data, &q, frame);
            reduced_dynamics(&model, &mut data, &mut reduced, &q, &nu);
        }
    });
    assert_eq!(count, 0, "the algorithms allocated {count} times");

    let mut plant = Analytic::new(model.clone(), model.neutral(), nu, 1e-3).expect("valid");
    let torques = vec![0.5; model.nu()];
    let count = allocations_during(|| {
        for _ in 0..1000 {
            plant.set_torques(&torques).expect("torques");
            plant.step().expect("step");
        }
    });
    assert_eq!(count, 0, "1000 plant steps allocated {count} times");
}

/// Heap allocations per control step of a whole closed-loop run of `scenario` (sensing,
/// control, logging and the plant step): the difference between a run of 0.4 s and one of
/// 0.2 s, so what a run allocates once (its schema, buffers, the plant) cancels.
fn allocations_per_step(scenario: &str, kind: PlantKind, stream: bool) -> f64 {
    let path = format!("{}/scenarios/{scenario}.toml", env!("CARGO_MANIFEST_DIR"));
    let s = Scenario::load(&path).expect("shipped scenario loads");
    allocations_per_step_of(&s, kind, stream)
}

/// Allocations per control step of a closed-loop run of `s` (the difference of a 0.4 s and a
/// 0.2 s run, so the setup cancels).
fn allocations_per_step_of(s: &Scenario, kind: PlantKind, stream: bool) -> f64 {
    allocations_per_step_between(s, kind, stream, [0.2, 0.4])
}

/// Allocations per control step of a closed-loop run of `s` between the two `durations`.
fn allocations_per_step_between(
    s: &Scenario,
    kind: PlantKind,
    stream: bool,
    durations: [f64; 2],
) -> f64 {
    let dir = tempfile::tempdir().expect("temporary folder");
    let mut counts = Vec::new();
    for duration in durations {
        let mut plant = s.plant(kind).expect("plant");
        let mut controller = s.controller().expect("controller");
        let mut config = s.run_config(kind, false);
        config.duration = duration;
        config.summary_only = !stream;
        config.stream = stream.then(|| dir.path().join(format!("{duration}.csv")));
        counts.push(allocations_during(|| {
            let outcome = run(
                plant.as_mut(),
                controller.as_mut(),
                &s.config.trajectory,
                &config,
            );
            assert_eq!(outcome.summary.failure, None);
        }));
    }
    let steps = (durations[1] - durations[0]) / s.config.simulation.control_period;
    (counts[1] as f64 - counts[0] as f64) / steps
}

#[test]
fn closed_loops_allocate_nothing_per_step() {
    // Every shipped controller kind on the analytic and slip plants (whose steps allocate
    // nothing):
    // input-output linearization, the interaction controller with the report's arm law and
    // with the chain law, the task-space controller (position only, and position and
    // orientation with inertia weighting), the twist baseline. Logged to memory-less summaries
    // and streamed to a file.
    for scenario in [
        "ch3_sim1",
        "ch4_sim3",
        "big_interaction",
        "mini_reach",
        "big_reach",
        "mini_drive",
        "ch4_motors",
    ] {
        for (kind, stream) in [
            (PlantKind::Analytic, false),
            (PlantKind::Analytic, true),
            (PlantKind::Slip, false),
        ] {
            let per_step = allocations_per_step(scenario, kind, stream);
            assert_eq!(
                per_step, 0.0,
                "{scenario} on {kind:?} (log streamed: {stream}) allocates {per_step} times per step"
            );
        }
    }
}

/// A drivetrain with velocity loops and motors (its drive's damping in every plant's implicit
/// solve) and sensors (encoders, odometry, a noisy IMU) between the plant and the controller,
/// on the 1 kg platform's drive: nothing allocated per step on any plant. (The published
/// Burger is not used here: parry3d's contact of its box caster with the ground allocates once
/// per step on the Rapier plant, drivetrain or not.) Counted from 0.4 s on: the Rapier plant
/// grows a buffer once early in the turn.
#[test]
fn drivetrains_and_sensors_allocate_nothing_per_step() {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = format!(
        "name = \"tiny_motors\"\n[robot]\nurdf = \"{root}/tests/data/tiny_platform.urdf\"\n\
         [controller]\nkind = \"twist\"\nwheel_interface = \"velocity\"\n\
         twist = [{{ t = 0.0, v = 0.1 }}, {{ t = 0.05, v = 0.1, omega = 0.5 }}]\n\
         [initial]\nbase = [0.0, 0.0, 0.0]\n[simulation]\nduration = 0.4\n\
         control_period = 0.002\nplant_step = 0.001\n\
         [actuators.wheels]\ngear_ratio = 50.0\nrotor_inertia = 2.0e-7\ninterface = \"velocity\"\n\
         [actuators.wheels.motor]\ntorque_constant = 0.01\nresistance = 4.0\nsupply_voltage = 6.0\n\
         [sensors]\nseed = 3\nencoders = {{ wheels = 4096 }}\n[sensors.imu]\ngyro_noise = 1e-3\n"
    );
    let config = mobman::simulation::ScenarioFile::parse(&text).expect("parses");
    let s = Scenario::from_config(config, "tiny_motors.toml", std::path::Path::new(root))
        .expect("loads");
    // A debug build adds the allocations of Rapier's own consistency checks, three per plant
    // step (two plant steps per control step here).
    let rapier_checks = if cfg!(debug_assertions) { 6.0 } else { 0.0 };
    for kind in PlantKind::ALL {
        let per_step = allocations_per_step_between(&s, kind, false, [0.4, 0.6]);
        let allowed = if kind == PlantKind::Rapier {
            rapier_checks
        } else {
            0.0
        };
        assert!(
            per_step <= allowed + 1e-9,
            "{kind:?} allocates {per_step} times per step"
        );
    }
}

#[test]
fn sensing_allocates_nothing_on_any_plant() {
    let path = format!("{}/scenarios/ch4_sim3.toml", env!("CARGO_MANIFEST_DIR"));
    let s = Scenario::load(&path).expect("shipped scenario loads");
    for kind in [PlantKind::Analytic, PlantKind::Slip, PlantKind::Rapier] {
        let mut plant = s.plant(kind).expect("plant");
        let torques = vec![0.3; plant.reduced_names().len()];
        for _ in 0..10 {
            plant.set_torques(&torques).expect("torques");
            plant.step().expect("step");
        }
        let mut sensed = mobman::plant::Sensed::zeros(plant.model());
        let mut schema = mobman::log::SchemaBuilder::new();
        plant.declare_signals(&mut schema);
        let mut row = mobman::log::RowSink::for_schema(&schema.finish());
        let count = allocations_during(|| {
            for _ in 0..100 {
                plant.sense_into(&mut sensed);
                std::hint::black_box(plant.end_effector_position());
                row.start_row();
                plant.write_signals(&mut row);
            }
        });
        assert_eq!(count, 0, "{kind:?}: sensing allocated {count} times");
        assert_eq!(
            sensed,
            plant.sense(),
            "{kind:?}: sense_into and sense differ"
        );
    }
}

#[test]
fn rapier_closed_loop_allocates_nothing_per_step() {
    // The Rapier plant in closed loop (the interaction controller, summary only), with the
    // semi-implicit default and with explicit velocity terms: neither mobman's side nor the
    // patched rapier3d-f64 (vendor/README.md: its factorizations and its solver's stage sync
    // reuse their storage) allocates. A debug build adds the allocations of Rapier's own
    // consistency checks.
    let checks = if cfg!(debug_assertions) { 3.0 } else { 0.0 };
    let per_step = allocations_per_step("ch4_sim3", PlantKind::Rapier, false);
    let path = format!("{}/scenarios/ch4_sim3.toml", env!("CARGO_MANIFEST_DIR"));
    let mut s = Scenario::load(&path).expect("shipped scenario loads");
    s.config.plants.rapier.coriolis = mobman::plant::CoriolisTreatment::Explicit;
    let per_step_explicit = allocations_per_step_of(&s, PlantKind::Rapier, false);
    eprintln!("allocations per step: default {per_step}, explicit {per_step_explicit}");
    assert!(
        per_step <= checks,
        "the default Rapier step allocates {per_step} times per step"
    );
    assert!(
        per_step_explicit <= checks,
        "the explicit Rapier step allocates {per_step_explicit} times per step"
    );
}
