#!/usr/bin/env bash
# Owns: the whole-study kill test: a study of the reduced study's shape (a D sweep and an H sweep, 2 members
# per case) is SIGKILLed as a process group at random moments, KILLS times in all, and rerun after each kill
# until it finishes; then every member's state_hash, every merged/ table and fields.h5, every figure CSV and
# each case's discharge rate must equal those of an uninterrupted study (wall times and timings excepted).
# With MPI=2 the study runs under `mpirun -np 2`, killed as a process group likewise. After every kill the
# study folder is moved to a new path before the rerun: a study folder is relocatable. With PROTOCOL=chains the
# study runs 2 chains of 2 blocks of 40000 steps per case (study.protocol = "chains") without the figures (the
# members' run draws them): the kills fall inside blocks and between them, and every block must equal the
# uninterrupted chain's.
# Not here: the single-run kill loop (tests/run/kill_loop.sh); ctest runs this script with KILLS=3 (cmake/reliability.cmake).
# Usage: tests/ensemble/kill_study.sh [KILLS=20] [SILODEM=build/silodem] [MPI=0|2] [PROTOCOL=members|chains]
# Prints "kill study: ..." and exits non-zero on any difference. ~1 min per 10 kills on 2 cores.
set -euo pipefail
kills=${1:-20}; bin=$(realpath "${2:-build/silodem}"); mpi=${3:-0}; protocol=${4:-members}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cat >"$work/study.toml" <<'TOML'
# The reduced study's shape (configs/quick-study.toml) on a 20 d wide silo: D sweep at H = 10, H sweep at D = 8.
[study]
runs = 2
steps = 8000
orifice_widths = [6, 8]
orifice_sweep_height = 10
heights = [5, 10]
particle_counts = [110, 215]
height_sweep_orifice = 8
snapshots_per_member = 2
[silo]
width = 20.0
[fill]
min_steps = 2000
ke_threshold = 1e-2
[run]
seed = 11
transient_steps = 4000
checkpoint_every = 1000
TOML
figures=""
if [ "$protocol" = chains ]; then  # 4 blocks of 40000 steps per case, 2 per chain, no figures: the blocks take most of the time
  figures="--no-figures"
  sed -i -e 's/^runs = 2$/runs = 4\nprotocol = "chains"\nchains = 2/' -e 's/^steps = 8000$/steps = 40000/' "$work/study.toml"
  grep -q '^protocol = "chains"' "$work/study.toml" || { echo "kill study: could not make the chains config"; exit 1; }
elif [ "$protocol" != members ]; then
  echo "kill study: PROTOCOL must be members or chains, not $protocol"; exit 1
fi
launch() {  # $1: output folder. Starts the study in its own session and process group; sets pid (= its id).
  if [ "$mpi" -gt 0 ]; then
    setsid mpirun --allow-run-as-root --oversubscribe -np "$mpi" "$bin" study "$work/study.toml" --out "$1" \
      --quiet $figures >>"$work/log" 2>&1 &
  else
    setsid "$bin" study "$work/study.toml" --out "$1" --quiet $figures >>"$work/log" 2>&1 &
  fi
  pid=$!  # setsid execs in place (a background job is no group leader): the study's pid is the group's id
}
# Compares a finished study folder with the reference; prints what differs, non-zero status if anything does.
compare() {
  python3 - "$work/ref" "$1" <<'PY'
import json, pathlib, sys
ref, got = map(pathlib.Path, sys.argv[1:])
bad, checked = [], 0
for s in sorted(ref.glob("*/member-*/summary.json")):
    rel = s.relative_to(ref); checked += 1
    h = json.loads((got / rel).read_text())["state_hash"] if (got / rel).exists() else None
    if h != json.loads(s.read_text())["state_hash"]: bad.append(f"{rel}: state_hash")
files = sorted(ref.glob("*/merged/tables/*.csv")) + sorted(ref.glob("*/merged/fields.h5")) + sorted(ref.glob("figures/*.csv"))
for f in files:
    rel = f.relative_to(ref); checked += 1
    if not (got / rel).exists() or f.read_bytes() != (got / rel).read_bytes(): bad.append(str(rel))
for s in sorted(ref.glob("*/merged/summary.json")):
    rel = s.relative_to(ref); checked += 1
    b = json.loads((got / rel).read_text()) if (got / rel).exists() else {}
    if json.loads(s.read_text()).get("discharge_rate") != b.get("discharge_rate"): bad.append(f"{rel}: discharge_rate")
resumes = sum(len(v) for s in got.glob("*/merged/summary.json") for v in json.loads(s.read_text()).get("resumes", {}).values())
print(f"  {got.name}: {checked} hashes, files and rates compared, {len(bad)} differ; members resumed {resumes} times")
for b in bad: print("  DIFFERS:", b)
sys.exit(1 if bad else 0)
PY
}
t0=$(date +%s%3N)
"$bin" study "$work/study.toml" --out "$work/ref" --quiet $figures >"$work/ref.log" 2>&1 || { cat "$work/ref.log"; exit 1; }
span_ms=$(( $(date +%s%3N) - t0 ))
# Kill moments: uniform over the first half of the uninterrupted study's duration after each launch; as each
# rerun resumes from whatever the last one left, the kills fall on every part of the study (fills, transients,
# recordings, merges, figures). A study that completes before all the kills are done is compared, and a new
# one (a new round) is started. A launch that finishes unkilled from scratch and sooner than the reference
# (a less loaded machine) shortens the span.
total=0; launches=0; round=1; lost=0
dir="$work/killed1"
while true; do
  launches=$((launches + 1))
  launch "$dir"
  if [ "$total" -lt "$kills" ]; then
    delay=$(( (RANDOM * 32768 + RANDOM) % (span_ms / 2) ))
    started=$(date +%s%3N)
    end=$(( $(date +%s%3N) + delay ))
    while kill -0 "$pid" 2>/dev/null && [ "$(date +%s%3N)" -lt "$end" ]; do sleep 0.02; done
    if kill -0 "$pid" 2>/dev/null && kill -KILL -- "-$pid" 2>/dev/null; then
      total=$((total + 1)); echo "  launch $launches: SIGKILL after $delay ms"
    fi
  fi
  st=0; wait "$pid" 2>/dev/null || st=$?
  for _ in $(seq 100); do pgrep -g "$pid" >/dev/null 2>&1 || break; sleep 0.05; done  # mpirun's ranks
  if [ "$st" -eq 0 ]; then
    if [ "$dir" = "$work/killed$round" ] && [ -n "${started:-}" ]; then
      took=$(( $(date +%s%3N) - started )); [ "$took" -lt "$span_ms" ] && [ "$took" -gt 100 ] && span_ms=$took
    fi
    compare "$dir" || lost=$((lost + 1))
    [ "$total" -ge "$kills" ] && break
    round=$((round + 1))
    dir="$work/killed$round"
    continue
  fi
  [ "$st" -eq 137 ] || { echo "launch $launches: exit status $st"; tail -n 30 "$work/log"; exit 1; }
  if [ -d "$dir" ]; then mv "$dir" "$work/killed$round-moved$launches"; dir="$work/killed$round-moved$launches"; fi
done
echo "kill study (mpi=$mpi, $protocol): $total SIGKILLs over $launches launches in $round rounds (uninterrupted study:" \
     "$span_ms ms); rounds with results lost or changed: $lost of $round"
[ "$lost" -eq 0 ]
