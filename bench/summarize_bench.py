#!/usr/bin/env python3
# summarize_bench.py -- prints the medians of a silodem_bench JSON (run with --benchmark_repetitions=N
# --benchmark_report_aggregates_only=true --benchmark_out=FILE) as a table. Not here: the runs themselves.
import json
import sys

data = json.load(open(sys.argv[1]))
print("%-52s %12s %12s" % ("benchmark (median)", "items/s", "time/iter"))
for b in data["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    name = b["run_name"].replace("/real_time", "").replace("/min_time:2.000", "")
    ips = b.get("items_per_second", 0.0)
    print("%-52s %12.3e %10.1f us" % (name, ips, b["real_time"] / (1e3 if b["time_unit"] == "ns" else 1)))
