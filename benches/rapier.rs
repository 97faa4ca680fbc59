//! Speed of the Rapier plant and of the whole simulation loop, Chapter 4 robot, dt = 1 ms.
//! Run with `cargo bench --bench rapier`; each iteration is 1000 control steps (1 s simulated).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use mobman::plant::{CoriolisTreatment, Plant, PlantKind, PlantSetup, Rapier};
use mobman::simulation::{run, Scenario};
use std::hint::black_box;

fn scenario(substeps: usize, coriolis: CoriolisTreatment) -> Scenario {
    let path = format!("{}/scenarios/ch4_sim3.toml", env!("CARGO_MANIFEST_DIR"));
    let mut s = match Scenario::load(&path) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    s.config.plants.rapier.solver_substeps = substeps;
    s.config.plants.rapier.coriolis = coriolis;
    s
}

fn plant(s: &Scenario) -> Rapier {
    let setup = PlantSetup {
        description: &s.description,
        model: &s.plant_model,
        q0: &s.q0,
        nu0: &s.nu0,
        step: s.config.simulation.plant_step,
        terrain: None,
    };
    match Rapier::new(&setup, &s.config.plants.rapier) {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    }
}

fn rapier(c: &mut Criterion) {
    for (substeps, coriolis) in [
        (1, CoriolisTreatment::Implicit),
        (1, CoriolisTreatment::Explicit),
        (4, CoriolisTreatment::Implicit),
    ] {
        let s = scenario(substeps, coriolis);
        let variant = match coriolis {
            CoriolisTreatment::Implicit => format!("substeps {substeps}"),
            CoriolisTreatment::Explicit => format!("substeps {substeps}, explicit coriolis"),
        };
        let torques = vec![0.5, 0.4, 0.0, 35.0, 10.0];
        let mut config = s.run_config(PlantKind::Rapier, false);
        config.duration = 0.999;
        c.bench_function(&format!("rapier/bare step x1000 ({variant})"), |b| {
            b.iter_batched(
                || plant(&s),
                |mut p| {
                    for _ in 0..1000 {
                        if let Err(e) = p.set_torques(&torques) {
                            panic!("{e}");
                        }
                        if let Err(e) = p.step() {
                            panic!("{e}");
                        }
                    }
                    black_box(p.sense().q[0])
                },
                BatchSize::LargeInput,
            )
        });
        c.bench_function(
            &format!("rapier/loop step x1000: sense+control+actuate+step+log ({variant})"),
            |b| {
                b.iter_batched(
                    || {
                        let controller = match s.controller() {
                            Ok(c) => c,
                            Err(e) => panic!("{e}"),
                        };
                        (plant(&s), controller)
                    },
                    |(mut p, mut controller)| {
                        let outcome =
                            run(&mut p, controller.as_mut(), &s.config.trajectory, &config);
                        black_box(outcome.log.rows.len())
                    },
                    BatchSize::LargeInput,
                )
            },
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = rapier
}
criterion_main!(benches);
