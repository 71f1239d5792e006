#!/usr/bin/env bash
# The README's results table: every shipped learned planner, alone and behind the shield
# and the geofence, beside MPC, DWA (the same wrappers), the blind goal planner alone and behind the
# shield, the oracle and oracle-seen, on the calibrated paper suite's test layouts (0-95 x the first 4
# targets, the six congested cells, 384 episodes per cell; kinematic model, noise on).
# Prints success % and exits per method and cell.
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
  ppo-trinav+shield ppo-trinav+shield+fence ppo-trinav+shield:configs/shield/movers.toml+fence
  ppo-standard-dagger+shield ppo-enhanced-dagger+shield
  ppo-standard-dagger+shield+fence ppo-enhanced-dagger+shield+fence
  ppo-standard-dagger+shield:configs/shield/movers.toml+fence
  mpc dwa mpc+shield dwa+shield mpc+shield+fence dwa+shield+fence
  mpc+shield:configs/shield/movers.toml+fence dwa+shield:configs/shield/movers.toml+fence
  goal goal+shield goal+shield+fence goal+shield:configs/shield/movers.toml+fence oracle oracle-seen
)
"$bin" eval --suite "$suite" --sizes 5,20 --levels low,moderate,high --layouts 96 \
  --methods "$(IFS=,; echo "${methods[*]}")" --out "$out" --quiet > /dev/null
echo "success % on $suite (5 x 5 low / moderate / high, 20 x 20 low / moderate / high)"
awk -F, 'NR > 1 { v[$1] = v[$1] sprintf(" %5.1f", 100 * $6); if (!($1 in o)) o[$1] = n++ }
  END { for (m in o) print o[m], m, v[m] }' "$out/summary.csv" | sort -n | cut -d' ' -f2-
echo "exits per 384 episodes (5 x 5 low / moderate / high, 20 x 20 low / moderate / high)"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "exits") c = i; next }
  { v[$1] = v[$1] sprintf(" %3d", $c); if (!($1 in o)) o[$1] = n++ }
  END { for (m in o) print o[m], m, v[m] }' "$out/summary.csv" | sort -n | cut -d' ' -f2-
