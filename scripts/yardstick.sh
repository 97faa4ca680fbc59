#!/usr/bin/env bash
# A second contact engine beside mobman's plants (docs/validation.md, "Second engines"): makes a
# virtual environment with the engine and NumPy from the registry, runs each scenario on the
# three plants, replays the analytic run's torques in the engine and prints the table (with the
# other engine's rows where its replays are already there). On uneven ground (obstacles or a
# heightfield: the planar plants stop there, typed) the engine replays the Rapier run's torques
# instead. Not part of CI.
#
#   scripts/yardstick.sh ENGINE [--replay] [OUT_DIR] [SCENARIO...]
#       ENGINE: mujoco or drake; default OUT_DIR out/yardstick, the shipped drive and reach
#       scenarios. --replay: the slip and Rapier plants replay the analytic run's torques open
#       loop too (`mobman replay`), as the engine does, instead of running the controller.
# A SCENARIO is a name in scenarios/ or a path to a scenario file. ENGINE_VENV (MUJOCO_VENV,
# DRAKE_VENV) names the virtual environment, else target/ENGINE-venv; MOBMAN the binary.
set -euo pipefail
cd "$(dirname "$0")/.."
engine="$1"
shift
case "$engine" in
    mujoco) package=mujoco; venv="${MUJOCO_VENV:-target/mujoco-venv}" ;;
    drake) package=drake; venv="${DRAKE_VENV:-target/drake-venv}" ;;
    *) echo "usage: scripts/yardstick.sh mujoco|drake [OUT_DIR] [SCENARIO...]" >&2; exit 2 ;;
esac
replay=false
if [ "${1:-}" = "--replay" ]; then
    replay=true
    shift
fi
out="${1:-out/yardstick}"
shift || true
scenarios=("$@")
[ ${#scenarios[@]} -gt 0 ] || scenarios=(ch4_sim1 twist_drive mini_drive mini_reach big_drive big_reach)
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install --quiet "$package" numpy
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
    replayed=analytic
    if "$venv/bin/python" scripts/yardstick_robot.py --uneven "$file"; then
        # Uneven ground: the planar plants stop, typed; the engine replays the Rapier run.
        replayed=rapier
    fi
    if $replay && [ "$replayed" = analytic ]; then
        "$MOBMAN" run "$file" --plant analytic --out "$out/$name/analytic" --no-plots > /dev/null || true
        log="$out/$name/analytic/log.csv"
        duration="$(tail -n 1 "$log" | cut -d, -f1)"
        for plant in slip rapier; do
            "$MOBMAN" replay "$log" --scenario "$file" --plant "$plant" --duration "$duration" \
                --out "$out/$name/$plant" > /dev/null || true
        done
    else
        "$MOBMAN" run "$file" --plant analytic,slip,rapier --out "$out/$name" --no-plots > /dev/null || true
    fi
    "$venv/bin/python" "scripts/${engine}_yardstick.py" "$out/$name/$replayed"
done
"$venv/bin/python" scripts/yardstick_table.py "$out" "${names[@]}"
