#!/usr/bin/env bash
# SB3 PPO on trinav.SB3VecNavEnv beside `trinav train`, same preset, seeds, budget and
# settings, both evaluated by the Rust runner on the same suite instances
# (python/scripts/sb3_compare.py; numbers in BENCHMARKS.md). torch comes from PyPI with its
# CUDA libraries (several GB), so this has its own virtual environment and is not in CI.
#
#   scripts/sb3-compare.sh [VENV] [-- sb3_compare.py options]
#   scripts/sb3-compare.sh /work/venv-sb3 -- --preset paper-nomap --seeds 1,2,3 --steps 300000
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${1:-.venv-sb3}
shift || true
[ "${1:-}" = "--" ] && shift
python3 -m venv "$VENV"
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r python/requirements-sb3.txt
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps ./python
TRINAV_POLICIES="$PWD/policies" nice -n 10 "$VENV/bin/python" python/scripts/sb3_compare.py "$@"
