#!/usr/bin/env bash
# What the three beams show: the oracle's search on the obstacles its beams have returned
# (`oracle-seen`), the same search on them standing still where each was last returned
# (`oracle-seen-still`: a perfect memory of returns that knows no motion), and the oracle
# on everything, on the test layouts (0-95 x the first 4 targets, the six congested cells,
# 384 episodes per cell; kinematic model, noise on) of the paper suite and of every world
# family. Prints, per suite, success % per cell, the cells where oracle-seen and
# oracle-seen-still reach 95 % and 80 % of the oracle, and the same over layouts 0-23 (the
# layouts of the family tables in docs/families.md and docs/training.md).
#
# usage: scripts/measure-sensing-bound.sh [OUT_DIR] (default runs/sensing-bound). TRINAV
# (default target/release/trinav) names the binary; SUITES (default "paper forest walls
# arena traffic mixed") the suites. About 12 minutes on 2 cores. Same binary, same
# numbers: every episode is seeded.
set -euo pipefail
out=${1:-runs/sensing-bound}
bin=${TRINAV:-target/release/trinav}
read -r -a suites <<< "${SUITES:-paper forest walls arena traffic mixed}"
mkdir -p "$out"
for s in "${suites[@]}"; do
  "$bin" eval --suite "$s" --sizes 5,20 --levels low,moderate,high --layouts 96 \
    --methods oracle-seen,oracle-seen-still,oracle --out "$out/$s" --quiet > /dev/null
done
for s in "${suites[@]}"; do
  echo "== $s: success % (5 x 5 low / moderate / high, 20 x 20 low / moderate / high)"
  # episodes.csv: method, suite, size, level, layout_seed, target, outcome, ...
  for first in 96 24; do
    awk -F, -v lim="$first" 'NR > 1 && $5 < lim {
        k = $1 SUBSEP $3 SUBSEP $4; n[k]++; if ($7 == "success") ok[k]++ }
      END {
        split("5 20", sz, " "); split("low moderate high", lv, " ")
        split("oracle-seen oracle-seen-still oracle", names, " ")
        for (m = 1; m <= 3; m++) {
          name = names[m]; line = sprintf("  layouts 0-%-3d %-18s", lim - 1, name)
          for (i = 1; i <= 2; i++) for (j = 1; j <= 3; j++) {
            k = name SUBSEP sz[i] SUBSEP lv[j]; line = line sprintf(" %5.1f", 100 * ok[k] / n[k]) }
          print line
        }
        for (m = 1; m <= 2; m++) {
          c95 = 0; c80 = 0
          for (i = 1; i <= 2; i++) for (j = 1; j <= 3; j++) {
            a = ok[names[m] SUBSEP sz[i] SUBSEP lv[j]]; o = ok["oracle" SUBSEP sz[i] SUBSEP lv[j]]
            if (a >= 0.95 * o) c95++; if (a >= 0.8 * o) c80++ }
          printf "  layouts 0-%d: %s >= 95 %% of the oracle in %d of 6 cells, >= 80 %% in %d\n",
            lim - 1, names[m], c95, c80
        }
      }' "$out/$s/episodes.csv"
  done
done
