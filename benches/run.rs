//! The whole run against its plant: µs per simulated ms on the Chapter 4 robot (Sim. III,
//! 1 ms steps), for the analytic and the Rapier plant: the bare plant step, the closed-loop run
//! keeping only its summary, the run streaming its full log to disk, and the log writer alone.
//! Run with `cargo bench --bench run`; each iteration is 1000 control steps (1 s simulated).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use mobman::plant::PlantKind;
use mobman::simulation::{run, Scenario};
use std::hint::black_box;

fn scenario() -> Scenario {
    let path = format!("{}/scenarios/ch4_sim3.toml", env!("CARGO_MANIFEST_DIR"));
    match Scenario::load(&path) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

/// The closed loop of `s` on `kind` as `config` runs it, one bench named `label`.
fn closed_loop(
    c: &mut Criterion,
    label: &str,
    s: &Scenario,
    kind: PlantKind,
    config: &mobman::simulation::RunConfig,
) {
    c.bench_function(label, |b| {
        b.iter_batched(
            || {
                (
                    s.plant(kind).unwrap_or_else(|e| panic!("{e}")),
                    s.controller().unwrap_or_else(|e| panic!("{e}")),
                )
            },
            |(mut p, mut controller)| {
                let outcome = run(
                    p.as_mut(),
                    controller.as_mut(),
                    &s.config.trajectory,
                    config,
                );
                black_box(outcome.summary.rms_error)
            },
            BatchSize::LargeInput,
        )
    });
}

fn whole_run(c: &mut Criterion) {
    let s = scenario();
    let dir = match tempfile::tempdir() {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    for kind in [PlantKind::Analytic, PlantKind::Rapier] {
        let name = kind.name();
        let torques = vec![0.5, 0.4, 0.0, 35.0, 10.0];
        c.bench_function(&format!("run/{name}: bare plant step x1000"), |b| {
            b.iter_batched(
                || s.plant(kind).unwrap_or_else(|e| panic!("{e}")),
                |mut p| {
                    for _ in 0..1000 {
                        p.set_torques(&torques).unwrap_or_else(|e| panic!("{e}"));
                        p.step().unwrap_or_else(|e| panic!("{e}"));
                    }
                    black_box(p.sense().q[0])
                },
                BatchSize::LargeInput,
            )
        });
        for (label, summary_only) in [("summary only", true), ("full log streamed", false)] {
            let mut config = s.run_config(kind, false);
            config.duration = 0.999;
            config.summary_only = summary_only;
            if !summary_only {
                config.stream = Some(dir.path().join(format!("{name}.csv")));
            }
            let label = format!("run/{name}: closed loop x1000, {label}");
            closed_loop(c, &label, &s, kind, &config);
        }
    }
    // The log writer alone: 1000 rows of the Rapier run's width.
    let mut config = s.run_config(PlantKind::Rapier, false);
    config.duration = 0.999;
    let mut p = s.plant(PlantKind::Rapier).unwrap_or_else(|e| panic!("{e}"));
    let mut controller = s.controller().unwrap_or_else(|e| panic!("{e}"));
    let log = run(
        p.as_mut(),
        controller.as_mut(),
        &s.config.trajectory,
        &config,
    )
    .log;
    let mut line = Vec::with_capacity(4096);
    c.bench_function(
        &format!(
            "run/log formatting alone (into memory) x1000 rows of {} columns",
            log.columns.len()
        ),
        |b| {
            b.iter(|| {
                let mut bytes = 0;
                for row in &log.rows {
                    mobman::log::push_row(&mut line, row);
                    bytes += line.len();
                }
                black_box(bytes)
            })
        },
    );
    let path = dir.path().join("writer.csv");
    c.bench_function(
        &format!(
            "run/log writer alone x1000 rows of {} columns",
            log.columns.len()
        ),
        |b| b.iter(|| log.write_csv(&path).unwrap_or_else(|e| panic!("{e}"))),
    );
}

/// The drivetrain's cost (issue 34): Chapter 4's Simulation I closed loop, summary only (the step
/// without the log), as shipped (`ch4_sim1`, ideal torques) and through its DC motors
/// (`ch4_motors`, the same run with `[actuators]`): the ratio is what docs/performance.md states.
fn drivetrain(c: &mut Criterion) {
    for name in ["ch4_sim1", "ch4_motors"] {
        let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        for kind in [PlantKind::Analytic, PlantKind::Rapier] {
            let mut config = s.run_config(kind, false);
            config.duration = 0.999;
            config.summary_only = true;
            let label = format!(
                "drivetrain/{}: {name} closed loop x1000, summary only",
                kind.name()
            );
            closed_loop(c, &label, &s, kind, &config);
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = whole_run, drivetrain
}
criterion_main!(benches);
