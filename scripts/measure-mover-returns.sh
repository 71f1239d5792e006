#!/usr/bin/env bash
# How much a tracker would have to work with: for every collision with a mover of METHOD in
# one cell of an evaluation (its episodes.csv), traces the episode again
# (`trinav simulate --as-eval`, the same noise) and counts the steps on which a beam
# returned the mover it hit, the beams that did, the longest run of consecutive such steps
# and the returns in the last 3 s (scripts/lib/mover_returns.py; docs/training.md, "What
# knowing the movers' motion is worth").
#
# usage: scripts/measure-mover-returns.sh EPISODES_CSV METHOD SUITE SIZE LEVEL OUT_DIR
#        (e.g. runs/paper/episodes.csv ppo-trinav paper 20 high runs/mover-returns).
#        TRINAV (default target/release/trinav) names the binary. A minute or two per cell.
set -euo pipefail
csv=$1 method=$2 suite=$3 size=$4 level=$5 out=$6
bin=${TRINAV:-target/release/trinav}
here=$(dirname "$0")
mkdir -p "$out"
: > "$out/list.txt"
# episodes.csv: 1 method, 2 suite, 3 size, 4 level, 5 layout_seed, 6 target, 7 outcome,
# 8 steps, 16 collider_kind, 18 collider_warning_steps.
awk -F, -v m="$method" -v s="$suite" -v z="$size" -v l="$level" \
  '$1 == m && $2 == s && $3 == z && $4 == l && $7 == "collision" && $16 == "moving" { print $5, $6, $18, $8 }' "$csv" |
while read -r layout target warn steps; do
  f="L$layout-T$target.jsonl"
  "$bin" simulate --suite "$suite" --size "$size" --level "$level" --seed "$layout" --target "$target" \
    --planner "$method" --as-eval --no-timing --trace "$out/$f" > /dev/null
  echo "$f ${warn:-never} $steps" >> "$out/list.txt"
done
python3 "$here/lib/mover_returns.py" "$out"
