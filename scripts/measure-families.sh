#!/usr/bin/env bash
# The README's family target: `ppo-trinav` alone and behind the filters beside MPC, DWA and
# the oracle on the test layouts of every world family (layouts 0-23 x the first 4
# targets, the six congested cells, 96 episodes per cell; kinematic model, noise on).
# Prints success % per family and cell and, per planner, the cells (of 30) at or above
# max(MPC, DWA), those also at 80 % of the oracle's success, and its mean success.
#
# usage: scripts/measure-families.sh [OUT_DIR] (default runs/families-target). TRINAV
# (default target/release/trinav) names the binary; METHODS (comma-separated, default
# below) the planners measured against the baselines. About 4 minutes on 2 cores.
set -euo pipefail
out=${1:-runs/families-target}
bin=${TRINAV:-target/release/trinav}
planners=${METHODS:-ppo-trinav,ppo-trinav+shield+fence,ppo-trinav+shield:configs/shield/movers.toml+fence}
families=(forest walls arena traffic mixed)
mkdir -p "$out"
for f in "${families[@]}"; do
  "$bin" eval --suite "$f" --sizes 5,20 --levels low,moderate,high --layouts 24 \
    --methods "mpc,dwa,oracle,$planners" --out "$out/$f" --quiet > /dev/null
done
for f in "${families[@]}"; do
  echo "== $f: success % (5 x 5 low / moderate / high, 20 x 20 low / moderate / high)"
  awk -F, 'NR > 1 { v[$1] = v[$1] sprintf(" %5.1f", 100 * $6); if (!($1 in o)) o[$1] = n++ }
    END { for (m in o) print o[m], m, v[m] }' "$out/$f/summary.csv" | sort -n | cut -d' ' -f2-
done
echo "cells at or above max(MPC, DWA) / and at 80 % of the oracle / mean success %, of 30"
for f in "${families[@]}"; do tail -n +2 "$out/$f/summary.csv"; done |
  awk -F, -v list="$planners" '
    { cell = $2 "-" $3 "-" (++seen[$1 SUBSEP $2 SUBSEP $3]); s[$1 SUBSEP cell] = $5 }
    END {
      n = split(list, m, ",")
      for (i = 1; i <= n; i++) {
        top = 0; also = 0; sum = 0; cells = 0
        for (key in s) {
          split(key, p, SUBSEP); if (p[1] != m[i]) continue
          c = p[2]; a = s[key]; b = (s["mpc" SUBSEP c] > s["dwa" SUBSEP c]) ? s["mpc" SUBSEP c] : s["dwa" SUBSEP c]
          cells++; sum += a
          if (a >= b) { top++; if (a >= 0.8 * s["oracle" SUBSEP c]) also++ }
        }
        printf "%s %d / %d / %.1f (%d cells)\n", m[i], top, also, 100 * sum / (96 * cells), cells
      }
    }'
