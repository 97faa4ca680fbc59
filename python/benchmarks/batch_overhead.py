"""The per-member-step overhead of `Batch.step` called from Python, against the same steps looped
in Rust (`Batch.step_many`), and the batch's throughput on one thread and on every core.

    python python/benchmarks/batch_overhead.py [--members 64] [--steps 500] [--repeats 7]

The members are the Chapter 4 robot (`scenarios/ch4_sim1.toml`, 1 ms control period) on the
analytic plant, each holding its gravity torques; every measurement is a fresh batch. The
overhead is the difference of the two loops' medians over the repeats, per member-step, measured
inside one run (these machines are shared: compare the numbers of one run with each other).
Build the package in release (`pip install ./python`) first.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import numpy as np

import mobman

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios/ch4_sim1.toml"


def hold_torques(members: int) -> np.ndarray:
    scenario = mobman.Scenario.load(SCENARIO)
    q0, _ = scenario.initial()
    d = scenario.robot.dynamics(q=q0)
    return np.ascontiguousarray(np.tile(d.S.T @ d.g, (members, 1)))


def python_loop(tau, steps, threads, sense):
    batch = mobman.Batch(SCENARIO, "analytic", members=len(tau), threads=threads)
    start = time.perf_counter()
    for _ in range(steps):
        if sense:
            batch.sense()
        batch.step(tau)
    return time.perf_counter() - start


def rust_loop(tau, steps, threads):
    batch = mobman.Batch(SCENARIO, "analytic", members=len(tau), threads=threads)
    start = time.perf_counter()
    batch.step_many(tau, steps)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--members", type=int, default=64)
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    tau = hold_torques(args.members)
    cores = os.cpu_count() or 1
    member_steps = args.members * args.steps
    print(f"mobman {mobman.__version__}: {args.members} analytic members, {args.steps} steps, "
          f"median of {args.repeats}")
    print(f"{'threads':>7} {'Rust loop':>12} {'Python step':>12} {'overhead':>10} {'+ sense':>12} "
          f"{'overhead':>10} {'member-steps/s':>15}")
    print(f"{'':7} {'[µs/m-step]':>12} {'[µs/m-step]':>12} {'[µs]':>10} {'[µs/m-step]':>12} "
          f"{'[µs]':>10} {'(Rust loop)':>15}")
    for threads in sorted({1, cores}):
        rust, bare, sensed = [], [], []
        for _ in range(args.repeats):
            rust.append(rust_loop(tau, args.steps, threads))
            bare.append(python_loop(tau, args.steps, threads, sense=False))
            sensed.append(python_loop(tau, args.steps, threads, sense=True))
        r, b, s = (1e6 * statistics.median(x) / member_steps for x in (rust, bare, sensed))
        print(f"{threads:7} {r:12.3f} {b:12.3f} {b - r:10.3f} {s:12.3f} {s - r:10.3f} {1e6 / r:15.0f}")


if __name__ == "__main__":
    main()
