#!/usr/bin/env bash
# How track-search's settings were chosen: each setting (a TOML of TrackSearchConfig
# overrides) is flown with four filter seeds (tracker.seed 0-3) on the validation layouts
# (1000-1047 x 4 targets) of paper and traffic, 20 x 20 moderate and high; prints, per
# setting and seed, the four cells' success % and their mean (docs/planners.md, the
# settings table).
#
# The table's rows were flown before the standing points existed: a row's file sets its
# particles and `[points] duration_s = 0.0`, e.g. `[tracker] particles = 128` for the first
# row (seed 0 gives 85.4/71.9/60.9/50.0=67.1).
#
# usage: scripts/exp-track-search-settings.sh OUT_DIR NAME=FILE.toml... (a setting's file
# may not set tracker.seed). TRINAV (default target/release/trinav) names the binary;
# SEEDS (default "0 1 2 3") the filter seeds. About 70 s per setting on 2 cores.
set -euo pipefail
out=$1
shift
bin=${TRINAV:-target/release/trinav}
mkdir -p "$out"
for spec in "$@"; do
  name=${spec%%=*}
  file=${spec#*=}
  line="$name:"
  for seed in ${SEEDS:-0 1 2 3}; do
    cfg="$out/$name-s$seed.toml"
    # The file's [tracker] table gains the seed; a file without one gets it.
    if grep -q '^\[tracker\]' "$file"; then
      sed "s/^\[tracker\]$/[tracker]\nseed = $seed/" "$file" > "$cfg"
    else
      { cat "$file"; printf '\n[tracker]\nseed = %s\n' "$seed"; } > "$cfg"
    fi
    cells=""
    for suite in paper traffic; do
      "$bin" eval --suite "$suite" --sizes 20 --levels moderate,high --first-layout 1000 --layouts 48 \
        --methods "track-search:$cfg" --out "$out/$name-s$seed-$suite" --quiet > /dev/null
      cells+=$(awk -F, 'NR > 1 { printf " %.1f", 100 * $6 }' "$out/$name-s$seed-$suite/summary.csv")
    done
    line+=$(echo "$cells" | awk '{ s = 0; for (i = 1; i <= NF; i++) s += $i; printf " %s/%s/%s/%s=%.1f", $1, $2, $3, $4, s / NF }')
  done
  echo "$line"
done
