#!/usr/bin/env python3
"""The yardstick table: mobman's three plants against the second engines' replays of the
analytic run (MuJoCo, Drake; whichever replays exist), or on uneven ground of the Rapier run.

    python3 scripts/yardstick_table.py OUT_DIR SCENARIO...

OUT_DIR/<scenario>/{analytic,slip,rapier} are the folders of `mobman run SCENARIO --plant
analytic,slip,rapier --out OUT_DIR/<scenario>`, and OUT_DIR/<scenario>/analytic/mujoco.csv and
drake.csv the replays (in rapier/ instead on uneven ground) (`scripts/mujoco_yardstick.py`, `scripts/drake_yardstick.py`). Prints one
Markdown row per scenario and engine: the final heading of each plant and of the engine, and the
largest distance of each plant's platform from the engine's.
"""

import csv
import math
import os
import sys

ENGINES = (("mujoco.csv", "MuJoCo"), ("drake.csv", "Drake"))


def load(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    out, scenarios = sys.argv[1], sys.argv[2:]
    print("| scenario | engine | final heading: analytic / slip / Rapier / engine [rad] "
          "| platform's largest distance from the engine's: analytic / slip / Rapier [mm] |")
    print("|---|---|---|---|")
    for name in scenarios:
        for file, engine in ENGINES:
            # The analytic run's replay, or on uneven ground the Rapier run's (yardstick.sh).
            replays = [(plant, os.path.join(out, name, plant, file)) for plant in ("analytic", "rapier")]
            replays = [(plant, path) for plant, path in replays if os.path.exists(path)]
            if not replays:
                continue
            replayed, replay = replays[0]
            label = engine if replayed == "analytic" else f"{engine} (replays Rapier)"
            other = load(replay)
            headings, distances = [], []
            for plant in ("analytic", "slip", "rapier"):
                path = os.path.join(out, name, plant, "log.csv")
                rows = load(path) if os.path.exists(path) else []
                if len(rows) < len(other):
                    headings.append("stops")
                    distances.append("–")
                    continue
                headings.append(f"{float(rows[-1]['base_yaw']):.4f}")
                d = max(math.hypot(float(a["base_x"]) - float(b["base_x"]),
                                   float(a["base_y"]) - float(b["base_y"]))
                        for a, b in zip(rows, other))
                distances.append(f"{1e3 * d:.2f}")
            headings.append(f"{float(other[-1]['base_yaw']):.4f}")
            print(f"| `{name}` | {label} | {' / '.join(headings)} | {' / '.join(distances)} |")


if __name__ == "__main__":
    main()
