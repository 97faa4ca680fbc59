//! Speed of the analytic core: M(q) + h(q, v) and one reduced RK4 step.
//! Run with `cargo bench --bench dynamics`.

use criterion::{criterion_group, criterion_main, Criterion};
use mobman::description::Description;
use mobman::model::{bias, crba, rnea, Data, Model};
use mobman::plant::Analytic;
use nalgebra::DVector;
use std::hint::black_box;

fn load(path: &str) -> Model {
    let file = format!("{}/{path}", env!("CARGO_MANIFEST_DIR"));
    match Description::from_urdf_file(&file) {
        Ok(d) => Model::new(&d),
        Err(e) => panic!("benchmark robot {file}: {e}"),
    }
}

fn state(model: &Model) -> (DVector<f64>, DVector<f64>) {
    let q = DVector::from_fn(model.nv(), |i, _| 0.3 + 0.1 * i as f64);
    let v = DVector::from_fn(model.nv(), |i, _| 0.5 - 0.07 * i as f64);
    (q, v)
}

fn dynamics(c: &mut Criterion) {
    for (label, path) in [
        ("ch4", "urdf/report_ch4.urdf"),
        ("realistic", "tests/data/realistic_mm.urdf"),
    ] {
        let model = load(path);
        let mut data = Data::new(&model);
        let (q, v) = state(&model);
        let a = DVector::from_element(model.nv(), 0.2);
        c.bench_function(&format!("{label}/crba (nv = {})", model.nv()), |b| {
            b.iter(|| black_box(crba(&model, &mut data, black_box(&q))[(0, 0)]))
        });
        c.bench_function(&format!("{label}/rnea (nv = {})", model.nv()), |b| {
            b.iter(|| {
                black_box(
                    rnea(
                        &model,
                        &mut data,
                        black_box(&q),
                        black_box(&v),
                        black_box(&a),
                    )[0],
                )
            })
        });
        c.bench_function(
            &format!("{label}/mass matrix + bias (nv = {})", model.nv()),
            |b| {
                b.iter(|| {
                    let m00 = crba(&model, &mut data, black_box(&q))[(0, 0)];
                    black_box(m00 + bias(&model, &mut data, black_box(&q), black_box(&v))[0])
                })
            },
        );
        let mut plant = match Analytic::new(
            model.clone(),
            model.neutral(),
            DVector::from_element(model.nu(), 0.5),
            1e-3,
        ) {
            Ok(p) => p,
            Err(e) => panic!("{e}"),
        };
        let torques = vec![0.1; model.nu()];
        if let Err(e) = plant.set_torques(&torques) {
            panic!("{e}");
        }
        c.bench_function(
            &format!("{label}/reduced RK4 step (nu = {})", model.nu()),
            |b| {
                b.iter(|| {
                    if let Err(e) = plant.step() {
                        panic!("{e}");
                    }
                })
            },
        );
    }
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
