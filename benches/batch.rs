//! A batch of simulations (issue 36, docs/performance.md "Batches"): one control step of 64
//! members of the Chapter 4 robot on each plant (analytic, slip, Rapier), on one thread and on
//! two, against the same 64 members stepped one after another without the batch. The ratio of
//! the one- and two-thread times is the batch's speed-up; criterion prints the time per batch
//! step (64 member-steps). Run with `cargo bench --bench batch` (`-- analytic`: one plant).
//!
//! The members hold zero torques, so the arm falls towards a joint limit; the timed loop resets
//! every member before any can stop (outside the timing), so every timed step steps all 64.

use criterion::{criterion_group, criterion_main, Criterion};
use mobman::plant::PlantKind;
use mobman::simulation::batch::{Batch, BatchMember};
use mobman::simulation::stepper::Stepper;
use mobman::simulation::Scenario;
use std::time::{Duration, Instant};

const MEMBERS: usize = 64;
/// Steps between resets: well before the falling arm reaches a limit.
const STEPS_BETWEEN_RESETS: usize = 200;

fn path() -> String {
    format!("{}/scenarios/ch4_sim1.toml", env!("CARGO_MANIFEST_DIR"))
}

fn batch(kind: PlantKind, threads: usize) -> Batch {
    let members = vec![BatchMember::default(); MEMBERS];
    Batch::load(path(), kind, &members, Some(threads)).unwrap_or_else(|e| panic!("{e}"))
}

fn batched(c: &mut Criterion, kind: PlantKind, threads: usize) {
    let mut b64 = batch(kind, threads);
    let tau = vec![0.0; MEMBERS * b64.nu()];
    let mut running = vec![true; MEMBERS];
    let mut since_reset = 0;
    c.bench_function(&format!("batch 64 {kind}, {threads} thread(s)"), |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                if since_reset == STEPS_BETWEEN_RESETS {
                    for i in 0..MEMBERS {
                        b64.reset(i).unwrap_or_else(|e| panic!("{e}"));
                    }
                    since_reset = 0;
                }
                let start = Instant::now();
                b64.step(&tau, &mut running)
                    .unwrap_or_else(|e| panic!("{e}"));
                total += start.elapsed();
                since_reset += 1;
                assert!(running.iter().all(|r| *r), "a member stopped");
            }
            total
        })
    });
}

fn one_after_another(c: &mut Criterion, kind: PlantKind) {
    let scenario = Scenario::load(path()).unwrap_or_else(|e| panic!("{e}"));
    let fresh = || -> Vec<Stepper> {
        (0..MEMBERS)
            .map(|_| Stepper::new(&scenario, kind).unwrap_or_else(|e| panic!("{e}")))
            .collect()
    };
    let mut members = fresh();
    let mut since_reset = 0;
    c.bench_function(&format!("64 {kind} steppers, one after another"), |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                if since_reset == STEPS_BETWEEN_RESETS {
                    members = fresh();
                    since_reset = 0;
                }
                let start = Instant::now();
                for m in &mut members {
                    m.advance().unwrap_or_else(|e| panic!("{e}"));
                }
                total += start.elapsed();
                since_reset += 1;
            }
            total
        })
    });
}

fn benches(c: &mut Criterion) {
    for kind in [PlantKind::Analytic, PlantKind::Slip, PlantKind::Rapier] {
        one_after_another(c, kind);
        batched(c, kind, 1);
        batched(c, kind, 2);
    }
}

criterion_group!(batch_benches, benches);
criterion_main!(batch_benches);
