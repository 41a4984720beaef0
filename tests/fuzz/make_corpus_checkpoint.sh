#!/usr/bin/env bash
# Owns: regenerating the seed inputs of fuzz_checkpoint (tests/fuzz/corpus_checkpoint/) with a given silodem, for
# the current checkpoint format. Not here: the fuzz target (fuzz_checkpoint.cpp), running it (README.md, Fuzzing).
#
# Usage: tests/fuzz/make_corpus_checkpoint.sh [SILODEM] (default build/silodem), from the source root. Writes:
#   n3_fill.bin          a checkpoint taken in the fill (3 grains)
#   n3_recorded.bin      one taken in the recorded phase: both observers' states inside (analysis sums, frames)
#   n3_fill_payload.bin  n3_fill.bin's payload behind an odd first byte (the target wraps it in header and checksum)
#   truncated.bin        n3_fill.bin cut after its first 40 bytes
#   n150_clogged.bin     one taken inside a clog of a silo with the tangential spring: springs and a clog record
set -euo pipefail
bin=$(realpath "${1:-build/silodem}")
out=$(realpath tests/fuzz/corpus_checkpoint)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
cat >n3.toml <<'EOF'
[particles]
count = 3
[silo]
width = 6.0
orifice_width = 2.0
[fill]
min_steps = 1000
[run]
seed = 1
transient_steps = 1000
steps = 4000
[analysis]
sample_every = 100
[output]
snapshot_every = 500
EOF
"$bin" run n3.toml --out full >/dev/null 2>&1
fill=$(sed -n 's/.*"fill_steps": *\([0-9]*\).*/\1/p' full/summary.json)
[ -n "$fill" ] || { echo "make_corpus_checkpoint.sh: no fill_steps in full/summary.json" >&2; exit 1; }
stopped() {  # $1: step to stop at, $2: seed file name
  local status=0
  "$bin" run n3.toml --out "run-$1" --stop-at-step "$1" >/dev/null 2>&1 || status=$?
  [ "$status" -eq 3 ] || { echo "make_corpus_checkpoint.sh: --stop-at-step $1 gave exit $status, not 3" >&2; exit 1; }
  cp "run-$1/checkpoint.bin" "$out/$2"
}
stopped $((fill / 2)) n3_fill.bin
stopped $((fill + 1000 + 2000)) n3_recorded.bin
size=$(stat -c %s "$out/n3_fill.bin")
# The payload: after the 24-byte header (magic, version, reserved, payload size), before the 8-byte checksum.
{ printf '\001'; tail -c +25 "$out/n3_fill.bin" | head -c $((size - 24 - 8)); } >"$out/n3_fill_payload.bin"
head -c 40 "$out/n3_fill.bin" >"$out/truncated.bin"
# tests/run/test_clogging.cpp's tiny friction silo (D = 2.4, seed 5): a clog declared at t = 3.9, open until 7.4;
# coarse analysis bins keep the seed small.
cat >n150.toml <<'EOF'
[silo]
width = 12.0
orifice_width = 2.4
exit_depth = 1.0
[particles]
count = 150
[fill]
min_steps = 2000
ke_threshold = 1e-2
[contact]
k_t = 285714.2857142857
[run]
seed = 5
transient_steps = 10000
steps = 80000
kernel = "scalar"
[clog]
enabled = true
window = 0.5
[analysis]
bin_width = 6.0
EOF
"$bin" run n150.toml --out clog-full >/dev/null 2>&1
fill=$(sed -n 's/.*"fill_steps": *\([0-9]*\).*/\1/p' clog-full/summary.json)
[ -n "$fill" ] || { echo "make_corpus_checkpoint.sh: no fill_steps in clog-full/summary.json" >&2; exit 1; }
status=0
"$bin" run n150.toml --out clog-stop --stop-at-step $((fill + 45000)) >/dev/null 2>&1 || status=$?
[ "$status" -eq 3 ] || { echo "make_corpus_checkpoint.sh: the clogged stop gave exit $status, not 3" >&2; exit 1; }
cp clog-stop/checkpoint.bin "$out/n150_clogged.bin"
ls -l "$out"
