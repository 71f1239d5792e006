#!/usr/bin/env bash
# Flies METHODS (comma-separated) on the validation layouts (1000-1047 x 4 targets, the six
# congested cells) of each SUITE into PREFIX-SUITE (resuming a finished or partial run
# unless --restart), then prints suite-table.sh's per-suite table for them, unsorted.
#
# usage: scripts/lib/fly-validation.sh [--restart] BIN METHODS PREFIX SUITE...
set -euo pipefail
restart=()
if [ "${1:-}" = --restart ]; then restart=(--restart); shift; fi
bin=$1 methods=$2 prefix=$3
shift 3
for suite in "$@"; do
  "$bin" eval --suite "$suite" --sizes 5,20 --levels low,moderate,high --first-layout 1000 --layouts 48 \
    --methods "$methods" --out "$prefix-$suite" "${restart[@]}" --quiet > /dev/null
done
"$(dirname "$0")/suite-table.sh" "$prefix" "$@"
