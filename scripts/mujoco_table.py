#!/usr/bin/env python3
"""The yardstick table: mobman's three plants against MuJoCo's replay of the analytic run.

    python3 scripts/mujoco_table.py OUT_DIR SCENARIO...

OUT_DIR/<scenario>/{analytic,slip,rapier} are the folders of `mobman run SCENARIO --plant
analytic,slip,rapier --out OUT_DIR/<scenario>`, and OUT_DIR/<scenario>/analytic/mujoco.csv the
yardstick's replay (`scripts/mujoco_yardstick.py`). Prints one Markdown row per scenario: the
final heading of each, and the largest distance of each plant's platform from MuJoCo's.
"""

import csv
import math
import os
import sys


def load(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    out, scenarios = sys.argv[1], sys.argv[2:]
    print("| scenario | final heading: analytic / slip / Rapier / MuJoCo [rad] "
          "| platform's largest distance from MuJoCo's: analytic / slip / Rapier [mm] |")
    print("|---|---|---|")
    for name in scenarios:
        mj = load(os.path.join(out, name, "analytic", "mujoco.csv"))
        headings, distances = [], []
        for plant in ("analytic", "slip", "rapier"):
            path = os.path.join(out, name, plant, "log.csv")
            if not os.path.exists(path):
                headings.append("–")
                distances.append("–")
                continue
            rows = load(path)
            headings.append(f"{float(rows[-1]['base_yaw']):.4f}")
            d = max(math.hypot(float(a["base_x"]) - float(b["base_x"]),
                               float(a["base_y"]) - float(b["base_y"]))
                    for a, b in zip(rows, mj))
            distances.append(f"{1e3 * d:.2f}")
        headings.append(f"{float(mj[-1]['base_yaw']):.4f}")
        print(f"| `{name}` | {' / '.join(headings)} | {' / '.join(distances)} |")


if __name__ == "__main__":
    main()
