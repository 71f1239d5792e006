#!/usr/bin/env bash
# Experiment: ppo-trinav imitating track-search (`[teacher] knows = "tracked"`, the search
# on the tracker's discs alone; configs/exp/trinav-teacher-tracked-sshape-half.toml) with
# the trinav recipe otherwise, four seeds, 1M steps. Every last checkpoint is flown with
# its S-shape sweep on the validation layouts (1000-1047 x 4 targets, the six congested
# cells) of paper-v1 and the four families, beside the shipped ppo-trinav, its actor alone
# through the four reaction checks, and the teacher itself on the same layouts
# (docs/training.md, "Imitating a planner that tracks").
#
# usage: scripts/exp-trinav-tracked-teacher.sh OUT_DIR. TRINAV (default
# target/release/trinav) names the binary. About 60 minutes on 2 cores.
set -euo pipefail
out=$1
bin=${TRINAV:-target/release/trinav}
export TRINAV=$bin
here=$(dirname "$0")
mkdir -p "$out"
STEPS=1000000 SUITES="paper-v1 forest walls arena traffic" CANDIDATES=last "$here/exp-imitation.sh" \
  "$out" "1 2 3 4" trinav:tracked-sshape-half:preset | tee "$out/exp-imitation.log"
checks=""
for s in 1 2 3 4; do checks+="${checks:+,}policy:$out/trinav-tracked-sshape-half-preset-s$s/checkpoints/last"; done
"$bin" react --methods "$checks" | tee "$out/reactions.md"
printf '[points]\nduration_s = 0.0\n' > "$out/discs-only.toml"
for s in paper-v1 forest walls arena traffic; do
  "$bin" eval --suite "$s" --sizes 5,20 --levels low,moderate,high --first-layout 1000 --layouts 48 \
    --methods "track-search:$out/discs-only.toml,track-search" --out "$out/teacher-$s" --quiet > /dev/null
  awk -F, -v s="$s" 'NR > 1 { ok[$1] += $5; n[$1] += $4 }
    END { for (m in ok) printf "teacher on %s validation: %s %.1f %%\n", s, m, 100 * ok[m] / n[m] }' \
    "$out/teacher-$s/summary.csv"
done
