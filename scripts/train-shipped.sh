#!/usr/bin/env bash
# Reproduces the shipped policies in policies/: trains every paper preset with seeds 1-4
# (1M steps each) on the dense suite, evaluates every candidate on dense validation
# layouts (suite layout seeds 1000-1047 x 4 targets, all six congested cells; disjoint
# from the test layouts 0-95 that docs/training.md reports and from the training layouts,
# which are offset by 2^32), and copies the candidate with the highest mean validation
# success into policies/<preset>/; then the beyond-the-paper and imitation presets below.
#
# usage: scripts/train-shipped.sh [OUT_DIR] [TRINAV_BINARY]
# Defaults: runs/shipped and target/release/trinav (build it with cargo build --release).
# About 105 minutes on 2 cores (the sum of its parts' measured timings; the imitation
# presets train at a quarter of the speed). Same binary, same result: every step is seeded.
set -euo pipefail
out=${1:-runs/shipped}
bin=${2:-target/release/trinav}
seeds=(1 2 3 4)
presets=(paper-standard paper-enhanced paper-nomap paper-nomap-sshape)
mkdir -p "$out"
# train PRESET SEED...: the preset's budget (1M steps) per seed into
# $out/PRESET-sSEED, two trainings at a time (one per core); a seed with a checkpoint
# resumes from it (bit-identically) and a finished one returns at once.
train() {
  local p=$1 s
  shift
  for s in "$@"; do
    if [ -f "$out/$p-s$s/checkpoints/last/model.json" ]; then
      RAYON_NUM_THREADS=1 "$bin" train --preset "$p" --resume "$out/$p-s$s/checkpoints/last" \
        --out "$out/$p-s$s" --no-progress &
    else
      RAYON_NUM_THREADS=1 "$bin" train --preset "$p" --seed "$s" \
        --out "$out/$p-s$s" --no-progress &
    fi
    while [ "$(jobs -rp | wc -l)" -ge 2 ]; do sleep 1; done
  done
}
# best_on_validation SUITE METHODS DIR: flies METHODS on SUITE's validation layouts
# (1000-1047 x 4 targets, the six congested cells) into DIR, writes DIR/ranking.txt (mean
# success over the cells per candidate) and prints its first line: the best candidate
# (ties: lowest name, i.e. lowest seed).
best_on_validation() {
  "$bin" eval --suite "$1" --sizes 5,20 --levels low,moderate,high --first-layout 1000 --layouts 48 \
    --methods "$2" --out "$3" --restart --quiet > /dev/null
  awk -F, 'NR > 1 { s[$1] += $6; n[$1]++ } END { for (m in s) printf "%.6f %s\n", s[m] / n[m], m }' \
    "$3/summary.csv" | sort -k1,1nr -k2,2 | tee "$3/ranking.txt" | head -1
}
# best_over_suites "SUITES" METHODS DIR: best_on_validation on each suite into DIR-SUITE,
# then DIR/ranking.txt ranks the candidates by their mean over the suites (each suite
# weighs the same) and its first line is printed.
best_over_suites() {
  local suite
  mkdir -p "$3"
  for suite in $1; do best_on_validation "$suite" "$2" "$3-$suite" > /dev/null; done
  for suite in $1; do cat "$3-$suite/ranking.txt"; done |
    awk '{ s[$2] += $1; n[$2]++ } END { for (m in s) printf "%.6f %s\n", s[m] / n[m], m }' |
    sort -k1,1nr -k2,2 | tee "$3/ranking.txt" | head -1
}
# reaction_gate METHODS: of the comma-separated candidates METHODS (checkpoints, flown as
# their actor alone), those that pass the most of the four reaction checks of `trinav
# react` (docs/training.md, "Reaction tests"), comma-separated, in their order.
reaction_gate() {
  "$bin" react --methods "$1" |
    awk -F'|' '/^\| policy:/ { n = 0; for (i = 3; i <= NF; i++) if ($i ~ /^ pass/) n++; gsub(/ /, "", $2); print n, $2 }' |
    awk '{ n[NR] = $1; m[NR] = $2; if ($1 > top) top = $1 } END { for (i = 1; i <= NR; i++) if (n[i] == top) printf "%s%s", (c++ ? "," : ""), m[i]; print "" }'
}
# install PRESET RANKING_LINE: copies the checkpoint a "score policy:DIR[+sshape]" line
# names, and its run's progress.csv, into policies/PRESET/.
install() {
  local dir
  dir=$(echo "$2" | awk '{print $2}' | sed -e 's/^policy://' -e 's/+sshape$//')
  mkdir -p "policies/$1"
  cp "$dir/model.json" "$dir/model.safetensors" "policies/$1/"
  cp "$(dirname "$(dirname "$dir")")/progress.csv" "policies/$1/progress.csv"
}
for p in "${presets[@]}"; do train "$p" "${seeds[@]}"; done
wait
for p in "${presets[@]}"; do
  # The S-shape presets fly with the S-shape wrapper, as `ppo-<variant>` does.
  suffix=""
  case "$p" in paper-enhanced|paper-nomap-sshape) suffix="+sshape" ;; esac
  methods=""
  for s in "${seeds[@]}"; do methods+="${methods:+,}policy:$out/$p-s$s/checkpoints/best$suffix"; done
  best=$(best_on_validation dense "$methods" "$out/validation-$p")
  echo "$p: best on validation: $best"
  install "$p" "$best"
done
# trinav-avoid (beyond the paper): seeds 1-6, then a gate before validation. Its recipe
# does not pass the single-obstacle check with every seed (docs/training.md), so each
# candidate first flies the eight gate worlds of scenarios/avoid-gate/ (a cylinder on or
# near the line to the target, noise off; disjoint from the test's four worlds, and passed
# by MPC, DWA, APF and the oracle). Candidates that pass all eight go on to validation and
# the best there ships; if none passes all eight, those with the most gate successes do.
p=trinav-avoid
avoid_seeds=(1 2 3 4 5 6)
train "$p" "${avoid_seeds[@]}"
wait
methods=""
for s in "${avoid_seeds[@]}"; do methods+="${methods:+,}policy:$out/$p-s$s/checkpoints/best"; done
"$bin" eval --scenarios scenarios/avoid-gate --noise off --methods "$methods" --out "$out/gate-$p" --quiet > /dev/null
# Gate successes per candidate (summary.csv: method in column 1, successes in column 5).
awk -F, 'NR > 1 { g[$1] += $5 } END { for (m in g) print g[m], m }' "$out/gate-$p/summary.csv" \
  | sort -k1,1nr -k2,2 > "$out/gate-$p/ranking.txt"
top=$(head -1 "$out/gate-$p/ranking.txt" | awk '{print $1}')
passers=$(awk -v t="$top" '$1 == t { print $2 }' "$out/gate-$p/ranking.txt" | paste -sd, -)
echo "$p: gate successes (of 8) per seed:"; cat "$out/gate-$p/ranking.txt"
best=$(best_on_validation dense "$passers" "$out/validation-$p")
echo "$p: best on validation among the gate's best ($top of 8): $best"
install "$p" "$best"
# trinav-lab (beyond the paper, for real flights; docs/flight.md): random layouts of the
# paper's 1.63 x 2.0 m lab room, imitating the oracle. Seeds 1-4; the candidate with the
# most successes on 48 held-out rooms (`trinav scenario --lab`, layout seeds 1000-1047;
# training rooms are seeded from 2^32 up), 4 noisy repeats each, ships. The paper's four
# scenarios in scenarios/lab/ are then its test (docs/flight.md).
p=trinav-lab
lab_seeds=(1 2 3 4)
train "$p" "${lab_seeds[@]}"
wait
mkdir -p "$out/lab-validation-rooms"
for s in $(seq 1000 1047); do
  "$bin" scenario --lab --seed "$s" --out "$out/lab-validation-rooms/room-$s.toml" > /dev/null
done
methods=""
for s in "${lab_seeds[@]}"; do methods+="${methods:+,}policy:$out/$p-s$s/checkpoints/best"; done
"$bin" eval --scenarios "$out/lab-validation-rooms" --repeats 4 --methods "$methods" --out "$out/validation-$p" \
  --restart --quiet > /dev/null
awk -F, 'NR > 1 { g[$1] += $5 } END { for (m in g) print g[m], m }' "$out/validation-$p/summary.csv" \
  | sort -k1,1nr -k2,2 | tee "$out/validation-$p/ranking.txt"
echo "$p: best on the held-out rooms: $(head -1 "$out/validation-$p/ranking.txt")"
install "$p" "$(head -1 "$out/validation-$p/ranking.txt")"
# The presets trained over the paper-v1 and dense suites and the world families
# (docs/training.md, "Imitating the oracle" and after): paper-standard-dagger and
# paper-enhanced-dagger (the paper's map actor and state with the imitation term and the
# hold anchors; the two train identically, a given seed gives the same weights, and the
# enhanced one flies with S-shape), paper-nomap-mix and paper-nomap-sshape-mix (the
# paper's no-map variants, plain PPO with the hold anchors) and trinav (ppo-trinav:
# remembered ranges, a teacher that knows what the beams returned, the imitation term over
# the whole run, the hold anchors and S-shape at half the paper's amplitude, in training
# and in flight). Seeds 1-4; the last
# checkpoint of each seed first flies the four reaction checks (its actor alone); those
# passing the most of them fly the validation layouts (1000-1047 x 4 targets, six
# congested cells) of the calibrated suite's first fit (paper-v1) and of the forest, walls, arena and
# traffic families, each with its S-shape wrapper where it has one, and the seed with the
# highest mean success over the five (each weighing the same) ships.
over_families=(paper-standard-dagger paper-enhanced-dagger paper-nomap-mix paper-nomap-sshape-mix trinav)
for p in "${over_families[@]}"; do train "$p" "${seeds[@]}"; done
wait
for p in "${over_families[@]}"; do
  suffix=""
  case "$p" in paper-enhanced-dagger|paper-nomap-sshape-mix|trinav) suffix="+sshape" ;; esac
  actors=""
  for s in "${seeds[@]}"; do actors+="${actors:+,}policy:$out/$p-s$s/checkpoints/last"; done
  passers=$(reaction_gate "$actors")
  echo "$p: passing the most reaction checks: $passers"
  methods=$(echo "$passers" | tr ',' '\n' | sed "s/\$/$suffix/" | paste -sd, -)
  best=$(best_over_suites "paper-v1 forest walls arena traffic" "$methods" "$out/validation-$p")
  echo "$p: best on validation: $best"
  install "$p" "$best"
done
