//! Batch throughput (issue 36, docs/performance.md "Batches"): member-steps per second of a
//! batch of 64 members (the analytic plant unless named) of the Chapter 4 robot on one thread and on every core,
//! five rounds of 2000 control steps, the two batches taking turns in blocks of 50 steps (so
//! that both meet the same machine: a shared machine's speed drifts within seconds), then step
//! by step (where the workers wait while the other batch steps, as they wait while a Python
//! policy computes). In the blocks it also steps one single-thread batch of half the members
//! per core, all at once on threads of their own that never wait for each other: the machine's
//! own ceiling for two cores (a core runs slower while the other is busy). Compare the numbers
//! of one run with each other.
//!
//! `cargo run --release --example batch_throughput [-- analytic|slip|rapier [MEMBERS]]`

use mobman::plant::PlantKind;
use mobman::simulation::batch::{Batch, BatchMember};
use std::process::ExitCode;
use std::time::Instant;

const ROUNDS: usize = 5;
const STEPS: usize = 2000;
/// Steps of one batch before the other takes its turn.
const BLOCK: usize = 50;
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

/// Member-steps per second of `one` and `all` over [`STEPS`] steps each, taken in alternating
/// blocks of `block` steps (so that both see the same machine: a shared machine's speed drifts
/// within seconds). With `halves` (one single-thread batch per core, together as many members
/// as `one`), a third rate: the halves stepped at once on their own threads, each without the
/// others, for the machine's own ceiling (what its cores give to work that never waits).
fn rates(
    one: &mut Batch,
    all: &mut Batch,
    halves: Option<&mut [Batch]>,
    block: usize,
) -> Result<(f64, f64, Option<f64>), String> {
    let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
    let mut halves = halves;
    for start in (0..STEPS).step_by(block) {
        let end = (start + block).min(STEPS);
        for k in start..end {
            timed_step(one, k, &mut a)?;
        }
        for k in start..end {
            timed_step(all, k, &mut b)?;
        }
        if let Some(halves) = halves.as_deref_mut() {
            let wall = Instant::now();
            std::thread::scope(|scope| {
                let jobs: Vec<_> = (halves.iter_mut())
                    .map(|h| {
                        scope.spawn(move || {
                            let mut unused = 0.0;
                            (start..end).try_for_each(|k| timed_step(h, k, &mut unused))
                        })
                    })
                    .collect();
                jobs.into_iter()
                    .try_for_each(|j| j.join().map_err(|_| "a half panicked".to_string())?)
            })?;
            c += wall.elapsed().as_secs_f64();
        }
    }
    let rate = |s: f64| (one.len() * STEPS) as f64 / s;
    Ok((rate(a), rate(b), halves.map(|_| rate(c))))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let kind: PlantKind = match args.first().map_or(Ok(PlantKind::Analytic), |a| a.parse()) {
        Ok(kind) => kind,
        Err(e) => {
            eprintln!("error: {e}\nusage: batch_throughput [analytic|slip|rapier] [MEMBERS]");
            return ExitCode::FAILURE;
        }
    };
    let members: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(64);
    let path = format!("{}/scenarios/ch4_sim1.toml", env!("CARGO_MANIFEST_DIR"));
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let list = vec![BatchMember::default(); members];
    let run = || -> Result<(), String> {
        let load =
            |threads| Batch::load(&path, kind, &list, Some(threads)).map_err(|e| e.to_string());
        let (mut one, mut all) = (load(1)?, load(cores)?);
        let half = vec![BatchMember::default(); members.div_ceil(cores)];
        let mut halves = (0..cores)
            .map(|_| Batch::load(&path, kind, &half, Some(1)).map_err(|e| e.to_string()))
            .collect::<Result<Vec<_>, _>>()?;
        println!("{members} {kind}-plant members of ch4_sim1, member-steps per second");
        for (block, how) in [
            (BLOCK, "in alternating blocks of 50 steps"),
            (1, "interleaved step by step"),
        ] {
            println!(
                "{how}:\nround   1 thread  {cores} threads   ratio   ceiling (independent halves)"
            );
            let mut ratios = Vec::new();
            for round in 1..=ROUNDS {
                let blocks = (block > 1).then_some(halves.as_mut_slice());
                let (a, b, c) = rates(&mut one, &mut all, blocks, block)?;
                ratios.push(b / a);
                let ceiling = c.map_or(String::new(), |c| format!("{c:>10.0} {:>7.2}", c / a));
                println!("{round:>5} {a:>10.0} {b:>10.0} {:>7.2}   {ceiling}", b / a);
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
