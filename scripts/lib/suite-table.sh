#!/usr/bin/env bash
# Mean success % per method over the six congested cells of each suite, one column per
# suite, and the mean over the suites: reads PREFIX-SUITE/summary.csv (an `eval` output
# folder per suite) and prints "METHOD s1 s2 ...  mean M", unsorted.
#
# usage: scripts/lib/suite-table.sh PREFIX SUITE...
set -euo pipefail
prefix=$1
shift
for suite in "$@"; do
  awk -F, -v s="$suite" 'NR > 1 { r[$1] += $6; n[$1]++ } END { for (m in r) printf "%s %s %.4f\n", m, s, r[m] / n[m] }' \
    "$prefix-$suite/summary.csv"
done | awk -v k=$# '{ v[$1] = v[$1] sprintf(" %5.1f", 100 * $3); t[$1] += 100 * $3 }
  END { for (m in v) printf "%s%s  mean %.2f\n", m, v[m], t[m] / k }'
