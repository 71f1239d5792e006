#!/usr/bin/env bash
# Flies METHODS (comma-separated shield settings) on the validation layouts of the paper
# suite and the four families into OUT/validation-SUITE (via fly-validation.sh), then
# prints success per suite and the mean over the five, best first, and the paper suite's
# 20 x 20 high cell with its collisions with movers.
#
# usage: scripts/lib/shield-sweep.sh BIN METHODS OUT
set -euo pipefail
bin=$1 methods=$2 out=$3
echo "validation success % (paper forest walls arena traffic, mean)"
"$(dirname "$0")/fly-validation.sh" "$bin" "$methods" "$out/validation" paper forest walls arena traffic |
  sort -k8,8nr
echo "paper 20 x 20 high: success %, collisions with movers"
awk -F, 'NR > 1 && $2 == 20 && $3 == "high" { printf "%s %.1f %s\n", $1, 100 * $6, $23 }' "$out/validation-paper/summary.csv"
