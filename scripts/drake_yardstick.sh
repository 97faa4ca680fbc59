#!/usr/bin/env bash
# Drake as a third contact engine (docs/validation.md): scripts/yardstick.sh with Drake.
#   scripts/drake_yardstick.sh [OUT_DIR] [SCENARIO...]
exec bash "$(dirname "$0")/yardstick.sh" drake "$@"
