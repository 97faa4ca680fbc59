#!/usr/bin/env bash
# Drake as a third contact engine beside mobman's plants and MuJoCo (docs/validation.md, "Second
# engines"): makes a virtual environment with Drake and NumPy from the registry, runs each
# scenario on the three plants, replays the analytic run's torques in Drake and prints the table
# (with MuJoCo's column where scripts/mujoco_yardstick.sh left its replay). Not part of CI.
#
#   scripts/drake_yardstick.sh [OUT_DIR] [SCENARIO...]   (default: out/yardstick, the shipped
#                                                         drive and reach scenarios)
# A SCENARIO is a name in scenarios/ or a path to a scenario file.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/yardstick}"
shift || true
scenarios=("$@")
[ ${#scenarios[@]} -gt 0 ] || scenarios=(ch4_sim1 twist_drive mini_drive mini_reach big_drive big_reach)
venv="${DRAKE_VENV:-target/drake-venv}"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install --quiet drake numpy
if [ -z "${MOBMAN:-}" ]; then
    [ -x target/release/mobman ] || cargo build --release --locked --bin mobman
    MOBMAN="$PWD/target/release/mobman"
fi
export MOBMAN
names=()
for scenario in "${scenarios[@]}"; do
    file="$scenario"
    [ -f "$file" ] || file="scenarios/$scenario.toml"
    name="$(basename "$file" .toml)"
    names+=("$name")
    "$MOBMAN" run "$file" --plant analytic,slip,rapier --out "$out/$name" --no-plots > /dev/null || true
    "$venv/bin/python" scripts/drake_yardstick.py "$out/$name/analytic"
done
"$venv/bin/python" scripts/yardstick_table.py "$out" "${names[@]}"
