//! The `run` bench's three loops (Chapter 4 Sim. III, 1 ms steps) as a program, for instruction
//! counts that do not depend on the machine's load: the bare plant step under constant
//! torques, the closed loop keeping only its summary, and the closed loop streaming its full
//! log. `valgrind --tool=callgrind` of a 2 s run minus that of a 1 s run gives the
//! instructions of 1000 control steps (the README's "Speed" section reports them).
//!
//! `cargo run --release --example loop_steps -- analytic|rapier|slip bare|summary|log SECONDS`

use mobman::plant::PlantKind;
use mobman::simulation::{run, Scenario};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [plant, mode, seconds] = args.as_slice() else {
        return Err("usage: loop_steps analytic|rapier|slip bare|summary|log SECONDS".into());
    };
    let kind = match plant.as_str() {
        "analytic" => PlantKind::Analytic,
        "rapier" => PlantKind::Rapier,
        "slip" => PlantKind::Slip,
        other => return Err(format!("unknown plant {other:?}").into()),
    };
    let seconds: f64 = seconds.parse()?;
    let path = format!("{}/scenarios/ch4_sim3.toml", env!("CARGO_MANIFEST_DIR"));
    let s = Scenario::load(&path)?;
    let mut p = s.plant(kind)?;
    let steps = (seconds / s.config.simulation.control_period).round() as usize;
    if mode == "bare" {
        let torques = [0.5, 0.4, 0.0, 35.0, 10.0];
        for _ in 0..steps {
            p.set_torques(&torques)?;
            p.step()?;
        }
        println!("{steps} bare steps: x = {:.9} m", p.sense().q[0]);
        return Ok(());
    }
    let dir = tempfile::tempdir()?;
    let mut config = s.run_config(kind, false);
    config.duration = seconds - 0.5 * s.config.simulation.control_period;
    match mode.as_str() {
        "summary" => config.summary_only = true,
        "log" => config.stream = Some(dir.path().join("log.csv")),
        other => return Err(format!("unknown mode {other:?}").into()),
    }
    let mut controller = s.controller()?;
    let outcome = run(
        p.as_mut(),
        controller.as_mut(),
        &s.config.trajectory,
        &config,
    );
    println!(
        "{steps} closed-loop steps ({mode}): rms error {:.9} m",
        outcome.summary.rms_error
    );
    Ok(())
}
