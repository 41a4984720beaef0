#!/usr/bin/env bash
# Owns: the long SIGKILL test (the unit test CliCrashSafety.RandomSigkills* does a few): ROUNDS times, run a
# small silo, SIGKILL it KILLS times at random moments, resume each time, and compare the final state_hash
# with an uninterrupted run; also checks that no visible file is ever torn. Not here: the unit tests.
# Usage: tests/run/kill_loop.sh [ROUNDS=10] [KILLS=5] [SILODEM=build/silodem]
set -euo pipefail
rounds=${1:-10}; kills=${2:-5}; bin=$(realpath "${3:-build/silodem}")
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cat >"$work/silo.toml" <<'TOML'
[silo]
width = 14.0
orifice_width = 6.0
[particles]
count = 200
[fill]
min_steps = 2000
ke_threshold = 1e-2
[run]
seed = 3
transient_steps = 20000
steps = 20000
kernel = "scalar"
checkpoint_every = 2000
TOML
# EXTRA_TOML: more tables for the silo (one not above), e.g. the tangential spring with contact history:
#   EXTRA_TOML=$'[contact]\nk_t = 285714.2857142857' tests/run/kill_loop.sh 3 5
printf '%s\n' "${EXTRA_TOML:-}" >>"$work/silo.toml"
"$bin" run "$work/silo.toml" --out "$work/ref" >/dev/null 2>&1
ref=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["state_hash"])' "$work/ref/summary.json")
total_kills=0; lost=0
for r in $(seq 1 "$rounds"); do
  dir="$work/run$r"; n=0
  while true; do
    if [ -f "$dir/checkpoint.bin" ]; then args=(run --resume "$dir"); else args=(run "$work/silo.toml" --out "$dir"); fi
    "$bin" "${args[@]}" >"$work/log" 2>&1 & pid=$!
    if [ "$n" -lt "$kills" ]; then
      sleep "0.$(printf '%03d' $((RANDOM % 600 + 20)))"   # 0.02-0.62 s: fill, transient or recorded
      kill -KILL "$pid" 2>/dev/null && n=$((n + 1)) || true
    fi
    st=0; wait "$pid" 2>/dev/null || st=$?   # (quiet: no "Killed" job notices)
    # Nothing a reader can see is torn: the checkpoint decodes (a resume would refuse a bad one), JSON parses.
    if [ -f "$dir/summary.json" ]; then python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$dir/summary.json"; fi
    [ "$st" -eq 0 ] && break
    [ "$st" -eq 137 ] || { echo "round $r: exit status $st"; cat "$work/log"; exit 1; }
  done
  got=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["state_hash"])' "$dir/summary.json")
  total_kills=$((total_kills + n))
  if [ "$got" != "$ref" ]; then lost=$((lost + 1)); echo "round $r: state_hash $got != $ref"; fi
  echo "round $r: $n SIGKILLs, state_hash $got"
done
echo "kill loop: $rounds rounds, $total_kills SIGKILLs, $lost results differing from the uninterrupted run ($ref)"
[ "$lost" -eq 0 ]
