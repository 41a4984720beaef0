#!/usr/bin/env bash
# compare_tiers.sh -- does the fast tier show the reference tier's flow? Two ensembles of the D = 14, H = 250 silo
# that differ only in run.kernel (same member seeds), compared by silodem.compare at Z = 2 (bench/compare_fill.sh).
#
# Usage: bench/compare_tiers.sh OUT [REFERENCE=avx2] [FAST=avx2_fast]
# env: as compare_fill.sh (SILODEM, RUNS, JOBS, TRANSIENT, STEPS, CONFIG); RUNS defaults to 8 here (the 8 + 8 of
# docs/PERFORMANCE.md); SETTINGS: more key=value settings for both sides. Cost at N = 10920 with the config's drop
# fills: 16 x ~560 000 steps, ~25-40 min on 2 idle cores; the docs' run: SETTINGS=fill.protocol=dense TRANSIENT=50000
# STEPS=100000 (16 x ~215 000 steps).
set -euo pipefail
[[ $# -ge 1 && $# -le 3 ]] || { sed -n 2,7p "$0" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
extra=${SETTINGS:-}
RUNS=${RUNS:-8} Z=${Z:-2} exec "$here/compare_fill.sh" "$1" "run.kernel=${2:-avx2} $extra" "run.kernel=${3:-avx2_fast} $extra"
