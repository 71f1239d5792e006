#!/usr/bin/env bash
# Experiment: does `ppo-trinav` do better on the calibrated suite when its paper-suite
# training worlds come from `paper` (a field per level) instead of `paper-v1`? Trains the
# trinav recipe as it was then (74 inputs, the oracle teacher, imitation falling to 0 at
# half the run: trinav-avoid with configs/exp/trinav-avoid-teacher-oracle-mix.toml and
# configs/exp/ppo-imitate.toml, worlds over paper-v1) and the same with
# configs/exp/trinav-on-calibrated-suite.toml (over paper; nothing else differs), seeds
# 1-4, 1M steps each, then flies every seed's last checkpoint (what train-shipped.sh
# selects from) on the validation layouts (1000-1047 x 4 targets, six congested cells) of
# the paper suite and of the forest, walls, arena and traffic families. Prints each
# candidate's success per suite and the mean over the five.
#
# usage: scripts/exp-trinav-on-calibrated-suite.sh [OUT_DIR] (default runs/exp-trinav-paper).
# TRINAV (default target/release/trinav) names the binary. Every step is seeded.
set -euo pipefail
out=${1:-runs/exp-trinav-paper}
bin=${TRINAV:-target/release/trinav}
mkdir -p "$out"
jobs=()
for v in shipped calibrated; do
  for s in 1 2 3 4; do
    dir="$out/$v-s$s"
    [ -f "$dir/checkpoints/last/model.safetensors" ] && continue
    env=(--env-config configs/exp/trinav-avoid-teacher-oracle-mix.toml)
    [ "$v" = calibrated ] && env=(--env-config configs/exp/trinav-on-calibrated-suite.toml)
    jobs+=("$dir ${env[*]:-}")
  done
done
run() {
  local dir=$1; shift
  RAYON_NUM_THREADS=1 "$bin" train --preset trinav-avoid --config configs/exp/ppo-imitate.toml "$@" --seed "${dir##*-s}" --out "$dir" --no-progress \
    > "$dir.log" 2>&1
}
i=0
for j in "${jobs[@]}"; do
  read -r -a a <<< "$j"
  run "${a[@]}" &
  i=$((i + 1))
  if [ $((i % 2)) -eq 0 ]; then wait; fi
done
wait
methods=""
for v in shipped calibrated; do
  for s in 1 2 3 4; do methods+="${methods:+,}policy:$out/$v-s$s/checkpoints/last"; done
done
echo "validation success % (paper forest walls arena traffic, mean)"
"$(dirname "$0")/lib/fly-validation.sh" "$bin" "$methods" "$out/validation" paper forest walls arena traffic | sort
