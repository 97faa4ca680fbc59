//! Batch throughput (issue 36, docs/performance.md "Batches"): member-steps per second of a
//! batch of 64 analytic-plant members of the Chapter 4 robot on one thread and on every core,
//! three rounds of 2000 control steps, each batch's steps back to back, then interleaved step by
//! step (where the pool's threads wait while the other batch steps, as they wait while a Python
//! policy computes). Compare the numbers of one run with each other: the machine is shared.
//!
//! `cargo run --release --example batch_throughput [-- MEMBERS]`

use mobman::plant::PlantKind;
use mobman::simulation::batch::{Batch, BatchMember};
use std::process::ExitCode;
use std::time::Instant;

const ROUNDS: usize = 3;
const STEPS: usize = 2000;
/// Steps between resets of every member (the members hold zero torques and their arms fall
/// towards a joint limit; the resets are not timed).
const STEPS_BETWEEN_RESETS: usize = 200;

/// One timed step of `batch` (every member reset first every [`STEPS_BETWEEN_RESETS`]).
fn timed_step(batch: &mut Batch, k: usize, seconds: &mut f64) -> Result<(), String> {
    let n = batch.len();
    if k % STEPS_BETWEEN_RESETS == 0 {
        for i in 0..n {
            batch.reset(i).map_err(|e| e.to_string())?;
        }
    }
    let tau = vec![0.0; n * batch.nu()];
    let mut running = vec![true; n];
    let start = Instant::now();
    batch.step(&tau, &mut running).map_err(|e| e.to_string())?;
    *seconds += start.elapsed().as_secs_f64();
    if running.iter().any(|r| !r) {
        return Err(format!("a member stopped at step {k}"));
    }
    Ok(())
}

/// Member-steps per second of `one` and `all` over [`STEPS`] steps each, back to back or
/// interleaved.
fn rates(one: &mut Batch, all: &mut Batch, interleaved: bool) -> Result<(f64, f64), String> {
    let (mut a, mut b) = (0.0, 0.0);
    if interleaved {
        for k in 0..STEPS {
            timed_step(one, k, &mut a)?;
            timed_step(all, k, &mut b)?;
        }
    } else {
        for k in 0..STEPS {
            timed_step(one, k, &mut a)?;
        }
        for k in 0..STEPS {
            timed_step(all, k, &mut b)?;
        }
    }
    let rate = |s: f64| (one.len() * STEPS) as f64 / s;
    Ok((rate(a), rate(b)))
}

fn main() -> ExitCode {
    let members: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(64);
    let path = format!("{}/scenarios/ch4_sim1.toml", env!("CARGO_MANIFEST_DIR"));
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let list = vec![BatchMember::default(); members];
    let run = || -> Result<(), String> {
        let load = |threads| {
            Batch::load(&path, PlantKind::Analytic, &list, Some(threads)).map_err(|e| e.to_string())
        };
        let (mut one, mut all) = (load(1)?, load(cores)?);
        println!("{members} analytic members of ch4_sim1, member-steps per second");
        for interleaved in [false, true] {
            let how = if interleaved {
                "interleaved step by step"
            } else {
                "back to back"
            };
            println!("{how}:\nround   1 thread  {cores} threads   ratio");
            let mut ratios = Vec::new();
            for round in 1..=ROUNDS {
                let (a, b) = rates(&mut one, &mut all, interleaved)?;
                ratios.push(b / a);
                println!("{round:>5} {a:>10.0} {b:>10.0} {:>7.2}", b / a);
            }
            ratios.sort_by(f64::total_cmp);
            println!("median ratio {:.2}", ratios[ROUNDS / 2]);
        }
        Ok(())
    };
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
