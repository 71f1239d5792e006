#!/usr/bin/env bash
# Experiment: the shield that lets remembered returns move, with the returns it can tell
# are fixed left out of the growth (`fixed_wall_span_m`, `fixed_reobserve_s`), and the wall
# a beam is sweeping taken to go on (`fixed_wall_extend_m`) (docs/planners.md, "Returns the
# beams show to be fixed" and "Walls that go on"), behind the shipped `ppo-trinav` inside
# the geofence. Each setting below (written to OUT/sweep/NAME.toml, every other field at
# its default) is flown on the validation layouts (1000-1047 x 4 targets, the six congested
# cells) of the paper suite and the four families, beside the default shield and
# configs/shield/movers.toml; prints success per suite and the mean over the five, and the
# paper suite's 20 x 20 high cell on its own.
#
# usage: scripts/exp-shield-fixed.sh OUT_DIR. TRINAV (default target/release/trinav) names
# the binary.
set -euo pipefail
out=$1
bin=${TRINAV:-target/release/trinav}
mkdir -p "$out/sweep"
# name: mover_speed_mps mover_cap_s fixed_wall_span_m fixed_reobserve_s fixed_wall_extend_m
settings=(
  "points 0 2 0 0 0" "v0.25-c0.5 0.25 0.5 0 0 0"
  "v0.25-c2 0.25 2 0 0 0" "v0.25-c2-w 0.25 2 0.5 0 0" "v0.25-c2-r 0.25 2 0 1 0" "v0.25-c2-wr 0.25 2 0.5 1 0"
  "v0.25-c1-wr 0.25 1 0.5 1 0" "v0.35-c2-wr 0.35 2 0.5 1 0" "v0.5-c1-wr 0.5 1 0.5 1 0"
  "v0.25-c0.5-wr 0.25 0.5 0.5 1 0" "v0.15-c1-wr 0.15 1 0.5 1 0" "v0.2-c1-wr 0.2 1 0.5 1 0" "v0.25-c0.75-wr 0.25 0.75 0.5 1 0"
  "v0.35-c0.5-wr 0.35 0.5 0.5 1 0"
  "e0.5 0 2 0.5 0 0.5" "e2 0 2 0.5 0 2" "s0.4-e1 0 2 0.4 0 1" "s0.6-e1 0 2 0.6 0 1"
  "v0.25-c0.5-w-e1 0.25 0.5 0.5 0 1" "v0.25-c0.5-wr-e1 0.25 0.5 0.5 1 1" "v0.15-c1-wr-e1 0.15 1 0.5 1 1"
  "v0.25-c2-wr-e1 0.25 2 0.5 1 1"
)
methods=ppo-trinav+shield+fence,ppo-trinav+shield:configs/shield/movers.toml+fence
for s in "${settings[@]}"; do
  read -r name v cap span re ext <<< "$s"
  f="$out/sweep/$name.toml"
  printf 'mover_speed_mps = %s\nmover_cap_s = %s\nfixed_wall_span_m = %s\nfixed_reobserve_s = %s\nfixed_wall_extend_m = %s\n' \
    "$v" "$cap" "$span" "$re" "$ext" > "$f"
  methods+=",ppo-trinav+shield:$f+fence"
done
"$(dirname "$0")/lib/shield-sweep.sh" "$bin" "$methods" "$out"
