#!/usr/bin/env bash
# Experiment: a shield that lets remembered returns move (`mover_speed_mps`,
# `mover_cap_s`, docs/planners.md) behind the shipped `ppo-trinav`. Each setting below
# (written to OUT/sweep/NAME.toml, the default shield otherwise) is flown on the
# validation layouts (1000-1047 x 4 targets, the six congested cells) of the paper suite
# and the four families, beside the default shield; prints success per suite and the mean
# over the five, and the paper suite's 20 x 20 high cell on its own.
#
# usage: scripts/exp-shield-movers.sh OUT_DIR. TRINAV (default target/release/trinav) names
# the binary; FENCE=1 flies every setting inside the geofence too (`...+fence`).
set -euo pipefail
out=$1
bin=${TRINAV:-target/release/trinav}
mkdir -p "$out/sweep"
# name: mover_speed_mps mover_cap_s
settings=(
  "v0.1-c1 0.1 1" "v0.15-c1 0.15 1" "v0.2-c1 0.2 1" "v0.25-c0.5 0.25 0.5" "v0.25-c1 0.25 1" "v0.25-c2 0.25 2"
  "v0.35-c1 0.35 1" "v0.35-c2 0.35 2" "v0.5-c1 0.5 1" "v0.35-c4 0.35 4"
)
fence=""
[ "${FENCE:-0}" = 1 ] && fence=+fence
methods=ppo-trinav+shield$fence
for s in "${settings[@]}"; do
  read -r name v cap <<< "$s"
  f="$out/sweep/$name.toml"
  # Returns as points only: the setting its table in docs/planners.md was measured with.
  printf 'mover_speed_mps = %s\nmover_cap_s = %s\nfixed_wall_span_m = 0\nfixed_wall_extend_m = 0\n' "$v" "$cap" > "$f"
  methods+=",ppo-trinav+shield:$f$fence"
done
"$(dirname "$0")/lib/shield-sweep.sh" "$bin" "$methods" "$out"
