#!/usr/bin/env bash
# The `track-search` planner (the oracle's search on the discs a particle filter tracks
# from the readings alone) beside the learned planner, MPC, DWA and the oracle, on the
# test layouts: the calibrated paper suite (layouts 0-95 x the first 4 targets, 384
# episodes per cell) and every world family (layouts 0-23, 96 episodes per cell, as
# scripts/measure-families.sh), the six congested cells, kinematic model, noise on.
# Prints success % per suite and cell, then per planner the paper cells at 95 % of the
# oracle and the family cells (of 30) at or above max(MPC, DWA) / also at 80 % of the
# oracle / mean success.
#
# usage: scripts/measure-track-search.sh [OUT_DIR] (default runs/track-search). TRINAV
# (default target/release/trinav) names the binary; METHODS (comma-separated, default
# below) the planners compared. About 25 minutes on 2 cores. Same binary, same numbers.
set -euo pipefail
out=${1:-runs/track-search}
bin=${TRINAV:-target/release/trinav}
movers=configs/shield/movers.toml
planners=${METHODS:-track-search,track-search+shield:$movers+fence,ppo-trinav,ppo-trinav+shield:$movers+fence}
mkdir -p "$out"
"$bin" eval --suite paper --sizes 5,20 --levels low,moderate,high --layouts 96 \
  --methods "mpc,dwa,oracle,$planners" --out "$out/paper" --quiet > /dev/null
families=(forest walls arena traffic mixed)
for f in "${families[@]}"; do
  "$bin" eval --suite "$f" --sizes 5,20 --levels low,moderate,high --layouts 24 \
    --methods "mpc,dwa,oracle,$planners" --out "$out/$f" --quiet > /dev/null
done
for s in paper "${families[@]}"; do
  echo "== $s: success % (5 x 5 low / moderate / high, 20 x 20 low / moderate / high)"
  awk -F, 'NR > 1 { v[$1] = v[$1] sprintf(" %5.1f", 100 * $6); if (!($1 in o)) o[$1] = n++ }
    END { for (m in o) print o[m], m, v[m] }' "$out/$s/summary.csv" | sort -n | cut -d' ' -f2-
done
# summary.csv: method, size, level, episodes, successes, success_rate, ...
score() {
  awk -F, -v list="$planners,mpc,dwa" '
    { cell = $2 "-" $3 "-" (++seen[$1 SUBSEP $2 SUBSEP $3]); s[$1 SUBSEP cell] = $6 }
    END {
      n = split(list, m, ",")
      for (i = 1; i <= n; i++) {
        top = 0; also = 0; o95 = 0; sum = 0; cells = 0
        for (key in s) {
          split(key, p, SUBSEP); if (p[1] != m[i]) continue
          c = p[2]; a = s[key]; o = s["oracle" SUBSEP c]
          b = (s["mpc" SUBSEP c] > s["dwa" SUBSEP c]) ? s["mpc" SUBSEP c] : s["dwa" SUBSEP c]
          cells++; sum += a; if (a >= 0.95 * o) o95++
          if (a >= b) { top++; if (a >= 0.8 * o) also++ }
        }
        printf "  %s: %d / %d / %d / %.1f\n", m[i], o95, top, also, 100 * sum / cells
      }
    }'
}
echo "paper: cells (of 6) at 95 % of the oracle / at or above max(MPC, DWA) / also at 80 % of the oracle / mean success %"
tail -n +2 "$out/paper/summary.csv" | score
echo "families: the same over 30 cells"
for f in "${families[@]}"; do tail -n +2 "$out/$f/summary.csv"; done | score
