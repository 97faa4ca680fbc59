//! Fuzzing the loaders: valid URDFs, sidecars, scenarios and sweep files, mutated (lines
//! dropped, duplicated and swapped, numbers made `nan`, `inf`, huge, negative or words, text
//! cut anywhere, names made unicode, elements nested deep), must load or give an error, never
//! panic or hang. What loads is also built into a model, its dynamics evaluated, and its
//! plant and controller built.
//!
//! `cargo test --test fuzz_loaders` runs 4 × 1000 cases; the long run of the README is
//! `PROPTEST_CASES=25000 cargo test --release --test fuzz_loaders` (4 × 25 000 inputs).

mod common;

use mobman::description::{Description, RoleOverrides};
use mobman::model::{bias, crba, Data, Model};
use mobman::plant::PlantKind;
use mobman::simulation::{Scenario, ScenarioFile};
use proptest::prelude::*;
use std::path::Path;

fn read(path: &str) -> String {
    std::fs::read_to_string(path).expect("read")
}

/// A mutation of a text: which kind, and where (fractions of the text).
#[derive(Clone, Debug)]
enum Mutation {
    Truncate(f64),
    DropLine(f64),
    DuplicateLine(f64),
    SwapLines(f64, f64),
    Number(f64, usize),
    UnicodeName(f64),
    DeepNesting(f64, usize),
    DeepArrays(f64, usize),
    Junk(f64, String),
}

const NUMBERS: [&str; 12] = [
    "nan", "inf", "-inf", "1e308", "-1e308", "-1", "0", "-0", "1e-300", "abc", "", "1 2 3 4",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0.0..1.0).prop_map(Mutation::Truncate),
        (0.0..1.0).prop_map(Mutation::DropLine),
        (0.0..1.0).prop_map(Mutation::DuplicateLine),
        (0.0..1.0, 0.0..1.0).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        (0.0..1.0, 0..NUMBERS.len()).prop_map(|(a, k)| Mutation::Number(a, k)),
        (0.0..1.0).prop_map(Mutation::UnicodeName),
        (0.0..1.0, 1..3000usize).prop_map(|(a, n)| Mutation::DeepNesting(a, n)),
        (0.0..1.0, 1..3000usize).prop_map(|(a, n)| Mutation::DeepArrays(a, n)),
        (0.0..1.0, "[ -~]{0,12}").prop_map(|(a, s)| Mutation::Junk(a, s)),
    ]
}

fn floor_char(text: &str, at: f64) -> usize {
    let mut i = ((text.len() as f64) * at) as usize;
    while i > 0 && !text.is_char_boundary(i) {
        i -= 1;
    }
    i.min(text.len())
}

fn apply(text: &str, mutations: &[Mutation]) -> String {
    let mut text = text.to_string();
    for m in mutations {
        let lines: Vec<&str> = text.lines().collect();
        let line =
            |at: f64| ((lines.len() as f64 * at) as usize).min(lines.len().saturating_sub(1));
        text = match m {
            Mutation::Truncate(at) => text[..floor_char(&text, *at)].to_string(),
            Mutation::DropLine(at) if !lines.is_empty() => {
                let k = line(*at);
                lines
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != k)
                    .map(|(_, l)| *l)
                    .collect::<Vec<_>>()
                    .join("\n")
            }
            Mutation::DuplicateLine(at) if !lines.is_empty() => {
                let k = line(*at);
                let mut out: Vec<&str> = lines.clone();
                out.insert(k, lines[k]);
                out.join("\n")
            }
            Mutation::SwapLines(a, b) if !lines.is_empty() => {
                let mut out: Vec<&str> = lines.clone();
                out.swap(line(*a), line(*b));
                out.join("\n")
            }
            Mutation::Number(at, k) => {
                // The first number at or after the position becomes another token.
                let start = floor_char(&text, *at);
                match text[start..].find(|c: char| c.is_ascii_digit()) {
                    Some(offset) => {
                        let s = start + offset;
                        let e = text[s..]
                            .find(|c: char| {
                                !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-')
                            })
                            .map_or(text.len(), |o| s + o);
                        format!("{}{}{}", &text[..s], NUMBERS[*k], &text[e..])
                    }
                    None => text,
                }
            }
            Mutation::UnicodeName(at) => {
                let start = floor_char(&text, *at);
                match text[start..]
                    .find("name=\"")
                    .or_else(|| text[start..].find("= \""))
                {
                    Some(offset) => {
                        let s = start + offset;
                        let quote = s + text[s..].find('"').unwrap_or(0) + 1;
                        format!("{}ü名🤖_{}", &text[..quote], &text[quote..])
                    }
                    None => text,
                }
            }
            Mutation::DeepNesting(at, n) => {
                let s = floor_char(&text, *at);
                format!(
                    "{}{}{}{}",
                    &text[..s],
                    "<a>".repeat(*n),
                    "</a>".repeat(*n),
                    &text[s..]
                )
            }
            Mutation::DeepArrays(at, n) if !lines.is_empty() => {
                let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
                out.insert(
                    line(*at),
                    format!("deep = {}{}", "[".repeat(*n), "]".repeat(*n)),
                );
                out.join("\n")
            }
            Mutation::Junk(at, junk) => {
                let s = floor_char(&text, *at);
                format!("{}{junk}{}", &text[..s], &text[s..])
            }
            _ => text,
        };
    }
    text
}

/// Loads a URDF text; what loads is built and evaluated.
fn load_urdf(text: &str) {
    if let Ok(d) = Description::from_urdf_str(text, "fuzz.urdf", &RoleOverrides::default()) {
        let model = Model::new(&d);
        let mut data = Data::new(&model);
        let q = model.neutral();
        let _ = crba(&model, &mut data, &q);
        let _ = bias(&model, &mut data, &q, &q);
        let _ = model.characteristic_length();
    }
}

/// Loads a scenario text against the shipped URDFs; what loads builds its plant and controller.
fn load_scenario(text: &str) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let Ok(config) = ScenarioFile::parse(text) else {
        return;
    };
    if let Ok(s) = Scenario::from_config(config, "fuzz.toml", &dir) {
        let _ = s.controller();
        let _ = s.plant(PlantKind::Analytic);
        let _ = s.plant(PlantKind::Slip);
        let _ = s.run_config(PlantKind::Analytic, false);
    }
}

fn urdfs() -> Vec<String> {
    vec![
        read(&common::urdf("report_ch3.urdf")),
        read(&common::urdf("report_ch4.urdf")),
        read(&common::data("realistic_mm.urdf")),
    ]
}

fn scenarios() -> Vec<String> {
    ["ch3_sim2", "ch4_sim3", "ch5_fast"]
        .iter()
        .map(|n| {
            read(&format!(
                "{}/scenarios/{n}.toml",
                env!("CARGO_MANIFEST_DIR")
            ))
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn mutated_urdfs_load_or_give_an_error(k in 0..3usize, ms in prop::collection::vec(mutation(), 1..4)) {
        load_urdf(&apply(&urdfs()[k], &ms));
    }

    #[test]
    fn mutated_scenarios_load_or_give_an_error(k in 0..3usize, ms in prop::collection::vec(mutation(), 1..4)) {
        load_scenario(&apply(&scenarios()[k], &ms));
    }

    #[test]
    fn mutated_sidecars_load_or_give_an_error(ms in prop::collection::vec(mutation(), 1..4)) {
        let sidecar = "[roles]\nright_wheel = \"right_wheel_joint\"\nleft_wheel = \"left_wheel_joint\"\nwheel_radius = 0.075\nend_effector = \"tool\"\ncasters = [\"caster\"]\n";
        let dir = tempfile::tempdir().expect("temp dir");
        let urdf = dir.path().join("robot.urdf");
        std::fs::write(&urdf, read(&common::urdf("report_ch4.urdf"))).expect("write");
        std::fs::write(dir.path().join("robot.mobman.toml"), apply(sidecar, &ms)).expect("write");
        let _ = Description::from_urdf_file(&urdf);
    }

    #[test]
    fn mutated_sweep_files_load_or_give_an_error(ms in prop::collection::vec(mutation(), 1..4)) {
        let dir = tempfile::tempdir().expect("temp dir");
        let scenario = format!("{}/scenarios/ch5_sim1.toml", env!("CARGO_MANIFEST_DIR"));
        let text = format!(
            "scenario = \"{scenario}\"\nmetric = \"rms_error\"\nx = \"mu\"\n[grid]\nplant = [\"slip\", \"rapier\"]\nmu = [0.1, 0.8]\nspeed = [1.0, 3.0]\npayload = [0.0, 4.0]\nplatform = [\"pd\"]\ngain_scale = [1.0]\n"
        );
        let path = dir.path().join("sweep.toml");
        std::fs::write(&path, apply(&text, &ms)).expect("write");
        if let Ok(sweep) = mobman::sweep::Sweep::load(&path) {
            for v in sweep.variations().iter().take(2) {
                let _ = sweep.scenario(v);
            }
        }
    }
}
