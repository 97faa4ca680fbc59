//! Helpers shared by the integration tests.
#![allow(dead_code)]

use mobman::description::Description;
use mobman::model::Model;
use nalgebra::DVector;

/// Path of a URDF shipped in `urdf/`.
pub fn urdf(name: &str) -> String {
    format!("{}/urdf/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// Path of a test URDF in `tests/data/`.
pub fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// Every shipped scenario file (`scenarios/*.toml`), sorted.
pub fn shipped_scenarios() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("scenarios folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

/// Loads a shipped URDF and builds its model with gravity g.
pub fn model(name: &str, g: f64) -> Model {
    let description = Description::from_urdf_file(urdf(name)).expect("shipped URDF loads");
    Model::with_gravity(&description, g)
}

/// A small deterministic generator (SplitMix64) for random states.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn vector(&mut self, n: usize, scale: f64) -> DVector<f64> {
        DVector::from_fn(n, |_, _| self.uniform(-scale, scale))
    }
}

/// Largest absolute entry, at least `floor` (for relative comparisons).
pub fn scale_of<'a>(values: impl IntoIterator<Item = &'a f64>, floor: f64) -> f64 {
    values.into_iter().fold(floor, |m, v| m.max(v.abs()))
}

/// A Rapier plant of `model` (built from `d`) at `q0` with reduced rates `nu0`.
pub fn rapier(
    d: &Description,
    model: &Model,
    q0: &DVector<f64>,
    nu0: &DVector<f64>,
    dt: f64,
    settings: &mobman::plant::RapierSettings,
) -> mobman::plant::Rapier {
    let setup = mobman::plant::PlantSetup {
        description: d,
        model,
        q0,
        nu0,
        step: dt,
        terrain: None,
    };
    mobman::plant::Rapier::new(&setup, settings).expect("builds")
}

/// Runs the `mobman` binary with `args`: whether it succeeded, its standard output and error.
pub fn mobman(args: &[&str]) -> (bool, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mobman"))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
