#!/usr/bin/env bash
# Experiment: ppo-trinav trained behind the shield that lets remembered returns move
# (configs/exp/trinav-teacher-seen-movers-shield.toml: the trinav preset's environment plus
# configs/shield/movers.toml's fields as [shield]), against the trinav preset itself
# (configs/exp/trinav-teacher-seen-sshape-half.toml, the same weights as `trinav train
# --preset trinav`), four seeds each, 1M steps. Every last checkpoint is flown with its
# S-shape sweep behind configs/shield/movers.toml and the geofence on the validation
# layouts (1000-1047 x 4 targets, the six congested cells) of paper-v1 and the four
# families, beside the blind goal planner behind the same filters; prints the per-suite
# table (scripts/lib/suite-table.sh).
#
# usage: scripts/exp-trinav-movers-shield.sh OUT_DIR. TRINAV (default target/release/trinav)
# names the binary. About 35 minutes on 2 cores.
set -euo pipefail
out=$1
bin=${TRINAV:-target/release/trinav}
export TRINAV=$bin
here=$(dirname "$0")
# Trains both variants (two runs at a time); its own flights are not used here.
STEPS=1000000 SUITES=paper-v1 CANDIDATES=last "$here/exp-imitation.sh" "$out" "1 2 3 4" \
  trinav:seen-sshape-half:preset trinav:seen-movers-shield:preset > "$out/exp-imitation.log"
filter=+shield:configs/shield/movers.toml+fence
methods=goal$filter
for v in seen-sshape-half seen-movers-shield; do
  for s in 1 2 3 4; do methods+=",policy:$out/trinav-$v-preset-s$s/checkpoints/last+sshape$filter"; done
done
"$here/lib/fly-validation.sh" "$bin" "$methods" "$out/validation" paper-v1 forest walls arena traffic
