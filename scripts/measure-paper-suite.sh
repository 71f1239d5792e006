#!/usr/bin/env bash
# The README's results table: every shipped learned planner, alone and behind the shield
# and the geofence, beside MPC, DWA (the same wrappers), the blind goal planner behind the
# shield and the oracle, on the calibrated paper suite's test layouts (0-95 x the first 4
# targets, the six congested cells, 384 episodes per cell; kinematic model, noise on).
# Prints success % per method and cell, and the exits of the fenced and unfenced
# ppo-trinav+shield in 5 x 5.
#
# usage: scripts/measure-paper-suite.sh [OUT_DIR] (default runs/paper-suite). TRINAV
# (default target/release/trinav) names the binary; SUITE (default paper) the suite.
# About 20 minutes on 2 cores. Same binary, same numbers: every episode is seeded.
set -euo pipefail
out=${1:-runs/paper-suite}
bin=${TRINAV:-target/release/trinav}
suite=${SUITE:-paper}
methods=(
  ppo-standard ppo-standard-dagger ppo-enhanced-dagger ppo-nomap ppo-nomap-mix ppo-trinav
  ppo-trinav+shield ppo-trinav+shield+fence
  ppo-standard-dagger+shield ppo-enhanced-dagger+shield
  ppo-standard-dagger+shield+fence ppo-enhanced-dagger+shield+fence
  mpc dwa mpc+shield dwa+shield mpc+shield+fence dwa+shield+fence goal+shield oracle
)
"$bin" eval --suite "$suite" --sizes 5,20 --levels low,moderate,high --layouts 96 \
  --methods "$(IFS=,; echo "${methods[*]}")" --out "$out" --quiet > /dev/null
echo "success % on $suite (5 x 5 low / moderate / high, 20 x 20 low / moderate / high)"
awk -F, 'NR > 1 { v[$1] = v[$1] sprintf(" %5.1f", 100 * $6); if (!($1 in o)) o[$1] = n++ }
  END { for (m in o) print o[m], m, v[m] }' "$out/summary.csv" | sort -n | cut -d' ' -f2-
echo "exits per 384 episodes in 5 x 5 (low / moderate / high)"
for m in ppo-trinav+shield ppo-trinav+shield+fence; do
  awk -F, -v m="$m" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "exits") c = i }
    NR > 1 && $1 == m && $2 == 5 { s = s " " $c } END { print m ":" s }' "$out/summary.csv"
done
