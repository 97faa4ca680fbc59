"""The per-step overhead of `Simulation.step` called from Python, against the same steps looped
in Rust (`Simulation.step_many`), on every plant.

    python python/benchmarks/step_overhead.py [--steps 2000] [--repeats 7]

Each measurement is a fresh simulation of the Chapter 4 robot (`scenarios/ch4_sim1.toml`, 1 ms
control period) holding its gravity torques; the overhead is the difference of the two loops'
medians over the repeats, per step, measured inside one run (these machines are shared, so
compare the numbers of one run with each other, not with another run's). Build the package in
release (`pip install ./python`) first: a development build measures unoptimised code.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

import mobman

ROOT = Path(__file__).resolve().parents[2]


def hold_torques(scenario: mobman.Scenario) -> np.ndarray:
    q0, _ = scenario.initial()
    d = scenario.robot.dynamics(q=q0)
    return d.S.T @ d.g


def python_loop(scenario, plant, tau, steps, sense):
    sim = mobman.Simulation(scenario, plant=plant)
    start = time.perf_counter()
    if sense:
        for _ in range(steps):
            sim.sense()
            sim.step(tau)
    else:
        for _ in range(steps):
            sim.step(tau)
    return time.perf_counter() - start


def rust_loop(scenario, plant, tau, steps):
    sim = mobman.Simulation(scenario, plant=plant)
    start = time.perf_counter()
    sim.step_many(tau, steps)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    scenario = mobman.Scenario.load(ROOT / "scenarios/ch4_sim1.toml")
    tau = hold_torques(scenario)
    n = args.steps
    print(f"mobman {mobman.__version__}: {n} control steps of 1 ms, median of {args.repeats}")
    print(f"{'plant':10} {'Rust loop':>12} {'Python step':>12} {'overhead':>10} {'+ sense':>12} {'overhead':>10}")
    print(f"{'':10} {'[µs/step]':>12} {'[µs/step]':>12} {'[µs/step]':>10} {'[µs/step]':>12} {'[µs/step]':>10}")
    for plant in mobman.PLANTS:
        rust, bare, sensed = [], [], []
        for _ in range(args.repeats):
            rust.append(rust_loop(scenario, plant, tau, n))
            bare.append(python_loop(scenario, plant, tau, n, sense=False))
            sensed.append(python_loop(scenario, plant, tau, n, sense=True))
        r, b, s = (1e6 * statistics.median(x) / n for x in (rust, bare, sensed))
        print(f"{plant:10} {r:12.2f} {b:12.2f} {b - r:10.2f} {s:12.2f} {s - r:10.2f}")


if __name__ == "__main__":
    main()
