//! `tests/malformed/`: small bad files, each beside the exact error it must give
//! (`<file>.expected`). A URDF is loaded as a description; a scenario is loaded and, if it
//! loads, its Rapier plant is built. `MOBMAN_BLESS=1 cargo test --test malformed` rewrites the
//! expected files (then read them: each must name the file, the element and the fix).

use mobman::description::Description;
use mobman::plant::PlantKind;
use mobman::simulation::Scenario;
use std::path::Path;

fn error_of(path: &Path) -> String {
    let shown = path
        .strip_prefix(env!("CARGO_MANIFEST_DIR"))
        .unwrap_or(path);
    let name = shown.display().to_string();
    if name.ends_with(".toml") {
        match Scenario::load(shown) {
            Err(e) => e.to_string(),
            Ok(s) => match s.plant(PlantKind::Rapier) {
                Err(e) => e.to_string(),
                Ok(_) => "(accepted)".to_string(),
            },
        }
    } else {
        match Description::from_urdf_file(shown) {
            Err(e) => e.to_string(),
            Ok(_) => "(accepted)".to_string(),
        }
    }
}

#[test]
fn every_malformed_file_gives_its_error() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/malformed");
    let bless = std::env::var_os("MOBMAN_BLESS").is_some();
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/malformed")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e != "expected"))
        .collect();
    files.sort();
    assert!(files.len() >= 15, "{} files", files.len());
    let mut wrong = Vec::new();
    for file in files {
        let got = error_of(&file);
        assert!(
            !got.contains("(accepted)"),
            "{} was accepted",
            file.display()
        );
        let expected_path = file.with_file_name(format!(
            "{}.expected",
            file.file_name().and_then(|n| n.to_str()).unwrap_or("x")
        ));
        if bless {
            std::fs::write(&expected_path, format!("{got}\n")).expect("write");
            continue;
        }
        let expected = std::fs::read_to_string(&expected_path).unwrap_or_default();
        if expected.trim_end() != got {
            wrong.push(format!(
                "{}:\n  expected: {}\n  got:      {got}",
                file.display(),
                expected.trim_end()
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
