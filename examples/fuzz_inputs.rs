//! A long fuzz run of the surfaces a hostile file reaches: mesh files (COLLADA with hostile
//! counts, strides, offsets and indices; OBJ with hostile indices; binary STL with hostile
//! triangle counts; random bytes of each), CSV trajectories, logs read back (decimated or not),
//! scenario files mutated key by key, and the shell quoting of generated scripts (checked by a
//! real `sh` on a share of the inputs). Every input must give a value or an error: a panic
//! (caught and counted) fails the run. Deterministic: the same seed gives the same inputs.
//!
//! ```sh
//! cargo run --release --example fuzz_inputs              # 10⁵ inputs
//! cargo run --release --example fuzz_inputs -- 20000 7   # inputs, seed
//! ```
//!
//! The result of the last long run is in docs/validation.md ("Hostile inputs").

use mobman::safety::guard::catch;

/// `f` run with its panics caught: `Err` a panic's message, `Ok(Err)` the error it returned.
fn guarded<E: std::fmt::Display>(
    f: impl FnOnce() -> Result<(), E>,
) -> Result<Result<(), String>, String> {
    catch(|| f().map_err(|e| e.to_string())).map_err(|p| p.message)
}
use std::collections::BTreeMap;
use std::path::Path;

/// SplitMix64: a small deterministic generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }
    /// A number as an attacker picks one: small, near a power of two, or anything.
    fn hostile(&mut self) -> u64 {
        match self.below(4) {
            0 => self.below(16),
            1 => (1u64 << self.below(64))
                .wrapping_add(self.below(3))
                .wrapping_sub(1),
            2 => self.below(5_000_000_000),
            _ => self.next(),
        }
    }
    fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.next() as u8).collect()
    }
}

const TETRAHEDRON: &str = r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="@COUNT@">0 0 0 1 0 0 0 1 0 0 0 1</float_array>
<technique_common><accessor source="#pa" count="@ACCESSOR@" stride="@STRIDE@">
<param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
</accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<@KIND@ count="@TRIANGLES@"><input semantic="VERTEX" source="#v" offset="@OFFSET@"/>@VCOUNT@<p>@P@</p></@KIND@>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#g"/></node>
</visual_scene></library_visual_scenes><scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##;

fn collada(rng: &mut Rng) -> String {
    let pick = |sane: u64, rng: &mut Rng| {
        if rng.below(3) == 0 {
            rng.hostile().to_string()
        } else {
            sane.to_string()
        }
    };
    let kind = ["triangles", "triangles", "polylist", "lines"][rng.below(4) as usize];
    // A sane file has `primitives` triangles (two lines each for `lines`) of indices 0..3;
    // one in three numbers below is then made hostile.
    let primitives = 1 + rng.below(4);
    let corners = if kind == "lines" { 2 } else { 3 };
    let indices: Vec<String> = (0..primitives * corners)
        .map(|_| {
            if rng.below(8) == 0 {
                rng.hostile().to_string()
            } else {
                rng.below(4).to_string()
            }
        })
        .collect();
    let vcount = if kind == "polylist" {
        let counts: Vec<String> = (0..primitives).map(|_| pick(3, rng)).collect();
        format!("<vcount>{}</vcount>", counts.join(" "))
    } else {
        String::new()
    };
    TETRAHEDRON
        .replace("@COUNT@", &pick(12, rng))
        .replace("@ACCESSOR@", &pick(4, rng))
        .replace("@STRIDE@", &pick(3, rng))
        .replace("@TRIANGLES@", &pick(primitives, rng))
        .replace("@OFFSET@", &pick(0, rng))
        .replace("@VCOUNT@", &vcount)
        .replace("@KIND@", kind)
        .replace("@P@", &indices.join(" "))
}

fn obj(rng: &mut Rng) -> String {
    let mut text = String::new();
    for _ in 0..rng.below(8) {
        text += &format!("v {} {} {}\n", rng.below(9), rng.below(9), rng.below(9));
    }
    for _ in 0..rng.below(8) {
        let index = |rng: &mut Rng| match rng.below(4) {
            0 => format!("-{}", rng.hostile()),
            1 => rng.hostile().to_string(),
            _ => (1 + rng.below(8)).to_string(),
        };
        text += &format!("f {} {} {}\n", index(rng), index(rng), index(rng));
    }
    if rng.below(6) == 0 {
        text += "mtllib /dev/zero\nusemtl x\n";
    }
    text
}

fn stl(rng: &mut Rng) -> Vec<u8> {
    let mut bytes = vec![0u8; 80];
    let count = if rng.below(2) == 0 {
        rng.hostile() as u32
    } else {
        rng.below(4) as u32
    };
    bytes.extend(count.to_le_bytes());
    let body = rng.below(4 * 50 + 10) as usize;
    bytes.extend(rng.bytes(body));
    bytes
}

fn csv_text(rng: &mut Rng) -> String {
    let names = ["t", "x", "y", "z", "base_x", "t", "x"];
    // Half the files have the columns a trajectory and a log need, then extras.
    let mut columns: Vec<&str> = if rng.below(2) == 0 {
        vec!["t", "x", "y", "z"]
    } else {
        Vec::new()
    };
    for _ in 0..rng.below(4) {
        columns.push(names[rng.below(names.len() as u64) as usize]);
    }
    if columns.is_empty() {
        columns.push("t");
    }
    let mut text = columns.join(",") + "\n";
    let values = ["NaN", "inf", "1e308", "abc", "", "-1"];
    for k in 0..rng.below(12) {
        let row: Vec<String> = (0..columns.len() + usize::from(rng.below(16) == 0))
            .map(|c| {
                // Mostly a sane, increasing time and small numbers; now and then not.
                if rng.below(10) == 0 {
                    values[rng.below(values.len() as u64) as usize].to_string()
                } else if c == 0 {
                    k.to_string()
                } else {
                    (rng.below(100) as f64 / 10.0).to_string()
                }
            })
            .collect();
        text += &row.join(",");
        text += "\n";
    }
    text
}

/// A shipped scenario with one value replaced by a hostile one.
fn scenario_text(rng: &mut Rng, base: &str) -> String {
    let lines: Vec<&str> = base.lines().collect();
    let k = rng.below(lines.len() as u64) as usize;
    let values = [
        "1e300",
        "-1",
        "0",
        "nan",
        "inf",
        "1e-300",
        "\"x\"",
        "[]",
        "[1e300, -1e300]",
        "{}",
        "18446744073709551615",
        "\"../../../../etc/passwd\"",
    ];
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    if let Some((key, _)) = lines[k].split_once('=') {
        out[k] = format!("{key}= {}", values[rng.below(values.len() as u64) as usize]);
    }
    out.join("\n")
}

fn shell_word(rng: &mut Rng) -> String {
    let alphabet: Vec<char> = "a $()`'\";|&<>*?[]{}~#!\\\t%\u{e9}".chars().collect();
    (0..rng.below(12))
        .map(|_| alphabet[rng.below(alphabet.len() as u64) as usize])
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let inputs: u64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(100_000);
    let seed: u64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(31);
    let mut rng = Rng(seed);
    let dir = match tempfile::tempdir() {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: cannot make a temporary folder: {e}");
            std::process::exit(1);
        }
    };
    let root = env!("CARGO_MANIFEST_DIR");
    let base = std::fs::read_to_string(format!("{root}/scenarios/mini_drive.toml"))
        .unwrap_or_default()
        .replace("../urdf/", &format!("{root}/urdf/"));
    // Per surface: inputs, values, errors, panics.
    let mut table: BTreeMap<&str, [u64; 4]> = BTreeMap::new();
    let mut panics: Vec<String> = Vec::new();
    let mut first_errors: BTreeMap<&str, String> = BTreeMap::new();
    let started = std::time::Instant::now();
    for k in 0..inputs {
        let surface = [
            "COLLADA",
            "COLLADA",
            "OBJ",
            "STL",
            "mesh bytes",
            "CSV trajectory",
            "log",
            "scenario",
            "shell word",
        ][(k % 9) as usize];
        let file = |name: &str, bytes: &[u8]| -> std::path::PathBuf {
            let path = dir.path().join(name);
            let _ = std::fs::write(&path, bytes);
            path
        };
        let outcome: Result<Result<(), String>, String> = match surface {
            "COLLADA" => {
                let path = file("m.dae", collada(&mut rng).as_bytes());
                guarded(|| mobman::description::mesh::read_triangles(&path).map(|_| ()))
            }
            "OBJ" => {
                let path = file("m.obj", obj(&mut rng).as_bytes());
                guarded(|| mobman::description::mesh::read_triangles(&path).map(|_| ()))
            }
            "STL" => {
                let path = file("m.stl", &stl(&mut rng));
                guarded(|| mobman::description::mesh::read_triangles(&path).map(|_| ()))
            }
            "mesh bytes" => {
                let ext = ["dae", "obj", "stl"][rng.below(3) as usize];
                let n = rng.below(300) as usize;
                let path = file(&format!("r.{ext}"), &rng.bytes(n));
                guarded(|| mobman::description::mesh::read_triangles(&path).map(|_| ()))
            }
            "CSV trajectory" => {
                let path = file("path.csv", csv_text(&mut rng).as_bytes());
                guarded(|| {
                    mobman::trajectory::SampledPath::from_csv(&path)
                        .map(|_| ())
                        .map_err(|e| e.to_string())
                })
            }
            "log" => {
                let path = file("log.csv", csv_text(&mut rng).as_bytes());
                let max = [usize::MAX, 1, 2, 3, 5][rng.below(5) as usize];
                guarded(|| {
                    mobman::log::Log::read_csv_decimated(&path, max)
                        .map(|_| ())
                        .map_err(|e| e.to_string())
                })
            }
            "scenario" => {
                let text = scenario_text(&mut rng, &base);
                guarded(|| {
                    let config =
                        mobman::simulation::ScenarioFile::parse(&text).map_err(|e| e.message)?;
                    mobman::simulation::Scenario::from_config(config, "fuzz.toml", Path::new(root))
                        .map(|_| ())
                        .map_err(|e| e.to_string())
                })
            }
            _ => {
                let word = shell_word(&mut rng);
                // Every 50th word goes through a real shell: it must come back unchanged.
                let check = k % 50 == 8;
                guarded(
                    || match mobman::safety::shell::quote_as(&word, "a fuzz word") {
                        Ok(quoted) if check => std::process::Command::new("sh")
                            .arg("-c")
                            .arg(format!("printf %s {quoted}"))
                            .output()
                            .map(|o| {
                                assert_eq!(String::from_utf8_lossy(&o.stdout), word, "{quoted}");
                            })
                            .map_err(|e| e.to_string()),
                        Ok(_) => Ok(()),
                        Err(e) => Err(e.to_string()),
                    },
                )
            }
        };
        let row = table.entry(surface).or_insert([0; 4]);
        row[0] += 1;
        match outcome {
            Ok(Ok(())) => row[1] += 1,
            Ok(Err(error)) => {
                row[2] += 1;
                first_errors.entry(surface).or_insert(error);
            }
            Err(panic) => {
                row[3] += 1;
                if panics.len() < 20 {
                    panics.push(format!("{surface} (input {k}): {panic}"));
                }
            }
        }
        if (k + 1) % 10_000 == 0 {
            eprintln!(
                "{} of {inputs} inputs, {:.0} s",
                k + 1,
                started.elapsed().as_secs_f64()
            );
        }
    }
    println!(
        "{inputs} hostile inputs (seed {seed}) in {:.1} s\n",
        started.elapsed().as_secs_f64()
    );
    println!(
        "{:<16} {:>8} {:>8} {:>8} {:>8}",
        "surface", "inputs", "values", "errors", "panics"
    );
    for (surface, [n, ok, err, panic]) in &table {
        println!("{surface:<16} {n:>8} {ok:>8} {err:>8} {panic:>8}");
    }
    println!("\nthe first error of each surface:");
    for (surface, error) in &first_errors {
        let short: String = error.chars().take(160).collect();
        println!("  {surface}: {short}");
    }
    if !panics.is_empty() {
        println!("\npanics:");
        for p in &panics {
            println!("  {p}");
        }
        std::process::exit(1);
    }
}
