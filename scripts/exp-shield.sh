#!/usr/bin/env bash
# Experiment: the shield (`NAME+shield`, docs/planners.md) around the shipped `ppo-trinav`.
# 1. Validation sweep: each shield setting below (written to OUT/sweep/NAME.toml) flown
#    behind `ppo-trinav` on the validation layouts (1000-1047 x 4 targets) of the paper-v1
#    suite and the four families, the six congested cells each (1,152 episodes per suite),
#    beside `ppo-trinav` alone; prints mean success per suite and over the five.
# 2. Test: the default shield behind `ppo-trinav` and behind the blind goal planner, and
#    `ppo-trinav+shield+fence`, on the paper-v1 suite's test layouts (96 x 4 targets per cell)
#    and the families' (24 x 4, with `mixed`), the tables of docs/training.md ("A safety
#    filter around the policy").
#
# usage: scripts/exp-shield.sh OUT_DIR. TRINAV (default target/release/trinav) names the binary.
set -euo pipefail
out=$1
bin=${TRINAV:-target/release/trinav}
suites=(paper-v1 forest walls arena traffic)
mkdir -p "$out/sweep"
# name: memory duration_s, clearance_m, lookahead_s, memory max_points
settings=(
  "m1-c0.15 1 0.15 1.5 64" "m1-c0.2 1 0.2 1.5 64" "m1-c0.3 1 0.3 1.5 64"
  "m5-c0.15 5 0.15 1.5 64" "m5-c0.2 5 0.2 1.5 64" "m5-c0.25 5 0.25 1.5 64" "m5-c0.3 5 0.3 1.5 64"
  "m5-c0.2-l1 5 0.2 1.0 64" "m5-c0.2-l2.5 5 0.2 2.5 64" "m5-c0.2-r256 5 0.2 1.5 256"
  "m10-c0.15 10 0.15 1.5 256" "m10-c0.2 10 0.2 1.5 256" "m10-c0.25 10 0.25 1.5 256"
  "m20-c0.15 20 0.15 1.5 1024" "m20-c0.2 20 0.2 1.5 1024" "m30-c0.2 30 0.2 1.5 2048"
  "m60-c0.2 60 0.2 1.5 4096"
)
methods=ppo-trinav
for s in "${settings[@]}"; do
  read -r name mem cl la ret <<< "$s"
  f="$out/sweep/$name.toml"
  # Returns as points only: the setting its table in docs/planners.md was measured with.
  printf 'clearance_m = %s\nlookahead_s = %s\nfixed_wall_span_m = 0\nfixed_wall_extend_m = 0\n[memory]\nduration_s = %s\nmax_points = %s\nmerge_distance_m = 0.0\n' \
    "$cl" "$la" "$mem" "$ret" > "$f"
  methods+=",ppo-trinav+shield:$f"
done
echo "validation success % (${suites[*]}, mean)"
"$(dirname "$0")/lib/fly-validation.sh" --restart "$bin" "$methods" "$out/validation" "${suites[@]}" |
  sort -k8,8nr
"$bin" eval --suite paper-v1 --sizes 5,20 --levels low,moderate,high --layouts 96 \
  --methods ppo-trinav+shield,goal+shield,ppo-trinav+shield+fence --out "$out/test-paper" --restart --quiet > /dev/null
for f in forest walls arena traffic mixed; do
  "$bin" eval --suite "$f" --sizes 5,20 --levels low,moderate,high --layouts 24 \
    --methods ppo-trinav+shield,goal+shield --out "$out/test-$f" --restart --quiet > /dev/null
done
echo "test success % (size level: per method)"
for f in paper forest walls arena traffic mixed; do
  echo "== $f"
  awk -F, 'NR > 1 { printf "%s %s %s %.1f\n", $1, $2, $3, 100 * $6 }' "$out/test-$f/summary.csv"
done
