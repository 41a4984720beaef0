#!/usr/bin/env bash
# Owns: the wedge-hopper sweep of docs/ANALYSIS.md "Wedge hoppers" as its table was measured, four `silodem ensemble`
# runs (configs/hopper-sweep.toml's silo, fill and steps; that study runs them as one `silodem study`), and its figure.
# Not here: the figure (figures/hoppers.py, via bench/hopper_v_fields.py), the study config (configs/hopper-sweep.toml).
#   bench/hopper_sweep.sh BIN OUT_DIR [FIGURE.png]     (e.g. ./build/silodem /tmp/hopper docs/figures/fig_hopper_v.png)
# Env: RUNS (members per angle, 6), ANGLES ("0 30 45 60"), JOBS (members at a time, 2).
set -euo pipefail
[[ $# -ge 2 ]] || { sed -n 4,6p "$0" >&2; exit 2; }
BIN=$1
OUT=$2
FIG=${3:-}
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
RUNS=${RUNS:-6}
ANGLES=${ANGLES:-0 30 45 60}
JOBS=${JOBS:-2}
# The members of configs/hopper-sweep.toml: configs/paper-D10-H250.toml's silo (W = 40, D = 10) at H = 50
# (N = 2150), the dense fill, 3 time units of transient and 10 recorded.
REDUCED=(--set particles.count=2150 --set fill.protocol=dense --set run.transient_steps=30000
         --set run.steps=100000 --set output.snapshot_every=0)
dirs=()
for a in $ANGLES; do
  "$BIN" ensemble "$ROOT/configs/paper-D10-H250.toml" --runs "$RUNS" --jobs "$JOBS" --quiet \
    --out "$OUT/angle-$a" "${REDUCED[@]}" --set silo.hopper_angle="$a"
  dirs+=("$OUT/angle-$a")
done
if [[ -n "$FIG" ]]; then
  PYTHONPATH="$ROOT/python" /usr/bin/python3 "$ROOT/bench/hopper_v_fields.py" "$FIG" "${dirs[@]}"
fi
