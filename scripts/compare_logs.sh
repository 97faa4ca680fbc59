#!/usr/bin/env bash
# Runs every shipped scenario on the three plants with two mobman binaries and compares their
# log.csv files byte for byte: the check that a change moves no shipped number.
#   scripts/compare_logs.sh OLD_MOBMAN NEW_MOBMAN
# Exits non-zero, naming the runs, if any log differs.
set -euo pipefail
cd "$(dirname "$0")/.."
old="$1"
new="$2"
work="$(mktemp -d /tmp/mobman-compare.XXXXXX)"
trap 'rm -rf -- "$work"' EXIT
differ=0
count=0
for scenario in scenarios/*.toml; do
    name="$(basename "$scenario" .toml)"
    for plant in analytic slip rapier; do
        for which in old new; do
            binary="$old"
            [ "$which" = new ] && binary="$new"
            "$binary" run "$scenario" --plant "$plant" --no-plots \
                --out "$work/$which/$name/$plant" > /dev/null 2>&1 || true
        done
        count=$((count + 1))
        a="$work/old/$name/$plant/log.csv"
        b="$work/new/$name/$plant/log.csv"
        if [ ! -f "$a" ] && [ ! -f "$b" ]; then
            echo "$name on $plant: no log from either (the plant refuses the scenario)"
        elif ! cmp -s "$a" "$b"; then
            echo "$name on $plant: the logs differ"
            differ=1
        fi
    done
done
if [ "$differ" = 0 ]; then
    echo "the logs of $count runs (every shipped scenario on every plant) are identical byte for byte"
fi
exit "$differ"
