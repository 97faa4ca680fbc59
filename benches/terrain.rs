//! The Rapier plant's cost on terrain (issue 35): the `rough_ground` scenario (a 256 × 256
//! heightfield under the robot for its whole 8 s drive) against the same scenario on the plane
//! (its `[terrain]` taken out), one whole run each, summary only. The ratio of the two is the
//! heightfield's cost per step; docs/performance.md reports it.
//!
//! And the bare plant step: 1000 Rapier steps at constant wheel torques from a start on the
//! bumps (the heightfield not faded under the robot) against the same on the plane.
//!
//! Run with `cargo bench --bench terrain`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use mobman::plant::PlantKind;
use mobman::simulation::Scenario;
use std::hint::black_box;

fn rough() -> Scenario {
    let path = format!(
        "{}/scenarios/terrain/rough_ground.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    match Scenario::load(&path) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

fn terrain(c: &mut Criterion) {
    let heightfield = rough();
    let mut plane = heightfield.clone();
    plane.terrain = None;
    plane.config.terrain = None;
    for (name, s) in [("plane", &plane), ("heightfield 256x256", &heightfield)] {
        c.bench_function(&format!("terrain/rapier 8 s drive on the {name}"), |b| {
            b.iter(|| match s.run_summary(PlantKind::Rapier) {
                Ok(o) => black_box(o.summary.duration),
                Err(e) => panic!("{e}"),
            })
        });
    }
}

fn bare_steps(c: &mut Criterion) {
    let mut heightfield = rough();
    let mut table = heightfield.config.terrain.clone().expect("a terrain");
    if let Some(g) = table.heightfield.as_mut().and_then(|h| h.generate.as_mut()) {
        g.clear_radius = 0.0;
    }
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/terrain");
    let built = match mobman::terrain::Terrain::build(&table, &dir, 0.8) {
        Ok(t) => t,
        Err(e) => panic!("{e}"),
    };
    heightfield.terrain = Some(std::sync::Arc::new(built));
    heightfield.config.terrain = Some(table);
    let mut plane = heightfield.clone();
    plane.terrain = None;
    plane.config.terrain = None;
    let torques = [2.0, 2.0, 0.0, 0.0, 0.0];
    for (name, s) in [("plane", &plane), ("heightfield 256x256", &heightfield)] {
        c.bench_function(
            &format!("terrain/rapier bare step x1000 on the {name}"),
            |b| {
                b.iter_batched(
                    || match s.plant(PlantKind::Rapier) {
                        Ok(p) => p,
                        Err(e) => panic!("{e}"),
                    },
                    |mut p| {
                        for _ in 0..1000 {
                            if let Err(e) = p.set_torques(&torques).and_then(|()| p.step()) {
                                panic!("{e}");
                            }
                        }
                        black_box(p.sense().q[0])
                    },
                    BatchSize::LargeInput,
                )
            },
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = terrain, bare_steps
}
criterion_main!(benches);
