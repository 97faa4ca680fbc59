//! Speed-up of `mobman sweep` from one to two worker threads: eight 6 s runs of the Chapter 5
//! scenario on the slip and Rapier plants. `cargo bench --bench sweep`.

use criterion::{criterion_group, criterion_main, Criterion};
use mobman::sweep::{run_sweep, Sweep};
use std::hint::black_box;

fn sweep(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let root = env!("CARGO_MANIFEST_DIR");
    let scenario = std::fs::read_to_string(format!("{root}/scenarios/ch5_sim1.toml"))
        .unwrap_or_else(|e| panic!("{e}"))
        .replace("../urdf/", &format!("{root}/urdf/"))
        .replace("duration = 12.0", "duration = 6.0");
    std::fs::write(dir.path().join("ch5.toml"), scenario).unwrap_or_else(|e| panic!("{e}"));
    let path = dir.path().join("sweep.toml");
    std::fs::write(
        &path,
        "scenario = \"ch5.toml\"\n[grid]\nplant = [\"slip\", \"rapier\"]\nmu = [0.1, 0.2, 0.4, 0.8]\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let sweep = Sweep::load(&path).unwrap_or_else(|e| panic!("{e}"));
    for threads in [1, 2] {
        let out = dir.path().join(format!("out{threads}"));
        c.bench_function(&format!("sweep/8 runs of 6 s, {threads} thread(s)"), |b| {
            b.iter(|| {
                black_box(
                    run_sweep(&sweep, &out, threads, false)
                        .ok()
                        .map(|r| r.len()),
                )
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = sweep
}
criterion_main!(benches);
