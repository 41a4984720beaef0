#!/usr/bin/env bash
# compare_fill.sh -- does a fill protocol change the flow? Two ensembles of the D = 14, H = 250 silo that differ only
# in their fill settings, then python3 -m silodem.compare on their merged tables (discharge rate; centreline v, I, phi).
#
# Usage: bench/compare_fill.sh OUT "A settings" "B settings"     e.g.
#   bench/compare_fill.sh /tmp/fillcmp "fill.protocol=drop" "fill.protocol=dense fill.damping=0"
# env: SILODEM (build/silodem), RUNS (4 members a side), JOBS (2), TRANSIENT (100000, the paper's), STEPS (200000
# recorded), CONFIG (configs/paper-D14-H250.toml), Z (2.5: combined standard errors a bin may differ by). Each member draws its own fill (member seeds differ); A and B use
# the same member seeds, so any difference is the protocol's. Cost at N = 10920: ~30 min on 2 cores (drop fills).
# Each side's fill steps and settled pile tops (summary.json) are printed too, and the fill's share of a paper member.
set -euo pipefail
[[ $# -eq 3 ]] || { sed -n 2,9p "$0" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
out=$(realpath -m "$1") a=$2 b=$3  # absolute: the comparison runs from python/
silodem=${SILODEM:-$here/../build/silodem}
config=${CONFIG:-$here/../configs/paper-D14-H250.toml}
runs=${RUNS:-4} jobs=${JOBS:-2} transient=${TRANSIENT:-100000} steps=${STEPS:-200000}
[[ -x $silodem ]] || { echo "compare_fill.sh: no silodem binary at $silodem (set SILODEM)" >&2; exit 2; }
mkdir -p "$out"
for side in A B; do
  settings=$a; [[ $side == B ]] && settings=$b
  sets=(--set "run.transient_steps=$transient" --set "run.steps=$steps" --set output.snapshot_every=0)
  for kv in $settings; do sets+=(--set "$kv"); done
  echo "== $side: $settings ($runs members, $transient + $steps steps after the fill)"
  "$silodem" ensemble "$config" --runs "$runs" --jobs "$jobs" --out "$out/$side" --quiet "${sets[@]}"
done
/usr/bin/python3 - "$out" "$runs" <<'PY'
import json, sys
out, runs = sys.argv[1], int(sys.argv[2])
for side in "AB":
    rows = [json.load(open(f"{out}/{side}/member-{k:03d}/summary.json")) for k in range(runs)]
    print(side, "fill_steps", [r["fill_steps"] for r in rows], "pile top",
          [round(r["insertion_band_lo"] - 1.0, 2) for r in rows],
          "fill share of a paper member's steps %.1f %%" % (100 * sum(r["fill_steps"] for r in rows) /
          sum(r["fill_steps"] + 1.1e6 for r in rows)))
PY
cd "$here/../python" && /usr/bin/python3 -m silodem.compare --z "${Z:-2.5}" "$out/A" "$out/B"
