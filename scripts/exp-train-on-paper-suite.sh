#!/usr/bin/env bash
# Experiment: does training on the calibrated paper suite (its first fit, paper-v1) instead
# of the dense one help the paper's actors on that suite? Trains paper-standard and paper-nomap with their
# worlds drawn from the paper suite (configs/exp/*-on-paper-suite.toml; nothing else
# differs from the presets), seeds 1-4, 1M steps each, and evaluates them beside the
# shipped (dense-trained) policies on the paper suite's validation layouts (1000-1047 x 4
# targets, the six congested cells; disjoint from the test layouts 0-95 and the training
# layouts, offset by 2^32). Prints each candidate's mean validation success.
#
# usage: scripts/exp-train-on-paper-suite.sh [OUT_DIR] [TRINAV_BINARY]
# Defaults: runs/exp-paper-suite and target/release/trinav. Every step is seeded.
set -euo pipefail
out=${1:-runs/exp-paper-suite}
bin=${2:-target/release/trinav}
seeds=(1 2 3 4)
mkdir -p "$out"
for p in paper-standard paper-nomap; do
  for s in "${seeds[@]}"; do
    if [ ! -f "$out/$p-s$s/checkpoints/best/model.json" ]; then
      RAYON_NUM_THREADS=1 "$bin" train --preset "$p" --env-config "configs/exp/$p-on-paper-suite.toml" \
        --seed "$s" --steps 1000000 --out "$out/$p-s$s" --no-progress > "$out/$p-s$s.log" 2>&1 &
    fi
    while [ "$(jobs -rp | wc -l)" -ge 2 ]; do sleep 1; done
  done
done
wait
for p in paper-standard paper-nomap; do
  shipped=ppo-${p#paper-}
  methods=$shipped
  for s in "${seeds[@]}"; do methods+=",policy:$out/$p-s$s/checkpoints/best"; done
  "$bin" eval --suite paper-v1 --sizes 5,20 --levels low,moderate,high --first-layout 1000 --layouts 48 \
    --methods "$methods" --out "$out/validation-$p" --quiet > /dev/null
  echo "$p: mean validation success on the paper suite (shipped: $shipped, trained on dense)"
  awk -F, 'NR > 1 { s[$1] += $6; n[$1]++ } END { for (m in s) printf "%.4f %s\n", s[m] / n[m], m }' \
    "$out/validation-$p/summary.csv" | sort -k1,1nr | tee "$out/validation-$p/ranking.txt"
done
