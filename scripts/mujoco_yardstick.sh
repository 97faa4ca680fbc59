#!/usr/bin/env bash
# MuJoCo as a second contact engine (docs/validation.md): scripts/yardstick.sh with MuJoCo.
#   scripts/mujoco_yardstick.sh [OUT_DIR] [SCENARIO...]
exec bash "$(dirname "$0")/yardstick.sh" mujoco "$@"
