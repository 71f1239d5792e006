#!/usr/bin/env bash
# Reproduces the shipped policies in policies/: trains every paper preset with seeds 1-4
# (1M steps each), evaluates every candidate on validation layouts (suite layout seeds
# 1000-1047 x 4 targets, all six congested cells; disjoint from the test layouts 0-95 that
# docs/training.md reports and from the training layouts, which are offset by 2^32), and
# copies the candidate with the highest mean validation success into policies/<preset>/.
#
# usage: scripts/train-shipped.sh [OUT_DIR] [TRINAV_BINARY]
# Defaults: runs/shipped and target/release/trinav (build it with cargo build --release).
# About 17 minutes on 2 cores. Same binary, same result: every step is seeded.
set -euo pipefail
out=${1:-runs/shipped}
bin=${2:-target/release/trinav}
seeds=(1 2 3 4)
presets=(paper-standard paper-enhanced paper-nomap paper-nomap-sshape)
mkdir -p "$out"
for p in "${presets[@]}"; do
  for s in "${seeds[@]}"; do
    if [ ! -f "$out/$p-s$s/checkpoints/best/model.json" ]; then
      RAYON_NUM_THREADS=1 "$bin" train --preset "$p" --seed "$s" --steps 1000000 \
        --out "$out/$p-s$s" --no-progress &
    fi
    # Two trainings at a time (one per core).
    while [ "$(jobs -rp | wc -l)" -ge 2 ]; do sleep 1; done
  done
done
wait
for p in "${presets[@]}"; do
  # The S-shape presets fly with the S-shape wrapper, as `ppo-<variant>` does.
  suffix=""
  case "$p" in paper-enhanced|paper-nomap-sshape) suffix="+sshape" ;; esac
  methods=""
  for s in "${seeds[@]}"; do methods+="${methods:+,}policy:$out/$p-s$s/checkpoints/best$suffix"; done
  "$bin" eval --sizes 5,20 --levels low,moderate,high --first-layout 1000 --layouts 48 \
    --methods "$methods" --out "$out/validation-$p" --quiet > /dev/null
  # Mean success over the six cells per candidate; the best seed wins (ties: lowest seed).
  best=$(awk -F, 'NR > 1 { s[$1] += $6; n[$1]++ } END { for (m in s) printf "%.6f %s\n", s[m] / n[m], m }' \
    "$out/validation-$p/summary.csv" | sort -k1,1nr -k2,2 | tee "$out/validation-$p/ranking.txt" | head -1)
  dir=$(echo "$best" | awk '{print $2}' | sed -e 's/^policy://' -e 's/+sshape$//')
  echo "$p: best on validation: $best"
  mkdir -p "policies/$p"
  cp "$dir/model.json" "$dir/model.safetensors" "policies/$p/"
  cp "$(dirname "$(dirname "$dir")")/progress.csv" "policies/$p/progress.csv"
done
# trinav-avoid (beyond the paper) ships seed 1, without a seed search: of the two seeds
# trained it is the one that passes the single-obstacle check (seed 2 passes two of its
# four cases; docs/training.md), and it is also the better on validation (68.0 vs 59.0).
p=trinav-avoid
if [ ! -f "$out/$p-s1/checkpoints/best/model.json" ]; then
  RAYON_NUM_THREADS=2 "$bin" train --preset "$p" --seed 1 --steps 1000000 --out "$out/$p-s1" --no-progress
fi
mkdir -p "policies/$p"
cp "$out/$p-s1/checkpoints/best/model.json" "$out/$p-s1/checkpoints/best/model.safetensors" "policies/$p/"
cp "$out/$p-s1/progress.csv" "policies/$p/progress.csv"
