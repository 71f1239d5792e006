#!/usr/bin/env bash
# Experiment: PPO with an imitation term (DAgger labels from the oracle planner, on the
# states the policy itself visits), annealed to plain PPO fine-tuning. For each variant
# PRESET:TEACHER:PPO (TEACHER = oracle: knows every obstacle; seen: knows only the
# obstacles its beams have returned this episode), trains with
# configs/exp/PRESET-teacher-TEACHER.toml (the preset's environment plus the teacher) and
# configs/exp/ppo-PPO.toml (the imitation settings: `imitate` = MSE term, weight 1 falling
# to 0 at half the run; `handover` = likelihood term handing the actor over from pure
# imitation to pure PPO over the first half), STEPS steps (1M by default), checkpoints every tenth of them, then flies the best
# checkpoint (training-time evaluation), the first checkpoint at or after half the budget (imitation just ended)
# and the last one on the paper-v1 suite's validation layouts (1000-1047 x 4 targets, the six
# congested cells; disjoint from the test layouts 0-95 and from the training layouts,
# offset by 2^32), beside the shipped policy (the S-shape presets, paper-enhanced and
# paper-nomap-sshape, fly with S-shape). Prints each candidate's mean validation success.
#
# A variant whose environment config has a [shield] table is flown behind the shield.
#
# usage: scripts/exp-imitation.sh OUT_DIR "SEEDS" VARIANT... (e.g. runs/exp-imitation "1 2 3 4"
#        paper-standard:oracle:imitate paper-nomap:seen:handover). TRINAV (default target/release/trinav)
#        names the binary; JOBS (default 2) the trainings run side by side; STEPS (default
#        1000000) the budget; SUITES (default "paper-v1") the suites and families whose
#        validation layouts are flown, each into its own folder (validation-V, or
#        validation-V-SUITE for a suite other than paper-v1); CANDIDATES (default "best mid
#        last") the checkpoints flown. TEACHER may carry a suffix naming
#        another world distribution: oracle-mix reads PRESET-teacher-oracle-mix.toml.
set -euo pipefail
out=$1
read -r -a seeds <<< "$2"
shift 2
bin=${TRINAV:-target/release/trinav}
jobs=${JOBS:-2}
steps=${STEPS:-1000000}
read -r -a suites <<< "${SUITES:-paper-v1}"
read -r -a candidates <<< "${CANDIDATES:-best mid last}"
mkdir -p "$out"
for v in "$@"; do
  IFS=: read -r p k c <<< "$v"
  for s in "${seeds[@]}"; do
    run="$out/$p-$k-$c-s$s"
    if [ ! -f "$run/checkpoints/last/model.json" ]; then
      RAYON_NUM_THREADS=1 "$bin" train --preset "$p" --env-config "configs/exp/$p-teacher-$k.toml" \
        --config "configs/exp/ppo-$c.toml" --seed "$s" --steps "$steps" --checkpoint-freq $((steps / 10)) \
        --out "$run" --no-progress > "$run.log" 2>&1 &
    fi
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 1; done
  done
done
wait
for v in "$@"; do
  IFS=: read -r p k c <<< "$v"
  case $p in paper-*) methods=ppo-${p#paper-} ;; trinav) methods=ppo-trinav ;; trinav-*) methods=ppo-${p#trinav-} ;; esac
  # The presets whose policies fly with S-shape (as their ppo-* method does).
  sfx=""
  case $p in paper-enhanced|paper-nomap-sshape) sfx="+sshape" ;; esac
  # A policy trained behind the shield flies behind it (with the same settings: the
  # experiment configs use the defaults, `[shield]` with no fields).
  grep -q '^\[shield\]' "configs/exp/$p-teacher-$k.toml" && sfx+="+shield"
  # A policy trained with S-shape flies with it.
  case $sfx in
    *sshape*) ;;
    *) grep -q '^\[sshape\]' "configs/exp/$p-teacher-$k.toml" && sfx="+sshape$sfx" ;;
  esac
  for s in "${seeds[@]}"; do
    ck="$out/$p-$k-$c-s$s/checkpoints"
    # The first periodic checkpoint at or after half the budget (checkpoints fall on whole updates).
    mid=$(ls "$ck" | sed -n 's/^step-//p' | sort -n | awk -v h=$((steps / 2)) '$1 >= h { print "step-" $1; exit }')
    for name in "${candidates[@]}"; do
      case $name in mid) name=$mid ;; esac
      methods+=",policy:$ck/$name$sfx"
    done
  done
  for suite in "${suites[@]}"; do
    val="$out/validation-$p-$k-$c"
    [ "$suite" = paper-v1 ] || val="$val-$suite"
    "$bin" eval --suite "$suite" --sizes 5,20 --levels low,moderate,high --first-layout 1000 --layouts 48 \
      --methods "$methods" --out "$val" --restart --quiet > /dev/null
    echo "$p, teacher $k, $c: mean validation success on $suite"
    awk -F, 'NR > 1 { s[$1] += $6; n[$1]++ } END { for (m in s) printf "%.4f %s\n", s[m] / n[m], m }' \
      "$val/summary.csv" | sort -k1,1nr | tee "$val/ranking.txt"
  done
done
