#!/usr/bin/env bash
# interleave.sh: before/after throughput of two silodem_bench binaries in one sitting: ROUNDS rounds, each
# running BASE then NEW on the benchmarks matching FILTER; prints each benchmark's median items/s and the ratio.
# Usage: bench/interleave.sh BASE_BENCH NEW_BENCH [FILTER='step/run_pile_N10920/(avx512|avx2)/threads:1'] [ROUNDS=5]
# CLOCK=cpu compares the benchmarks' CPU time per iteration instead (base/new): on a host loaded past its cores the
# wall clock mostly measures the wait for a core.
set -euo pipefail
[[ $# -ge 2 ]] || { sed -n 2,4p "$0" >&2; exit 2; }
base=$1 new=$2 filter=${3:-'step/run_pile_N10920/(avx512|avx2)/threads:1'} rounds=${4:-5}
for b in "$base" "$new"; do [[ -x "$b" ]] || { echo "interleave.sh: not an executable: $b" >&2; exit 2; }; done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq 1 "$rounds"); do
  for side in base new; do
    bin=$base; [[ $side == new ]] && bin=$new
    "$bin" --benchmark_filter="$filter" --benchmark_format=json >"$work/$side.$r.json" 2>/dev/null
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$work" "$rounds" "${CLOCK:-real}" <<'PY'
import json, statistics, sys
work, rounds, clock = sys.argv[1], int(sys.argv[2]), sys.argv[3]
runs = {"base": {}, "new": {}}
for side in runs:
    for r in range(1, rounds + 1):
        for b in json.load(open(f"{work}/{side}.{r}.json"))["benchmarks"]:
            runs[side].setdefault(b["name"], []).append(b["items_per_second"] if clock != "cpu" else b["cpu_time"])
if clock == "cpu":
    print("%-50s %12s %12s %8s" % ("benchmark (median of %d)" % rounds, "base cpu/it", "new cpu/it", "base/new"))
else:
    print("%-50s %12s %12s %8s" % ("benchmark (median of %d)" % rounds, "base items/s", "new items/s", "new/base"))
for name, vals in runs["base"].items():
    b, n = statistics.median(vals), statistics.median(runs["new"].get(name, [float("nan")]))
    print("%-50s %12.4g %12.4g %8.3f" % (name, b, n, n / b if clock != "cpu" else b / n))
PY
