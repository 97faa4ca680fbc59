"""Runs a shipped scenario on mobman's three plants and compares them: the starting point of a
plant comparison in Python.

    python python/examples/compare_plants.py [scenarios/big_reach.toml] [--out out/compare_plants]

Prints each plant's summary and its distance from the analytic (no-slip) run, and, when
matplotlib is installed (`pip install matplotlib`), draws the platform paths, the end-effector
error (for a controller that tracks the end effector) and each plant's distance from the
analytic platform into `<out>/compare_plants.png`; each run's own files (log.csv,
summary.json, figures) go to `<out>/<plant>/`, as `mobman run` writes them.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import mobman

ROOT = Path(__file__).resolve().parents[2]
COLOURS = {"analytic": "#1f77b4", "slip": "#2ca02c", "rapier": "#d62728"}


def main() -> None:
    parser = argparse.ArgumentParser(description="mobman's three plants on one scenario")
    parser.add_argument("scenario", nargs="?", default=str(ROOT / "scenarios/big_reach.toml"))
    parser.add_argument("--out", default="out/compare_plants")
    parser.add_argument("--duration", type=float, help="cut the run to this many seconds")
    args = parser.parse_args()

    overrides = {} if args.duration is None else {"duration": args.duration}
    scenario = mobman.Scenario.load(args.scenario, **overrides)
    out = Path(args.out)
    runs = {}
    for plant in mobman.PLANTS:
        run = mobman.run(scenario, plant=plant)
        run.save(out / plant)
        runs[plant] = run
        print(run.summary_text())

    print(f"against the analytic plant ({scenario.name}):")
    print(f"{'plant':8} {'platform max [mm]':>18} {'heading max [deg]':>18} {'end effector max [mm]':>22}")
    for plant in ("slip", "rapier"):
        c = mobman.compare(runs["analytic"], runs[plant])
        print(
            f"{plant:8} {1e3 * c['platform_position']['max']:18.3f} "
            f"{c['heading_deg']['max']:18.4f} {1e3 * c['end_effector']['max']:22.3f}"
        )

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no compare_plants.png (pip install matplotlib)")
        return
    fig, (paths, errors, apart) = plt.subplots(1, 3, figsize=(15, 4.5))
    reference = runs["analytic"].log
    tracks_end_effector = runs["analytic"].summary["tracking"] == "end_effector"
    for plant, run in runs.items():
        log = run.log
        paths.plot(log["base_x"], log["base_y"], color=COLOURS[plant], label=plant)
        if tracks_end_effector:
            error = np.sqrt(log["ee_err_x"] ** 2 + log["ee_err_y"] ** 2 + log["ee_err_z"] ** 2)
            errors.plot(log["t"], 1e3 * error, color=COLOURS[plant], label=plant)
        if plant != "analytic":
            n = min(len(log["t"]), len(reference["t"]))
            distance = np.hypot(
                log["base_x"][:n] - reference["base_x"][:n],
                log["base_y"][:n] - reference["base_y"][:n],
            )
            apart.plot(log["t"][:n], 1e3 * distance, color=COLOURS[plant], label=plant)
    paths.set(xlabel="x [m]", ylabel="y [m]", title="platform path")
    paths.set_aspect("equal", adjustable="datalim")
    errors.set(xlabel="t [s]", ylabel="|e| [mm]", title="end-effector error")
    if not tracks_end_effector:
        errors.text(0.5, 0.5, "this controller does not track the end effector",
                    ha="center", va="center", transform=errors.transAxes)
    apart.set(xlabel="t [s]", ylabel="distance [mm]", title="platform's distance from the analytic plant's")
    for axes in (paths, errors, apart):
        axes.grid(True, alpha=0.3)
        if axes.get_legend_handles_labels()[0]:
            axes.legend()
    fig.suptitle(scenario.name)
    fig.tight_layout()
    figure = out / "compare_plants.png"
    fig.savefig(figure, dpi=120)
    print(f"wrote {figure}")


if __name__ == "__main__":
    main()
