#!/usr/bin/env bash
# Experiment: ppo-trinav with a recurrent actor (configs/exp/ppo-recurrent*.toml: a GRU of
# 16 over the observation feeding the [64, 64] tanh MLP, trained through time over
# sequences of 16, 8 and 4 steps) on the trinav preset's environment
# (configs/exp/trinav-teacher-seen-sshape-half.toml), four seeds each, 1M steps. Every last
# checkpoint is flown with its S-shape sweep on the validation layouts (1000-1047 x 4
# targets, the six congested cells) of paper-v1 and the four families, beside the shipped
# ppo-trinav, and its actor alone through the four reaction checks
# (docs/training.md, "A recurrent actor").
#
# usage: scripts/exp-trinav-recurrent.sh OUT_DIR. TRINAV (default target/release/trinav)
# names the binary. About 70 minutes on 2 cores.
set -euo pipefail
out=$1
bin=${TRINAV:-target/release/trinav}
export TRINAV=$bin
here=$(dirname "$0")
mkdir -p "$out"
STEPS=1000000 SUITES="paper-v1 forest walls arena traffic" CANDIDATES=last "$here/exp-imitation.sh" \
  "$out" "1 2 3 4" trinav:seen-sshape-half:recurrent trinav:seen-sshape-half:recurrent-seq8 \
  trinav:seen-sshape-half:recurrent-seq4 | tee "$out/exp-imitation.log"
checks=""
for c in recurrent recurrent-seq8 recurrent-seq4; do
  for s in 1 2 3 4; do checks+="${checks:+,}policy:$out/trinav-seen-sshape-half-$c-s$s/checkpoints/last"; done
done
"$bin" react --methods "$checks" | tee "$out/reactions.md"
